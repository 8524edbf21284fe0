"""Clock, Liouville invariant, literal slow factor and grid calculus against exact answers."""

import numpy as np
import pytest

from controllers.gms import clock, discriminant, gms_slow_factor, liouville_invariant
from controllers.gms.clock import cumulative_integral, derivative


def test_clock_solves_the_characteristic_equation_on_a_continuous_branch():
    x = np.linspace(-3.0, 3.0, 601)
    w1 = 1.0 + 0.5 * np.sin(x)
    w0 = x  # q changes sign: complex clock for large x, real for small x
    k = clock(w1, w0)
    assert np.allclose(k**2 + w1 * k + w0, 0.0, rtol=0.0, atol=1e-13)
    assert np.all(k.imag >= 0.0)
    real = discriminant(w1, w0) < 0
    other = -w1 - k  # the second root
    assert np.all(k.real[real] >= other.real[real])  # the larger real root
    # Continuous through the turning point: steps no larger than elsewhere (sqrt behaviour
    # gives |dk| ~ sqrt(|q'| h) there).
    assert np.max(np.abs(np.diff(k))) < 5 * np.sqrt(np.max(np.abs(np.diff(discriminant(w1, w0)))))


def test_liouville_invariant_second_order_accurate():
    x = np.linspace(0.0, 5.0, 501)
    w1, w0 = np.sin(x), 2.0 + 0.0 * x
    exact = 2.0 - np.sin(x) ** 2 / 4 - np.cos(x) / 2
    h = x[1] - x[0]
    # Central differences: error h^2/6 |omega1'''| <= h^2/6, halved; one-sided ends h^2/3.
    assert np.max(np.abs(liouville_invariant(x, w1, w0) - exact)) <= h**2 / 3


def test_slow_factor_solves_the_first_order_extended_equation():
    # k' A + (2k + omega1) A' = 0, checked with independent finite differences.
    x = np.linspace(0.0, 4.0, 4001)
    w1 = 0.3 + 0.1 * x
    w0 = 25.0 * np.exp(0.5 * x)
    a = gms_slow_factor(x, w1, w0)
    k = clock(w1, w0)
    dk, da = np.gradient(k, x), np.gradient(a, x)
    residual = dk * a + (2 * k + w1) * da
    scale = np.abs(dk * a)
    # O(h^2) differences of functions varying on the scale 1/0.5: h^2 * 0.25 relative, 10x.
    assert np.max(np.abs(residual[1:-1]) / scale[1:-1]) <= 10 * (x[1] - x[0]) ** 2
    # Its modulus is D^-1/4 (up to the constant 2^-1/2 * 4^1/4 = 1).
    d = np.abs(w1**2 - 4 * w0)
    phase_integral = np.abs(a) * d**0.25
    assert np.allclose(phase_integral, 1.0, rtol=1e-12)


def test_cumulative_integral_simpson_exact_for_quadratics_on_uneven_grid():
    x = np.sort(np.random.default_rng(1).uniform(0.0, 2.0, 41))
    got = cumulative_integral(1.0 + x + 3 * x**2, x)
    exact = (x - x[0]) + (x**2 - x[0] ** 2) / 2 + (x**3 - x[0] ** 3)
    assert np.allclose(got, exact, rtol=0, atol=1e-13)


@pytest.mark.parametrize("edge_order", [2])
def test_derivative_exact_for_quadratics(edge_order):
    x = np.sort(np.random.default_rng(2).uniform(0.0, 2.0, 41))
    assert np.allclose(derivative(2 + x - x**2, x, edge_order), 1 - 2 * x, rtol=0, atol=1e-11)
