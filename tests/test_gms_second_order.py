"""The second-order GMS solver against exact and independent answers.

Exact references: Bessel functions (omega0 = c exp(lambda x), with constant or linear omega1),
Airy functions (omega0 = -x or x), constant coefficients (matrix exponential), and
scipy.integrate.solve_ivp for a general slowly varying forced problem.

Error sizes used below (all from the asymptotics, none tuned). For z'' + c e^{lambda x} z = 0
the Liouville-Green (LG) phase is t + const, t = (2 sqrt(c)/lambda) e^{lambda x/2}, while
Hankel's expansion gives the exact phase t - nu pi/2 - pi/4 + (4 nu^2 - 1)/(8 t) + O(t^-2).
For z'' + (c e^{lambda x} - nu^2 lambda^2/4) z = 0 the LG phase is t + nu^2/(2t) + const.
Either way, matched at x0, the LG error is the phase error (1/8)(1/t0 - 1/t) to first order,
with relative corrections O(1/t0).
"""

import numpy as np
import pytest
from scipy import special
from scipy.integrate import cumulative_simpson, solve_ivp
from scipy.linalg import expm

from controllers.gms import (
    clock,
    cosine_like,
    gms_slow_factor,
    sine_like,
    solve_second_order,
)

EPS = np.finfo(float).eps


def bessel_reference(x, c, lam, nu, log_env, dlog_env0, y0, dy0):
    """y = exp(L(x)) [A J_nu(t) + B Y_nu(t)], t = 2 sqrt(c)/lam exp(lam x/2), fitted at x[0].

    Returns the exact solution and its envelope exp(L) sqrt(A^2 + B^2) sqrt(J^2 + Y^2), the
    modulus of the exact complex solution, which has no zeros (used to normalise errors).
    """
    t = 2.0 * np.sqrt(c) / lam * np.exp(lam * x / 2.0)
    t0, dt0 = t[0], lam * t[0] / 2.0
    m = np.array(
        [
            [special.jv(nu, t0), special.yv(nu, t0)],
            [
                dlog_env0 * special.jv(nu, t0) + special.jvp(nu, t0) * dt0,
                dlog_env0 * special.yv(nu, t0) + special.yvp(nu, t0) * dt0,
            ],
        ]
    )
    a, b = np.linalg.solve(m, [y0, dy0])
    env = np.exp(log_env)
    exact = env * (a * special.jv(nu, t) + b * special.yv(nu, t))
    envelope = env * np.hypot(a, b) * np.hypot(special.jv(nu, t), special.yv(nu, t))
    return exact, envelope, t


def reference_tolerance(t, envelope):
    # scipy's J, Y at argument t reduce the phase t - nu pi/2 - pi/4 in floating point: their
    # absolute error is ~ eps * t times the envelope. 10x that is the reference's accuracy.
    return 10.0 * EPS * t * envelope


def ratio_at_running_maxima(x, err, envelope, bound, start):
    """bound/err at the points where err/envelope reaches a new running maximum, x > start.

    Measured there (not at zero crossings of the error) this is how far the bound is above
    the actual error envelope.
    """
    u = err / envelope
    running = np.maximum.accumulate(u)
    new_max = np.flatnonzero(np.diff(running) > 0.0) + 1
    new_max = new_max[x[new_max] > start]
    return bound[new_max] / err[new_max]


# ---------------------------------------------------------------------------------------------
# 1. omega1 = 0, omega0 = c exp(lambda x): Bessel J0, Y0.

LAM, SPAN = 1.0, 2.0


def bessel_case(cycles, points_per_cycle=30):
    growth = np.exp(LAM * SPAN / 2.0)  # t(x_end)/t(x_0)
    t0 = 2.0 * np.pi * cycles / (growth - 1.0)
    c = (LAM * t0 / 2.0) ** 2
    x = np.linspace(0.0, SPAN, int(points_per_cycle * cycles) + 200)
    w1 = np.zeros_like(x)
    w0 = c * np.exp(LAM * x)
    y0, dy0 = sine_like(x, w1, w0)
    sol = solve_second_order(x, w1, w0, y0, dy0)
    exact, envelope, t = bessel_reference(x, c, LAM, 0.0, np.zeros_like(x), 0.0, y0, dy0)
    return x, sol, exact, envelope, t


