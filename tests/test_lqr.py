"""Time-varying LQR against python-control's LQR and against perturbed gains."""

import control
import numpy as np
import pytest
from scipy.linalg import expm

from controllers.design import continuous_tvlqr, discrete_tvlqr, discrete_tvlqr_stack


def _zoh(A, B, dt):
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = A, B
    E = expm(M * dt)
    return E[:n, :n], E[:n, n:]


def _ltv(t):
    A = np.array([[-0.2, 1.0], [-(1.0 + 0.5 * np.sin(0.01 * t)), -0.1]])
    B = np.array([[0.0], [0.5 + 0.2 * np.cos(0.02 * t)]])
    return A, B


Q, R, DT = np.diag([4.0, 1.0]), np.array([[0.5]]), 0.1


def test_far_from_horizon_equals_dlqr_and_lqr():
    A, B = _ltv(0.0)
    A[1, 0] = -1.0
    B[1, 0] = 0.5
    F, G = _zoh(A, B, DT)
    N = 2000
    sol = discrete_tvlqr(np.repeat(F[None], N, 0), np.repeat(G[None], N, 0), Q, R, DT)
    K_inf, P_inf, _ = control.dlqr(F, G, Q * DT, R * DT)
    np.testing.assert_allclose(sol.K[0], K_inf, rtol=1e-9)
    np.testing.assert_allclose(sol.P[0], P_inf, rtol=1e-9)
    cont = continuous_tvlqr(lambda t: A, lambda t: B, Q, R, np.linspace(0, 200, 401))
    K_c, _, _ = control.lqr(A, B, Q, R)
    np.testing.assert_allclose(cont.K[0], K_c, rtol=1e-6)
    # the sampled optimum tends to the continuous one as dt -> 0: O(dt) here
    assert np.max(np.abs(sol.K[0] - K_c)) < 0.1 * np.max(np.abs(K_c))


def test_no_other_gain_sequence_does_better():
    N = 600
    ts = DT * np.arange(N)
    mats = [_zoh(*_ltv(t + DT / 2), DT) for t in ts]
    Phi, Gam = np.stack([m[0] for m in mats]), np.stack([m[1] for m in mats])
    sol = discrete_tvlqr(Phi, Gam, Q, R, DT)
    x0 = np.array([1.0, -0.5])

    def cost(K):
        x, J = x0.copy(), 0.0
        for k in range(N):
            u = -K[k] @ x
            J += DT * (x @ Q @ x + u @ R @ u)
            x = Phi[k] @ x + Gam[k] @ u
        return J

    J_opt = cost(sol.K)
    assert J_opt == pytest.approx(sol.cost(x0), rel=1e-10)
    rng = np.random.default_rng(0)
    for _ in range(20):
        assert cost(sol.K * (1 + 0.2 * rng.standard_normal(sol.K.shape))) > J_opt
    frozen = np.repeat(sol.K[:1], N, 0)
    assert cost(frozen) > J_opt


def test_bad_weights():
    F, G = _zoh(*_ltv(0.0), DT)
    with pytest.raises(ValueError, match="positive definite"):
        discrete_tvlqr(F[None], G[None], Q, np.array([[0.0]]), DT)
    with pytest.raises(ValueError, match="Q must be"):
        discrete_tvlqr(F[None], G[None], np.eye(3), R, DT)
    with pytest.raises(ValueError, match="dt"):
        discrete_tvlqr(F[None], G[None], Q, R, -1.0)


def test_two_state_fast_path_equals_general_recursion():
    rng = np.random.default_rng(3)
    N = 50
    Phi = np.eye(2) + 0.05 * rng.standard_normal((N, 2, 2))
    Gam = 0.1 * rng.standard_normal((N, 2, 1))
    fast = discrete_tvlqr(Phi, Gam, Q, R, DT, Q_f=Q * DT)
    # the general loop, via a 3-state embedding with a decoupled third state
    Phi3 = np.zeros((N, 3, 3))
    Phi3[:, :2, :2], Phi3[:, 2, 2] = Phi, 0.5
    Gam3 = np.zeros((N, 3, 1))
    Gam3[:, :2] = Gam
    Q3, Qf3 = np.zeros((3, 3)), np.zeros((3, 3))
    Q3[:2, :2], Qf3[:2, :2] = Q, Q * DT
    general = discrete_tvlqr(Phi3, Gam3, Q3, R, DT, Q_f=Qf3)
    np.testing.assert_allclose(fast.K, general.K[:, :, :2], rtol=1e-11, atol=1e-14)
    np.testing.assert_allclose(fast.P, general.P[:, :2, :2], rtol=1e-11, atol=1e-14)


@pytest.mark.parametrize(("n", "m"), [(2, 1), (4, 2), (5, 1)])
def test_a_stack_of_plants_gives_each_single_solution_bit_for_bit(n, m):
    """Seven random plants of 40 steps, solved together and one by one (the 2x1 recursion on
    arrays of entries against floats; the general one on stacked matrices)."""
    rng = np.random.default_rng(n + 10 * m)
    M, N = 7, 40
    Phi = np.eye(n) + 0.05 * rng.standard_normal((M, N, n, n))
    Gam = 0.1 * rng.standard_normal((M, N, n, m))
    Qn, Rm = np.diag(rng.uniform(0.5, 2.0, n)), np.diag(rng.uniform(0.5, 2.0, m))
    stack = discrete_tvlqr_stack(Phi, Gam, Qn, Rm, DT, Q_f=Qn * DT, t0=2.0)
    assert len(stack) == M
    for i, sol in enumerate(stack):
        single = discrete_tvlqr(Phi[i], Gam[i], Qn, Rm, DT, Q_f=Qn * DT, t0=2.0)
        for field in ("t", "K", "P"):
            np.testing.assert_array_equal(getattr(sol, field), getattr(single, field))
    assert not np.array_equal(stack[0].K, stack[1].K)  # the plants differ


def test_a_bad_stack_is_named():
    F, G = np.eye(2)[None, None], np.ones((1, 1, 2, 1))
    with pytest.raises(ValueError, match=r"Phi must be \(M, N, n, n\) and Gamma \(M, N, n, m\)"):
        discrete_tvlqr_stack(F[0], G[0], Q, R, DT)
    with pytest.raises(ValueError, match=r"got \(1, 1, 2, 2\), \(1, 2, 2, 1\)"):
        discrete_tvlqr_stack(F, np.ones((1, 2, 2, 1)), Q, R, DT)
    with pytest.raises(ValueError, match="dt"):
        discrete_tvlqr_stack(F, G, Q, R, float("nan"))
