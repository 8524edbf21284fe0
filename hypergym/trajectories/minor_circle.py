r"""The accelerating minor-circle program of the SBIR report (sec. 5.3, eqs. 5.11-5.13).

Speed program
-------------
At constant altitude ``h`` (so ``v_c = sqrt(g r) = sqrt(mu / r)`` is constant) the speed ratio
rises linearly in aerodynamic time (airseconds) ``t* = (2V/L) t``:

.. math::

    s(t^*) = a_0 + a_1 \varepsilon t^*, \qquad s: 0.2 \to 1.4 .

Since ``dt = L dt* / (2 V)`` and ``V = v_c s``, real time is

.. math::

    t(t^*) = \frac{L}{2 v_c a_1 \varepsilon}\ln\frac{s(t^*)}{a_0}, \qquad
    s(t) = a_0 \exp\!\left(\frac{2 v_c a_1 \varepsilon}{L} t\right), \qquad
    \dot V = v_c a_1\varepsilon\,\frac{2V}{L},

so the acceleration in real time grows in proportion to ``V``. The program lasts
``ln 7 / (2 v_c a_1 eps / L)`` of real time and ``1.2 / (a_1 eps)`` airseconds.

Default ``a_1 = 0.1``. The report (R 5.3) sizes the program by an "average acceleration
capability of 2g over the speed range of s = 0.2 to s = 1.4", which takes "about 500 real
seconds", "about 35000 airseconds" at the low-speed rate of eq. 5.13 (1 s ~ 70 airseconds),
and then writes ``s = a_0 + a_1 eps t*`` with ``1e-4 < eps < 1e-3`` without giving ``a_1``.
Exactly 500 s would be ``a_1 eps = 1.13e-5``. The report's turning points (R 5.5: the
phugoid near 6.6e4 airseconds, the roll-spiral between 2e4 and 3e4 and between 7e4 and 8e4
airseconds) lie inside the program only if it lasts at least 8e4 airseconds, so
``a_1 eps <= 1.5e-5``. With ``a_1 = 0.1`` the lower end ``eps = 1e-4`` is the report's
program: at 33 km (``v_c = 7889 m/s``) it lasts 1.2e5 airseconds and 564 s, with 1.7 g on
average (0.56 g at ``s = 0.2`` up to 3.9 g at ``s = 1.4``). The upper end ``eps = 1e-3`` is
ten times faster: 56 s at 17 g on average. The previous default ``a_1 = 1`` (so that ``eps``
was ``ds/dt*``) gave 56 s and 17 g at ``eps = 1e-4``; pass ``a1=1.0`` to get it back.

With thrust along the body axis the thrust also carries part of the weight, so the dynamic
nominal's alpha (and the LTV coefficients) depend on ``a_1 eps``. ``nominal="quasi_steady"``
gives the report's family of steady trims, which depends on ``s`` only. Any ``eps`` can be
used as long as the trims stay within the control limits (for ``a_1 eps = 1e-2`` the bank
would have to roll faster than the ailerons allow on ``r_bar = 0.5``). The time scales of the
motion separate from the program's when ``a_1 eps`` is small against the modes' airsecond
frequencies.

Nominal
-------
The trim of a steady circle is not a solution of the accelerating program: the speed, alpha
and the bank all change along it (on ``r_bar = 0.1`` the bank rolls from 22 to 54 deg while
``s`` goes from 0.2 to 0.35, at 20 deg/s for ``a_1 eps = 1e-3``). The default ``"dynamic"``
nominal is built so that the 6-DoF model flown with its control history follows it:

1. trim at each grid point with the program's ``dV/dt`` in the thrust
   (``T cos(alpha) - D ~ m dV/dt``) and the turning frame's angular acceleration;
2. solve the trims of all grid points together with the first and second time derivatives
   of alpha and of the bank taken from their cubic splines over the grid (the body rates
   ``omega_BN`` and angular accelerations they imply, see
   :mod:`hypergym.flight.trim_conditions`), by Newton's method on all ``6 n`` unknowns: each
   point's derivatives depend on every point's values, so trimming point by point with lagged
   derivatives diverges at the ends.

What remains is the spline error of the grid (fourth order in its spacing) and the growth of
unstable modes. The linearisation check of :mod:`hypergym.models.minor_circle` linearises
about the nominal actually flown, so it does not depend on how closely that is. The thrust
limit is not applied to the program (its acceleration is whatever ``eps`` demands).

Vehicles
--------
``vehicle`` is a :class:`~hypergym.vehicles.six_dof.SixDoFVehicle` or a name
(:func:`~hypergym.vehicles.six_dof_vehicle`); a name also sets the default altitude
(:data:`MINOR_CIRCLE_ALTITUDE`):

* ``"generic-delta"`` (the default): 33 km, chosen in :mod:`hypergym.flight.trim`.
* ``"winged-cone"``: 24 km. The fits hold only for alpha -4 to 12 deg and +-20 deg on each
  elevon, and the elevon travel is split 15 deg of elevon and 5 deg of aileron. The upper edge
  is the nose-up elevon at ``s = 0.2`` (Mach 5.3), where the cone is stable in pitch (static
  margin +9 % of ``c``) and high alpha needs much trailing-edge-up elevon: on ``r_bar = 0.1``
  (load factor 1.04) the steady trim needs -10.7 deg at 24 km, -13.0 at 25 km, -14.3 at
  25.5 km and passes the -15 deg limit near 25.7 km (-19.5 deg at 28 km on the great circle,
  where the fits' 20 deg run out; at 33 km alpha would pass 12 deg). Alpha never comes near
  its limits on these circles (the cone's wing loading, 83 lb/ft^2, is met at 24 km with at
  most 4.7 deg). The lower edge is thrust: the steady trim at ``s = 1.4`` on the great
  circle needs 4.0 W at 24 km, 5.5 W at 22 km, 10.4 W at 18 km, because the dynamic pressure
  grows as the vehicle goes down. 24 km keeps 1.7 km to the elevon edge and the thrust within
  the cone's 5 W. Flown there (quasi-steady trims, eps-independent): alpha -1.30 to 4.33 deg
  on ``r_bar = 1``, -0.64 to 4.34 on 0.5, 1.52 to 4.72 on 0.1; elevon -10.7 to +6.8 deg;
  Mach 5.3 to 37.1 (the aerodynamics held at Mach 24 from ``s = 0.91`` on: from there only
  the lift the circle asks for changes the trims). The dynamic nominal needs less alpha (the thrust,
  10.6 to 77 weights at ``eps = 1e-3``, carries part of the weight). The static margin
  ``-C_m,alpha / C_L,alpha`` falls from +9.4 % of ``c`` at ``s = 0.2`` through zero near
  ``s = 0.5`` to -16 to -22 % at ``s >= 1``: the short period becomes a real pair with a pitch
  divergence there. The cone's length ``c = 80 ft`` makes its airsecond shorter: the
  ``eps = 1e-3`` program lasts 30.05 s (56 s for the delta at 33 km).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline

from hypergym.atmosphere import Atmosphere, ussa1976
from hypergym.flight.planet import Planet, betts_earth
from hypergym.flight.rigid_body import RigidBodyParams
from hypergym.flight.trim import DEFAULT_ALTITUDE, check_limits, trim_minor_circle
from hypergym.flight.trim_conditions import circle_state, symmetric_unknowns, trim_residuals
from hypergym.memo import SeededMemo
from hypergym.threads import one_blas_thread
from hypergym.vehicles.registry import DEFAULT_VEHICLE, six_dof_vehicle
from hypergym.vehicles.six_dof import SixDoFVehicle

__all__ = ["MINOR_CIRCLE_ALTITUDE", "PROFILES", "MinorCircleProfile", "cached_profile",
           "minor_circle_profile"]

FloatArray = NDArray[np.float64]

MINOR_CIRCLE_ALTITUDE: dict[str, float] = {"generic-delta": DEFAULT_ALTITUDE,
                                           "winged-cone": 24_000.0}
"""Default altitude (m) of the program per named vehicle (module notes)."""


@dataclass(frozen=True, eq=False)
class MinorCircleProfile:
    """The trimmed nominal along an accelerating minor-circle program (SI units, rad).

    Parameters
    ----------
    vehicle : SixDoFVehicle
        The vehicle.
    planet, atmosphere : Planet, Atmosphere
        Environment.
    r_bar, eps, a0, a1, altitude : float
        Program parameters (see the module notes); altitude in m.
    branch : str
        Bank branch of the trims.
    nominal : str
        ``"dynamic"`` or ``"quasi_steady"`` (see :func:`minor_circle_profile`).
    t_star, t : ndarray, shape (n,)
        Grid in airseconds and in seconds.
    s, speed, acceleration : ndarray
        Speed ratio (-), ``V`` (m/s), ``dV/dt`` (m/s^2).
    alpha, bank, thrust : ndarray
        Trim angle of attack and bank (rad), thrust (N).
    controls : ndarray, shape (n, 3)
        ``delta_e, delta_a, delta_r`` (rad).
    states : ndarray, shape (n, 13)
        Trimmed 6-DoF states at the nominal's longitude.
    residual : ndarray
        Trim residuals (relative).
    """

    vehicle: SixDoFVehicle
    planet: Planet
    atmosphere: Atmosphere
    r_bar: float
    eps: float
    a0: float
    a1: float
    altitude: float
    branch: str
    nominal: str
    t_star: FloatArray
    t: FloatArray
    s: FloatArray
    speed: FloatArray
    acceleration: FloatArray
    alpha: FloatArray
    bank: FloatArray
    thrust: FloatArray
    controls: FloatArray
    states: FloatArray
    residual: FloatArray

    @property
    def circular_speed(self) -> float:
        """``v_c = sqrt(mu / r)`` (m/s)."""
        return float(np.sqrt(self.planet.mu / (self.planet.radius + self.altitude)))

    @property
    def rate(self) -> float:
        """``2 v_c a_1 eps / L`` (1/s): ``s(t) = a_0 exp(rate t)``."""
        L = self.vehicle.reference_length
        return 2 * self.circular_speed * self.a1 * self.eps / L

    @property
    def control(self) -> FloatArray:
        """6-DoF controls ``[T, delta_e, delta_a, delta_r]`` (n, 4)."""
        return np.column_stack([self.thrust, self.controls])

    @property
    def duration(self) -> float:
        """Real time of the grid (s)."""
        return float(self.t[-1] - self.t[0])

    def s_of_t(self, t: ArrayLike) -> FloatArray:
        """Speed ratio at real time ``t`` (s)."""
        return np.asarray(self.a0 * np.exp(self.rate * np.asarray(t, dtype=float)))

    def t_star_of_t(self, t: ArrayLike) -> FloatArray:
        """Airseconds at real time ``t`` (s)."""
        return np.asarray((self.s_of_t(t) - self.a0) / (self.a1 * self.eps))

    @cached_property
    def _control_spline(self) -> CubicSpline:
        return CubicSpline(self.t, self.control, axis=0)

    def control_at(self, t: ArrayLike) -> FloatArray:
        """Trim control history ``[T, delta_e, delta_a, delta_r]`` at ``t`` (s), cubic spline."""
        return np.asarray(self._control_spline(np.asarray(t, dtype=float)))

    def longitude(self, t: ArrayLike) -> FloatArray:
        """Nominal longitude (rad) at ``t`` (s): ``-(L/2) t* / (r cos lat)`` (westward)."""
        L = self.vehicle.reference_length
        r = self.planet.radius + self.altitude
        return np.asarray(-0.5 * L * self.t_star_of_t(t) / (r * self.r_bar))


def minor_circle_profile(r_bar: float, eps: float, altitude: float | None = None, *,
                         vehicle: SixDoFVehicle | str | None = None, a0: float = 0.2,
                         a1: float = 0.1,
                         s_end: float = 1.4, n_points: int = 61,
                         t_star_end: float | None = None,
                         branch: Literal["auto", "positive_lift", "upright"] = "auto",
                         nominal: Literal["dynamic", "quasi_steady"] = "dynamic",
                         max_iterations: int = 10,
                         planet: Planet | None = None,
                         atmosphere: Atmosphere | None = None) -> MinorCircleProfile:
    """Trim the vehicle along the speed program ``s = a0 + a1 eps t*`` on one circle.

    Parameters
    ----------
    r_bar : float
        Normalised circle radius in (0, 1].
    eps : float
        Slowness of the program (-), e.g. 1e-4 to 1e-3 (R 5.3) or larger.
    altitude : float, optional
        Altitude (m); default that of :data:`MINOR_CIRCLE_ALTITUDE` for a named vehicle (33 km
        for the generic delta, 24 km for the winged cone) and
        :data:`hypergym.flight.trim.DEFAULT_ALTITUDE` (33 km) for a vehicle object.
    vehicle : SixDoFVehicle or str, optional
        The vehicle, or its name in :data:`hypergym.vehicles.VEHICLE_NAMES`
        (``"generic-delta"``, ``"winged-cone"``); default the generic delta,
        :func:`~hypergym.vehicles.generic_hypersonic_vehicle`.
    a0, a1, s_end : float
        Program constants: ``s`` from ``a0`` to ``s_end``. The default ``a1 = 0.1`` makes
        ``eps = 1e-4`` the report's program of about 2 g over about 500 s (module notes).
    n_points : int
        Grid points, uniform in airseconds.
    t_star_end : float, optional
        Stop the grid earlier (airseconds), for short profiles.
    branch : {"auto", "positive_lift", "upright"}
        Bank branch; ``"auto"`` takes the one continuous through ``s = 1``: upright on the
        great circle, positive lift otherwise.
    nominal : {"dynamic", "quasi_steady"}
        ``"dynamic"`` (default): trims with the program's ``dV/dt`` and with the body rates
        and angular accelerations of the alpha and bank histories (their spline derivatives
        on the grid; all points solved together by Newton's method), the nominal the 6-DoF
        model follows. ``"quasi_steady"``: steady trims at each ``s`` (the report's
        family of Drummond's steady models: the trims, hence the LTV coefficients, depend on
        ``s`` only, not on ``eps``, but the 6-DoF model does not follow them).
    max_iterations : int
        Most Newton iterations of the dynamic nominal.
    planet, atmosphere : optional
        Default :func:`betts_earth` and :func:`ussa1976`.

    Returns
    -------
    MinorCircleProfile

    Raises
    ------
    ValueError
        For bad program constants or where a trim fails (the message says where).
    """
    if not (eps > 0 and a1 > 0 and 0 < a0 < s_end):
        raise ValueError(f"need eps > 0, a1 > 0 and 0 < a0 < s_end (got {eps}, {a1}, {a0}, "
                         f"{s_end})")
    if n_points < 2:
        raise ValueError("n_points must be at least 2")
    name = DEFAULT_VEHICLE if vehicle is None else vehicle
    veh = six_dof_vehicle(name) if isinstance(name, str) else name
    planet = planet or betts_earth()
    atmosphere = atmosphere or ussa1976()
    default_h = MINOR_CIRCLE_ALTITUDE[name] if isinstance(name, str) else DEFAULT_ALTITUDE
    h = default_h if altitude is None else float(altitude)
    bank_branch = ("upright" if r_bar == 1.0 else "positive_lift") if branch == "auto" \
        else branch
    L = veh.reference_length
    vc = float(np.sqrt(planet.mu / (planet.radius + h)))
    ts_end = (s_end - a0) / (a1 * eps)
    if t_star_end is not None:
        ts_end = min(ts_end, float(t_star_end))
    t_star = np.linspace(0.0, ts_end, n_points)
    s = a0 + a1 * eps * t_star
    t = L / (2 * vc * a1 * eps) * np.log(s / a0)
    V = vc * s
    acc = vc * a1 * eps * 2 * V / L
    if nominal not in ("dynamic", "quasi_steady"):
        raise ValueError(f"nominal {nominal!r} must be 'dynamic' or 'quasi_steady'")
    dynamic = nominal == "dynamic"
    params = RigidBodyParams(veh, planet, atmosphere)
    first: list[FloatArray] = []
    for k in range(n_points):
        tr = trim_minor_circle(veh, r_bar, float(s[k]), h,
                               acceleration=float(acc[k]) if dynamic else 0.0, planet=planet,
                               atmosphere=atmosphere, branch=bank_branch,
                               enforce_thrust_limit=False,
                               guess=first[-1] if first else None)
        first.append(np.array([tr.alpha, tr.bank, tr.thrust, *tr.controls]))
    W = veh.mass * planet.mu / (planet.radius + h) ** 2
    zs = np.array(first) / np.array([1.0, 1.0, W, 1.0, 1.0, 1.0])
    zs[:, 1] = np.unwrap(zs[:, 1])
    D1 = CubicSpline(t, np.eye(n_points), axis=0)(t, 1)
    D2 = CubicSpline(t, np.eye(n_points), axis=0)(t, 2)
    if not dynamic:
        D1, D2 = 0 * D1, 0 * D2

    def residuals(z: FloatArray, rate_shift: FloatArray | None = None) -> FloatArray:
        rates = np.stack([D1 @ z[..., 0].T, D2 @ z[..., 0].T, D1 @ z[..., 1].T,
                          D2 @ z[..., 1].T]).transpose(0, *range(z.ndim - 1, 0, -1))
        if rate_shift is not None:
            rates = rates + rate_shift
        return trim_residuals(veh, r_bar, s, h, z, acceleration=acc if dynamic else 0.0,
                              alpha_rates=(rates[0], rates[1]),
                              bank_rates=(rates[2], rates[3]), params=params)

    free, rows = symmetric_unknowns(r_bar)
    if len(free) < 6 and bank_branch != "upright":
        raise ValueError("on the great circle only the upright branch is continuous through "
                         "s = 1 (the positive-lift bank jumps from 0 to 180 deg)")
    n, nf = n_points, len(free)
    for _ in range(max_iterations if dynamic else 0):
        res = residuals(zs)
        if np.max(np.abs(res)) < 1e-13:
            break
        J4 = _global_jacobian(residuals, zs, D1, D2).reshape(n, 6, n, 6)
        J = J4[:, rows][:, :, :, free].reshape(n * nf, n * nf)
        # one BLAS thread: a threaded LU rounds differently with the thread count, and the
        # nominal (and every episode flown on it) would then depend on the machine's cores
        with one_blas_thread():
            step = np.linalg.solve(J, res[:, rows].ravel())
        zs[:, free] -= step.reshape(n, nf)
    res = residuals(zs)
    if not np.max(np.abs(res)) <= 1e-9:
        raise ValueError(f"the dynamic nominal did not converge on r_bar={r_bar}: relative "
                         f"residual {np.max(np.abs(res)):.3g}")
    z = zs * np.array([1.0, 1.0, W, 1.0, 1.0, 1.0])
    for k in range(n_points):
        check_limits(veh, z[k], f"r_bar={r_bar}, s={s[k]:.6g}, h={h / 1e3:.4g} km",
                     enforce_thrust_limit=False)
    lon = -0.5 * L * t_star / ((planet.radius + h) * r_bar)
    states = circle_state(r_bar, s, h, z[:, 0], z[:, 1], planet, lon=lon,
                          alpha_rate=D1 @ z[:, 0], bank_rate=D1 @ z[:, 1])
    res = np.max(np.abs(res), axis=1)
    z[:, 1] = np.angle(np.exp(1j * z[:, 1]))
    return MinorCircleProfile(veh, planet, atmosphere, float(r_bar), float(eps), float(a0),
                              float(a1), h, bank_branch, nominal, t_star, t, s, V, acc,
                              z[:, 0], z[:, 1], z[:, 2], z[:, 3:6], states, res)



def cached_profile(r_bar: float, eps: float, altitude: float | None,
                   vehicle: str = DEFAULT_VEHICLE) -> MinorCircleProfile:
    """The trimmed minor-circle nominal, built once per process and argument set.

    ``vehicle`` is a name (:data:`hypergym.vehicles.VEHICLE_NAMES`); given or left to its
    default, the same arguments give the same object. :data:`PROFILES` holds them (keyed
    ``(r_bar, eps, altitude, vehicle)``); a process may be handed one built elsewhere
    (:meth:`hypergym.memo.SeededMemo.seed`).
    """
    return PROFILES(r_bar, eps, altitude, vehicle)


def _build_profile(r_bar: float, eps: float, altitude: float | None,
                   vehicle: str) -> MinorCircleProfile:
    return minor_circle_profile(r_bar, eps, altitude, vehicle=vehicle)


PROFILES: SeededMemo[MinorCircleProfile] = SeededMemo(_build_profile, maxsize=16)
"""The nominals of :func:`cached_profile` in this process."""


def _global_jacobian(residuals: Callable[..., FloatArray], zs: FloatArray, D1: FloatArray,
                     D2: FloatArray) -> FloatArray:
    """Jacobian (6n x 6n) of the dynamic-trim residuals of all grid points.

    Each point's residuals depend on its own unknowns and, through the spline derivatives
    ``alpha' = D1 alpha``, ``alpha'' = D2 alpha`` (and the same for the bank), on the alpha
    and bank of every point: ``J = diag(J_k) + G_alpha' D1 + G_alpha'' D2 + ...``.
    """
    n = zs.shape[0]
    h = 1e-6
    eye = np.eye(6)
    batch = np.concatenate([zs + h * eye[:, None, :], zs - h * eye[:, None, :]])
    res = residuals(batch)
    J_loc = ((res[:6] - res[6:]) / (2 * h)).transpose(1, 2, 0)  # (n, 6, 6)
    shift = np.zeros((8, 4, n))
    for i in range(4):
        shift[i, i], shift[4 + i, i] = h, -h
    rs = residuals(np.broadcast_to(zs, (8, *zs.shape)), shift.transpose(1, 0, 2))
    G = ((rs[:4] - rs[4:]) / (2 * h)).transpose(1, 2, 0)  # (n, 6, 4): d r / d rates
    J = np.zeros((n, 6, n, 6))
    J[np.arange(n), :, np.arange(n), :] = J_loc
    for col, (ga, gb) in ((0, (0, 1)), (1, (2, 3))):
        J[:, :, :, col] += (G[:, :, ga, None] * D1[:, None, :]
                            + G[:, :, gb, None] * D2[:, None, :])
    return J.reshape(6 * n, 6 * n)