def test_bessel_error_falls_like_one_over_cycles():
    cycles = np.array([10.0, 100.0, 1000.0])
    worst = []
    for n in cycles:
        _, sol, exact, envelope, t = bessel_case(n)
        u = np.abs(sol.total - exact) / envelope
        worst.append(u.max())
        # First-order phase error (1/8)(1/t0 - 1/t); neglected terms are O(1/t0) <= 3 %
        # relative at 10 cycles (t0 = 36.6), so 5 %.
        predicted = (1.0 / t[0] - 1.0 / t[-1]) / 8.0
        assert u.max() == pytest.approx(predicted, rel=0.05)
    slope = np.polyfit(np.log(cycles), np.log(worst), 1)[0]
    # At a fixed span t_end/t0 is fixed, so the leading error is exactly proportional to
    # 1/t0 ~ 1/cycles; the O(1/t0^2) term bends the line by O(1/t0) = 0.03 at most.
    assert slope == pytest.approx(-1.0, abs=0.05)


@pytest.mark.parametrize("cycles", [10.0, 100.0, 1000.0])
def test_bessel_bound_holds_and_is_sharp(cycles):
    x, sol, exact, envelope, t = bessel_case(cycles)
    err = np.abs(sol.total - exact)
    assert sol.valid.all()  # no turning point, F ~ 1/(4 t0) << 1
    assert np.all(err <= sol.error_bound + reference_tolerance(t, envelope))
    ratio = ratio_at_running_maxima(x, err, envelope, sol.error_bound, start=0.1 * SPAN)
    # Olver's bound is (e^F - 1) ~ F = 1/(4 t0) on the envelope, the error (1/8)/t0: ~2.
    assert ratio.size > 5
    assert np.all(ratio >= 1.0)
    assert np.all(ratio <= 10.0)


def test_frozen_and_fast_are_what_the_papers_say():
    _, sol, exact, envelope, _ = bessel_case(10.0)
    u_total = np.max(np.abs(sol.total - exact) / envelope)
    u_frozen = np.max(np.abs(sol.frozen - exact) / envelope)
    u_fast = np.max(np.abs(sol.fast - exact) / envelope)
    # Frozen keeps the initial frequency, while t doubles and more: the phase is off by O(1).
    assert u_frozen > 0.5
    assert u_total < 1e-2
    # The fast solution lacks the slow amplitude D^(-1/4): its envelope is (q/q0)^(1/4) = e^(1/2)
    # times too large at the end; the phase error adds O(1/t0) = 3 % relative.
    assert u_fast == pytest.approx(np.exp(LAM * SPAN / 4.0) - 1.0, rel=0.05)


# ---------------------------------------------------------------------------------------------
# 2. Damped exact case: omega1 = b constant, omega0 = c exp(lambda x). y = e^{-bx/2} z turns it
# into z'' + (c e^{lambda x} - b^2/4) z = 0, i.e. Bessel of order nu = b/lambda in t.


def test_constant_damping_bessel_nu():
    c, lam, b = 2000.0, 1.0, 0.3
    x = np.linspace(0.0, 2.0, 4000)
    w1 = np.full_like(x, b)
    w0 = c * np.exp(lam * x)
    y0, dy0 = cosine_like(x, w1, w0)
    sol = solve_second_order(x, w1, w0, y0, dy0)
    exact, envelope, t = bessel_reference(x, c, lam, b / lam, -b * x / 2.0, -b / 2.0, y0, dy0)
    err = np.abs(sol.total - exact)
    assert sol.valid.all()
    assert np.all(err <= sol.error_bound + reference_tolerance(t, envelope))
    # First-order error, independent of nu (module docstring), O(1/t0) = 1 % corrections.
    predicted = (1.0 / t[0] - 1.0 / t[-1]) / 8.0
    assert np.max(err / envelope) == pytest.approx(predicted, rel=0.05)
    ratio = ratio_at_running_maxima(x, err, envelope, sol.error_bound, start=0.2)
    assert np.all((ratio >= 1.0) & (ratio <= 10.0))


