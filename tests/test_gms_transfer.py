"""Dominant (GMS) transfer functions: LTI recovery, first-order correction, cascades, inputs.

The LTV reference is the ODE itself, sum a_i(t) y^(i) = sum b_j(t) u^(j), integrated by
``solve_ivp`` (DOP853, rtol 1e-11). With real coefficients the response to u = sin(w t) is the
imaginary part of the response to u = e^{jwt}, so the exact instantaneous amplitude and phase
of the simulated steady state is the complex envelope y(t) e^{-jwt}: no window fitting (whose
own bias would be O(eps)) is needed.
"""

from math import factorial

import control
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from controllers.gms import GMSTransferFunction, dominant_tf, series_frequency_response
from controllers.gms.transfer_response import poly_derivative_rows, poly_values

# ----------------------------------------------------------------------------------------
# 1. LTI recovery (property-based)


@st.composite
def stable_systems(draw):
    """Stable, well-conditioned (num, den) with num degree < den degree <= 4.

    Poles: real in [-3, -0.2] or complex pairs with real part in [-2, -0.2] and imaginary part
    in [0.3, 2.5], pairwise at least 0.25 apart; leading coefficient in [0.5, 2].
    """
    n = draw(st.integers(1, 4))
    poles: list[complex] = []
    while len(poles) < n:
        if n - len(poles) >= 2 and draw(st.booleans()):
            re, im = draw(st.floats(-2.0, -0.2)), draw(st.floats(0.3, 2.5))
            poles += [complex(re, im), complex(re, -im)]
        else:
            poles.append(complex(draw(st.floats(-3.0, -0.2)), 0.0))
    gaps = [abs(p - q) for i, p in enumerate(poles) for q in poles[i + 1:]]
    assume(not gaps or min(gaps) >= 0.25)
    den = draw(st.floats(0.5, 2.0)) * np.real(np.poly(poles))
    m = draw(st.integers(0, n - 1))
    num = np.array([draw(st.floats(-2.0, 2.0)) for _ in range(m + 1)])
    assume(abs(num[0]) >= 0.1)
    return num, den, draw(st.floats(0.2, 3.0)), draw(st.floats(-1.0, 1.0))


@settings(deadline=None, max_examples=40, derandomize=True)
@given(stable_systems())
def test_lti_recovery(system):
    num, den, w, offset = system
    ref = control.tf(num, den)
    for order in (0, 1):
        g = dominant_tf(num, den, order=order)
        assert isinstance(g, control.TransferFunction)
        assert np.array_equal(g.num[0][0], ref.num[0][0])
        assert np.array_equal(g.den[0][0], ref.den[0][0])

    grid = np.linspace(0.0, 20.0, 41)
    t_eval = np.linspace(0.0, 20.0, 1001)
    u = np.sin(w * t_eval) + offset
    y_ref = control.forced_response(ref, t_eval, u).outputs
    scale = np.max(np.abs(y_ref))
    for order in (0, 1):
        G = dominant_tf(np.tile(num[:, None], grid.size), np.tile(den[:, None], grid.size),
                        grid, order=order)
        assert isinstance(G, GMSTransferFunction)
        assert G.slowness == 0.0
        for t_k in (0.0, 7.3, 20.0):
            tk = G.at(t_k)
            assert np.array_equal(tk.num[0][0], ref.num[0][0])
            assert np.array_equal(tk.den[0][0], ref.den[0][0])
        assert np.allclose(G.poles(7.3), np.sort_complex(ref.poles()), atol=1e-9)
        exact = np.polyval(num, 1j * w) / np.polyval(den, 1j * w)
        assert np.allclose(G.frequency_response([w], 3.0), exact, rtol=1e-13)
        y = G.forced_response(t_eval, u)
        assert np.max(np.abs(y - y_ref)) <= 1e-9 * scale


