"""Vehicle data: frozen dataclasses of mass, geometry, inertia and aerodynamic coefficients."""

from hypergym.vehicles.aero import AeroCoefficient, PolynomialInAlphaDeg, UncertainParameter
from hypergym.vehicles.shuttle import (
    SHUTTLE_ALPHA_SCHEDULE,
    BettsHeating,
    shuttle_alpha_schedule,
    shuttle_orbiter,
)
from hypergym.vehicles.vehicle import HeatingModel, Vehicle, replace_fields

__all__ = [
    "SHUTTLE_ALPHA_SCHEDULE",
    "AeroCoefficient",
    "BettsHeating",
    "HeatingModel",
    "PolynomialInAlphaDeg",
    "UncertainParameter",
    "Vehicle",
    "replace_fields",
    "shuttle_alpha_schedule",
    "shuttle_orbiter",
]
