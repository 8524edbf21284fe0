"""Error-control function, growth factor and the validity criterion."""

import numpy as np
import pytest

from controllers.gms import error_control, slowness, validity
from controllers.gms.bounds import bound_growth
from controllers.gms.clock import derivative, second_derivative


def test_error_control_matches_closed_form_for_exponential_invariant():
    # Omega = c e^{lam x}: Omega^-1/4 (Omega^-1/4)'' = lam^2/16 c^-1/2 e^{-lam x/2}, so
    # F = (lam/8) c^-1/2 (1 - e^{-lam x/2}).
    c, lam = 50.0, 1.3
    x = np.linspace(0.0, 3.0, 3001)
    p = c * np.exp(lam * x)
    dp = derivative(p, x)
    f = error_control(x, p, dp, second_derivative(p, x))
    exact = lam / 8 / np.sqrt(c) * (1 - np.exp(-lam * x / 2))
    # Trapezoid and differences are O(h^2) relative with scale 1/lam: (lam h)^2 = 1.7e-6.
    assert np.allclose(f, exact, rtol=1e-5, atol=0)


def test_error_control_includes_the_reference_mismatch():
    # P constant, g = P - Omega constant: F = |g| P^-1/2 x (Olver's g f^-1/2 term).
    x = np.linspace(0.0, 2.0, 201)
    p, g = np.full_like(x, 4.0), np.full_like(x, 0.3)
    f = error_control(x, p, np.zeros_like(x), np.zeros_like(x), g)
    assert np.allclose(f, 0.15 * x, rtol=1e-14, atol=1e-15)


def test_bound_growth_oscillatory_and_exponential():
    f = np.array([0.0, 1e-12, 0.5, 2.0])
    assert np.allclose(bound_growth(f, True), np.expm1(f), rtol=1e-15)
    assert np.allclose(bound_growth(f, False), np.exp(f / 2) - 1, rtol=1e-12)
    assert bound_growth(f, True)[1] == pytest.approx(1e-12, rel=1e-10)


def test_bound_growth_is_infinite_past_overflow_without_a_warning():
    import warnings

    f = np.array([1.0, 800.0, np.inf])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # an overflow warning would fail here
        g = bound_growth(f, True)
        h = bound_growth(np.array([1500.0]), False)  # e^750 - 1 overflows too
    assert g[0] == pytest.approx(np.e - 1.0, rel=1e-15) and np.isposinf(g[1:]).all()
    assert np.isposinf(h).all()


def test_slowness_airy():
    x = np.linspace(-9.0, -1.0, 5)
    assert np.allclose(slowness(-x, -np.ones_like(x)), np.abs(x) ** -1.5, rtol=1e-15)


def test_validity_is_a_prefix_and_names_its_reason():
    x = np.linspace(0.0, 1.0, 11)
    p = np.ones(11)
    rho = np.full(11, 0.1)
    rho[6] = 2.0  # a fast spot in the middle: not claimed from there on, even where slow again
    f = np.linspace(0.0, 0.1, 11)
    v = validity(x, 11, p, rho, f, rho_max=1.0, f_max=1.0, cell_max=0.25)
    assert list(v.mask) == [True] * 6 + [False] * 5
    assert "slowness" in v.reason and "x=0.6" in v.reason
    v = validity(x, 8, p[:8], rho[:8] * 0, f[:8], rho_max=1.0, f_max=0.05, cell_max=0.25)
    assert list(v.mask) == [True] * 6 + [False] * 5  # F = 0.06 > 0.05 at x = 0.6
    assert "error control" in v.reason
    p2 = p.copy()
    p2[4:] = 2.0  # a jump of 100 % across one cell: the grid does not resolve P
    v = validity(x, 11, p2, rho * 0, f * 0, rho_max=1.0, f_max=1.0, cell_max=0.25)
    assert list(v.mask) == [True] * 4 + [False] * 7 and "grid too coarse" in v.reason
    v = validity(x, 3, p[:3], rho[:3], f[:3], rho_max=1.0, f_max=1.0, cell_max=0.25)
    assert list(v.mask) == [True] * 3 + [False] * 8 and v.reason == ""
