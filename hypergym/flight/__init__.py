"""Flight mechanics below the nominal trajectories: planet, 6-DoF rigid body and trim.

This package sits directly above :mod:`hypergym.atmosphere` and :mod:`hypergym.vehicles` and
below :mod:`hypergym.trajectories`, :mod:`hypergym.models` and :mod:`hypergym.envs`, which build
on it. It imports only :mod:`hypergym.atmosphere`, :mod:`hypergym.vehicles`,
:mod:`hypergym.units` and itself (``tests/test_layering.py`` checks this).

Modules
-------
planet
    :class:`Planet` (spherical, non-rotating) and :func:`betts_earth`.
rigid_body
    The quaternion 6-DoF equations (:func:`rigid_body_rates`) and the local flight-mechanics
    coordinates (:func:`to_local`, :func:`from_local`, :func:`local_dynamics`).
trim_conditions
    The state flying a minor circle and the residuals of its (dynamic) trim conditions
    (:func:`~hypergym.flight.trim_conditions.trim_residuals`).
trim
    Trim of the 6-DoF vehicle on a minor circle (:func:`trim_minor_circle`).
rk4
    The one fixed-step RK4 step (:func:`~hypergym.flight.rk4.rk4_step`).
"""

from hypergym.flight.planet import Planet, betts_earth
from hypergym.flight.rigid_body import (
    LOCAL_STATE_NAMES,
    RigidBodyParams,
    from_local,
    local_dynamics,
    rigid_body_rates,
    to_local,
)
from hypergym.flight.trim import DEFAULT_ALTITUDE, MinorCircleTrim, trim_minor_circle

__all__ = [
    "DEFAULT_ALTITUDE",
    "LOCAL_STATE_NAMES",
    "MinorCircleTrim",
    "Planet",
    "RigidBodyParams",
    "betts_earth",
    "from_local",
    "local_dynamics",
    "rigid_body_rates",
    "to_local",
    "trim_minor_circle",
]
