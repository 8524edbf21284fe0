"""Nominal trajectories: re-entry profiles, simulated and optimised."""

from hypergym.trajectories.collocation import EntryEndpoints
from hypergym.trajectories.dynamics import (
    STATE_NAMES,
    Planet,
    betts_earth,
    entry_rhs,
    point_mass_rates,
    specific_energy,
)
from hypergym.trajectories.entry import (
    GENERIC_ALPHA_SCHEDULE,
    QEGGuidance,
    generic_alpha_schedule,
    generic_entry,
    shallow_glide_entry,
    shuttle_entry,
    steep_ballistic_entry,
)
from hypergym.trajectories.minor_circle import (
    MINOR_CIRCLE_ALTITUDE,
    MinorCircleProfile,
    cached_profile,
    minor_circle_profile,
)
from hypergym.trajectories.optimal import (
    BETTS_HEAT_LIMITED,
    BETTS_UNCONSTRAINED,
    betts_max_crossrange,
    min_heat_load_entry,
)
from hypergym.trajectories.profile import EntryProfile
from hypergym.trajectories.simulate import EndConditions, Guidance, simulate_entry

__all__ = [
    "BETTS_HEAT_LIMITED",
    "BETTS_UNCONSTRAINED",
    "GENERIC_ALPHA_SCHEDULE",
    "STATE_NAMES",
    "EndConditions",
    "EntryEndpoints",
    "EntryProfile",
    "Guidance",
    "Planet",
    "QEGGuidance",
    "betts_earth",
    "betts_max_crossrange",
    "entry_rhs",
    "generic_alpha_schedule",
    "generic_entry",
    "min_heat_load_entry",
    "point_mass_rates",
    "shallow_glide_entry",
    "shuttle_entry",
    "simulate_entry",
    "specific_energy",
    "steep_ballistic_entry",
]
__all__ += ["MINOR_CIRCLE_ALTITUDE", "MinorCircleProfile", "cached_profile", "minor_circle_profile"]
