"""The planet model: a spherical, non-rotating planet and Betts' Earth.

Shared by the 3-DoF point-mass equations of :mod:`hypergym.trajectories.dynamics` and the
6-DoF rigid body of :mod:`hypergym.flight.rigid_body`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from hypergym import units

__all__ = ["Planet", "betts_earth"]


@dataclass(frozen=True)
class Planet:
    """A spherical, non-rotating planet.

    Parameters
    ----------
    radius : float
        Radius (m).
    mu : float
        Gravitational parameter (m^3/s^2).
    """

    radius: float
    mu: float

    def __post_init__(self) -> None:
        if not (self.radius > 0 and self.mu > 0):
            raise ValueError(f"planet radius {self.radius!r} m and mu {self.mu!r} must be > 0")

    def gravity(self, h: Any) -> Any:
        """Gravitational acceleration (m/s^2) at altitude ``h`` (m)."""
        return self.mu / (self.radius + h) ** 2

    @property
    def g0(self) -> float:
        """Surface gravity (m/s^2)."""
        return self.mu / self.radius**2


def betts_earth() -> Planet:
    """Earth as in Betts' Shuttle example: R = 20,902,900 ft, mu = 0.14076539e17 ft^3/s^2."""
    return Planet(radius=20_902_900.0 * units.FT, mu=0.14076539e17 * units.FT**3)
