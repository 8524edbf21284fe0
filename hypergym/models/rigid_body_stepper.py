r"""Nonlinear-fidelity stepping of the 6-DoF loops: the quaternion rigid body with RK4 (batched).

The minor-circle and entry envs' ``fidelity="nonlinear"`` mode. Each environment flies the
full 13-state rigid body of :func:`hypergym.flight.rigid_body.rigid_body_rates` (position,
body velocity, body rates, attitude quaternion), started on the nominal with the env's
perturbation added to its loop's local states, under the nominal control history plus the
env's command. The env reports the perturbation of the loop's local states
(:data:`~hypergym.models.minor_circle_plant.LOOPS`, ``rows``) from the nominal's,
:math:`\delta y = y(x) - y_0(t)` (the bank angle wrapped to :math:`(-\pi, \pi]`); the local
states outside the loop are free here, where the LTV loop holds them at their nominal (the
lateral loop's speed, angle of attack and pitch attitude; the longitudinal loop's sideslip,
roll and bank): the difference between the two modes is the model mismatch a controller sees.

The nominal as an exact solution
--------------------------------
The nominal of a plant (a minor circle's dynamic trim, or an entry's
:class:`~hypergym.models.entry_6dof.EntryNominal` lifted from a point-mass entry) is sampled,
and an entry's is not an exact solution of the 6-DoF model under its own control history (the
point mass and the control solve leave residuals). The equations flown are therefore

.. math::

    \dot x = f(x, u_0(t) + \delta u) + \big(\dot x_0(t) - f(x_0(t), u_0(t))\big),

with :math:`x_0` the cubic spline of the nominal's states and :math:`u_0` its control
history (both tabulated once at every RK4 stage time of the grid): :math:`x_0` solves them
exactly at :math:`\delta u = 0`, so an unperturbed env
stays on it (to the RK4 error), and their linearisation about it is the one the LTV model
makes (:func:`~hypergym.models.minor_circle.local_jacobian` of :math:`f` about the same
nominal). The added term does not depend on :math:`x`.

Integration
-----------
Classic RK4 with ``substeps`` equal sub-steps per control step, the fewest with
:math:`\rho h \le` :data:`MAX_PHASE`, where :math:`\rho` is the largest eigenvalue modulus of
the 8-state (longitudinal and lateral) model over the grid: there the RK4 amplitude error per
sub-step is :math:`(\rho h)^6/144 < 2\times10^{-10}` and the phase error
:math:`(\rho h)^5/120 < 3\times10^{-9}` rad. The quaternion constraint gain of
:class:`~hypergym.flight.rigid_body.RigidBodyParams` (1/s) times ``h`` stays below 1.

An episode also ends (terminated) when a local state outside the loop leaves the coupled
loop's divergence limits (:meth:`RigidBodyStepper.outside`): the free motion, which nothing
controls, has carried the flight away from the nominal. Gusts and domain randomisation are not
available in this mode (the envs refuse them by name).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicSpline

from hypergym.flight.rigid_body import RigidBodyParams, from_local, rigid_body_rates, to_local
from hypergym.flight.rk4 import rk4_step
from hypergym.models.discretize import EpisodeGrid
from hypergym.models.local_linearisation import wrap_angles

__all__ = ["MAX_PHASE", "RigidBodyStepper", "substeps_for"]

FloatArray = NDArray[np.float64]

MAX_PHASE = 0.05
"""Largest ``rho h`` of an RK4 sub-step (module notes)."""

def substeps_for(dt: float, rho: float) -> int:
    """RK4 sub-steps per control step ``dt`` (s) for the spectral radius ``rho`` (1/s)."""
    if not (math.isfinite(dt) and dt > 0 and math.isfinite(rho) and rho >= 0):
        raise ValueError(f"dt={dt!r} s must be positive and rho={rho!r} 1/s finite, >= 0")
    return max(1, math.ceil(dt * rho / MAX_PHASE - 1e-9))


@dataclass(frozen=True, eq=False)
class RigidBodyStepper:
    """Fixed-step RK4 of the 6-DoF equations on an episode grid, one env per row.

    Attributes
    ----------
    nominal : MinorCircleProfile or EntryNominal
        The nominal (``t``, ``states (n, 13)``, ``control_at``, ``vehicle``, ``planet``,
        ``atmosphere``).
    grid : EpisodeGrid
        The episode grid, within the nominal.
    rows : tuple of int
        The loop's states among the 12 local ones.
    columns : tuple of int
        The env's inputs among ``[T, delta_e, delta_a, delta_r]``, in order.
    substeps : int
        RK4 sub-steps per control step (:func:`substeps_for`).
    """

    nominal: Any
    grid: EpisodeGrid
    rows: tuple[int, ...]
    columns: tuple[int, ...]
    substeps: int
    _invalid: dict[str, NDArray[np.bool_]] = field(default_factory=dict, repr=False,
                                                   compare=False)

    @cached_property
    def params(self) -> RigidBodyParams:
        """The 6-DoF model's parameters (nominal vehicle, planet, atmosphere)."""
        n = self.nominal
        return RigidBodyParams(n.vehicle, n.planet, n.atmosphere)

    @cached_property
    def _spline(self) -> CubicSpline:
        n = self.nominal
        return CubicSpline(np.asarray(n.t, dtype=float), np.asarray(n.states, dtype=float),
                           axis=0)

    @cached_property
    def local_nominal(self) -> FloatArray:
        """The nominal's local states at the step boundaries, ``(n_steps + 1, 12)``."""
        x = np.asarray(self._spline(self.grid.boundaries))
        x[:, 9:13] /= np.linalg.norm(x[:, 9:13], axis=1, keepdims=True)
        return to_local(x, self.nominal.planet)

    @cached_property
    def _stages(self) -> tuple[FloatArray, FloatArray]:
        """Nominal control and added term (module notes) at every RK4 stage time.

        The stage times of the grid are its half sub-steps, ``t0 + j h / 2``, ``j = 0 ..
        2 substeps n_steps``: ``u_0 (., 4)`` and ``x_0' - f(x_0, u_0) (., 13)`` there.
        """
        g = self.grid
        half = g.dt / self.substeps / 2.0
        t = g.t0 + half * np.arange(2 * self.substeps * g.n_steps + 1)
        t = np.minimum(t, g.boundaries[-1])
        x0 = np.asarray(self._spline(t))
        u0 = np.asarray(self.nominal.control_at(t))
        f0 = rigid_body_rates(0.0, x0, u0, self.params)
        return u0, np.asarray(self._spline(t, 1)) - f0

    def initial(self, x0: FloatArray, k: Any = 0) -> FloatArray:
        """States ``(N, 13)`` with the loop perturbations ``x0 (N, n)`` at boundaries ``k``.

        ``k`` is an int (default the grid's start) or one index per row.
        """
        x0 = np.asarray(x0, dtype=float)
        kk = np.broadcast_to(np.asarray(k, dtype=np.intp), (x0.shape[0],))
        y = self.local_nominal[kk]
        y[:, list(self.rows)] += x0
        return np.asarray(from_local(y, self.nominal.planet))

    def _local_perturbation(self, X: FloatArray, k: NDArray[np.intp]) -> FloatArray:
        """The eight local perturbations ``(N, 8)`` of states ``X`` (bank wrapped)."""
        return np.asarray(wrap_angles(to_local(X, self.nominal.planet)
                                      - self.local_nominal[k])[:, :8])

    def perturbation(self, X: FloatArray, k: NDArray[np.intp]) -> FloatArray:
        """The loop perturbations ``(N, n)`` of states ``X (N, 13)`` at boundaries ``k``."""
        return np.asarray(self._local_perturbation(X, k)[:, list(self.rows)])

    def perturbation_and_outside(self, X: FloatArray, k: NDArray[np.intp], limits: FloatArray
                                 ) -> tuple[FloatArray, NDArray[np.bool_]]:
        """:meth:`perturbation` and :meth:`outside` from one conversion to local states."""
        dy = self._local_perturbation(X, k)
        return np.asarray(dy[:, list(self.rows)]), self._outside(dy, limits)

    def outside(self, X: FloatArray, k: NDArray[np.intp], limits: FloatArray
                ) -> NDArray[np.bool_]:
        """Whether a local state outside the loop is beyond its limit, per row of ``X``.

        ``limits (8,)`` (SI) are those of ``[du, d_alpha, dq, d_theta, d_beta, dp, dr,
        d_phi]``; the loop's own states are the env's to check. A lateral loop flown on the
        6-DoF leaves the longitudinal motion free (and the other way round): nothing holds
        it, and along a whole entry its slow modes carry it far from the nominal, where the
        LTV model of the loop no longer describes the flight. A NaN state is outside, and so
        is a row that the last :meth:`step` could not evaluate (there it stopped).
        """
        return self._outside(self._local_perturbation(X, k), limits)

    def _outside(self, dy: FloatArray, limits: FloatArray) -> NDArray[np.bool_]:
        free = [i for i in range(8) if i not in self.rows]
        out = ~np.all(np.abs(dy[:, free]) <= np.asarray(limits)[free], axis=1)
        invalid = self._invalid.get("last")
        if invalid is not None and invalid.shape == out.shape:
            out |= invalid
        return np.asarray(out)

    def step(self, X: FloatArray, k: NDArray[np.intp], u: FloatArray,
             w: FloatArray | None = None) -> FloatArray:
        """Advance states ``X (N, 13)`` from boundaries ``k`` by one control step.

        ``u (N, m)`` is the command perturbation (SI), held over the step; ``w`` must be None
        (no gusts in this mode).
        """
        if w is not None:
            raise ValueError("gusts are not available with fidelity='nonlinear' on the 6-DoF")
        U = np.zeros((X.shape[0], 4))
        U[:, list(self.columns)] = u
        u0, added = self._stages
        h = self.grid.dt / self.substeps
        half = 0.5 * h

        invalid = np.zeros(X.shape[0], dtype=bool)

        def f(j: FloatArray, y: FloatArray) -> FloatArray:
            # time in half sub-steps (exact integers, the stage table's index); the rates
            # per half sub-step
            i = j.astype(np.intp)
            d = self._rates(y, u0[i] + U, invalid)
            d += added[i]
            d *= half
            d[invalid] = 0.0
            return d

        j = (2 * self.substeps) * np.asarray(k, dtype=np.float64)
        for _ in range(self.substeps):
            X = rk4_step(f, j, X, 2.0)
            j = j + 2.0
        self._invalid["last"] = invalid
        return X

    def _rates(self, y: FloatArray, u: FloatArray, invalid: NDArray[np.bool_]) -> FloatArray:
        """:func:`rigid_body_rates` of the rows ``y (N, 13)`` under controls ``u (N, 4)``.

        A row outside the vehicle model's domain (its aerodynamic tables, say, past a
        divergence) is marked ``invalid``, with rate zero.
        """
        try:
            return rigid_body_rates(0.0, y, u, self.params)
        except ValueError:
            out = np.zeros_like(y)
            for r in range(y.shape[0]):  # the bad rows alone, each as a batch of one
                try:
                    out[r] = rigid_body_rates(0.0, y[r:r + 1], u[r:r + 1], self.params)[0]
                except ValueError:
                    invalid[r] = True
            return out
