r"""One minor-circle loop's design data: the model on a refined grid, targets and placement.

Every schedule of :mod:`controllers.design.minor_circle` starts from a :class:`LoopDesign`:
the loop's block matrices on the model's grid refined :data:`REFINE` times, the specified
frequencies and target poles, the open-loop turning points, and the loop's placement (the
longitudinal elevon by Ackermann's formula, the lateral loop-at-a-time aileron/rudder design,
the fast pair alone by modal placement when the slow pair is left open, or both pairs with
both inputs by eigenstructure assignment: thrust and elevon, aileron and rudder); the theory
is in the module notes of :mod:`controllers.design.minor_circle`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import CubicSpline

from controllers.design.eigenstructure import eigenstructure_place
from controllers.design.mode_spec import (
    GAUGE_STATES,
    LOOPS,
    PAIRS,
    ModeSpec,
    open_loop,
    slow_pair,
    target_poles,
)
from controllers.design.placement import (
    acker,
    characteristic_polynomial,
    modal_place,
    pair_coefficients,
)
from controllers.design.slow_taper import cap_slow_gain, taper_slow
from controllers.gms.clock import ComplexArray, FloatArray
from controllers.gms.modal import ModalFamily, modal_family
from controllers.gms.turning_points import locate_sign_changes

__all__ = [
    "LATERAL_SEQUENCES",
    "METHODS",
    "REFINE",
    "LTVLike",
    "LoopDesign",
    "desired_vectors",
    "loop_design",
    "loop_inputs",
]

Sequence_ = Literal["aileron_first", "rudder_first"]
Method = Literal["loop_at_a_time", "eigenstructure"]

LATERAL_SEQUENCES: tuple[str, ...] = ("aileron_first", "rudder_first")
"""Loop-at-a-time orders of the lateral design (module notes)."""
METHODS: tuple[str, ...] = ("loop_at_a_time", "eigenstructure")
"""Placements: ``"loop_at_a_time"`` (one input per step: the elevon alone for ``"long"``, the
aileron then the rudder for ``"lat"``), ``"eigenstructure"`` (both pairs with both inputs at
once: thrust and elevon for ``"long"``, aileron and rudder for ``"lat"``; module notes of
:mod:`controllers.design.minor_circle`)."""
REFINE = 16
"""Fine-grid points per interval of the model's time grid."""


class LTVLike(Protocol):
    """What a design needs from a model: a time grid and the block matrices."""

    @property
    def t(self) -> FloatArray:
        """Time grid (s)."""
        ...

    def matrices(self, t: ArrayLike, block: str = ...) -> tuple[FloatArray, FloatArray]:
        """``A(t), B(t)`` of a block (``"long"``: inputs ``[T, delta_e]``; ``"lat"``)."""
        ...


def _place_loop(A: FloatArray, B: FloatArray, loop: str, poles: ComplexArray,
                sequence: str, omega_ref: FloatArray) -> FloatArray:
    """Gains ``(n, m, 4)`` placing ``poles`` (n, 4) with the loop's design (module notes)."""
    n = A.shape[0]
    coeffs = characteristic_polynomial(poles)
    if loop == "long":
        return acker(A, B[:, :, 1], coeffs, omega_ref)[:, None, :]
    first, second = (0, 1) if sequence == "aileron_first" else (1, 0)
    sub = [1, 3] if sequence == "aileron_first" else [0, 2]
    pair = poles[:, 2:] if sequence == "aileron_first" else poles[:, :2]
    c2 = np.stack([np.ones(n), *pair_coefficients(pair)], axis=-1)
    A2 = A[:, sub][:, :, sub]
    k2 = acker(A2, B[:, sub, first], c2, omega_ref)
    K = np.zeros((n, 2, 4))
    K[:, first, sub] = k2
    A1 = A - np.einsum("ni,nj->nij", B[:, :, first], K[:, first])
    K[:, second] = acker(A1, B[:, :, second], coeffs, omega_ref)
    return K


def _fine_grid(t: FloatArray) -> FloatArray:
    tt = np.asarray(t, dtype=float)
    u = np.linspace(0.0, 1.0, REFINE + 1)[:-1]
    return np.append((tt[:-1, None] + np.diff(tt)[:, None] * u).ravel(), tt[-1])


