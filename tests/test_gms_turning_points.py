"""Sign-change location and the domain of a first-order solution."""

import numpy as np

from controllers.gms import first_sign_change, locate_sign_changes


def test_linear_sign_change_located_exactly():
    x = np.linspace(-1.0, 2.0, 31)
    assert locate_sign_changes(x, 0.35 - x) == np.array([0.35])


def test_several_crossings_second_order_accurate():
    x = np.linspace(0.1, 10.0, 1001)
    found = locate_sign_changes(x, np.sin(x))
    exact = np.pi * np.arange(1, 4)
    # Linear interpolation of sin near a root: error h^2 |p''/p'| / 8 = 0 at the root to
    # second order -- it is third order here; h^2 is a safe bound.
    assert found.shape == exact.shape
    assert np.max(np.abs(found - exact)) <= (x[1] - x[0]) ** 2


def test_zero_runs_reported_once_and_domain():
    x = np.arange(8.0)
    p = np.array([2.0, 1.0, 0.0, 0.0, 1.0, -1.0, -2.0, 3.0])
    assert list(locate_sign_changes(x, p)) == [2.0, 4.5, 6 + 2 / 5]
    assert first_sign_change(p) == 2  # a zero ends the domain
    assert first_sign_change(np.ones(5)) == 5
    assert first_sign_change(np.array([0.0, 1.0])) == 0
    assert first_sign_change(-np.ones(3)) == 3