def test_lti_biproper_and_one_d_constants_with_grid():
    # num degree = den degree (direct feedthrough), 1-D constants held constant on the grid.
    num, den = [2.0, 0.3, 1.0], [1.0, 0.8, 2.5]
    grid = np.linspace(0.0, 10.0, 11)
    t_eval = np.linspace(0.0, 10.0, 1001)
    u = np.cos(0.9 * t_eval) + 0.2 * t_eval
    ref = control.tf(num, den)
    y_ref = control.forced_response(ref, t_eval, u).outputs
    G = dominant_tf(num, den, grid, order=1)
    assert np.array_equal(G.at(4.2).num[0][0], ref.num[0][0])
    assert np.max(np.abs(G.forced_response(t_eval, u) - y_ref)) <= 1e-9 * np.max(np.abs(y_ref))
    frd = G.frd([0.5, 1.0], 4.2)
    assert isinstance(frd, control.FrequencyResponseData)
    assert np.allclose(frd.complex.ravel(), ref(1j * np.array([0.5, 1.0])), rtol=1e-13)


# ----------------------------------------------------------------------------------------
# First-order correction: closed form, Zadeh's exact relation, the modal slow factor


def test_first_order_closed_form_for_first_order_block():
    # y' + a(t) y = u:  G_1 = 1/(p+a) + a'/(p+a)^3 = ((p+a)^2 + a') / (p+a)^3.
    t = np.linspace(0.0, 50.0, 501)
    G = dominant_tf([1.0], [1.0, lambda s: 1.0 + 0.5 * np.sin(0.05 * s)], t, order=1)
    t_k = 12.3
    c = G.coefficients(t_k)
    a, da = c.den[1, 0], c.den_rate[1, 0]
    assert da == pytest.approx(0.025 * np.cos(0.05 * t_k), rel=1e-4)
    tf1 = G.at(t_k)
    assert np.allclose(tf1.num[0][0], [1.0, 2 * a, a * a + da], rtol=1e-14)
    assert np.allclose(tf1.den[0][0], [1.0, 3 * a, 3 * a * a, a**3], rtol=1e-14)
    assert np.allclose(G.poles(t_k), -a, rtol=1e-14) and G.poles(t_k).size == 3
    p = np.array([0.3j, 1.0 + 2.0j])
    assert np.allclose(G.evaluate(p, t_k), 1 / (p + a) + da / (p + a) ** 3, rtol=1e-13)
    assert np.allclose(G.with_order(0).at(t_k).den[0][0], [1.0, a], rtol=1e-15)


def _zadeh_residual(eps, order, w=1.2):
    """max_t |sum_k P^(k) d^k G / dt^k / k! - B| / max|B|, G = G_order(jw, t) (n = 2)."""
    wn = lambda s: 1.5 + 0.5 * np.sin(eps * s)  # noqa: E731
    num = [lambda s: 0.5 + 0.2 * np.cos(eps * s), lambda s: 1.0 + 0.3 * np.sin(eps * s)]
    den = [lambda s: 1.0 + 0.2 * np.sin(0.7 * eps * s), lambda s: 0.6 * wn(s), lambda s: wn(s) ** 2]
    grid = np.linspace(0.0, 2.0 / eps, 2001)
    G = dominant_tf(num, den, grid, order=order)
    c = G.coefficients(grid)
    s = np.array([1j * w])
    rows, P = c.den, []
    for _ in range(3):
        P.append(poly_values(rows, s)[:, 0])
        rows = poly_derivative_rows(rows)
    B = poly_values(c.num, s)[:, 0]
    d = [G.frequency_response(w, grid)]
    for _ in range(2):
        d.append(np.gradient(d[-1], grid, edge_order=2))
    R = sum(P[k] * d[k] / factorial(k) for k in range(3)) - B
    return np.max(np.abs(R[50:-50])) / np.max(np.abs(B))


def test_first_order_satisfies_zadeh_relation_to_second_order():
    """Residual of Zadeh's exact relation: O(eps) for G_0, O(eps^2) for G_1.

    Measured (w = 1.2): G_0 2.5e-2, 1.25e-2; G_1 2.4e-3, 5.9e-4 at eps = 0.02, 0.01.
    """
    r0 = [_zadeh_residual(e, 0) for e in (0.02, 0.01)]
    r1 = [_zadeh_residual(e, 1) for e in (0.02, 0.01)]
    assert r0[0] / r0[1] == pytest.approx(2.0, rel=0.1)
    assert r1[0] / r1[1] == pytest.approx(4.0, rel=0.15)
    assert r1[1] < r0[1] / 15


