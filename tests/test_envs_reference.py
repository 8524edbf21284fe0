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

KEY = record.machine_key()
EXACT = record.reference_path(KEY).exists()
"""Whether this kind of machine has its own file: bit for bit against it, else to
``record.TOLERANCE`` against the first (see the recording script's docstring)."""
FIRST = np.load(record.reference_path("avx512"))
REFERENCE = np.load(record.reference_path(KEY)) if EXACT else FIRST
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
    if record.added_since_first(env_id, case) and f"{env_id}|{case}|{kind}|obs" not in REFERENCE:
        pytest.skip("added after the first file: pinned in the AVX2 file only")
    if (env_id, case, kind) in CHANGED and REFERENCE is FIRST:
        pytest.skip("intended change of behaviour; covered by the vector-equals-scalar tests")
    run = record.scalar_run if kind == "scalar" else record.vector_run
    got = run(env_id, kw)
    for field, value in got.items():
        record.assert_matches(value, REFERENCE[f"{env_id}|{case}|{kind}|{field}"], field,
                              record.exact_for(REFERENCE, env_id, EXACT))


@pytest.mark.parametrize(("env_id", "case", "kw"), record.cases(),
                         ids=[f"{e.split('/')[1]}-{c}" for e, c, _ in record.cases()])
@pytest.mark.parametrize("kind", ["scalar", "vector"])
def test_the_references_of_every_machine_kind_agree(env_id, case, kw, kind):
    # each later file is the first one's behaviour, replayed on another kind of machine
    if (env_id, case, kind) in CHANGED:
        pytest.skip("intended change of behaviour after the first file")
    if record.added_since_first(env_id, case):
        pytest.skip("added after the first file: nothing to agree with")
    for key in ("avx2", "baseline"):
        path = record.reference_path(key)
        if path.exists():
            other = np.load(path)
            for field in ("obs", "reward", "terminated", "truncated", "state"):
                name = f"{env_id}|{case}|{kind}|{field}"
                record.assert_matches(other[name], FIRST[name], f"{key}: {name}", exact=False)
