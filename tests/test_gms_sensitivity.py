"""Asymptotic parameter sensitivity (R section 7) against exact and independent answers.

1. Constant coefficients: the Liouville-Green solution is exact, so its p-derivative must be
   the exact derivative of the closed form (taken by complex step, exact to rounding).
2. Slowly varying synthetic coefficients: the analytic derivative is the exact derivative of the
   solver's discrete output (central differences of ``solve_second_order``).
3. The pitch coefficients' derivatives against central differences of ``reentry_pitch`` with
   the vehicle's data changed (the trajectory kept).
4. The Shuttle alpha equation: against central differences of numerical solutions
   (DOP853, rtol 1e-11, cubic-spline coefficients) of the perturbed equations, and the paper's
   claim that the fast part carries the sensitivity.

Measured (the numbers the assertions below are built on). Compared part: from xi = 1.67e5
(alt 71 km), after which the slowness |Omega'|/Omega^1.5 stays below 0.02, to Mach 2.5
(xi = 5.33e5), 96 full cycles; y decays by 1e-16 along it. Sine-like, cosine-like (y0, dy0
fixed) and sine-like moving with p; the three agree to 2 digits:

* GMS solution error: 1.96e-3 of max|y| (per cycle <= 2.42e-3, median 1e-3), inside
  Olver's bound everywhere.
* Sensitivity, max|dy_GMS - dy_FD| / max|dy_FD|: C_L_alpha 1.73e-3, C_D 1.72e-3,
  C_m_alpha 1.77e-3, C_m_q 1.72e-3, C_m_alpha_dot 1.72e-3 (sine); 1.75e-3, 1.74e-3, 1.80e-3,
  1.74e-3, 1.74e-3 (cosine). Per cycle <= 2.57e-3. The same size as the solution's error.
* FD step (h = 1e-4 against h/2): 5.6e-6 for C_m_alpha (per cycle 1.1e-4), <= 2e-9 for the
  others (per cycle <= 7e-7).
* Fast against slow contribution, per-cycle max|fast| / max|slow|: median 2.0e2-3.0e2 (C_m_alpha
  1.4e4), min 115; |S_f| > 10 |S_s| on 98.8 % (C_m_alpha) to 99.97 % of the part.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from controllers.gms import (
    cosine_like,
    gms_sensitivity,
    initial_condition_derivatives,
    liouville_invariant,
    sine_like,
    slowness,
    solve_second_order,
)
from controllers.gms.clock import cumulative_integral, derivative
from hypergym.models import reentry_pitch
from hypergym.models.pitch import PITCH_PARAMETERS, pitch_coefficient_derivatives
from hypergym.trajectories import shuttle_entry
from hypergym.vehicles import replace_fields
from hypergym.vehicles.aero import PolynomialInAlphaDeg

# ---------------------------------------------------------------------------------------------
# 1. Constant coefficients: exact.


def closed_form(x, a, b, y0, dy0):
    """Exact solution of y'' + a y' + b y = 0 (complex a, b allowed, for the complex step)."""
    s = x - x[0]
    alpha = -a / 2
    root = np.sqrt(b - a * a / 4 + 0j)  # i * kappa in the overdamped case: still exact
    c = dy0 - alpha * y0
    return np.exp(alpha * s) * (y0 * np.cos(root * s) + c * np.sin(root * s) / root)


