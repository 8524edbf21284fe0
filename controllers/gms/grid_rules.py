r"""Fixed grid rules: cumulative Simpson and finite differences with weights built once per grid.

The lean GMS path (:mod:`controllers.gms.lean`) integrates and differentiates several samples
on one grid, and a batch of profiles (:mod:`controllers.gms.batched`) shares that grid too. The
weights of the rules depend only on the grid, so :class:`GridRule` computes them once and
applies them to arrays of shape ``(..., N)`` along the last axis, as plain products and one
``cumsum``.

The rules are the same formulas, evaluated in the same order, as the full path's
(:func:`controllers.gms.clock.cumulative_integral`, i.e. :func:`scipy.integrate.cumulative_simpson`
with ``x`` given; :func:`controllers.gms.clock.derivative`, i.e. :func:`numpy.gradient` with
``edge_order=2``; second derivatives are :func:`controllers.gms.clock.second_derivative`
itself, which works along the last axis). Only the grouping of a
weight with its sample differs (the weights are formed first), so results agree with the full
path's to a few units in the last place of each term; the cumulative sum adds the terms in the
same order.

:meth:`GridRule.on` keeps the rules of the last few grids it built (:data:`_CACHE_SIZE`), each
with its own read-only copy of the grid, and hands one back only for a grid equal to that copy
bit for bit: a grid changed in place after a call is a different grid.

Cumulative Simpson (the piecewise-quadratic rule of scipy's ``cumulative_simpson``): the
integral over cell ``[x_i, x_{i+1}]`` is that of the parabola through ``x_i, x_{i+1}, x_{i+2}``
for even ``i`` and through ``x_{i-1}, x_i, x_{i+1}`` for odd ``i`` and for the last cell.
Error :math:`O(h^4)` per unit length for smooth integrands.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
from numpy.typing import NDArray

from controllers.gms.clock import FloatArray

__all__ = ["GridRule", "is_grid"]

_Weights = tuple[FloatArray, FloatArray, FloatArray, FloatArray]
_CACHE_SIZE = 8  # grids whose rules are kept (most recent first)
_CACHE: list[tuple[bytes, GridRule]] = []  # (the grid's float64 bytes, its rules)
_UNIFORM = 64.0 * float(np.finfo(float).eps)  # cell-width spread of a uniform grid, per |x|


def _parabola_weights(x21: FloatArray, x32: FloatArray) -> _Weights:
    """Scale and weights of scipy's unequal-interval Simpson cell (its eqn (8), same operations).

    The cell integral is ``scale * (c1 f1 + c2 f2 + c3 f3)`` with ``f1`` at the cell's start,
    ``f2`` at its end and ``f3`` one cell further (``x21``: the cell, ``x32``: the next one).
    """
    x31 = x21 + x32
    x21_x31 = x21 / x31
    x21_x32 = x21 / x32
    x21x21_x31x32 = x21_x31 * x21_x32
    return x21 / 6, 3 - x21_x31, 3 + x21x21_x31x32 + x21_x31, -x21x21_x31x32


def _start_weights(dx: FloatArray) -> tuple[float, float, float]:
    """Weights of ``f_0, f_1, f_2`` in numpy's one-sided second-order slope at ``x_0``."""
    h1, h2 = float(dx[0]), float(dx[1])
    return (-(2.0 * h1 + h2) / (h1 * (h1 + h2)), (h1 + h2) / (h1 * h2),
            -h1 / (h2 * (h1 + h2)))


_Cells = tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]


def _compact(w0: FloatArray, w1: FloatArray, w2: FloatArray, wm: FloatArray) -> _Cells:
    """The cell weights without the zeros of the third point's weight.

    ``w0, w1`` weigh ``f_i, f_{i+1}`` in every cell ``i``; ``w2`` (cells ``0 .. n-3``) weighs
    ``f_{i+2}`` and is zero except in the forward cells, the even ``i < n - 2``; ``wm`` (cells
    ``1 .. n-2``) weighs ``f_{i-1}`` and is zero except in the others: the odd cells and, for an
    even ``n``, the last one. Returns ``w0, w1``, ``w2`` on the forward cells, ``wm`` on the odd
    cells, and ``wm`` of the last cell (empty for an odd ``n``, whose last cell is odd).
    """
    n = w0.size + 1
    last = wm[n - 3:] if n % 2 == 0 else wm[:0]
    return w0, w1, w2[0:n - 2:2].copy(), wm[0:n - 2:2].copy(), last.copy()


def is_grid(x: FloatArray, step: FloatArray) -> bool:
    """Whether ``x`` (1-D float, ``step = x[1:] - x[:-1]``) is finite and strictly increasing.

    Finite ends and positive steps suffice: a NaN or infinite value inside makes a step NaN or
    not positive (``min`` propagates NaN), and the values lie between the ends.
    """
    return bool(step.size and step.min() > 0.0 and math.isfinite(x[0])
                and math.isfinite(x[-1]))