def desired_vectors(loop: str) -> tuple[FloatArray, FloatArray]:
    """Desired eigenvectors and the entries specified, ``(4, 4)`` each, of the eigenstructure.

    Column ``j`` belongs to target ``j`` (fast+, fast-, slow+, slow-); each pair's vector has
    a one in its gauge state (:data:`~controllers.design.mode_spec.GAUGE_STATES`). For
    ``"lat"`` it also has a zero in the other pair's gauge state, which the two inputs meet
    exactly: the Dutch roll without bank and the roll/spiral without sideslip. For ``"long"``
    only the gauge entry is specified, and the input freedom left goes to the least weighted
    input (module notes of :mod:`controllers.design.minor_circle`).
    """
    fast, slow = GAUGE_STATES[loop]
    desired = np.zeros((4, 4))
    desired[fast, :2] = 1.0
    desired[slow, 2:] = 1.0
    mask = np.zeros((4, 4))
    mask[fast, :2] = 1.0
    mask[slow, 2:] = 1.0
    if loop == "lat":
        mask[slow, :2] = 1.0
        mask[fast, 2:] = 1.0
    return desired, mask


def _input_units(B: FloatArray, input_scale: FloatArray | None) -> FloatArray:
    """Units ``(n, 2)`` of the two inputs: ``input_scale``, or each column of ``B`` unit long."""
    return (np.linalg.norm(B, axis=1) if input_scale is None
            else np.broadcast_to(np.asarray(input_scale, dtype=float), (B.shape[0], 2)))


def _place_eigenstructure(A: FloatArray, B: FloatArray, loop: str, poles: ComplexArray,
                          input_scale: FloatArray | None, cap: bool = False) -> FloatArray:
    """Gains ``(n, 2, 4)`` placing all four ``poles`` with :func:`desired_vectors`.

    The inputs are measured in ``input_scale`` (default: each column of ``B`` scaled to unit
    length; the thrust is in N, the surfaces in rad). Where the specified entries are met
    exactly (``"lat"``) the scaling changes nothing but the conditioning; where the input
    freedom is left (``"long"``) the least-squares choice is the smallest input in these units.
    With ``cap`` the slow pair's share of the gain is capped
    (:func:`controllers.design.slow_taper.cap_slow_gain`).
    """
    scale = _input_units(B, input_scale)
    desired, mask = desired_vectors(loop)
    res = eigenstructure_place(A, B * scale[:, None, :], poles, desired, mask)
    K = cap_slow_gain(A, res.K, res.vectors)[0] if cap else res.K
    return np.asarray(K * scale[:, :, None], dtype=float)


def _place(A: FloatArray, B: FloatArray, loop: str, slow: str, poles: ComplexArray,
           sequence: str, omega_ref: FloatArray, method: str = "loop_at_a_time",
           input_scale: FloatArray | None = None, cap: bool = False) -> FloatArray:
    """Gains ``(n, m, 4)``: both pairs (``"placed"``) or the fast pair only (``"open"``).

    ``B`` holds the block's two input columns; the gains are on the inputs of
    :func:`loop_inputs`. ``cap``: the eigenstructure design's slow gain capped
    (:mod:`controllers.design.slow_taper`).
    """
    if method == "eigenstructure":
        return _place_eigenstructure(A, B[:, :, loop_inputs(loop, method)], loop, poles,
                                     input_scale, cap)
    if slow == "placed":
        return _place_loop(A, B, loop, poles, sequence, omega_ref)
    K = np.zeros((A.shape[0], 1 if loop == "long" else 2, 4))
    K[:, -1] = modal_place(A, B[:, :, 1], poles[:, :2])  # elevon, or rudder for "lat"
    return K