@pytest.mark.parametrize("slow", ["full", "modulus"])
@pytest.mark.parametrize(
    ("a", "b", "a_p", "b_p"),
    [
        (0.1, 4.0, 0.0, 1.0),  # p in omega0 only
        (0.1, 4.0, 0.05, 0.0),  # p in omega1 only
        (0.1, 4.0, 0.05, -0.7),  # both
        (3.0, 1.0, 0.4, -0.2),  # overdamped (q < 0): real clocks, sinh/cosh
    ],
)
def test_constant_coefficients_exact(slow, a, b, a_p, b_p):
    x = np.linspace(0.0, 20.0, 2001)
    y0, dy0 = 0.7, -0.3
    h = 1e-20
    exact = (closed_form(x, a + 1j * h * a_p, b + 1j * h * b_p, y0, dy0).imag / h)
    ones = np.ones_like(x)
    s = gms_sensitivity(x, a * ones, b * ones, a_p * ones, b_p * ones, y0, dy0, slow)
    # measured 8e-13 (oscillatory), 1.4e-13 (overdamped): rounding in exp/sin over 20 units
    assert np.max(np.abs(s.dy - exact)) < 1e-11 * np.max(np.abs(exact))
    # constant coefficients: the slow factor |q|^(-1/4) is constant in x, so its variation
    # -q_p / (4 q) is absorbed by the initial fit and the slow contribution vanishes
    q, q_p = b - a * a / 4, b_p - a * a_p / 2
    assert np.max(np.abs(s.slow)) < 1e-12 * np.max(np.abs(exact))
    np.testing.assert_allclose(s.S_s, -q_p / (4 * q), rtol=1e-12, atol=1e-15)
    # S_f is the integrated clock variation: k_p * (x - x0)
    k_p = -a_p / 2 + (1j * q_p / (2 * np.sqrt(q)) if q > 0 else -q_p / (2 * np.sqrt(-q)))
    np.testing.assert_allclose(s.S_f, k_p * (x - x[0]), rtol=1e-12, atol=1e-15)


# ---------------------------------------------------------------------------------------------
# 2. Exact derivative of the discrete GMS solution (slowly varying coefficients).

X2 = np.linspace(0.0, 3.0, 3001)
W1, W0 = 0.3 + 0.2 * np.sin(X2), 100.0 * np.exp(X2)
D1, D0 = 0.1 * np.cos(X2), 30.0 * np.exp(0.5 * X2)


@pytest.mark.parametrize("slow", ["full", "modulus"])
@pytest.mark.parametrize("initial", ["fixed", "sine", "cosine"])
def test_derivative_of_the_discrete_solution(slow, initial):
    def ics(w1, w0):
        if initial == "sine":
            return sine_like(X2, w1, w0)
        if initial == "cosine":
            return cosine_like(X2, w1, w0)
        return 0.4, 2.0

    def total(eps):
        w1, w0 = W1 + eps * D1, W0 + eps * D0
        return solve_second_order(X2, w1, w0, *ics(w1, w0), slow=slow).total

    moving = {}
    if initial != "fixed":
        d_y0, d_dy0 = initial_condition_derivatives(X2, W1, W0, D1, D0, initial)
        moving = {"d_y0": d_y0, "d_dy0": d_dy0}
    s = gms_sensitivity(X2, W1, W0, D1, D0, *ics(W1, W0), slow, **moving)
    e = 1e-5  # central-difference error ~ 3e-6 (e / 1e-3)^2 (measured), rounding ~ 1e-10
    fd = (total(e) - total(-e)) / (2 * e)
    assert np.max(np.abs(s.dy - fd)) < 1e-8 * np.max(np.abs(fd))
    np.testing.assert_allclose(s.fast + s.slow + s.initial, s.dy, rtol=0, atol=1e-13)
    if initial == "fixed":
        assert np.all(s.initial == 0.0)
        assert abs(s.dy[0]) < 1e-14  # y(x0) held fixed
    else:
        assert np.max(np.abs(s.initial)) > 0.0
    assert s.S_f[0] == 0.0
    assert s.valid.all()


def test_turning_point_and_bad_input():
    x = np.linspace(-2.0, 2.0, 801)
    w1, w0 = np.zeros_like(x), -10.0 * x  # turning point at x = 0
    s = gms_sensitivity(x, w1, w0, np.zeros_like(x), np.ones_like(x), 1.0, 0.0)
    past = x > 0.0
    assert np.all(np.isnan(s.dy[past])) and np.all(np.isnan(s.S_f[past]))
    assert np.all(np.isfinite(s.dy[x < -0.01]))
    assert any("turning point" in w for w in s.solution.warnings)
    with pytest.raises(ValueError, match="d_omega1 must have the shape"):
        gms_sensitivity(x, w1, w0, np.zeros(3), np.ones_like(x), 1.0, 0.0)
    with pytest.raises(ValueError, match="slow must be one of"):
        gms_sensitivity(x, w1, w0, w1, w1, 1.0, 0.0, "amplitude")
    with pytest.raises(ValueError, match="kind"):
        initial_condition_derivatives(x, w1, w0, w1, w1, "tangent")
    with pytest.raises(ValueError, match="parameter must be one of"):
        pitch_coefficient_derivatives(None, "C_L")


