r"""Eigenvector normalisations (gauges) of a tracked matrix family.

The functions fix the free factor of each eigenvector of :math:`A(t)` on a grid; the theory of
the two gauges and of the two ways to find left eigenvectors is in :mod:`controllers.gms.modal`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from controllers.gms.clock import ComplexArray, FloatArray, IntArray
from controllers.gms.tracking import conjugate_partners, track_branches

__all__ = ["component_gauge", "reference_gauge", "transpose_left"]



def reference_gauge(V: ComplexArray) -> ComplexArray:
    """Scale unit columns ``V`` (n_t, k, k) to :math:`u_i^H v_i = 1` (module notes)."""
    u = V[0].copy()
    for j in range(u.shape[1]):
        big = u[int(np.argmax(np.abs(u[:, j]))), j]
        u[:, j] *= abs(big) / big
        u[:, j] /= np.linalg.norm(u[:, j])
    s = np.einsum("rj,irj->ij", u.conj(), V)
    return np.asarray(V / np.where(s == 0.0, np.nan, s)[:, None, :])


def component_gauge(tt: FloatArray, V: ComplexArray, lam0: ComplexArray,
                     output: int | Sequence[int] | None,
                     state_scale: ArrayLike | None) -> tuple[ComplexArray, IntArray]:
    """Scale ``V`` to a unit component in each mode's gauge state (module notes)."""
    k = V.shape[1]
    if output is None:
        scale = np.ones(k) if state_scale is None else np.asarray(state_scale, dtype=float)
        if scale.shape != (k,) or not np.all(scale > 0):
            raise ValueError(f"state_scale must hold {k} positive sizes, got {scale!r}")
        out = np.argmax(np.abs(V[0]) / scale[:, None], axis=0).astype(np.intp)
    else:
        out = np.broadcast_to(np.asarray(output, dtype=np.intp), (k,)).copy()
        if np.any((out < 0) | (out >= k)):
            raise ValueError(f"output={output!r}: gauge states must lie in 0..{k - 1}")
    partner = conjugate_partners(lam0)
    out = np.where(partner < np.arange(k), out[partner], out)  # a pair shares its gauge state
    comp = V[:, out, np.arange(k)]
    if np.any(np.abs(comp) == 0):
        n, i = np.argwhere(np.abs(comp) == 0)[0]
        raise ValueError(f"mode {i} has no component in its gauge state {out[i]} at t={tt[n]}")
    return np.asarray(V / comp[:, None, :]), out


def transpose_left(A: FloatArray, lam: ComplexArray, V: ComplexArray) -> ComplexArray:
    """Rows :math:`w_i^T`: eigenvectors of :math:`A^T` matched to ``lam``, :math:`w_i^T v_i = 1`."""
    mu, wt_raw = np.linalg.eig(np.swapaxes(A, 1, 2))
    wt = np.take_along_axis(wt_raw, track_branches(mu, reference=lam)[:, None, :], axis=2)
    norm = np.einsum("irj,irj->ij", wt, V)
    return np.asarray(np.swapaxes(wt / np.where(norm == 0.0, np.nan, norm)[:, None, :], 1, 2))
