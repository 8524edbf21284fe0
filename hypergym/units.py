"""Unit conversions at the data boundary.

Everything inside hypergym is SI (m, kg, s, rad). Sources in feet, slugs, pounds, Btu and degrees
are converted here, once, by these functions (exact definitions of the international foot and
pound).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "BTU_PER_FT2_S",
    "FT",
    "G0",
    "LBF",
    "SLUG",
    "deg",
    "ft_to_m",
    "m_to_ft",
    "rad_to_deg",
    "slug_ft2_to_kg_m2",
    "slug_per_ft3_to_kg_per_m3",
]

FT = 0.3048
"""One international foot (m)."""
G0 = 9.80665
"""Standard gravity (m/s^2)."""
LBF = 4.4482216152605
"""One pound-force (N)."""
SLUG = LBF / FT
"""One slug (kg): 1 lbf s^2 / ft."""
BTU_PER_FT2_S = 1055.05585262 / FT**2
"""One Btu/(ft^2 s) (W/m^2), international-table Btu."""


def ft_to_m(x: ArrayLike) -> NDArray[np.float64]:
    """Convert feet to metres."""
    return np.asarray(x, dtype=float) * FT


def m_to_ft(x: ArrayLike) -> NDArray[np.float64]:
    """Convert metres to feet."""
    return np.asarray(x, dtype=float) / FT


def slug_per_ft3_to_kg_per_m3(x: float) -> float:
    """Convert a density in slug/ft^3 to kg/m^3."""
    return float(x) * SLUG / FT**3


def slug_ft2_to_kg_m2(x: float) -> float:
    """Convert a moment of inertia in slug ft^2 to kg m^2."""
    return float(x) * SLUG * FT**2


def deg(x: ArrayLike) -> NDArray[np.float64]:
    """Convert degrees to radians."""
    return np.deg2rad(np.asarray(x, dtype=float))


def rad_to_deg(x: ArrayLike) -> NDArray[np.float64]:
    """Convert radians to degrees."""
    return np.rad2deg(np.asarray(x, dtype=float))
