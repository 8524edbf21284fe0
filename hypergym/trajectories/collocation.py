r"""Hermite-Simpson direct collocation of the entry equations, solved by IPOPT through CasADi.

The point-mass equations of :func:`~hypergym.trajectories.dynamics.point_mass_rates` are
transcribed on a mesh ``0 = tau_0 < ... < tau_N = 1`` of normalised time ``tau = t / t_f``
(the final time ``t_f`` is a decision variable) by the separated Hermite-Simpson scheme: the
states and controls are unknowns at the mesh points and at the interval midpoints, and on
each interval ``[tau_k, tau_{k+1}]`` of length ``h_k``

.. math::

    x_{k+1} - x_k - \frac{h_k}{6}\left(f_k + 4 f_{k+1/2} + f_{k+1}\right) = 0, \qquad
    x_{k+1/2} - \frac{x_k + x_{k+1}}{2} - \frac{h_k}{8}\left(f_k - f_{k+1}\right) = 0,

with ``f = t_f dx/dt``. The state is the cubic Hermite polynomial through the mesh points
(fourth-order accurate); the controls are quadratic on each interval. The unknowns are
scaled (altitude in 1e5 ft, speed in 1e4 ft/s, angles in rad, ``t_f`` in 1e3 s, ``xi`` in
1e6) so that the NLP is well conditioned, and IPOPT solves it with the exact Hessian that
CasADi derives from the same dynamics code the simulator uses.

A problem is its objective, its end conditions and control bounds (:class:`EntryEndpoints`,
SI units and rad) and its path limits (heat rate in Btu/ft^2/s, load factor in g0); given a
sequence of meshes it is solved on each in turn, each warm-started from the solution on the
previous one. The problems themselves are stated in :mod:`hypergym.trajectories.optimal`.
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicHermiteSpline

from hypergym import units
from hypergym.atmosphere import ExponentialAtmosphere
from hypergym.flight.planet import Planet
from hypergym.trajectories.dynamics import point_mass_rates
from hypergym.trajectories.profile import EntryProfile
from hypergym.vehicles import Vehicle

__all__ = ["EntryEndpoints"]

FloatArray = NDArray[np.float64]

_X_SCALE = np.array([1e5 * units.FT, 1.0, 1.0, 1e4 * units.FT, 1.0, 1.0, 1e6])
"""Units of the scaled states ``[h, lon, lat, v, gamma, psi, xi]`` (m, rad, rad, m/s, ...)."""
_T_SCALE = 1e3
"""Unit of the scaled final time (s)."""
_LOAD_SCALE = 1e5
"""Unit of the scaled heat-load objective (Btu/ft^2)."""
_STATES = ("altitude", "longitude", "latitude", "velocity", "flight_path_angle", "heading",
           "xi")


@dataclass(frozen=True)
class EntryEndpoints:
    """End conditions and control bounds of the entry problems (SI units, rad).

    The defaults are Betts' Shuttle benchmark: h 260,000 -> 80,000 ft, v 25,600 -> 2,500 ft/s,
    gamma -1 -> -5 deg, initial heading 90 deg (east), initial longitude and latitude 0;
    ``alpha`` in [-90, 90] deg, ``bank`` in [-89, 1] deg. The final longitude, latitude,
    heading and ``xi`` are free (``xi`` starts at 0).

    Parameters
    ----------
    altitude0, altitude_f : float
        Initial and final altitude (m).
    velocity0, velocity_f : float
        Initial and final speed (m/s).
    flight_path_angle0, flight_path_angle_f : float
        Initial and final flight-path angle (rad).
    heading0 : float
        Initial heading from north towards east (rad).
    alpha_bounds, bank_bounds : tuple of float
        ``(lower, upper)`` bounds of the angle of attack and bank angle (rad).
    t_f_bounds : tuple of float
        Bounds of the free final time (s).
    """

    altitude0: float = 260_000.0 * units.FT
    velocity0: float = 25_600.0 * units.FT
    flight_path_angle0: float = float(np.deg2rad(-1.0))
    heading0: float = float(np.deg2rad(90.0))
    altitude_f: float = 80_000.0 * units.FT
    velocity_f: float = 2_500.0 * units.FT
    flight_path_angle_f: float = float(np.deg2rad(-5.0))
    alpha_bounds: tuple[float, float] = (float(np.deg2rad(-90.0)), float(np.deg2rad(90.0)))
    bank_bounds: tuple[float, float] = (float(np.deg2rad(-89.0)), float(np.deg2rad(1.0)))
    t_f_bounds: tuple[float, float] = (100.0, 10_000.0)

    def __post_init__(self) -> None:
        values = (self.altitude0, self.velocity0, self.flight_path_angle0, self.heading0,
                  self.altitude_f, self.velocity_f, self.flight_path_angle_f,
                  *self.alpha_bounds, *self.bank_bounds, *self.t_f_bounds)
        if not all(np.isfinite(v) for v in values):
            raise ValueError(f"end conditions must be finite: {self!r}")
        if not (self.altitude0 > 0 and self.altitude_f > 0 and self.velocity_f > 0):
            raise ValueError("altitudes and speeds must be positive")
        for name in ("alpha_bounds", "bank_bounds", "t_f_bounds"):
            lo, hi = getattr(self, name)
            if not lo < hi:
                raise ValueError(f"{name} {(lo, hi)!r} is empty")
        if self.t_f_bounds[0] <= 0:
            raise ValueError(f"t_f_bounds {self.t_f_bounds!r} s must be positive")


@contextmanager
def _casadi_numpy_mode() -> Iterator[None]:
    """Let numpy ufuncs (``np.sin`` ...) act on CasADi symbols quietly, then restore."""
    try:
        previous = ca.GlobalOptions.getNumpyMode()
        ca.GlobalOptions.setNumpyMode(1)
    except AttributeError:  # casadi < 3.8: numpy ufuncs dispatch to casadi silently
        previous = None
    try:
        yield
    finally:
        if previous is not None:
            ca.GlobalOptions.setNumpyMode(previous)


@dataclass(frozen=True)
class _Problem:
    """Everything one optimisation needs except the mesh (SI units; limits as documented)."""

    objective: str  # "crossrange" (maximise final latitude) or "heat_load" (minimise)
    vehicle: Vehicle
    atmosphere: ExponentialAtmosphere
    planet: Planet
    ends: EntryEndpoints
    heating_limit: float | None  # Btu/ft^2/s
    load_factor_limit: float | None  # g0
    max_iter: int
    tol: float
    samples_per_interval: int
    name: str

    def functions(self) -> tuple[ca.Function, ca.Function, ca.Function]:
        """Scaled rates ``(x, u, T) -> t_f dx/dt / scale``, heat rate (Btu/ft^2/s), load (g0)."""
        x = ca.SX.sym("x", 7)
        u = ca.SX.sym("u", 2)
        tf = ca.SX.sym("T")
        xs = x * ca.DM(_X_SCALE)
        rho = self.atmosphere.rho0 * ca.exp(-xs[0] / self.atmosphere.scale_height)
        # Betts' fits ignore Mach; the isothermal speed of sound is a constant anyway.
        a_snd = float(self.atmosphere.speed_of_sound(0.0))
        veh = self.vehicle
        with _casadi_numpy_mode():
            rates = point_mass_rates(xs, u[0], u[1], rho, a_snd, veh, self.planet)
            q = (veh.heating.heat_rate(rho, xs[3], u[0]) / units.BTU_PER_FT2_S
                 if veh.heating is not None else 0.0 * rho)
            mach = xs[3] / a_snd
            n_load = (0.5 * rho * xs[3] ** 2 * veh.reference_area / (veh.mass * units.G0)
                      * np.sqrt(veh.C_L(u[0], mach) ** 2 + veh.C_D(u[0], mach) ** 2))
        f = tf * _T_SCALE * ca.vertcat(*rates) / ca.DM(_X_SCALE)
        return (ca.Function("rates", [x, u, tf], [f]), ca.Function("heat", [x, u], [q]),
                ca.Function("load_factor", [x, u], [n_load]))


def _linear_guess(ends: EntryEndpoints, tau: FloatArray) -> tuple[FloatArray, FloatArray, float]:
    """States (SI, 7 x M), controls (2 x M) and t_f (s) interpolated between the ends."""
    x0 = np.array([ends.altitude0, 0.0, 0.0, ends.velocity0, ends.flight_path_angle0,
                   ends.heading0, 0.0])
    # The free final values are guessed from the order of magnitude of Betts' solution.
    xf = np.array([ends.altitude_f, np.deg2rad(70.0), np.deg2rad(30.0), ends.velocity_f,
                   ends.flight_path_angle_f, 0.0, 6e5])
    X = x0[:, None] + (xf - x0)[:, None] * tau[None, :]
    U = np.tile(np.deg2rad([[17.0], [-75.0]]), (1, tau.size))
    return X, U, 2000.0


def _profile_guess(profile: EntryProfile,
                   tau: FloatArray) -> tuple[FloatArray, FloatArray, float]:
    """States, controls and t_f (SI) sampled from a previous profile at ``tau t_f``."""
    t = profile.t[0] + tau * profile.duration
    X = np.array([profile.interpolate(name, t=t) for name in _STATES])
    X[6] -= X[6, 0]
    U = np.array([profile.interpolate(name, t=t) for name in ("alpha", "bank")])
    return X, U, profile.duration


def _quadratic_on_intervals(t_pts: FloatArray, u_pts: FloatArray, t: FloatArray) -> FloatArray:
    """Evaluate piecewise-quadratic controls (through node, midpoint, node) at ``t`` (s)."""
    t_nodes = t_pts[::2]
    k = np.clip(np.searchsorted(t_nodes, t, side="right") - 1, 0, t_nodes.size - 2)
    s = (t - t_nodes[k]) / (t_nodes[k + 1] - t_nodes[k])
    l0, l1, l2 = 2.0 * (s - 0.5) * (s - 1.0), -4.0 * s * (s - 1.0), 2.0 * s * (s - 0.5)
    return np.asarray(u_pts[:, 2 * k] * l0 + u_pts[:, 2 * k + 1] * l1
                      + u_pts[:, 2 * k + 2] * l2)


def _path_constraint(values: Any, limit: float | None, g: list[Any], lbg: list[FloatArray],
                     ubg: list[FloatArray]) -> None:
    """Append ``values <= limit`` (scaled to ``values / limit <= 1``) if a limit is set."""
    if limit is not None:
        g.append(ca.vec(values) / limit)
        lbg.append(np.full(values.numel(), -np.inf))
        ubg.append(np.ones(values.numel()))


def _bounds(ends: EntryEndpoints, n_pts: int) -> tuple[FloatArray, ...]:
    """Scaled state bounds (7 x M), control bounds (2 x M) and t_f bounds."""
    x0 = np.array([ends.altitude0, 0.0, 0.0, ends.velocity0, ends.flight_path_angle0,
                   ends.heading0, 0.0])
    # Keep the states where the equations are regular (cos lat, cos gamma, v away from 0).
    lo = np.array([0.0, -np.inf, -np.deg2rad(89.0), 100.0, -np.deg2rad(89.0), -2 * np.pi, 0.0])
    hi = np.array([1.2 * ends.altitude0, np.inf, np.deg2rad(89.0), 1.2 * ends.velocity0,
                   np.deg2rad(89.0), 2 * np.pi, np.inf])
    lbx = np.tile((lo / _X_SCALE)[:, None], (1, n_pts))
    ubx = np.tile((hi / _X_SCALE)[:, None], (1, n_pts))
    lbx[:, 0] = ubx[:, 0] = x0 / _X_SCALE
    for i, value in ((0, ends.altitude_f), (3, ends.velocity_f), (4, ends.flight_path_angle_f)):
        lbx[i, -1] = ubx[i, -1] = value / _X_SCALE[i]
    lbu = np.tile(np.array([ends.alpha_bounds[0], ends.bank_bounds[0]])[:, None], (1, n_pts))
    ubu = np.tile(np.array([ends.alpha_bounds[1], ends.bank_bounds[1]])[:, None], (1, n_pts))
    lbt, ubt = (np.array([b / _T_SCALE]) for b in ends.t_f_bounds)
    return lbx, ubx, lbu, ubu, lbt, ubt


def _solve_once(problem: _Problem, n_nodes: int, guess: EntryProfile | None) -> EntryProfile:
    """One Hermite-Simpson NLP on a uniform mesh of ``n_nodes`` points, solved by IPOPT."""
    setup_start = time.perf_counter()
    n_int = n_nodes - 1
    n_pts = 2 * n_int + 1  # mesh points and midpoints
    tau = np.linspace(0.0, 1.0, n_pts)
    functions = problem.functions()
    rates, heat, load_factor = functions
    X = ca.SX.sym("X", 7, n_pts)
    U = ca.SX.sym("U", 2, n_pts)
    T = ca.SX.sym("T")
    F = rates.map(n_pts)(X, U, ca.repmat(T, 1, n_pts))
    Q = heat.map(n_pts)(X, U)
    hk = ca.repmat(ca.DM(np.diff(tau[::2])).T, 7, 1)
    j, m, k = slice(0, n_pts - 2, 2), slice(1, n_pts - 1, 2), slice(2, n_pts, 2)
    simpson = X[:, k] - X[:, j] - hk / 6.0 * (F[:, j] + 4.0 * F[:, m] + F[:, k])
    hermite = X[:, m] - 0.5 * (X[:, j] + X[:, k]) - hk / 8.0 * (F[:, j] - F[:, k])
    g: list[Any] = [ca.vec(simpson), ca.vec(hermite)]
    lbg = [np.zeros(14 * n_int)]
    ubg = [np.zeros(14 * n_int)]
    _path_constraint(Q, problem.heating_limit, g, lbg, ubg)
    _path_constraint(load_factor.map(n_pts)(X, U), problem.load_factor_limit, g, lbg, ubg)
    # Simpson's rule, consistent with the collocation: heat load in Btu/ft^2.
    load = T * _T_SCALE * ca.sum2(hk[0, :] / 6.0 * (Q[0, j] + 4.0 * Q[0, m] + Q[0, k]))
    J = -X[2, -1] if problem.objective == "crossrange" else load / _LOAD_SCALE

    lbx, ubx, lbu, ubu, lbt, ubt = _bounds(problem.ends, n_pts)
    Xg, Ug, tfg = _linear_guess(problem.ends, tau) if guess is None else _profile_guess(guess,
                                                                                        tau)
    w = ca.vertcat(ca.vec(X), ca.vec(U), T)
    solver = ca.nlpsol("entry", "ipopt", {"x": w, "f": J, "g": ca.vertcat(*g)},
                       {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                        "ipopt.max_iter": problem.max_iter, "ipopt.tol": problem.tol})
    start = time.perf_counter()
    setup_time = start - setup_start
    sol = solver(
        x0=np.concatenate([np.clip(Xg / _X_SCALE[:, None], lbx, ubx).ravel("F"),
                           np.clip(Ug, lbu, ubu).ravel("F"),
                           np.clip([tfg / _T_SCALE], lbt, ubt)]),
        lbx=np.concatenate([lbx.ravel("F"), lbu.ravel("F"), lbt]),
        ubx=np.concatenate([ubx.ravel("F"), ubu.ravel("F"), ubt]),
        lbg=np.concatenate(lbg), ubg=np.concatenate(ubg),
    )
    elapsed = time.perf_counter() - start
    stats = solver.stats()
    status = str(stats["return_status"])
    if not stats["success"]:
        raise RuntimeError(
            f"IPOPT did not converge ({problem.name}, n_nodes={n_nodes}): return status "
            f"{status!r} after {stats['iter_count']} iterations"
        )
    return _profile_from_solution(problem, functions, n_nodes, np.asarray(sol["x"]).ravel(),
                                  float(ca.Function("load", [w], [load])(sol["x"])),
                                  {"ipopt_status": status, "iterations": int(stats["iter_count"]),
                                   "solve_time_s": elapsed, "setup_time_s": setup_time})


def _profile_from_solution(problem: _Problem, functions: tuple[ca.Function, ...], n_nodes: int,
                           wopt: FloatArray, heat_load_btu: float,
                           stats: dict[str, Any]) -> EntryProfile:
    """Sample the collocation polynomials (cubic states, quadratic controls) on a fine grid."""
    n_pts = 2 * n_nodes - 1
    rates, heat, load_factor = functions
    Xs = wopt[: 7 * n_pts].reshape((7, n_pts), order="F")
    Uo = wopt[7 * n_pts: 9 * n_pts].reshape((2, n_pts), order="F")
    t_f = float(wopt[-1]) * _T_SCALE
    X_si = Xs * _X_SCALE[:, None]
    dxdt = np.asarray(rates.map(n_pts)(Xs, Uo, np.full((1, n_pts), wopt[-1]))) \
        * _X_SCALE[:, None] / t_f
    t_pts = np.linspace(0.0, 1.0, n_pts) * t_f
    t_nodes = t_pts[::2]
    sub = np.linspace(0.0, 1.0, problem.samples_per_interval + 1)[:-1]
    t = np.append((t_nodes[:-1, None] + np.diff(t_nodes)[:, None] * sub[None, :]).ravel(), t_f)
    Xf = CubicHermiteSpline(t_nodes, X_si[:, ::2], dxdt[:, ::2], axis=1)(t)
    Xf[:, -1] = X_si[:, -1]
    ends = problem.ends
    # A quadratic through a bound-active corner overshoots; the controls flown stay in bounds.
    alpha = np.clip(_quadratic_on_intervals(t_pts, Uo[:1], t)[0], *ends.alpha_bounds)
    bank = np.clip(_quadratic_on_intervals(t_pts, Uo[1:], t)[0], *ends.bank_bounds)
    q_nodes = np.asarray(heat.map(n_pts)(Xs, Uo)).ravel()
    n_nodes_load = np.asarray(load_factor.map(n_pts)(Xs, Uo)).ravel()
    heating = problem.vehicle.heating
    q_fine = (np.asarray(heating.heat_rate(problem.atmosphere.density(Xf[0]), Xf[3], alpha))
              if heating is not None else np.zeros_like(t))
    meta: dict[str, Any] = {
        "t_f": t_f,
        "final_latitude_deg": float(np.rad2deg(X_si[2, -1])),
        "final_longitude_deg": float(np.rad2deg(X_si[1, -1])),
        **stats,
        "n_nodes": n_nodes,
        "peak_heat_rate": float(np.max(q_fine)),
        "peak_heat_rate_btu_ft2_s": float(np.max(q_fine) / units.BTU_PER_FT2_S),
        "peak_heat_rate_nodes_btu_ft2_s": float(np.max(q_nodes)),
        "peak_load_factor_nodes": float(np.max(n_nodes_load)),
        "heat_load": heat_load_btu * units.BTU_PER_FT2_S,
        "heat_load_btu_ft2": heat_load_btu,
        "heating_limit_btu_ft2_s": problem.heating_limit,
        "load_factor_limit": problem.load_factor_limit,
        "objective": problem.objective,
        "transcription": "Hermite-Simpson (separated), uniform mesh",
        "collocation": {"t": t_pts, "state": X_si, "control": Uo},
    }
    return EntryProfile(t=t, xi=Xf[6], altitude=Xf[0], longitude=Xf[1], latitude=Xf[2],
                        velocity=Xf[3], flight_path_angle=Xf[4], heading=Xf[5], alpha=alpha,
                        bank=bank, vehicle=problem.vehicle, atmosphere=problem.atmosphere,
                        planet=problem.planet, name=problem.name, meta=meta)


def _check_limit(name: str, value: float | None, unit: str) -> None:
    if value is not None and not (np.isfinite(value) and value > 0):
        raise ValueError(f"{name} {value!r} {unit} must be positive and finite (or None)")


def _solve(problem: _Problem, n_nodes: int | Sequence[int],
           initial_guess: EntryProfile | None) -> EntryProfile:
    """Solve on each mesh of ``n_nodes`` in turn, warm-starting each from the last."""
    _check_limit("heating_limit", problem.heating_limit, "Btu/ft^2/s")
    _check_limit("load_factor_limit", problem.load_factor_limit, "g0")
    meshes = [n_nodes] if isinstance(n_nodes, int | np.integer) else list(n_nodes)
    if not meshes or any(not isinstance(n, int | np.integer) or n < 5 for n in meshes):
        raise ValueError(f"n_nodes {n_nodes!r} must be an integer >= 5 or a sequence of them")
    if problem.max_iter < 1 or not problem.tol > 0 or problem.samples_per_interval < 1:
        raise ValueError(f"max_iter {problem.max_iter!r}, tol {problem.tol!r} and "
                         f"samples_per_interval {problem.samples_per_interval!r} must be > 0")
    if not isinstance(problem.atmosphere, ExponentialAtmosphere):
        raise ValueError("the collocation needs an ExponentialAtmosphere (symbolic density), "
                         f"got {type(problem.atmosphere).__name__}")
    if problem.vehicle.heating is None and (problem.heating_limit is not None
                                            or problem.objective == "heat_load"):
        raise ValueError(f"vehicle {problem.vehicle.name!r} has no heating model")
    history: list[dict[str, Any]] = []
    profile = initial_guess
    for n in meshes:
        profile = _solve_once(problem, int(n), profile)
        history.append({key: profile.meta[key] for key in _HISTORY_KEYS})
    assert profile is not None
    profile.meta["mesh_history"] = history
    if len(history) > 1:
        profile.meta["discretisation_error"] = {
            key: abs(history[-1][key] - history[-2][key]) for key in _HISTORY_KEYS[1:4]}
    return profile


_HISTORY_KEYS = ("n_nodes", "t_f", "final_latitude_deg", "heat_load_btu_ft2",
                 "peak_heat_rate_btu_ft2_s", "iterations", "solve_time_s")
