"""Exact discretisation of linear systems driven by continuous white noise (Van Loan 1978).

A system ``x' = A x + B n`` driven by white noise of unit intensity, sampled every ``dt``
(s), has an exact discrete equivalent ``x[k+1] = A_d x[k] + e[k]`` with independent Gaussian
``e[k]``, whose stationary covariance equals the continuous one for any ``dt``
(:func:`van_loan`); :func:`discretise_group` adds the factors the sampler draws with. The
forming filters of :mod:`hypergym.turbulence` are discretised this way, one independent
noise group at a time.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy import linalg

from hypergym.turbulence._validation import _positive

__all__ = ["discretise_group", "van_loan"]

FloatArray = NDArray[np.float64]


def van_loan(A: FloatArray, B: FloatArray, dt: float) -> tuple[FloatArray, FloatArray]:
    r"""Return the exact discrete equivalent of ``x' = A x + B n`` with unit white noise.

    For ``E[n(t) n(t + tau)^T] = I delta(tau)`` the sampled state obeys
    ``x[k+1] = A_d x[k] + e[k]`` with independent ``e[k] ~ N(0, Q_d)``, where

    .. math::

        A_d = e^{A\,dt}, \qquad Q_d = \int_0^{dt} e^{A s} B B^T e^{A^T s}\, ds,

    both read off one matrix exponential (Van Loan 1978):
    ``expm([[-A, B B^T], [0, A^T]] dt) = [[., G], [0, A_d^T]]``, ``Q_d = A_d G``. For
    ``||A|| dt > 1`` the exponential is taken over ``dt / 2^k`` and the pair is doubled ``k``
    times (``Q_d(2h) = Q_d(h) + A_d(h) Q_d(h) A_d(h)^T``, ``A_d(2h) = A_d(h)^2``), which is exact
    and cannot overflow.

    Parameters
    ----------
    A : ndarray, shape (n, n)
        State matrix (1/s).
    B : ndarray, shape (n, m)
        Noise input matrix.
    dt : float
        Sampling interval (s), ``> 0``.

    Returns
    -------
    A_d : ndarray, shape (n, n)
        State transition matrix over ``dt``.
    Q_d : ndarray, shape (n, n)
        Covariance of the noise accumulated over ``dt`` (symmetrised).
    """
    dt = _positive("time step dt", dt, "s")
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    n = A.shape[0]
    # expm(-A dt) overflows for dt far beyond the fastest time constant: evaluate the exponential
    # over dt / 2^k with ||A|| dt / 2^k <= 1 and double k times, Q(2h) = Q(h) + A_d Q(h) A_d^T
    # (a sum of positive semi-definite terms, no cancellation).
    norm = float(np.linalg.norm(A, 1)) * dt
    k = max(0, int(np.ceil(np.log2(norm)))) if norm > 1.0 else 0
    h = dt / 2.0**k
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n] = -A
    M[:n, n:] = B @ B.T
    M[n:, n:] = A.T
    E = linalg.expm(M * h)
    A_d = E[n:, n:].T
    Q_d = A_d @ E[:n, n:]
    for _ in range(k):
        Q_d = Q_d + A_d @ Q_d @ A_d.T
        A_d = A_d @ A_d
    return A_d, 0.5 * (Q_d + Q_d.T)


def _factor(Q: FloatArray) -> FloatArray:
    """Return ``F`` with ``F F^T = Q`` (Cholesky; eigen-factor if only semi-definite)."""
    factor: FloatArray
    try:
        factor = np.linalg.cholesky(Q).astype(np.float64, copy=False)
    except np.linalg.LinAlgError:
        lam, U = np.linalg.eigh(0.5 * (Q + Q.T))
        factor = U * np.sqrt(np.clip(lam, 0.0, None))
    return factor


def discretise_group(A: FloatArray, B: FloatArray, dt: float, *, stationary: bool = True
                     ) -> tuple[FloatArray, FloatArray, FloatArray | None]:
    """Exact discretisation of one independent group of forming filters ``x' = A x + B n``.

    Parameters
    ----------
    A : ndarray, shape (n, n)
        State matrix of the group (1/s).
    B : ndarray, shape (n, m)
        Noise input (per unit-intensity white noise).
    dt : float
        Step (s).
    stationary : bool
        Also return the factor of the stationary covariance.

    Returns
    -------
    A_d : ndarray, shape (n, n)
        Transition over ``dt`` (:func:`van_loan`).
    F : ndarray, shape (n, n)
        Factor of the discrete noise covariance, ``F F^T = Q_d``.
    P_factor : ndarray, shape (n, n) or None
        Factor of the stationary covariance ``P`` (``A P + P A^T + B B^T = 0``).
    """
    A_d, Q_d = van_loan(A, B, dt)
    P_factor = None
    if stationary:
        P = linalg.solve_continuous_lyapunov(A, -B @ B.T)
        P_factor = _factor(0.5 * (P + P.T))
    return A_d, _factor(0.5 * (Q_d + Q_d.T)), P_factor
