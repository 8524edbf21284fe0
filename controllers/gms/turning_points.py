r"""Turning points: where a sampled invariant changes sign or vanishes.

A turning point of :math:`y'' + \omega_1 y' + \omega_0 y = 0` is a zero of the Liouville
invariant :math:`\Omega = \omega_0 - \omega_1^2/4 - \omega_1'/2` (or of the clock discriminant
:math:`q = \omega_0 - \omega_1^2/4`, which the clock sees). There the motion switches between
oscillatory and exponential and every first-order (Liouville-Green / GMS) solution fails: the
amplitude :math:`|\Omega|^{-1/4}` is infinite. Connection across it (Airy, Stokes) is not done
here, so the solver stops at the first one.
"""

from __future__ import annotations

import numpy as np

from controllers.gms.clock import FloatArray

__all__ = ["first_sign_change", "locate_sign_changes"]


def locate_sign_changes(x: FloatArray, p: FloatArray) -> FloatArray:
    """Locations where a sampled function changes sign or touches zero.

    Parameters
    ----------
    x : ndarray
        Strictly increasing grid (units [x]).
    p : ndarray
        Samples on ``x``.

    Returns
    -------
    ndarray
        Sorted locations (units [x]). A sign change between nodes ``j`` and ``j+1`` is located by
        linear interpolation, :math:`x_j - p_j (x_{j+1} - x_j)/(p_{j+1} - p_j)` (exact for linear
        ``p``, error :math:`O(h^2 p''/p')` otherwise); a run of exact zeros is reported once, at
        its first node.
    """
    zero = p == 0.0
    run_start = zero & ~np.concatenate(([False], zero[:-1]))
    at_nodes = x[run_start]
    j = np.flatnonzero(p[:-1] * p[1:] < 0.0)
    between = x[j] - p[j] * (x[j + 1] - x[j]) / (p[j + 1] - p[j])
    return np.sort(np.concatenate((at_nodes, between)))


def first_sign_change(p: FloatArray) -> int:
    """Index of the first node whose sign differs from that of ``p[0]``.

    Parameters
    ----------
    p : ndarray
        Samples on the grid.

    Returns
    -------
    int
        The first index ``i`` with ``sign(p[i]) != sign(p[0])`` (zeros count as a change), ``0``
        if ``p[0] == 0`` and ``len(p)`` if the sign never changes. Nodes ``[0, i)`` form the
        region in which a first-order solution started at ``x[0]`` is defined.
    """
    s0 = np.sign(p[0])
    if s0 == 0.0:
        return 0
    bad = np.flatnonzero(np.sign(p) != s0)
    return int(bad[0]) if bad.size else int(p.size)