def test_modal_slow_factor_matches_scalar_gms_slow_factor():
    # theory.md section 3: A_j = P'(k_j)^(-1/2) exp(1/2 int P'_tau(k_j)/P'(k_j)), so
    # d log A_j/dt = -P''(k_j) k_j' / (2 P'(k_j)); the modal rate is -w_j^T dv_j/dlambda k_j'.
    lam = np.array([-0.5 + 1.3j, -0.5 - 1.3j, -2.0, -0.9 + 0.0j])
    coeffs = np.poly(lam)
    V = lam[None, :] ** np.arange(4)[:, None]
    dV = np.arange(4)[:, None] * lam[None, :] ** np.maximum(np.arange(4) - 1, 0)[:, None]
    modal = np.diag(np.linalg.inv(V) @ dV)
    dP, ddP = np.polyder(coeffs), np.polyder(coeffs, 2)
    assert np.allclose(modal, 0.5 * np.polyval(ddP, lam) / np.polyval(dP, lam), rtol=1e-12)


# ----------------------------------------------------------------------------------------
# 2. First-order correction against the simulated LTV response

EPS = 0.01


def _plant(eps):
    wn = lambda s: 1.5 + 0.5 * np.sin(eps * s)  # noqa: E731
    a2 = lambda s: 1.0 + 0.2 * np.sin(0.7 * eps * s)  # noqa: E731
    a1 = lambda s: 0.6 * wn(s)  # noqa: E731  (damping ratio 0.3 over a2 = 1)
    a0 = lambda s: wn(s) ** 2  # noqa: E731
    b1 = lambda s: 0.5 + 0.2 * np.cos(eps * s)  # noqa: E731
    b0 = lambda s: 1.0 + 0.3 * np.sin(eps * s)  # noqa: E731
    return (b1, b0), (a2, a1, a0)


def _simulate(eps, u, du, t_eval, y0=(0.0, 0.0)):
    (b1, b0), (a2, a1, a0) = _plant(eps)

    def rhs(s, x):
        return [x[1], (-a1(s) * x[1] - a0(s) * x[0] + b1(s) * du(s) + b0(s) * u(s)) / a2(s)]

    dtype = complex if np.iscomplexobj(u(0.0)) else float
    sol = solve_ivp(rhs, (t_eval[0], t_eval[-1]), np.array(y0, dtype=dtype), t_eval=t_eval,
                    method="DOP853", rtol=1e-11, atol=1e-13)
    assert sol.success
    return sol.y[0]


def _envelope_errors(eps, w):
    T = 3.0 / eps + 100.0
    t_eval = np.linspace(0.0, T, int(10 * T) + 1)
    y = _simulate(eps, lambda s: np.exp(1j * w * s), lambda s: 1j * w * np.exp(1j * w * s),
                  t_eval, (0j, 0j))
    num, den = _plant(eps)
    G0 = dominant_tf(num, den, np.linspace(0.0, T, int(T) + 1), order=0)
    G1 = G0.with_order(1)
    late = t_eval > 100.0  # transients decayed to e^{-0.3 * 100}
    H = y[late] * np.exp(-1j * w * t_eval[late])  # exact simulated amplitude and phase
    scale = np.max(np.abs(H))
    out = {}
    for name, G in (("G0", G0), ("G1", G1)):
        g = G.frequency_response(w, t_eval[late])
        out[name] = (
            np.max(np.abs(H - g)) / scale,
            np.max(np.abs(np.abs(H) - np.abs(g))) / scale,
            np.max(np.abs(np.angle(H / g))),
        )
    return out, G0.slowness


