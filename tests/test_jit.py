"""The controllers' compiled kernels (controllers.jit) against the numpy code, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from controllers import jit
from controllers.design import lqr
from controllers.policies import _pitch_actions

pytestmark = pytest.mark.skipif(not jit.ENABLED, reason="numba is not installed (or disabled)")


def _both(monkeypatch, f):
    out = f()
    with monkeypatch.context() as m:
        m.setattr(jit, "ENABLED", False)
        ref = f()
    return out, ref


@pytest.mark.parametrize("M", [1, 20])
def test_the_compiled_riccati_recursion_is_the_numpy_one_bit_for_bit(M, monkeypatch):
    """Random plants near the identity (M = 1 takes the numpy code's Python-float path, more
    plants its arrays), over 3,000 steps: every P and K equal in every bit."""
    rng = np.random.default_rng(M)
    N = 3_000
    Phi = np.eye(2) + 0.01 * rng.standard_normal((M, N, 2, 2))
    Gam = 0.05 * rng.standard_normal((M, N, 2, 1))
    Q, R = np.diag([3.0, 0.5]) + 0.2, np.array([[0.7]])

    def solve():
        return lqr.discrete_tvlqr_stack(Phi, Gam, Q, R, 0.01, Q_f=Q * 0.01, t0=2.0)

    ours, ref = _both(monkeypatch, solve)
    for a, b in zip(ours, ref, strict=True):
        assert a.K.tobytes() == b.K.tobytes() and a.P.tobytes() == b.P.tobytes()
        assert np.abs(a.K).max() > 0


def test_the_compiled_pitch_law_is_the_numpy_one_bit_for_bit(monkeypatch):
    """Commands inside the range, saturated both ways, a NaN observation and signed zeros."""
    rng = np.random.default_rng(5)
    K = rng.normal(0.0, 2.0, (64, 2))
    obs = rng.normal(0.0, 3.0, (64, 5)).astype(np.float32)
    obs[0, 0] = np.nan
    obs[1, :2] = 0.0
    K[2] = 0.0
    obs[3, :2] = -0.0
    ours, ref = _both(monkeypatch, lambda: _pitch_actions(K, obs, 0.35))
    assert ours.dtype == ref.dtype == np.float32 and ours.shape == (64, 1)
    assert ours.tobytes() == ref.tobytes()
    assert np.isnan(ours[0, 0]) and (np.abs(ours[4:]) == 1.0).any()