@dataclass(frozen=True, eq=False)
class LoopDesign:
    """Data shared by every schedule of one model, loop and specification.

    Attributes
    ----------
    ltv : LTVLike
        Model.
    loop : {"long", "lat"}
        Loop.
    spec : ModeSpec
        Specification.
    slow : {"placed", "open"}
        Whether the slow pair is placed.
    sequence : str
        Lateral loop-at-a-time order.
    method : {"loop_at_a_time", "eigenstructure"}
        Placement (:data:`METHODS`).
    input_scale : ndarray of shape (2,) or None
        Units of the two inputs of an eigenstructure design (its least-input choice).
    t : ndarray, shape (n,)
        Refined design grid (s).
    A, B : ndarray
        Block matrices on ``t`` (SI).
    omega : ndarray, shape (n, 2)
        Specified frequencies of the (fast, slow) pair (rad/s).
    open_eigenvalues : ndarray of complex, shape (n, 4)
        Open-loop frozen eigenvalues (1/s).
    turning_points : tuple of (str, float)
        Open-loop turning points (pair name, time in s).
    slow_weight : ndarray, shape (n,), or None
        The slow pair's taper weight ``w``
        (:func:`controllers.design.slow_taper.taper_slow`), None without the taper.
    """

    ltv: LTVLike
    loop: str
    spec: ModeSpec
    slow: str
    sequence: str
    method: str
    input_scale: FloatArray | None
    t: FloatArray
    A: FloatArray
    B: FloatArray
    omega: FloatArray
    open_eigenvalues: ComplexArray
    turning_points: tuple[tuple[str, float], ...]
    slow_weight: FloatArray | None = None

    @property
    def inputs(self) -> list[int]:
        """Columns of the block's ``B`` the design uses (:func:`loop_inputs`)."""
        return loop_inputs(self.loop, self.method)

    @property
    def specified(self) -> list[int]:
        """Specified pairs (0 fast, 1 slow)."""
        return [0, 1] if self.slow == "placed" else [0]

    @property
    def open_slow(self) -> ComplexArray | None:
        """Open-loop slow pair ``(n, 2)`` when it is left open, else None."""
        return slow_pair(self.open_eigenvalues) if self.slow == "open" else None

    @property
    def poles(self) -> ComplexArray:
        """Target poles ``(n, 4)`` on :attr:`t` (1/s)."""
        return target_poles(self.omega, self.spec.zeta, self.open_slow)

    def place(self, poles: ComplexArray) -> FloatArray:
        """Gains ``(n, m, 4)`` on :attr:`t` placing ``poles`` with the loop's design."""
        return _place(self.A, self.B, self.loop, self.slow, poles, self.sequence,
                      self.omega[:, 0], self.method, self.input_scale, self.spec.slow_taper)

    def omega_at(self, t: ArrayLike) -> FloatArray:
        """Specified frequencies ``(..., 2)`` (rad/s) at times ``t`` (s), by cubic spline."""
        return np.asarray(CubicSpline(self.t, self.omega, axis=0)(np.asarray(t, dtype=float)))

    def targets_at(self, t: ArrayLike) -> tuple[ComplexArray, FloatArray, FloatArray,
                                                  FloatArray]:
        """Targets ``(n, 4)``, ``A``, ``B`` and ``omega`` at times ``t`` (1-D, s)."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        A, B = self.ltv.matrices(tt, self.loop)
        A = np.asarray(A, dtype=float)
        om = self.omega_at(tt)
        lam = open_loop(A)[0] if self.slow == "open" else None
        return (target_poles(om, self.spec.zeta, None if lam is None else slow_pair(lam)), A,
                np.asarray(B, dtype=float), om)

    def reference_gains(self, t: ArrayLike) -> FloatArray:
        """Order-0 gains (the specified frozen closed loop) at times ``t`` (s).

        Shape ``t.shape + (m, 4)``, SI.
        """
        poles, A, B, om = self.targets_at(t)
        K = _place(A, B, self.loop, self.slow, poles, self.sequence, om[:, 0], self.method,
                   self.input_scale, self.spec.slow_taper)
        return K.reshape(*np.shape(t), *K.shape[1:])

    def targets(self, t: ArrayLike) -> ComplexArray:
        """Target closed-loop poles ``(..., 4)`` (1/s): fast pair, then slow pair.

        An ``"open"`` slow pair's targets are the open-loop frozen eigenvalues at ``t``.
        """
        tt = np.asarray(t, dtype=float)
        return self.targets_at(tt.ravel())[0].reshape(*tt.shape, 4)

    def sigma(self, t: ArrayLike) -> FloatArray:
        """Specified envelope decay rates ``(..., 2)`` (1/s) of the (fast, slow) pair.

        NaN for an unspecified (``"open"``) slow pair.
        """
        out = np.asarray(self.spec.zeta * self.omega_at(t), dtype=float)
        if self.slow == "open":
            out[..., 1] = np.nan
        return out

    def closed_loop(self, K: FloatArray) -> FloatArray:
        """Closed-loop matrices ``A - B K`` on :attr:`t` for gains ``K`` (n, m, 4)."""
        return np.asarray(self.A - np.einsum("nim,nmj->nij", self.B[:, :, self.inputs], K),
                          dtype=float)

    def modes(self, K: FloatArray, poles: ComplexArray) -> ModalFamily:
        """Closed-loop modal family (component gauge), branches matched to ``poles``."""
        fast, slow = GAUGE_STATES[self.loop]
        return modal_family(self.t, self.closed_loop(K), output=[fast, fast, slow, slow],
                            reference=poles)

    def validity(self, fam: ModalFamily) -> FloatArray:
        """Validity ratio ``(n, 2)`` per pair; NaN for an unspecified pair (module notes)."""
        branches = [b for j in self.specified for b in (2 * j, 2 * j + 1)]
        r = fam.block_validity(branches).reshape(-1, len(self.specified), 2).max(axis=2)
        out = np.full((self.t.size, 2), np.nan)
        out[:, self.specified] = r
        return out


def loop_inputs(loop: str, method: str = "loop_at_a_time") -> list[int]:
    """Columns of the block's ``B`` a loop design uses.

    The elevon (``"long"``; thrust and elevon with ``method="eigenstructure"``), or the
    aileron and rudder (``"lat"``).
    """
    return [1] if loop == "long" and method != "eigenstructure" else [0, 1]


def loop_design(ltv: LTVLike, loop: str, spec: ModeSpec | None, sequence: str,
                method: str = "loop_at_a_time", input_scale: ArrayLike | None = None
                ) -> LoopDesign:
    """The design data of one model, loop and specification on the model's refined grid.

    Parameters
    ----------
    ltv : LTVLike
        Model.
    loop : {"long", "lat"}
        Loop.
    spec : ModeSpec or None
        Specification (default :class:`ModeSpec`).
    sequence : {"aileron_first", "rudder_first"}
        Lateral loop-at-a-time order.
    method : {"loop_at_a_time", "eigenstructure"}
        Placement (:data:`METHODS`). ``"eigenstructure"`` places both pairs, so a spec with
        ``slow="auto"`` means ``"placed"`` for it and ``slow="open"`` is refused.
    input_scale : array_like of 2 positive floats, optional
        The eigenstructure design's input units (for ``"long"``: N of thrust, rad of elevon),
        in which its least-input choice is made (default: unit columns of ``B``).

    Returns
    -------
    LoopDesign

    Raises
    ------
    ValueError
        Naming a bad loop, sequence, method, specification, input scale or model grid.
    """
    if loop not in LOOPS:
        raise ValueError(f"loop={loop!r}: use one of {LOOPS}")
    if sequence not in LATERAL_SEQUENCES:
        raise ValueError(f"sequence={sequence!r}: use one of {LATERAL_SEQUENCES}")
    if method not in METHODS:
        raise ValueError(f"method={method!r}: use one of {METHODS}")
    spec = ModeSpec() if spec is None else spec
    if not isinstance(spec, ModeSpec):
        raise ValueError(f"spec={spec!r} must be a ModeSpec")
    slow = spec.slow_mode(loop)
    if method == "eigenstructure":
        if spec.slow == "open":
            raise ValueError("method='eigenstructure' places both pairs: it needs "
                             "spec.slow='auto' or 'placed', not 'open'")
        slow = "placed"
    scale = None
    if input_scale is not None:
        try:
            scale = np.asarray(input_scale, dtype=float)
        except (TypeError, ValueError):
            scale = np.full(1, np.nan)
        if method != "eigenstructure" or scale.shape != (2,) or not np.all(np.isfinite(scale)) \
                or not np.all(scale > 0):
            raise ValueError(f"input_scale={input_scale!r} must be two positive finite numbers, "
                             "for method='eigenstructure' only")
    tg = np.asarray(ltv.t, dtype=float)
    if tg.ndim != 1 or tg.size < 2 or not np.all(np.diff(tg) > 0):
        raise ValueError("the model's time grid must be strictly increasing with >= 2 points")
    t = _fine_grid(tg)
    A, B = ltv.matrices(t, loop)
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    if A.shape != (t.size, 4, 4) or B.shape != (t.size, 4, 2):
        raise ValueError(f"block {loop!r} must give A (n, 4, 4) and B (n, 4, 2), got "
                         f"{A.shape} and {B.shape}")
    lam, of, os_, df, ds = open_loop(A)
    names = PAIRS[loop]
    tps = tuple(sorted([(names[0], x) for x in locate_sign_changes(t, df).tolist()]
                       + [(names[1], x) for x in locate_sign_changes(t, ds).tolist()],
                       key=lambda p: p[1]))
    omega, weight = spec.frequencies(of, os_), None
    if spec.slow_taper and slow == "placed":
        units = _input_units(B[:, :, loop_inputs(loop, method)], scale)

        def place(poles: ComplexArray) -> FloatArray:
            K = _place(A, B, loop, "placed", poles, sequence, omega[:, 0], method, scale)
            return np.asarray(K / units[:, : K.shape[1], None], dtype=float)

        omega, weight = taper_slow(place, omega, os_, spec.zeta)
    return LoopDesign(ltv, loop, spec, slow, sequence, method, scale, t, A, B, omega, lam, tps,
                      weight)
