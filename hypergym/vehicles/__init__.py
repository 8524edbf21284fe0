"""Vehicle data: frozen dataclasses of mass, geometry, inertia and aerodynamic coefficients."""

from hypergym.vehicles.aero import AeroCoefficient, PolynomialInAlphaDeg, UncertainParameter
from hypergym.vehicles.generic import (
    AeroModel,
    ControlLimits,
    DerivativeTable,
    GenericVehicle,
    TabulatedAero,
    derivative_table,
    generic_hypersonic_vehicle,
    stability_derivatives,
)
from hypergym.vehicles.geometry import PanelSurface
from hypergym.vehicles.newtonian import lees_cp_max
from hypergym.vehicles.panel import ControlSurface, PanelModel
from hypergym.vehicles.registry import DEFAULT_VEHICLE, VEHICLE_NAMES, six_dof_vehicle
from hypergym.vehicles.shuttle import (
    SHUTTLE_ALPHA_SCHEDULE,
    BettsHeating,
    shuttle_alpha_schedule,
    shuttle_orbiter,
)
from hypergym.vehicles.six_dof import SixDoFVehicle
from hypergym.vehicles.vehicle import HeatingModel, Vehicle, replace_fields
from hypergym.vehicles.winged_cone import WingedConeAero, WingedConeVehicle, winged_cone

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
__all__ += [
    "AeroModel",
    "ControlLimits",
    "ControlSurface",
    "DerivativeTable",
    "GenericVehicle",
    "PanelModel",
    "PanelSurface",
    "TabulatedAero",
    "derivative_table",
    "generic_hypersonic_vehicle",
    "lees_cp_max",
    "stability_derivatives",
]
__all__ += [
    "DEFAULT_VEHICLE",
    "VEHICLE_NAMES",
    "SixDoFVehicle",
    "WingedConeAero",
    "WingedConeVehicle",
    "six_dof_vehicle",
    "winged_cone",
]
