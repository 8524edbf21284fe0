"""Linear time-varying models built from nominal profiles, behind one plant protocol.

:class:`LTVPlant` (:mod:`hypergym.models.plant`) is what the environments ask for: ``A, B, E``
on an episode grid, names and units, scheduling variables and exact parameter scalings.
:class:`PitchPlant` and :class:`MinorCirclePlant` implement it; :mod:`hypergym.models.discretize`
turns their matrices into the exact zero-order hold.
"""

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
from hypergym.models.discretize import EpisodeGrid, LazyTransitions, zoh
from hypergym.models.local_linearisation import local_jacobian
from hypergym.models.minor_circle import LinearisationCheck, linearisation_check
from hypergym.models.minor_circle_model import MinorCircleLTV, minor_circle_ltv
from hypergym.models.minor_circle_plant import MinorCirclePlant, minor_circle_plant
from hypergym.models.pitch import PitchModel, reentry_pitch
from hypergym.models.pitch_plant import PitchPlant, pitch_plant
from hypergym.models.planar import PlanarTrim, planar_pitch_rates, planar_trim
from hypergym.models.plant import LTVPlant, Signal

__all__ = ["PitchModel", "PlanarTrim", "planar_pitch_rates", "planar_trim", "reentry_pitch"]
__all__ += ["EpisodeGrid", "LTVPlant", "LazyTransitions", "MinorCirclePlant", "PitchPlant",
            "Signal", "minor_circle_plant", "pitch_plant", "zoh"]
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
