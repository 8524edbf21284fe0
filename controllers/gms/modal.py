r"""Modal toolkit: tracked, gauge-fixed modes and their first-order GMS slow correction.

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
:math:`g_i'/g_i` with it: the envelope rate refers to a chosen normalisation (the product
:math:`c_i v_i` of the first-order solution does not). Two gauges are offered, by the
``gauge`` argument of :func:`modal_family`:

- ``"component"`` (the designs' gauge): each eigenvector is scaled so that its component in a
  chosen *output* state :math:`k_i` is one, :math:`(v_i)_{k_i} = 1`, so :math:`z_i` is the
  mode's contribution to that output (for a complex pair the output contribution is
  :math:`2\operatorname{Re} z_i`, with envelope :math:`2|z_i|`). The conjugate member of a pair
  uses the same output, so :math:`v_{\bar\imath} = \bar v_i`. By default :math:`k_i` is the
  largest component of :math:`|v_i(t_0)|`, optionally in scaled states. It fails where that
  component passes through zero (:attr:`ModalFamily.gauge_size` reports :math:`1/\|v_i\|`,
  which then tends to zero).
- ``"reference"`` (the vector GMS solution's gauge, R 9.2): :math:`u_i^H v_i(t) = 1` with
  :math:`u_i = v_i(t_0)`, :math:`\|v_i(t_0)\| = 1` and its largest component real and positive
  (so a real eigenvector stays real and a conjugate pair stays conjugate). It fails only if
  :math:`v_i` turns through 90 degrees from its initial direction
  (:attr:`ModalFamily.alignment` is the cosine :math:`|u_i^H \hat v_i|`).

Left eigenvectors are the rows of :math:`V^{-1}` (``left="inverse"``), or the eigenvectors of
:math:`A^T` matched to the tracked eigenvalues and each normalised by :math:`w_i^T v_i = 1` on
its own (``left="transpose"``): then a simple eigenvalue's pair stays accurate while two
*other* eigenvalues coalesce, where the inverse would not be.

Tracking. Eigenvalues are put on continuous branches by
:func:`controllers.gms.tracking.track_branches` (linearly extrapolated prediction, conjugate
pairs kept on partner branches, :attr:`ModalFamily.partner`), or matched to given reference
values at every point. The derivative :math:`v_i'` is that of the cubic spline (not-a-knot)
through the gauge-fixed eigenvectors (``derivative="spline"``), or second-order differences on
the grid (``"differences"``, :func:`controllers.gms.clock.derivative`), so the grid must resolve
the family's variation.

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
from dataclasses import dataclass, replace
from functools import cached_property
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import cumulative_trapezoid
from scipy.interpolate import CubicSpline

from controllers.gms.clock import ComplexArray, FloatArray, IntArray, grid_derivative
from controllers.gms.gauges import component_gauge, reference_gauge, transpose_left
from controllers.gms.tracking import (
    Predictor,
    conjugate_partners,
    pair_separation,
    track_branches,
)

__all__ = [
    "DERIVATIVES",
    "GAUGES",
    "LEFT_VECTORS",
    "ModalFamily",
    "hold_after",
    "modal_family",
]

Gauge = Literal["component", "reference"]
GAUGES: tuple[str, ...] = ("component", "reference")
LeftVectors = Literal["inverse", "transpose"]
LEFT_VECTORS: tuple[str, ...] = ("inverse", "transpose")
Derivative = Literal["spline", "differences"]
DERIVATIVES: tuple[str, ...] = ("spline", "differences")


def hold_after(y: NDArray[Any], domain: NDArray[np.intp]) -> NDArray[Any]:
    """Copy of ``y`` (shape (N, n, ...)) with column ``j`` frozen from node ``domain[j]`` on.

    Past a clock's turning point its samples are meaningless (and may be infinite); holding the
    last good value keeps the grid integrals and differences of the nodes before it finite.

    Parameters
    ----------
    y : ndarray, shape (N, n, ...)
        Samples, clock index on axis 1.
    domain : ndarray of int, shape (n,)
        First bad node of each clock (``N`` if none).

    Returns
    -------
    ndarray
        The held copy.
    """
    out = np.array(y, copy=True)
    for j, d in enumerate(domain):
        if 0 < d < out.shape[0]:
            out[d:, j] = out[d - 1, j]
    return out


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
        ``right[n, :, i]`` is :math:`v_i(t_n)` in the family's gauge.
    left : ndarray of complex, shape (n_t, k, k)
        ``left[n, i, :]`` is :math:`w_i(t_n)`, with :math:`w_i^T v_i = 1`.
    output : ndarray of int, shape (k,)
        Gauge state :math:`k_i` of each mode (component gauge; ``-1`` in the reference gauge).
    partner : ndarray of int, shape (k,)
        Conjugate partner branch of each mode at ``t[0]`` (itself for a real mode).
    alignment : ndarray, shape (n_t, k)
        :math:`|u_i^H \hat v_i|`, the cosine between :math:`v_i(t)` and :math:`v_i(t_0)` (-).
    gauge : {"component", "reference"}
        The eigenvectors' normalisation.
    derivative : {"spline", "differences"}
        How :attr:`d_right` and :attr:`d_left` are taken.
    """

    t: FloatArray
    eigenvalues: ComplexArray
    right: ComplexArray
    left: ComplexArray
    output: IntArray
    partner: IntArray
    alignment: FloatArray
    gauge: Gauge = "component"
    derivative: Derivative = "spline"

    def _rate(self, y: ComplexArray) -> ComplexArray:
        if self.derivative == "differences":
            return np.asarray(grid_derivative(y, self.t), dtype=complex)
        if self.t.size < 4:
            raise ValueError(f"the spline derivative needs at least 4 times, got {self.t.size}")
        return np.asarray(CubicSpline(self.t, y, axis=0)(self.t, 1), dtype=complex)

    @cached_property
    def d_right(self) -> ComplexArray:
        """Time derivative of :attr:`right` (1/s), by the family's :attr:`derivative` rule."""
        return self._rate(self.right)

    def held(self, domain: NDArray[np.intp]) -> ModalFamily:
        """The family with mode ``j`` frozen from node ``domain[j]`` on (:func:`hold_after`).

        Parameters
        ----------
        domain : ndarray of int, shape (k,)
            First node past each mode's first turning point (``n_t`` if none).

        Returns
        -------
        ModalFamily
            Derivatives and corrections are recomputed from the held samples.
        """
        right = np.swapaxes(hold_after(np.swapaxes(self.right, 1, 2), domain), 1, 2)
        return replace(self, eigenvalues=hold_after(self.eigenvalues, domain), right=right,
                       left=hold_after(self.left, domain))

    @cached_property
    def couplings(self) -> ComplexArray:
        r""":math:`C_{ij} = w_i^T v_j'` (1/s), shape (n_t, k, k); diagonal: :attr:`correction`."""
        return np.asarray(self.left @ self.d_right, dtype=complex)

    @cached_property
    def correction(self) -> ComplexArray:
        r"""Slow correction :math:`c_i = w_i^T v_i'` (1/s) in the family's gauge, shape (n_t, k).

        The first-order slow factor of mode ``i`` is :math:`\exp(-\int c_i\,dt)`.
        """
        return np.asarray(np.einsum("nir,nri->ni", self.left, self.d_right), dtype=complex)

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
        """Time derivative of :attr:`left` (1/s), by the family's :attr:`derivative` rule."""
        return self._rate(self.left)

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
                 state_scale: ArrayLike | None = None, *,
                 gauge: Gauge = "component", left: LeftVectors = "inverse",
                 derivative: Derivative = "spline", predictor: Predictor = "linear",
                 pairs: bool = True) -> ModalFamily:
    """Track and gauge-fix the modes of ``A(t)`` on a grid (see the module notes).

    Parameters
    ----------
    t : array_like, shape (n_t,)
        Strictly increasing times (s).
    A : array_like, shape (n_t, k, k)
        Real matrices (1/s) on ``t``.
    output : int or sequence of int, optional
        Component gauge: gauge state of every mode (one int) or of each branch (``k`` ints, in
        branch order). Default: per mode the largest component of ``|v_i(t_0)| / state_scale``.
    reference : array_like of complex, shape (n_t, k), optional
        Eigenvalues to match at every time (branch ``i`` = nearest to ``reference[:, i]``);
        default continuous tracking (:func:`controllers.gms.tracking.track_branches`).
    state_scale : array_like, shape (k,), optional
        Typical size of each state, used only for the default component-gauge choice.
    gauge : {"component", "reference"}
        Eigenvector normalisation (module notes).
    left : {"inverse", "transpose"}
        How the left eigenvectors are found (module notes).
    derivative : {"spline", "differences"}
        How eigenvector derivatives are taken.
    predictor : {"previous", "linear"}
        Tracking prediction (:func:`~controllers.gms.tracking.track_branches`).
    pairs : bool
        Keep conjugate pairs on partner branches while tracking.

    Returns
    -------
    ModalFamily

    Raises
    ------
    ValueError
        For bad shapes, an unknown option, a bad gauge state or a gauge component that is zero.
    """
    for name, value, allowed in (("gauge", gauge, GAUGES), ("left", left, LEFT_VECTORS),
                                 ("derivative", derivative, DERIVATIVES)):
        if value not in allowed:
            raise ValueError(f"{name}={value!r} must be one of {allowed}")
    tt, AA = _check_family(t, A)
    n_t, k = AA.shape[0], AA.shape[1]
    lam_raw, v_raw = np.linalg.eig(AA)
    ref = None
    if reference is not None:
        ref = np.asarray(reference, dtype=complex)
        if ref.shape != (n_t, k):
            raise ValueError(f"reference has shape {ref.shape}, expected {(n_t, k)}")
    perm = track_branches(lam_raw, tt, predictor=predictor, reference=ref, pairs=pairs)
    lam = np.asarray(np.take_along_axis(lam_raw, perm, axis=1), dtype=complex)
    V = np.take_along_axis(v_raw.astype(complex), perm[:, None, :], axis=2)  # unit columns
    if gauge == "reference":
        out = np.full(k, -1, dtype=np.intp)
        V = reference_gauge(V)
    else:
        V, out = component_gauge(tt, V, lam[0], output, state_scale)
    W = np.linalg.inv(V) if left == "inverse" else transpose_left(AA, lam, V)
    unit = V / np.linalg.norm(V, axis=1, keepdims=True)
    alignment = np.abs(np.einsum("rj,irj->ij", unit[0].conj(), unit))
    return ModalFamily(t=tt, eigenvalues=lam, right=np.asarray(V, dtype=complex),
                       left=np.asarray(W, dtype=complex), output=out,
                       partner=conjugate_partners(lam[0]), alignment=alignment,
                       gauge=gauge, derivative=derivative)
