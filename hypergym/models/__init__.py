"""Linear time-varying models built from nominal profiles."""

from hypergym.flight import (  # re-exported: they lived here before hypergym.flight
    DEFAULT_ALTITUDE,
    LOCAL_STATE_NAMES,
    MinorCircleTrim,
    RigidBodyParams,
    from_local,
    local_dynamics,
    rigid_body_rates,
    to_local,
    trim_minor_circle,
)
from hypergym.models.minor_circle import (
    LinearisationCheck,
    MinorCircleLTV,
    linearisation_check,
    local_jacobian,
    minor_circle_ltv,
)
from hypergym.models.pitch import PitchModel, reentry_pitch
from hypergym.models.planar import PlanarTrim, planar_pitch_rates, planar_trim

__all__ = ["PitchModel", "PlanarTrim", "planar_pitch_rates", "planar_trim", "reentry_pitch"]
__all__ += [
    "DEFAULT_ALTITUDE",
    "LOCAL_STATE_NAMES",
    "LinearisationCheck",
    "MinorCircleLTV",
    "MinorCircleTrim",
    "RigidBodyParams",
    "from_local",
    "linearisation_check",
    "local_dynamics",
    "local_jacobian",
    "minor_circle_ltv",
    "rigid_body_rates",
    "to_local",
    "trim_minor_circle",
]
