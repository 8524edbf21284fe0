"""Order-n scalar GMS (`solve_linear(coefficients=...)`) against exact and independent answers.

References: the matrix exponential of the companion matrix (constant coefficients); two exact
time-varying fourth-order operators, checked by substitution with finite differences and by
solve_ivp: a product of two Euler factors (solutions t^r) and an operator built from a known
fundamental set exp(int k_j); scipy solve_ivp (rtol 1e-12) for the eps-convergence rate.

Errors are relative to the GMS envelope sum_j |c_j A_j exp(int k_j)| at each time (the modulus
of the modal sum without cancellation), so that decaying and beating solutions are judged fairly.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from controllers.gms import gms_slow_factor, solve_linear

EPS = np.finfo(float).eps
# Stirling numbers of the second kind S(m, i): theta^m = sum_i S(m, i) t^i D^i, theta = t D.
STIRLING2 = {(0, 0): 1, (1, 1): 1, (2, 1): 1, (2, 2): 1, (3, 1): 1, (3, 2): 3, (3, 3): 1,
             (4, 1): 1, (4, 2): 7, (4, 3): 6, (4, 4): 1}
FD4 = np.array([-1 / 6, 2, -13 / 2, 28 / 3, -13 / 2, 2, -1 / 6])  # 4th derivative, O(h^4)
FD3 = np.array([1 / 8, -1, 13 / 8, 0, -13 / 8, 1, -1 / 8])
FD2 = np.array([1 / 90, -3 / 20, 3 / 2, -49 / 18, 3 / 2, -3 / 20, 1 / 90])
FD1 = np.array([-1 / 60, 3 / 20, -3 / 4, 0, 3 / 4, -3 / 20, 1 / 60])


def companion(w):
    n = len(w) - 1
    c = np.zeros((n, n))
    c[:-1, 1:] = np.eye(n - 1)
    c[-1, :] = -np.asarray(w[::-1][:-1]) / w[0]
    return c


def envelope(sol):
    return np.abs(sol.contributions).sum(axis=1)


def fd_residual(y, coefficients, t, h):
    """max |sum_i w_i y^(i)| / sum_i |w_i y^(i)| with y^(i) from 7-point central differences."""
    s = np.arange(-3, 4) * h
    vals = np.array([y(t + d) for d in s])  # (7, M)
    derivs = [vals[3], FD1 @ vals / h, FD2 @ vals / h**2, FD3 @ vals / h**3, FD4 @ vals / h**4]
    w = coefficients(t)  # descending, (5, M)
    terms = np.array([w[4 - i] * derivs[i] for i in range(5)])
    return np.max(np.abs(terms.sum(axis=0)) / np.abs(terms).sum(axis=0))


@pytest.mark.parametrize(
    "roots",
    [
        [-0.1 + 2j, -0.1 - 2j],
        [-0.3, -0.05 + 1.5j, -0.05 - 1.5j],
        [-0.1 + 2j, -0.1 - 2j, -0.02 + 0.5j, -0.02 - 0.5j],
        [-0.5, -0.1 + 3j, -0.1 - 3j, 0.05],
    ],
)
def test_constant_coefficients_equal_matrix_exponential(roots):
    t = np.linspace(0.0, 10.0, 1001)
    w = 1.7 * np.real(np.poly(roots))  # non-monic on purpose
    n = len(roots)
    x0 = 0.3 * np.arange(1, n + 1)
    sol = solve_linear(t, coefficients=np.repeat(w[:, None], t.size, axis=1), x0=x0)
    exact = np.array([(expm(companion(w) * s) @ x0)[0] for s in t])
    err = np.max(np.abs(sol.total - exact) / envelope(sol))
    # With constant coefficients A_j is constant and the fit is the exact Vandermonde one, so
    # only rounding is left: the fit (cond kappa of the Vandermonde matrix), exp of phases up to
    # max|k| T, and the cumulative Simpson sum of the phase (N terms, random-walk sqrt(N)).
    # expm's own error is of the same size. Measured: 1.9e-13, 2.0e-13, 7.6e-15, 2.7e-14.
    kappa = np.linalg.cond(np.vander(np.array(roots), increasing=True).T)
    tol = 10.0 * EPS * kappa * np.sqrt(t.size) * (1.0 + np.max(np.abs(roots)) * t[-1])
    assert err <= tol
    assert sol.valid.all() and sol.warnings == () and not sol.turning_points
    assert sol.kind == "scalar" and sol.eigenvectors is None
    np.testing.assert_allclose(np.sort_complex(sol.clocks[0]), np.sort_complex(roots),
                               rtol=1e-13)


def test_second_order_slow_factor_is_the_theory_one():
    # For n = 2, w2 = 1, the slow factor reduces to theory.md section 2 (gms_slow_factor).
    x = np.linspace(0.0, 3.0, 601)
    w1, w0 = 0.3 + 0.2 * np.sin(x), 4.0 + x**2
    sol = solve_linear(x, coefficients=[np.ones_like(x), w1, w0], x0=[1.0, 0.0])
    j = int(np.argmax(sol.clocks[0].imag))  # the root with k_i > 0, as in clock()
    ref = gms_slow_factor(x, w1, w0)
    np.testing.assert_allclose(sol.slow[:, j], ref, rtol=1e-13)


def euler_product(lam):
    """(theta - r1)(theta - r1*)(theta - r2)(theta - r2*), theta = t d/dt: exact y = t^r."""
    r = lam * np.array([-0.025 + 1j, -0.025 - 1j, -0.05 + 0.4j, -0.05 - 0.4j])
    alpha = np.real(np.poly(r))[::-1]  # ascending powers of theta
    beta = np.zeros(5)
    for (m, i), s in STIRLING2.items():
        beta[i] += alpha[m] * s

    def coefficients(t):
        return np.array([beta[i] * t**i for i in range(4, -1, -1)])

    return r, coefficients


def test_exact_euler_product_fourth_order():
    # L = Q1(theta) Q2(theta): each factor t^2 D^2 + (1 - 2 Re r) t D + |r|^2 is an exactly
    # solvable Euler operator, and the product's solutions are t^r for the four roots. The
    # clocks are k = rho/t (rho roots of sum beta_i rho^i, not r); the slowness
    # |k'|/|dk|^2 ~ 1/|rho| plays the role of eps, so the first-order error falls like 1/lam.
    t = np.linspace(1.0, 2.0, 2001)
    errors = []
    for lam in (40.0, 80.0, 160.0):
        r, coefficients = euler_product(lam)
        x0 = np.array([1.0, 0.0, -0.5 * lam**2, 0.2 * lam**3])
        basis = np.array([[np.prod(rj - np.arange(m)) for rj in r] for m in range(4)])
        c = np.linalg.solve(basis, x0.astype(complex))

        def exact(s, c=c, r=r):
            return np.real((c * np.asarray(s)[:, None] ** r).sum(axis=1))

        # The exact solution is exact: substitute it (finite differences; 1e-7 at h = 0.04/lam).
        assert fd_residual(exact, coefficients, np.linspace(1.1, 1.9, 9), 0.04 / lam) < 1e-6
        sol = solve_linear(t, coefficients=coefficients, x0=x0)
        assert sol.valid.all()
        errors.append(np.max(np.abs(sol.total - exact(t)) / envelope(sol)))
        fast_err = np.max(np.abs(sol.fast - exact(t)) / envelope(sol))
        assert fast_err > 0.3  # without the slow factor it is wrong at O(1)
    # Measured 2.7e-2, 1.4e-2, 7.1e-3: about 1.1 / lam, first order.
    errors = np.array(errors)
    assert np.all(errors * np.array([40.0, 80.0, 160.0]) < 1.2)
    slope = np.polyfit(np.log([40.0, 80.0, 160.0]), np.log(errors), 1)[0]
    assert -1.1 < slope < -0.9


def fundamental_set(tau):
    """k_j(tau), their first three tau-derivatives and Phi_j = int_0^tau k_j (closed form)."""
    z = np.zeros_like(tau)
    s, ds = -0.01 * (1 + tau), -0.01 + z
    o1, do1, d2o1 = 2.0 + tau, 1.0 + z, z
    o2, do2, d2o2 = 0.8 + 0.3 * tau**2, 0.6 * tau, 0.6 + z
    k = np.array([s + 1j * o1, s - 1j * o1, s + 1j * o2, s - 1j * o2])
    k1 = np.array([ds + 1j * do1, ds - 1j * do1, ds + 1j * do2, ds - 1j * do2])
    k2 = np.array([z + 1j * d2o1, z - 1j * d2o1, z + 1j * d2o2, z - 1j * d2o2])
    big_s, big_o1 = -0.01 * (tau + tau**2 / 2), 2 * tau + tau**2 / 2
    big_o2 = 0.8 * tau + 0.1 * tau**3
    phi = np.array([big_s + 1j * big_o1, big_s - 1j * big_o1, big_s + 1j * big_o2,
                    big_s - 1j * big_o2])
    return k, k1, k2, np.zeros_like(k), phi


def log_derivatives(k, k1, k2, k3, eps):
    """y^(m)/y for y = exp(int k dt), m = 0..4 (complete Bell polynomials), d/dt = eps d/dtau."""
    d1, d2, d3 = eps * k1, eps**2 * k2, eps**3 * k3
    return np.array([np.ones_like(k), k, k**2 + d1, k**3 + 3 * k * d1 + d2,
                     k**4 + 6 * k**2 * d1 + 4 * k * d2 + 3 * d1**2 + d3])


def known_kernel_operator(eps):
    """Monic 4th-order operator whose fundamental set is exp(Phi_j(eps t)/eps), exactly."""

    def coefficients(t):
        k, k1, k2, k3, _ = fundamental_set(eps * np.asarray(t))
        b = log_derivatives(k, k1, k2, k3, eps)  # (5, 4, M)
        m = np.moveaxis(b[:4], (0, 1), (-1, -2))  # (M, clock, power)
        w = np.linalg.solve(m, -np.moveaxis(b[4], 0, -1)[..., None])[..., 0]
        assert np.max(np.abs(w.imag)) <= 1e-12 * np.max(np.abs(w))  # conjugate set: real
        w = w.real
        return np.vstack([np.ones(w.shape[0]), w[:, 3], w[:, 2], w[:, 1], w[:, 0]])

    def exact(t, x0):
        """The solution with y^(m)(0) = x0[m], m = 0..3."""
        b0 = log_derivatives(*fundamental_set(np.zeros(1))[:4], eps)[:4, :, 0]
        c = np.linalg.solve(b0, np.asarray(x0, dtype=complex))
        phi = fundamental_set(eps * np.atleast_1d(t))[4]
        return (c[:, None] * np.exp(phi / eps)).sum(axis=0).real

    return coefficients, exact


def test_exact_known_fundamental_set_fourth_order():
    # Liouville-type exact case: the operator is built (pointwise, exactly up to rounding) so
    # that exp(int k_j dt), k_j = -0.01(1+tau) +- i(2+tau), -0.01(1+tau) +- i(0.8+0.3 tau^2),
    # tau = eps t, are its solutions. Equivalently L = L1 L2 with L2 the second-order factor of
    # kernel {y1, y2}. GMS clocks are the roots of P, which differ from k_j at O(eps).
    x0 = [1.0, 0.0, -0.5, 0.2]
    errors = {}
    for eps in (1e-1, 1e-2):
        coefficients, exact = known_kernel_operator(eps)
        probe = np.linspace(5.0, 0.9 / eps, 7)
        def y(s, e=exact):
            return e(s, x0)

        def perturbed(s, c=coefficients):  # w_0 changed by 1e-4 of itself
            return c(s) * np.array([1.0, 1.0, 1.0, 1.0, 1.0 + 1e-4])[:, None]

        # Substitution residual 1.2e-7 / 1.4e-7 (h = 0.02: truncation and rounding balanced);
        # the perturbed operator gives 5e-5, so the check discriminates.
        assert fd_residual(y, coefficients, probe, 2e-2) < 1e-6
        assert fd_residual(y, perturbed, probe, 2e-2) > 1e-5
        t = np.linspace(0.0, 1.0 / eps, 2001)
        sol = solve_linear(t, coefficients=coefficients, x0=x0)
        assert sol.valid.all() and sol.warnings == ()
        errors[eps] = np.max(np.abs(sol.total - exact(t, x0)) / envelope(sol))
        if eps == 1e-2:  # independent check of the exact solution
            ref = solve_ivp(lambda s, y, c=coefficients: companion(c(np.array([s]))[:, 0]) @ y,
                            (t[0], t[-1]), x0, method="DOP853", rtol=1e-12, atol=1e-14,
                            t_eval=t[::20])
            scale = envelope(sol)[::20]
            assert np.max(np.abs(ref.y[0] - exact(t[::20], x0)) / scale) < 1e-9
    # Measured 2.4e-2 and 2.6e-3: 0.24 eps to 0.26 eps.
    assert errors[1e-1] < 0.3 * 1e-1 and errors[1e-2] < 0.3 * 1e-2


def slow_coefficients(tau):
    """(k^2 + 2 s k + s^2 + o1^2)(k^2 + 2 s k + s^2 + o2^2): equal slow damping s(tau)."""
    s = 0.005 * (1.0 + tau)
    o1, o2 = 2.0 + 0.5 * np.sin(tau), 0.8 + 0.3 * tau
    a1, a2, b2 = 2 * s, s**2 + o1**2, s**2 + o2**2
    return np.array([np.ones_like(tau), 2 * a1, a2 + a1**2 + b2, a1 * (a2 + b2), a2 * b2])


def slow_rhs(eps):
    def f(t, y):
        tau = eps * t
        s = 0.005 * (1.0 + tau)
        o1, o2 = 2.0 + 0.5 * math.sin(tau), 0.8 + 0.3 * tau
        a1, a2, b2 = 2 * s, s * s + o1 * o1, s * s + o2 * o2
        w3, w2, w1, w0 = 2 * a1, a2 + a1 * a1 + b2, a1 * (a2 + b2), a2 * b2
        return [y[1], y[2], y[3], -(w3 * y[3] + w2 * y[2] + w1 * y[1] + w0 * y[0])]

    return f


def test_error_falls_like_eps_fourth_order():
    # w_i(eps t) over one slow time unit, t in [0, 1/eps]. First-order GMS: error O(eps).
    # Equal damping of both pairs keeps their relative weight independent of eps.
    x0 = np.array([1.0, 0.0, -0.5, 0.2])
    epss = np.array([1e-1, 1e-2, 1e-3])
    errors, fast_errors = [], []
    for eps in epss:
        t = np.linspace(0.0, 1.0 / eps, 2001)
        sol = solve_linear(t, coefficients=slow_coefficients(eps * t), x0=x0)
        assert sol.valid.all()
        ref = solve_ivp(slow_rhs(eps), (t[0], t[-1]), x0, method="DOP853", rtol=1e-12,
                        atol=1e-16, t_eval=t)
        errors.append(np.max(np.abs(sol.total - ref.y[0]) / envelope(sol)))
        fast_errors.append(np.max(np.abs(sol.fast - ref.y[0]) / envelope(sol)))
    slope = np.polyfit(np.log(epss), np.log(errors), 1)[0]
    # Measured: 2.8e-3, 3.3e-4, 3.5e-5 (0.028-0.035 eps); log-log slope 0.95.
    assert 0.85 < slope < 1.15
    assert np.all(np.array(errors) < 0.05 * epss)
    assert min(fast_errors) > 0.03  # the fast part alone does not converge


def test_bad_input_raises_naming_the_value():
    t = np.linspace(0.0, 1.0, 11)
    ones = np.ones_like(t)
    good = [ones, 0.1 * ones, 4.0 * ones]
    with pytest.raises(ValueError, match="exactly one"):
        solve_linear(t, x0=[1.0, 0.0])
    with pytest.raises(ValueError, match="exactly one"):
        solve_linear(t, coefficients=good, A=np.zeros((11, 2, 2)), x0=[1.0, 0.0])
    with pytest.raises(ValueError, match=r"t must be strictly increasing: t\[3\]"):
        solve_linear(t[[0, 1, 2, 3, 3, 5, 6, 7, 8, 9, 10]], coefficients=good, x0=[1.0, 0.0])
    with pytest.raises(ValueError, match=r"t\[2\] = nan"):
        solve_linear(np.where(np.arange(11) == 2, np.nan, t), coefficients=good, x0=[1, 0])
    with pytest.raises(ValueError, match=r"t must be a 1-D"):
        solve_linear(t[None], coefficients=good, x0=[1.0, 0.0])
    bad = [ones, 0.1 * ones, np.where(np.arange(11) == 4, np.nan, 4.0)]
    with pytest.raises(ValueError, match=r"coefficients\[2\] \(w_0\)\[4\] = nan"):
        solve_linear(t, coefficients=bad, x0=[1.0, 0.0])
    with pytest.raises(ValueError, match=r"coefficients\[1\] \(w_1\) must have the shape"):
        solve_linear(t, coefficients=[ones, ones[:5], ones], x0=[1.0, 0.0])
    with pytest.raises(ValueError, match=r"shape \(n\+1, N\)"):
        solve_linear(t, coefficients=np.ones((3, 11, 1)), x0=[1.0, 0.0])
    with pytest.raises(ValueError, match="n\\+1 >= 2"):
        solve_linear(t, coefficients=[ones], x0=[])
    with pytest.raises(ValueError, match=r"x0 must have shape \(2,\)"):
        solve_linear(t, coefficients=good, x0=[1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"x0\[1\] = inf"):
        solve_linear(t, coefficients=good, x0=[1.0, np.inf])
    with pytest.raises(ValueError, match="x0 is required"):
        solve_linear(t, coefficients=good)
    with pytest.raises(ValueError, match="leading coefficient w_2"):
        solve_linear(t, coefficients=[t - 0.5, ones, ones], x0=[1.0, 0.0])
    with pytest.raises(ValueError, match="rho_max must be positive"):
        solve_linear(t, coefficients=good, x0=[1.0, 0.0], rho_max=0.0)
    with pytest.raises(ValueError, match="system must be one of"):
        solve_linear(t, coefficients=good, x0=[1.0, 0.0], system="vertical")
    with pytest.raises(ValueError, match="coincide at t"):  # double root at t[0]
        solve_linear(t, coefficients=[ones, 2.0 * ones, ones + t], x0=[1.0, 0.0])


def test_callable_coefficients_and_first_order_equation():
    # n = 1: y' = -(w0/w1) y is solved exactly by exp(int k) (A is constant).
    t = np.linspace(0.0, 2.0, 401)
    sol = solve_linear(t, coefficients=[lambda s: 1.0 + s, lambda s: 0.5 + 0 * s], x0=[2.0])
    exact = 2.0 * (1.0 + t) ** -0.5
    np.testing.assert_allclose(sol.total, exact, rtol=1e-9)
    assert sol.labels == ("mode 0",)
    np.testing.assert_allclose(sol.mode("mode 0"), sol.total)