@pytest.mark.parametrize(
    ("w", "factor"),
    [(0.3, 100.0), (1.2, 8.0), (4.0, 150.0)],
)
def test_first_order_predicts_modulated_steady_state(w, factor):
    """Steady response of a2 y'' + a1 y' + a0 y = b1 u' + b0 u (damping 0.3, natural
    frequency 1.5 +- 0.5 over eps t, eps = 0.01, 3 rad of slow variation; estimated slowness
    max|lambda'|/|lambda|^2 = 2.5e-3) to u = e^{jwt} (u = sin(wt) is its imaginary part).

    Measured max over t in [100, 400] of |H_sim - G(jw, t)| / max|H_sim|:

    ====  ========  ========  ======  ==================================
    w     G_0       G_1       factor  amplitude / phase (rad) G_0 -> G_1
    ====  ========  ========  ======  ==================================
    0.3   2.95e-3   1.49e-5   198     2.3e-3 -> 9.1e-6 / 1.9e-3 -> 1.5e-5
    1.2   2.57e-2   2.12e-3   12.1    1.3e-2 -> 2.1e-3 / 2.6e-2 -> 1.8e-3
    4.0   2.05e-3   8.15e-6   251     1.4e-3 -> 6.2e-6 / 2.0e-3 -> 1.3e-5
    ====  ========  ========  ======  ==================================

    The factor is smallest near the resonance (w = 1.2 in a band of natural frequency 1-2),
    where 1/|P(jw)| amplifies the next term: the G_1 error there is the second-order term
    -(P_pp/2 d^2G_0/dt^2 + P_p dG^(1)/dt)/P to 17%. Asserted: the factor with a margin
    (> 100, 8, 150), and each amplitude and phase error improves by at least 4.
    """
    out, slowness = _envelope_errors(EPS, w)
    assert 1e-3 < slowness < 5e-3
    (e0, a0, p0), (e1, a1, p1) = out["G0"], out["G1"]
    assert e0 / e1 > factor
    assert a0 / a1 > 4.0 and p0 / p1 > 4.0
    assert e0 < 0.05


def test_first_order_error_scales_as_eps_squared():
    """Halving eps (and doubling the run) at w = 1.2: G_0 error 4.55e-2 -> 2.57e-2 (ratio
    1.8), G_1 error 7.38e-3 -> 2.12e-3 (ratio 3.5, tending to 4)."""
    e = {eps: _envelope_errors(eps, 1.2)[0] for eps in (0.02, 0.01)}
    assert 1.5 < e[0.02]["G0"][0] / e[0.01]["G0"][0] < 2.5
    assert 3.0 < e[0.02]["G1"][0] / e[0.01]["G1"][0] < 4.5


def test_forced_response_order_one_beats_order_zero():
    """GMS time response from rest to u = sin(1.2 t) against the simulation, whole run
    t in [0, 400] (transient included), samples every 0.01 (the linear-in-cell input costs
    ~(w h)^2/12 = 1.2e-5). Measured max error / max|y|: order 0 2.6e-3, order 1 1.2e-5."""
    w, T = 1.2, 400.0
    t_eval = np.linspace(0.0, T, 40001)
    y = _simulate(EPS, lambda s: np.sin(w * s), lambda s: w * np.cos(w * s), t_eval)
    num, den = _plant(EPS)
    G = dominant_tf(num, den, np.linspace(0.0, T, 401), order=1)
    u = np.sin(w * t_eval)
    scale = np.max(np.abs(y))
    e0 = np.max(np.abs(G.forced_response(t_eval, u, order=0) - y)) / scale
    e1 = np.max(np.abs(G.forced_response(t_eval, u) - y)) / scale
    assert e0 < 5e-3
    assert e1 < 3e-5
    assert e0 / e1 > 80.0


# ----------------------------------------------------------------------------------------
# 3. Cascades do not commute


