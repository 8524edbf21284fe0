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

from controllers import jit
from controllers.gms.clock import FloatArray

__all__ = ["TVLQRSolution", "continuous_tvlqr", "discrete_tvlqr", "discrete_tvlqr_stack"]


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


def _check_models(Ph: FloatArray, Ga: FloatArray, dt: float) -> None:
    if (Ph.ndim != 4 or Ga.ndim != 4 or Ph.shape[:2] != Ga.shape[:2]
            or Ph.shape[2] != Ph.shape[3] or Ga.shape[2] != Ph.shape[2]):
        raise ValueError(f"Phi must be (M, N, n, n) and Gamma (M, N, n, m); got {Ph.shape}, "
                         f"{Ga.shape}")
    if not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt={dt!r} s must be positive")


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
    (sol,) = discrete_tvlqr_stack(Ph[None], Ga[None], Q, R, dt, Q_f, t0)
    return sol


def discrete_tvlqr_stack(Phi: ArrayLike, Gamma: ArrayLike, Q: ArrayLike, R: ArrayLike,
                         dt: float, Q_f: ArrayLike | None = None, t0: float = 0.0
                         ) -> list[TVLQRSolution]:
    """:func:`discrete_tvlqr` of ``M`` plants on one time grid, in one backward pass.

    Each solution is the single call's on that plant, bit for bit: the recursion runs on all
    plants at once with elementwise operations, numpy's stacked ``matmul`` (each item as the
    single product rounds) and the stacked ``linalg.solve`` (LAPACK on each item), and the
    single call is this one with ``M = 1`` (``tests/test_lqr.py``).

    Parameters
    ----------
    Phi : array_like, shape (M, N, n, n)
        State transitions of each plant over each step.
    Gamma : array_like, shape (M, N, n, m)
        Input matrices.
    Q, R, dt, Q_f, t0
        As :func:`discrete_tvlqr`, shared by every plant.

    Returns
    -------
    list of TVLQRSolution
        One per plant.
    """
    Ph, Ga = np.asarray(Phi, dtype=float), np.asarray(Gamma, dtype=float)
    _check_models(Ph, Ga, dt)
    M, N, n, _ = Ph.shape
    m = Ga.shape[3]
    Qa, Ra = _check_weights(Q, R, n, m)
    P = np.zeros((M, N + 1, n, n))
    P[:, N] = np.zeros((n, n)) if Q_f is None else np.asarray(Q_f, dtype=float)
    K = np.zeros((M, N, m, n))
    if n == 2 and m == 1:
        _riccati_2x1(Ph, Ga[..., 0], Qa * dt, float(Ra[0, 0]) * dt, P, K)
    else:
        for k in range(N - 1, -1, -1):
            Pn, F, G = P[:, k + 1], Ph[:, k], Ga[:, k]
            GT = np.swapaxes(G, -1, -2)
            K[:, k] = np.linalg.solve(Ra * dt + GT @ Pn @ G, GT @ Pn @ F)
            Pk = Qa * dt + np.swapaxes(F, -1, -2) @ Pn @ (F - G @ K[:, k])
            P[:, k] = 0.5 * (Pk + np.swapaxes(Pk, -1, -2))
    t = t0 + dt * np.arange(N + 1)
    return [TVLQRSolution(t, K[i], P[i]) for i in range(M)]


def _riccati_2x1(Ph: FloatArray, G: FloatArray, Qd: FloatArray, r: float, P: FloatArray,
                 K: FloatArray) -> None:
    """The recursion of :func:`discrete_tvlqr_stack` for two states and one input, by entry.

    ``Ph (M, N, 2, 2)``, ``G (M, N, 2)``; ``P (M, N + 1, 2, 2)`` (its last step set) and
    ``K (M, N, 1, 2)`` are filled in place. The same arithmetic as the general loop without
    the small-matrix overhead (about 30x faster on the environments' 11,100-step horizons),
    written once for both kinds of number: Python floats for one plant (the fastest), arrays
    of the ``M`` plants' entries otherwise; an elementwise float64 operation rounds as the
    float operation does, so each plant's numbers are the same either way.
    """
    M, N = G.shape[:2]
    if jit.ENABLED:  # the same operations in a compiled loop (controllers.jit)
        jit.riccati_2x1(np.ascontiguousarray(Ph), np.ascontiguousarray(G), float(Qd[0, 0]),
                        float(0.5 * (Qd[0, 1] + Qd[1, 0])), float(Qd[1, 1]), float(r), P, K)
        return
    f11: Any
    p11: Any  # float or (M,) array, as the entries
    p12: Any
    p22: Any
    if M == 1:  # lists of floats, entry by entry
        f11, f12, f21, f22 = (Ph[0, :, i, j].tolist() for i, j in ((0, 0), (0, 1), (1, 0),
                                                                   (1, 1)))
        g1s, g2s = G[0, :, 0].tolist(), G[0, :, 1].tolist()
        p11, p12, p22 = float(P[0, -1, 0, 0]), float(P[0, -1, 0, 1]), float(P[0, -1, 1, 1])
    else:  # (N, M) arrays, a step's entries of every plant contiguous
        f11, f12, f21, f22 = (np.ascontiguousarray(Ph[:, :, i, j].T)
                              for i, j in ((0, 0), (0, 1), (1, 0), (1, 1)))
        g1s, g2s = np.ascontiguousarray(G[:, :, 0].T), np.ascontiguousarray(G[:, :, 1].T)
        p11, p12, p22 = P[:, -1, 0, 0].copy(), P[:, -1, 0, 1].copy(), P[:, -1, 1, 1].copy()
    q11, q12, q22 = float(Qd[0, 0]), float(0.5 * (Qd[0, 1] + Qd[1, 0])), float(Qd[1, 1])
    out = np.empty((5, N, M))  # k1, k2, p11, p12, p22 of every step
    k1s, k2s, p11s, p12s, p22s = out
    for k in range(N - 1, -1, -1):
        a, b, c, d = f11[k], f12[k], f21[k], f22[k]
        g1, g2 = g1s[k], g2s[k]
        # P G, G'P G, G'P F
        pg1, pg2 = p11 * g1 + p12 * g2, p12 * g1 + p22 * g2
        gpg = g1 * pg1 + g2 * pg2
        gpf1, gpf2 = pg1 * a + pg2 * c, pg1 * b + pg2 * d
        s = r + gpg
        k1, k2 = gpf1 / s, gpf2 / s
        # P_k = Qd + F'P (F - G K)
        a11, a12 = a - g1 * k1, b - g1 * k2
        a21, a22 = c - g2 * k1, d - g2 * k2
        b11, b12 = p11 * a11 + p12 * a21, p11 * a12 + p12 * a22
        b21, b22 = p12 * a11 + p22 * a21, p12 * a12 + p22 * a22
        n11 = q11 + a * b11 + c * b21
        n12 = q12 + a * b12 + c * b22
        n21 = q12 + b * b11 + d * b21
        n22 = q22 + b * b12 + d * b22
        p11, p12, p22 = n11, 0.5 * (n12 + n21), n22
        k1s[k], k2s[k], p11s[k], p12s[k], p22s[k] = k1, k2, p11, p12, p22
    K[:, :, 0, 0], K[:, :, 0, 1] = k1s.T, k2s.T
    P[:, :N, 0, 0], P[:, :N, 0, 1], P[:, :N, 1, 0], P[:, :N, 1, 1] = p11s.T, p12s.T, p12s.T, \
        p22s.T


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
