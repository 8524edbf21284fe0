"""The learned actor's float64 tanh (controllers.rl.actor.tanh)."""

from __future__ import annotations

import math

import numpy as np

from controllers.rl.actor import tanh


def test_tanh_is_within_a_few_units_of_1_of_the_c_library():
    """Against math.tanh (the C library's), element by element: over a fine grid and where
    the formula's parts change regime (|v| near 0, where 1 - e cancels; near 19, where tanh
    rounds to 1; far out, where exp(-2|v|) underflows). With e within a unit in its last
    place (numpy's exp) and the sum, difference and quotient each rounded, the error is at
    most 2 de + 3 * 2^-53 <= 3.5 * 2^-52 (d tanh / de = -2 / (1 + e)^2, e <= 1), and the C
    library's own is below 2^-53: the bound is 4 * 2^-52 (8.9e-16). Measured: 2.2e-16."""
    v = np.concatenate([np.linspace(-40.0, 40.0, 400_001), np.geomspace(1e-300, 1e-3, 2_000),
                        -np.geomspace(1e-300, 1e-3, 2_000), np.linspace(18.0, 20.0, 2_001),
                        [710.0, -710.0, 1e308, -1e308]])
    ours = tanh(v)
    theirs = np.array([math.tanh(x) for x in v])
    assert np.max(np.abs(ours - theirs)) <= 4 * 2.0**-52
    assert np.all(np.abs(ours) <= 1.0)


def test_tanh_is_odd_bit_for_bit_and_keeps_special_values():
    v = np.random.default_rng(3).normal(scale=5.0, size=(50, 64))
    assert tanh(-v).tobytes() == (-tanh(v)).tobytes()
    special = tanh(np.array([0.0, -0.0, np.inf, -np.inf, np.nan]))
    assert special[0] == 0.0 and not np.signbit(special[0])
    assert special[1] == 0.0 and np.signbit(special[1])
    assert special[2] == 1.0 and special[3] == -1.0 and np.isnan(special[4])


def test_tanh_keeps_the_shape_and_leaves_its_input_alone():
    v = np.linspace(-2.0, 2.0, 24).reshape(2, 3, 4)
    before = v.copy()
    out = tanh(v)
    assert out.shape == v.shape and out.dtype == np.float64 and out is not v
    np.testing.assert_array_equal(v, before)
