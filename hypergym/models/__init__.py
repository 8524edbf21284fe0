"""Linear time-varying models built from nominal profiles."""

from hypergym.models.pitch import PitchModel, reentry_pitch
from hypergym.models.planar import PlanarTrim, planar_pitch_rates, planar_trim

__all__ = ["PitchModel", "PlanarTrim", "planar_pitch_rates", "planar_trim", "reentry_pitch"]
