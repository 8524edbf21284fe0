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
"""Whether this kind of machine has its own file: bit for bit against it, else to TOLERANCE
against the first (see the recording script's docstring)."""
FIRST = np.load(record.reference_path("avx512"))
REFERENCE = np.load(record.reference_path(KEY)) if EXACT else FIRST
TOLERANCE = 1e-4
"""Elsewhere, the largest difference allowed, relative to the larger of each value and a
thousandth of its series' largest magnitude. Between the AVX-512 and the AVX2 machines the
rollouts differ by up to 2.4e-5 of that (the randomised re-entry vector run, where the
re-entry profile's last-bit differences grow through the diverging part of the run); a change
of behaviour moves them by far more."""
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
    if (env_id, case, kind) in CHANGED and REFERENCE is FIRST:
        pytest.skip("intended change of behaviour; covered by the vector-equals-scalar tests")
    run = record.scalar_run if kind == "scalar" else record.vector_run
    got = run(env_id, kw)
    for field, value in got.items():
        ref = REFERENCE[f"{env_id}|{case}|{kind}|{field}"]
        assert value.shape == ref.shape, field
        assert value.dtype == ref.dtype, field
        if EXACT:
            np.testing.assert_array_equal(value, ref, err_msg=f"{field} differs", strict=True)
            # and bit for bit, so that a -0.0 for 0.0 or a different NaN would fail as well
            assert value.tobytes() == ref.tobytes(), f"{field} differs in its bits"
        else:
            _assert_close(value, ref, field)


def _assert_close(value: np.ndarray, ref: np.ndarray, field: str) -> None:
    """``value`` equals ``ref`` to TOLERANCE (flags exactly)."""
    if ref.dtype == bool:
        np.testing.assert_array_equal(value, ref, err_msg=f"{field} differs", strict=True)
        return
    v, r = value.astype(np.float64), ref.astype(np.float64)
    floor = 1e-3 * np.abs(r).max()
    relative = np.abs(v - r) / np.maximum(np.abs(r), floor) if floor > 0 else np.abs(v - r)
    assert relative.max() <= TOLERANCE, f"{field} differs by {relative.max():.3g} (relative)"


@pytest.mark.parametrize(("env_id", "case", "kw"), record.cases(),
                         ids=[f"{e.split('/')[1]}-{c}" for e, c, _ in record.cases()])
@pytest.mark.parametrize("kind", ["scalar", "vector"])
def test_the_references_of_every_machine_kind_agree(env_id, case, kw, kind):
    # each later file is the first one's behaviour, replayed on another kind of machine
    if (env_id, case, kind) in CHANGED:
        pytest.skip("intended change of behaviour after the first file")
    for key in ("avx2", "baseline"):
        path = record.reference_path(key)
        if path.exists():
            other = np.load(path)
            for field in ("obs", "reward", "terminated", "truncated", "state"):
                name = f"{env_id}|{case}|{kind}|{field}"
                assert other[name].shape == FIRST[name].shape, (key, name)
                _assert_close(other[name], FIRST[name], f"{key}: {name}")
