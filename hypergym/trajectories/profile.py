"""The nominal entry profile handed from the trajectory stage to the models.

An :class:`EntryProfile` holds the sampled state and controls along one trajectory and the
vehicle, atmosphere and planet that produced it. Derived quantities (density, Mach number,
dynamic pressure, heat rate, load factor, ...) are computed from those on first use, never
stored twice. It interpolates every quantity by time ``t`` or by reference lengths flown
``xi`` (``L dxi/dt = V``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline

from hypergym.atmosphere import Atmosphere
from hypergym.flight.planet import Planet
from hypergym.trajectories.dynamics import specific_energy
from hypergym.vehicles import Vehicle

__all__ = ["EntryProfile"]

FloatArray = NDArray[np.float64]

_STORED = ("t", "xi", "altitude", "longitude", "latitude", "velocity", "flight_path_angle",
           "heading", "alpha", "bank")
_DERIVED = ("density", "speed_of_sound", "mach", "dynamic_pressure", "heat_rate",
            "load_factor", "lift_acceleration", "drag_acceleration", "gravity", "radius",
            "energy")


@dataclass(frozen=True, eq=False)
class EntryProfile:
    """A sampled nominal entry trajectory (SI units, radians).

    Parameters
    ----------
    t : ndarray
        Time (s), strictly increasing.
    xi : ndarray
        Reference lengths flown (-), ``L dxi/dt = V``, strictly increasing.
    altitude, longitude, latitude, velocity, flight_path_angle, heading : ndarray
        The point-mass state (m, rad, rad, m/s, rad, rad).
    alpha, bank : ndarray
        Angle of attack and bank angle (rad) flown.
    vehicle : Vehicle
    atmosphere : Atmosphere
    planet : Planet
    name : str
        What produced the profile.
    meta : dict
        Solver statistics and settings (free-form, for reports).
    """

    t: FloatArray
    xi: FloatArray
    altitude: FloatArray
    longitude: FloatArray
    latitude: FloatArray
    velocity: FloatArray
    flight_path_angle: FloatArray
    heading: FloatArray
    alpha: FloatArray
    bank: FloatArray
    vehicle: Vehicle
    atmosphere: Atmosphere
    planet: Planet
    name: str = "entry profile"
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        n = np.asarray(self.t).shape
        for name in _STORED:
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.ndim != 1 or arr.shape != n:
                raise ValueError(f"profile array {name} has shape {arr.shape}, expected {n}")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"profile array {name} contains NaN or inf")
            object.__setattr__(self, name, arr)
        if n[0] < 4:
            raise ValueError(f"a profile needs at least 4 samples, got {n[0]}")
        for name in ("t", "xi"):
            if np.any(np.diff(getattr(self, name)) <= 0):
                raise ValueError(f"profile {name} must be strictly increasing")

    # ----------------------------------------------------------------- derived quantities
    @cached_property
    def density(self) -> FloatArray:
        """Air density (kg/m^3)."""
        return np.asarray(self.atmosphere.density(self.altitude))

    @cached_property
    def speed_of_sound(self) -> FloatArray:
        """Speed of sound (m/s)."""
        return np.asarray(self.atmosphere.speed_of_sound(self.altitude))

    @property
    def mach(self) -> FloatArray:
        """Mach number (-)."""
        return self.velocity / self.speed_of_sound

    @property
    def dynamic_pressure(self) -> FloatArray:
        """Dynamic pressure ``rho V^2 / 2`` (Pa)."""
        return 0.5 * self.density * self.velocity**2

    @property
    def radius(self) -> FloatArray:
        """Distance from the planet's centre (m)."""
        return self.planet.radius + self.altitude

    @property
    def gravity(self) -> FloatArray:
        """Gravitational acceleration (m/s^2)."""
        return np.asarray(self.planet.gravity(self.altitude))

    @property
    def lift_acceleration(self) -> FloatArray:
        """Lift per unit mass (m/s^2)."""
        v = self.vehicle
        return self.dynamic_pressure * v.reference_area * v.C_L(self.alpha, self.mach) / v.mass

    @property
    def drag_acceleration(self) -> FloatArray:
        """Drag per unit mass (m/s^2)."""
        v = self.vehicle
        return self.dynamic_pressure * v.reference_area * v.C_D(self.alpha, self.mach) / v.mass

    @property
    def load_factor(self) -> FloatArray:
        """Aerodynamic load factor ``sqrt(L^2 + D^2) / (m g0)`` (-)."""
        return np.hypot(self.lift_acceleration, self.drag_acceleration) / 9.80665

    @property
    def heat_rate(self) -> FloatArray:
        """Heat rate of the vehicle's heating model (W/m^2); NaN if it has none."""
        if self.vehicle.heating is None:
            return np.full_like(self.t, np.nan)
        return np.asarray(self.vehicle.heating.heat_rate(self.density, self.velocity, self.alpha))

    @property
    def energy(self) -> FloatArray:
        """Specific mechanical energy ``V^2/2 - mu/r`` (J/kg)."""
        return np.asarray(specific_energy(self.altitude, self.velocity, self.planet))

    @property
    def duration(self) -> float:
        """Time of flight (s)."""
        return float(self.t[-1] - self.t[0])

    # ---------------------------------------------------------------------- interpolation
    @cached_property
    def _splines_t(self) -> dict[str, CubicSpline]:
        return {name: CubicSpline(self.t, getattr(self, name)) for name in _STORED[1:]}

    @cached_property
    def _derived_splines_t(self) -> dict[str, CubicSpline]:
        return {name: CubicSpline(self.t, getattr(self, name)) for name in _DERIVED}

    @cached_property
    def _t_of_xi(self) -> CubicSpline:
        return CubicSpline(self.xi, self.t)

    def quantity_names(self) -> tuple[str, ...]:
        """Names accepted by :meth:`interpolate`."""
        return _STORED + _DERIVED

    def time_at_xi(self, xi: ArrayLike) -> FloatArray:
        """Time (s) at which ``xi`` reference lengths have been flown."""
        x = np.asarray(xi, dtype=float)
        self._check_range("xi", x, self.xi)
        return np.asarray(self._t_of_xi(x))

    def interpolate(self, name: str, *, t: ArrayLike | None = None,
                    xi: ArrayLike | None = None, derivative: int = 0) -> FloatArray:
        """Interpolate a quantity at times ``t`` (s) or at distances ``xi`` (-).

        Parameters
        ----------
        name : str
            One of :meth:`quantity_names`.
        t, xi : array_like
            Exactly one of them.
        derivative : int
            0 for the value; 1 or 2 for a time derivative of a stored quantity (per s).

        Returns
        -------
        ndarray
        """
        if (t is None) == (xi is None):
            raise ValueError("give exactly one of t and xi")
        tt = self.time_at_xi(xi) if xi is not None else np.asarray(t, dtype=float)
        self._check_range("t", tt, self.t)
        if name == "t":
            return tt
        if name in _STORED:
            return np.asarray(self._splines_t[name](tt, derivative))
        if name in _DERIVED:
            if derivative:
                raise ValueError(f"derivatives of derived quantity {name!r} are not provided")
            return np.asarray(self._derived_splines_t[name](tt))
        raise ValueError(f"unknown quantity {name!r}; known: {self.quantity_names()}")

    @property
    def time_compression(self) -> float:
        """Factor by which :meth:`time_compressed` sped this profile up (1 for a real flight)."""
        return float(self.meta.get("time_compression", 1.0))

    def time_compressed(self, factor: float) -> EntryProfile:
        """The same states and controls passed ``factor`` times faster.

        ``t -> t_0 + (t - t_0) / factor`` with every other array unchanged, so the flight
        conditions vary ``factor`` times faster (the slowness parameter eps grows by
        ``factor``). The result is not a solution of the equations of motion: it serves
        studies of the variation speed. Models built on it know the factor
        (:attr:`time_compression`): :func:`hypergym.models.reentry_pitch` gives the
        compressed time-domain coefficients and no distance-domain ones, and the nonlinear
        planar equations refuse it.

        Parameters
        ----------
        factor : float
            Positive compression factor; 1 returns this profile.
        """
        if not (np.isfinite(factor) and factor > 0):
            raise ValueError(f"time-compression factor {factor!r} must be positive")
        if factor == 1.0:
            return self
        t = self.t[0] + (self.t - self.t[0]) / factor
        vals = {name: getattr(self, name) for name in _STORED[1:]}
        total = self.time_compression * factor
        meta = {**self.meta, "time_compression": total}
        name = self.name.split(" [x")[0] + (f" [x{total:g} faster]" if total != 1.0 else "")
        return EntryProfile(t=t, vehicle=self.vehicle, atmosphere=self.atmosphere,
                            planet=self.planet, name=name, meta=meta, **vals)

    def resample(self, t: ArrayLike) -> EntryProfile:
        """Return the profile sampled at the times ``t`` (s), strictly increasing."""
        tt = np.asarray(t, dtype=float)
        self._check_range("t", tt, self.t)
        vals = {name: np.asarray(self._splines_t[name](tt)) for name in _STORED[1:]}
        return EntryProfile(t=tt, vehicle=self.vehicle, atmosphere=self.atmosphere,
                            planet=self.planet, name=self.name, meta=dict(self.meta), **vals)

    @staticmethod
    def _check_range(name: str, x: FloatArray, grid: FloatArray) -> None:
        if not np.all(np.isfinite(x)):
            raise ValueError(f"{name} contains NaN or inf")
        tol = 1e-9 * max(1.0, abs(grid[-1]))
        if x.size and (x.min() < grid[0] - tol or x.max() > grid[-1] + tol):
            bad = x.min() if x.min() < grid[0] - tol else x.max()
            raise ValueError(
                f"{name}={bad:.6g} is outside the profile's range [{grid[0]:.6g}, {grid[-1]:.6g}]"
            )

    def summary(self) -> dict[str, float]:
        """Headline figures: time of flight, peaks and end state (SI units)."""
        i_end = -1
        return {
            "time_of_flight_s": self.duration,
            "xi_final": float(self.xi[-1]),
            "peak_heat_rate_W_m2": float(np.nanmax(self.heat_rate)),
            "peak_load_factor": float(np.max(self.load_factor)),
            "peak_dynamic_pressure_Pa": float(np.max(self.dynamic_pressure)),
            "final_altitude_m": float(self.altitude[i_end]),
            "final_velocity_m_s": float(self.velocity[i_end]),
            "final_mach": float(self.mach[i_end]),
            "final_latitude_deg": float(np.rad2deg(self.latitude[i_end])),
            "final_longitude_deg": float(np.rad2deg(self.longitude[i_end])),
        }