@lru_cache(maxsize=16)
def _uniform_pattern(n: int) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Stencil weights of each cell in sixths of the cell (uniform grid of ``n`` points).

    Cell ``i`` is forward (parabola through ``i, i+1, i+2``: 2.5, 4, -0.5 on ``f_i, f_{i+1},
    f_{i+2}``) for even ``i < n - 2`` and backward (through ``i-1, i, i+1``: -0.5, 4, 2.5 on
    ``f_{i-1}, f_i, f_{i+1}``) otherwise, as in scipy.
    """
    fwd = np.zeros(n - 1, dtype=bool)
    fwd[0:n - 2:2] = True
    k0, k1 = np.where(fwd, 2.5, 4.0), np.where(fwd, 4.0, 2.5)
    k2 = np.where(fwd[:-1], -0.5, 0.0)  # on f_{i+2}, cells 0 .. n-3
    km = np.where(fwd[1:], 0.0, -0.5)  # on f_{i-1}, cells 1 .. n-2
    for arr in (k0, k1, k2, km):
        arr.flags.writeable = False
    return k0, k1, k2, km


@dataclass(frozen=True)
class GridRule:
    """Quadrature and difference weights of one strictly increasing grid of ``N >= 3`` points.

    Build it with :meth:`on`. Every method takes samples of shape ``(..., N)`` (one profile or a
    stack of them) and works along the last axis.

    Attributes
    ----------
    x : ndarray, shape (N,)
        The grid (units [x]).
    """

    x: FloatArray
    _cell: _Cells
    _uniform: bool
    _h: FloatArray
    _start: tuple[float, float, float]

    @classmethod
    def on(cls, x: FloatArray) -> GridRule:
        """Weights for the grid ``x`` (1-D, strictly increasing, at least 3 points; not checked).

        The rules of a grid equal to one of the last :data:`_CACHE_SIZE` valid grids are reused
        (the rule holds its own read-only copy of the grid, compared bit for bit).

        Parameters
        ----------
        x : ndarray
            The grid (units [x]).

        Returns
        -------
        GridRule
            The rules of this grid.
        """
        rule = cls.cached(x)
        if rule is not None:
            return rule
        own = np.array(x, dtype=float)
        rule = cls._build(own)
        if not is_grid(own, rule._h):  # kept grids vouch for their copies: valid ones only
            return rule
        for arr in (own, rule._h, *rule._cell):
            arr.flags.writeable = False
        _CACHE.insert(0, (own.tobytes(), rule))
        del _CACHE[_CACHE_SIZE:]
        return rule

    @staticmethod
    def cached(x: FloatArray) -> GridRule | None:
        """The kept rules of a grid equal to ``x`` bit for bit, else None.

        Only valid grids (:func:`is_grid`) given to :meth:`on` are kept, as read-only copies,
        so a hit also means that ``x`` is a valid grid (a NaN in ``x`` never compares equal).

        Parameters
        ----------
        x : ndarray, shape (N,)
            A grid (units [x]).

        Returns
        -------
        GridRule or None
            The rules, or None if no kept grid equals ``x``.
        """
        if x.dtype != np.float64 or x.ndim != 1:
            return None
        key = x.tobytes()  # equal bytes: equal values (a kept grid has no NaN; -0.0 misses)
        for kept, rule in tuple(_CACHE):
            if kept == key:
                return rule
        return None

    @classmethod
    def _build(cls, x: FloatArray) -> GridRule:
        """The rules of ``x`` (computed; :meth:`on` caches them)."""
        n = x.size
        dx = x[1:] - x[:-1]
        dx1, dx2 = dx[:-1], dx[1:]
        # Uniform to the rounding of the coordinates: the weights are 5/12, 8/12, -1/12 of each
        # cell. scipy's weights differ from these by the relative rounding of the cell widths,
        # which enters a cell integral multiplied by h f'/f (the weights' sum is exact).
        if float(dx.max() - dx.min()) <= _UNIFORM * max(abs(float(x[0])), abs(float(x[-1]))):
            third = dx / 6
            k0, k1, k2, km = _uniform_pattern(n)
            return cls(x=x, _cell=_compact(third * k0, third * k1, third[:-1] * k2,
                                           third[1:] * km),
                       _uniform=True, _h=dx, _start=_start_weights(dx))
        fs, f1, f2, f3 = _parabola_weights(dx1, dx2)  # forward, cells 0 .. n-3
        bs, b1, b2, b3 = _parabola_weights(dx2, dx1)  # backward, cells 1 .. n-2
        fwd = np.zeros(n - 1, dtype=bool)
        fwd[0:n - 2:2] = True
        pad = np.zeros(1)
        w0 = np.where(fwd, np.concatenate((fs * f1, pad)), np.concatenate((pad, bs * b2)))
        w1 = np.where(fwd, np.concatenate((fs * f2, pad)), np.concatenate((pad, bs * b1)))
        w2 = np.where(fwd[:-1], fs * f3, 0.0)
        wm = np.where(fwd[1:], 0.0, bs * b3)
        return cls(x=x, _cell=_compact(w0, w1, w2, wm), _uniform=False, _h=dx,
                   _start=_start_weights(dx))

    @cached_property
    def _gradient(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Interior weights of ``numpy.gradient`` (built on first use)."""
        dx1, dx2 = self._h[:-1], self._h[1:]
        s12 = dx1 + dx2
        if self._uniform:
            inv = 1.0 / s12
            return -inv, np.zeros_like(inv), inv
        return -dx2 / (dx1 * s12), (dx2 - dx1) / (dx1 * dx2), dx1 / (dx2 * s12)

    @property
    def size(self) -> int:
        """Number of grid points ``N``."""
        return int(self.x.size)

    def cumulative(self, f: NDArray[np.float64], initial: NDArray[np.float64] | float = 0.0,
                   out: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        r"""Cumulative Simpson integral :math:`\int_{x_0}^{x_j} f\,dx` along the last axis.

        Parameters
        ----------
        f : ndarray, shape (..., N)
            Integrand samples (units [f]).
        initial : float or ndarray, shape (...), optional
            The value at ``x[0]`` (units [f][x]); the running sum starts from it.
        out : ndarray, shape (..., N), optional
            Where to write the result (float64, not overlapping ``f``).

        Returns
        -------
        ndarray, shape (..., N)
            ``initial`` at ``x[0]`` (units [f][x]); error :math:`O(h^4)` per unit length.
        """
        if out is None:
            out = np.empty(f.shape)
        if f.ndim == 2 and f.shape[0] == 1:  # one profile: the 1-D views are the faster ones
            start = initial if isinstance(initial, float) else np.ravel(initial)[0]
            self.cumulative(f[0], start, out[0])
            return out
        w0, w1, w2, wm, last = self._cell
        n = f.shape[-1]
        out[..., 0] = initial
        cells = out[..., 1:]
        np.multiply(w0, f[..., :-1], out=cells)
        term = w1 * f[..., 1:]
        cells += term
        part = term[..., :w2.size]
        np.multiply(w2, f[..., 2::2], out=part)  # forward cells: f_{i+2}
        cells[..., 0:n - 2:2] += part
        part = term[..., :wm.size]
        np.multiply(wm, f[..., 0:n - 2:2], out=part)  # odd cells: f_{i-1}
        cells[..., 1:n - 1:2] += part
        if last.size:  # an even n: the last cell is a backward one too
            cells[..., -1] += last[0] * f[..., -3]
        np.add.accumulate(out, axis=-1, out=out)
        return out

    def derivative(self, f: NDArray[np.float64]) -> NDArray[np.float64]:
        """Second-order differences along the last axis (``numpy.gradient``, ``edge_order=2``).

        Parameters
        ----------
        f : ndarray, shape (..., N)
            Samples.

        Returns
        -------
        ndarray, shape (..., N)
            :math:`df/dx`, error :math:`O(h^2)`.
        """
        a, b, c = self._gradient
        out = np.empty(f.shape)
        if self._uniform:  # b = 0
            out[..., 1:-1] = (f[..., 2:] - f[..., :-2]) * c
        else:
            out[..., 1:-1] = a * f[..., :-2] + b * f[..., 1:-1] + c * f[..., 2:]
        out[..., 0] = self.start_slope(f)
        h1, h2 = self._h[-2], self._h[-1]
        out[..., -1] = (h2 / (h1 * (h1 + h2)) * f[..., -3] - (h2 + h1) / (h1 * h2) * f[..., -2]
                        + (2.0 * h2 + h1) / (h2 * (h1 + h2)) * f[..., -1])
        return out

    def start_slope(self, f: NDArray[np.float64]) -> NDArray[np.float64] | float:
        """:math:`f'(x_0)` by the one-sided second-order difference of :meth:`derivative`.

        Parameters
        ----------
        f : ndarray, shape (..., N)
            Samples (only the first three are used).

        Returns
        -------
        ndarray, shape (...), or float
            The slope at ``x[0]`` (a float for 1-D samples).
        """
        a, b, c = self._start
        if f.ndim == 1:  # one profile: scalar arithmetic, the same bits
            return float(a * f[0] + b * f[1] + c * f[2])
        if f.ndim == 2 and f.shape[0] == 1:
            return np.array([a * f[0, 0] + b * f[0, 1] + c * f[0, 2]])
        return np.asarray(a * f[..., 0] + b * f[..., 1] + c * f[..., 2])