# ---------------------------------------------------------------------------------------------
# 3-4. The Shuttle alpha equation.

H = 1e-4  # relative step. The coefficients are linear in each parameter, so the FD error is
# the curvature of the solution in p: the phase moves by H |Im S_f| <= 1e-4 * 303 rad
# (C_m_alpha, at Mach 2.5), a relative truncation ~ (0.03)^2 / 6 ~ 1.5e-4 there and 1/4 of
# that at H / 2, the reference used; the other parameters move the phase < 2 rad. Checked by
# comparing H and H / 2. Smaller H would trade truncation for the integrator's noise / H.
START_SLOWNESS = 0.02
ATOL = 1e-30  # pure relative error control: y decays by 1e-16 along the part


def per_cycle_relative(x, liouville, err, ref):
    """max |err| / max |ref| in each cycle of the phase int sqrt(Omega) (cycles 0, 1, ...)."""
    cycle = np.floor(cumulative_integral(np.sqrt(liouville), x) / (2 * np.pi)).astype(int)
    return np.array([np.max(np.abs(err[cycle == c])) / np.max(np.abs(ref[cycle == c]))
                     for c in range(cycle[-1])])  # the last, partial cycle is left out


def perturbed_model(profile, parameter, eps):
    """reentry_pitch with one parameter scaled by (1 + eps), the trajectory unchanged."""
    veh = profile.vehicle
    if parameter == "C_D":
        drag = PolynomialInAlphaDeg(tuple(c * (1 + eps) for c in veh.drag.coefficients))
        return reentry_pitch(profile, vehicle=replace_fields(veh, drag=drag))
    if parameter == "C_L_alpha":  # scale the slope terms, keep C_L0: C_L_alpha scales exactly
        c = veh.lift.coefficients
        lift = PolynomialInAlphaDeg((c[0], *(ci * (1 + eps) for ci in c[1:])))
        return reentry_pitch(profile, vehicle=replace_fields(veh, lift=lift))
    return reentry_pitch(profile, **{parameter: getattr(veh, parameter).value * (1 + eps)})


@pytest.fixture(scope="module")
def shuttle():
    """The Shuttle pitch model, the start of the compared part, and the perturbed models."""
    profile = shuttle_entry()
    model = reentry_pitch(profile)
    xi = model.xi
    om = liouville_invariant(xi, model.omega1, model.omega0)
    rho = slowness(om, derivative(om, xi))
    start = int(np.flatnonzero(rho > START_SLOWNESS)[-1]) + 1
    # cases: nominal, then for each parameter +H, -H, +H/2, -H/2
    cases = [(p, e) for p in PITCH_PARAMETERS for e in (H, -H, H / 2, -H / 2)]
    models = [model] + [perturbed_model(profile, p, e) for p, e in cases]
    return {"profile": profile, "model": model, "start": start, "models": models}


def numerical_solutions(shuttle, initial):
    """All cases integrated as one system: same steps, so the differences are smooth in p."""
    i0 = shuttle["start"]
    models = shuttle["models"]
    x = shuttle["model"].xi[i0:]
    nc = len(models)
    w1 = np.stack([m.omega1 for m in models], axis=1)
    w0 = np.stack([m.omega0 for m in models], axis=1)
    spline = CubicSpline(shuttle["model"].xi, np.hstack([w1, w0]))
    ic = sine_like if initial.startswith("sine") else cosine_like
    if initial.endswith("moving"):  # each case starts from its own sine-/cosine-like state
        start = np.array([ic(x, m.omega1[i0:], m.omega0[i0:]) for m in models]).T
    else:
        start = np.array([ic(x, w1[i0:, 0], w0[i0:, 0])] * nc).T

    def rhs(s, u):
        c = spline(s)
        return np.concatenate([u[nc:], -c[:nc] * u[nc:] - c[nc:] * u[:nc]])

    sol = solve_ivp(rhs, (x[0], x[-1]), start.ravel(), method="DOP853", rtol=1e-11,
                    atol=ATOL, t_eval=x)
    assert sol.success
    return x, start[:, 0], sol.y[:nc]


