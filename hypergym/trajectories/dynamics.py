r"""Three-degree-of-freedom point-mass entry dynamics over a spherical, non-rotating planet.

State (SI, radians): ``[h, lon, lat, v, gamma, psi, xi]``

=========  ==========================================================
``h``      altitude above the sphere (m)
``lon``    longitude (rad)
``lat``    latitude (rad)
``v``      speed relative to the (non-rotating) planet (m/s)
``gamma``  flight-path angle, positive up (rad)
``psi``    heading, measured from north towards east (rad)
``xi``     reference lengths flown, ``L dxi/dt = v`` (-)
=========  ==========================================================

Controls: angle of attack ``alpha`` (rad) and bank angle ``bank`` (rad, negative turns the
velocity towards the north for an eastward heading, as in Betts' example).

.. math::

    \dot h = v \sin\gamma, \quad
    \dot\phi = \frac{v \cos\gamma \sin\psi}{r \cos\theta}, \quad
    \dot\theta = \frac{v \cos\gamma \cos\psi}{r}, \quad
    \dot v = -\frac{D}{m} - g \sin\gamma,

    \dot\gamma = \frac{L \cos\sigma}{m v}
                 + \cos\gamma\left(\frac{v}{r} - \frac{g}{v}\right),
    \quad
    \dot\psi = \frac{L \sin\sigma}{m v \cos\gamma}
                 + \frac{v \cos\gamma \sin\psi \tan\theta}{r},
    \quad L \dot\xi = v,

with ``r = R + h``, ``g = mu / r^2``, ``L = q S C_L``, ``D = q S C_D``, ``q = rho v^2 / 2``.

:func:`point_mass_rates` takes the density and speed of sound as arguments and uses only
arithmetic and ``numpy`` ufuncs, so it accepts numpy arrays (batched over the last axis) and
CasADi symbols alike; :func:`entry_rhs` wraps it for :func:`scipy.integrate.solve_ivp`.

The planet model (:class:`Planet`, :func:`betts_earth`) lives in :mod:`hypergym.flight.planet`;
it is re-exported here.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from hypergym.atmosphere import Atmosphere
from hypergym.flight.planet import Planet, betts_earth
from hypergym.vehicles import Vehicle

__all__ = [
    "STATE_NAMES",
    "Planet",
    "betts_earth",
    "entry_rhs",
    "point_mass_rates",
    "specific_energy",
]

STATE_NAMES = ("altitude", "longitude", "latitude", "velocity", "flight_path_angle",
               "heading", "xi")


def point_mass_rates(
    state: Any,
    alpha: Any,
    bank: Any,
    density: Any,
    speed_of_sound: Any,
    vehicle: Vehicle,
    planet: Planet,
    *,
    lift_on: bool = True,
    gravity_on: bool = True,
) -> list[Any]:
    """Time derivatives of the 7-element entry state (SI units).

    Parameters
    ----------
    state : sequence
        ``[h, lon, lat, v, gamma, psi, xi]`` (m, rad, rad, m/s, rad, rad, -).
    alpha, bank : float, array or symbol
        Angle of attack and bank angle (rad).
    density : float, array or symbol
        Air density at ``h`` (kg/m^3).
    speed_of_sound : float, array or symbol
        Speed of sound at ``h`` (m/s), used for the Mach number of the aerodynamic fits.
    vehicle : Vehicle
        Mass, reference area and length, ``C_L`` and ``C_D``.
    planet : Planet
        Radius and gravitational parameter.
    lift_on, gravity_on : bool
        Switch lift or gravity off (for the ballistic special cases of the theory).

    Returns
    -------
    list
        ``[h', lon', lat', v', gamma', psi', xi']`` (SI units per second).
    """
    h, _lon, lat, v, gam, psi, _xi = (state[i] for i in range(7))
    r = planet.radius + h
    g = planet.mu / r**2 if gravity_on else 0.0 * r
    mach = v / speed_of_sound
    qS = 0.5 * density * v**2 * vehicle.reference_area
    lift_acc = qS * vehicle.C_L(alpha, mach) / vehicle.mass if lift_on else 0.0 * qS
    drag_acc = qS * vehicle.C_D(alpha, mach) / vehicle.mass
    cg, sg = np.cos(gam), np.sin(gam)
    return [
        v * sg,
        v * cg * np.sin(psi) / (r * np.cos(lat)),
        v * cg * np.cos(psi) / r,
        -drag_acc - g * sg,
        lift_acc * np.cos(bank) / v + cg * (v / r - g / v),
        lift_acc * np.sin(bank) / (v * cg) + v * cg * np.sin(psi) * np.tan(lat) / r,
        v / vehicle.reference_length,
    ]


def entry_rhs(
    t: float,
    y: NDArray[np.float64],
    controls: Any,
    vehicle: Vehicle,
    atmosphere: Atmosphere,
    planet: Planet,
    lift_on: bool = True,
    gravity_on: bool = True,
) -> NDArray[np.float64]:
    """Right-hand side for :func:`scipy.integrate.solve_ivp`.

    ``controls(t, y) -> (alpha, bank)`` (rad) is the guidance law. The altitude is clipped to
    the atmosphere's range only through the atmosphere's own check, which raises
    :class:`ValueError` outside it.
    """
    alpha, bank = controls(t, y)
    h = y[0]
    rho = atmosphere.density(h)
    a = atmosphere.speed_of_sound(h)
    return np.array(
        point_mass_rates(y, alpha, bank, rho, a, vehicle, planet,
                         lift_on=lift_on, gravity_on=gravity_on),
        dtype=float,
    )


def specific_energy(h: Any, v: Any, planet: Planet) -> Any:
    """Specific mechanical energy ``v^2/2 - mu/r`` (J/kg); drag is its only sink."""
    return 0.5 * v**2 - planet.mu / (planet.radius + h)
