r"""Eigenstructure assignment on batches of frozen multi-input systems.

With ``m`` inputs, placing the ``k`` eigenvalues of :math:`A - BK` leaves ``k (m - 1)``
degrees of freedom, which this module spends on the eigenvectors (Moore's theorem; the
projection of Andry, Shapiro and Chung, 1983). For each target eigenvalue :math:`\lambda_j`
(not an eigenvalue of ``A``) the closed-loop eigenvectors that any gain can give lie in the
``m``-dimensional allowable subspace

.. math::

    v = L_j w, \qquad L_j = (\lambda_j I - A)^{-1} B, \qquad K v = -w,

and the one chosen is the least-squares fit, on the entries the designer specifies, of a
desired vector :math:`v_j^d` (for example a Dutch-roll vector with no roll angle, or a roll
vector with no sideslip): :math:`w_j = \arg\min \|D_j (L_j w - v_j^d)\|`. Then
:math:`K = -W V^{-1}` with the real and imaginary parts of a complex pair as two columns, so
that ``K`` is real. With one input the allowable subspaces are lines and ``K`` is the unique
pole-placement gain (Ackermann's).

Every function works on a stack ``(n, k, k)`` of frozen systems (the design grid) in
vectorised passes, like :mod:`controllers.design.placement`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from controllers.gms.clock import ComplexArray, FloatArray

__all__ = ["EigenstructureResult", "eigenstructure_place"]


class EigenstructureResult(NamedTuple):
    """The gains and what they achieve.

    Attributes
    ----------
    K : ndarray, shape (n, m, k)
        Gains, ``u = -K x`` (input units per state unit).
    vectors : ndarray of complex, shape (n, k, k)
        Column ``j`` is the achieved closed-loop eigenvector of pole ``j``.
    misfit : ndarray, shape (n, k)
        ``||D_j (v_j - v_j^d)|| / ||D_j v_j^d||``: zero where the specified entries are met
        exactly (at most ``m`` per vector can be, in general).
    """

    K: FloatArray
    vectors: ComplexArray
    misfit: FloatArray


def _pairs(poles: ComplexArray) -> list[tuple[int, bool]]:
    """``(j, complex)`` for each real pole and each first of a conjugate pair (rows agree)."""
    out: list[tuple[int, bool]] = []
    k = poles.shape[1]
    j = 0
    while j < k:
        col = poles[:, j]
        if np.all(col.imag == 0):
            out.append((j, False))
            j += 1
            continue
        if j + 1 >= k or not np.allclose(poles[:, j + 1], np.conj(col), rtol=1e-12, atol=0.0) \
                or np.any(col.imag == 0):
            raise ValueError(f"pole {j} is complex but pole {j + 1} is not its conjugate in "
                             "every row: give each complex pole followed by its conjugate")
        out.append((j, True))
        j += 2
    return out


def eigenstructure_place(A: ArrayLike, B: ArrayLike, poles: ArrayLike, desired: ArrayLike,
                         specified: ArrayLike | None = None) -> EigenstructureResult:
    """Gains placing ``poles`` with eigenvectors as close to ``desired`` as the inputs allow.

    Parameters
    ----------
    A : array_like, shape (n, k, k) or (k, k)
        State matrices (1/s).
    B : array_like, shape (n, k, m) or (k, m)
        Input matrices.
    poles : array_like of complex, shape (n, k) or (k,)
        Target eigenvalues (1/s); a complex one is followed by its conjugate. None may be an
        eigenvalue of ``A``.
    desired : array_like of complex, shape (n, k, k) or (k, k)
        Column ``j`` is the desired eigenvector of pole ``j`` (for a conjugate pair, that of
        the first; the second is its conjugate).
    specified : array_like of bool, shape (k, k), optional
        Which entries of each desired vector count (default all); an unspecified entry is
        free.

    Returns
    -------
    EigenstructureResult

    Raises
    ------
    ValueError
        For mismatched shapes, a complex pole without its conjugate next to it, a pole
        (nearly) equal to an open-loop eigenvalue, or chosen eigenvectors that are not
        independent.
    """
    AA = np.asarray(A, dtype=float)
    single = AA.ndim == 2
    AA = AA[None] if single else AA
    BB = np.asarray(B, dtype=float)
    BB = BB[None] if BB.ndim == 2 else BB
    P = np.asarray(poles, dtype=complex)
    P = P[None] if P.ndim == 1 else P
    Vd = np.asarray(desired, dtype=complex)
    Vd = Vd[None] if Vd.ndim == 2 else Vd
    n, k = AA.shape[0], AA.shape[1]
    if AA.shape != (n, k, k) or BB.shape[:2] != (n, k) or P.shape != (n, k) \
            or Vd.shape not in ((n, k, k), (1, k, k)):
        raise ValueError(f"shapes A {AA.shape}, B {BB.shape}, poles {P.shape}, desired "
                         f"{Vd.shape} do not agree: (n, k, k), (n, k, m), (n, k), (n, k, k)")
    mask = np.ones((k, k)) if specified is None else np.asarray(specified, dtype=bool) * 1.0
    if mask.shape != (k, k):
        raise ValueError(f"specified has shape {mask.shape}, expected {(k, k)}")
    if not (np.all(np.isfinite(AA)) and np.all(np.isfinite(BB)) and np.all(np.isfinite(P))):
        raise ValueError("A, B and poles must be finite")
    Vd = np.broadcast_to(Vd, (n, k, k))
    m = BB.shape[2]
    eye = np.eye(k)
    ev = np.linalg.eigvals(AA)
    V = np.zeros((n, k, k), dtype=complex)
    Vr = np.zeros((n, k, k))
    Wr = np.zeros((n, m, k))
    misfit = np.zeros((n, k))
    scale = np.abs(ev).max(axis=1, initial=0.0) + np.abs(P).max(axis=1)
    for j, is_pair in _pairs(P):
        lam = P[:, j]
        if np.any(np.abs(ev - lam[:, None]).min(axis=1) <= 1e-9 * scale):
            raise ValueError(f"pole {j} is (nearly) an eigenvalue of A: its allowable "
                             "subspace is undefined")
        L = np.linalg.solve(lam[:, None, None] * eye - AA, BB.astype(complex))  # (n, k, m)
        d = mask[:, j]
        w = (np.linalg.pinv(d[None, :, None] * L) @ (d * Vd[:, :, j])[..., None])[..., 0]
        v = (L @ w[..., None])[..., 0]
        ref = np.linalg.norm(d * Vd[:, :, j], axis=1)
        misfit[:, j] = np.linalg.norm(d * (v - Vd[:, :, j]), axis=1) / np.where(ref > 0, ref,
                                                                                  1.0)
        V[:, :, j] = v
        if is_pair:
            V[:, :, j + 1] = np.conj(v)
            misfit[:, j + 1] = misfit[:, j]
            Vr[:, :, j], Vr[:, :, j + 1] = v.real, v.imag
            Wr[:, :, j], Wr[:, :, j + 1] = w.real, w.imag
        else:
            Vr[:, :, j], Wr[:, :, j] = v.real, w.real
    cond = np.linalg.cond(Vr)
    if np.any(~np.isfinite(cond)) or np.any(cond > 1e12):
        raise ValueError(f"the chosen eigenvectors are not independent (condition number "
                         f"{float(np.max(cond)):.3g}): change the desired vectors or poles")
    # K V = -W, column by column (a pair's real and imaginary parts alike)
    K = np.swapaxes(np.linalg.solve(np.swapaxes(Vr, 1, 2), -np.swapaxes(Wr, 1, 2)), 1, 2)
    if single:
        return EigenstructureResult(K[0], V[0], misfit[0])
    return EigenstructureResult(K, V, misfit)
