r"""Finite-horizon time-varying LQR: the optimum every other design is measured against.

For the sampled plant ``x_{k+1} = Phi_k x_k + Gamma_k u_k`` (exact zero-order hold of
``x' = A(t) x + B(t) u``) and the cost

.. math::

    J = \sum_{k=0}^{N-1} \Delta t\,(x_k^T Q x_k + u_k^T R u_k) + x_N^T Q_f x_N ,

the optimal law is ``u_k = -K_k x_k`` with the backward Riccati recursion

.. math::

    K_k = (R\Delta t + \Gamma_k^T P_{k+1}\Gamma_k)^{-1}\Gamma_k^T P_{k+1}\Phi_k, \qquad
    P_k = Q\Delta t + \Phi_k^T P_{k+1}(\Phi_k - \Gamma_k K_k), \qquad P_N = Q_f,

and the optimal cost from ``x_0`` is ``x_0^T P_0 x_0``. This is exact for the sampled
system, hence the lower bound for any controller acting on it with held inputs.
:func:`continuous_tvlqr` integrates the continuous Riccati equation
``-P' = A^T P + P A - P B R^{-1} B^T P + Q`` backwards with ``solve_ivp`` for analysis of the
continuous plant.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import solve_ivp

from controllers.gms.clock import FloatArray

__all__ = ["TVLQRSolution", "continuous_tvlqr", "discrete_tvlqr"]



@dataclass(frozen=True)
class TVLQRSolution:
    """Gains and cost-to-go of a finite-horizon LQR.

    Attributes
    ----------
    t : ndarray, shape (N + 1,)
        Times (s) of the samples ``k = 0..N``.
    K : ndarray, shape (N, m, n)
        Feedback gains, ``u_k = -K_k x_k``.
    P : ndarray, shape (N + 1, n, n)
        Cost-to-go matrices.
    """

    t: FloatArray
    K: FloatArray
    P: FloatArray

    def cost(self, x0: ArrayLike) -> float:
        """Optimal cost from ``x0`` at ``t[0]``."""
        x = np.asarray(x0, dtype=float)
        return float(x @ self.P[0] @ x)

    @cached_property
    def _uniform_step(self) -> float | None:
        h = np.diff(self.t)
        return float(h[0]) if np.allclose(h, h[0], rtol=1e-9, atol=0.0) else None

    def step_index(self, t: float | ArrayLike) -> Any:
        """Index of the step containing time ``t`` (s): an int, or ``(N,)`` ints for ``(N,)``.

        Times before the first step give 0, times after the last give the last step.
        """
        n = self.K.shape[0]
        h = self._uniform_step
        if np.ndim(t) == 0:
            tf = float(t)  # type: ignore[arg-type]
            if h is not None:
                k = int((tf - float(self.t[0])) / h + 1e-9)
            else:
                k = int(np.searchsorted(self.t, tf + 1e-9, side="right")) - 1
            return min(max(k, 0), n - 1)
        tt = np.asarray(t, dtype=float)
        if h is not None:  # truncation toward zero, as int() does
            ks = np.trunc((tt - float(self.t[0])) / h + 1e-9).astype(np.intp)
        else:
            ks = np.searchsorted(self.t, tt + 1e-9, side="right") - 1
        return np.clip(ks, 0, n - 1)

    def gain_at(self, t: float | ArrayLike) -> FloatArray:
        """Gain of the step containing time ``t`` (s) (zero-order hold).

        A scalar ``t`` gives ``(m, n)``; an array of times ``(N,)`` gives ``(N, m, n)``, each
        row what the scalar call gives.
        """
        return self.K[self.step_index(t)]


def _check_weights(Q: ArrayLike, R: ArrayLike, n: int, m: int) -> tuple[FloatArray, FloatArray]:
    Qa, Ra = np.atleast_2d(np.asarray(Q, dtype=float)), np.atleast_2d(np.asarray(R, dtype=float))
    if Qa.shape != (n, n) or Ra.shape != (m, m):
        raise ValueError(f"Q must be ({n}, {n}) and R ({m}, {m}); got {Qa.shape}, {Ra.shape}")
    if np.any(np.linalg.eigvalsh(0.5 * (Qa + Qa.T)) < -1e-12):
        raise ValueError("Q must be symmetric positive semi-definite")
    if np.any(np.linalg.eigvalsh(0.5 * (Ra + Ra.T)) <= 0):
        raise ValueError("R must be symmetric positive definite")
    return Qa, Ra


def discrete_tvlqr(Phi: ArrayLike, Gamma: ArrayLike, Q: ArrayLike, R: ArrayLike, dt: float,
                   Q_f: ArrayLike | None = None, t0: float = 0.0) -> TVLQRSolution:
    """Backward Riccati recursion for the sampled LTV plant.

    Parameters
    ----------
    Phi : array_like, shape (N, n, n)
        State transition over each step.
    Gamma : array_like, shape (N, n, m)
        Input matrix over each step (held input).
    Q, R : array_like
        Continuous-time weights; the step cost is ``dt (x'Qx + u'Ru)``.
    dt : float
        Step (s).
    Q_f : array_like, optional
        Terminal weight, default zero.
    t0 : float
        Time (s) of the first sample.

    Returns
    -------
    TVLQRSolution
    """
    Ph, Ga = np.asarray(Phi, dtype=float), np.asarray(Gamma, dtype=float)
    if Ph.ndim != 3 or Ga.ndim != 3 or Ph.shape[0] != Ga.shape[0] or Ph.shape[1] != Ph.shape[2]:
        raise ValueError(f"Phi must be (N, n, n) and Gamma (N, n, m); got {Ph.shape}, {Ga.shape}")
    if not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt={dt!r} s must be positive")
    N, n, _ = Ph.shape
    m = Ga.shape[2]
    Qa, Ra = _check_weights(Q, R, n, m)
    P = np.zeros((N + 1, n, n))
    P[N] = np.zeros((n, n)) if Q_f is None else np.asarray(Q_f, dtype=float)
    K = np.zeros((N, m, n))
    if n == 2 and m == 1:
        _riccati_2x1(Ph, Ga[:, :, 0], Qa * dt, float(Ra[0, 0]) * dt, P, K)
        return TVLQRSolution(t0 + dt * np.arange(N + 1), K, P)
    for k in range(N - 1, -1, -1):
        Pn, F, G = P[k + 1], Ph[k], Ga[k]
        K[k] = np.linalg.solve(Ra * dt + G.T @ Pn @ G, G.T @ Pn @ F)
        Pk = Qa * dt + F.T @ Pn @ (F - G @ K[k])
        P[k] = 0.5 * (Pk + Pk.T)
    return TVLQRSolution(t0 + dt * np.arange(N + 1), K, P)


def _riccati_2x1(Ph: FloatArray, G: FloatArray, Qd: FloatArray, r: float, P: FloatArray,
                 K: FloatArray) -> None:
    """The recursion of :func:`discrete_tvlqr` for two states and one input, in floats.

    The same arithmetic as the general loop without the small-matrix overhead (about 30x
    faster on the environments' 11,100-step horizons); ``P`` and ``K`` are filled in place.
    """
    q11, q12, q22 = float(Qd[0, 0]), float(0.5 * (Qd[0, 1] + Qd[1, 0])), float(Qd[1, 1])
    p11, p12, p22 = float(P[-1, 0, 0]), float(P[-1, 0, 1]), float(P[-1, 1, 1])
    Phl, Gl = Ph.tolist(), G.tolist()
    for k in range(len(Phl) - 1, -1, -1):
        (f11, f12), (f21, f22) = Phl[k]
        g1, g2 = Gl[k]
        # P G, G'P G, G'P F
        pg1, pg2 = p11 * g1 + p12 * g2, p12 * g1 + p22 * g2
        gpg = g1 * pg1 + g2 * pg2
        gpf1, gpf2 = pg1 * f11 + pg2 * f21, pg1 * f12 + pg2 * f22
        s = r + gpg
        k1, k2 = gpf1 / s, gpf2 / s
        # P_k = Qd + F'P (F - G K)
        a11, a12 = f11 - g1 * k1, f12 - g1 * k2
        a21, a22 = f21 - g2 * k1, f22 - g2 * k2
        b11, b12 = p11 * a11 + p12 * a21, p11 * a12 + p12 * a22
        b21, b22 = p12 * a11 + p22 * a21, p12 * a12 + p22 * a22
        n11 = q11 + f11 * b11 + f21 * b21
        n12 = q12 + f11 * b12 + f21 * b22
        n21 = q12 + f12 * b11 + f22 * b21
        n22 = q22 + f12 * b12 + f22 * b22
        p11, p12, p22 = n11, 0.5 * (n12 + n21), n22
        K[k, 0, 0], K[k, 0, 1] = k1, k2
        P[k, 0, 0], P[k, 0, 1], P[k, 1, 0], P[k, 1, 1] = p11, p12, p12, p22


def continuous_tvlqr(A: Callable[[float], FloatArray], B: Callable[[float], FloatArray],
                     Q: ArrayLike, R: ArrayLike, t: ArrayLike,
                     Q_f: ArrayLike | None = None, rtol: float = 1e-9) -> TVLQRSolution:
    """Integrate the continuous Riccati equation backwards over the times ``t``.

    Parameters
    ----------
    A, B : callable
        ``A(t)`` (n, n) and ``B(t)`` (n, m).
    Q, R : array_like
        Weights of ``int (x'Qx + u'Ru) dt``.
    t : array_like
        Increasing output times (s); the horizon is ``[t[0], t[-1]]``.
    Q_f : array_like, optional
        Terminal weight, default zero.
    rtol : float
        Integration tolerance.

    Returns
    -------
    TVLQRSolution
        ``K[k] = R^{-1} B(t_k)^T P(t_k)`` for the first ``N`` samples.
    """
    tt = np.asarray(t, dtype=float)
    n, m = np.asarray(B(float(tt[0]))).shape
    Qa, Ra = _check_weights(Q, R, n, m)
    Rinv = np.linalg.inv(Ra)
    PN = np.zeros((n, n)) if Q_f is None else np.asarray(Q_f, dtype=float)

    def rhs(s: float, p: FloatArray) -> FloatArray:
        Pm = p.reshape(n, n)
        Am, Bm = A(s), B(s)
        return -(Am.T @ Pm + Pm @ Am - Pm @ Bm @ Rinv @ Bm.T @ Pm + Qa).ravel()

    sol = solve_ivp(rhs, (tt[-1], tt[0]), PN.ravel(), t_eval=tt[::-1], rtol=rtol,
                    atol=rtol * 1e-6 * max(1.0, float(np.abs(Qa).max())), method="DOP853")
    if sol.status != 0:
        raise RuntimeError(f"Riccati integration failed: {sol.message}")
    P = sol.y.T[::-1].reshape(-1, n, n)
    P = 0.5 * (P + np.transpose(P, (0, 2, 1)))
    K = np.stack([Rinv @ B(float(s)).T @ P[i] for i, s in enumerate(tt[:-1])])
    return TVLQRSolution(tt, K, P)
