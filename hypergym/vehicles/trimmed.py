"""The generic vehicle as a point mass: its trimmed lift and drag, for entry trajectories.

The entry machinery (:mod:`hypergym.trajectories`) flies a :class:`~hypergym.vehicles.Vehicle`,
whose lift and drag are functions of angle of attack and Mach number. For the generic
delta-wing vehicle (:func:`~hypergym.vehicles.generic_hypersonic_vehicle`) these are the
coefficients of its 6-DoF aerodynamic model in symmetric flight (no sideslip, rates or
antisymmetric deflections) **at the elevon that trims the pitching moment**, ``C_m = 0``:
:func:`trim_elevon` solves for it at each (alpha, Mach) node, and :class:`TrimmedCoefficient`
splines the wind-axis ``C_L`` and ``C_D`` there (bicubic in alpha and log Mach, with the
analytic alpha derivative of the spline). The flight-path dynamics then see what a vehicle
holding pitch trim gets; the moment of the rate-dependent terms is left to the pitch loop.

Data and ranges
---------------
* The grid covers alpha 0-30 deg (the vehicle's alpha limit) and Mach 3-30; outside it the
  coefficients are held at the edge in Mach and refused in alpha.
* ``C_m_alpha``, ``C_m_q`` and ``C_m_delta_e`` of the point-mass :class:`Vehicle` (read only by
  the Shuttle's pitch model, given here for completeness) are the panel method's at the
  reference condition :data:`REFERENCE` with the elevon trimmed, each with a range of
  +-50 % (no measured data exist for this vehicle); ``C_m_alpha_dot`` has no panel value
  (quasi-steady Newtonian flow has none) and is 0 in ``[C_m_q, 0]``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import RectBivariateSpline
from scipy.optimize import brentq

from hypergym.vehicles.aero import UncertainParameter
from hypergym.vehicles.generic import GenericVehicle, generic_hypersonic_vehicle
from hypergym.vehicles.vehicle import Vehicle
from hypergym.vehicles.wind_axes import wind_axis_coefficients

__all__ = ["ALPHA_GRID", "MACH_GRID", "REFERENCE", "SuttonGraves", "TrimmedCoefficient",
           "generic_point_mass", "trim_elevon", "trimmed_lift_to_drag"]

FloatArray = NDArray[np.float64]

ALPHA_GRID = np.deg2rad(np.arange(0.0, 30.5, 1.0))
"""Angles of attack (rad) of the trimmed tables: 0 to 30 deg in 1 deg."""
MACH_GRID = np.array([3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 15.0, 18.0, 22.0, 26.0, 30.0])
"""Mach numbers of the trimmed tables."""
REFERENCE = (float(np.deg2rad(15.0)), 10.0)
"""(alpha (rad), Mach) at which the point-mass pitch derivatives are evaluated."""


def trim_elevon(vehicle: GenericVehicle, alpha: float, mach: float) -> float:
    """The elevon deflection (rad) with ``C_m = 0`` in symmetric flight at ``alpha``, Mach.

    Parameters
    ----------
    vehicle : GenericVehicle
    alpha : float
        Angle of attack (rad).
    mach : float
        Mach number (-).

    Returns
    -------
    float
        ``delta_e`` (rad), inside the vehicle's elevon limits.

    Raises
    ------
    ValueError
        If no deflection inside the limits trims (``C_m`` has one sign over them).
    """
    lo, hi = vehicle.limits.delta_e

    def cm(de: float) -> float:
        return float(vehicle.aero.coefficients(alpha, 0.0, mach, (0.0, 0.0, 0.0),
                                               (de, 0.0, 0.0))[4])

    c_lo, c_hi = cm(lo), cm(hi)
    if c_lo * c_hi > 0:
        raise ValueError(f"no elevon in [{np.rad2deg(lo):.4g}, {np.rad2deg(hi):.4g}] deg trims "
                         f"alpha = {np.rad2deg(alpha):.4g} deg at Mach {mach:.4g} "
                         f"(C_m = {c_lo:.3g} and {c_hi:.3g} at the limits)")
    return float(brentq(cm, lo, hi, xtol=1e-14, rtol=1e-14, maxiter=200))


@dataclass(frozen=True, eq=False)
class TrimmedCoefficient:
    """``C_L`` or ``C_D`` at pitch trim, splined over (alpha, log Mach) (module notes).

    Parameters
    ----------
    alpha_grid, mach_grid : ndarray
        Nodes (rad, -), increasing.
    values : ndarray, shape (n_alpha, n_mach)
        The coefficient at the nodes.
    name : str
        ``"C_L"`` or ``"C_D"``, for messages.
    """

    alpha_grid: FloatArray
    mach_grid: FloatArray
    values: FloatArray
    name: str

    @cached_property
    def _spline(self) -> RectBivariateSpline:
        return RectBivariateSpline(self.alpha_grid, np.log(self.mach_grid), self.values,
                                   kx=3, ky=3, s=0)

    def _args(self, alpha: Any, mach: Any) -> tuple[FloatArray, FloatArray]:
        a = np.asarray(alpha, dtype=float)
        lo, hi = self.alpha_grid[0], self.alpha_grid[-1]
        if np.any(~np.isfinite(a)) or np.any(a < lo - 1e-12) or np.any(a > hi + 1e-12):
            raise ValueError(f"alpha = {np.rad2deg(a)} deg outside the trimmed {self.name} "
                             f"table [{np.rad2deg(lo):.4g}, {np.rad2deg(hi):.4g}] deg")
        m = np.clip(np.asarray(10.0 if mach is None else mach, dtype=float),
                    self.mach_grid[0], self.mach_grid[-1])
        a, m = np.broadcast_arrays(a, m)
        return a, np.log(m)

    def value(self, alpha: Any, mach: Any = None) -> Any:
        """The coefficient (-) at ``alpha`` (rad) and Mach (held at the table's edges)."""
        a, lm = self._args(alpha, mach)
        out = self._spline.ev(a, lm)
        return float(out) if out.ndim == 0 else out

    def d_alpha(self, alpha: Any, mach: Any = None) -> Any:
        """Its derivative with respect to alpha (1/rad), of the spline."""
        a, lm = self._args(alpha, mach)
        out = self._spline.ev(a, lm, dx=1)
        return float(out) if out.ndim == 0 else out


@dataclass(frozen=True)
class SuttonGraves:
    """Stagnation-point convective heat rate ``q = k sqrt(rho / R_n) v^3`` (Sutton and Graves).

    Parameters
    ----------
    nose_radius : float
        ``R_n`` (m).
    k : float
        ``1.7415e-4 kg^0.5 / m`` for air (SI: rho in kg/m^3, v in m/s, q in W/m^2).
    """

    nose_radius: float
    k: float = 1.7415e-4

    def heat_rate(self, density: Any, speed: Any, alpha: Any) -> Any:
        """Heat rate (W/m^2); ``alpha`` is not used (a stagnation point)."""
        return self.k * np.sqrt(density / self.nose_radius) * speed**3


def _trimmed_tables(vehicle: GenericVehicle) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Trim elevon, C_L and C_D on :data:`ALPHA_GRID` x :data:`MACH_GRID`."""
    de = np.array([[trim_elevon(vehicle, float(a), float(m)) for m in MACH_GRID]
                   for a in ALPHA_GRID])
    aa = np.broadcast_to(ALPHA_GRID[:, None], de.shape)
    mm = np.broadcast_to(MACH_GRID[None, :], de.shape)
    ctrl = np.stack([de, np.zeros_like(de), np.zeros_like(de)], axis=-1)
    C = vehicle.aero.coefficients(aa, 0.0, mm, (0.0, 0.0, 0.0), ctrl)
    lift, drag, _ = wind_axis_coefficients(C, aa, 0.0)
    return de, np.asarray(lift), np.asarray(drag)


@lru_cache(maxsize=4)
def generic_point_mass(vehicle: GenericVehicle | None = None) -> Vehicle:
    """The generic vehicle as a point mass with trimmed lift and drag (module notes).

    Parameters
    ----------
    vehicle : GenericVehicle, optional
        Default :func:`~hypergym.vehicles.generic_hypersonic_vehicle` (58.5 lb/ft^2).

    Returns
    -------
    Vehicle
        Mass, reference area, length and span, inertia and the trimmed ``C_L``, ``C_D``
        (:class:`TrimmedCoefficient`), with :class:`SuttonGraves` heating at the 1 ft nose.
    """
    gv = vehicle or generic_hypersonic_vehicle()
    _, lift, drag = _trimmed_tables(gv)
    a_ref, m_ref = REFERENCE
    de_ref = trim_elevon(gv, a_ref, m_ref)
    _, dC, _ = gv.panels.derivatives(a_ref, 0.0, m_ref, controls=(de_ref, 0.0, 0.0))
    where = (f"panel method at alpha {np.rad2deg(a_ref):g} deg, Mach {m_ref:g}, trimmed "
             "elevon; +-50 % (no measured data)")

    def ranged(value: float, source: str = where) -> UncertainParameter:
        return UncertainParameter(value, min(0.5 * value, 1.5 * value),
                                  max(0.5 * value, 1.5 * value), source)

    cm_alpha, cm_qhat, cm_de = float(dC[4, 0]), float(dC[4, 3]), float(dC[4, 5])
    # the Vehicle's C_m_q is per unit q L / V; the panel method's per unit q L / (2 V)
    cm_q = ranged(0.5 * cm_qhat)
    return Vehicle(
        name=f"{gv.name} (point mass, pitch-trimmed)", mass=gv.mass,
        reference_area=gv.reference_area, reference_length=gv.reference_length,
        span=gv.reference_span, Ixx=gv.Ixx, Iyy=gv.Iyy, Izz=gv.Izz, Ixz=gv.Ixz,
        lift=TrimmedCoefficient(ALPHA_GRID, MACH_GRID, lift, "C_L"),
        drag=TrimmedCoefficient(ALPHA_GRID, MACH_GRID, drag, "C_D"),
        C_m_alpha=ranged(cm_alpha), C_m_q=cm_q,
        C_m_alpha_dot=UncertainParameter(0.0, min(cm_q.value, 0.0), 0.0,
                                         "no panel value (quasi-steady Newtonian flow)"),
        C_m_delta_e=ranged(cm_de), delta_e_max=float(gv.limits.delta_e[1]),
        heating=SuttonGraves(nose_radius=0.3048))


def trimmed_lift_to_drag(vehicle: Vehicle, alpha: ArrayLike, mach: ArrayLike) -> FloatArray:
    """``C_L / C_D`` (-) of a point-mass vehicle at ``alpha`` (rad) and Mach."""
    return np.asarray(vehicle.C_L(alpha, mach)) / np.asarray(vehicle.C_D(alpha, mach))
