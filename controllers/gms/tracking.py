r"""Continuous branches through pointwise eigenvalues: the one tracker of the package.

The eigenvalues of :math:`A(t)` (or the roots of a characteristic polynomial) come from
LAPACK in an arbitrary order at each grid point. :func:`track_branches` puts them on
continuous branches :math:`\lambda_j(t_i)`:

1. Row 0 is ordered by :func:`initial_order` (decreasing modulus, or increasing real part).
2. Each later row is assigned to a *prediction* by the minimal total distance
   :math:`\sum_j |\hat\lambda_j - \lambda_{\pi(j)}|` (:func:`assign_nearest`). The prediction
   is the previous value (``predictor="previous"``), its linear extrapolation
   :math:`\lambda_j(t_{i-1}) + \dot\lambda_j\,(t_i - t_{i-1})` with the rate from the previous
   two rows (``"linear"``; the first step uses ``first_rate``), or, with ``reference``, given
   values at every row (for example placed closed-loop poles); rows are then independent.
3. With ``pairs=True`` a complex-conjugate pair stays on two partner branches: if the
   conjugate of branch ``j`` lands on a third branch it is swapped onto ``j``'s partner
   (:func:`conjugate_partners`), and after a split into two real roots both stay on the pair's
   branches.

The assignment is right while an eigenvalue moves less than half its distance to the others
per grid cell; the validity criteria of :mod:`controllers.gms.modes` check that.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import linear_sum_assignment

from controllers.gms.clock import ComplexArray, FloatArray, IntArray

__all__ = [
    "INITIAL_ORDERS",
    "PREDICTORS",
    "assign_nearest",
    "conjugate_partners",
    "initial_order",
    "pair_separation",
    "track_branches",
]

InitialOrder = Literal["modulus", "real"]
Predictor = Literal["previous", "linear"]
INITIAL_ORDERS: tuple[str, ...] = ("modulus", "real")
PREDICTORS: tuple[str, ...] = ("previous", "linear")
REAL_TOL = 1e-10
"""Relative size of an imaginary part below which an eigenvalue counts as real."""



def initial_order(values: ComplexArray, order: InitialOrder = "modulus") -> IntArray:
    """Deterministic order of the eigenvalues at one grid point.

    Parameters
    ----------
    values : ndarray of complex, shape (n,)
        Eigenvalues (1/s) in any order.
    order : {"modulus", "real"}
        ``"modulus"``: decreasing modulus (rounded to 12 digits relative to the largest), the
        member with positive imaginary part first in a pair. ``"real"``: increasing real part,
        then increasing imaginary part (``numpy.sort_complex``).

    Returns
    -------
    ndarray of int, shape (n,)
        The sorting permutation.
    """
    if order == "real":
        return np.lexsort((values.imag, values.real))
    if order != "modulus":
        raise ValueError(f"order={order!r} must be one of {INITIAL_ORDERS}")
    scale = float(np.max(np.abs(values))) if values.size else 1.0
    mod = np.round(np.abs(values) / (scale or 1.0), 12)
    return np.lexsort((-values.imag, -mod))


def conjugate_partners(values: ComplexArray, tol: float = REAL_TOL) -> IntArray:
    """Conjugate partner of each eigenvalue of one real matrix (itself if real).

    Parameters
    ----------
    values : ndarray of complex, shape (n,)
        Eigenvalues (1/s) of a real matrix.
    tol : float
        Relative size (to the largest modulus) of an imaginary part below which a value is
        real (-).

    Returns
    -------
    ndarray of int, shape (n,)
        ``partner[i]`` is the index of the value nearest to ``conj(values[i])`` among those
        of opposite imaginary sign (``i`` for a real value).
    """
    n = values.size
    scale = float(np.max(np.abs(values))) if n else 1.0
    partner = np.arange(n)
    cplx = np.abs(values.imag) > tol * (scale or 1.0)
    free = set(np.nonzero(cplx)[0].tolist())
    for i in np.nonzero(cplx & (values.imag > 0))[0]:
        cand = [j for j in free if values[j].imag < 0]
        if not cand:
            continue
        j = min(cand, key=lambda j: abs(values[j] - np.conj(values[i])))
        partner[i], partner[j] = j, i
        free.discard(int(i))
        free.discard(j)
    return partner


def assign_nearest(values: ComplexArray, target: ComplexArray) -> IntArray:
    r"""Per-row assignment of ``values`` to ``target`` by minimal total distance.

    Parameters
    ----------
    values, target : ndarray of complex, shape (M, n)
        Unordered values and the values to match, row by row.

    Returns
    -------
    ndarray of int, shape (M, n)
        ``perm`` with ``values[m, perm[m, j]]`` matched to ``target[m, j]``. Where every target
        has a different nearest value that choice is the optimum (the sum of the individual
        minima bounds every assignment from below); the other rows are solved with the
        Hungarian method (``scipy.optimize.linear_sum_assignment``).
    """
    cost = np.abs(target[:, :, None] - values[:, None, :])  # (M, n_target, n_value)
    choice = np.argmin(cost, axis=2)
    srt = np.sort(choice, axis=1)
    for m in np.flatnonzero(np.any(srt[:, 1:] == srt[:, :-1], axis=1)):
        choice[m] = linear_sum_assignment(cost[m])[1]
    return np.asarray(choice, dtype=np.intp)


def _keep_pairs(row: ComplexArray, cols: IntArray, pair: IntArray) -> IntArray:
    """Swap columns so that each branch's conjugate sits on its partner branch."""
    k = cols.size
    p_now = conjugate_partners(row[cols])
    for j in range(k):
        m = pair[j]
        if m != j and p_now[j] != j and p_now[j] != m:
            c = int(p_now[j])
            cols[[m, c]] = cols[[c, m]]
            p_now = conjugate_partners(row[cols])
    return np.where(p_now != np.arange(k), p_now, pair)