# ---------------------------------------------------------------------------------------------
# 3. Constant coefficients: the LG functions are exact, F = 0.


@pytest.mark.parametrize(
    ("w1", "w0"),
    [(0.3, 4.0), (3.0, 1.0), (-0.2, 9.0)],
    ids=["underdamped", "overdamped", "negative-damping"],
)
@pytest.mark.parametrize("forced", [False, True])
def test_constant_coefficients_exact_to_rounding(w1, w0, forced):
    x = np.linspace(0.0, 20.0, 2001)
    y0, dy0 = 0.7, -0.4
    f0, f1 = (1.5, -0.05) if forced else (0.0, 0.0)
    sol = solve_second_order(
        x, np.full_like(x, w1), np.full_like(x, w0), y0, dy0,
        forcing=(f0 + f1 * x) if forced else None,
    )
    # Exact: polynomial particular solution p = alpha + beta x plus expm of the companion matrix.
    beta = f1 / w0
    alpha = (f0 - w1 * beta) / w0
    a = np.array([[0.0, 1.0], [-w0, -w1]])
    h0 = np.array([y0 - alpha, dy0 - beta])
    exact = (expm(a[None] * x[:, None, None]) @ h0)[:, 0] + alpha + beta * x
    scale = np.max(np.abs(exact))
    # Rounding only: the phase |q|^1/2 x and log-envelope omega1 x/2 are cumulative sums over
    # N cells; their rounding accumulates like a random walk, sqrt(N) eps per radian (10x margin).
    # The Filon rule is exact for linear forcing.
    n = x.size
    size = np.sqrt(abs(w0 - w1**2 / 4)) * x[-1] + abs(w1) * x[-1] / 2 + 1.0
    tol = 10.0 * np.sqrt(n) * EPS * size * scale
    assert np.max(np.abs(sol.total - exact)) <= tol
    assert np.max(np.abs(sol.frozen - exact)) <= tol
    # np.gradient's weights on a linspace grid sum to zero only to rounding, and P'' carries
    # that noise times 1/h^2: F ~ eps |P|^-1/2 x_end / h^2 instead of 0 (10x margin).
    h = x[1] - x[0]
    assert np.all(sol.error_control <= 10.0 * EPS * x[-1] / (h**2 * np.sqrt(abs(w0 - w1**2 / 4))))
    assert sol.valid.all()
    assert np.all(np.abs(sol.total - exact) <= sol.error_bound + tol)


# ---------------------------------------------------------------------------------------------
# 4. Turning points: Airy.


def test_airy_turning_point_oscillatory_side():
    x = np.linspace(-10.0, 5.0, 1501)
    w1, w0 = np.zeros_like(x), -x  # y'' - x y = 0: Ai(x), Bi(x); oscillatory for x < 0
    ai, aip, bi, _ = special.airy(x)
    sol = solve_second_order(x, w1, w0, ai[0], aip[0])

    assert sol.turning_points.shape == (1,)
    assert sol.turning_points[0] == pytest.approx(0.0, abs=1e-12)  # linear: interpolation exact
    assert any("turning point at x=0 " in w for w in sol.warnings)
    past = x >= sol.turning_points[0]
    assert np.all(np.isnan(sol.total[past])) and np.all(np.isnan(sol.fast[past]))
    assert np.all(np.isfinite(sol.total[~past]))
    # Slowness |Omega'|/|Omega|^1.5 = |x|^-1.5 reaches 1 at x = -1 (zeta = 2/3).
    assert sol.valid[x < -1.05].all() and not sol.valid[x > -0.95].any()
    assert any(w.startswith("variation too fast: slowness") for w in sol.warnings)
    assert np.all(np.isnan(sol.error_bound[~sol.valid]))

    err = np.abs(sol.total - ai)
    v = sol.valid
    assert np.all(err[v] <= sol.error_bound[v])
    envelope = np.hypot(ai, bi)
    ratio = ratio_at_running_maxima(x[v], err[v], envelope[v], sol.error_bound[v], start=-9.0)
    assert np.all((ratio >= 1.0) & (ratio <= 10.0))


