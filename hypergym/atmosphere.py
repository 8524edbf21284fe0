"""Atmosphere models: the 1976 U.S. Standard Atmosphere and the papers' exponential model.

Both models share one interface, :class:`Atmosphere`: vectorised functions of the geometric
altitude ``h`` in metres returning SI quantities.

* :class:`USSA1976` tabulates the 1976 U.S. Standard Atmosphere once (from the well-kept
  ``ussa1976`` package, geometric altitude 0-300 km, every 25 m) and interpolates
  ``ln rho``, ``ln p`` and ``T`` with a cubic spline. The interpolation error against the
  package is below 1e-5 relative (``tests/test_atmosphere.py``). The standard defines the speed
  of sound only below 86 km; above it this module uses ``a = sqrt(1.4 p / rho)``, which matches
  the standard's value at 86 km to 1e-5 and follows the falling mean molar mass above.
* :class:`ExponentialAtmosphere` is ``rho = rho0 exp(-h / H)`` with Betts' constants
  (``rho0 = 0.002378 slug/ft^3``, ``H = 23,800 ft``) by default. Its temperature is the
  isothermal one consistent with ``H`` (``T = g0 H M / R``); the special-case solutions of the
  theory need this model.

An altitude outside a model's range raises :class:`ValueError` naming the value and the range.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline

from hypergym import units

__all__ = [
    "USSA1976",
    "Atmosphere",
    "ExponentialAtmosphere",
    "betts_exponential",
    "ussa1976",
]

FloatArray = NDArray[np.float64]

GAMMA_AIR = 1.4
"""Ratio of specific heats of air (-)."""
R_STAR = 8.31432
"""Universal gas constant of the 1976 standard (J / (mol K))."""
M0 = 0.0289644
"""Sea-level mean molar mass of air (kg / mol)."""


def _check_altitude(h: ArrayLike, h_min: float, h_max: float, name: str) -> FloatArray:
    arr = np.asarray(h, dtype=float)
    if not np.all(np.isfinite(arr)):
        bad = arr[~np.isfinite(arr)].ravel()[0]
        raise ValueError(f"altitude {bad!r} m is not finite ({name})")
    if arr.size and (arr.min() < h_min or arr.max() > h_max):
        bad = arr.min() if arr.min() < h_min else arr.max()
        raise ValueError(
            f"altitude {bad:.6g} m is outside the {name} range [{h_min:.6g}, {h_max:.6g}] m"
        )
    return arr


class Atmosphere(Protocol):
    """What every atmosphere model provides (SI units, geometric altitude ``h`` in m)."""

    @property
    def h_min(self) -> float:
        """Lowest altitude of the model (m)."""
        ...

    @property
    def h_max(self) -> float:
        """Highest altitude of the model (m)."""
        ...

    def density(self, h: ArrayLike) -> FloatArray:
        """Density (kg/m^3)."""
        ...

    def density_gradient(self, h: ArrayLike) -> FloatArray:
        """Altitude derivative of density (kg/m^4)."""
        ...

    def pressure(self, h: ArrayLike) -> FloatArray:
        """Static pressure (Pa)."""
        ...

    def temperature(self, h: ArrayLike) -> FloatArray:
        """Kinetic temperature (K)."""
        ...

    def speed_of_sound(self, h: ArrayLike) -> FloatArray:
        """Speed of sound (m/s)."""
        ...


@cache
def _ussa_table(h_max: float, step: float) -> tuple[CubicSpline, CubicSpline, CubicSpline]:
    import ussa1976 as _ussa  # imported lazily: it pulls in xarray

    z = np.arange(0.0, h_max + step / 2, step)
    ds = _ussa.compute(z=z, variables=["t", "p", "rho"])
    return (
        CubicSpline(z, np.log(ds["rho"].values)),
        CubicSpline(z, np.log(ds["p"].values)),
        CubicSpline(z, ds["t"].values),
    )


@dataclass(frozen=True)
class USSA1976:
    """The 1976 U.S. Standard Atmosphere, tabulated once and interpolated.

    Parameters
    ----------
    h_max : float, optional
        Top of the table (m), default 300 km; at most 1000 km.
    step : float, optional
        Table spacing (m), default 25 m.
    """

    h_min: float = 0.0
    h_max: float = 300_000.0
    step: float = 25.0

    def __post_init__(self) -> None:
        if not 86_000.0 <= self.h_max <= 1_000_000.0:
            raise ValueError(f"h_max {self.h_max!r} m must lie in [86e3, 1e6] m")
        if not 1.0 <= self.step <= 1000.0:
            raise ValueError(f"step {self.step!r} m must lie in [1, 1000] m")
        if self.h_min != 0.0:
            raise ValueError(f"h_min {self.h_min!r} m: the 1976 standard starts at 0 m")

    def _splines(self) -> tuple[CubicSpline, CubicSpline, CubicSpline]:
        return _ussa_table(self.h_max, self.step)

    def density(self, h: ArrayLike) -> FloatArray:
        """Density (kg/m^3) at geometric altitude ``h`` (m)."""
        z = _check_altitude(h, self.h_min, self.h_max, "USSA1976")
        return np.exp(self._splines()[0](z))

    def density_gradient(self, h: ArrayLike) -> FloatArray:
        """Altitude derivative of density (kg/m^4) at ``h`` (m)."""
        z = _check_altitude(h, self.h_min, self.h_max, "USSA1976")
        s = self._splines()[0]
        return np.exp(s(z)) * s(z, 1)

    def pressure(self, h: ArrayLike) -> FloatArray:
        """Static pressure (Pa) at ``h`` (m)."""
        z = _check_altitude(h, self.h_min, self.h_max, "USSA1976")
        return np.exp(self._splines()[1](z))

    def temperature(self, h: ArrayLike) -> FloatArray:
        """Temperature (K) at ``h`` (m), as tabulated by ``ussa1976``."""
        z = _check_altitude(h, self.h_min, self.h_max, "USSA1976")
        return np.asarray(self._splines()[2](z), dtype=float)

    def speed_of_sound(self, h: ArrayLike) -> FloatArray:
        """Speed of sound ``sqrt(1.4 p / rho)`` (m/s) at ``h`` (m)."""
        return np.sqrt(GAMMA_AIR * self.pressure(h) / self.density(h))


@dataclass(frozen=True)
class ExponentialAtmosphere:
    """Isothermal exponential atmosphere ``rho = rho0 exp(-h / H)``.

    Parameters
    ----------
    rho0 : float
        Density at ``h = 0`` (kg/m^3). Default: Betts' 0.002378 slug/ft^3.
    scale_height : float
        Density scale height ``H`` (m). Default: Betts' 23,800 ft.
    h_max : float
        Highest altitude accepted (m), default 400 km.
    """

    rho0: float = units.slug_per_ft3_to_kg_per_m3(0.002378)
    scale_height: float = 23_800.0 * units.FT
    h_min: float = 0.0
    h_max: float = 400_000.0
    g0: float = field(default=units.G0, repr=False)

    def __post_init__(self) -> None:
        if not (np.isfinite(self.rho0) and self.rho0 > 0):
            raise ValueError(f"rho0 {self.rho0!r} kg/m^3 must be positive")
        if not (np.isfinite(self.scale_height) and self.scale_height > 0):
            raise ValueError(f"scale_height {self.scale_height!r} m must be positive")

    @property
    def beta(self) -> float:
        """Inverse scale height ``1/H`` (1/m)."""
        return 1.0 / self.scale_height

    def density(self, h: ArrayLike) -> FloatArray:
        """Density (kg/m^3) at ``h`` (m)."""
        z = _check_altitude(h, self.h_min, self.h_max, "exponential atmosphere")
        return self.rho0 * np.exp(-z / self.scale_height)

    def density_gradient(self, h: ArrayLike) -> FloatArray:
        """Altitude derivative of density (kg/m^4) at ``h`` (m)."""
        return -self.density(h) / self.scale_height

    def temperature(self, h: ArrayLike) -> FloatArray:
        """Isothermal temperature ``g0 H M0 / R`` (K) consistent with the scale height."""
        z = _check_altitude(h, self.h_min, self.h_max, "exponential atmosphere")
        return np.full_like(z, self.g0 * self.scale_height * M0 / R_STAR)

    def pressure(self, h: ArrayLike) -> FloatArray:
        """Hydrostatic pressure ``rho g0 H`` (Pa) of the isothermal model."""
        return self.density(h) * self.g0 * self.scale_height

    def speed_of_sound(self, h: ArrayLike) -> FloatArray:
        """Speed of sound ``sqrt(1.4 p / rho)`` (m/s) of the isothermal model."""
        return np.sqrt(GAMMA_AIR * self.pressure(h) / self.density(h))


def ussa1976() -> USSA1976:
    """Return the default 1976 U.S. Standard Atmosphere (0-300 km)."""
    return USSA1976()


def betts_exponential() -> ExponentialAtmosphere:
    """Return Betts' exponential atmosphere (rho0 = 0.002378 slug/ft^3, H = 23,800 ft)."""
    return ExponentialAtmosphere()
