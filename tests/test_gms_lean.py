"""The lean path (propagate) against the full path, exact solutions and bad input."""

import re

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson
from scipy.interpolate import CubicSpline
from test_gms_reference import ExpCoefficient, bessel

from controllers.gms import (
    Differentiable,
    cosine_like,
    propagate,
    sine_like,
    solve_second_order,
)

EPS = np.finfo(float).eps
RNG = np.random.default_rng(3)
UNEVEN = np.sort(np.r_[0.0, RNG.uniform(0.0, 30.0, 1500), 30.0])


def cases():
    x = np.linspace(0.0, 2.0, 2001)
    xa = np.linspace(-12.0, -1.0, 777)
    xt = np.linspace(-3.0, 2.0, 600)
    return {
        "bessel-100": (x, np.zeros_like(x), 3e5 * np.exp(x)),
        "bessel-10000": (x, np.zeros_like(x), 3.3e8 * np.exp(x)),
        "damped": (x, 0.3 + 0.2 * np.sin(x), 400.0 * np.exp(x) + 3.0 * x),
        "airy": (xa, np.zeros_like(xa), -xa),
        "uneven": (UNEVEN, 0.1 + 0.05 * np.sin(0.1 * UNEVEN), 4.0 + np.sqrt(1.0 + UNEVEN)),
        "turning-point": (xt, np.full_like(xt, 0.2), 0.5 - xt),
        "exponential": (xa, np.zeros_like(xa), xa),
        "even-size": (xt[:-1], np.full(xt.size - 1, 0.2), 4.0 - xt[:-1]),
    }


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("start", [sine_like, cosine_like])
@pytest.mark.parametrize("name", list(cases()))
def test_lean_equals_full_path_to_rounding(name, start, order):
    x, w1, w0 = cases()[name]
    y0, dy0 = start(x, w1, w0)
    full = solve_second_order(x, w1, w0, y0, dy0, slow="full" if order == 1 else "second")
    lean = propagate(x, w1, w0, y0, dy0, order=order)
    assert np.array_equal(np.isnan(lean), np.isnan(full.total))  # same turning point cut
    ok = np.isfinite(full.total)
    assert ok.sum() >= 3
    # Same formulas, regrouped: the phase theta differs by a few eps * theta (its running
    # sum is the same, each cell rounds differently, and cos(theta - phi) rounds theta - phi),
    # the amplitude by a few eps. 8 eps (1 + theta) of the largest |y| covers both.
    theta = cumulative_simpson(np.sqrt(np.abs(full.liouville[ok])), x=x[ok], initial=0.0)
    scale = np.max(np.abs(full.total[ok]))
    tol = 8.0 * EPS * (1.0 + theta[-1]) * scale
    assert np.max(np.abs(lean[ok] - full.total[ok])) <= tol


def test_exact_derivatives_are_used_and_more_accurate():
    # Sampled omega0 gives P2 from second differences; the exact derivatives remove that error.
    x, c, w1, w0, y0, dy0, exact, envelope, _ = bessel(30.0)
    coef = ExpCoefficient(c, 1.0)
    assert isinstance(coef, Differentiable)
    sampled = propagate(x, w1, w0, y0, dy0, order=2)
    analytic = propagate(x, w1, coef, y0, dy0, order=2)
    assert not np.array_equal(sampled, analytic)
    u_s = np.max(np.abs(sampled - exact) / envelope)
    u_a = np.max(np.abs(analytic - exact) / envelope)
    assert u_a < u_s
    # First order: omega0 enters only through Omega'(x0) in the fit; the two agree to the
    # difference error of that slope, far below the first-order error itself.
    first_s = propagate(x, w1, w0, y0, dy0)
    first_a = propagate(x, w1, coef, y0, dy0)
    u1 = np.max(np.abs(first_s - exact) / envelope)
    assert np.max(np.abs(first_s - first_a) / envelope) < 1e-3 * u1


def test_spline_coefficients_give_their_own_derivatives():
    # A cubic spline of the damped case: the lean path differentiates the spline exactly, so
    # it must equal the lean path fed with the spline's derivative samples by hand.
    x = np.linspace(0.0, 2.0, 801)
    knots = np.linspace(0.0, 2.0, 41)
    s1 = CubicSpline(knots, 0.3 + 0.2 * np.sin(knots))
    s0 = CubicSpline(knots, 400.0 * np.exp(knots))

    class ByHand:
        def __init__(self, spline):
            self.spline = spline

        def __call__(self, t):
            return self.spline(t)

        def derivative(self, nu=1):
            return lambda t: self.spline(t, nu)

    a = propagate(x, s1, s0, 0.0, 20.0, order=2)
    b = propagate(x, ByHand(s1), ByHand(s0), 0.0, 20.0, order=2)
    assert np.array_equal(a, b)
    # and differs from the sampled path only by the difference error (sub-percent of y here)
    c = propagate(x, s1(x), s0(x), 0.0, 20.0, order=2)
    assert 0.0 < np.max(np.abs(a - c)) < 1e-2 * np.max(np.abs(c))