def test_airy_leading_asymptotics_reproduced():
    # Started on Ai's leading asymptotic form pi^-1/2 t^-1/4 sin(zeta + pi/4), t = -x,
    # zeta = 2/3 t^1.5 -- itself the LG solution of y'' - x y = 0 -- GMS must reproduce it.
    x = np.linspace(-10.0, 5.0, 1501)
    t = -x[x < 0]
    zeta = 2.0 / 3.0 * t**1.5
    amp = t**-0.25 / np.sqrt(np.pi)
    asym = amp * np.sin(zeta + np.pi / 4.0)
    dasym = (0.25 * t[0] ** -1.25 * np.sin(zeta[0] + np.pi / 4.0)
             - t[0] ** 0.25 * np.cos(zeta[0] + np.pi / 4.0)) / np.sqrt(np.pi)
    sol = solve_second_order(x, np.zeros_like(x), -x, asym[0], dasym)
    v = sol.valid[x < 0]
    diff = np.abs(sol.total[x < 0] - asym)[v] / amp[v]
    # Simpson's error for the phase int sqrt(t): h^4/180 * span * max|d^4 sqrt(t)/dt^4|
    # = 1e-8/180 * 10 * 15/16 on t >= 1 (~5e-10), plus rounding.
    h = x[1] - x[0]
    assert diff.max() <= h**4 / 180.0 * 10.0 * 15.0 / 16.0 + 1e-12


@pytest.mark.parametrize("which", ["Ai", "Bi"])
def test_airy_exponential_side(which):
    x = np.linspace(-5.0, 10.0, 1501)
    w1, w0 = np.zeros_like(x), x  # y'' + x y = 0: Ai(-x), Bi(-x); exponential for x < 0
    ai, aip, bi, bip = special.airy(-x)
    y, dy = (ai, -aip) if which == "Ai" else (bi, -bip)
    sol = solve_second_order(x, w1, w0, y[0], dy[0])
    assert sol.turning_points[0] == pytest.approx(0.0, abs=1e-12)
    assert np.all(np.isnan(sol.total[x >= 0.0]))
    v = sol.valid
    assert v[x < -1.05].all() and not v[x > -0.95].any()
    # Bi(-x) decays towards the turning point: errors excite the growing solution, which is
    # why the exponential-case bound is relative to the growing envelope. It must still hold.
    assert np.all(np.abs(sol.total - y)[v] <= sol.error_bound[v])


def test_turning_point_on_a_node():
    x = np.concatenate((np.linspace(-10.0, 0.0, 1001), np.linspace(0.01, 5.0, 500)))
    sol = solve_second_order(x, np.zeros_like(x), -x, 1.0, 0.0)
    assert list(sol.turning_points) == [0.0]
    assert np.all(np.isnan(sol.total[x >= 0.0])) and np.all(np.isfinite(sol.total[x < 0.0]))


# ---------------------------------------------------------------------------------------------
# 5. Full slow factor against the papers' modulus-only form, varying omega1.
# omega1 = b0 + b1 x and omega0 = c e^{lambda x} + omega1^2/4 + b1/2 make Omega = c e^{lambda x}
# exactly, so y = exp(-int omega1/2) [A J0(t) + B Y0(t)].

C5, LAM5, B0, B1 = 2000.0, 1.0, 0.2, 0.5


