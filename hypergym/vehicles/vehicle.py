"""The vehicle data every model reads: mass, geometry, inertia and aerodynamics.

All fields are SI (kg, m, kg m^2, rad). Conversions from the sources' feet, slugs and degrees
happen in the factory functions (for example :func:`hypergym.vehicles.shuttle_orbiter`), never
here.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from hypergym.vehicles.aero import AeroCoefficient, UncertainParameter

__all__ = ["HeatingModel", "Vehicle", "replace_fields"]


class HeatingModel(Protocol):
    """Stagnation-point (or reference-point) convective heat rate model."""

    def heat_rate(self, density: Any, speed: Any, alpha: Any) -> Any:
        """Heat rate (W/m^2) at density (kg/m^3), speed (m/s) and alpha (rad)."""
        ...


@dataclass(frozen=True)
class Vehicle:
    """Mass, geometry, inertia and aerodynamic data of a vehicle (SI units).

    Parameters
    ----------
    name : str
        Human-readable name.
    mass : float
        Mass (kg), positive.
    reference_area : float
        Aerodynamic reference area ``S`` (m^2), positive.
    reference_length : float
        Longitudinal reference length ``L`` (m), the one in ``C_m`` and in ``L dxi/dt = V``.
    span : float
        Lateral reference length ``b`` (m).
    Ixx, Iyy, Izz : float
        Principal body-axis moments of inertia (kg m^2); they must satisfy the triangle
        inequalities of a rigid body (each at most the sum of the other two).
    Ixz : float
        Product of inertia (kg m^2).
    lift, drag : AeroCoefficient
        ``C_L(alpha, Mach)`` and ``C_D(alpha, Mach)``.
    C_m_alpha : UncertainParameter
        Static pitch stability (1/rad) about the trim point.
    C_m_q : UncertainParameter
        Pitch damping (1/rad) per unit of the nondimensional rate ``q L / V``.
    C_m_alpha_dot : UncertainParameter
        Pitch damping (1/rad) per unit of ``alpha_dot L / V``.
    C_m_delta_e : UncertainParameter
        Elevon pitch effectiveness (1/rad).
    delta_e_max : float
        Elevon deflection limit (rad), positive.
    heating : HeatingModel or None
        Heat-rate model, if the vehicle has one.
    """

    name: str
    mass: float
    reference_area: float
    reference_length: float
    span: float
    Ixx: float
    Iyy: float
    Izz: float
    Ixz: float
    lift: AeroCoefficient
    drag: AeroCoefficient
    C_m_alpha: UncertainParameter
    C_m_q: UncertainParameter
    C_m_alpha_dot: UncertainParameter
    C_m_delta_e: UncertainParameter
    delta_e_max: float
    heating: HeatingModel | None = None

    def __post_init__(self) -> None:
        for name in ("mass", "reference_area", "reference_length", "span", "Ixx", "Iyy", "Izz",
                     "delta_e_max"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
                raise ValueError(f"vehicle field {name}={v!r} must be a positive finite number")
        if not np.isfinite(self.Ixz):
            raise ValueError(f"vehicle field Ixz={self.Ixz!r} must be finite")
        inertia = (self.Ixx, self.Iyy, self.Izz)
        names = ("Ixx", "Iyy", "Izz")
        for i in range(3):
            others = sum(inertia) - inertia[i]
            if inertia[i] > others * (1 + 1e-12):
                raise ValueError(
                    f"inertia {names[i]}={inertia[i]:.6g} kg m^2 exceeds the sum of the other two "
                    f"({others:.6g}): it breaks the rigid-body triangle inequality"
                )
        if self.Ixz**2 >= self.Ixx * self.Izz:
            raise ValueError(
                f"product of inertia Ixz={self.Ixz:.6g} makes the inertia tensor indefinite"
            )
        for name in ("C_m_alpha", "C_m_q", "C_m_alpha_dot", "C_m_delta_e"):
            if not isinstance(getattr(self, name), UncertainParameter):
                raise ValueError(f"vehicle field {name} must be an UncertainParameter")

    @property
    def weight(self) -> float:
        """Weight at standard gravity (N)."""
        return self.mass * 9.80665

    @property
    def sigma(self) -> float:
        """Inertia ratio ``m L^2 / I_y`` (-), the papers' sigma."""
        return self.mass * self.reference_length**2 / self.Iyy

    @property
    def nu(self) -> float:
        """Gravity-gradient inertia ratio ``(I_x - I_z) / I_y`` (-), the papers' nu."""
        return (self.Ixx - self.Izz) / self.Iyy

    def C_L(self, alpha: Any, mach: Any = None) -> Any:
        """Lift coefficient at ``alpha`` (rad) and Mach."""
        return self.lift.value(alpha, mach)

    def C_D(self, alpha: Any, mach: Any = None) -> Any:
        """Drag coefficient at ``alpha`` (rad) and Mach."""
        return self.drag.value(alpha, mach)

    def C_L_alpha(self, alpha: Any, mach: Any = None) -> Any:
        """Lift-curve slope (1/rad) at ``alpha`` (rad) and Mach."""
        return self.lift.d_alpha(alpha, mach)

    def C_D_alpha(self, alpha: Any, mach: Any = None) -> Any:
        """Drag slope (1/rad) at ``alpha`` (rad) and Mach."""
        return self.drag.d_alpha(alpha, mach)


def replace_fields(vehicle: Vehicle, **changes: Any) -> Vehicle:
    """Return a copy of ``vehicle`` with some fields changed.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle to copy.
    **changes
        Field names and new values. A float given for an uncertain parameter (``C_m_*``)
        replaces its value and keeps its range and source.

    Raises
    ------
    ValueError
        For an unknown field name, or a value the vehicle rejects.
    """
    known = {f.name for f in dataclasses.fields(vehicle)}
    unknown = sorted(set(changes) - known)
    if unknown:
        raise ValueError(
            f"unknown vehicle field(s) {unknown}; known fields: {sorted(known)}"
        )
    fixed: dict[str, Any] = {}
    for k, v in changes.items():
        cur = getattr(vehicle, k)
        if isinstance(cur, UncertainParameter) and isinstance(v, (int, float)):
            v = cur.with_value(float(v))
        fixed[k] = v
    return dataclasses.replace(vehicle, **fixed)
