r"""The inputs of a dominant transfer function: coefficients, grid, expansion order.

The coefficients of :math:`\sum_i a_i(t)\, y^{(i)} = \sum_j b_j(t)\, u^{(j)}` (R 9.6) in
descending powers, python-control's convention (``den = [a_n, ..., a_0]``,
``num = [b_m, ..., b_0]``), as :func:`controllers.gms.transfer.dominant_tf` and
:class:`controllers.gms.transfer_function.GMSTransferFunction` take them
(:data:`CoefficientSpec`): constants, or samples, callables or per-coefficient sequences on a
strictly increasing grid ``t`` (any time unit; checked by :func:`controllers.gms.inputs._grid`).
This module checks them (real, finite, shapes matching ``t``; a ``ValueError`` names the first
bad entry), takes their time derivatives by second-order differences
(:func:`controllers.gms.clock.derivative`; exactly zero for a constant row) and checks the
expansion order (0 or 1).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from controllers.gms.clock import FloatArray, derivative
from controllers.gms.inputs import _grid as _checked_grid

__all__ = ["CoefficientSpec"]

CoefficientSpec = (
    ArrayLike
    | Callable[[FloatArray], ArrayLike]
    | Sequence[float | ArrayLike | Callable[[FloatArray], ArrayLike]]
)
"""Polynomial coefficients, descending powers: constants, ``(n_coef, N)`` samples on ``t``, a
callable of ``t`` returning such samples, or a sequence mixing scalars, length-``N`` rows and
callables (one per coefficient)."""


def _order(order: object) -> int:
    if isinstance(order, bool) or order not in (0, 1):
        raise ValueError(f"order must be 0 or 1, got {order!r}")
    return int(order)


def _grid(t: ArrayLike, name: str = "t", min_points: int = 3) -> FloatArray:
    return _checked_grid(t, name, min_points)


def _real_finite(name: str, arr: np.ndarray, where: Callable[[int], str]) -> FloatArray:
    if not np.issubdtype(arr.dtype, np.number) or np.iscomplexobj(arr):
        raise ValueError(f"{name} must be real, got dtype {arr.dtype}")
    out = arr.astype(float)
    bad = np.flatnonzero(~np.isfinite(out))
    if bad.size:
        j = int(bad[0])
        raise ValueError(f"{name} = {float(out.flat[j])!r}{where(j)} is not finite")
    return out


def _constant(name: str, value: CoefficientSpec) -> FloatArray:
    if callable(value):
        raise ValueError(f"{name} is a callable: pass the grid t for time-varying coefficients")
    try:
        arr = np.asarray(value)
    except ValueError:
        raise ValueError(f"{name} must be a 1-D array of numbers without t") from None
    if arr.ndim != 1:
        raise ValueError(
            f"{name} must be 1-D without t (pass t for time-varying coefficients), "
            f"got shape {arr.shape}"
        )
    if arr.size == 0:
        raise ValueError(f"{name} must have at least one coefficient")
    out = _real_finite(name, arr, lambda j: f" (coefficient {j})")
    return out


def _rows(name: str, value: CoefficientSpec, t: FloatArray) -> FloatArray:
    n_t = t.size
    entries: list[Any]
    if callable(value):
        arr = np.asarray(value(t))
        if arr.ndim != 2:
            raise ValueError(
                f"{name}(t) must return an array of shape (n_coef, {n_t}), got shape {arr.shape}"
            )
        entries = list(arr)
    elif isinstance(value, np.ndarray):
        if value.ndim not in (1, 2):
            raise ValueError(f"{name} must be 1-D or 2-D, got shape {value.shape}")
        entries = list(value)
    else:
        entries = list(value)  # type: ignore[arg-type]
    if not entries:
        raise ValueError(f"{name} must have at least one coefficient")
    out = np.empty((len(entries), n_t))
    for i, entry in enumerate(entries):
        row = np.asarray(entry(t) if callable(entry) else entry)
        if row.ndim == 0:
            row = np.full(n_t, row)
        if row.ndim != 1 or row.size != n_t:
            raise ValueError(
                f"{name}[{i}] has {row.size} samples (shape {row.shape}) but t has {n_t}"
            )
        out[i] = _real_finite(
            f"{name}[{i}]", row, lambda j: f" at t[{j}] = {float(t[j])!r}"
        )
    return out


def _rates(rows: FloatArray, t: FloatArray) -> FloatArray:
    """Time derivatives of coefficient rows; exactly zero for a constant row."""
    out = np.zeros_like(rows)
    for i, row in enumerate(rows):
        if np.any(row != row[0]):
            out[i] = derivative(row, t)
    return out
