"""The learned actor's float64 tanh (controllers.rl.actor.tanh)."""

from __future__ import annotations

import math

import numpy as np
import pytest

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
    theirs = np.array([math.tanh(x) for x in v])
    for ours in (tanh(v), tanh(v.reshape(1, -1))[0]):  # the numpy code and the compiled loop
        assert np.max(np.abs(ours - theirs)) <= 4 * 2.0**-52
        assert np.all(np.abs(ours) <= 1.0)


def test_tanh_is_odd_bit_for_bit_and_keeps_special_values():
    v = np.random.default_rng(3).normal(scale=5.0, size=(50, 64))
    assert tanh(-v).tobytes() == (-tanh(v)).tobytes()
    values = np.array([0.0, -0.0, np.inf, -np.inf, np.nan])
    for special in (tanh(values), tanh(values[None])[0]):
        assert special[0] == 0.0 and not np.signbit(special[0])
        assert special[1] == 0.0 and np.signbit(special[1])
        assert special[2] == 1.0 and special[3] == -1.0 and np.isnan(special[4])


def test_tanh_keeps_the_shape_and_leaves_its_input_alone():
    v = np.linspace(-2.0, 2.0, 24).reshape(2, 3, 4)
    before = v.copy()
    out = tanh(v)
    assert out.shape == v.shape and out.dtype == np.float64 and out is not v
    np.testing.assert_array_equal(v, before)


def test_the_compiled_tanh_is_the_numpy_formula(monkeypatch):
    """Where numba compiles it: the same operations on each element, and numpy's float64 exp
    is the C library's where numpy has no vectorised one of its own (all but AVX-512): then
    the same bits, checked when the two exps agree here; else within the bound above."""
    from controllers import jit

    if not jit.ENABLED:
        pytest.skip("numba is not installed (or disabled)")
    rng = np.random.default_rng(8)
    for shape in [(1, 5), (2, 64), (22, 64), (301, 7)]:
        v = rng.normal(scale=4.0, size=shape)
        v[0, 0] = -0.0
        ours = tanh(v)
        with monkeypatch.context() as m:
            m.setattr(jit, "ENABLED", False)
            numpy_path = tanh(v)
        x = -2.0 * np.abs(v).ravel()
        if np.exp(x).tobytes() == np.array([math.exp(t) for t in x]).tobytes():
            assert ours.tobytes() == numpy_path.tobytes(), shape
        else:  # pragma: no cover - numpy's own vectorised exp
            assert np.max(np.abs(ours - numpy_path)) <= 4 * 2.0**-52
        assert np.signbit(ours[0, 0])