def linear_damping_case():
    x = np.linspace(0.0, 2.0, 4000)
    w1 = B0 + B1 * x
    q = C5 * np.exp(LAM5 * x) + B1 / 2.0
    w0 = q + w1**2 / 4.0
    y0, dy0 = sine_like(x, w1, w0)
    log_env = -(B0 * x + B1 * x**2 / 2.0) / 2.0
    exact, envelope, t = bessel_reference(x, C5, LAM5, 0.0, log_env, -w1[0] / 2.0, y0, dy0)
    return x, w1, w0, q, y0, dy0, exact, envelope, t


def test_full_slow_factor_beats_modulus():
    x, w1, w0, _, y0, dy0, exact, envelope, t = linear_damping_case()
    full = solve_second_order(x, w1, w0, y0, dy0, slow="full")
    mod = solve_second_order(x, w1, w0, y0, dy0, slow="modulus")
    u_full = np.max(np.abs(full.total - exact) / envelope)
    u_mod = np.max(np.abs(mod.total - exact) / envelope)
    shape = 1.0 / t[0] - 1.0 / t[-1]
    # Full = LG of Omega: phase lags the exact one by (1/8)(1/t0 - 1/t).
    assert u_full == pytest.approx(shape / 8.0, rel=0.05)
    # Modulus uses sqrt(q) = sqrt(Omega + b1/2): it runs ahead by int b1/(4 sqrt(Omega))
    # = (b1/lambda^2)(1/t0 - 1/t), so its error is (b1/lambda^2 - 1/8)(1/t0 - 1/t).
    assert u_mod == pytest.approx((B1 / LAM5**2 - 1.0 / 8.0) * shape, rel=0.05)
    # Hence the gain of the full form is 8 b1/lambda^2 - 1 = 3 (5 % each way -> +-10 %).
    assert u_mod / u_full == pytest.approx(8.0 * B1 / LAM5**2 - 1.0, rel=0.1)
    for sol in (full, mod):  # both modes carry their own rigorous bound
        err = np.abs(sol.total - exact)
        assert sol.valid.all()
        assert np.all(err <= sol.error_bound + reference_tolerance(t, envelope))


def test_full_mode_equals_literal_gms_slow_times_fast_to_first_order():
    # The theory's A = (2k + omega1)^-1/2 exp(1/2 int omega1'/(2k + omega1)) times exp(int k):
    # real pair Re, Im, fitted with Y' = (k + A'/A) Y, A'/A = -k'/(2k + omega1).
    x, w1, w0, q, y0, dy0, _, envelope, t = linear_damping_case()
    a = gms_slow_factor(x, w1, w0)
    k = clock(w1, w0)
    int_k = -(B0 * x + B1 * x**2 / 2.0) / 2.0 + 1j * cumulative_simpson(np.sqrt(q), x=x, initial=0)
    y_lit = a * np.exp(int_k)
    dk0 = -B1 / 2.0 + 1j * LAM5 * C5 / (2.0 * np.sqrt(q[0]))
    dy_lit0 = (k[0] - dk0 / (2.0 * k[0] + w1[0])) * y_lit[0]
    m = np.array([[y_lit[0].real, y_lit[0].imag], [dy_lit0.real, dy_lit0.imag]])
    c1, c2 = np.linalg.solve(m, [y0, dy0])
    lit = c1 * y_lit.real + c2 * y_lit.imag
    full = solve_second_order(x, w1, w0, y0, dy0)
    mod = solve_second_order(x, w1, w0, y0, dy0, slow="modulus")
    d_lit = np.max(np.abs(lit - full.total) / envelope)
    d_mod = np.max(np.abs(mod.total - full.total) / envelope)
    # Second-order differences: amplitude q^-1/4 vs Omega^-1/4 differ by 1 + omega1'/(8q),
    # the phases by int omega1'^2/(32 q^1.5); twice their sum covers the O(1/t0) remainder.
    second_order = np.max(B1 / (8.0 * q)) + cumulative_simpson(B1**2 / (32 * q**1.5), x=x)[-1]
    assert d_lit <= 2.0 * second_order
    # The modulus form differs at first order, by (b1/lambda^2)(1/t0 - 1/t).
    assert d_mod == pytest.approx(B1 / LAM5**2 * (1.0 / t[0] - 1.0 / t[-1]), rel=0.05)


