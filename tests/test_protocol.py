"""controllers.protocol: the normalised command's clipping."""

from __future__ import annotations

import numpy as np
import pytest

from controllers.protocol import unit_command


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("shape", [(), (7,), (40, 3)])
def test_unit_command_is_np_clip_then_float32(dtype: type, shape: tuple[int, ...]) -> None:
    rng = np.random.default_rng(11)
    a = (rng.normal(size=shape) * 1.5).astype(dtype)
    flat = a.reshape(-1)
    if flat.size >= 7:  # the edges: the bounds, signed zeros, NaN, infinities, a tie of float32
        flat[:7] = [1.0, -1.0, -0.0, np.nan, np.inf, -np.inf, 1.0 + 2.0**-24]
    got = unit_command(a)
    want = np.clip(a, -1.0, 1.0).astype(np.float32)
    assert got.dtype == np.float32 and got.shape == want.shape
    assert np.array_equal(got.view(np.int32), want.view(np.int32))  # bits: -0.0 and NaN too


def test_unit_command_rounds_once() -> None:
    """A float64 value inside the range is rounded to float32 once, as astype rounds it."""
    x = np.nextafter(np.float32(0.3), np.float32(1.0)).astype(np.float64) - 2.0**-30
    assert unit_command(np.array([x]))[0] == np.float32(x)
