"""hypergym.flight.rk4.rk4_step against its exact answers."""

import numpy as np
import pytest

from hypergym.flight.rk4 import rk4_step


def test_quadrature_of_a_quartic_is_exact():
    # x' = f(t) alone: RK4 is Simpson's rule, exact for polynomials of degree 3
    def f(t, x):
        return np.array([4.0 * t**3 - 3.0 * t**2 + 1.0])

    x1 = rk4_step(f, 0.5, np.array([2.0]), 0.75)
    t0, t1 = 0.5, 1.25
    exact = 2.0 + (t1**4 - t1**3 + t1) - (t0**4 - t0**3 + t0)
    assert x1[0] == pytest.approx(exact, rel=1e-15)


def test_linear_step_is_the_stability_polynomial():
    lam, h = -0.7 + 2.0j, 0.3
    z = lam * h
    x1 = rk4_step(lambda t, x: lam * x, 0.0, np.array([1.0 + 0.0j]), h)
    assert x1[0] == pytest.approx(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24, rel=1e-15)
