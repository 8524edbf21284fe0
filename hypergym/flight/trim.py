r"""Trim of the 6-DoF vehicle on a minor circle at constant altitude (SBIR report 2.3).

The circle, the steady and dynamic trim conditions and their residuals are those of
:mod:`hypergym.flight.trim_conditions`; this module solves them for the controls and the
attitude (:func:`trim_minor_circle`) and checks the result against the vehicle's limits.

The initial guess is the theory's force balance (theory sec. 4, R eqs. 2.16-2.19),
``L cos(phi) = m g (1 - s^2)``, ``L sin(phi) = m g s^2 cot(theta_c)``, ``T cos(gamma_T) = D``:
the lift coefficient it needs, with ``alpha`` and ``delta_e`` from the symmetric aerodynamics
(``C_L = C_L,req``, ``C_m = 0``). ``scipy.optimize.least_squares`` solves the six equations
within the aerodynamic table, then Newton steps polish the residual to round-off.

Bank branches
-------------
``"positive_lift"`` (default): lift away from the planet's centre side is not required; the
bank is ``atan2(s^2 cot theta_c, 1 - s^2)`` in [0, 180] deg: near 0 below circular speed on
large circles, near 180 deg above it, near 90 deg on tight circles. ``"upright"``: the bank
stays in (-90, 90) deg and the lift changes sign instead (negative alpha above circular
speed on a great circle). On ``r_bar = 1`` only the upright branch is continuous through
``s = 1`` (where the lift vanishes and the bank is undetermined).

Default altitude
----------------
``DEFAULT_ALTITUDE = 33 km``. On the three circles and ``s = 0.2, 0.3, ..., 1.4`` the steady
trims exist between 22.6 and 41.6 km (USSA 1976, the generic vehicle at 58.5 lb/ft^2). The
upper edge is lift: ``s = 0.2`` on ``r_bar = 0.1`` (load factor 1.04 at the lowest dynamic
pressure) reaches the 30 deg alpha limit. The lower edge is thrust: ``s = 1.4`` on
``r_bar = 0.1`` (a 19.5 g turn at 49 times the dynamic pressure of ``s = 0.2``) needs more
than the 10-weight limit, because the dynamic pressure and with it the zero-lift drag grow as
the vehicle goes down. That case needs the least thrust, 5.06 W, at about 33 km, where it flies
near the maximum lift-to-drag ratio (alpha ~ 7.5 deg, L/D ~ 3.7); 33 km also leaves 8.6 km to
the lift edge (alpha <= 14.3 deg at ``s = 0.2``) and 10.4 km to the thrust edge.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import least_squares

from hypergym.atmosphere import Atmosphere, ussa1976
from hypergym.flight.planet import Planet, betts_earth
from hypergym.flight.rigid_body import RigidBodyParams, flight_condition, to_local
from hypergym.flight.trim_conditions import circle_state, symmetric_unknowns, trim_residuals
from hypergym.vehicles.six_dof import SixDoFVehicle
from hypergym.vehicles.wind_axes import wind_axis_coefficients

__all__ = [
    "DEFAULT_ALTITUDE",
    "MinorCircleTrim",
    "check_limits",
    "circle_state",
    "symmetric_unknowns",
    "trim_minor_circle",
    "trim_residuals",
]

FloatArray = NDArray[np.float64]

DEFAULT_ALTITUDE = 33_000.0
"""Default altitude of the minor-circle program (m); the choice is explained above."""

Branch = Literal["positive_lift", "upright"]


@dataclass(frozen=True)
class MinorCircleTrim:
    """A trim point on a minor circle (SI units, rad).

    Parameters
    ----------
    r_bar, s, altitude, acceleration : float
        Normalised circle radius (-), speed ratio (-), altitude (m), ``dV/dt`` (m/s^2).
    speed : float
        ``V`` (m/s).
    alpha, bank, thrust : float
        Angle of attack (rad), bank about the velocity (rad), thrust (N).
    controls : tuple of float
        ``delta_e, delta_a, delta_r`` (rad).
    state : ndarray, shape (13,)
        The 6-DoF state (at longitude 0).
    residual : float
        Largest relative residual (forces / weight, moments / (q_bar S L)).
    mach, qbar : float
        Mach number (-) and dynamic pressure (Pa).
    lift, drag, side_force : float
        Aerodynamic lift, drag and side force (wind axes, N).
    """

    r_bar: float
    s: float
    altitude: float
    acceleration: float
    speed: float
    alpha: float
    bank: float
    thrust: float
    controls: tuple[float, float, float]
    state: FloatArray
    residual: float
    mach: float
    qbar: float
    lift: float
    drag: float
    side_force: float

    @property
    def control(self) -> FloatArray:
        """The 6-DoF control ``[T, delta_e, delta_a, delta_r]`` (N, rad)."""
        return np.array([self.thrust, *self.controls])

    @property
    def euler(self) -> tuple[float, float, float]:
        """Roll, pitch, yaw (rad) relative to the local north-east-down frame."""
        y = to_local(self.state, betts_earth())  # the planet only sets the altitude
        return float(y[7]), float(y[3]), float(y[8])

    @property
    def theta_c(self) -> float:
        """Angular radius of the circle (rad), ``arcsin(r_bar)``."""
        return float(np.arcsin(self.r_bar))


def _check_inputs(r_bar: float, s: float, altitude: float) -> None:
    if not 0.0 < r_bar <= 1.0:
        raise ValueError(f"r_bar = {r_bar!r} must lie in (0, 1]")
    if not s > 0.0:
        raise ValueError(f"speed ratio s = {s!r} must be positive")
    if not np.isfinite(altitude):
        raise ValueError(f"altitude {altitude!r} m must be finite")


def trim_minor_circle(vehicle: SixDoFVehicle, r_bar: float, s: float,
                      altitude: float = DEFAULT_ALTITUDE, *, acceleration: float = 0.0,
                      planet: Planet | None = None, atmosphere: Atmosphere | None = None,
                      branch: Branch = "positive_lift", enforce_thrust_limit: bool = True,
                      alpha_rates: tuple[float, float] = (0.0, 0.0),
                      bank_rates: tuple[float, float] = (0.0, 0.0),
                      guess: ArrayLike | None = None, tol: float = 1e-9) -> MinorCircleTrim:
    """Trim on a minor circle (see the module notes).

    Parameters
    ----------
    vehicle : SixDoFVehicle
        The vehicle; its ``aero`` model is used and its ``limits`` are checked.
    r_bar : float
        Normalised circle radius ``sin theta_c`` in (0, 1].
    s : float
        Speed ratio ``V / sqrt(g r)``.
    altitude : float
        Altitude (m).
    acceleration : float
        Along-track ``dV/dt`` (m/s^2) the thrust must also supply.
    planet, atmosphere : optional
        Default :func:`~hypergym.flight.planet.betts_earth` and
        :func:`~hypergym.atmosphere.ussa1976`.
    branch : {"positive_lift", "upright"}
        Bank branch.
    enforce_thrust_limit : bool
        Check the thrust against the vehicle's limit (the accelerating speed program of
        :mod:`hypergym.trajectories.minor_circle` switches this off: its thrust is whatever
        the program demands).
    alpha_rates, bank_rates : tuple of float
        First and second time derivatives of alpha and of the bank along a nominal
        (rad/s, rad/s^2); the trim then supplies the body rates and angular accelerations
        of that attitude history (a dynamic trim, see the module notes).
    guess : array_like, optional
        Starting ``[alpha, bank, T, delta_e, delta_a, delta_r]`` (rad, N), e.g. a neighbour.
    tol : float
        Largest accepted relative residual.

    Returns
    -------
    MinorCircleTrim

    Raises
    ------
    ValueError
        Bad inputs, no convergence, or a trim outside the control limits; the message says
        which limit and by how much.
    """
    _check_inputs(r_bar, s, altitude)
    planet = planet or betts_earth()
    atmosphere = atmosphere or ussa1976()
    params = RigidBodyParams(vehicle, planet, atmosphere)
    r = planet.radius + altitude
    g = planet.mu / r**2
    V = s * np.sqrt(g * r)
    W = vehicle.mass * g
    qbar = 0.5 * float(atmosphere.density(altitude)) * V**2
    mach = float(V / atmosphere.speed_of_sound(altitude))
    cot = np.cos(np.arcsin(r_bar)) / r_bar
    z_scale = np.array([1.0, 1.0, W, 1.0, 1.0, 1.0])

    if guess is None:
        z0 = _initial_guess(vehicle, s, cot, g, qbar, mach, acceleration, branch) / z_scale
    else:
        z0 = np.asarray(guess, dtype=float) / z_scale
    # on the great circle the flight is symmetric: bank 0 (or 180 deg), no lateral controls;
    # solving for them too would be singular where the lift vanishes (s = 1)
    free, rows = symmetric_unknowns(r_bar, bank_rates)
    if len(free) < 6:
        z0[1] = np.pi if (branch == "positive_lift" and s > 1.0) else 0.0
        z0[4:6] = 0.0
    lb, ub = _solver_bounds(vehicle)
    z0 = np.clip(z0, lb + 1e-9, ub - 1e-9)

    def full(zf: FloatArray) -> FloatArray:
        z = np.array(np.broadcast_to(z0, (*np.shape(zf)[:-1], 6)))
        z[..., free] = zf
        return z

    def residuals(zf: FloatArray) -> FloatArray:
        res = trim_residuals(vehicle, r_bar, s, altitude, full(zf), acceleration=acceleration,
                             alpha_rates=alpha_rates, bank_rates=bank_rates, params=params)
        return np.asarray(res[..., rows])

    def jac(zf: FloatArray) -> FloatArray:
        h, e = 1e-6, np.eye(len(free))
        res = residuals(np.concatenate([zf + h * e, zf - h * e]))
        return np.asarray((res[:len(free)] - res[len(free):]).T / (2 * h))

    where = f"r_bar={r_bar}, s={s}, h={altitude / 1e3:.4g} km"
    try:
        sol = least_squares(residuals, z0[free], jac=jac, bounds=(lb[free], ub[free]),
                            method="trf", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=200)
        zf = sol.x
        for _ in range(8):
            res = residuals(zf)
            if np.max(np.abs(res)) < 1e-13:
                break
            zf = np.clip(zf - np.linalg.lstsq(jac(zf), res, rcond=None)[0], lb[free], ub[free])
        z = full(zf)
        res = trim_residuals(vehicle, r_bar, s, altitude, z, acceleration=acceleration,
                             alpha_rates=alpha_rates, bank_rates=bank_rates, params=params)
    except ValueError as err:  # the aerodynamic table refused a point
        raise ValueError(f"no trim at {where}: {err}") from err
    resid = float(np.max(np.abs(res)))
    if not resid <= tol:
        hint = ""
        if z[0] >= ub[0] - 1e-6 or z[0] <= lb[0] + 1e-6:
            hint = (f"; alpha ran to the table edge ({np.rad2deg(z[0]):.4g} deg): not enough "
                    "lift at this dynamic pressure")
        raise ValueError(f"no trim at {where}: relative residual {resid:.3g} > {tol:g}{hint}")
    check_limits(vehicle, z * z_scale, where, enforce_thrust_limit)
    return _result(vehicle, params, r_bar, s, altitude, acceleration, z * z_scale, resid,
                   alpha_rates[0], bank_rates[0])


def check_limits(vehicle: SixDoFVehicle, z: ArrayLike, where: str,
                 enforce_thrust_limit: bool = True) -> None:
    """Raise ValueError naming every limit ``[alpha, bank, T, d_e, d_a, d_r]`` breaks."""
    z = np.asarray(z, dtype=float)
    limits = vehicle.limits
    if not enforce_thrust_limit:
        limits = type(limits)(limits.alpha, limits.delta_e, limits.delta_a, limits.delta_r,
                              (limits.thrust[0], np.inf))
    bad = limits.violations(z[0], z[2], z[3:6])
    if bad:
        raise ValueError(f"no trim within the control limits at {where}: " + "; ".join(bad))


def _result(vehicle: SixDoFVehicle, params: RigidBodyParams, r_bar: float, s: float,
            altitude: float, acceleration: float, z: FloatArray, resid: float,
            alpha_rate: float, bank_rate: float) -> MinorCircleTrim:
    x = circle_state(r_bar, s, altitude, z[0], z[1], params.planet, alpha_rate=alpha_rate,
                     bank_rate=bank_rate)
    fc = flight_condition(x, params)
    V, qS = float(fc["V"]), float(fc["qbar"]) * vehicle.reference_area
    ref = np.array([vehicle.reference_span, vehicle.reference_length, vehicle.reference_span])
    C = vehicle.aero.coefficients(z[0], 0.0, fc["mach"], x[6:9] * ref / (2 * V), z[3:6])
    lift, drag, side = wind_axis_coefficients(C, z[0], 0.0)
    bank = float(np.arctan2(np.sin(z[1]), np.cos(z[1])))
    return MinorCircleTrim(r_bar, s, altitude, acceleration, V, float(z[0]), bank, float(z[2]),
                           (float(z[3]), float(z[4]), float(z[5])), x, resid,
                           float(fc["mach"]), float(fc["qbar"]), float(lift * qS),
                           float(drag * qS), float(side * qS))


def _solver_bounds(vehicle: SixDoFVehicle) -> tuple[FloatArray, FloatArray]:
    a_lo, a_hi, d_lo, d_hi = _table_range(vehicle)
    aileron = rudder = 0.5
    if getattr(vehicle.aero, "domain", None) is not None:
        # a model that refuses deflections past its domain: the aileron shares the elevons'
        # travel (half of it here), the rudder has the whole of it
        rudder = min(-d_lo, d_hi)
        aileron = 0.5 * rudder
    return (np.array([a_lo, -np.inf, 0.0, d_lo, -aileron, -rudder]),
            np.array([a_hi, np.inf, np.inf, d_hi, aileron, rudder]))


def _table_range(vehicle: SixDoFVehicle) -> tuple[float, float, float, float]:
    aero = vehicle.aero
    domain = getattr(aero, "domain", None)  # see hypergym.vehicles.six_dof
    if domain is not None:
        lo_a, hi_a, lo_d, hi_d = (float(v) for v in domain)
        return lo_a, hi_a, lo_d, hi_d
    a = getattr(aero, "alpha_grid", None)
    d = getattr(aero, "delta_e_grid", None)
    if a is None or d is None:
        return np.deg2rad(-40.0), np.deg2rad(60.0), np.deg2rad(-45.0), np.deg2rad(45.0)
    return float(a[0]), float(a[-1]), float(d[0]), float(d[-1])


def _initial_guess(vehicle: SixDoFVehicle, s: float, cot: float, g: float, qbar: float,
                   mach: float, acceleration: float, branch: Branch) -> FloatArray:
    """Force-balance guess ``[alpha, bank, T, delta_e, 0, 0]`` (rad, N)."""
    m = vehicle.mass
    lv, lh = m * g * (1 - s**2), m * g * s**2 * cot
    if branch == "positive_lift":
        bank, lift = np.arctan2(lh, lv), np.hypot(lv, lh)
    elif branch == "upright":
        bank = np.arctan(lh / lv) if lv != 0 else 0.0
        lift = lv / np.cos(bank) if lv != 0 else lh
    else:
        raise ValueError(f"branch {branch!r} must be 'positive_lift' or 'upright'")
    cl_req = lift / (qbar * vehicle.reference_area)
    a_lo, a_hi, d_lo, d_hi = _table_range(vehicle)
    aero = vehicle.aero
    lo, hi = np.array([a_lo, d_lo]) + 2e-5, np.array([a_hi, d_hi]) - 2e-5

    def lift_moment(z: FloatArray) -> tuple[FloatArray, FloatArray]:
        pts = np.atleast_2d(z)
        C = aero.coefficients(pts[:, 0], 0.0, mach, (0.0, 0.0, 0.0),
                              np.column_stack([pts[:, 1], 0 * pts[:, 1], 0 * pts[:, 1]]))
        cl, cd, _ = wind_axis_coefficients(C, pts[:, 0], 0.0)
        return np.column_stack([cl - cl_req, C[:, 4]]), cd

    # start on the undeflected lift curve (a scan, then 2-D Newton on C_L = C_L,req, C_m = 0)
    scan = np.linspace(lo[0], hi[0], 121)
    f_scan, _ = lift_moment(np.column_stack([scan, 0 * scan]))
    z = np.array([scan[np.argmin(np.abs(f_scan[:, 0]))], 0.0])
    for _ in range(30):
        pts = np.clip(z, lo, hi) + np.array([[0, 0], [1e-5, 0], [0, 1e-5]])
        f, cd = lift_moment(pts)
        J = (f[1:] - f[0]).T / 1e-5
        try:
            step = np.linalg.solve(J, f[0])
        except np.linalg.LinAlgError:
            break
        z = np.clip(z - np.clip(step, -0.1, 0.1), lo, hi)
        if np.max(np.abs(step)) < 1e-12:
            break
    drag = float(cd[0]) * qbar * vehicle.reference_area
    thrust = max((drag + m * acceleration) / np.cos(z[0] + vehicle.thrust_angle), 0.0)
    return np.array([z[0], bank, thrust, z[1], 0.0, 0.0])
