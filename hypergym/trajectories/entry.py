"""Nominal re-entry trajectories: the Shuttle entry and the theory's special cases.

* :func:`shuttle_entry` flies the Orbiter's angle-of-attack schedule (against Mach) from the
  entry interface, with the bank angle modulated by :class:`QEGGuidance` to hold a
  quasi-equilibrium glide, until Mach 2.5.
* :func:`generic_entry` flies the generic delta-wing vehicle (as a pitch-trimmed point mass,
  :func:`~hypergym.vehicles.trimmed.generic_point_mass`) along its own angle-of-attack
  schedule with the same guidance, with bank reversals, from 7 km/s to Mach 5.
* :func:`steep_ballistic_entry` and :func:`shallow_glide_entry` are the special cases of
  theory section 1 (steep ballistic entry in an exponential atmosphere; shallow gliding entry
  whose long-period oscillation makes the pitch equation a damped Mathieu equation).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import PchipInterpolator

from hypergym import units
from hypergym.atmosphere import Atmosphere, betts_exponential, ussa1976
from hypergym.flight.planet import Planet, betts_earth
from hypergym.trajectories.profile import EntryProfile
from hypergym.trajectories.simulate import EndConditions, Guidance, simulate_entry
from hypergym.vehicles import Vehicle, shuttle_alpha_schedule, shuttle_orbiter

__all__ = [
    "GENERIC_ALPHA_SCHEDULE",
    "QEGGuidance",
    "generic_alpha_schedule",
    "generic_entry",
    "shallow_glide_entry",
    "shuttle_entry",
    "steep_ballistic_entry",
]


@dataclass(frozen=True)
class QEGGuidance:
    r"""Quasi-equilibrium-glide bank modulation with a Mach-scheduled angle of attack.

    The vertical lift needed to follow a reference flight-path angle is

    .. math::

        \frac{L}{m}\cos\sigma = \left(g - \frac{v^2}{r}\right)\cos\gamma
            + k_\gamma v (\gamma_{ref} - \gamma),
        \qquad
        \gamma_{ref} = \arcsin\frac{\dot h_{eq}}{v} + k_h \frac{H_s}{v}
            \ln\frac{\rho}{\rho_{eq}(v)},

    where the equilibrium-glide density is ``rho_eq = 2 m (g - v^2/r) / (S C_L v^2 cos
    sigma_ref)``, ``H_s = -rho / rho'`` is the local density scale height and ``h_eq' =
    H_s (2v / (r (g - v^2/r)) + 2/v) v'`` the equilibrium sink rate. ``cos sigma`` is clipped
    to ``[cos sigma_max, 1]``; the bank is negative (lift turned to the north for an eastward
    heading) until the first of the ``reversals``.

    A bank reversal at speed ``v_r`` rolls the lift vector through wings level to the other
    side while the speed falls through ``[v_r + w/2, v_r - w/2]`` (``w = reversal_width``):
    the bank is the glide's magnitude times ``sin(pi/2 clip(2 (v - v_r) / w, -1, 1))`` for
    each reversal, so it stays smooth (the linear models along the entry differentiate it)
    and its rate peaks at about ``pi |sigma| |v'| / w`` mid-reversal.

    Parameters
    ----------
    vehicle, atmosphere, planet
        Models (SI units).
    bank_ref : float
        Reference bank ``sigma_ref`` of the equilibrium glide (rad); it leaves lift in reserve.
    bank_max : float
        Largest bank magnitude (rad).
    k_gamma : float
        Flight-path-angle tracking gain (1/s).
    k_h : float
        Altitude-error gain (1/s).
    alpha_schedule : callable
        Angle of attack (rad) against Mach number.
    reversals : tuple of float
        Speeds (m/s) of the bank reversals, decreasing; none by default.
    reversal_width : float
        Speed fallen during one reversal (m/s).
    """

    vehicle: Vehicle
    atmosphere: Atmosphere
    planet: Planet
    bank_ref: float = float(np.deg2rad(50.0))
    bank_max: float = float(np.deg2rad(80.0))
    k_gamma: float = 0.05
    k_h: float = 0.01
    alpha_schedule: object = field(default=shuttle_alpha_schedule, repr=False)
    reversals: tuple[float, ...] = ()
    reversal_width: float = 300.0

    def __post_init__(self) -> None:
        r = np.asarray(self.reversals, dtype=float)
        if not (np.isfinite(self.reversal_width) and self.reversal_width > 0):
            raise ValueError(f"reversal_width={self.reversal_width!r} m/s must be positive")
        if r.ndim != 1 or not np.all(np.isfinite(r)) or np.any(r <= 0) or np.any(
                np.diff(r) > -self.reversal_width):
            raise ValueError(f"reversals={self.reversals!r} must be positive speeds (m/s), "
                             f"decreasing by more than reversal_width={self.reversal_width} "
                             "m/s from one to the next")

    def bank_sign(self, v: float) -> float:
        """The factor of the bank magnitude at speed ``v`` (m/s): -1 before any reversal."""
        sign = -1.0
        for v_r in self.reversals:
            sign *= float(np.sin(0.5 * np.pi * np.clip(2.0 * (v - v_r) / self.reversal_width,
                                                       -1.0, 1.0)))
        return sign

    def __call__(self, t: float, y: NDArray[np.float64]) -> tuple[float, float]:
        """Return ``(alpha, bank)`` (rad) at time ``t`` (s) and state ``y``."""
        h = min(max(float(y[0]), self.atmosphere.h_min), self.atmosphere.h_max)
        v, gam = float(y[3]), float(y[4])
        veh = self.vehicle
        rho = float(self.atmosphere.density(h))
        drho = float(self.atmosphere.density_gradient(h))
        a_snd = float(self.atmosphere.speed_of_sound(h))
        mach = v / a_snd
        alpha = float(self.alpha_schedule(mach))  # type: ignore[operator]
        r = self.planet.radius + h
        g = self.planet.mu / r**2
        cl = float(veh.C_L(alpha, mach))
        cd = float(veh.C_D(alpha, mach))
        q_s = 0.5 * rho * v**2 * veh.reference_area
        lift = q_s * cl / veh.mass
        drag = q_s * cd / veh.mass
        deficit = max(g - v**2 / r, 1e-6)
        rho_eq = 2.0 * veh.mass * deficit / (veh.reference_area * cl * v**2
                                             * np.cos(self.bank_ref))
        h_s = -rho / drho
        vdot = -drag - g * np.sin(gam)
        hdot_eq = h_s * (2.0 * v / (r * deficit) + 2.0 / v) * vdot
        gamma_ref = (np.arcsin(np.clip(hdot_eq / v, -0.5, 0.5))
                     + self.k_h * h_s * np.log(rho / rho_eq) / v)
        need = deficit * np.cos(gam) + self.k_gamma * v * (gamma_ref - gam)
        cos_bank = np.clip(need / max(lift, 1e-12), np.cos(self.bank_max), 1.0)
        if not self.reversals:
            return alpha, -float(np.arccos(cos_bank))
        return alpha, self.bank_sign(v) * float(np.arccos(cos_bank))


def shuttle_entry(
    *,
    vehicle: Vehicle | None = None,
    atmosphere: Atmosphere | None = None,
    planet: Planet | None = None,
    altitude: float = 400_000.0 * units.FT,
    velocity: float = 25_000.0 * units.FT,
    flight_path_angle: float = float(np.deg2rad(-1.2)),
    heading: float = float(np.deg2rad(90.0)),
    final_mach: float = 2.5,
    bank_ref: float = float(np.deg2rad(50.0)),
    rtol: float = 1e-10,
    n_samples: int = 4001,
) -> EntryProfile:
    """Shuttle Orbiter entry from the entry interface to Mach 2.5.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Default :func:`~hypergym.vehicles.shuttle_orbiter`.
    atmosphere : Atmosphere, optional
        Default the 1976 U.S. Standard Atmosphere.
    planet : Planet, optional
        Default :func:`~hypergym.flight.planet.betts_earth`.
    altitude : float
        Entry-interface altitude (m), default 400,000 ft.
    velocity : float
        Entry speed (m/s), default 25,000 ft/s.
    flight_path_angle : float
        Entry flight-path angle (rad), default -1.2 deg.
    heading : float
        Initial heading (rad from north), default 90 deg (east).
    final_mach : float
        Nominal end (terminal-area interface), default Mach 2.5.
    bank_ref : float
        Reference bank of the equilibrium glide (rad), see :class:`QEGGuidance`.
    rtol : float
        Integration tolerance.
    n_samples : int
        Samples of the returned profile.

    Returns
    -------
    EntryProfile
    """
    return _glide(vehicle or shuttle_orbiter(), atmosphere, planet,
                  (altitude, velocity, flight_path_angle, heading), final_mach,
                  "Shuttle entry (QEG)", rtol, n_samples, bank_ref=bank_ref)


def _glide(vehicle: Vehicle, atmosphere: Atmosphere | None, planet: Planet | None,
           start: tuple[float, float, float, float], final_mach: float, name: str,
           rtol: float, n_samples: int, **guidance: Any) -> EntryProfile:
    """A :class:`QEGGuidance` entry from ``(h, v, gamma, psi)`` to ``final_mach``.

    It starts at zero longitude and latitude; the default atmosphere is USSA 1976, the default
    planet Betts' Earth.
    """
    atm: Atmosphere = atmosphere or ussa1976()
    pl = planet or betts_earth()
    h, v, gam, psi = start
    y0 = np.array([h, 0.0, 0.0, v, gam, psi, 0.0])
    return simulate_entry(y0, QEGGuidance(vehicle, atm, pl, **guidance),
                          EndConditions(mach=final_mach, floor=1000.0), vehicle, atm, pl,
                          name=name, rtol=rtol, n_samples=n_samples)


GENERIC_ALPHA_SCHEDULE: tuple[tuple[float, float], ...] = (
    (5.0, 12.0), (8.0, 12.0), (16.0, 22.0), (30.0, 22.0))
"""Angle of attack (deg) against Mach number of the generic vehicle's entry (chosen here).

