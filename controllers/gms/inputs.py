r"""Checks of the GMS solvers' inputs: grids, coefficient samples and scalars.

The second-order solver (:mod:`controllers.gms.second_order`), its lean and batched paths
(:mod:`controllers.gms.lean`, :mod:`controllers.gms.batched`), the sensitivities
(:mod:`controllers.gms.sensitivity`), the n-th order solver
(:mod:`controllers.gms.higher_order`) and the dominant transfer functions' grid
(:mod:`controllers.gms.transfer_inputs`) check their inputs here, once: a real, finite, strictly
increasing 1-D grid (units [x], at least 3 points by default), coefficients given as samples
on the grid or as vectorised callables of ``x`` (:data:`Coefficient`, in the caller's units,
e.g. 1/[x] for :math:`\omega_1` and 1/[x]^2 for :math:`\omega_0`), and real, finite or
positive scalars. A bad input raises ``ValueError`` naming it and its first bad entry.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike

from controllers.gms.clock import FloatArray

__all__ = ["Coefficient"]

Coefficient = ArrayLike | Callable[[FloatArray], ArrayLike]
"""A coefficient: samples on the grid, or a vectorised callable of ``x``."""


def _real_finite(arr: np.ndarray, name: str, where: Callable[[int], str] | None = None
                 ) -> FloatArray:
    """``arr`` as float after checking it is real and finite; errors name the first bad entry.

    ``where(i)`` adds context for the entry's leading index ``i`` (e.g. ``" at x=0.5"``).
    """
    if arr.dtype.kind not in "iufm":  # numbers (np.number) other than complex
        raise ValueError(f"{name} must be real, got dtype {arr.dtype}")
    out = arr.astype(float)
    if not np.isfinite(out).all():
        idx = tuple(int(v) for v in np.argwhere(~np.isfinite(out))[0])
        extra = where(idx[0]) if where is not None else ""
        raise ValueError(f"{name}[{', '.join(map(str, idx))}] = {float(out[idx])!r}{extra} "
                         "is not finite")
    return out


def _grid(x: ArrayLike, name: str = "x", min_points: int = 3) -> FloatArray:
    """Validate a real, finite, strictly increasing 1-D grid called ``name``."""
    arr = np.asarray(x)
    if arr.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array, got shape {arr.shape}")
    if arr.size < min_points:
        raise ValueError(f"{name} must have at least {min_points} points, got {arr.size}")
    arr = _real_finite(arr, name)
    step = np.diff(arr) <= 0.0
    if step.any():
        j = int(step.argmax())
        raise ValueError(
            f"{name} must be strictly increasing: {name}[{j}] = {float(arr[j])!r} >= "
            f"{name}[{j + 1}] = {float(arr[j + 1])!r}"
        )
    return arr


def _sample(name: str, value: Coefficient, x: FloatArray) -> FloatArray:
    if callable(value):
        arr = np.asarray(value(x))
        if arr.ndim == 0:  # a callable returning a constant
            arr = np.full(x.shape, arr)
    else:
        arr = np.asarray(value)
    if arr.shape != x.shape:
        raise ValueError(f"{name} must have the shape of x {x.shape}, got {arr.shape}")
    return _real_finite(arr, name, lambda i: f" at x={float(x[i])!r}")


def _scalar(name: str, value: float) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {value!r}") from None
    if not np.isfinite(out):
        raise ValueError(f"{name} = {out!r} is not finite")
    return out


def _positive(name: str, value: float) -> float:
    out = _scalar(name, value)
    if out <= 0.0:
        raise ValueError(f"{name} must be positive, got {out!r}")
    return out
