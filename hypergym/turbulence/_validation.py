"""Checks of the turbulence inputs shared by the modules of :mod:`hypergym.turbulence`.

Each returns the value as a float, or raises :class:`ValueError` naming the quantity, the
value and its unit.
"""

from __future__ import annotations

import numpy as np


def _finite(name: str, value: float, unit: str) -> float:
    x = float(value)
    if not np.isfinite(x):
        raise ValueError(f"{name} must be finite, got {value!r} {unit}")
    return x


def _positive(name: str, value: float, unit: str) -> float:
    x = _finite(name, value, unit)
    if x <= 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r} {unit}")
    return x

