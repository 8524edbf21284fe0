"""Vector GMS (`solve_linear(A=...)`): x' = A(t) x against expm, solve_ivp and identities."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from controllers.gms import eigensystem, solve_linear

EPS = np.finfo(float).eps
S0 = np.array([[1.0, 0.2, -0.1, 0.3], [0.1, 1.0, 0.25, -0.2], [-0.3, 0.1, 1.0, 0.15],
               [0.2, -0.25, 0.1, 1.0]])
S0_INV = np.linalg.inv(S0)


def norm_envelope(sol):
    return np.linalg.norm(sol.contributions, axis=2).sum(axis=1)


def slow_matrices(tau):
    """S0 Q(tau) B(tau) Q(tau)^T S0^-1: eigenvalues -s +- i o1, -s +- i o2, rotating vectors."""
    tau = np.atleast_1d(tau)
    s, o1, o2 = 0.005 * (1 + tau), 1.5 + 0.4 * np.sin(tau), 0.6 + 0.2 * tau
    a, b = 0.6 * tau, 0.4 * tau
    blk = np.zeros((tau.size, 4, 4))
    blk[:, range(4), range(4)] = -s[:, None]
    blk[:, 0, 1], blk[:, 1, 0], blk[:, 2, 3], blk[:, 3, 2] = o1, -o1, o2, -o2
    q = np.zeros((tau.size, 4, 4))
    q[:, 0, 0] = q[:, 2, 2] = np.cos(a)
    q[:, 0, 2], q[:, 2, 0] = -np.sin(a), np.sin(a)
    q[:, 1, 1] = q[:, 3, 3] = np.cos(b)
    q[:, 1, 3], q[:, 3, 1] = -np.sin(b), np.sin(b)
    return S0 @ q @ blk @ np.swapaxes(q, 1, 2) @ S0_INV


def slow_rhs(eps):
    """The same A(eps t) x with scalar arithmetic (solve_ivp calls it ~1e5 times)."""

    def f(t, y):
        tau = eps * t
        s, o1, o2 = 0.005 * (1 + tau), 1.5 + 0.4 * math.sin(tau), 0.6 + 0.2 * tau
        ca, sa, cb, sb = (math.cos(0.6 * tau), math.sin(0.6 * tau), math.cos(0.4 * tau),
                          math.sin(0.4 * tau))
        z = S0_INV @ y
        z0, z2 = ca * z[0] + sa * z[2], -sa * z[0] + ca * z[2]
        z1, z3 = cb * z[1] + sb * z[3], -sb * z[1] + cb * z[3]
        b0, b1 = -s * z0 + o1 * z1, -o1 * z0 - s * z1
        b2, b3 = -s * z2 + o2 * z3, -o2 * z2 - s * z3
        return S0 @ np.array([ca * b0 - sa * b2, cb * b1 - sb * b3, sa * b0 + ca * b2,
                              sb * b1 + cb * b3])

    return f


def test_constant_matrix_equals_matrix_exponential():
    t = np.linspace(0.0, 10.0, 1001)
    blk = np.zeros((4, 4))
    blk[:2, :2] = [[-0.1, 2.0], [-2.0, -0.1]]
    blk[2:, 2:] = [[-0.3, 0.0], [0.0, -0.05]]  # a complex pair and two real eigenvalues
    a = S0 @ blk @ S0_INV
    x0 = np.array([1.0, -0.5, 0.2, 0.3])
    sol = solve_linear(t, A=np.repeat(a[None], t.size, axis=0), x0=x0)
    exact = np.array([expm(a * s) @ x0 for s in t])
    err = np.max(np.linalg.norm(sol.total - exact, axis=1) / norm_envelope(sol))
    # A' = 0 exactly, so c_j is constant and x = V exp(Lambda t) V^-1 x0: rounding only, from
    # the eigenvectors (cond kappa(V)), the phases (max|lambda| T) and the cumulative Simpson
    # sum (sqrt(N)). Measured 1.2e-14.
    kappa = np.linalg.cond(sol.eigenvectors[0])
    assert err <= 10.0 * EPS * kappa * np.sqrt(t.size) * (1.0 + 2.0 * t[-1])
    np.testing.assert_allclose(sol.fast, sol.total, rtol=0, atol=1e-12)
    assert sol.valid.all() and sol.warnings == () and sol.kind == "vector"
    np.testing.assert_allclose(sol.slow, 1.0, rtol=0, atol=1e-14)  # eigenvector rounding


def test_eigensystem_identities_and_gauge():
    t = np.linspace(0.0, 50.0, 1001)
    a = slow_matrices(0.02 * t)
    eig = eigensystem(t, a)
    v, w, lam = eig.right, eig.left, eig.eigenvalues
    np.testing.assert_allclose(a @ v, v * lam[:, None, :], atol=1e-12)
    np.testing.assert_allclose(w @ v, np.broadcast_to(np.eye(4), v.shape), atol=1e-12)
    u = v[0] / np.linalg.norm(v[0], axis=0)
    np.testing.assert_allclose(np.einsum("rj,irj->ij", u.conj(), v), 1.0, atol=1e-12)
    # Continuous branches: exact eigenvalues -s +- i o1, -s +- i o2 in the initial order.
    tau = 0.02 * t
    s, o1, o2 = 0.005 * (1 + tau), 1.5 + 0.4 * np.sin(tau), 0.6 + 0.2 * tau
    exact = np.stack([-s + 1j * o1, -s - 1j * o1, -s + 1j * o2, -s - 1j * o2], axis=1)
    np.testing.assert_allclose(lam, exact, atol=1e-12)
    # The analytic first-order formula w_j^T v_j' = -sum_{l != j} (w_l^T A' v_j) u_j^H v_l /
    # (lambda_j - lambda_l) of the reference gauge against the differenced eigenvectors.
    dv = np.gradient(v, t, axis=0)
    da = np.gradient(a, t, axis=0)
    fd = np.einsum("ijr,irj->ij", w, dv)
    g = w @ da @ v  # g[l, j] = w_l^T A' v_j
    gap = lam[:, None, :] - lam[:, :, None]  # lambda_j - lambda_l
    gap[:, range(4), range(4)] = 1.0
    beta = g / gap
    beta[:, range(4), range(4)] = 0.0
    uv = np.einsum("rj,irl->ijl", u.conj(), v)  # u_j^H v_l
    analytic = -np.einsum("ilj,ijl->ij", beta, uv)
    # Both are second-order differences of smooth data: agree to O(h^2) ~ 1e-6 of |alpha|.
    assert np.max(np.abs(fd - analytic)[5:-5]) < 1e-5 * np.max(np.abs(analytic))


def test_vector_error_falls_like_eps():
    x0 = np.array([1.0, -0.5, 0.3, 0.2])
    epss = np.array([1e-1, 1e-2, 1e-3])
    errors, fast_errors = [], []
    for eps in epss:
        t = np.linspace(0.0, 1.0 / eps, 2001)
        sol = solve_linear(t, A=slow_matrices(eps * t), x0=x0)
        assert sol.valid.all() and sol.warnings == ()
        ref = solve_ivp(slow_rhs(eps), (t[0], t[-1]), x0, method="DOP853", rtol=1e-12,
                        atol=1e-16, t_eval=t)
        env = norm_envelope(sol)
        errors.append(np.max(np.linalg.norm(sol.total - ref.y.T, axis=1) / env))
        fast_errors.append(np.max(np.linalg.norm(sol.fast - ref.y.T, axis=1) / env))
    slope = np.polyfit(np.log(epss), np.log(errors), 1)[0]
    # Measured 6.7e-2, 7.0e-3, 6.9e-4 (0.67-0.70 eps); slope 0.99. Fast alone: 0.19-0.20.
    assert 0.9 < slope < 1.1
    assert np.all(np.array(errors) < 0.8 * epss)
    assert min(fast_errors) > 0.1


def test_gauge_does_not_change_the_solution():
    eps = 1e-2
    t = np.linspace(0.0, 1.0 / eps, 801)
    a, x0 = slow_matrices(eps * t), np.array([0.3, 1.0, -0.2, 0.5])
    ref = solve_linear(t, A=a, x0=x0)
    tr = solve_linear(t, A=a, x0=x0, gauge="transport")
    np.testing.assert_allclose(tr.total, ref.total, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(tr.slow, 1.0)
    assert tr.gauge == "transport" and ref.gauge == "reference"
    # transport gauge: w_j^T v_j' = 0 (to the O(h^2) of the differencing)
    dv = np.gradient(tr.eigenvectors, t, axis=0)
    drift = np.abs(np.einsum("ijr,irj->ij", tr.left_eigenvectors, dv))[2:-2]
    assert drift.max() < 1e-5 * np.max(np.abs(np.gradient(ref.eigenvectors, t, axis=0)))


def test_companion_matrix_gives_the_scalar_slow_factor():
    # For the companion matrix of P the vector formula c_j'/c_j = -w_j^T v_j' equals the
    # scalar A_j'/A_j = -P''(k_j) k_j' / (2 P'(k_j)) identically (w_j^T dv/dk = P''/(2P')).
    # The vector gauge differs, so compare the gauge-free y-component c_j (v_j)_0.
    eps = 1e-2
    t = np.linspace(0.0, 1.0 / eps, 1001)
    tau = eps * t
    w = np.array([np.ones_like(tau), 0.1 + 0 * tau, 5.0 + tau, 0.3 * tau, 1.0 + 0.5 * tau])
    comp = np.zeros((t.size, 4, 4))
    comp[:, range(3), range(1, 4)] = 1.0
    comp[:, 3, :] = -w[:0:-1].T
    x0 = np.array([1.0, 0.0, 0.0, 0.0])
    scalar = solve_linear(t, coefficients=w, x0=x0)
    vector = solve_linear(t, A=comp, x0=x0)
    np.testing.assert_allclose(vector.clocks, scalar.clocks, rtol=1e-12)
    a_ratio = scalar.slow / scalar.slow[0]
    y_comp = vector.slow * vector.eigenvectors[:, 0, :]
    c_ratio = y_comp / y_comp[0]
    # Different second-order differences (of w vs of v), both O(h^2).
    assert np.max(np.abs(a_ratio - c_ratio) / np.abs(a_ratio)) < 1e-7  # measured 2.6e-9
    # The totals differ at O(eps): the vector fit is zeroth order in the derivatives.
    assert np.max(np.abs(vector.total[:, 0] - scalar.total)) < 0.1 * np.max(np.abs(scalar.total))


def test_bad_vector_input():
    t = np.linspace(0.0, 1.0, 11)
    a = np.repeat(np.array([[0.0, 1.0], [-4.0, -0.1]])[None], 11, axis=0)
    with pytest.raises(ValueError, match=r"A must have shape \(N, n, n\) with N = 11"):
        solve_linear(t, A=a[:5], x0=[1.0, 0.0])
    with pytest.raises(ValueError, match=r"A must have shape"):
        solve_linear(t, A=np.zeros((11, 2, 3)), x0=[1.0, 0.0])
    bad = a.copy()
    bad[7, 1, 0] = np.nan
    with pytest.raises(ValueError, match=r"A\[7, 1, 0\] = nan at t=0.7"):
        solve_linear(t, A=bad, x0=[1.0, 0.0])
    with pytest.raises(ValueError, match="A must be real"):
        solve_linear(t, A=a + 1j, x0=[1.0, 0.0])
    with pytest.raises(ValueError, match=r"x0 must have shape \(2,\)"):
        solve_linear(t, A=a, x0=[1.0])
    with pytest.raises(ValueError, match="gauge must be one of"):
        solve_linear(t, A=a, x0=[1.0, 0.0], gauge="parallel")
    with pytest.raises(ValueError, match=r"t must be strictly increasing"):
        solve_linear(t[::-1], A=a, x0=[1.0, 0.0])
    sol = solve_linear(t, A=lambda s: np.repeat(a[:1], s.size, axis=0), x0=[1.0, 0.0])
    assert sol.total.shape == (11, 2)
