"""Nominal trajectories: re-entry profiles, simulated and optimised."""

from hypergym.trajectories.dynamics import (
    STATE_NAMES,
    Planet,
    betts_earth,
    entry_rhs,
    point_mass_rates,
    specific_energy,
)
from hypergym.trajectories.entry import (
    QEGGuidance,
    shallow_glide_entry,
    shuttle_entry,
    steep_ballistic_entry,
)
from hypergym.trajectories.profile import EntryProfile
from hypergym.trajectories.simulate import EndConditions, Guidance, simulate_entry

__all__ = [
    "STATE_NAMES",
    "EndConditions",
    "EntryProfile",
    "Guidance",
    "Planet",
    "QEGGuidance",
    "betts_earth",
    "entry_rhs",
    "point_mass_rates",
    "shallow_glide_entry",
    "shuttle_entry",
    "simulate_entry",
    "specific_energy",
    "steep_ballistic_entry",
]
