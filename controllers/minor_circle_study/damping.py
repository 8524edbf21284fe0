"""Spurious damping of a fixed-step RK4 against DOP853 on one mode."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from controllers.minor_circle_study.model import (
    MODES,
    WINDOW,
    CircleModel,
    FloatArray,
)
from hypergym.flight.rk4 import rk4_step

__all__ = ["rk4_fixed_step", "spurious_damping"]


def rk4_fixed_step(f: Callable[[float, FloatArray], FloatArray], x0: FloatArray, h: float,
                   n_steps: int) -> FloatArray:
    """Classical RK4 with a fixed step ``h``: states at ``0, h, ..., n_steps h``, (n+1, m)."""
    x = np.asarray(x0, dtype=float)
    out = np.empty((n_steps + 1, x.size))
    out[0] = x
    t = 0.0
    for i in range(n_steps):
        x = rk4_step(f, t, x, h)
        t += h
        out[i + 1] = x
    return out


def _modal_amplitude(A: FloatArray, X: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``|w^T x|`` on the eigenvalue of largest ``Im`` and that eigenvalue, per sample."""
    lam, V = np.linalg.eig(A)
    j = np.argmax(lam.imag, axis=1)
    W = np.linalg.inv(V)
    w = W[np.arange(len(A)), j, :]
    return np.abs(np.einsum("ir,ir->i", w, X)), lam[np.arange(len(A)), j]


def spurious_damping(model: CircleModel, mode: str = "dutch roll", *,
                     steps_per_period: Iterable[float] = (40.0, 8.0, 4.0),
                     window: float = WINDOW) -> dict[str, Any]:
    """Fixed-step RK4 against the exact (DOP853) response of one mode (R fig. 39).

    The step is ``h = T_0 / steps_per_period`` (``T_0``: the mode's period at ``t* = 0``).
    The envelope is the modal amplitude ``|w_j^T x|`` (left eigenvector of the mode), so
    ``ratio = |w^T x_RK4| / |w^T x_exact|`` at the window's end is the spurious damping.
    ``predicted`` is the frozen-clock amplification error ``prod |R(k h)| / |exp(k h)|``
    with ``R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24``; ``phase_lag_cycles`` the phase the
    RK4 solution has lost, from ``arg R(k h) - Im(k h)``.

    Returns
    -------
    dict
        ``mode``, ``r_bar``, ``eps``, ``period0``, and ``runs``: per step ``h``,
        ``omega_h`` (``|Im k_0| h``), ``t_star``, ``exact``, ``rk4`` (output state),
        ``ratio``, ``predicted``, ``phase_lag_cycles``.
    """
    block, out, _ = MODES[mode]
    t_end = min(float(window), model.t_star_end)
    lam0, V0 = np.linalg.eig(model.matrices(block, np.zeros(1))[0])
    j0 = int(np.argmax(lam0.imag))
    x0 = np.asarray((V0[:, j0] / V0[out, j0]).real, dtype=float)
    period0 = 2 * np.pi / float(lam0[j0].imag)
    f = model.rhs(block)
    runs = []
    for spp in steps_per_period:
        h = period0 / float(spp)
        n = int(t_end // h)
        t = h * np.arange(n + 1)
        coarse = rk4_fixed_step(f, x0, h, n)
        exact = solve_ivp(f, (0.0, float(t[-1])), x0, method="DOP853", rtol=1e-10,
                          atol=1e-13, t_eval=t).y.T
        A = model.matrices(block, t)
        a_rk, k = _modal_amplitude(A, coarse)
        a_ex, _ = _modal_amplitude(A, exact)
        z = k[:-1] * h
        R = 1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24
        runs.append({"steps_per_period": float(spp), "h": float(h),
                     "omega_h": float(lam0[j0].imag * h), "t_star": t,
                     "exact": exact[:, out], "rk4": coarse[:, out],
                     "ratio": float(a_rk[-1] / a_ex[-1]),
                     "predicted": float(np.exp(np.sum(np.log(np.abs(R)) - z.real))),
                     "phase_lag_cycles": float(np.sum(z.imag - np.angle(R))) / (2 * np.pi)})
    return {"mode": mode, "r_bar": model.r_bar, "eps": model.eps, "period0": period0,
            "t_star_end": float(t_end), "runs": runs}
