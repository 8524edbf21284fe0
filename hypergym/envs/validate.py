"""Checks of the environments' arguments: each error names the argument and the bad value.

Numbers are accepted as Python or numpy reals (``1e-3``, ``np.float32(1e-3)``, ``np.int64(1)``)
and refused as booleans, strings, complex numbers, ``None`` and NaN where a number is required.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["as_actions", "choice", "flag", "is_int", "options_dict", "parse_seeds",
           "positive_int", "real", "real_vector", "weight"]

FloatArray = NDArray[np.float64]


def _is_real(value: Any) -> bool:
    return (isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)) or (
        isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "fiu")


def real(name: str, value: Any, *, low: float | None = None, strict: bool = True,
         unit: str = "") -> float:
    """``value`` as a finite float, ``> low`` (``>= low`` with ``strict=False``).

    Raises
    ------
    ValueError
        For a non-real type (bool, str, complex, None, ...), NaN, inf or a value out of range,
        naming ``name``.
    """
    if not _is_real(value):
        raise ValueError(f"{name} must be a real number{' (' + unit + ')' if unit else ''}, "
                         f"got {value!r} of type {type(value).__name__}")
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {value!r}")
    if low is not None and (x <= low if strict else x < low):
        raise ValueError(f"{name} must be {'>' if strict else '>='} {low:g}"
                         f"{' ' + unit if unit else ''}, got {value!r}")
    return x


def real_vector(name: str, value: Any, n: int, *, allow_zero: bool, unit: str = "SI"
                ) -> FloatArray:
    """``value`` (a number or ``n`` numbers) as ``n`` finite floats, ``> 0`` (or ``>= 0``).

    Raises
    ------
    ValueError
        Naming ``name``, for the wrong count, a non-real entry, NaN or a value out of range.
    """
    arr = np.asarray(value)
    if arr.dtype.kind not in "fiu":
        raise ValueError(f"{name} must be a number or {n} real numbers ({unit}), got {value!r}")
    try:
        out = np.broadcast_to(arr.astype(np.float64), (n,)).copy()
    except ValueError:
        raise ValueError(f"{name} must be a number or {n} numbers ({unit}), got "
                         f"{value!r}") from None
    ok = np.all(np.isfinite(out)) and (np.all(out >= 0) if allow_zero else np.all(out > 0))
    if not ok:
        raise ValueError(f"{name} must be finite and {'>= 0' if allow_zero else '> 0'}, "
                         f"got {value!r} ({unit})")
    return out


def weight(name: str, value: Any, n: int) -> FloatArray:
    """A cost weight: an ``(n, n)`` symmetric positive semi-definite matrix, or its diagonal.

    Raises
    ------
    ValueError
        Naming ``name``, for a wrong shape or type, a non-finite entry, or a matrix that is
        not symmetric positive semi-definite.
    """
    arr = np.asarray(value)
    if arr.dtype.kind not in "fiu":
        raise ValueError(f"{name} must be a real ({n}, {n}) matrix or {n} diagonal entries, "
                         f"got {value!r}")
    arr = arr.astype(np.float64)
    if arr.ndim < 2:
        try:
            arr = np.diag(np.broadcast_to(arr, (n,))) if n > 1 else arr.reshape(1, 1)
        except ValueError:
            raise ValueError(f"{name} must be a ({n}, {n}) matrix or {n} diagonal entries, "
                             f"got {value!r}") from None
    if arr.shape != (n, n) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite ({n}, {n}) matrix, got {value!r}")
    if not np.allclose(arr, arr.T) or np.min(np.linalg.eigvalsh(0.5 * (arr + arr.T))) < 0:
        raise ValueError(f"{name} must be symmetric positive semi-definite, got {value!r}")
    return 0.5 * (arr + arr.T)


def choice(name: str, value: Any, options: tuple[Any, ...]) -> Any:
    """``value`` if it is one of ``options`` (compared by type and value), else ValueError."""
    for o in options:
        if type(value) is type(o) and value == o:
            return value
    raise ValueError(f"{name} must be one of {options}, got {value!r}")


def flag(name: str, value: Any) -> bool:
    """``value`` as a bool: only ``True``/``False`` (or numpy booleans) are accepted."""
    if isinstance(value, bool | np.bool_):
        return bool(value)
    raise ValueError(f"{name} must be True or False, got {value!r}")


def as_actions(action: Any, shape: tuple[int, ...], what: str = "action") -> FloatArray:
    """A real action of ``shape`` as float64 (not yet clipped).

    Raises
    ------
    ValueError
        For a boolean, string, complex or object action, the wrong number of values, or NaN
        or inf (naming what is wrong).
    """
    a = action if isinstance(action, np.ndarray) else np.asarray(action)
    if a.dtype.kind not in "fiu":
        raise ValueError(f"{what} must hold real numbers, got {action!r} (dtype {a.dtype})")
    try:
        a = a.astype(np.float64, copy=False).reshape(shape)
    except ValueError:
        raise ValueError(f"{what} must hold exactly {int(np.prod(shape))} number(s) of shape "
                         f"{shape}, got {action!r}") from None
    return a


def options_dict(options: Any) -> Mapping[str, Any]:
    """``reset(options=...)`` as a mapping (``None`` is empty)."""
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        raise ValueError(f"options must be a dict, got {type(options).__name__}")
    return options


def is_int(value: Any) -> bool:
    """Whether ``value`` is a Python or numpy integer (not a bool)."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool | np.bool_)


def positive_int(name: str, value: Any) -> int:
    """``value`` as a positive int (a Python or numpy integer), or a ValueError naming it."""
    if not is_int(value) or value < 1:
        raise ValueError(f"{name}={value!r} must be a positive integer")
    return int(value)


def row_index(name: str, value: Any, n: int) -> int:
    """``value`` as an int in ``0 .. n - 1`` (a Python or numpy integer), or a ValueError."""
    if not is_int(value) or not 0 <= value < n:
        raise ValueError(f"{name}={value!r} must be an integer in 0..{n - 1}")
    return int(value)


def parse_seeds(seed: Any, n: int) -> list[int] | None:
    """The sub-environment seeds of ``reset(seed=...)``: None, an int, or ``n`` ints.

    Raises
    ------
    ValueError
        For a seed that is not None, a non-negative integer or a sequence of ``n`` of them
        (a string, a float, a bool, a wrong count), naming it.
    """
    if seed is None:
        return None
    if is_int(seed):
        if seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
        return [int(seed) + i for i in range(n)]
    if isinstance(seed, str | bytes) or not isinstance(seed, Sequence | np.ndarray):
        raise ValueError(f"seed must be None, a non-negative integer or a sequence of {n} "
                         f"of them, got {seed!r} of type {type(seed).__name__}")
    seeds = list(seed)
    if len(seeds) != n or not all(is_int(s) and s >= 0 for s in seeds):
        raise ValueError(f"seed must be None, a non-negative integer or a sequence of {n} "
                         f"non-negative integers, got {seed!r}")
    return [int(s) for s in seeds]