@pytest.fixture(scope="module", params=["sine", "cosine", "sine-moving"])
def shuttle_runs(request, shuttle):
    """GMS sensitivities and FD references; "-moving": y0, dy0 vary with p as sine-like."""
    initial = request.param
    x, (y0, dy0), y = numerical_solutions(shuttle, initial)
    m, i0 = shuttle["model"], shuttle["start"]
    w1, w0 = m.omega1[i0:], m.omega0[i0:]
    gms = solve_second_order(x, w1, w0, y0, dy0)
    err = gms.total - y[0]
    out = {"initial": initial, "x": x, "y": y[0], "gms": gms,
           "gms_error": np.max(np.abs(err)) / np.max(np.abs(y[0])),
           "gms_error_cycle": per_cycle_relative(x, gms.liouville, err, y[0]),
           "fd": {}, "fd_half": {}, "sens": {}}
    for k, par in enumerate(PITCH_PARAMETERS):
        j = 1 + 4 * k
        out["fd"][par] = (y[j] - y[j + 1]) / (2 * H)
        out["fd_half"][par] = (y[j + 2] - y[j + 3]) / H
        d1, d0 = (d[i0:] for d in pitch_coefficient_derivatives(m, par))
        moving = {}
        if initial.endswith("moving"):
            d_y0, d_dy0 = initial_condition_derivatives(x, w1, w0, d1, d0, "sine")
            moving = {"d_y0": d_y0, "d_dy0": d_dy0}
        out["sens"][par] = gms_sensitivity(x, w1, w0, d1, d0, y0, dy0, **moving)
    return out


@pytest.mark.parametrize("parameter", PITCH_PARAMETERS)
def test_pitch_coefficient_derivatives(shuttle, parameter):
    m = shuttle["model"]
    d1, d0 = pitch_coefficient_derivatives(m, parameter)
    j = 1 + 4 * PITCH_PARAMETERS.index(parameter)
    plus, minus = shuttle["models"][j], shuttle["models"][j + 1]
    fd1 = (plus.omega1 - minus.omega1) / (2 * H)
    fd0 = (plus.omega0 - minus.omega0) / (2 * H)
    # linear in the parameter: only rounding, ~1e-16 max|omega| / H = 1e-12 max|omega|
    # (measured <= 2e-9 of max|d omega0| for C_D, whose d omega0 is 6e-4 of omega0)
    for d, fd, w in ((d1, fd1, m.omega1), (d0, fd0, m.omega0)):
        scale = np.max(np.abs(w))
        assert np.max(np.abs(d - fd)) < 1e-8 * np.max(np.abs(d)) + 1e-11 * scale
    d1p, d0p = pitch_coefficient_derivatives(m.profile, parameter)  # from a profile
    np.testing.assert_array_equal(d1p, d1)
    np.testing.assert_array_equal(d0p, d0)


def test_gms_solution_accuracy(shuttle_runs):
    """How good the differentiated solution is, against the numerical one."""
    gms, y = shuttle_runs["gms"], shuttle_runs["y"]
    cyc = shuttle_runs["gms_error_cycle"]
    print(f"{shuttle_runs['initial']:12s} GMS error {shuttle_runs['gms_error']:.3e} of max|y|; "
          f"per cycle max {cyc.max():.3e} median {np.median(cyc):.3e}")
    # measured 1.96e-3 (sine), 1.95e-3 (cosine) of max|y|; per cycle <= 2.42e-3, median 1e-3
    assert shuttle_runs["gms_error"] < 3e-3
    assert cyc.max() < 3e-3
    # and within Olver's bound everywhere (bound / envelope grows from 5e-3 to 1.4e-2)
    assert gms.valid.all()
    assert np.all(np.abs(gms.total - y) <= gms.error_bound)


