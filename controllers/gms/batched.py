r"""Many coefficient profiles on one grid: the lean GMS total in one vectorised pass.

Monte Carlo sensitivity studies and the randomised environments need the GMS solution for
hundreds of coefficient sets on a common grid. :func:`propagate_batch` stacks them as arrays of
shape ``(M, N)`` and runs the lean path (:mod:`controllers.gms.lean`) once along the last axis:
the grid's quadrature and difference weights are built once, and every numpy call processes
all ``M`` profiles. Row ``i`` of the result is ``propagate(x, omega1[i], omega0[i], y0[i],
dy0[i])`` (the same kernel; a row with a turning point on the grid is finished on its own, as
the single call would be).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike

from controllers.gms.clock import FloatArray
from controllers.gms.inputs import _real_finite
from controllers.gms.lean import check_order, grid_rule, lean_rows

__all__ = ["propagate_batch"]

_CHUNK = 1 << 16  # grid values per pass (about 0.5 MB per temporary array)

Stack = ArrayLike | Callable[[FloatArray], ArrayLike]
"""Coefficients of ``M`` profiles: an ``(M, N)`` array (or ``(N,)``, shared by all), or a
vectorised callable of ``x`` returning one."""


def _stack(name: str, value: Stack, x: FloatArray) -> FloatArray:
    arr = np.asarray(value(x) if callable(value) else value)
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != x.size or arr.shape[0] == 0:
        raise ValueError(f"{name} must have shape (M, {x.size}) (M >= 1 profiles on the grid) "
                         f"or ({x.size},), got {arr.shape}")
    if arr.dtype == np.float64 and np.isfinite(arr).all():
        return arr  # valid as given: no copy (the kernel does not write to its inputs)
    return _real_finite(arr, name)


def _starts(name: str, value: ArrayLike) -> FloatArray:
    arr = np.asarray(value)
    if arr.ndim > 1:
        raise ValueError(f"{name} must be a number or a 1-D array of M values, got shape "
                         f"{arr.shape}")
    return _real_finite(np.atleast_1d(arr), name)


def propagate_batch(
    x: ArrayLike,
    omega1: Stack,
    omega0: Stack,
    y0: ArrayLike,
    dy0: ArrayLike,
    *,
    order: int = 1,
) -> FloatArray:
    r"""GMS totals of ``M`` equations :math:`y'' + \omega_1 y' + \omega_0 y = 0` on one grid.

    Parameters
    ----------
    x : array_like
        Strictly increasing 1-D grid of ``N >= 3`` points (units [x]).
    omega1, omega0 : array_like or callable
        Damping (1/[x]) and stiffness (1/[x]^2) of the ``M`` profiles: shape ``(M, N)``, or
        ``(N,)`` for a coefficient shared by all, or a vectorised callable of ``x`` returning
        either. Derivatives are the grid's differences (as in the full path).
    y0, dy0 : float or array_like of shape (M,)
        Initial conditions ``y(x[0])`` ([y]) and ``y'(x[0])`` ([y]/[x]) per profile, or one for
        all.
    order : {1, 2}, optional
        As in :func:`controllers.gms.lean.propagate`.

    Returns
    -------
    ndarray, shape (M, N)
        Row ``i`` equals ``propagate(x, omega1[i], omega0[i], y0[i], dy0[i], order=order)``
        (NaN from that profile's first turning point on).

    Raises
    ------
    ValueError
        For a bad grid; stacks or initial conditions whose shapes do not match (the message
        gives the shapes); complex, NaN or inf entries (the message gives the profile and grid
        indices); an ``order`` other than 1, 2.
    """
    order_ = check_order(order)
    xg, rule = grid_rule(x)
    w1, w0 = _stack("omega1", omega1, xg), _stack("omega0", omega0, xg)
    a, b = _starts("y0", y0), _starts("dy0", dy0)
    sizes = {"omega1": w1.shape[0], "omega0": w0.shape[0], "y0": a.size, "dy0": b.size}
    m = max(sizes.values())
    wrong = {k: v for k, v in sizes.items() if v not in (1, m)}
    if wrong:
        given = ", ".join(f"{k}: {v}" for k, v in sizes.items())
        raise ValueError(f"the batch sizes do not match ({given}); each must be {m} or 1")
    flat = not np.count_nonzero(w1)  # once, on the stack as given (zero rows: same bits)
    w1, w0 = np.broadcast_to(w1, (m, xg.size)), np.broadcast_to(w0, (m, xg.size))
    a, b = np.broadcast_to(a, (m,)), np.broadcast_to(b, (m,))
    out = np.empty((m, xg.size))
    step = max(1, _CHUNK // xg.size)  # rows per pass: the temporaries stay in the cache
    for i in range(0, m, step):
        rows = slice(i, i + step)
        part = out[rows]
        res = lean_rows(rule, w1[rows], w0[rows], a[rows], b[rows], order_, flat=flat,
                        out=part)
        if res is not part:
            part[...] = res
    return out
