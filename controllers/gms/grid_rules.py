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

Cumulative Simpson (the piecewise-quadratic rule of scipy's ``cumulative_simpson``): the
integral over cell ``[x_i, x_{i+1}]`` is that of the parabola through ``x_i, x_{i+1}, x_{i+2}``
for even ``i`` and through ``x_{i-1}, x_i, x_{i+1}`` for odd ``i`` and for the last cell.
Error :math:`O(h^4)` per unit length for smooth integrands.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from controllers.gms.clock import FloatArray

__all__ = ["GridRule"]

_Weights = tuple[FloatArray, FloatArray | float, FloatArray | float, FloatArray | float]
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
    _fwd: _Weights
    _bwd: _Weights
    _last: tuple[float, float, float, float] | None
    _grad: tuple[FloatArray, FloatArray | float, FloatArray]
    _h: FloatArray

    @classmethod
    def on(cls, x: FloatArray) -> GridRule:
        """Weights for the grid ``x`` (1-D, strictly increasing, at least 3 points; not checked).

        Parameters
        ----------
        x : ndarray
            The grid (units [x]).

        Returns
        -------
        GridRule
            The rules of this grid.
        """
        n = x.size
        dx = x[1:] - x[:-1]
        m = (n - 1) // 2  # cells 0, 2, ... that have a next cell (forward parabola)
        dx1, dx2 = dx[:-1], dx[1:]
        s12 = dx1 + dx2
        # Uniform to the rounding of the coordinates: the weights are 5/12, 8/12, -1/12 of each
        # cell. scipy's weights differ from these by the relative rounding of the cell widths,
        # which enters a cell integral multiplied by h f'/f (the weights' sum is exact).
        if float(dx.max() - dx.min()) <= _UNIFORM * max(abs(float(x[0])), abs(float(x[-1]))):
            third = dx / 6
            fwd: _Weights = (third[0:2 * m:2], 2.5, 4.0, -0.5)
            bwd: _Weights = (third[1:n - 1:2], 2.5, 4.0, -0.5)
            last = (float(third[-1]), 2.5, 4.0, -0.5) if (n - 2) % 2 == 0 else None
            inv = 1.0 / s12
            return cls(x=x, _fwd=fwd, _bwd=bwd, _last=last, _grad=(-inv, 0.0, inv), _h=dx)
        fwd = _parabola_weights(dx[0:2 * m:2], dx[1:2 * m:2])
        bwd = _parabola_weights(dx[1:n - 1:2], dx[0:n - 2:2])
        last = None
        if (n - 2) % 2 == 0:  # the last cell is even: scipy takes it from the backward formula
            last = tuple(float(np.asarray(v).ravel()[0])
                         for v in _parabola_weights(dx[-1:], dx[-2:-1]))  # type: ignore[assignment]
        grad = (-dx2 / (dx1 * s12), (dx2 - dx1) / (dx1 * dx2), dx1 / (dx2 * s12))
        return cls(x=x, _fwd=fwd, _bwd=bwd, _last=last, _grad=grad, _h=dx)

    @property
    def size(self) -> int:
        """Number of grid points ``N``."""
        return int(self.x.size)

    def cumulative(self, f: NDArray[np.float64]) -> NDArray[np.float64]:
        r"""Cumulative Simpson integral :math:`\int_{x_0}^{x_j} f\,dx` along the last axis.

        Parameters
        ----------
        f : ndarray, shape (..., N)
            Integrand samples (units [f]).

        Returns
        -------
        ndarray, shape (..., N)
            Zero at ``x[0]`` (units [f][x]); error :math:`O(h^4)` per unit length.
        """
        n = self.size
        cells = np.empty((*f.shape[:-1], n - 1))
        s, c1, c2, c3 = self._fwd
        m = s.size
        cells[..., 0:2 * m:2] = s * (c1 * f[..., 0:2 * m:2] + c2 * f[..., 1:2 * m:2]
                                     + c3 * f[..., 2:2 * m + 1:2])
        s, c1, c2, c3 = self._bwd
        k = s.size
        cells[..., 1:2 * k:2] = s * (c1 * f[..., 2:2 * k + 1:2] + c2 * f[..., 1:2 * k:2]
                                     + c3 * f[..., 0:2 * k - 1:2])
        if self._last is not None:
            s0, d1, d2, d3 = self._last
            cells[..., -1] = s0 * (d1 * f[..., -1] + d2 * f[..., -2] + d3 * f[..., -3])
        out = np.empty(f.shape)
        out[..., 0] = 0.0
        np.cumsum(cells, axis=-1, out=out[..., 1:])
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
        a, b, c = self._grad
        out = np.empty(f.shape)
        if isinstance(b, float):  # uniform grid: b = 0
            out[..., 1:-1] = (f[..., 2:] - f[..., :-2]) * c
        else:
            out[..., 1:-1] = a * f[..., :-2] + b * f[..., 1:-1] + c * f[..., 2:]
        out[..., 0] = self.start_slope(f)
        h1, h2 = self._h[-2], self._h[-1]
        out[..., -1] = (h2 / (h1 * (h1 + h2)) * f[..., -3] - (h2 + h1) / (h1 * h2) * f[..., -2]
                        + (2.0 * h2 + h1) / (h2 * (h1 + h2)) * f[..., -1])
        return out

    def start_slope(self, f: NDArray[np.float64]) -> NDArray[np.float64]:
        """:math:`f'(x_0)` by the one-sided second-order difference of :meth:`derivative`.

        Parameters
        ----------
        f : ndarray, shape (..., N)
            Samples (only the first three are used).

        Returns
        -------
        ndarray, shape (...)
            The slope at ``x[0]``.
        """
        h1, h2 = self._h[0], self._h[1]
        return np.asarray(-(2.0 * h1 + h2) / (h1 * (h1 + h2)) * f[..., 0]
                          + (h1 + h2) / (h1 * h2) * f[..., 1]
                          - h1 / (h2 * (h1 + h2)) * f[..., 2])