@pytest.mark.parametrize("parameter", PITCH_PARAMETERS)
def test_shuttle_sensitivity_against_numerical_fd(shuttle_runs, parameter):
    s = shuttle_runs["sens"][parameter]
    fd = shuttle_runs["fd_half"][parameter]
    rel = np.max(np.abs(s.dy - fd)) / np.max(np.abs(fd))
    cyc = per_cycle_relative(s.x, s.solution.liouville, s.dy - fd, fd)
    print(f"{shuttle_runs['initial']:12s} {parameter:14s} max|dS|/max|S_FD| {rel:.3e} "
          f"(GMS {shuttle_runs['gms_error']:.3e}); per cycle max {cyc.max():.3e} "
          f"median {np.median(cyc):.3e} (GMS {shuttle_runs['gms_error_cycle'].max():.3e})")
    assert s.valid.all()
    # The sensitivity is as accurate as the GMS solution it differentiates: measured 0.87-0.92
    # of the solution's error globally (max over the part, i.e. early, where y is largest)
    # and 0.96-1.07 of it cycle by cycle (down to y ~ 1e-16 at Mach 2.5); 1.5x margin.
    assert rel < 1.5 * shuttle_runs["gms_error"]
    assert cyc.max() < 1.5 * shuttle_runs["gms_error_cycle"].max()


@pytest.mark.parametrize("parameter", PITCH_PARAMETERS)
def test_finite_difference_step(shuttle_runs, parameter):
    fd, fd_half = shuttle_runs["fd"][parameter], shuttle_runs["fd_half"][parameter]
    step = np.max(np.abs(fd - fd_half)) / np.max(np.abs(fd_half))
    x, om = shuttle_runs["x"], shuttle_runs["gms"].liouville
    cyc = per_cycle_relative(x, om, fd - fd_half, fd_half)
    print(f"{shuttle_runs['initial']:12s} {parameter:14s} |FD(h) - FD(h/2)| {step:.2e}, "
          f"per cycle max {cyc.max():.2e}")
    # measured 5.6e-6 (C_m_alpha) and <= 2e-9 (others) globally, per cycle 1.15e-4
    # (C_m_alpha, the H^2 phase truncation estimated above) and <= 8e-7: the reference
    # FD(h/2), whose error is a third of that, is >= 60x more accurate than the comparison
    assert step < 1e-2 * shuttle_runs["gms_error"]
    assert cyc.max() < 0.1 * shuttle_runs["gms_error_cycle"].max()


@pytest.mark.parametrize("parameter", PITCH_PARAMETERS)
def test_fast_part_dominates(shuttle_runs, parameter):
    """R 7.2: the fast part yields most of the sensitivity."""
    s = shuttle_runs["sens"][parameter]
    # per-cycle maxima of the two (oscillating) contributions, cycles 1, 2, ...
    ratio = 1.0 / per_cycle_relative(s.x, s.solution.liouville, s.slow, s.fast)[1:]
    # fractional sensitivities of the complex solution (no zeros); S_f = 0 at x0
    frac = np.mean(np.abs(s.S_f) > 10 * np.abs(s.S_s))
    print(f"{shuttle_runs['initial']:12s} {parameter:14s} per-cycle max|fast| / max|slow| "
          f"median {np.median(ratio):.3g} min {ratio.min():.3g}; |S_f| > 10 |S_s| on "
          f"{frac:.4f} of the part")
    # measured: per-cycle ratio median 2.0e2-3.0e2 (1.4e4 for C_m_alpha), min 115 (from the
    # second cycle on); |S_f| > 10 |S_s| on 98.85 % (C_m_alpha: S_s is large at x0, S_f
    # still growing) to 99.97 % (all but x0) of the part
    assert np.median(ratio) > 100.0
    assert ratio.min() > 30.0
    assert frac > 0.95
