r"""Central-difference Jacobians of the 6-DoF dynamics in local coordinates, and their steps.

The LTV models (:mod:`hypergym.models.minor_circle_model`,
:mod:`hypergym.models.minor_circle_parts`, :mod:`hypergym.models.entry_6dof`) and the
linearisation check (:mod:`hypergym.models.minor_circle`) take their Jacobians here;
:mod:`hypergym.models.minor_circle` re-exports the names.

Linearisation
-------------
The 6-DoF model of :mod:`hypergym.flight.rigid_body`, written in local coordinates
``y = [V, alpha, q, theta, beta, p, r, phi, psi, h, lat, lon]``
(:func:`~hypergym.flight.rigid_body.local_dynamics`), is differentiated by central differences
about the trimmed nominal of a :class:`~hypergym.trajectories.MinorCircleProfile`:

.. math::

    \delta\dot y = A(t)\,\delta y + B(t)\,\delta u, \qquad
    \delta u = [\delta T, \delta\delta_e, \delta\delta_a, \delta\delta_r].

Steps (:data:`STEP_SCALE`): ``1e-5 V`` for speed, ``1e-6 rad`` for angles, ``1e-6 (2V/L)``
for body rates (``Delta q_hat = 1e-6``), 0.07 m for altitude (``1e-5`` of the density scale
height), ``1e-7 rad`` for latitude and longitude (0.6 m), ``1e-4 W`` for thrust and
``1e-6 rad`` for deflections. The model's coefficients vary on scales of about 0.1 rad (face
incidences), the speed, ``2V/L`` and the scale height, so the truncation error of the
differences is about ``(1e-5)^2`` relative and the round-off about ``1e-16 / 1e-5``:
:func:`local_jacobian` with doubled or halved steps agrees to 1e-8 to 1e-7 of each row's
largest entry in the 8 x 8 block (tests); the position rows carry round-off of order
1e-12 1/s.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hypergym.flight.rigid_body import RigidBodyParams, local_dynamics

__all__ = ["STEP_SCALE", "local_jacobian", "wrap_angles"]

FloatArray = NDArray[np.float64]

STEP_SCALE = {"speed": 1e-5, "angle": 1e-6, "rate_hat": 1e-6, "altitude": 0.07,
              "position": 1e-7, "thrust_weights": 1e-4, "deflection": 1e-6}
"""Central-difference steps (see the module notes)."""
_ANGLES = (7, 8, 11)  # phi, psi, lon: differences are wrapped


def _steps(y: FloatArray, params: RigidBodyParams) -> tuple[FloatArray, FloatArray]:
    V = y[..., 0]
    L = params.vehicle.reference_length
    k = STEP_SCALE
    rate = k["rate_hat"] * 2 * V / L
    ang = np.full_like(V, k["angle"])
    hy = np.stack([k["speed"] * V, ang, rate, ang, ang, rate, rate, ang, ang,
                   np.full_like(V, k["altitude"]), np.full_like(V, k["position"]),
                   np.full_like(V, k["position"])], axis=-1)
    d = np.full_like(V, k["deflection"])
    hu = np.stack([np.full_like(V, k["thrust_weights"] * params.vehicle.weight), d, d, d],
                  axis=-1)
    return hy, hu


def local_jacobian(y: ArrayLike, u: ArrayLike, params: RigidBodyParams,
                   step_factor: float = 1.0) -> tuple[FloatArray, FloatArray]:
    """``A = dF/dy`` and ``B = dF/du`` of the local-coordinate dynamics, batched over points.

    Parameters
    ----------
    y : array_like, shape (n, 12)
        Local states (``LOCAL_STATE_NAMES``).
    u : array_like, shape (n, 4)
        Controls ``[T, delta_e, delta_a, delta_r]`` (N, rad).
    params : RigidBodyParams
        Model parameters.
    step_factor : float
        Multiplies every step (for step-size checks).

    Returns
    -------
    A : ndarray, shape (n, 12, 12)
    B : ndarray, shape (n, 12, 4)
        Per second (SI).
    """
    y = np.atleast_2d(np.asarray(y, dtype=float))
    u = np.atleast_2d(np.asarray(u, dtype=float))
    n = y.shape[0]
    hy, hu = _steps(y, params)
    hy, hu = hy * step_factor, hu * step_factor
    ey, eu = np.eye(12), np.eye(4)
    Y = np.concatenate([y[:, None] + hy[:, :, None] * ey, y[:, None] - hy[:, :, None] * ey,
                        np.repeat(y[:, None], 8, axis=1)], axis=1)
    U = np.concatenate([np.repeat(u[:, None], 24, axis=1),
                        u[:, None] + hu[:, :, None] * eu, u[:, None] - hu[:, :, None] * eu],
                       axis=1)
    F = local_dynamics(Y.reshape(-1, 12), U.reshape(-1, 4), params).reshape(n, 32, 12)
    A = ((F[:, :12] - F[:, 12:24]) / (2 * hy[:, :, None])).transpose(0, 2, 1)
    B = ((F[:, 24:28] - F[:, 28:32]) / (2 * hu[:, :, None])).transpose(0, 2, 1)
    return A, B


def wrap_angles(dy: FloatArray) -> FloatArray:
    """Differences of local states ``(..., 12)`` with phi, psi and lon wrapped to (-pi, pi]."""
    out = dy.copy()
    for i in _ANGLES:
        out[..., i] = np.angle(np.exp(1j * dy[..., i]))
    return out
