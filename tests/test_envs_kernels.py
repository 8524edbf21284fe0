"""The float kernels of the scalar env round exactly as the batched einsum kernels do.

The batched kernels (``step_rows``, ``quadratic_rows``) are what the vector env runs; the
scalar env runs generated float functions that must add the same products in the same order.
Operands span many binades, so that any other order of addition would round differently.
"""

from __future__ import annotations

import gc
import math

import numpy as np
import pytest

from hypergym.envs.kernels import (
    einsum_order_holds,
    float_inside,
    float_matvec,
    float_observer,
    float_quadratic,
    lane_order,
    quadratic_rows,
    step_rows,
    step_tuples,
)

pytestmark = pytest.mark.skipif(not einsum_order_holds(),
                                reason="this numpy build's einsum adds in another order")


def _wide(rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
    return rng.standard_normal(shape) * np.exp2(rng.integers(-40, 40, shape))


@pytest.mark.parametrize("length", [1, 2, 3, 7, 8, 9, 15, 16, 17, 23, 33])
def test_lane_order_covers_every_product_once(length):
    order = lane_order(length)
    assert sorted(i for lane in order for i in lane) == list(range(length))


@pytest.mark.parametrize(("n", "length"), [(2, 3), (4, 6), (4, 9), (8, 11), (8, 17)])
def test_float_matvec_equals_step_rows_bit_for_bit(n, length):
    rng = np.random.default_rng(n * 100 + length)
    f = float_matvec(n, length)
    for _ in range(200):
        M, z = _wide(rng, (1, n, length)), _wide(rng, (1, length))
        assert f(M[0].ravel().tolist(), z[0].tolist()) == tuple(step_rows(M, z)[0].tolist())


@pytest.mark.parametrize("n", [1, 3, 4, 8])
@pytest.mark.parametrize("diagonal", [False, True])
def test_float_quadratic_equals_quadratic_rows_bit_for_bit(n, diagonal):
    rng = np.random.default_rng(n)
    for _ in range(100):
        W = np.diag(_wide(rng, (n,))) if diagonal else _wide(rng, (n, n))
        x = _wide(rng, (1, n))
        assert float_quadratic(W)(x[0].tolist()) == quadratic_rows(x, W)[0]


def test_float_quadratic_skips_zeros_without_changing_a_zero_sign():
    # an accumulator from +0.0 never holds -0.0, so skipped zero products change nothing
    W = np.diag([1.0, 0.0, 2.0])
    for x in ([0.0, -0.0, 0.0], [-0.0, -0.0, -0.0], [-0.0, 5.0, 0.0]):
        got = float_quadratic(W)(x)
        ref = quadratic_rows(np.array([x]), W)[0]
        assert math.copysign(1.0, got) == math.copysign(1.0, ref) and got == ref


def test_float_observer_clips_as_the_batched_observation():
    scale, high = np.array([2.0, -3.0, 0.5]), np.array([1.0, 2.0, 0.25])
    f = float_observer(scale, high)
    for x in ([0.1, 0.2, 0.3], [10.0, -10.0, 1.0], [math.nan, 0.0, -1.0]):
        v = np.asarray(x) * scale
        np.fmin(v, high, out=v)
        np.maximum(v, -high, out=v)
        assert np.array_equal(np.asarray(f(x)), v)


def test_float_inside_treats_nan_as_outside():
    inside = float_inside(np.array([1.0, 2.0]))
    assert inside([1.0, -2.0])
    assert not inside([1.0 + 1e-12, 0.0])
    assert not inside([0.0, math.nan])


def test_step_tuples_hold_each_step_flat_and_leave_the_collector():
    rows = np.random.default_rng(3).standard_normal((5, 2, 3))
    tuples = step_tuples(rows)
    assert [list(t) for t in tuples] == rows.reshape(5, 6).tolist()
    gc.collect()  # a tuple of floats is untracked at its first pass: never an old object
    assert not any(gc.is_tracked(t) for t in tuples)
