"""Integrate the entry equations with :func:`scipy.integrate.solve_ivp` under a guidance law."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from hypergym.atmosphere import Atmosphere
from hypergym.flight.planet import Planet
from hypergym.trajectories.dynamics import entry_rhs
from hypergym.trajectories.profile import EntryProfile
from hypergym.vehicles import Vehicle

__all__ = ["EndConditions", "Guidance", "simulate_entry"]

Guidance = Callable[[float, NDArray[np.float64]], tuple[float, float]]
"""``guidance(t, state) -> (alpha, bank)`` in radians."""


@dataclass(frozen=True)
class EndConditions:
    """When an entry simulation stops.

    Parameters
    ----------
    mach : float or None
        Stop when the Mach number falls to this value (the nominal end).
    altitude : float or None
        Stop when the altitude falls to this value (m) (the nominal end).
    velocity : float or None
        Stop when the speed falls to this value (m/s) (the nominal end).
    floor : float
        Abort when the altitude falls to this value (m) before a nominal end.
    t_max : float
        Abort after this time (s).
    """

    mach: float | None = None
    altitude: float | None = None
    velocity: float | None = None
    floor: float = 0.0
    t_max: float = 20_000.0

    def __post_init__(self) -> None:
        if self.mach is None and self.altitude is None and self.velocity is None:
            raise ValueError("give at least one of mach, altitude, velocity as the end condition")
        for name in ("mach", "altitude", "velocity"):
            v = getattr(self, name)
            if v is not None and not (np.isfinite(v) and v > 0):
                raise ValueError(f"end condition {name}={v!r} must be positive and finite")
        if not self.t_max > 0:
            raise ValueError(f"t_max={self.t_max!r} s must be positive")


def _event(fun: Callable[[float, NDArray[np.float64]], float], terminal: bool) -> Any:
    fun.terminal = terminal  # type: ignore[attr-defined]
    fun.direction = -1  # type: ignore[attr-defined]
    return fun


def simulate_entry(
    y0: NDArray[np.float64],
    guidance: Guidance,
    end: EndConditions,
    vehicle: Vehicle,
    atmosphere: Atmosphere,
    planet: Planet,
    *,
    name: str = "simulated entry",
    rtol: float = 1e-10,
    atol: float | NDArray[np.float64] | None = None,
    n_samples: int = 4001,
    lift_on: bool = True,
    gravity_on: bool = True,
    method: str = "DOP853",
) -> EntryProfile:
    """Fly the point-mass entry equations from ``y0`` until a nominal end condition.

    Parameters
    ----------
    y0 : ndarray
        Initial ``[h, lon, lat, v, gamma, psi, xi]`` (SI units, rad).
    guidance : Guidance
        ``(t, state) -> (alpha, bank)`` (rad).
    end : EndConditions
        Nominal end and abort conditions.
    vehicle, atmosphere, planet
        Models.
    rtol, atol : float
        Tolerances of :func:`scipy.integrate.solve_ivp`; ``atol`` defaults to ``rtol`` times
        a per-state scale (1 km, 1 rad, 1 rad, 1 km/s, 1 rad, 1 rad, 1e4).
    n_samples : int
        Number of samples, uniform in time, of the returned profile.
    lift_on, gravity_on : bool
        Switches for the ballistic special cases.
    method : str
        :func:`~scipy.integrate.solve_ivp` method.

    Returns
    -------
    EntryProfile

    Raises
    ------
    ValueError
        If an end condition is already met at the start, or cannot be reached (the vehicle
        hits the floor, leaves the atmosphere or runs out of time first).
    """
    y0 = np.asarray(y0, dtype=float)
    if y0.shape != (7,) or not np.all(np.isfinite(y0)):
        raise ValueError(f"initial state must be 7 finite numbers, got {y0!r}")
    a0 = float(atmosphere.speed_of_sound(y0[0]))
    if end.mach is not None and y0[3] / a0 <= end.mach:
        raise ValueError(f"end Mach {end.mach} cannot be reached: the start is at Mach "
                         f"{y0[3] / a0:.3g}")
    if end.altitude is not None and y0[0] <= end.altitude:
        raise ValueError(f"end altitude {end.altitude} m cannot be reached: the start is at "
                         f"{y0[0]:.6g} m")
    if end.velocity is not None and y0[3] <= end.velocity:
        raise ValueError(f"end velocity {end.velocity} m/s cannot be reached: the start is at "
                         f"{y0[3]:.6g} m/s")
    if atol is None:
        atol = rtol * np.array([1e3, 1.0, 1.0, 1e3, 1.0, 1.0, 1e4])

    nominal: list[Any] = []
    if end.mach is not None:
        m_end = end.mach
        nominal.append(_event(
            lambda t, y: y[3] / float(atmosphere.speed_of_sound(max(y[0], atmosphere.h_min)))
            - m_end, True))
    if end.altitude is not None:
        h_end = end.altitude
        nominal.append(_event(lambda t, y: y[0] - h_end, True))
    if end.velocity is not None:
        v_end = end.velocity
        nominal.append(_event(lambda t, y: y[3] - v_end, True))
    floor = end.floor
    top = atmosphere.h_max
    aborts = [
        _event(lambda t, y: y[0] - floor, True),
        _event(lambda t, y: top - 1.0 - y[0], True),
    ]

    def rhs(t: float, y: NDArray[np.float64]) -> NDArray[np.float64]:
        return entry_rhs(t, y, guidance, vehicle, atmosphere, planet, lift_on, gravity_on)

    sol = solve_ivp(rhs, (0.0, end.t_max), y0, method=method, rtol=rtol, atol=atol,
                    events=nominal + aborts, dense_output=True)
    if sol.status == -1:
        raise RuntimeError(f"entry integration failed: {sol.message}")
    hit_nominal = any(len(sol.t_events[i]) for i in range(len(nominal)))
    if not hit_nominal:
        why = ("hit the altitude floor" if len(sol.t_events[len(nominal)]) else
               "left the top of the atmosphere" if len(sol.t_events[len(nominal) + 1]) else
               f"ran out of time (t_max={end.t_max} s)")
        raise ValueError(
            f"end condition {end} cannot be reached: the vehicle {why} at t={sol.t[-1]:.1f} s, "
            f"h={sol.y[0, -1]:.0f} m, v={sol.y[3, -1]:.0f} m/s"
        )
    t = np.linspace(0.0, sol.t[-1], n_samples)
    Y = sol.sol(t)
    Y[:, -1] = sol.y[:, -1]
    controls = np.array([guidance(ti, Y[:, i]) for i, ti in enumerate(t)])
    return EntryProfile(
        t=t, xi=Y[6], altitude=Y[0], longitude=Y[1], latitude=Y[2], velocity=Y[3],
        flight_path_angle=Y[4], heading=Y[5], alpha=controls[:, 0], bank=controls[:, 1],
        vehicle=vehicle, atmosphere=atmosphere, planet=planet, name=name,
        meta={"nfev": int(sol.nfev), "rtol": rtol, "method": method,
              "end_state": sol.y[:, -1].copy()},
    )
