"""propagate_batch against M single calls, and its input checks."""

import numpy as np
import pytest

from controllers.gms import propagate, propagate_batch, sine_like

RNG = np.random.default_rng(11)
X = np.linspace(0.0, 2.0, 1001)


def profiles(m):
    """Randomised damped Bessel-like profiles; row 1 has a turning point, row 2 starts
    exponential (omega0 < omega1^2/4)."""
    gain = RNG.uniform(100.0, 2e4, m)
    w1 = RNG.uniform(0.0, 0.4, (m, 1)) + RNG.uniform(-0.1, 0.1, (m, 1)) * np.sin(X)
    w0 = gain[:, None] * np.exp(RNG.uniform(0.5, 1.5, (m, 1)) * X)
    w0[1] = 50.0 * (1.2 - X)  # changes sign at x = 1.2
    w0[2] = -5.0 + 0.0 * X  # q < 0 everywhere
    return w1, w0


@pytest.mark.parametrize("order", [1, 2])
def test_batch_equals_single_calls(order):
    m = 25
    w1, w0 = profiles(m)
    y0 = RNG.normal(size=m)
    dy0 = np.array([sine_like(X, w1[i], w0[i])[1] for i in range(m)])
    batch = propagate_batch(X, w1, w0, y0, dy0, order=order)
    assert batch.shape == (m, X.size)
    single = np.array([propagate(X, w1[i], w0[i], y0[i], dy0[i], order=order)
                       for i in range(m)])
    # One kernel for both: the rows see the same operations on the same numbers. numpy's
    # elementwise operations and cumsum along the last axis do not mix rows, so the results
    # are identical (NaN in the same places: row 1 past its turning point).
    assert np.array_equal(batch, single, equal_nan=True)
    assert np.isnan(batch[1, X > 1.2]).all() and np.isfinite(batch[1, X < 1.19]).all()
    assert np.isfinite(batch[2]).all()


def test_shared_coefficients_and_initial_conditions_broadcast():
    w1, w0 = profiles(4)
    batch = propagate_batch(X, w1[0], w0, 0.5, np.float32(2.0))  # (N,) omega1, scalar y0, dy0
    for i in range(4):
        assert np.array_equal(batch[i], propagate(X, w1[0], w0[i], 0.5, 2.0), equal_nan=True)
    one = propagate_batch(X, w1[0], w0[0], 0.5, 2.0)
    assert one.shape == (1, X.size)


def test_callable_stack():
    gains = np.array([1e3, 4e3, 9e3])
    batch = propagate_batch(X, np.zeros(X.size), lambda x: gains[:, None] * np.exp(x), 0.0, 1.0)
    for i, g in enumerate(gains):
        assert np.array_equal(batch[i], propagate(X, np.zeros(X.size), g * np.exp(X), 0.0, 1.0))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"omega0": np.ones((3, 5))}, r"omega0 must have shape \(M, 1001\) .* got \(3, 5\)"),
        ({"omega1": np.zeros((2, 3, 1001))}, r"omega1 must have shape .* got \(2, 3, 1001\)"),
        ({"omega1": np.zeros((0, 1001))}, r"got \(0, 1001\)"),
        ({"y0": np.zeros(4)}, r"batch sizes do not match \(omega1: 3, omega0: 3, y0: 4, dy0: 3\)"),
        ({"dy0": np.zeros((3, 1))}, r"dy0 must be a number or a 1-D array .* shape \(3, 1\)"),
        ({"omega0": np.where(np.arange(3)[:, None] * np.arange(1001) == 34, np.nan, 1.0)},
         r"omega0\[1, 34\] = nan is not finite"),
        ({"y0": np.array([1.0, np.inf, 0.0])}, r"y0\[1\] = inf is not finite"),
        ({"omega1": np.zeros((3, 1001), dtype=complex)}, "omega1 must be real"),
        ({"order": 0}, "order must be 1 or 2, got 0"),
        ({"x": np.linspace(1.0, 0.0, 1001)}, "strictly increasing"),
    ],
)
def test_bad_input_raises(kwargs, match):
    args = {"x": X, "omega1": np.zeros((3, X.size)), "omega0": np.ones((3, X.size)),
            "y0": 1.0, "dy0": np.zeros(3)}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        propagate_batch(**args)


@pytest.mark.parametrize("order", [1, 2])
def test_undamped_rows_among_damped_ones_equal_their_single_calls(order):
    # The stack takes the damped path (its damping is not zero everywhere); a zero row's
    # damping terms are then exact zeros and ones, so it must give the bits of the single
    # call, which takes the undamped path.
    w1, w0 = profiles(6)
    w1[[0, 3]] = 0.0
    w0[1], w0[2] = w0[4], w0[5]  # no turning points here
    batch = propagate_batch(X, w1, w0, 0.3, 1.0, order=order)
    for i in range(6):
        assert np.array_equal(batch[i], propagate(X, w1[i], w0[i], 0.3, 1.0, order=order))
