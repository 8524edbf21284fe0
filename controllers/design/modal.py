r"""Modal decomposition of a slowly varying matrix family and its first-order GMS correction.

For the linear time-varying system :math:`x' = A(t)\,x` with frozen modes

.. math::

    A v_i = \lambda_i v_i, \qquad W = V^{-1}, \qquad w_i^T v_j = \delta_{ij},

the modal amplitudes :math:`z = W x` (so :math:`x = \sum_i z_i v_i`) obey exactly

.. math::

    z_i' = (\lambda_i - w_i^T v_i')\, z_i - \sum_{j \ne i} (w_i^T v_j')\, z_j ,

(differentiate :math:`x = V z` and use :math:`W V' = -W' V`). The vector-matrix route of
GMS (R 9.2) keeps the diagonal term: each mode's envelope :math:`|z_i|` grows at the rate

.. math::

    \rho_i = \operatorname{Re}\lambda_i - \operatorname{Re}(w_i^T v_i'),

with the *slow correction* :math:`c_i = w_i^T v_i'`. The neglected coupling
:math:`w_i^T v_j' = w_i^T A' v_j / (\lambda_j - \lambda_i)` multiplies a factor oscillating
(or separating) at :math:`\lambda_j - \lambda_i`, so its integrated effect is of relative size
:math:`|w_i^T v_j'| / |\lambda_i - \lambda_j|`: first order in the slowness, and large where
two eigenvalues approach (a turning point).

Gauge. An eigenvector is fixed only up to a factor :math:`g_i(t)`, and :math:`c_i` changes by
:math:`g_i'/g_i` with it: the envelope rate refers to a chosen normalisation. Here each
eigenvector is scaled so that its component in a chosen *output* state :math:`k_i` is one,

.. math::

    (v_i)_{k_i} = 1 ,

so :math:`z_i` is the mode's contribution to that output (for a complex pair the output
contribution is :math:`2\operatorname{Re} z_i`, with envelope :math:`2|z_i|`). The
conjugate member of a pair uses the same output, so :math:`v_{\bar\imath} = \bar v_i`. By
default :math:`k_i` is the largest component of :math:`|v_i(t_0)|`, optionally in scaled
states. The gauge fails where that component of the eigenvector passes through zero
(:attr:`ModalFamily.gauge_size` reports :math:`1/\|v_i\|`, which then tends to zero).

Tracking. Eigenvalues are put on continuous branches by matching each grid point to the
previous one (linearly extrapolated) with the Hungarian method
(``scipy.optimize.linear_sum_assignment``), or to given reference values at every point;
a complex conjugate pair is kept on two partner branches (:attr:`ModalFamily.partner`).
The derivative :math:`v_i'` is that of the cubic spline (not-a-knot) through the gauge-fixed
eigenvectors, so the grid must resolve the family's variation.

Validity. The separation :math:`\delta_i = \min_{j \ne i} |\lambda_i - \lambda_j|` and

.. math::

    r_i = \max\Big(\frac{|c_i|}{\delta_i},\ \max_{j\ne i}
          \frac{\sqrt{|w_i^T v_j'|\,|w_j^T v_i'|}}{|\lambda_i - \lambda_j|}\Big)

(the second term is gauge invariant) measure the first-order terms against the separation;
the theory holds where :math:`r_i \ll 1` and fails at a turning point, where
:math:`\delta_i \to 0`.

Unresolved blocks. Where a group :math:`U` of modes (e.g. a pair left open loop) passes
through a turning point, its own eigenvectors and the terms :math:`w_i^T v_j'`,
:math:`j \in U`, are singular, but the spectral projector
:math:`P_U = \sum_{j \in U} v_j w_j^T = I - \sum_{j \notin U} v_j w_j^T` is smooth. For a
mode :math:`i \notin U` the gauge-invariant sum of its cross terms with the group is
(:math:`w_i^T v_j = 0` gives :math:`w_i^T v_j' = -w_i'^T v_j`)

.. math::

    \sum_{j \in U} (w_i^T v_j')(w_j^T v_i') = -\,w_i'^T P_U\, v_i' ,

so :meth:`ModalFamily.block_validity` measures mode :math:`i` against the group by
:math:`\sqrt{|w_i'^T P_U v_i'|} / \min_{j \in U} |\lambda_i - \lambda_j|`, which stays
finite through the group's turning point.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import cumulative_trapezoid
from scipy.interpolate import CubicSpline
from scipy.optimize import linear_sum_assignment

__all__ = [
    "ModalFamily",
    "modal_family",
    "pair_separation",
    "track_eigenvalues",
]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]
IntArray = NDArray[np.intp]

_REAL_TOL = 1e-10
"""Relative size of an imaginary part below which an eigenvalue counts as real."""


def _initial_order(lam: ComplexArray) -> IntArray:
    """Decreasing modulus, the member with positive imaginary part first in a pair."""
    scale = float(np.max(np.abs(lam))) or 1.0
    return np.lexsort((-lam.imag, -np.round(np.abs(lam) / scale, 10)))


def _partners(lam: ComplexArray) -> IntArray:
    """Conjugate partner of each eigenvalue of one real matrix (itself if real)."""
    n = lam.size
    scale = float(np.max(np.abs(lam))) or 1.0
    partner = np.arange(n)
    cplx = np.abs(lam.imag) > _REAL_TOL * scale
    free = set(np.nonzero(cplx)[0].tolist())
    for i in np.nonzero(cplx & (lam.imag > 0))[0]:
        cand = [j for j in free if lam[j].imag < 0]
        j = min(cand, key=lambda j: abs(lam[j] - np.conj(lam[i])))
        partner[i], partner[j] = j, i
        free.discard(int(i))
        free.discard(j)
    return partner


def track_eigenvalues(lam: ComplexArray, reference: ComplexArray | None = None) -> IntArray:
    r"""Permutations putting pointwise eigenvalues on continuous branches.

    Parameters
    ----------
    lam : ndarray of complex, shape (n_t, k)
        Eigenvalues (1/s) at each grid point, in any order.
    reference : ndarray of complex, shape (n_t, k), optional
        Values to match at every point (e.g. the placed closed-loop poles). Default: match
        each point to the previous one extrapolated linearly, the first point ordered by
        decreasing modulus (positive imaginary part first within a pair).

    Returns
    -------
    ndarray of int, shape (n_t, k)
        ``perm`` with ``lam[i, perm[i, j]]`` on branch ``j``. If branch ``j`` holds a complex
        value whose conjugate partner was on branch ``l`` at the previous point, the
        conjugate is kept on ``l`` (pairs stay together; after a split into two real roots
        both stay on the pair's branches).
    """
    lam = np.asarray(lam, dtype=complex)
    n_t, k = lam.shape
    perm = np.empty((n_t, k), dtype=np.intp)
    if reference is not None:
        ref = np.asarray(reference, dtype=complex)
        for i in range(n_t):
            perm[i] = linear_sum_assignment(np.abs(ref[i][:, None] - lam[i][None, :]))[1]
        return perm
    perm[0] = _initial_order(lam[0])
    pair = _partners(lam[0, perm[0]])
    for i in range(1, n_t):
        prev = lam[i - 1, perm[i - 1]]
        pred = prev if i == 1 else 2 * prev - lam[i - 2, perm[i - 2]]
        cols = linear_sum_assignment(np.abs(pred[:, None] - lam[i][None, :]))[1]
        cur = lam[i, cols]
        p_now = _partners(cur)
        for j in range(k):
            m = pair[j]
            if m != j and p_now[j] != j and p_now[j] != m:
                # the conjugate of branch j sits on a third branch: swap it onto the partner
                c = int(p_now[j])
                cols[[m, c]] = cols[[c, m]]
                cur = lam[i, cols]
                p_now = _partners(cur)
        pair = np.where(p_now != np.arange(k), p_now, pair)
        perm[i] = cols
    return perm


def pair_separation(lam: ComplexArray) -> FloatArray:
    r"""Modal separation :math:`\delta_i = \min_{j \ne i} |\lambda_i - \lambda_j|`.

    Parameters
    ----------
    lam : ndarray of complex, shape (..., k)
        Eigenvalues (1/s).

    Returns
    -------
    ndarray, shape (..., k)
        Separation of each eigenvalue from its nearest neighbour (1/s); ``inf`` if ``k = 1``.
    """
    lam = np.asarray(lam, dtype=complex)
    gap = np.abs(lam[..., :, None] - lam[..., None, :])
    k = lam.shape[-1]
    gap[..., np.arange(k), np.arange(k)] = np.inf
    return np.asarray(gap.min(axis=-1), dtype=float)


@dataclass(frozen=True, eq=False)
class ModalFamily:
    r"""Tracked, gauge-fixed modes of a matrix family on a time grid (module notes).

    Parameters
    ----------
    t : ndarray, shape (n_t,)
        Increasing times (s).
    eigenvalues : ndarray of complex, shape (n_t, k)
        :math:`\lambda_i(t)` on continuous branches (1/s).
    right : ndarray of complex, shape (n_t, k, k)
        ``right[n, :, i]`` is :math:`v_i(t_n)` with :math:`(v_i)_{k_i} = 1`.
    left : ndarray of complex, shape (n_t, k, k)
        ``left[n, i, :]`` is :math:`w_i(t_n)`, the rows of :math:`V^{-1}`.
    output : ndarray of int, shape (k,)
        Gauge state :math:`k_i` of each mode.
    partner : ndarray of int, shape (k,)
        Conjugate partner branch of each mode at ``t[0]`` (itself for a real mode).
    """

    t: FloatArray
    eigenvalues: ComplexArray
    right: ComplexArray
    left: ComplexArray
    output: IntArray
    partner: IntArray

    @cached_property
    def d_right(self) -> ComplexArray:
        """Time derivative of :attr:`right` (1/s), from a cubic spline in ``t``."""
        if self.t.size < 4:
            raise ValueError(f"the spline derivative needs at least 4 times, got {self.t.size}")
        return np.asarray(CubicSpline(self.t, self.right, axis=0)(self.t, 1), dtype=complex)

    @cached_property
    def couplings(self) -> ComplexArray:
        r""":math:`C_{ij} = w_i^T v_j'` (1/s), shape (n_t, k, k); diagonal: :attr:`correction`."""
        return np.asarray(self.left @ self.d_right, dtype=complex)

    @property
    def correction(self) -> ComplexArray:
        r"""Slow correction :math:`c_i = w_i^T v_i'` (1/s), shape (n_t, k)."""
        return np.asarray(np.diagonal(self.couplings, axis1=1, axis2=2), dtype=complex)

    @property
    def envelope_rate(self) -> FloatArray:
        r"""First-order envelope growth rate :math:`\operatorname{Re}(\lambda_i - c_i)` (1/s)."""
        return np.asarray((self.eigenvalues - self.correction).real, dtype=float)

    @property
    def separation(self) -> FloatArray:
        """Modal separation (1/s), shape (n_t, k); see :func:`pair_separation`."""
        return pair_separation(self.eigenvalues)

    @cached_property
    def validity(self) -> FloatArray:
        r"""Validity ratio :math:`r_i` of the module notes (-), shape (n_t, k)."""
        C = np.abs(self.couplings)
        k = self.eigenvalues.shape[1]
        gap = np.abs(self.eigenvalues[:, :, None] - self.eigenvalues[:, None, :])
        with np.errstate(divide="ignore", invalid="ignore"):
            cross = np.sqrt(C * np.swapaxes(C, 1, 2)) / gap
            cross[:, np.arange(k), np.arange(k)] = 0.0
            own = np.abs(self.correction) / self.separation
        out = np.maximum(own, cross.max(axis=2))
        return np.asarray(np.where(np.isfinite(out), out, np.inf), dtype=float)

    @cached_property
    def d_left(self) -> ComplexArray:
        """Time derivative of :attr:`left` (1/s), from a cubic spline in ``t``."""
        if self.t.size < 4:
            raise ValueError(f"the spline derivative needs at least 4 times, got {self.t.size}")
        return np.asarray(CubicSpline(self.t, self.left, axis=0)(self.t, 1), dtype=complex)

    def block_validity(self, resolved: Sequence[int]) -> FloatArray:
        r"""Validity ratio of the ``resolved`` modes with the others taken as one block.

        Parameters
        ----------
        resolved : sequence of int
            Branches whose envelopes are used (e.g. the specified pairs). The remaining
            branches :math:`U` may pass through a turning point among themselves.

        Returns
        -------
        ndarray, shape (n_t, len(resolved))
            :math:`\max(|c_i|/\delta_i,\ r^{\rm cross}_i,\ \sqrt{|w_i'^T P_U v_i'|}
            /\min_{j\in U}|\lambda_i-\lambda_j|)` (module notes; the cross terms within
            the resolved set as in :attr:`validity`);
            equal to :attr:`validity` when ``resolved`` holds every branch.
        """
        k = self.eigenvalues.shape[1]
        res = [int(i) for i in resolved]
        if not res or len(set(res)) != len(res) or min(res) < 0 or max(res) >= k:
            raise ValueError(f"resolved={resolved!r} must hold distinct branches in 0..{k - 1}")
        rest = [j for j in range(k) if j not in res]
        if not rest:
            return np.asarray(self.validity[:, res], dtype=float)
        lam = self.eigenvalues
        C = np.abs(self.couplings[:, res][:, :, res])
        gap = np.abs(lam[:, res, None] - lam[:, None, res])
        with np.errstate(divide="ignore", invalid="ignore"):
            cross = np.sqrt(C * np.swapaxes(C, 1, 2)) / gap
            cross[:, np.arange(len(res)), np.arange(len(res))] = 0.0
            own = np.abs(self.correction[:, res]) / self.separation[:, res]
            P = np.eye(k) - np.einsum("nia,naj->nij", self.right[:, :, res],
                                      self.left[:, res, :])
            dv = self.d_right[:, :, res]
            dw = self.d_left[:, res, :]
            block = np.sqrt(np.abs(np.einsum("nai,nij,nja->na", dw, P, dv)))
            block = block / np.abs(lam[:, res, None] - lam[:, None, rest]).min(axis=2)
        out = np.maximum(np.maximum(own, cross.max(axis=2)), block)
        return np.asarray(np.where(np.isfinite(out), out, np.inf), dtype=float)

    @property
    def gauge_size(self) -> FloatArray:
        r""":math:`1/\|v_i\|` (-), shape (n_t, k): tends to zero where the gauge fails."""
        return np.asarray(1.0 / np.linalg.norm(self.right, axis=1), dtype=float)

    def amplitudes(self, x: ArrayLike) -> ComplexArray:
        """Modal amplitudes ``z = W x`` of states on the grid.

        Parameters
        ----------
        x : array_like, shape (n_t, k)
            States at :attr:`t` (same units as the matrices' states).

        Returns
        -------
        ndarray of complex, shape (n_t, k)
            ``z_i`` in the units of each mode's output state.
        """
        xx = np.asarray(x, dtype=float)
        if xx.shape != self.eigenvalues.shape:
            raise ValueError(f"x has shape {xx.shape}, expected {self.eigenvalues.shape}")
        return np.asarray(np.einsum("nij,nj->ni", self.left, xx), dtype=complex)

    def predicted_envelope(self, order: int = 1) -> FloatArray:
        r"""Envelope :math:`|z_i(t)|/|z_i(t_0)|` predicted by GMS, shape (n_t, k).

        Parameters
        ----------
        order : {0, 1}
            0: frozen rate :math:`\operatorname{Re}\lambda_i`; 1: with the slow correction,
            :math:`\exp\int \operatorname{Re}(\lambda_i - c_i)\,dt` (trapezoidal rule).
        """
        if order not in (0, 1):
            raise ValueError(f"order={order!r} must be 0 or 1")
        rate = self.eigenvalues.real if order == 0 else self.envelope_rate
        return np.asarray(np.exp(cumulative_trapezoid(rate, self.t, axis=0, initial=0.0)))


def _check_family(t: ArrayLike, A: ArrayLike) -> tuple[FloatArray, FloatArray]:
    tt = np.asarray(t, dtype=float)
    AA = np.asarray(A, dtype=float)
    if tt.ndim != 1 or tt.size < 1:
        raise ValueError(f"t must be a 1-D array of times, got shape {tt.shape}")
    if AA.ndim != 3 or AA.shape[0] != tt.size or AA.shape[1] != AA.shape[2]:
        raise ValueError(f"A must have shape (n_t, k, k) with n_t = {tt.size}, got {AA.shape}")
    if tt.size > 1 and not np.all(np.diff(tt) > 0):
        raise ValueError("t must be strictly increasing")
    if not (np.all(np.isfinite(tt)) and np.all(np.isfinite(AA))):
        raise ValueError("t and A must be finite")
    return tt, AA


def modal_family(t: ArrayLike, A: ArrayLike, output: int | Sequence[int] | None = None,
                 reference: ArrayLike | None = None,
                 state_scale: ArrayLike | None = None) -> ModalFamily:
    """Track and gauge-fix the modes of ``A(t)`` on a grid (see the module notes).

    Parameters
    ----------
    t : array_like, shape (n_t,)
        Strictly increasing times (s).
    A : array_like, shape (n_t, k, k)
        Real matrices (1/s) on ``t``.
    output : int or sequence of int, optional
        Gauge state of every mode (one int) or of each branch (``k`` ints, in branch order).
        Default: per mode the largest component of ``|v_i(t_0)| / state_scale``.
    reference : array_like of complex, shape (n_t, k), optional
        Eigenvalues to match at every time (branch ``i`` = nearest to ``reference[:, i]``);
        default continuous tracking (:func:`track_eigenvalues`).
    state_scale : array_like, shape (k,), optional
        Typical size of each state, used only for the default gauge choice.

    Returns
    -------
    ModalFamily

    Raises
    ------
    ValueError
        For bad shapes, a bad gauge state or a gauge component that is zero.
    """
    tt, AA = _check_family(t, A)
    n_t, k = AA.shape[0], AA.shape[1]
    lam_raw, v_raw = np.linalg.eig(AA)
    ref = None
    if reference is not None:
        ref = np.asarray(reference, dtype=complex)
        if ref.shape != (n_t, k):
            raise ValueError(f"reference has shape {ref.shape}, expected {(n_t, k)}")
    perm = track_eigenvalues(lam_raw, ref)
    lam = np.take_along_axis(lam_raw, perm, axis=1)
    V = np.take_along_axis(v_raw.astype(complex), perm[:, None, :], axis=2)
    if output is None:
        scale = np.ones(k) if state_scale is None else np.asarray(state_scale, dtype=float)
        if scale.shape != (k,) or not np.all(scale > 0):
            raise ValueError(f"state_scale must hold {k} positive sizes, got {scale!r}")
        out = np.argmax(np.abs(V[0]) / scale[:, None], axis=0).astype(np.intp)
    else:
        out = np.broadcast_to(np.asarray(output, dtype=np.intp), (k,)).copy()
        if np.any((out < 0) | (out >= k)):
            raise ValueError(f"output={output!r}: gauge states must lie in 0..{k - 1}")
    partner = _partners(lam[0])
    out = np.where(partner < np.arange(k), out[partner], out)  # a pair shares its gauge state
    comp = V[:, out, np.arange(k)]
    if np.any(np.abs(comp) == 0):
        n, i = np.argwhere(np.abs(comp) == 0)[0]
        raise ValueError(f"mode {i} has no component in its gauge state {out[i]} at t={tt[n]}")
    V = V / comp[:, None, :]
    W = np.linalg.inv(V)
    return ModalFamily(t=tt, eigenvalues=np.asarray(lam, dtype=complex),
                       right=np.asarray(V, dtype=complex), left=np.asarray(W, dtype=complex),
                       output=out, partner=partner)
