"""Nominal re-entry trajectories: the Shuttle entry and the theory's special cases.

* :func:`shuttle_entry` flies the Orbiter's angle-of-attack schedule (against Mach) from the
  entry interface, with the bank angle modulated by :class:`QEGGuidance` to hold a
  quasi-equilibrium glide, until Mach 2.5.
* :func:`steep_ballistic_entry` and :func:`shallow_glide_entry` are the special cases of
  theory section 1 (steep ballistic entry in an exponential atmosphere; shallow gliding entry
  whose long-period oscillation makes the pitch equation a damped Mathieu equation).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from hypergym import units
from hypergym.atmosphere import Atmosphere, betts_exponential, ussa1976
from hypergym.flight.planet import Planet, betts_earth
from hypergym.trajectories.profile import EntryProfile
from hypergym.trajectories.simulate import EndConditions, Guidance, simulate_entry
from hypergym.vehicles import Vehicle, shuttle_alpha_schedule, shuttle_orbiter

__all__ = [
    "QEGGuidance",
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
    heading) and has no reversals.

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
    """

    vehicle: Vehicle
    atmosphere: Atmosphere
    planet: Planet
    bank_ref: float = float(np.deg2rad(50.0))
    bank_max: float = float(np.deg2rad(80.0))
    k_gamma: float = 0.05
    k_h: float = 0.01
    alpha_schedule: object = field(default=shuttle_alpha_schedule, repr=False)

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
        return alpha, -float(np.arccos(cos_bank))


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
    veh = vehicle or shuttle_orbiter()
    atm: Atmosphere = atmosphere or ussa1976()
    pl = planet or betts_earth()
    guidance = QEGGuidance(veh, atm, pl, bank_ref=bank_ref)
    y0 = np.array([altitude, 0.0, 0.0, velocity, flight_path_angle, heading, 0.0])
    return simulate_entry(y0, guidance, EndConditions(mach=final_mach, floor=1000.0),
                          veh, atm, pl, name="Shuttle entry (QEG)",
                          rtol=rtol, n_samples=n_samples)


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