# ---------------------------------------------------------------------------------------------
# 6. Forced response against solve_ivp.


def om1(x):
    return 0.1 + 0.002 * x


def om0(x):
    return 4.0 * (1.0 + 0.02 * x)


def reference_ivp(x, forcing, y0, dy0):
    def rhs(s, u):
        return [u[1], forcing(s) - om1(s) * u[1] - om0(s) * u[0]]

    r = solve_ivp(rhs, (x[0], x[-1]), [y0, dy0], method="DOP853", rtol=1e-10, atol=1e-12,
                  t_eval=x)
    assert r.success
    return r.y[0]


def test_forced_response_off_resonance():
    x = np.linspace(0.0, 60.0, 6001)  # ~25 cycles, frequency 2 -> 3
    y0, dy0 = 0.2, -0.1

    def forcing(s):
        return 0.5 + 0.3 * np.cos(0.6 * s)

    sol = solve_second_order(x, om1, om0, y0, dy0, forcing=forcing)
    ref = reference_ivp(x, forcing, y0, dy0)
    err = np.abs(sol.total - ref)
    assert not sol.resonant and sol.warnings == ()
    assert sol.valid.all()
    # solve_ivp at rtol 1e-10 is good to ~1e-9 of the response; the bound covers the rest.
    assert np.all(err <= sol.error_bound + 1e-9 * np.max(np.abs(ref)))
    # First order: each fundamental solution is within F of the truth (F(60) ~ 1.4e-3),
    # and the response is a bounded combination of them.
    assert np.max(err) <= sol.error_control[-1] * np.max(np.abs(ref))
    # The forced part is not trivial: without it the answer would be far off.
    assert np.max(np.abs(sol.particular)) > 0.05
    # Frozen coefficients are wrong at O(1) of the response.
    assert np.max(np.abs(sol.frozen - ref)) > 100 * np.max(err)


def nonlinear_damping_case():
    # No closed form: omega1 = 0.1 + 0.3 sin(0.1 x) (omega1'' != 0 exercises Omega'' from
    # sampled data), omega0 = 4 + sqrt(1 + x); reference solve_ivp at rtol 1e-11.
    x = np.linspace(0.0, 30.0, 3001)

    def w1(s):
        return 0.1 + 0.3 * np.sin(0.1 * s)

    def w0(s):
        return 4.0 + np.sqrt(1.0 + s)

    ref = solve_ivp(lambda s, u: [u[1], -w1(s) * u[1] - w0(s) * u[0]], (x[0], x[-1]),
                    [1.0, 0.0], method="DOP853", rtol=1e-11, atol=1e-13, t_eval=x).y[0]
    return x, w1, w0, ref


@pytest.mark.parametrize("slow", ["full", "modulus"])
def test_bound_holds_for_nonlinear_damping(slow):
    x, w1, w0, ref = nonlinear_damping_case()
    sol = solve_second_order(x, w1, w0, 1.0, 0.0, slow=slow)
    assert sol.valid.all()
    assert np.all(np.abs(sol.total - ref) <= sol.error_bound + 1e-10)


def test_resonant_forcing_is_detected():
    x = np.linspace(0.0, 60.0, 6001)
    q = om0(x) - om1(x) ** 2 / 4.0
    # f = exp(int k_r) cos(int k_i): of the form Re exp(n) with n' = k exactly.
    f = 0.3 * np.exp(-0.5 * cumulative_simpson(om1(x), x=x, initial=0)) * np.cos(
        cumulative_simpson(np.sqrt(q), x=x, initial=0)
    )
    sol = solve_second_order(x, om1, om0, 0.2, -0.1, forcing=f)
    assert sol.resonant
    assert any("resonant forcing" in w for w in sol.warnings)
    detuned = solve_second_order(x, om1, om0, 0.2, -0.1, forcing=0.3 * np.cos(0.5 * x))
    assert not detuned.resonant