def test_numpy_scalars_and_lists_accepted():
    x, w1, w0 = cases()["damped"]
    ref = propagate(x, w1, w0, 0.0, 1.0)
    assert np.array_equal(ref, propagate(list(x), list(w1), w0, np.float32(0.0), np.int64(1)))
    assert np.array_equal(ref, propagate(x, w1, w0, 0.0, 1.0, order=np.int64(1)))


X = np.linspace(0.0, 1.0, 11)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"x": X.reshape(1, -1)}, "1-D"),
        ({"x": np.r_[X[:5], X[4], X[6:]]}, r"strictly increasing: x\[4\]"),
        ({"omega1": np.zeros(10)}, r"omega1 must have the shape of x \(11,\), got \(10,\)"),
        ({"omega0": np.r_[np.ones(3), np.nan, np.ones(7)]}, r"omega0\[3\] = nan at x=0.3"),
        ({"omega1": X * 1j}, "omega1 must be real"),
        ({"y0": np.nan}, "y0 = nan"),
        ({"dy0": "fast"}, "dy0 must be a real number, got 'fast'"),
        ({"order": 3}, "order must be 1 or 2, got 3"),
        ({"order": 1.0}, "order must be 1 or 2, got 1.0"),
        ({"order": True}, "order must be 1 or 2, got True"),
    ],
)
def test_bad_input_raises(kwargs, match):
    args = {"x": X, "omega1": np.zeros(11), "omega0": np.ones(11), "y0": 1.0, "dy0": 0.0}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        propagate(**args)


def test_bad_derivative_is_named():
    class Broken(ExpCoefficient):
        def derivative(self, nu=1):
            return lambda x: np.full_like(x, np.nan) if nu == 2 else np.ones_like(x)

    with pytest.raises(ValueError, match=r"omega0 derivative 2\[0\] = nan"):
        propagate(X, np.zeros(11), Broken(1.0, 1.0), 1.0, 0.0, order=2)


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("index", [0, 1, 5, 9, 10])
@pytest.mark.parametrize(("name", "base"), [("omega1", 0.0), ("omega1", 0.1), ("omega0", 1.0)])
def test_non_finite_coefficient_is_named_wherever_it_is(name, base, index, value):
    # The float64 fast path (a finite sum means finite entries) must refuse what the entry by
    # entry check refuses, with the same message, flat or damped, at the ends and inside.
    args = {"omega1": np.zeros(11), "omega0": np.ones(11)}
    arr = np.full(11, base if name == "omega1" else 1.0)
    arr[index] = value
    args[name] = arr
    where = re.escape(f"{name}[{index}] = {value!r} at x={float(X[index])!r} is not finite")
    with pytest.raises(ValueError, match=where):
        propagate(X, args["omega1"], args["omega0"], 1.0, 0.0)


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("index", [0, 1, 5, 9, 10])
def test_non_finite_grid_is_named_also_next_to_a_kept_one(index, value):
    propagate(X, np.zeros(11), np.ones(11), 1.0, 0.0)  # X's rules are now kept
    x = X.copy()
    x[index] = value
    with pytest.raises(ValueError, match=re.escape(f"x[{index}] = {value!r} is not finite")):
        propagate(x, np.zeros(11), np.ones(11), 1.0, 0.0)


def test_other_dtypes_and_an_overflowing_sum_take_the_checked_path():
    # int and float32 inputs are converted as before; a float64 omega0 whose sum overflows
    # fails the fast test but is valid, and gives what the entry-by-entry path gives.
    x = np.arange(11)
    ref = propagate(x.astype(float), np.zeros(11), np.full(11, 4.0), 1.0, 0.0)
    assert np.array_equal(ref, propagate(x, np.zeros(11, dtype=int), np.full(11, 4), 1.0, 0.0))
    assert np.array_equal(ref, propagate(x.astype(np.float32), np.zeros(11, dtype=np.float32),
                                         np.full(11, 4.0, dtype=np.float32), 1.0, 0.0))
    big = np.full(11, 1.7e307)
    with np.errstate(all="ignore"):
        assert not np.isfinite(big.sum())
        assert np.array_equal(propagate(X, np.zeros(11), big, 1.0, 0.0),
                              propagate(list(X), [0.0] * 11, list(big), 1.0, 0.0),
                              equal_nan=True)


def test_flat_and_damped_paths_agree_where_they_meet():
    # omega1 = 0 exactly skips the damping terms; a damping of 1e-300 takes the general path
    # and must give the same total to rounding (its terms are below the last place).
    x, _, w0 = cases()["bessel-100"]
    flat = propagate(x, np.zeros_like(x), w0, 0.0, 1.0)
    damped = propagate(x, np.full_like(x, 1e-300), w0, 0.0, 1.0)
    assert np.allclose(flat, damped, rtol=0.0, atol=1e-12 * np.max(np.abs(flat)))
