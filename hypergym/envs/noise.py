"""Standard-normal draws for per-step noise, fetched from the generator in blocks.

Drawing a few numbers per step costs more in call overhead than in generation, so per-step
noise (sensor noise, the Dryden filters' driving noise) is drawn for a block of steps at a time
from the environment's ``np_random`` and handed out step by step. The sequence of values a
seed gives is fixed, so runs stay bit-for-bit reproducible; an environment clears the block at
``reset()``, so an episode never depends on the one before it.

:class:`NormalStreams` holds one such stream per sub-environment of a vector env, each drawn
from that sub-environment's own generator, so that sub-environment ``i`` sees exactly the
values a scalar env seeded alike would.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

__all__ = ["BLOCK_VALUES", "NormalStream", "NormalStreams"]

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


class NormalStreams:
    """One :class:`NormalStream` per environment of a batch, each fed its own generator.

    Environment ``i`` draws exactly what ``NormalStream(shape)`` fed ``rngs[i]`` would: blocks
    of the same size, refilled from ``rngs[i]`` when used up, discarded by :meth:`clear`.
    The blocks are held for every environment (``BLOCK_VALUES`` float64 values, 64 KiB, each).

    Parameters
    ----------
    n_envs : int
        Number of environments.
    shape : tuple of int
        Shape of each environment's draw.
    """

    def __init__(self, n_envs: int, shape: tuple[int, ...]) -> None:
        self.n_envs = int(n_envs)
        self.shape = shape
        self.steps = max(1, BLOCK_VALUES // max(1, int(np.prod(shape))))
        self._blocks: NDArray[np.float64] = np.empty((self.n_envs, self.steps, *shape))
        self._i = np.full(self.n_envs, self.steps, dtype=np.intp)
        self._all = np.arange(self.n_envs, dtype=np.intp)
        self._left = 0
        """Draws that every environment has left in its block, at least: while there are, a
        draw of all of them needs no look at their positions."""
        self._same = -1
        """The position every environment is at, when they all are at one (their blocks were
        refilled together): a draw of all of them is then a slice of the blocks; else -1."""

    def clear(self, index: NDArray[np.intp] | slice) -> None:
        """Discard the undrawn rest of the blocks of environments ``index``."""
        self._i[index] = self.steps
        self._left = 0
        self._same = -1

    def next(self, rngs: Sequence[np.random.Generator],
             index: NDArray[np.intp] | None = None) -> NDArray[np.float64]:
        """The next draw of environments ``index`` (default all), ``(len(index), *shape)``.

        An environment whose block is used up refills it from its generator ``rngs[i]``.
        """
        if self.n_envs == 1 and index is None:  # a scalar env: plain integers
            p = int(self._i[0])
            if p >= self.steps:
                self._blocks[0] = rngs[0].standard_normal((self.steps, *self.shape))
                p = 0
            self._i[0] = p + 1
            return self._blocks[:, p]
        if index is None and self._left > 0:
            pos = self._i
            p = self._same
            # the same values as the indexed draw, a copy: the blocks are refilled in place
            out = self._blocks[:, p].copy() if p >= 0 else self._blocks[self._all, pos]
            pos += 1
            self._left -= 1
            if p >= 0:
                self._same = p + 1
            return out
        idx = self._all if index is None else index
        pos = self._i[idx]
        for i in idx[pos >= self.steps]:
            self._blocks[i] = rngs[i].standard_normal((self.steps, *self.shape))
            self._i[i] = 0
        pos = self._i[idx]
        out = self._blocks[idx, pos]
        self._i[idx] = pos + 1
        self._left = self.steps - int(self._i.max()) if index is None else 0
        first = int(self._i[0])
        self._same = first if index is None and bool(np.all(self._i == first)) else -1
        return out
