"""Aerodynamic coefficient fits: small callables of angle of attack and Mach number.

A coefficient is anything with ``value(alpha, mach)`` and ``d_alpha(alpha, mach)`` (angle of
attack in radians, Mach number dimensionless). The derivative is analytic so that the linear
models of :mod:`hypergym.models` never difference a fit numerically.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

__all__ = ["AeroCoefficient", "PolynomialInAlphaDeg", "UncertainParameter"]


class AeroCoefficient(Protocol):
    """A dimensionless aerodynamic coefficient of (alpha [rad], Mach [-])."""

    def value(self, alpha: Any, mach: Any) -> Any:
        """Coefficient value (-)."""
        ...

    def d_alpha(self, alpha: Any, mach: Any) -> Any:
        """Partial derivative with respect to alpha (1/rad)."""
        ...


@dataclass(frozen=True)
class PolynomialInAlphaDeg:
    """``C = sum_i c_i alpha_deg**i``, Mach-independent (as Betts' Shuttle fits are).

    Parameters
    ----------
    coefficients : tuple of float
        ``c_0, c_1, ...`` per degree**i.

    Notes
    -----
    ``value`` and ``d_alpha`` accept numpy arrays and CasADi symbols alike (only ``*`` and
    ``+`` are used), so the same fit serves simulation and optimisation.
    """

    coefficients: tuple[float, ...]

    def __post_init__(self) -> None:
        if not self.coefficients:
            raise ValueError("a polynomial fit needs at least one coefficient")
        if not all(np.isfinite(c) for c in self.coefficients):
            raise ValueError(f"coefficients {self.coefficients!r} must be finite")

    def value(self, alpha: Any, mach: Any = None) -> Any:
        """Coefficient at angle of attack ``alpha`` (rad); ``mach`` is ignored."""
        a = alpha * (180.0 / np.pi)
        out: Any = 0.0
        for c in reversed(self.coefficients):
            out = out * a + c
        return out

    def d_alpha(self, alpha: Any, mach: Any = None) -> Any:
        """Derivative with respect to ``alpha`` (1/rad)."""
        a = alpha * (180.0 / np.pi)
        out: Any = 0.0
        for i in range(len(self.coefficients) - 1, 0, -1):
            out = out * a + i * self.coefficients[i]
        return out * (180.0 / np.pi)


@dataclass(frozen=True)
class UncertainParameter:
    """A model parameter with a default, an uncertainty range and where it came from.

    Parameters
    ----------
    value : float
        Value used by default (units as documented by the owner).
    low, high : float
        Plausible range; domain randomisation and sensitivity studies draw from it.
    source : str
        Where the default and the range came from.
    """

    value: float
    low: float
    high: float
    source: str

    def __post_init__(self) -> None:
        if not all(np.isfinite(v) for v in (self.value, self.low, self.high)):
            raise ValueError(f"non-finite uncertain parameter {self!r}")
        if not self.low <= self.high:
            raise ValueError(f"range [{self.low}, {self.high}] is empty")

    def with_value(self, value: float) -> UncertainParameter:
        """Return a copy with another value (the range and source stay)."""
        return UncertainParameter(float(value), self.low, self.high, self.source)

    def contains(self, value: float) -> bool:
        """Whether ``value`` lies in the documented range."""
        return self.low <= value <= self.high
