"""The second-order GMS correction (slow="second", order=2) against exact answers.

Exact reference: omega0 = c e^{lambda x} (Bessel J0, Y0 of t = (2 sqrt(c)/lambda) e^{lambda x/2}).
The corrected invariant is P2 = Omega + lambda^2/16 exactly there, so its phase is
int sqrt(1 + 1/(4 t^2)) dt = t - 1/(8t) + 1/(384 t^3) + O(t^-5), while Hankel's expansion of the
exact phase is t - pi/4 - 1/(8t) + 25/(384 t^3) + O(t^-5). Matched at x0, the error is the
phase error (24/384)(1/t0^3 - 1/t^3) = (1/16)(1/t0^3 - 1/t^3), with relative corrections
O(1/t0^2) (<= 1e-3 at 10 cycles, t0 = 36.6); the amplitude error is O(t^-4). First order
gives (1/8)(1/t0 - 1/t) (tests/test_gms_second_order.py).
"""

import numpy as np
import pytest
from test_gms_second_order import (
    EPS,
    bessel_reference,
    linear_damping_case,
    nonlinear_damping_case,
    reference_tolerance,
)

from controllers.gms import propagate, sine_like, solve_second_order

LAM, SPAN = 1.0, 2.0


class ExpCoefficient:
    """c exp(lam x) with its exact derivatives (the Differentiable protocol)."""

    def __init__(self, c, lam):
        self.c, self.lam = c, lam

    def __call__(self, x):
        return self.c * np.exp(self.lam * x)

    def derivative(self, nu=1):
        return lambda x: self.c * self.lam**nu * np.exp(self.lam * x)


def bessel(cycles, points_per_cycle=30):
    t0 = 2.0 * np.pi * cycles / (np.exp(LAM * SPAN / 2.0) - 1.0)
    c = (LAM * t0 / 2.0) ** 2
    x = np.linspace(0.0, SPAN, int(points_per_cycle * cycles) + 200)
    w1, w0 = np.zeros_like(x), c * np.exp(LAM * x)
    y0, dy0 = sine_like(x, w1, w0)
    exact, envelope, t = bessel_reference(x, c, LAM, 0.0, np.zeros_like(x), 0.0, y0, dy0)
    return x, c, w1, w0, y0, dy0, exact, envelope, t


def predicted(t):
    return (1.0 / t[0] ** 3 - 1.0 / t[-1] ** 3) / 16.0


def test_second_order_error_is_the_predicted_third_order_phase_error():
    cycles = np.array([10.0, 30.0, 100.0])
    worst = []
    for n in cycles:
        x, c, w1, _, y0, dy0, exact, envelope, t = bessel(n)
        # exact derivatives of omega0: no difference error in P2 (tested separately below)
        y = propagate(x, w1, ExpCoefficient(c, LAM), y0, dy0, order=2)
        u = np.max(np.abs(y - exact) / envelope)
        worst.append(u)
        # O(1/t0^2) corrections (<= 1e-3) plus Simpson's O(h^4) phase error: 1 %.
        assert u == pytest.approx(predicted(t), rel=0.01)
    slope = np.polyfit(np.log(cycles), np.log(worst), 1)[0]
    # At a fixed span t_end/t0 is fixed, so the error is proportional to t0^-3 ~ cycles^-3:
    # the O(1/lambda^2) is met with an order to spare.
    assert slope == pytest.approx(-3.0, abs=0.02)


@pytest.mark.parametrize("cycles", [10.0, 100.0])
def test_full_path_second_order_on_samples(cycles):
    x, _, w1, w0, y0, dy0, exact, envelope, t = bessel(cycles, points_per_cycle=100)
    second = solve_second_order(x, w1, w0, y0, dy0, slow="second")
    first = solve_second_order(x, w1, w0, y0, dy0, slow="full")
    u2 = np.max(np.abs(second.total - exact) / envelope)
    u1 = np.max(np.abs(first.total - exact) / envelope)
    # Sampled coefficients: P2 is built from second differences of omega0 (O(h^2), worst at the
    # extrapolated ends), measured 0.4-1 % above the prediction at 100 points per cycle: 3 %.
    assert u2 == pytest.approx(predicted(t), rel=0.03)
    # (1/8)/t0 against (1/16)/t0^3: the gain is 2 t0^2 (2.7e3 at 10 cycles).
    assert u1 / u2 > t[0] ** 2