def track_branches(
    values: ArrayLike,
    times: ArrayLike | None = None,
    *,
    predictor: Predictor = "previous",
    reference: ArrayLike | None = None,
    pairs: bool = False,
    first_rate: ArrayLike | None = None,
    order: InitialOrder = "modulus",
) -> IntArray:
    """Permutations putting pointwise eigenvalues on continuous branches (module notes).

    Parameters
    ----------
    values : array_like of complex, shape (N, n)
        Row ``i`` holds the ``n`` eigenvalues (1/s) at ``times[i]`` in any order.
    times : array_like, shape (N,), optional
        Grid (s); needed only by ``predictor="linear"`` (default: unit spacing).
    predictor : {"previous", "linear"}
        Prediction each row is matched to.
    reference : array_like of complex, shape (N, n), optional
        Values to match at every row instead (the other options are then unused).
    pairs : bool
        Keep conjugate pairs on partner branches.
    first_rate : array_like of complex, shape (n,), optional
        Rate (1/s^2) of the row-0 branches (in :func:`initial_order`) for the first linear
        prediction; default zero.
    order : {"modulus", "real"}
        Order of the branches at row 0 (:func:`initial_order`).

    Returns
    -------
    ndarray of int, shape (N, n)
        ``perm`` with ``values[i, perm[i, j]]`` on branch ``j``.

    Raises
    ------
    ValueError
        For a bad shape or an unknown predictor.
    """
    lam = np.asarray(values, dtype=complex)
    if lam.ndim != 2:
        raise ValueError(f"values must have shape (N, n), got {lam.shape}")
    if reference is not None:
        ref = np.asarray(reference, dtype=complex)
        if ref.shape != lam.shape:
            raise ValueError(f"reference has shape {ref.shape}, expected {lam.shape}")
        return assign_nearest(lam, ref)
    if predictor not in PREDICTORS:
        raise ValueError(f"predictor={predictor!r} must be one of {PREDICTORS}")
    n_t, n = lam.shape
    perm = np.empty((n_t, n), dtype=np.intp)
    if n_t == 0:
        return perm
    t: FloatArray = (np.arange(n_t, dtype=float) if times is None
                     else np.asarray(times, dtype=float))
    perm[0] = initial_order(lam[0], order)
    rate = np.zeros(n, dtype=complex) if first_rate is None else np.asarray(first_rate, complex)
    pair = conjugate_partners(lam[0, perm[0]]) if pairs else None
    for i in range(1, n_t):
        prev = lam[i - 1, perm[i - 1]]
        pred = prev
        if predictor == "linear":
            if i >= 2:
                rate = (prev - lam[i - 2, perm[i - 2]]) / (t[i - 1] - t[i - 2])
            pred = prev + rate * (t[i] - t[i - 1])
        cols = assign_nearest(lam[i : i + 1], pred[None, :])[0]
        if pair is not None:
            pair = _keep_pairs(lam[i], cols, pair)
        perm[i] = cols
    return perm


def pair_separation(values: ArrayLike) -> FloatArray:
    r"""Modal separation :math:`\delta_i = \min_{j \ne i} |\lambda_i - \lambda_j|`.

    Parameters
    ----------
    values : array_like of complex, shape (..., n)
        Eigenvalues (1/s).

    Returns
    -------
    ndarray, shape (..., n)
        Separation of each eigenvalue from its nearest neighbour (1/s); ``inf`` if ``n = 1``.
    """
    lam = np.asarray(values, dtype=complex)
    gap = np.abs(lam[..., :, None] - lam[..., None, :])
    k = lam.shape[-1]
    gap[..., np.arange(k), np.arange(k)] = np.inf
    return np.asarray(gap.min(axis=-1), dtype=float)