22 deg at high speed keeps the lift coefficient (0.35) and the drag up while the heating is
highest, and stays under the 24 deg above which the vehicle's ``C_n,beta`` turns negative (the
vehicle's module notes); 12 deg at the end is near its best lift-to-drag ratio (3.5 at 5 to
10 deg). The elevon trims every point of it (-4.3 to -7.7 deg).
"""


def generic_alpha_schedule(mach: Any) -> Any:
    """Angle of attack (rad) of :data:`GENERIC_ALPHA_SCHEDULE` at Mach ``mach``.

    A monotone cubic (PCHIP) through the table, held constant outside it.
    """
    m, a = np.array(GENERIC_ALPHA_SCHEDULE).T
    return np.deg2rad(PchipInterpolator(m, a)(np.clip(mach, m[0], m[-1])))


def generic_entry(
    *,
    vehicle: Vehicle | None = None,
    atmosphere: Atmosphere | None = None,
    planet: Planet | None = None,
    altitude: float = 400_000.0 * units.FT,
    velocity: float = 7_000.0,
    flight_path_angle: float = float(np.deg2rad(-1.0)),
    heading: float = float(np.deg2rad(90.0)),
    final_mach: float = 5.0,
    bank_ref: float = float(np.deg2rad(50.0)),
    reversals: tuple[float, ...] = (5_000.0, 3_000.0),
    reversal_width: float = 300.0,
    rtol: float = 1e-10,
    n_samples: int = 4001,
) -> EntryProfile:
    """The generic delta-wing vehicle's entry, from 400,000 ft and 7 km/s to Mach 5.

    Quasi-equilibrium glide (:class:`QEGGuidance`) along :func:`generic_alpha_schedule`, with
    bank reversals. The vehicle is a cruise vehicle (Mach 5-8), not an orbiter: the entry
    starts below orbital speed and ends at the low end of its cruise band, where its
    hypersonic (Newtonian and Lees) aerodynamics stop being a fair model.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Default :func:`~hypergym.vehicles.trimmed.generic_point_mass` (58.5 lb/ft^2).
    atmosphere, planet
        Default the 1976 U.S. Standard Atmosphere and Betts' Earth.
    altitude, velocity, flight_path_angle, heading : float
        Initial state (m, m/s, rad, rad from north).
    final_mach : float
        Nominal end.
    bank_ref : float
        Reference bank of the equilibrium glide (rad).
    reversals, reversal_width
        Speeds of the bank reversals and the speed fallen during each (m/s), see
        :class:`QEGGuidance`.
    rtol : float
        Integration tolerance.
    n_samples : int
        Samples of the returned profile.

    Returns
    -------
    EntryProfile
    """
    from hypergym.vehicles.trimmed import generic_point_mass

    return _glide(vehicle or generic_point_mass(), atmosphere, planet,
                  (altitude, velocity, flight_path_angle, heading), final_mach,
                  "generic vehicle entry (QEG, bank reversals)", rtol, n_samples,
                  bank_ref=bank_ref, alpha_schedule=generic_alpha_schedule,
                  reversals=tuple(reversals), reversal_width=reversal_width)


def _constant_controls(alpha: float, bank: float) -> Guidance:
    def guidance(t: float, y: NDArray[np.float64]) -> tuple[float, float]:
        return alpha, bank
    return guidance


def steep_ballistic_entry(
    *,
    flight_path_angle: float = float(np.deg2rad(-30.0)),
    velocity: float = 7000.0,
    altitude: float = 120_000.0,
    final_altitude: float = 15_000.0,
    alpha: float = float(np.deg2rad(40.0)),
    gravity: bool = False,
    vehicle: Vehicle | None = None,
    atmosphere: Atmosphere | None = None,
    planet: Planet | None = None,
    n_samples: int = 4001,
) -> EntryProfile:
    """Steep ballistic entry: no lift, constant attitude, exponential atmosphere.

    The theory's special case (R 4, P I) neglects lift and gravity; with ``gravity=False``
    the flight is a straight line in inertial space whose speed decays as
    ``v = v0 exp(-(S C_D / 2m) int rho ds)``, the exact answer the tests check.

    Parameters
    ----------
    flight_path_angle : float
        Entry flight-path angle (rad), negative.
    velocity, altitude : float
        Entry speed (m/s) and altitude (m).
    final_altitude : float
        Nominal end (m).
    alpha : float
        Constant angle of attack (rad) (sets ``C_D``; lift is switched off).
    gravity : bool
        Keep gravity (default off, as in the special case).
    vehicle, atmosphere, planet
        Defaults: Shuttle, Betts' exponential atmosphere, Betts' Earth.
    n_samples : int
        Samples of the returned profile.
    """
    if not flight_path_angle < 0:
        raise ValueError(f"flight_path_angle {flight_path_angle!r} rad must be negative")
    veh = vehicle or shuttle_orbiter()
    atm: Atmosphere = atmosphere or betts_exponential()
    pl = planet or betts_earth()
    y0 = np.array([altitude, 0.0, 0.0, velocity, flight_path_angle, np.pi / 2, 0.0])
    return simulate_entry(y0, _constant_controls(alpha, 0.0),
                          EndConditions(altitude=final_altitude, floor=0.0), veh,
                          atm, pl, name="steep ballistic entry", lift_on=False,
                          gravity_on=gravity, n_samples=n_samples)


def shallow_glide_entry(
    *,
    flight_path_angle: float = float(np.deg2rad(-0.5)),
    velocity: float = 7000.0,
    altitude: float = 80_000.0,
    alpha: float = float(np.deg2rad(40.0)),
    bank: float = 0.0,
    final_velocity: float = 2000.0,
    vehicle: Vehicle | None = None,
    atmosphere: Atmosphere | None = None,
    planet: Planet | None = None,
    n_samples: int = 4001,
) -> EntryProfile:
    """Shallow gliding entry at constant angle of attack and bank.

    Started off equilibrium, the trajectory oscillates slowly about the equilibrium glide
    (the long-period trajectory mode); along it the pitch equation has periodically varying
    coefficients, the damped Mathieu case of the theory.

    Parameters
    ----------
    flight_path_angle, velocity, altitude : float
        Initial state (rad, m/s, m).
    alpha, bank : float
        Constant controls (rad).
    final_velocity : float
        Nominal end (m/s).
    vehicle, atmosphere, planet
        Defaults: Shuttle, Betts' exponential atmosphere, Betts' Earth.
    n_samples : int
        Samples of the returned profile.
    """
    veh = vehicle or shuttle_orbiter()
    atm: Atmosphere = atmosphere or betts_exponential()
    pl = planet or betts_earth()
    y0 = np.array([altitude, 0.0, 0.0, velocity, flight_path_angle, np.pi / 2, 0.0])
    return simulate_entry(y0, _constant_controls(alpha, bank),
                          EndConditions(velocity=final_velocity, floor=1000.0), veh,
                          atm, pl, name="shallow glide entry", n_samples=n_samples)