# ---------------------------------------------------------------------------------------------
# 7. Bad input.

X = np.linspace(0.0, 1.0, 11)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"x": X.reshape(1, -1)}, "1-D"),
        ({"x": X[:2], "omega1": X[:2] * 0, "omega0": X[:2] + 1}, "at least 3"),
        ({"x": np.r_[X[:5], X[4], X[6:]]}, r"strictly increasing: x\[4\]"),
        ({"x": X[::-1]}, "strictly increasing"),
        ({"x": np.r_[X[:-1], np.nan]}, r"x\[10\] = nan"),
        ({"omega1": np.zeros(10)}, r"omega1 must have the shape of x \(11,\), got \(10,\)"),
        ({"omega0": np.ones((11, 1))}, "omega0 must have the shape"),
        ({"omega0": np.r_[np.ones(3), np.nan, np.ones(7)]}, r"omega0\[3\] = nan"),
        ({"forcing": np.r_[np.ones(10), np.inf]}, r"forcing\[10\] = inf"),
        ({"forcing": lambda s: np.ones(3)}, "forcing must have the shape"),
        ({"y0": np.nan}, "y0 = nan"),
        ({"slow": "phase"}, "slow must be one of .* got 'phase'"),
        ({"omega1": X * 1j}, "omega1 must be real"),
    ],
)
def test_bad_input_raises(kwargs, match):
    args = {"x": X, "omega1": np.zeros(11), "omega0": np.ones(11), "y0": 1.0, "dy0": 0.0}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        solve_second_order(**args)


# ---------------------------------------------------------------------------------------------
# Initial-condition helpers and the returned object.


def test_sine_and_cosine_like_initial_conditions():
    x = np.linspace(0.0, 1.0, 101)
    w1, w0 = 0.4 + 0.1 * x, 9.0 + x
    k0 = -0.2 + 1j * np.sqrt(9.0 - 0.04)
    assert sine_like(x, w1, w0) == pytest.approx((0.0, k0.imag), rel=1e-15)
    assert cosine_like(x, w1, w0) == pytest.approx((1.0, k0.real), rel=1e-15)
    sol = solve_second_order(x, w1, w0, *sine_like(x, w1, w0))
    # P eq. 22: sine-like IC give C1 = 1, C2 = 0 in the fast solution.
    theta = cumulative_simpson(np.sqrt(w0 - w1**2 / 4), x=x, initial=0)
    env = np.exp(-0.5 * cumulative_simpson(w1, x=x, initial=0))
    assert np.allclose(sol.fast, env * np.sin(theta), rtol=0, atol=1e-14)
    # Overdamped start: the clock is real, sine-like uses half the root separation.
    assert sine_like(x, np.full_like(x, 5.0), np.ones_like(x)) == pytest.approx(
        (0.0, np.sqrt(6.25 - 1.0)), rel=1e-15
    )


def test_callables_and_samples_agree():
    x = np.linspace(0.0, 30.0, 3001)

    def w1(s):
        return 0.1 + 0.05 * np.sin(0.1 * s)

    def w0(s):
        return 4.0 + np.sqrt(1.0 + s)

    a = solve_second_order(x, w1, w0, 1.0, 0.0, forcing=lambda s: 0.0 * s + 1.0)
    b = solve_second_order(list(x), w1(x), w0(x), 1, 0, forcing=np.ones_like(x))
    assert np.array_equal(a.total, b.total) and np.array_equal(a.error_bound, b.error_bound)


def test_solution_is_read_only_and_deterministic():
    sol = bessel_case(10.0)[1]
    with pytest.raises(ValueError, match="read-only"):
        sol.total[0] = 1.0
    assert np.array_equal(bessel_case(10.0)[1].total, sol.total)
