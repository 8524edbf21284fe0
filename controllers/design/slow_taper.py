r"""Leaving a nearly uncontrollable slow pair nearly where it is (``ModeSpec.slow_taper``).

The gain that moves a mode grows as its move over its controllability. Where the slow pair of
a loop is nearly uncontrollable (the pitch attitude of the longitudinal loop where the bank
passes 90 deg: ``theta' = q cos(phi) + ...``) a placement that moves it needs gains far above
the rest of the design, which an LQR never spends: it leaves such a mode nearly alone. Two
steps do the same here, each measured by

.. math::

    \rho = \frac{\|K - K_0\|_F}{\|K_0\|_F}, \qquad w(\rho) = (1 + \rho^4)^{-1/4}
    \quad (w\rho < 1;\ w > 0.98 \text{ for } \rho < 0.5),

with norms in the design's input units.

1. :func:`taper_slow`, the target: ``K`` places both specified pairs, ``K_0`` the slow pair
   at its open-loop frequency :math:`\Omega_s` instead (same damping); the slow target
   frequency becomes :math:`\Omega_s + w\,(\omega_s - \Omega_s)`. The targets stay complex
   pairs, so the frozen closed loop still places exactly what the design states.
2. :func:`cap_slow_gain`, the gain (eigenstructure designs): just past a turning point of the
   open-loop slow pair (two real roots) even a complex target at :math:`\Omega_s` must move
   the nearly uncontrollable real root, at a cost the first step cannot see (its ``K_0``
   pays it too). There ``K_0`` is the gain placing the fast pair with the same eigenvectors
   and leaving the slow invariant subspace alone, :math:`K_0 [V_f, Z_s] = [K V_f, 0]`
   (:func:`open_slow_gain`; ``Z_s`` from the pair's sum and product, so it is defined
   through the turning point), and the gain is capped, :math:`K_0 + \min(1, 1/\rho)(K - K_0)`:
   the fast pair stays placed exactly (``K V_f`` is unchanged), the slow pair's share of the
   gain is at most the rest of it, and where ``rho <= 1`` nothing changes.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from controllers.design.mode_spec import open_loop, target_poles
from controllers.design.placement import balance
from controllers.gms.clock import ComplexArray, FloatArray

__all__ = ["cap_slow_gain", "open_slow_gain", "slow_subspace", "taper_slow", "taper_weight"]


def taper_weight(rho: FloatArray) -> FloatArray:
    """``(1 + rho^4)^(-1/4)`` (-): about one for small ``rho``, about ``1/rho`` for large."""
    return np.asarray((1.0 + np.asarray(rho, dtype=float) ** 4) ** -0.25, dtype=float)


def _relative(K: FloatArray, K0: FloatArray) -> FloatArray:
    return np.asarray(np.linalg.norm(K - K0, axis=(1, 2)) / np.linalg.norm(K0, axis=(1, 2)),
                      dtype=float)


def taper_slow(place: Callable[[ComplexArray], FloatArray], omega: FloatArray,
               open_slow: FloatArray, zeta: float) -> tuple[FloatArray, FloatArray]:
    r"""The slow target frequency tapered where moving the slow pair costs more gain.

    Step 1 of the module notes.

    Parameters
    ----------
    place : callable
        Gains ``(n, m, 4)`` in the design's input units placing target poles ``(n, 4)``.
    omega : ndarray, shape (n, 2)
        Specified (fast, slow) frequencies (rad/s).
    open_slow : ndarray, shape (n,)
        Open-loop slow-pair frequency :math:`\Omega_s` (rad/s).
    zeta : float
        Damping ratio of the targets (-).

    Returns
    -------
    omega : ndarray, shape (n, 2)
        Frequencies with the slow one tapered (rad/s).
    w : ndarray, shape (n,)
        Taper weight (-), in (0, 1].
    """
    base = omega.copy()
    base[:, 1] = open_slow
    K1, K0 = (place(target_poles(om, zeta, None)) for om in (omega, base))
    w = taper_weight(_relative(K1, K0))
    out = omega.copy()
    out[:, 1] = open_slow + w * (omega[:, 1] - open_slow)
    return out, w


def slow_subspace(A: FloatArray) -> FloatArray:
    r"""Orthonormal-in-balanced-units basis ``(n, 4, 2)`` of the slow invariant subspace of ``A``.

    The null space of :math:`A^2 - (\lambda_3 + \lambda_4) A + \lambda_3 \lambda_4 I` (the slow
    pair's sum and product: real, and defined where the pair is double), computed in the
    balanced coordinates of :func:`~controllers.design.placement.balance`.
    """
    lam = open_loop(A)[0][:, 2:]
    s = balance(A)
    As = A * s[:, None, :] / s[:, :, None]
    tr, det = (lam[:, 0] + lam[:, 1]).real, (lam[:, 0] * lam[:, 1]).real
    M = As @ As - tr[:, None, None] * As + det[:, None, None] * np.eye(A.shape[1])
    Z = np.swapaxes(np.linalg.svd(M)[2][:, -2:, :], 1, 2)  # the two least singular directions
    return np.asarray(Z * s[:, :, None], dtype=float)


def open_slow_gain(A: FloatArray, K: FloatArray, vectors: ComplexArray) -> FloatArray:
    """Gains placing the fast pair as ``K`` does and leaving the slow subspace of ``A`` alone.

    Parameters
    ----------
    A : ndarray, shape (n, 4, 4)
        Open-loop state matrices (1/s).
    K : ndarray, shape (n, m, 4)
        Gains whose closed loop has the fast eigenvector ``vectors[:, :, 0]``.
    vectors : ndarray of complex, shape (n, 4, 4)
        Closed-loop eigenvectors of ``K`` (column 0: the fast pair's first member).

    Returns
    -------
    ndarray, shape (n, m, 4)
        ``K_0`` with ``K_0 [Re v, Im v, Z_s] = [K Re v, K Im v, 0]`` (:func:`slow_subspace`).
    """
    v = vectors[:, :, 0]
    basis = np.concatenate([v.real[:, :, None], v.imag[:, :, None], slow_subspace(A)], axis=2)
    rhs = np.concatenate([K @ basis[:, :, :2], np.zeros((*K.shape[:2], 2))], axis=2)
    # K_0 basis = rhs, solved as basis^T K_0^T = rhs^T
    return np.asarray(np.swapaxes(np.linalg.solve(np.swapaxes(basis, 1, 2),
                                                  np.swapaxes(rhs, 1, 2)), 1, 2), dtype=float)


def cap_slow_gain(A: FloatArray, K: FloatArray, vectors: ComplexArray
                  ) -> tuple[FloatArray, FloatArray]:
    """Gains with the slow pair's share capped at the rest of the gain (step 2, notes).

    Parameters
    ----------
    A : ndarray, shape (n, 4, 4)
        Open-loop state matrices (1/s).
    K : ndarray, shape (n, m, 4)
        Gains in the design's input units.
    vectors : ndarray of complex, shape (n, 4, 4)
        Closed-loop eigenvectors of ``K`` (column 0: the fast pair's first member).

    Returns
    -------
    K : ndarray, shape (n, m, 4)
        ``K_0 + c (K - K_0)`` (:func:`open_slow_gain`).
    c : ndarray, shape (n,)
        ``min(1, 1/rho)`` (-): one where nothing was capped.
    """
    K0 = open_slow_gain(A, K, vectors)
    c = np.minimum(1.0, 1.0 / np.maximum(_relative(K, K0), 1e-300))
    capped = np.where((c < 1.0)[:, None, None], K0 + c[:, None, None] * (K - K0), K)
    return np.asarray(capped, dtype=float), np.asarray(c, dtype=float)