def test_cascade_order_matters_and_product_rule_predicts_it():
    """Blocks G1: y' + a(t) y = u, a = 1 + 0.5 sin(eps t); G2: y' + b(t) y = u,
    b = 2 + 0.5 cos(1.7 eps t); eps = 0.01, t in [0, 360], w = 1.

    The frozen products are equal, G1(p,t) G2(p,t) = G2(p,t) G1(p,t), but the simulated
    cascades differ: max|y_(u->G2->G1) - y_(u->G1->G2)| / max|y| = 3.5e-3 for u = sin t (the
    same for the complex envelopes). Zadeh's product rule to first order,
    H_(2o1) = G2 G1 + dG2/dp dG1/dt, predicts the envelope difference
    dG1/dp dG2/dt - dG2/dp dG1/dt with 1.9% relative error (4.5% at eps = 0.02: O(eps)),
    and each cascade's envelope to 3e-5 / 6.6e-5 (frozen product: 3.7e-3 / 3.0e-3).
    Composing the GMS time responses (forced_response of one block fed with the other's)
    reproduces the real-input difference to 0.25%.
    """
    eps, w = 0.01, 1.0
    T = 3.0 / eps + 60.0
    a = lambda s: 1.0 + 0.5 * np.sin(eps * s)  # noqa: E731
    b = lambda s: 2.0 + 0.5 * np.cos(1.7 * eps * s)  # noqa: E731
    t_eval = np.linspace(0.0, T, int(10 * T) + 1)

    def rhs(s, x):  # x[:2]: u -> G1 -> G2, x[2:]: u -> G2 -> G1, u = e^{jws}
        u = np.exp(1j * w * s)
        return [-a(s) * x[0] + u, -b(s) * x[1] + x[0], -b(s) * x[2] + u, -a(s) * x[3] + x[2]]

    sol = solve_ivp(rhs, (0.0, T), np.zeros(4, dtype=complex), t_eval=t_eval, method="DOP853",
                    rtol=1e-11, atol=1e-13)
    assert sol.success
    c12, c21 = sol.y[1], sol.y[3]

    grid = np.linspace(0.0, T, int(T) + 1)
    G1 = dominant_tf([1.0], [1.0, a], grid, order=1)
    G2 = dominant_tf([1.0], [1.0, b], grid, order=1)

    # frozen products commute
    for t_k in (0.0, 123.4, 300.0):
        p12, p21 = G1.with_order(0).at(t_k) * G2.with_order(0).at(t_k), \
            G2.with_order(0).at(t_k) * G1.with_order(0).at(t_k)
        assert np.allclose(p12(1j * w), p21(1j * w), rtol=1e-14)

    # time domain, real input u = sin(wt) (real coefficients: Im of the e^{jwt} response)
    y12, y21 = c12.imag, c21.imag
    diff = np.max(np.abs(y21 - y12)) / np.max(np.abs(y12))
    assert 2.5e-3 < diff < 5e-3

    # envelopes and the first-order composition rule
    late = t_eval > 60.0
    rot = np.exp(-1j * w * t_eval[late])
    H12, H21 = c12[late] * rot, c21[late] * rot
    tt = t_eval[late]
    s12 = series_frequency_response(G1, G2, w, tt)
    s21 = series_frequency_response(G2, G1, w, tt)
    frozen = series_frequency_response(G1, G2, w, tt, order=0)
    assert np.allclose(frozen, series_frequency_response(G2, G1, w, tt, order=0), rtol=1e-15)
    d_sim, d_pred = H21 - H12, s21 - s12
    assert np.max(np.abs(d_sim)) / np.max(np.abs(H12)) > 2.5e-3
    assert np.max(np.abs(d_sim - d_pred)) / np.max(np.abs(d_sim)) < 0.04
    explicit = G1.partial_p(1j * w, tt) * G2.partial_t(1j * w, tt) \
        - G2.partial_p(1j * w, tt) * G1.partial_t(1j * w, tt)
    assert np.allclose(d_pred, explicit, rtol=1e-10, atol=1e-16)
    for H, s in ((H12, s12), (H21, s21)):
        scale = np.max(np.abs(H))
        assert np.max(np.abs(H - s)) / scale < 2e-4
        assert np.max(np.abs(H - frozen)) / scale > 2e-3

    # composing GMS time responses keeps the order
    us = np.sin(w * t_eval)
    g12 = G2.forced_response(t_eval, G1.forced_response(t_eval, us))
    g21 = G1.forced_response(t_eval, G2.forced_response(t_eval, us))
    assert np.max(np.abs((g21 - g12) - (y21 - y12))) / np.max(np.abs(y21 - y12)) < 0.02


# ----------------------------------------------------------------------------------------
# Clocks, slowness, shapes


