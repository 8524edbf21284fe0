r"""The generic vehicle's entry as a 6-DoF nominal, and its LTV longitudinal and lateral models.

Nominal
-------
:func:`entry_nominal` lifts a point-mass :class:`~hypergym.trajectories.EntryProfile` of the
generic vehicle (:func:`~hypergym.trajectories.generic_entry`) to the 6-DoF model of
:mod:`hypergym.flight.rigid_body`, on a grid of ``n`` times:

* attitude: the body axes are the wind axes (heading ``chi``, flight-path angle ``gamma``,
  bank ``sigma``) pitched up by ``alpha``, with no sideslip, ``C_bn = R_y(alpha) R_x(sigma)
  R_y(gamma) R_z(chi)`` (frame rotations), so the bank history, reversals included, becomes
  the roll attitude ``phi(t)``;
* body rates: the inertial angular velocity of those axes, ``omega = 2 vec(q^* q')``, from a
  cubic spline of the attitude quaternion (the planet does not rotate);
* controls: no thrust, and the elevon, aileron and rudder that give the nominal's angular
  acceleration ``omega'`` (spline derivative) with the aerodynamic moments at the nominal's
  rates, by Newton's method; with no angular acceleration (steady glide) this is the pitch
  trim of :func:`~hypergym.vehicles.trimmed.trim_elevon` up to the rate terms.

The forces are not matched: the point mass flies the trimmed lift and drag, the 6-DoF model
adds the deflections' and rates' forces, so the 6-DoF model flown from the nominal drifts
from it slowly. The linearisation check differences two 6-DoF runs and linearises about the
one actually flown, so that drift does not enter it.

Linear model
------------
:func:`entry_ltv` differentiates the local-coordinate dynamics about the nominal with the
minor circle's :func:`~hypergym.models.minor_circle.local_jacobian` (the same steps): the
longitudinal block ``(V, alpha, q, theta)`` with the elevon, and the lateral block
``(beta, p, r, phi)`` (sideslip, inertial body roll and yaw rates, roll Euler angle relative
to north-east-down; rad, rad/s) with aileron and rudder, both as functions of time. The
deflections are in rad; positive is right aileron trailing edge down (left one up) and rudder
trailing edge to the left, the panel model's right-handed hinge rotations. The bank
reversals appear as the swing of ``phi`` and as the time variation of every entry that
depends on it. No reaction jets are modelled: the nominal starts where the dynamic pressure
reaches :data:`Q_MIN`, after the roll-jet phase (its notes).

:func:`~hypergym.models.minor_circle.linearisation_check` checks it against the 6-DoF model,
as for the minor circle: the linear model's error against the nonlinear difference shrinks in
proportion to the perturbation.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline

from hypergym.atmosphere import Atmosphere
from hypergym.flight.planet import Planet
from hypergym.flight.rigid_body import (
    RigidBodyParams,
    axis_quaternion,
    euler_from_quaternion,
    from_local,
    quaternion_multiply,
    rigid_body_rates,
    to_local,
)
from hypergym.models.local_linearisation import local_jacobian
from hypergym.models.minor_circle_model import check_times
from hypergym.trajectories.profile import EntryProfile
from hypergym.vehicles.generic import GenericVehicle, generic_hypersonic_vehicle

__all__ = ["Q_MIN", "EntryLTV", "EntryNominal", "entry_ltv", "entry_nominal"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class EntryNominal:
    """An entry flown by the 6-DoF model's states and controls (module notes).

    Parameters
    ----------
    profile : EntryProfile
        The point-mass entry it lifts.
    vehicle : GenericVehicle
        The 6-DoF vehicle.
    t : ndarray, shape (n,)
        Times (s).
    states : ndarray, shape (n, 13)
        6-DoF states (:mod:`hypergym.flight.rigid_body`).
    control : ndarray, shape (n, 4)
        ``[T, delta_e, delta_a, delta_r]`` (N, rad).
    moment_residual : ndarray, shape (n,)
        ``max |omega'(u) - omega'_nominal|`` left by the control solve (rad/s^2).
    """

    profile: EntryProfile
    vehicle: GenericVehicle
    t: FloatArray
    states: FloatArray
    control: FloatArray
    moment_residual: FloatArray

    @property
    def time_compression(self) -> float:
        """The time compression of the profile it lifts (1: a real flight)."""
        return float(self.profile.time_compression)

    def time_compressed(self, factor: float) -> EntryNominal:
        """The same states and controls passed ``factor`` times faster.

        Times map as the profile's do (:meth:`EntryProfile.time_compressed
        <hypergym.trajectories.EntryProfile.time_compressed>`, about its start), so its
        LTV model is the real one's with ``A(t) -> A(t_0 + factor (t - t_0))``: the flight
        conditions vary ``factor`` times faster. Not a solution of the 6-DoF equations (the
        nonlinear-fidelity envs refuse it); 1 returns this nominal.
        """
        profile = self.profile.time_compressed(factor)
        if profile is self.profile:
            return self
        t0 = float(self.profile.t[0])
        return EntryNominal(profile=profile, vehicle=self.vehicle,
                            t=t0 + (self.t - t0) / float(factor), states=self.states,
                            control=self.control, moment_residual=self.moment_residual)

    @property
    def planet(self) -> Planet:
        """The profile's planet."""
        return self.profile.planet

    @property
    def atmosphere(self) -> Atmosphere:
        """The profile's atmosphere."""
        return self.profile.atmosphere

    @cached_property
    def local(self) -> FloatArray:
        """Local states ``[V, alpha, q, theta, beta, p, r, phi, psi, h, lat, lon]`` (n, 12)."""
        return to_local(self.states, self.planet)

    @property
    def speed(self) -> FloatArray:
        """Airspeed (m/s)."""
        return self.local[:, 0]

    @cached_property
    def _control_spline(self) -> CubicSpline:
        return CubicSpline(self.t, self.control, axis=0)

    def control_at(self, t: ArrayLike) -> FloatArray:
        """Control history ``[T, delta_e, delta_a, delta_r]`` at ``t`` (s), cubic spline."""
        return np.asarray(self._control_spline(np.asarray(t, dtype=float)))


def _attitude(profile: EntryProfile, t: FloatArray) -> FloatArray:
    """Quaternions of the body axes relative to north-east-down along the profile."""
    def at(name: str) -> FloatArray:
        return np.asarray(profile.interpolate(name, t=t), dtype=float)

    q = quaternion_multiply(axis_quaternion(2, at("heading")),
                            axis_quaternion(1, at("flight_path_angle")))
    q = quaternion_multiply(q, axis_quaternion(0, at("bank")))
    return quaternion_multiply(q, axis_quaternion(1, at("alpha")))


def _continuous(q: FloatArray) -> FloatArray:
    """The quaternions with signs chosen so that neighbours agree (one of each +-q pair)."""
    out = q.copy()
    for k in range(1, len(out)):
        if np.dot(out[k], out[k - 1]) < 0:
            out[k] = -out[k]
    return out


Q_MIN = 479.0
"""Dynamic pressure (Pa, 10 lb/ft^2) from which the nominal starts. Public accounts of the
Shuttle's entry put the hand-over of roll from the reaction jets to the ailerons at about this
value (pitch jets off at about 20 lb/ft^2; yaw jets kept to low supersonic speed, Mach 3.5 or
Mach 1 by account, the rudder used below about Mach 5; theory.md). Near the entry interface
the generic vehicle's surfaces cannot give the bank history's angular accelerations (at 2 Pa
they would need deflections far beyond their limits), so the nominal, and the envs built on
it, begin after the roll-jet phase. From there its fin and rudder fly the nominal's yaw within
their limits (at most 9.9 deg of rudder), so no yaw jets are modelled."""


def entry_nominal(profile: EntryProfile, vehicle: GenericVehicle | None = None, *,
                  n_points: int = 801, newton_steps: int = 6,
                  q_min: float = Q_MIN) -> EntryNominal:
    """Lift a point-mass entry of the generic vehicle to the 6-DoF model (module notes).

    Parameters
    ----------
    profile : EntryProfile
        For example :func:`~hypergym.trajectories.generic_entry`.
    vehicle : GenericVehicle, optional
        Default :func:`~hypergym.vehicles.generic_hypersonic_vehicle`.
    n_points : int
        Times of the nominal, uniform over the profile from where the dynamic pressure first
        reaches ``q_min``.
    newton_steps : int
        Iterations of the control solve (the deflections are held inside the vehicle's
        limits; :attr:`EntryNominal.moment_residual` shows what is left).
    q_min : float
        Dynamic pressure (Pa) at which the nominal starts (:data:`Q_MIN`).

    Returns
    -------
    EntryNominal

    Raises
    ------
    ValueError
        For fewer than 4 points, or a profile whose dynamic pressure never reaches ``q_min``.
    """
    if int(n_points) < 4:
        raise ValueError(f"n_points={n_points!r} must be at least 4")
    q = np.asarray(profile.dynamic_pressure, dtype=float)
    if not q.max() >= q_min:
        raise ValueError(f"the profile's dynamic pressure never reaches q_min={q_min!r} Pa "
                         f"(at most {q.max():.4g} Pa)")
    gv = vehicle or generic_hypersonic_vehicle()
    params = RigidBodyParams(gv, profile.planet, profile.atmosphere)
    t = np.linspace(float(profile.t[int(np.argmax(q >= q_min))]), float(profile.t[-1]),
                    int(n_points))
    phi, theta, psi = euler_from_quaternion(_attitude(profile, t))
    zero = np.zeros_like(t)

    def at(name: str) -> FloatArray:
        return np.asarray(profile.interpolate(name, t=t), dtype=float)

    y = np.stack([at("velocity"), at("alpha"), zero, theta, zero, zero, zero, phi, psi,
                  at("altitude"), at("latitude"), at("longitude")], axis=-1)
    x = from_local(y, profile.planet)
    quat = CubicSpline(t, _continuous(x[:, 9:13]), axis=0)
    q, qd = quat(t), quat(t, 1)
    conj = q * np.array([1.0, -1.0, -1.0, -1.0])
    omega = 2.0 * quaternion_multiply(conj, qd)[:, 1:] / np.sum(q * q, axis=1)[:, None]
    x[:, 6:9] = omega
    omega_dot = CubicSpline(t, omega, axis=0)(t, 1)
    u = np.zeros((len(t), 4))
    u[:, 1] = -np.deg2rad(5.0)  # near the pitch trim of the schedule (-4.3 to -7.7 deg)
    h = 1e-6
    lim = gv.limits
    lo, hi = np.array([lim.delta_e[0], lim.delta_a[0], lim.delta_r[0]]), \
        np.array([lim.delta_e[1], lim.delta_a[1], lim.delta_r[1]])
    for _ in range(int(newton_steps)):
        r0 = rigid_body_rates(0.0, x, u, params)[:, 6:9] - omega_dot
        J = np.empty((len(t), 3, 3))
        for j in range(3):
            du = np.zeros(4)
            du[1 + j] = h
            J[:, :, j] = (rigid_body_rates(0.0, x, u + du, params)[:, 6:9]
                          - rigid_body_rates(0.0, x, u - du, params)[:, 6:9]) / (2 * h)
        u[:, 1:4] -= np.linalg.solve(J, r0[..., None])[..., 0]
        u[:, 1:4] = np.clip(u[:, 1:4], lo, hi)
    residual = np.abs(rigid_body_rates(0.0, x, u, params)[:, 6:9] - omega_dot).max(axis=1)
    return EntryNominal(profile, gv, t, x, u, residual)


@dataclass(frozen=True, eq=False)
class EntryLTV:
    """The LTV model along an :class:`EntryNominal` (module notes).

    Parameters
    ----------
    nominal : EntryNominal
    A : ndarray, shape (n, 12, 12)
        Local-coordinate state matrices (1/s) on ``nominal.t``.
    B : ndarray, shape (n, 12, 4)
        Input matrices (per N, per rad).
    """

    nominal: EntryNominal
    A: FloatArray
    B: FloatArray

    @property
    def t(self) -> FloatArray:
        """Times (s)."""
        return self.nominal.t

    @property
    def A_lat(self) -> FloatArray:
        """Lateral block ``(beta, p, r, phi)`` (n, 4, 4)."""
        return self.A[:, 4:8, 4:8]

    @property
    def B_lat(self) -> FloatArray:
        """Lateral inputs: aileron and rudder (n, 4, 2)."""
        return self.B[:, 4:8, 2:4]

    @property
    def A_long(self) -> FloatArray:
        """Longitudinal block ``(V, alpha, q, theta)`` (n, 4, 4)."""
        return self.A[:, 0:4, 0:4]

    @property
    def B_long(self) -> FloatArray:
        """Longitudinal input: elevon (n, 4, 1)."""
        return self.B[:, 0:4, 1:2]

    @cached_property
    def _splines(self) -> tuple[CubicSpline, CubicSpline]:
        return CubicSpline(self.t, self.A, axis=0), CubicSpline(self.t, self.B, axis=0)

    def matrices(self, t: ArrayLike, block: str = "lat") -> tuple[FloatArray, FloatArray]:
        """``A(t)``, ``B(t)`` of a block (``"lat"``, ``"long"`` or ``"coupled"``), splined.

        Raises
        ------
        ValueError
            For an unknown block or times outside the nominal.
        """
        rows = {"lat": (slice(4, 8), slice(2, 4)), "long": (slice(0, 4), slice(1, 2)),
                "coupled": (slice(0, 12), slice(0, 4))}
        if block not in rows:
            raise ValueError(f"block={block!r} must be one of {list(rows)}")
        tt = check_times(t, self.t)
        sA, sB = self._splines
        s, c = rows[block]
        return np.asarray(sA(tt)[..., s, s]), np.asarray(sB(tt)[..., s, c])


def entry_ltv(nominal: EntryNominal) -> EntryLTV:
    """Linearise the 6-DoF model about an entry nominal (module notes)."""
    params = RigidBodyParams(nominal.vehicle, nominal.planet, nominal.atmosphere)
    A, B = local_jacobian(nominal.local, nominal.control, params)
    return EntryLTV(nominal, A, B)
