"""Standard-normal draws for per-step noise, fetched from the generator in blocks.

Drawing a few numbers per step costs more in call overhead than in generation, so per-step
noise (sensor noise, the Dryden filters' driving noise) is drawn for a block of steps at a time
from the environment's ``np_random`` and handed out step by step. The sequence of values a
seed gives is fixed, so runs stay bit-for-bit reproducible; an environment clears the block at
``reset()``, so an episode never depends on the one before it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["BLOCK_VALUES", "NormalStream"]

BLOCK_VALUES = 8192
"""Values drawn per block (the block holds at least one step)."""


class NormalStream:
    """Standard-normal arrays of a fixed shape, one per call, drawn in blocks.

    Parameters
    ----------
    shape : tuple of int
        Shape of each draw.
    """

    def __init__(self, shape: tuple[int, ...]) -> None:
        self.shape = shape
        self._steps = max(1, BLOCK_VALUES // max(1, int(np.prod(shape))))
        self._block: NDArray[np.float64] = np.empty((0, *shape))
        self._i = 0

    def clear(self) -> None:
        """Discard the undrawn rest of the block."""
        self._block = np.empty((0, *self.shape))
        self._i = 0

    def next(self, rng: np.random.Generator) -> NDArray[np.float64]:
        """The next draw (a view into the block), refilling it from ``rng`` when used up."""
        if self._i >= self._block.shape[0]:
            self._block = rng.standard_normal((self._steps, *self.shape))
            self._i = 0
        out = self._block[self._i]
        self._i += 1
        return out
