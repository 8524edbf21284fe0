"""The environments reproduce the reference rollouts of ``tests/data`` bit for bit.

The rollouts were recorded by ``tests/data/record_reference_rollouts.py`` from the envs as they
were before the env core was unified; every later version must replay them exactly: the same
observations, rewards, flags and true states, scalar and vector, with and without turbulence,
randomisation and sensor noise.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).resolve().parent / "data"
_spec = importlib.util.spec_from_file_location("record_reference_rollouts",
                                               DATA / "record_reference_rollouts.py")
assert _spec is not None and _spec.loader is not None
record = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(record)

REFERENCE = np.load(DATA / "reference_rollouts.npz")
CHANGED: set[tuple[str, str, str]] = {
    ("hypergym/ReentryPitch-v0", case, "vector")
    for case in ("turbulence", "noise", "all", "nonlinear_turbulence")
}
"""Runs whose behaviour was changed on purpose (see the README's version notes): the re-entry
vector env with per-step noise used to draw that noise for all sub-environments from one
generator; it now draws each sub-environment's from its own, as the scalar env does, so that
it equals N scalar envs bit for bit (``tests/test_envs_ltv_vector.py``)."""


@pytest.mark.parametrize(("env_id", "case", "kw"), record.cases(),
                         ids=[f"{e.split('/')[1]}-{c}" for e, c, _ in record.cases()])
@pytest.mark.parametrize("kind", ["scalar", "vector"])
def test_reference_rollout_is_reproduced_bit_for_bit(env_id, case, kw, kind):
    if (env_id, case, kind) in CHANGED:
        pytest.skip("intended change of behaviour; covered by the vector-equals-scalar tests")
    run = record.scalar_run if kind == "scalar" else record.vector_run
    got = run(env_id, kw)
    for field, value in got.items():
        ref = REFERENCE[f"{env_id}|{case}|{kind}|{field}"]
        assert value.shape == ref.shape, field
        assert value.dtype == ref.dtype, field
        np.testing.assert_array_equal(value, ref, err_msg=f"{field} differs", strict=True)
        # and bit for bit, so that a -0.0 for 0.0 or a different NaN would fail as well
        assert value.tobytes() == ref.tobytes(), f"{field} differs in its bits"
