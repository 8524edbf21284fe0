"""The n-state ZOH core against independent answers: quadrature, solve_ivp, batching."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad_vec, solve_ivp
from scipy.linalg import expm

from hypergym.envs.ltv_core import CHUNK, LazyTransitions, transition_table, zoh
from hypergym.models.minor_circle import minor_circle_ltv
from hypergym.trajectories import cached_profile


@pytest.fixture(scope="module")
def ltv():
    return minor_circle_ltv(cached_profile(0.5, 1e-3, None))


def test_zoh_equals_exponential_and_quadrature():
    rng = np.random.default_rng(0)
    A = rng.normal(size=(3, 4, 4))
    G = rng.normal(size=(3, 4, 5))
    Phi, Gamma = zoh(A, G, 0.3)
    for a, g, ph, ga in zip(A, G, Phi, Gamma, strict=True):
        np.testing.assert_allclose(ph, expm(0.3 * a), rtol=1e-13, atol=1e-14)
        integral, _ = quad_vec(lambda s, a=a: expm(s * a), 0.0, 0.3, epsabs=1e-14)
        # quadrature of the exponential: ~1e-13 of the entries
        np.testing.assert_allclose(ga, integral @ g, rtol=1e-10, atol=1e-12)


def test_zoh_rejects_bad_input():
    with pytest.raises(ValueError, match="dt"):
        zoh(np.eye(2)[None], np.ones((1, 2, 1)), -1.0)
    with pytest.raises(ValueError, match="finite"):
        zoh(np.full((1, 2, 2), np.nan), np.ones((1, 2, 1)), 0.1)
    with pytest.raises(ValueError, match=r"\(\.\.\., n, n\)"):
        zoh(np.ones((1, 2, 3)), np.ones((1, 2, 1)), 0.1)


def test_lazy_chunks_are_the_table_whatever_the_order(ltv):
    def model(t):
        A, B = ltv.matrices(t, "lat")
        return A, B, None

    n = 3 * CHUNK + 5
    full = transition_table(*model(0.05 * (np.arange(n) + 0.5)), 0.05)
    lazy = LazyTransitions(model, 0.0, 0.05, n)
    for k in (2 * CHUNK + 3, 7, n - 1, CHUNK):  # chunks computed out of order
        row = lazy.row(k)
        np.testing.assert_array_equal(row[:, :4], full.Phi[k])
        np.testing.assert_array_equal(row[:, 4:], full.Gamma[k])
    tab = lazy.table()
    np.testing.assert_array_equal(tab.Phi, full.Phi)
    np.testing.assert_array_equal(tab.Gamma, full.Gamma)
    assert tab.n_inputs == 2 and tab.n_steps == n


@pytest.mark.parametrize("loop", ["long", "lat"])
def test_ltv_zoh_matches_solve_ivp_to_second_order(ltv, loop):
    """Stepping the midpoint ZOH along the minor circle against an accurate LTV solution with
    the same held input: the error is the coefficient variation within a step, O(dt^2)."""
    T = 10.0
    x0 = np.array([1.0, 0.01, 0.005, 0.01]) if loop == "long" else np.array(
        [0.01, 0.01, 0.005, 0.01])
    scale = np.array([0.01, 1.0, 1.0, 1.0]) if loop == "long" else np.ones(4)  # m/s vs rad
    errors = []
    for dt in (0.2, 0.1):
        n = round(T / dt)
        tm = dt * (np.arange(n) + 0.5)
        A, B = ltv.matrices(tm, loop)
        u = 0.01 * np.sin(0.3 * dt * np.arange(n))  # held on the first input of the loop
        tab = transition_table(A, B[:, :, 1:2] if loop == "long" else B[:, :, :1], None, dt)
        x = x0.copy()
        for k in range(n):
            x = tab.Phi[k] @ x + tab.Gamma[k][:, 0] * u[k]

        def rhs(t, y, dt=dt, u=u, n=n):
            Ak, Bk = ltv.matrices(t, loop)
            k = min(int(t / dt), n - 1)
            return Ak @ y + Bk[:, 1 if loop == "long" else 0] * u[k]

        ref = x0.copy()
        for k in range(n):  # integrate step by step so the held input is exact
            ref = solve_ivp(rhs, (k * dt, (k + 1) * dt), ref, rtol=1e-11, atol=1e-14).y[:, -1]
        errors.append(np.linalg.norm((x - ref) * scale) / np.linalg.norm(ref * scale))
    assert errors[1] < 1e-4
    # halving dt divides the error by about 4 (3 to 5 allows for the higher-order terms)
    assert 3.0 < errors[0] / errors[1] < 5.0
