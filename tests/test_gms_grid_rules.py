"""GridRule against the full path's scipy / numpy rules, and against exact integrals."""

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson

from controllers.gms import propagate
from controllers.gms.clock import second_derivative
from controllers.gms.grid_rules import GridRule

EPS = np.finfo(float).eps
RNG = np.random.default_rng(7)


def grids():
    uneven = np.sort(np.r_[0.0, RNG.uniform(0.0, 3.0, 400), 3.0])
    return {
        "uniform-odd": np.linspace(0.0, 2.0, 2001),
        "uniform-even": np.linspace(-1.0, 3.0, 1000),
        "uneven-odd": uneven if uneven.size % 2 else uneven[:-1],
        "uneven-even": uneven if uneven.size % 2 == 0 else uneven[:-1],
        "three": np.array([0.0, 0.3, 1.0]),
        "four": np.array([0.0, 0.3, 1.0, 1.1]),
    }


@pytest.mark.parametrize("name", list(grids()))
def test_cumulative_equals_scipy_to_rounding(name):
    x = grids()[name]
    f = np.exp(np.sin(3.0 * x)) + 2.0
    ref = cumulative_simpson(f, x=x, initial=0.0)
    got = GridRule.on(x).cumulative(f)
    # Positive integrand: each cell's weights and sum are formed in a different order (a few
    # ulp of the cell), and the running sums are the same, so the difference is a few eps
    # times the running integral.
    assert np.all(np.abs(got - ref) <= 8.0 * EPS * np.abs(ref) + EPS)


@pytest.mark.parametrize("name", list(grids()))
def test_differences_equal_numpy_to_rounding(name):
    x = grids()[name]
    f = np.cos(2.0 * x) * np.exp(x)
    rule = GridRule.on(x)
    ref = np.gradient(f, x, edge_order=2)
    # Difference formulas amplify the rounding of f by max|f| / h.
    tol = 16.0 * EPS * np.max(np.abs(f)) / np.min(np.diff(x))
    assert np.all(np.abs(rule.derivative(f) - ref) <= tol)
    assert rule.start_slope(f) == pytest.approx(ref[0], abs=tol)


def test_stacks_are_rows():
    x = grids()["uneven-odd"]
    f = np.array([np.sin(x), x**2, np.exp(-x)])
    rule = GridRule.on(x)
    for i in range(3):
        assert np.array_equal(rule.cumulative(f)[i], rule.cumulative(f[i]))
        assert np.array_equal(rule.derivative(f)[i], rule.derivative(f[i]))
        assert np.array_equal(second_derivative(f, x)[i], second_derivative(f[i], x))


@pytest.mark.parametrize("name", ["uniform-even", "uneven-odd", "four"])
def test_quadratics_are_exact(name):
    # Each cell integrates the parabola through three nodes: exact for quadratics, and the
    # differences are exact for quadratics too (second-order formulas).
    x = grids()[name]
    f = 1.0 - 2.0 * x + 0.7 * x**2
    exact = (x - x[0]) - (x**2 - x[0] ** 2) + 0.7 * (x**3 - x[0] ** 3) / 3.0
    rule = GridRule.on(x)
    scale = np.max(np.abs(exact)) + 1.0
    assert np.allclose(rule.cumulative(f), exact, rtol=0.0, atol=64 * EPS * scale)
    assert np.allclose(rule.derivative(f), -2.0 + 1.4 * x, rtol=0.0,
                       atol=64 * EPS * np.max(np.abs(f)) / np.min(np.diff(x)))


def test_kept_rules_are_reused_only_for_an_equal_grid():
    x = np.linspace(0.0, 1.0, 101)
    rule = GridRule.on(x)
    assert GridRule.on(x.copy()) is rule  # an equal grid: the same rules
    assert GridRule.cached(x) is rule
    assert not rule.x.flags.writeable and rule.x is not x  # its own read-only copy
    assert all(not w.flags.writeable for w in rule._cell)
    x[40] += 1e-3  # changed in place: a different grid, new rules
    assert GridRule.cached(x) is None
    moved = GridRule.on(x)
    assert moved is not rule and np.array_equal(moved.x, x)
    assert np.array_equal(rule.x[40], np.linspace(0.0, 1.0, 101)[40])
    f = np.exp(x)
    ref = cumulative_simpson(f, x=x, initial=0.0)
    assert np.all(np.abs(moved.cumulative(f) - ref) <= 8.0 * EPS * np.abs(ref) + EPS)
    assert GridRule.cached(np.where(x == x[3], np.nan, x)) is None  # NaN never matches


@pytest.mark.parametrize("name", ["uniform-odd", "uneven-even", "three", "four"])
def test_cumulative_starts_from_initial_and_one_row_equals_the_stack(name):
    x = grids()[name]
    rule = GridRule.on(x)
    f = np.array([np.sin(x) + 2.0, x**2 + 1.0, np.exp(-x)])
    start = np.array([0.5, -3.0, 1e3])
    got = rule.cumulative(f, start)
    assert np.array_equal(got[:, 0], start)
    plain = rule.cumulative(f)
    # The running sum starts from the initial value: equal to it plus the integral to the
    # rounding of the running sums (a few eps of their size).
    size = np.abs(start)[:, None] + np.abs(plain)
    assert np.all(np.abs(got - (start[:, None] + plain)) <= 8.0 * EPS * size)
    for i in range(3):  # a stack of one (scalar code paths) gives the rows' bits
        assert np.array_equal(rule.cumulative(f[i:i + 1], start[i])[0], got[i])
        assert np.array_equal(rule.start_slope(f[i:i + 1]), rule.start_slope(f)[i:i + 1])


def test_only_valid_grids_are_kept():
    # GridRule.on does not check its grid; a kept grid vouches for equal grids in propagate,
    # so an invalid one must not be kept.
    bad = np.array([0.0, 2.0, 1.0, 3.0])
    GridRule.on(bad)
    assert GridRule.cached(bad) is None
    with pytest.raises(ValueError, match="strictly increasing"):
        propagate(bad, np.zeros(4), np.ones(4), 1.0, 0.0)
