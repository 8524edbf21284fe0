"""Nonlinear-fidelity stepping: the planar equations with a fixed-step RK4 (batched).

The state of each environment is the full planar state ``[V, gamma, r, alpha, q]`` of
:func:`hypergym.models.planar_pitch_rates`, started on the nominal with the perturbation
added to ``alpha`` and ``q``, and flown under the same trim moment history that keeps the
nominal an exact solution. The environment reports ``d_alpha = alpha - alpha_0(t)`` and
``d_q = q - q_0(t)``, the perturbation relative to the nominal of the profile. Speed, radius
and flight-path angle are free here, where the LTV model holds them at their nominal: the
difference between the two modes is the model mismatch a controller sees.

Integration. Classic RK4 with :data:`MAX_SUBSTEP` = 0.05 s sub-steps (``ceil(dt / 0.05)`` per
control step, two at the default ``dt = 0.1 s``): the shortest short-period along the Shuttle
entry is about 6 s (``omega <= 1.02 rad/s``), so ``omega h <= 0.05``, where the RK4 amplitude
error per step is ``(omega h)^6 / 144 < 1e-10`` and the phase error ``(omega h)^5 / 120 <
3e-9`` rad; the other modes (phugoid, lift damping ``Z < 0.1 /s``) are slower.

Gusts enter as the same additive rates as in the LTV model (``E(t) w`` of
:class:`~hypergym.models.pitch_plant.PitchPlant` at the nominal parameters, frozen at the step
midpoint), a first-order model of the gust that is adequate for gust angles of attack of about
0.1 deg. Domain randomisation is not available in this mode.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hypergym.flight.rk4 import rk4_step
from hypergym.models.planar import PlanarTrim, planar_pitch_rates
from hypergym.trajectories import EntryProfile

__all__ = ["MAX_SUBSTEP", "PlanarStepper", "planar_stepper"]

FloatArray = NDArray[np.float64]

MAX_SUBSTEP = 0.05
"""Largest RK4 sub-step of the nonlinear mode (s)."""


@dataclass(frozen=True, eq=False)
class PlanarStepper:
    """Fixed-step RK4 of the planar equations on an episode grid.

    Attributes
    ----------
    trim : PlanarTrim
        Nominal histories.
    t : ndarray, shape (n_steps + 1,)
        Step boundaries (s).
    nominal : ndarray, shape (2, n_steps + 1)
        ``alpha_0`` (rad) and ``q_0`` (rad/s) at the boundaries.
    substeps : int
        RK4 sub-steps per control step.
    """

    trim: PlanarTrim
    t: FloatArray
    nominal: FloatArray
    substeps: int

    def initial(self, d_alpha: FloatArray, d_q: FloatArray, k: Any = 0) -> FloatArray:
        """Planar states ``(5, n)`` with the given perturbations at step boundaries ``k``.

        ``k`` is an int (default the grid's start) or one index per state.
        """
        if np.ndim(k) == 0:
            x = np.repeat(self.trim.states0(float(self.t[int(k)]))[:, None], np.size(d_alpha),
                          axis=1)
        else:
            x = np.stack([self.trim.states0(float(self.t[int(ki)])) for ki in k], axis=1)
        x[3] += d_alpha
        x[4] += d_q
        return x

    def perturbation(self, x: FloatArray, k: Any) -> tuple[FloatArray, FloatArray]:
        """``(d_alpha, d_q)`` of planar states ``x`` at step boundaries ``k``."""
        return x[3] - self.nominal[0, k], x[4] - self.nominal[1, k]

    def step(self, x: FloatArray, k: Any, delta_e: Any, rates: Any = None) -> FloatArray:
        """Advance planar states ``x`` (5, n) from boundaries ``k`` by one control step.

        Parameters
        ----------
        x : ndarray, shape (5, n)
            Planar states.
        k : int or ndarray of int
            Step index of each state.
        delta_e : float or ndarray
            Elevon deflection from trim (rad), held.
        rates : tuple of 2, optional
            Additive ``(d alpha / dt, d q / dt)`` disturbance rates (rad/s, rad/s^2), held.
        """
        h = (self.t[1] - self.t[0]) / self.substeps
        t = np.asarray(self.t[k], dtype=float)
        extra = None
        if rates is not None:
            extra = np.zeros_like(x)
            extra[3], extra[4] = rates

        def f(tt: Any, y: FloatArray) -> FloatArray:
            d = planar_pitch_rates(tt, y, delta_e, self.trim)
            return d if extra is None else d + extra

        for i in range(self.substeps):
            x = rk4_step(f, t + i * h, x, h)
        return x


@lru_cache(maxsize=8)
def planar_stepper(profile: EntryProfile, t: tuple[float, float, int]) -> PlanarStepper:
    """Build the stepper for ``profile`` on the grid ``t = (t0, dt, n_steps)`` (cached)."""
    t0, dt, n_steps = t
    trim = PlanarTrim(profile)
    grid = np.asarray(t0 + dt * np.arange(n_steps + 1), dtype=np.float64)
    nominal = np.stack([trim.alpha0(grid), trim.q0_spline(grid)])
    return PlanarStepper(trim=trim, t=grid, nominal=nominal,
                         substeps=max(1, math.ceil(dt / MAX_SUBSTEP - 1e-9)))
