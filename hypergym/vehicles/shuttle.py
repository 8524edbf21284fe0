"""Space Shuttle Orbiter data for re-entry studies.

Sources (see ``../shared/docs/vehicle-data.md``; none of this is authoritative flight data):

* Mass, reference area, ``C_L`` and ``C_D`` fits and the heating model: J. T. Betts,
  *Practical Methods for Optimal Control*, maximum-crossrange example (as reproduced in
  OpenMDAO dymos ``examples/shuttle_reentry``): weight 203,000 lb, S = 2690 ft^2,
  ``C_L = -0.20704 + 0.029244 a``, ``C_D = 0.07854 - 0.61592e-2 a + 0.621408e-3 a^2``
  (a = alpha in degrees), heat rate ``q = 17700 sqrt(rho) (1e-4 v)^3.07 q_a(a)`` Btu/ft^2/s.
* Reference length: mean aerodynamic chord 39.57 ft; span 78.06 ft (simulator configurations).
* Inertia: simulator-derived principal values at 203,000 lb, Ixx 0.92e6, Iyy 8.2e6,
  Izz 7.4e6 slug ft^2; Iyy is uncertain in [5e6, 8.5e6] slug ft^2 (a hand-tuned simulator uses
  5.16e6). Ixz is set to zero (principal axes).
* Pitching-moment derivatives (body axes, about the entry trim point near alpha = 40 deg):

  ``C_m_alpha`` = -0.26 /rad, range [-0.35, -0.15]
      simulator tables: Cm = -0.0527 / -0.0637 / -0.0753 at alpha 37.5 / 40 / 42.5 deg,
      Mach 5 (about -0.0045 per deg); similar slopes at Mach 6 and 7.
  ``C_m_delta_e`` = -0.25 /rad, range [-0.32, -0.18]
      elevon increments at Mach 10-20, alpha 40 deg: dCm = -0.0555 for +10 deg and
      +0.032 for -10 deg (mean slope -0.0044 per deg).
  ``C_m_q`` = -5 /rad per unit ``q L / V``, range [-35, -1]
      no trustworthy public value; simulator values span -6 to -70 in a ``q L / (2V)``
      convention, i.e. -3 to -35 in this one. Kept wide on purpose.
  ``C_m_alpha_dot`` = -1 /rad per unit ``alpha_dot L / V``, range [-10, 0]
      no public value; taken as a fraction of ``C_m_q`` (a common hypersonic ratio) with a
      wide range.

* Elevon limit: +-30 deg (hypersonic usable range; the hinge limits are about -35/+20 deg).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np
from scipy.interpolate import PchipInterpolator

from hypergym import units
from hypergym.vehicles.aero import PolynomialInAlphaDeg, UncertainParameter
from hypergym.vehicles.vehicle import Vehicle, replace_fields

__all__ = [
    "SHUTTLE_ALPHA_SCHEDULE",
    "BettsHeating",
    "shuttle_alpha_schedule",
    "shuttle_orbiter",
]

BETTS_LIFT = PolynomialInAlphaDeg((-0.20704, 0.029244))
BETTS_DRAG = PolynomialInAlphaDeg((0.07854, -0.61592e-2, 0.621408e-3))

SHUTTLE_ALPHA_SCHEDULE: tuple[tuple[float, float], ...] = (
    (2.5, 15.0), (3.0, 16.0), (4.0, 19.0), (5.0, 23.0), (6.0, 27.0), (7.0, 30.0),
    (8.0, 34.0), (9.0, 36.0), (10.0, 38.0), (11.0, 39.0), (12.0, 40.0), (25.0, 40.0),
)
"""Entry-autopilot angle of attack (deg) against Mach number (simulator schedule)."""


def shuttle_alpha_schedule(mach: Any) -> Any:
    """Angle of attack (rad) of the Shuttle entry schedule at Mach number ``mach``.

    A monotone cubic (PCHIP) through the tabulated points of :data:`SHUTTLE_ALPHA_SCHEDULE`,
    so alpha and its Mach derivative are continuous (the linear models along the entry
    differentiate the nominal); held constant outside them (40 deg above Mach 12, 15 deg
    below Mach 2.5).
    """
    m = np.clip(mach, SHUTTLE_ALPHA_SCHEDULE[0][0], SHUTTLE_ALPHA_SCHEDULE[-1][0])
    return np.deg2rad(_schedule()(m))


@cache
def _schedule() -> PchipInterpolator:
    m, a = np.array(SHUTTLE_ALPHA_SCHEDULE).T
    return PchipInterpolator(m, a)


@dataclass(frozen=True)
class BettsHeating:
    """Betts' Shuttle heat-rate model, ``q = q_r(rho, v) q_a(alpha)`` (SI in and out).

    The fit is in Btu/ft^2/s with rho in slug/ft^3 and v in ft/s; this class converts at its
    boundary: density (kg/m^3), speed (m/s), alpha (rad) in, heat rate (W/m^2) out.
    """

    def heat_rate(self, density: Any, speed: Any, alpha: Any) -> Any:
        """Heat rate (W/m^2)."""
        rho_e = density / units.slug_per_ft3_to_kg_per_m3(1.0)
        v_e = speed / units.FT
        a = alpha * (180.0 / np.pi)
        q_r = 17700.0 * np.sqrt(rho_e) * (1e-4 * v_e) ** 3.07
        q_a = 1.0672181 + a * (-0.19213774e-1 + a * (0.21286289e-3 + a * (-0.10117249e-5)))
        return q_r * q_a * units.BTU_PER_FT2_S


def shuttle_orbiter(**overrides: Any) -> Vehicle:
    """Return the Space Shuttle Orbiter (SI units), optionally with some fields overridden.

    Parameters
    ----------
    **overrides
        Any :class:`~hypergym.vehicles.vehicle.Vehicle` field, in SI units; a float for a
        ``C_m_*`` field replaces its value and keeps its range and source.

    Returns
    -------
    Vehicle

    Raises
    ------
    ValueError
        For an unknown field or invalid data (for example a negative mass).

    Examples
    --------
    >>> v = shuttle_orbiter()
    >>> round(v.mass)
    92079
    >>> round(float(v.C_L(np.deg2rad(40.0))), 4)
    0.9627
    """
    base = Vehicle(
        name="Space Shuttle Orbiter (Betts fits)",
        mass=203_000.0 * units.LBF / units.G0,
        reference_area=2690.0 * units.FT**2,
        reference_length=39.57 * units.FT,
        span=78.06 * units.FT,
        Ixx=units.slug_ft2_to_kg_m2(0.92e6),
        Iyy=units.slug_ft2_to_kg_m2(8.2e6),
        Izz=units.slug_ft2_to_kg_m2(7.4e6),
        Ixz=0.0,
        lift=BETTS_LIFT,
        drag=BETTS_DRAG,
        C_m_alpha=UncertainParameter(-0.26, -0.35, -0.15, "simulator Cm tables, Mach 5-7"),
        C_m_q=UncertainParameter(-5.0, -35.0, -1.0, "no public value; simulator range"),
        C_m_alpha_dot=UncertainParameter(-1.0, -10.0, 0.0, "no public value; fraction of C_m_q"),
        C_m_delta_e=UncertainParameter(-0.25, -0.32, -0.18, "elevon increments, Mach 10-20"),
        delta_e_max=float(np.deg2rad(30.0)),
        heating=BettsHeating(),
    )
    return replace_fields(base, **overrides) if overrides else base