def test_second_order_is_ten_times_better_at_a_thousand_cycles():
    # The target, on the benchmark's grid (2001 points for 1000 cycles, 2 per cycle).
    x, _, w1, w0, y0, dy0, exact, envelope, t = bessel(1000.0, points_per_cycle=0)
    x = np.linspace(0.0, SPAN, 2001)
    t0 = t[0]
    c = (LAM * t0 / 2.0) ** 2
    w1, w0 = np.zeros_like(x), c * np.exp(LAM * x)
    y0, dy0 = sine_like(x, w1, w0)
    exact, envelope, t = bessel_reference(x, c, LAM, 0.0, np.zeros_like(x), 0.0, y0, dy0)
    u1 = np.max(np.abs(propagate(x, w1, w0, y0, dy0) - exact) / envelope)
    u2 = np.max(np.abs(propagate(x, w1, w0, y0, dy0, order=2) - exact) / envelope)
    assert u1 == pytest.approx(1.0 / (8.0 * t0) * (1.0 - np.exp(-1.0)), rel=0.05)
    assert u2 < u1 / 10.0
    # u2 is at the level of the phase rounding (eps t per radian, t ~ 1e4), not the prediction
    # (1e-12): it must not exceed a generous multiple of it.
    assert u2 < 1e3 * EPS * t[-1]


def test_second_order_with_damping_matches_the_prediction():
    # Omega = C5 e^{lambda x} exactly (omega1 linear), so the same phase error applies.
    x, w1, w0, _, y0, dy0, exact, envelope, t = linear_damping_case()
    sol = solve_second_order(x, w1, w0, y0, dy0, slow="second")
    u = np.max(np.abs(sol.total - exact) / envelope)
    # 4000 points for ~60 cycles: about the 100-per-cycle grid above, so 3 %.
    assert u == pytest.approx(predicted(t), rel=0.03)


@pytest.mark.parametrize("cycles", [10.0, 100.0, 1000.0])
def test_second_order_bound_holds(cycles):
    x, _, w1, w0, y0, dy0, exact, envelope, t = bessel(cycles)
    sol = solve_second_order(x, w1, w0, y0, dy0, slow="second")
    err = np.abs(sol.total - exact)
    assert sol.valid.all()
    assert np.all(err <= sol.error_bound + reference_tolerance(t, envelope))
    # Olver's part alone is sharp: F2 = int |a2 a2'' - g a2^2| ~ 2x the error, as F ~ 2x the
    # first-order error (the growth e^F - 1 ~ F on the unit envelope).
    if cycles <= 100.0:  # at 1000 cycles the error is rounding, below F2
        assert 1.0 <= sol.error_control[-1] / np.max(err / envelope) <= 3.0


def test_second_order_bound_holds_for_nonlinear_damping():
    x, w1, w0, ref = nonlinear_damping_case()
    second = solve_second_order(x, w1, w0, 1.0, 0.0, slow="second")
    first = solve_second_order(x, w1, w0, 1.0, 0.0, slow="full")
    assert second.valid.all()
    err2 = np.abs(second.total - ref)
    # solve_ivp at rtol 1e-11: good to ~1e-10 of the unit response.
    assert np.all(err2 <= second.error_bound + 1e-10)
    # The error control drops from F1 = 1e-2 (density ~ slowness^2) to F2 = 6e-4 (~ slowness^4
    # with omega1 terms); each error is about F/2 of the envelope (Bessel above), so the error
    # falls at least half as much as F does.
    f1, f2 = first.error_control[-1], second.error_control[-1]
    assert f2 < f1 / 10.0
    assert np.max(err2) < 2.0 * (f2 / f1) * np.max(np.abs(first.total - ref))


def test_second_order_stops_where_the_correction_breaks_down():
    # omega0 = x on [-10, 1]: exponential side (Omega = x < 0) up to the turning point at 0.
    # With s = -x, a1''/a1 = 5/(16 s^2), so P2 = -s + 5/(16 s^2) changes sign before Omega
    # does, at s = (5/16)^(1/3) = 0.679; the correction is void from there on.
    x = np.linspace(-10.0, 1.0, 1101)
    sol = solve_second_order(x, np.zeros_like(x), x, 1.0, 0.0, slow="second")
    lean = propagate(x, np.zeros_like(x), x, 1.0, 0.0, order=2)
    first_nan = int(np.flatnonzero(np.isnan(sol.total))[0])
    assert x[first_nan - 1] < -(5.0 / 16.0) ** (1.0 / 3.0) <= x[first_nan]
    assert np.array_equal(np.isnan(lean), np.isnan(sol.total))
    assert any("NaN from" in w for w in sol.warnings)
    assert any(f"P2 changes sign at x={x[first_nan]:.6g}" in w for w in sol.warnings)
