r"""The trim conditions on a minor circle: the state that flies it and the residuals.

The circle's geometry and the steady and dynamic trim conditions of SBIR report 2.3, in SI
units and rad; :func:`~hypergym.flight.trim.trim_minor_circle` solves them.

The circle
----------
The circle's axis is the inertial z axis; the vehicle flies west at geocentric latitude
``lat = arccos(r_bar)`` (colatitude ``theta_c``, ``r_bar = sin theta_c``; ``r_bar = 1`` is the
equator, a great circle), so the circle's centre lies to its right and a positive bank turns
it towards the axis. With ``r = R + h`` and ``g = mu / r^2`` the speed is
``V = s sqrt(g r)``, and a body fixed in the frame that follows the circle turns with it at
``Omega = V / (r sin theta_c)`` about the axis: the trimmed body rates are
``omega_b = C_BI (0, 0, -Omega)``, constant in body axes.

Trim conditions
---------------
Unknowns ``alpha, bank, T, delta_e, delta_a, delta_r`` (sideslip zero). The six equations are
the 6-DoF equations of :mod:`hypergym.flight.rigid_body` required to give

.. math::

    \dot{\mathbf v}_b = \dot V\,\hat{\mathbf v}_b, \qquad
    \dot{\boldsymbol\omega}_b = \dot\Omega\, C_{BI}\hat{\mathbf z}, \quad
    \dot\Omega = \dot V / (r \sin\theta_c),

(on the great circle, where the flight is symmetric, only ``alpha, T, delta_e`` against the
x and z forces and the pitching moment: the bank is 0 or 180 deg and the lateral controls
zero), so that with ``dV/dt = 0`` the trim is an exact equilibrium (a relative equilibrium: the
local coordinates stay constant), and with ``dV/dt != 0`` the thrust also supplies
``m dV/dt`` along the path (``T cos(alpha + gamma_T) - D ~ m dV/dt``). Residuals are reported
relative to the weight (forces) and to ``q_bar S L`` (moments).

Dynamic trim: along a nominal whose alpha and bank change (the accelerating program), given
their first and second time derivatives the body also turns relative to the circle's frame,
``omega_BN = (cos(alpha) bank', alpha', sin(alpha) bank')`` (zero sideslip, the bank a rotation
about the velocity), and the equations must give

.. math::

    \dot{\mathbf v}_b = \dot V (\cos\alpha, 0, \sin\alpha)
                       + V\dot\alpha(-\sin\alpha, 0, \cos\alpha), \qquad
    \dot{\boldsymbol\omega}_b = \dot\Omega\,\hat{\mathbf z}_b
        - \Omega\,\boldsymbol\omega_{BN}\times\hat{\mathbf z}_b
        + \dot{\boldsymbol\omega}_{BN},

with ``z_b`` the circle's axis in body axes and ``Omega`` the signed turn rate about it. Then
the 6-DoF model flown with the trims' controls follows the attitude and speed histories on
the circle exactly (:func:`~hypergym.trajectories.minor_circle_profile` iterates the
derivatives to convergence).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hypergym.atmosphere import ussa1976
from hypergym.flight.planet import Planet, betts_earth
from hypergym.flight.rigid_body import (
    RigidBodyParams,
    axis_quaternion,
    dcm_from_quaternion,
    quaternion_multiply,
    rigid_body_rates,
)
from hypergym.vehicles.six_dof import SixDoFVehicle

__all__ = ["circle_state", "symmetric_unknowns", "trim_residuals"]

FloatArray = NDArray[np.float64]


def circle_state(r_bar: float, s: ArrayLike, altitude: float, alpha: ArrayLike,
                 bank: ArrayLike, planet: Planet, *, beta: ArrayLike = 0.0,
                 lon: ArrayLike = 0.0, alpha_rate: ArrayLike = 0.0,
                 bank_rate: ArrayLike = 0.0) -> FloatArray:
    """The 6-DoF state flying west on the circle, turning with it (see the module notes).

    Parameters
    ----------
    r_bar : float
        Circle radius ratio (-).
    s : array_like
        Speed ratio (-).
    altitude : float
        Altitude (m).
    alpha, bank, beta : array_like
        Aerodynamic angles (rad); bank about the velocity vector.
    planet : Planet
        The planet.
    lon : array_like
        Longitude (rad).
    alpha_rate, bank_rate : array_like
        ``d alpha/dt`` and ``d bank/dt`` (rad/s): the body then also turns relative to the
        circle's frame, ``omega_BN = (cos(alpha) bank_rate, alpha_rate, sin(alpha) bank_rate)``
        (zero sideslip).

    Returns
    -------
    ndarray, shape (..., 13)
        Broadcast over the array arguments.
    """
    s, alpha, bank, beta, lon, ad, bd = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (s, alpha, bank, beta, lon, alpha_rate,
                                                bank_rate)))
    r = planet.radius + altitude
    V = s * np.sqrt(planet.mu / r)
    lat = float(np.arccos(np.clip(r_bar, -1.0, 1.0)))
    pos = r * np.stack([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon),
                        np.sin(lat) + 0 * lon], axis=-1)
    q_ni = quaternion_multiply(axis_quaternion(2, lon),
                               axis_quaternion(1, -lat - np.pi / 2 + 0 * lon))
    q_bn = quaternion_multiply(
        quaternion_multiply(axis_quaternion(2, -np.pi / 2 + 0 * bank), axis_quaternion(0, bank)),
        quaternion_multiply(axis_quaternion(2, -beta), axis_quaternion(1, alpha)))
    q = quaternion_multiply(q_ni, q_bn)
    vb = V[..., None] * np.stack([np.cos(alpha) * np.cos(beta), np.sin(beta),
                                  np.sin(alpha) * np.cos(beta)], axis=-1)
    zb = dcm_from_quaternion(q)[..., :, 2]  # the circle's axis in body axes
    omega = (-V / (r * np.cos(lat)))[..., None] * zb + np.stack(
        [np.cos(alpha) * bd, ad, np.sin(alpha) * bd], axis=-1)
    return np.concatenate([pos, vb, omega, q], axis=-1)


def trim_residuals(vehicle: SixDoFVehicle, r_bar: float, s: ArrayLike, altitude: float,
                   z: ArrayLike, *, acceleration: ArrayLike = 0.0,
                   alpha_rates: tuple[ArrayLike, ArrayLike] = (0.0, 0.0),
                   bank_rates: tuple[ArrayLike, ArrayLike] = (0.0, 0.0),
                   params: RigidBodyParams | None = None) -> FloatArray:
    """Relative residuals of the (dynamic) trim conditions, vectorised.

    Parameters
    ----------
    vehicle : SixDoFVehicle
        The vehicle.
    r_bar : float
        Circle radius ratio.
    s : array_like
        Speed ratio (-), broadcast against ``z[..., 0]``.
    altitude : float
        Altitude (m).
    z : array_like, shape (..., 6)
        ``alpha, bank (rad), T / W (-), delta_e, delta_a, delta_r (rad)``, ``W`` the local
        weight.
    acceleration : array_like
        ``dV/dt`` (m/s^2).
    alpha_rates, bank_rates : tuple of array_like
        First and second time derivatives of alpha and of the bank (rad/s, rad/s^2).
    params : RigidBodyParams, optional
        Planet and atmosphere (default Betts' Earth and USSA 1976).

    Returns
    -------
    ndarray, shape (..., 6)
        Force residuals over the weight, then moment residuals over ``q_bar S L``.
    """
    params = params or RigidBodyParams(vehicle, betts_earth(), ussa1976())
    planet, atm = params.planet, params.atmosphere
    z = np.asarray(z, dtype=float)
    r = planet.radius + altitude
    g = planet.mu / r**2
    W = vehicle.mass * g
    lat = float(np.arccos(r_bar))
    shape = z.shape[:-1]
    s_, acc, ad, add, bd, bdd = (np.broadcast_to(np.asarray(v, dtype=float), shape) for v in
                                 (s, acceleration, *alpha_rates, *bank_rates))
    V = s_ * np.sqrt(g * r)
    alpha, bank = z[..., 0], z[..., 1]
    x = circle_state(r_bar, s_, altitude, alpha, bank, planet, alpha_rate=ad, bank_rate=bd)
    u = np.concatenate([z[..., 2:3] * W, z[..., 3:6]], axis=-1)
    xd = rigid_body_rates(0.0, x, u, params)
    ca, sa, zero = np.cos(alpha), np.sin(alpha), np.zeros(shape)
    vd_req = (acc[..., None] * np.stack([ca, zero, sa], axis=-1)
              + (V * ad)[..., None] * np.stack([-sa, zero, ca], axis=-1))
    zb = dcm_from_quaternion(x[..., 9:13])[..., :, 2]
    w_bn = np.stack([ca * bd, ad, sa * bd], axis=-1)
    w_bn_dot = np.stack([ca * bdd - sa * ad * bd, add, sa * bdd + ca * ad * bd], axis=-1)
    Omega = -V / (r * np.cos(lat))
    Omega_dot = -acc / (r * np.cos(lat))
    wd_req = Omega_dot[..., None] * zb - Omega[..., None] * np.cross(w_bn, zb) + w_bn_dot
    qbar = 0.5 * atm.density(altitude) * V**2
    f = (xd[..., 3:6] - vd_req) * vehicle.mass / W
    m = (xd[..., 6:9] - wd_req) @ vehicle.inertia.T / (
        qbar * vehicle.reference_area * vehicle.reference_length)[..., None]
    return np.concatenate([f, m], axis=-1)


def symmetric_unknowns(r_bar: float, bank_rates: tuple[ArrayLike, ArrayLike] = (0.0, 0.0)
                       ) -> tuple[list[int], list[int]]:
    """Indices of the trim unknowns and residual rows that are solved for.

    All six, or on the great circle (symmetric flight, no bank rate) ``alpha, T, delta_e``
    against the x and z forces and the pitching moment: the lateral equations then hold
    identically with bank 0 or 180 deg and zero lateral controls.
    """
    if r_bar == 1.0 and not np.any(np.asarray(bank_rates[0])) and \
            not np.any(np.asarray(bank_rates[1])):
        return [0, 2, 3], [0, 2, 4]
    return list(range(6)), list(range(6))