def test_clocks_tracked_through_reordering_and_slowness():
    # A complex pair at -1 +- 2j and a real pole moving from -0.5 to -1.5: sorting by real
    # part would swap rows, tracking does not.
    t = np.linspace(0.0, 100.0, 401)
    r = -0.5 - 0.01 * t
    den = np.array([np.ones_like(t), 2.0 - r, 5.0 - 2.0 * r, -5.0 * r])  # (p^2+2p+5)(p-r)
    G = dominant_tf([1.0], den, t)
    k = G.clocks
    assert k.shape == (3, t.size)
    assert np.max(np.abs(np.diff(k, axis=1))) < 0.01
    real_row = int(np.argmin(np.abs(k[:, 0].imag)))
    assert np.allclose(k[real_row], r, atol=1e-10)
    assert np.allclose(G.clock_rates[real_row], -0.01, rtol=1e-8)
    assert G.slowness == pytest.approx(0.01 / 0.5**2, rel=1e-8)
    assert G.frequency_response([0.5, 1.0], [0.0, 10.0]).shape == (2, 2)
    assert G.frequency_response([0.5, 1.0], 10.0).shape == (2,)
    assert G.zeros(10.0).size == 0
    g1 = G.with_order(1)
    assert g1.zeros(10.0).size == 6  # m + 2n
    assert "GMSTransferFunction(order=1" in repr(g1)


# ----------------------------------------------------------------------------------------
# 4. Bad input


T3 = np.array([0.0, 1.0, 2.0])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"num": np.ones((1, 4)), "den": [1.0, 2.0], "t": T3}, r"num\[0\] has 4 samples"),
        ({"num": [1.0], "den": [np.ones(2), 2.0], "t": T3}, r"den\[0\] has 2 samples"),
        ({"num": [1.0], "den": [1.0, 2.0], "t": [0.0, 1.0, 1.0, 2.0]},
         r"t must be strictly increasing: t\[1\] = 1.0 >= t\[2\] = 1.0"),
        ({"num": [1.0], "den": [1.0, 2.0], "t": [0.0, np.nan, 2.0]}, r"t\[1\] = nan"),
        ({"num": [np.nan], "den": [1.0, 2.0]}, r"num = nan \(coefficient 0\) is not finite"),
        ({"num": [1.0], "den": [[1.0, 1.0, 1.0], [2.0, np.nan, 2.0]], "t": T3},
         r"den\[1\] = nan at t\[1\] = 1.0 is not finite"),
        ({"num": [1.0], "den": [0.0, 1.0, 2.0]}, r"den\[0\] = 0.0: the leading"),
        ({"num": [1.0], "den": [[1.0, 0.0, 1.0], [2.0, 2.0, 2.0]], "t": T3},
         r"den\[0\] \(the leading denominator coefficient\) is zero at t\[1\] = 1.0"),
        ({"num": [1.0, 0.0, 0.0], "den": [1.0, 2.0], "t": T3}, r"degree 2 > den degree 1"),
        ({"num": [1.0], "den": [1.0, 2.0], "order": 2}, r"order must be 0 or 1, got 2"),
        ({"num": np.ones((1, 3)), "den": [1.0, 2.0]}, r"num must be 1-D without t"),
        ({"num": [1.0], "den": lambda s: s, "t": T3}, r"den\(t\) must return an array"),
    ],
)
def test_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        dominant_tf(**kwargs)


def test_bad_evaluation_input():
    G = dominant_tf([1.0], [1.0, lambda s: 1.0 + 0.1 * s], np.linspace(0.0, 10.0, 11))
    with pytest.raises(ValueError, match=r"t_k = 11.0 is outside the grid \[0.0, 10.0\]"):
        G.at(11.0)
    with pytest.raises(ValueError, match=r"u must have the shape of t_eval \(3,\)"):
        G.forced_response([0.0, 1.0, 2.0], [1.0, 2.0])
    with pytest.raises(ValueError, match=r"u\[1\] = .*nan.* is not finite"):
        G.forced_response([0.0, 1.0, 2.0], [1.0, np.nan, 2.0])
    with pytest.raises(ValueError, match=r"t_eval must be strictly increasing"):
        G.forced_response([0.0, 2.0, 1.0], [1.0, 2.0, 3.0])
    double = dominant_tf([1.0], [1.0, 2.0, 1.0], np.linspace(0.0, 1.0, 3))  # (p + 1)^2
    with pytest.raises(ValueError, match=r"frozen poles nearly coincide at t = 0.0"):
        double.forced_response([0.0, 0.5, 1.0], [1.0, 1.0, 1.0])
