r"""LTV longitudinal and lateral models along the accelerating minor-circle program (R 2.3.2).

The model is in two modules, re-exported here: the central-difference Jacobians of the 6-DoF
local-coordinate dynamics (:func:`local_jacobian`, :data:`STEP_SCALE`, :func:`wrap_angles`) in
:mod:`hypergym.models.local_linearisation`, and the LTV model along a profile
(:class:`MinorCircleLTV`, :func:`minor_circle_ltv`, its blocks and coupling) in
:mod:`hypergym.models.minor_circle_model`. This module holds the independent check of that
model against the nonlinear 6-DoF model.

Independent check
-----------------
:func:`linearisation_check` flies the nonlinear 6-DoF model twice from the nominal, once with a
perturbed start, under the same trim control history, in one fixed-step RK4 system together
with the linear model whose ``A`` is the Jacobian at the nominal actually flown (at every RK4
stage), so that the integration errors of the difference and of the linear model cancel to
first order. The relative difference must shrink in proportion to the perturbation. The same
run also integrates the delivered profile model (``A`` splined over the profile grid); with
the dynamic nominal of :func:`~hypergym.trajectories.minor_circle_profile`, which the 6-DoF
model follows, it does as well down to the spline error of ``A`` (quasi-steady trims would
add the nominal's drift from them).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline

from hypergym.atmosphere import Atmosphere
from hypergym.flight.planet import Planet
from hypergym.flight.rigid_body import (
    RigidBodyParams,
    from_local,
    local_rates,
    rigid_body_rates,
    to_local,
)
from hypergym.flight.rk4 import rk4_step
from hypergym.models.local_linearisation import STEP_SCALE, _steps, local_jacobian, wrap_angles
from hypergym.models.minor_circle_model import (
    LATERAL,
    LONGITUDINAL,
    MinorCircleLTV,
    check_times,
    minor_circle_ltv,
)
from hypergym.trajectories.minor_circle import MinorCircleProfile
from hypergym.vehicles.six_dof import SixDoFVehicle

__all__ = [
    "LATERAL",
    "LONGITUDINAL",
    "STEP_SCALE",
    "LinearisationCheck",
    "MinorCircleLTV",
    "Nominal6DoF",
    "check_times",
    "linearisation_check",
    "local_jacobian",
    "minor_circle_ltv",
    "wrap_angles",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class LinearisationCheck:
    """Result of :func:`linearisation_check`.

    Parameters
    ----------
    t : ndarray, shape (m,)
        Times (s).
    sizes : ndarray, shape (k,)
        Perturbation sizes.
    nonlinear, linear, profile_model : ndarray, shape (k, m, 12)
        Perturbation histories: nonlinear difference, linear model about the flown nominal,
        and the profile's LTV model.
    relative_error, relative_error_long, relative_error_lat : ndarray, shape (k,)
        ``max_t |D (linear - nonlinear)| / max_t |D nonlinear|`` over the 8 block states, the
        longitudinal and the lateral ones (``D``: nondimensional scaling of
        :attr:`MinorCircleLTV.scaled_A8`).
    profile_model_error : ndarray, shape (k,)
        The same for the profile model.
    """

    t: FloatArray
    sizes: FloatArray
    nonlinear: FloatArray
    linear: FloatArray
    profile_model: FloatArray
    relative_error: FloatArray
    relative_error_long: FloatArray
    relative_error_lat: FloatArray
    profile_model_error: FloatArray

    @property
    def order(self) -> float:
        """Slope of ``log(relative_error)`` against ``log(size)`` (1 = linear shrinking)."""
        slope = np.polyfit(np.log(self.sizes), np.log(self.relative_error), 1)[0]
        return float(slope)


class Nominal6DoF(Protocol):
    """A nominal of the 6-DoF model that :func:`linearisation_check` can fly.

    A :class:`~hypergym.trajectories.MinorCircleProfile`, or an entry's
    :class:`~hypergym.models.entry_6dof.EntryNominal`.
    """

    @property
    def t(self) -> FloatArray: ...  # noqa: D102

    @property
    def states(self) -> FloatArray: ...  # noqa: D102

    @property
    def vehicle(self) -> SixDoFVehicle: ...  # noqa: D102

    @property
    def planet(self) -> Planet: ...  # noqa: D102

    @property
    def atmosphere(self) -> Atmosphere: ...  # noqa: D102

    def control_at(self, t: ArrayLike) -> FloatArray: ...  # noqa: D102


class _StateMatrices(Protocol):
    @property
    def A(self) -> FloatArray: ...


def linearisation_check(profile: Nominal6DoF, *, start_index: int = 0,
                        duration: float = 2.0, dt: float = 0.005,
                        sizes: ArrayLike = (1e-3, 1e-4),
                        direction: ArrayLike | None = None,
                        ltv: _StateMatrices | None = None) -> LinearisationCheck:
    """Linear against nonlinear perturbation responses (see the module notes).

    Parameters
    ----------
    profile : MinorCircleProfile or EntryNominal
        The nominal; the runs start at ``profile.t[start_index]`` from its state there.
    duration, dt : float
        Length and fixed RK4 step (s).
    sizes : array_like
        Perturbation sizes multiplying ``direction``.
    direction : array_like, shape (12,), optional
        Perturbation direction in the nondimensional local states (``u/V``, angles, rates
        times ``L/(2V)``; heading and position entries in rad and m); default
        ``delta u/V = delta alpha = delta beta = 1``, ``delta p_hat = 0.1``.
    ltv : MinorCircleLTV or EntryLTV, optional
        The profile's LTV model (computed if not given, for a minor-circle profile only).

    Returns
    -------
    LinearisationCheck
    """
    params = RigidBodyParams(profile.vehicle, profile.planet, profile.atmosphere)
    if ltv is None:
        if not isinstance(profile, MinorCircleProfile):
            raise ValueError("pass the nominal's LTV model as ltv= (it is computed here for "
                             "a MinorCircleProfile only)")
        ltv = minor_circle_ltv(profile)
    A_spline = CubicSpline(profile.t, ltv.A, axis=0)
    sizes = np.asarray(sizes, dtype=float)
    t0 = float(profile.t[start_index])
    x0 = profile.states[start_index]
    y0 = to_local(x0, profile.planet)
    V0 = y0[0]
    f0 = profile.vehicle.reference_length / (2 * V0)
    if direction is None:
        d = np.zeros(12)
        d[[0, 1, 4]] = 1.0
        d[5] = 0.1
    else:
        d = np.asarray(direction, dtype=float)
    unscale = np.array([V0, 1, 1 / f0, 1, 1, 1 / f0, 1 / f0, 1, 1, 1, 1, 1])
    n_steps = round(duration / dt)
    if t0 + n_steps * dt > profile.t[-1] * (1 + 1e-12):
        raise ValueError(f"the run [{t0:.4g}, {t0 + n_steps * dt:.4g}] s leaves the profile, "
                         f"which ends at {profile.t[-1]:.4g} s")
    k = sizes.size
    hist = np.zeros((3, k, n_steps + 1, 12))
    for ik, size in enumerate(sizes):
        dy0 = size * d * unscale
        X = np.concatenate([x0, from_local(y0 + dy0, profile.planet), dy0, dy0])

        def rhs(t: float, X: FloatArray) -> FloatArray:
            xn, xp, dl, dp = X[:13], X[13:26], X[26:38], X[38:50]
            u = profile.control_at(t)
            yn = to_local(xn, profile.planet)
            hy, _ = _steps(yn[None], params)
            Y = np.concatenate([yn + hy[0] * np.eye(12), yn - hy[0] * np.eye(12)])
            xs = np.concatenate([xn[None], xp[None], from_local(Y, profile.planet)])
            xd = rigid_body_rates(t, xs, u, params)
            F = local_rates(xs[2:], xd[2:], profile.planet)
            A = ((F[:12] - F[12:]) / (2 * hy[0][:, None])).T
            return np.concatenate([xd[0], xd[1], A @ dl, A_spline(t) @ dp])

        t = t0
        for n in range(n_steps + 1):
            yn = to_local(X[:13], profile.planet)
            hist[0, ik, n] = wrap_angles(to_local(X[13:26], profile.planet) - yn)
            hist[1, ik, n] = X[26:38]
            hist[2, ik, n] = X[38:50]
            if n == n_steps:
                break
            X = rk4_step(rhs, t, X, dt)
            t += dt
    scale = 1 / unscale[:8]

    def rel(a: FloatArray, b: FloatArray, idx: slice) -> FloatArray:
        num = np.linalg.norm((a - b)[..., idx] * scale[idx], axis=-1).max(axis=-1)
        den = np.linalg.norm(b[..., idx] * scale[idx], axis=-1).max(axis=-1)
        return np.asarray(num / den)

    nl, li, pm = hist
    return LinearisationCheck(
        np.asarray(t0 + dt * np.arange(n_steps + 1), dtype=float), sizes, nl, li, pm,
        rel(li, nl, slice(0, 8)), rel(li, nl, slice(0, 4)), rel(li, nl, slice(4, 8)),
        rel(pm, nl, slice(0, 8)))
