r"""GMS-scheduled and frozen-scheduled state feedback of the minor-circle loops.

Both loops of :func:`hypergym.models.minor_circle.minor_circle_ltv` are closed by
``u = -K(t) x`` (SI states; ``u`` in rad):

* ``"long"``: states ``(u (m/s), alpha (rad), q (rad/s), theta (rad))``, the elevon only
  (``m = 1``; thrust is not used). Single input: the gain placing four poles is unique
  (Ackermann's formula).
* ``"lat"``: states ``(beta (rad), p (rad/s), r (rad/s), phi (rad))``, inputs
  ``[delta_a, delta_r]`` (``m = 2``), designed loop at a time (:data:`LATERAL_SEQUENCES`).
  Default ``"aileron_first"``: (1) the aileron alone on the roll approximation
  ``p' = L_p p + L_a delta_a, phi' = p`` places the slow (roll/spiral) target pair, then
  (2) the rudder, single input on the 4-state loop left by step 1, places all four targets
  exactly. ``"rudder_first"``: (1) the rudder on ``(beta, r)`` places the Dutch-roll pair,
  (2) the aileron places all four. Each step is single-input, hence unique and smooth in
  ``t``. Both orders were tried on r_bar = 0.5, eps = 1e-3: aileron-first needs at most
  3.9 rad/rad (rudder on beta and r, aileron at most 0.11), rudder-first 6.4 rad/rad (aileron on
  beta) and 4.9 (rudder), with the same largest gain in balanced units (30 against 31).
  Aileron-first is the default: its gains are smaller and the aileron, which step 1 sizes on
  the roll approximation alone, is left almost unused, while rudder-first sizes the rudder on
  ``(beta, r)`` ignoring its large roll power (``B_p/B_r`` about -4), which the aileron must
  then undo.

Specification (:class:`ModeSpec`)
---------------------------------
From the frozen open-loop eigenvalues, split by modulus into the fast pair
:math:`\lambda_{1,2}` (short period / Dutch roll) and the slow pair :math:`\lambda_{3,4}`
(phugoid / roll-spiral), with the frequencies :math:`\Omega_f = \sqrt{|\lambda_1\lambda_2|}`
and :math:`\Omega_s = \sqrt{|\lambda_3\lambda_4|}` (products of a pair, hence continuous where
the pair turns from complex to two real roots, the open-loop turning points):

.. math::

    \omega_f = \kappa\,\Omega_f, \qquad
    \omega_s = \sqrt{\Omega_s^2 + (\phi\,\Omega_f)^2}, \qquad
    p = \omega(-\zeta \pm j\sqrt{1 - \zeta^2}), \qquad \sigma = \zeta\,\omega .

The slow pair's open-loop frequency is tiny (phugoid about 0.005 rad/s: an envelope time of
five minutes, longer than a 56 s episode), so the floor ``phi * Omega_f`` (default
``phi = 0.25``, a factor ``kappa/phi = 8`` below the fast target, so the pairs stay well
separated) makes the slow loop act within the episode; the root-sum-square keeps
:math:`\omega_s` smooth (a ``max`` would put a kink into its derivative, which the first-order
design differentiates). Each target pair is complex (``zeta < 1``), so a closed loop with
both pairs placed has no turning point.

Slow pair (:attr:`ModeSpec.slow`). ``"placed"`` places the slow pair at the targets above;
``"open"`` leaves it at its open-loop frozen eigenvalues :math:`\lambda_{3,4}(t)` (continuous
through their turning point: only their sum and product enter the design) and places only
the fast pair. ``"auto"`` (default) is ``"open"`` for ``"long"`` and ``"placed"`` for
``"lat"``. Why the phugoid is left open: in the decoupled longitudinal block the pitch
attitude obeys ``theta' = q cos(phi) + ...``, and on banked circles (r_bar = 0.5) the nominal
bank passes 90 deg (t = 46 s at eps = 1e-3): there the elevon cannot move ``theta``, the
phugoid's modal controllability (:func:`modal_controllability`) falls to 2e-5 and the
elevon-only gains placing it reach 1e6 (``K_theta``), 100 to 300 even on r_bar = 1; the
speed/attitude (phugoid) loop belongs to thrust, which these designs do not use. With
``"open"`` the gain feeds back only the fast pair's modal amplitudes (single input: the
closed loop is block triangular in modal coordinates),

.. math::

    K = \sum_{i \in \{1,2\}} \frac{(\lambda_i - p_1)(\lambda_i - p_2)}
        {(\lambda_i - \lambda_{\bar\imath})\, w_i^T b}\; w_i^T ,

(left eigenvectors :math:`w_i` of the open loop, :math:`\bar\imath` the partner), which
moves :math:`\lambda_{1,2}` to :math:`p_{1,2}`, keeps :math:`\lambda_{3,4}` exactly and needs
only the fast pair to be controllable; ``"lat"`` with ``"open"`` places the Dutch roll
with the rudder alone this way.

Schedules
---------
* :func:`gms_schedule`, order 0: the targets placed on the frozen ``A(t), B(t)`` at every
  time (the gains are analytic in the model's spline coefficients; evaluated on a fine grid,
  16 points per profile interval, and splined). Order 1: with the closed loop's modes
  :math:`A_{cl} v_i = p_i v_i` (gauge of :mod:`controllers.gms.modal`: the component in the
  pair's output state is one; alpha and u for the short period and phugoid, beta and phi for
  the Dutch roll and roll/spiral), each modal envelope grows at
  :math:`\operatorname{Re} p_i - \operatorname{Re}(w_i^T v_i')`. The placed real parts are
  shifted to :math:`-\sigma_i + \operatorname{Re}(w_i^T v_i')` so that each envelope decays
  at exactly :math:`\sigma_i` to first order. The shift :math:`s` solves the fixed point
  :math:`s = F(s)` (:math:`F`: the correction of the loop placed at ``target + s``), iterated
  as :math:`s \leftarrow s + \alpha (F(s) - s)` with :math:`\alpha = 1` halved whenever the
  residual grows (at most :data:`N_ITERATIONS` evaluations). Only specified pairs are
  corrected: an ``"open"`` slow pair, which passes through its open-loop turning point, has
  no specified rate and keeps its open-loop eigenvalues. Where the validity ratio of a
  specified pair (:meth:`~controllers.gms.modal.ModalFamily.block_validity`, the open pair
  taken as one block, so its turning point does not count) exceeds ``r_max``, its shift is
  tapered linearly to zero at ``2 r_max`` (order 0 there).
* :func:`frozen_schedule`: the order-0 design at ``n_points`` frozen times, gains
  interpolated (classical gain scheduling).

Controllability
---------------
:func:`modal_controllability` gives, per pair and time, the smallest modal input cosine
:math:`\|w_i^T \hat B\| / (\|w_i\|\,\|\hat B\|)` of the pair's members in the balanced
coordinates of the design (``A`` diagonally balanced, ``\hat B = S^{-1} B``; zero for an
uncontrollable mode, PBH). Schedules store it in ``info["controllability"]`` and warn,
naming the time span, where it falls below :data:`CONTROLLABILITY_TOL`.

Specification deviation
-----------------------
:func:`spec_deviation` projects a flown episode on the modes of the order-0 specified closed
loop :math:`A - B K_0` (left eigenvectors :math:`w_i`, same gauge), :math:`z_i = w_i^T x`,
and compares per pair (the member with positive imaginary part)

.. math::

    d_i = \max_{t \in T_i}\left|\ln\frac{|z_i(t)|/|z_i(t_0)|}
          {\exp\left(-\int_{t_0}^{t}\sigma_i\,dt\right)}\right|, \qquad
    T_i = \left\{t : e^{-\int_{t_0}^t \sigma_i} > 10^{-3}\right\},

returning :math:`\max_i d_i` over the specified pairs (an ``"open"`` slow pair has no
specification: its ``per_pair`` entry is NaN). A pair whose initial contribution to the
state (in balanced units, :math:`2|z_i| \|S^{-1} v_i\|`) is below 5 % of the other pair's is
not measured (NaN).
A design meets the specification within 25 % when :math:`d \le \ln 1.25`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Literal, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import cumulative_trapezoid
from scipy.interpolate import CubicSpline, interp1d

from controllers.design.mode_spec import (
    GAUGE_STATES,
    LOOPS,
    PAIRS,
    Loop,
    ModeSpec,
    open_loop,
    slow_pair,
    target_poles,
)
from controllers.design.placement import (
    acker,
    balance,
    characteristic_polynomial,
    modal_controllability,
    modal_place,
    pair_coefficients,
)
from controllers.gms.modal import ModalFamily, modal_family
from controllers.gms.turning_points import locate_sign_changes

__all__ = [
    "CONTROLLABILITY_TOL",
    "LATERAL_SEQUENCES",
    "LOOPS",
    "LTVLike",
    "MIMOGainSchedule",
    "ModeSpec",
    "SpecDeviation",
    "frozen_schedule",
    "gms_schedule",
    "modal_controllability",
    "spec_deviation",
]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]
Sequence_ = Literal["aileron_first", "rudder_first"]

LATERAL_SEQUENCES: tuple[str, ...] = ("aileron_first", "rudder_first")
"""Loop-at-a-time orders of the lateral design (module notes)."""
REFINE = 16
"""Fine-grid points per interval of the model's time grid."""
N_ITERATIONS = 8
"""Most correction evaluations of the first-order fixed point (module notes)."""
FIXED_POINT_TOL = 1e-3
"""The fixed point stops when its residual is below this fraction of the smallest sigma."""
CONTROLLABILITY_TOL = 1e-3
"""Modal controllability below which a schedule warns (module notes)."""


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


def _place(A: FloatArray, B: FloatArray, loop: str, slow: str, poles: ComplexArray,
           sequence: str, omega_ref: FloatArray) -> FloatArray:
    """Gains ``(n, m, 4)``: both pairs (``"placed"``) or the fast pair only (``"open"``)."""
    if slow == "placed":
        return _place_loop(A, B, loop, poles, sequence, omega_ref)
    K = np.zeros((A.shape[0], 1 if loop == "long" else 2, 4))
    K[:, -1] = modal_place(A, B[:, :, 1], poles[:, :2])  # elevon, or rudder for "lat"
    return K


@dataclass(frozen=True, eq=False)
class _Design:
    """Data shared by every schedule of one model, loop and specification."""

    ltv: LTVLike
    loop: str
    spec: ModeSpec
    slow: str
    sequence: str
    t: FloatArray
    A: FloatArray
    B: FloatArray
    omega: FloatArray
    open_eigenvalues: ComplexArray
    turning_points: tuple[tuple[str, float], ...]

    @property
    def specified(self) -> list[int]:
        """Specified pairs (0 fast, 1 slow)."""
        return [0, 1] if self.slow == "placed" else [0]

    @property
    def open_slow(self) -> ComplexArray | None:
        return slow_pair(self.open_eigenvalues) if self.slow == "open" else None

    @property
    def poles(self) -> ComplexArray:
        return target_poles(self.omega, self.spec.zeta, self.open_slow)

    def place(self, poles: ComplexArray) -> FloatArray:
        return _place(self.A, self.B, self.loop, self.slow, poles, self.sequence,
                      self.omega[:, 0])

    def omega_at(self, t: ArrayLike) -> FloatArray:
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

    def gains0(self, t: ArrayLike) -> FloatArray:
        """Order-0 gains at arbitrary times ``t`` (s), shape ``t.shape + (m, 4)``."""
        poles, A, B, om = self.targets_at(t)
        K = _place(A, B, self.loop, self.slow, poles, self.sequence, om[:, 0])
        return K.reshape(*np.shape(t), *K.shape[1:])

    def closed_loop(self, K: FloatArray) -> FloatArray:
        return np.asarray(self.A - np.einsum("nim,nmj->nij", self.B[:, :, _inputs(self.loop)],
                                             K), dtype=float)

    def modes(self, K: FloatArray, poles: ComplexArray) -> ModalFamily:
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


def _inputs(loop: str) -> list[int]:
    return [1] if loop == "long" else [0, 1]


def _design(ltv: LTVLike, loop: str, spec: ModeSpec | None, sequence: str) -> _Design:
    if loop not in LOOPS:
        raise ValueError(f"loop={loop!r}: use one of {LOOPS}")
    if sequence not in LATERAL_SEQUENCES:
        raise ValueError(f"sequence={sequence!r}: use one of {LATERAL_SEQUENCES}")
    spec = ModeSpec() if spec is None else spec
    if not isinstance(spec, ModeSpec):
        raise ValueError(f"spec={spec!r} must be a ModeSpec")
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
    return _Design(ltv, loop, spec, spec.slow_mode(loop), sequence, t, A, B,
                   spec.frequencies(of, os_), lam, tps)


@dataclass(frozen=True, eq=False)
class MIMOGainSchedule:
    r"""A state-feedback gain law ``u = -K(t) x`` along a minor-circle model.

    Parameters
    ----------
    name : str
        Design name (``"gms-order1"``, ``"frozen-8-linear"``, ...).
    loop : {"long", "lat"}
        Loop; ``K`` is (n_t, 1, 4) for ``"long"`` (elevon) and (n_t, 2, 4) for ``"lat"``
        (``[delta_a, delta_r]``).
    t : ndarray, shape (n_t,)
        Times (s) of :attr:`K` (the fine grid, or the frozen design points).
    K : ndarray, shape (n_t, m, 4)
        Gains in SI: rad per state unit (m/s, rad, rad/s).
    warnings : list of str
        Where the design is not valid.
    assumptions : list of str
        What the design assumes (turning points, separation, taper).
    info : dict
        Design data: ``spec``, ``slow`` (``"placed"`` or ``"open"``), ``order``,
        ``sequence``, ``turning_points``, ``validity`` (n, 2; NaN for an unspecified pair),
        ``controllability`` (n, 2, :func:`modal_controllability`), ``max_gain`` (largest
        ``|K|``, rad per SI state unit) and, for GMS schedules, ``weight``,
        ``placed_poles``, ``predicted_rate``, ``iterations`` and ``fixed_point_residual``.
    design : _Design, optional
        Model, loop, specification and fine-grid data (for :meth:`targets`,
        :meth:`sigma`, :meth:`reference_gains` and :func:`spec_deviation`).
    interpolation : {"spline", "linear", "nearest", "cubic"}
        ``"spline"``: cubic spline through the fine grid (GMS schedules); otherwise the
        frozen schedule's interpolation between its design points. Gains are held outside
        ``t``.
    """

    name: str
    loop: str
    t: FloatArray
    K: FloatArray
    warnings: list[str]
    assumptions: list[str]
    info: dict[str, Any] = field(default_factory=dict)
    design: _Design | None = field(default=None, repr=False)
    interpolation: str = "spline"

    @cached_property
    def _interpolant(self) -> Any:
        if self.t.size == 1:
            return None
        if self.interpolation == "spline":
            return CubicSpline(self.t, self.K, axis=0)
        return interp1d(self.t, self.K, axis=0, kind=self.interpolation, bounds_error=False,
                        fill_value=(self.K[0], self.K[-1]), assume_sorted=True)

    def __call__(self, t: ArrayLike) -> FloatArray:
        """Gains ``K(t)`` (shape ``t.shape + (m, 4)``) at times ``t`` (s), held outside."""
        tt = np.asarray(t, dtype=float)
        if self._interpolant is None:
            return np.broadcast_to(self.K[0], (*tt.shape, *self.K.shape[1:])).copy()
        return np.asarray(self._interpolant(np.clip(tt, self.t[0], self.t[-1])), dtype=float)

    def _data(self) -> _Design:
        if self.design is None:
            raise ValueError(f"schedule {self.name!r} carries no design data")
        return self.design

    def targets(self, t: ArrayLike) -> ComplexArray:
        """Target closed-loop poles ``(..., 4)`` (1/s): fast pair, then slow pair.

        An ``"open"`` slow pair's targets are the open-loop frozen eigenvalues at ``t``.
        """
        d = self._data()
        tt = np.asarray(t, dtype=float)
        return d.targets_at(tt.ravel())[0].reshape(*tt.shape, 4)

    def sigma(self, t: ArrayLike) -> FloatArray:
        """Specified envelope decay rates ``(..., 2)`` (1/s) of the (fast, slow) pair.

        NaN for an unspecified (``"open"``) slow pair.
        """
        d = self._data()
        out = np.asarray(d.spec.zeta * d.omega_at(t), dtype=float)
        if d.slow == "open":
            out[..., 1] = np.nan
        return out

    def reference_gains(self, t: ArrayLike) -> FloatArray:
        """Order-0 gains (the specified frozen closed loop) at times ``t`` (s)."""
        return self._data().gains0(t)


def _span(t: FloatArray, bad: NDArray[np.bool_]) -> str:
    frac = float(np.sum(np.diff(t)[bad[:-1] | bad[1:]]) / (t[-1] - t[0]))
    return f"{100 * frac:.1f} % of the profile, t = {t[bad].min():.4g} to {t[bad].max():.4g} s"


def _control_warnings(d: _Design, ctrl: FloatArray, max_gain: float) -> list[str]:
    out = []
    for j, name in enumerate(PAIRS[d.loop]):
        low = ctrl[:, j] < CONTROLLABILITY_TOL
        if not np.any(low):
            continue
        i = int(np.argmin(ctrl[:, j]))
        what = (f"the design moves it, so its gains grow as the inverse: max |K| = "
                f"{max_gain:.3g}" if j in d.specified else
                f"this design leaves it open loop (slow='open'), so the gains stay bounded: "
                f"max |K| = {max_gain:.3g}")
        out.append(f"{name}: nearly uncontrollable by the inputs used (modal controllability "
                   f"down to {ctrl[i, j]:.2g} at t = {d.t[i]:.4g} s, below "
                   f"{CONTROLLABILITY_TOL:g} on {_span(d.t, low)}): {what}")
    if d.slow == "open":
        slow = slow_pair(d.open_eigenvalues)
        unstable = slow.real.max(axis=1) > 0
        if np.any(unstable):
            out.append(f"{PAIRS[d.loop][1]}: left open loop and unstable there (largest real "
                       f"part {slow.real.max():.3g} 1/s) on {_span(d.t, unstable)}")
    return out


def _assumptions(d: _Design, fam: ModalFamily) -> list[str]:
    fast_name, slow_name = PAIRS[d.loop]
    spec_b = [b for j in d.specified for b in (2 * j, 2 * j + 1)]
    sep = fam.separation[:, spec_b]
    i = np.unravel_index(np.argmin(sep), sep.shape)
    names = " and ".join(PAIRS[d.loop][j] for j in d.specified)
    out = [
        "the loop is decoupled from the other block (the block matrices of the model)",
        f"the specified targets ({names}) are complex pairs (zeta = {d.spec.zeta}): minimum "
        f"modal separation of a specified mode {float(sep[i]):.4g} 1/s at t = "
        f"{d.t[i[0]]:.4g} s",
    ]
    slow_tps = [x for n, x in d.turning_points if n == slow_name]
    if d.slow == "open":
        lam = fam.eigenvalues
        gap = np.abs(lam[:, :2, None] - lam[:, None, 2:]).min(axis=(1, 2))
        k = int(np.argmin(gap))
        out.append(f"the {slow_name} is left open loop (slow='open'): its frozen closed-loop "
                   f"eigenvalues are the open-loop ones, it has no specified rate and is not "
                   f"measured; the gains feed back only the {fast_name} modal amplitudes")
        where = ("where it has its open-loop turning point at t = "
                 + ", ".join(f"{x:.4g}" for x in slow_tps) + " s (also one of the closed loop), "
                 if slow_tps else "")
        out.append(f"{where}only the {fast_name} pair is corrected, its validity ratio taking "
                   f"the {slow_name} as one block; the {fast_name}/{slow_name} separation "
                   f"stays >= {gap[k]:.4g} 1/s (at t = {d.t[k]:.4g} s)")
    fast_tps = [(n, x) for n, x in d.turning_points if d.slow == "placed" or n == fast_name]
    if fast_tps:
        tp = ", ".join(f"{n} at t = {x:.4g} s" for n, x in fast_tps)
        out.append(f"open-loop turning points (pair turns between complex and two real roots): "
                   f"{tp}; the design is frozen pole placement there, valid because the "
                   "placed poles stay separated (the open-loop eigenvectors, singular there, "
                   "are not used)")
    elif not d.turning_points:
        out.append("no open-loop turning point on the profile")
    out.append(f"the first-order correction is applied where the closed-loop validity ratio "
               f"of a specified pair <= r_max = {d.spec.r_max} and tapered linearly to order "
               f"0 at 2 r_max")
    return out


def _shift(d: _Design, fam: ModalFamily, weight: FloatArray) -> FloatArray:
    """Real-part shift ``(n, 2)`` making the specified envelopes decay at sigma."""
    shift = fam.correction.real.reshape(-1, 2, 2).mean(axis=2) * weight
    shift[:, [j for j in (0, 1) if j not in d.specified]] = 0.0
    return np.asarray(shift, dtype=float)


def gms_schedule(ltv: LTVLike, loop: Loop, spec: ModeSpec | None = None,
                 order: Literal[0, 1] = 1, sequence: Sequence_ = "aileron_first"
                 ) -> MIMOGainSchedule:
    """GMS-scheduled gains of one loop (order 0 or 1, see the module notes).

    Parameters
    ----------
    ltv : LTVLike
        Model (e.g. :class:`hypergym.models.minor_circle.MinorCircleLTV`).
    loop : {"long", "lat"}
        Loop.
    spec : ModeSpec, optional
        Specification (default :class:`ModeSpec`: the phugoid left open loop for ``"long"``,
        both pairs placed for ``"lat"``).
    order : {0, 1}
        0: targets placed on the frozen matrices; 1: real parts of the specified pairs
        corrected so each modal envelope decays at ``sigma`` to first order.
    sequence : {"aileron_first", "rudder_first"}
        Lateral loop-at-a-time order (ignored for ``"long"`` and for ``slow="open"``).

    Returns
    -------
    MIMOGainSchedule

    Raises
    ------
    ValueError
        For a bad loop, order, sequence or spec.
    """
    if order not in (0, 1) or isinstance(order, bool):
        raise ValueError(f"order={order!r} must be 0 or 1")
    d = _design(ltv, loop, spec, sequence)
    target = d.poles
    K0 = d.place(target)
    fam0 = d.modes(K0, target)
    ratio = d.validity(fam0)
    weight = np.where(np.isfinite(ratio), np.clip(2.0 - ratio / d.spec.r_max, 0.0, 1.0), 0.0)
    warnings: list[str] = []
    for j in d.specified:
        bad = ratio[:, j] > d.spec.r_max
        if np.any(bad):
            what = ("tapered to order 0 there" if order == 1 else
                    "the order-0 design also misses the specification there")
            warnings.append(
                f"{PAIRS[d.loop][j]}: the variation is too fast for the first-order GMS design "
                f"(validity ratio up to {ratio[:, j].max():.3g} > r_max = {d.spec.r_max}) on "
                f"{_span(d.t, bad)}: {what}")
    K, poles, fam = K0, target, fam0
    sigma = d.spec.zeta * d.omega[:, d.specified]
    n_eval, resid = 1, 0.0
    if order == 1:
        s = np.zeros_like(d.omega)
        r = _shift(d, fam0, weight)
        resid, alpha = float(np.max(np.abs(r[:, d.specified]) / sigma)), 1.0
        while n_eval < N_ITERATIONS and resid > FIXED_POINT_TOL:
            s_new = s + alpha * r
            p_new = target + np.repeat(s_new, 2, axis=1)
            K_new = d.place(p_new)
            fam_new = d.modes(K_new, p_new)
            n_eval += 1
            r_new = _shift(d, fam_new, weight) - s_new
            res_new = float(np.max(np.abs(r_new[:, d.specified]) / sigma))
            if res_new < resid:  # accept; damping relaxed again
                s, r, resid, K, poles, fam = s_new, r_new, res_new, K_new, p_new, fam_new
                alpha = min(1.0, 2 * alpha)
            else:  # the update grew: halve the step from the last accepted point
                alpha /= 2
        if resid > 10 * FIXED_POINT_TOL:
            warnings.append(f"the first-order fixed point stopped after {n_eval} evaluations "
                            f"with residual {resid:.3g} sigma (tolerance {FIXED_POINT_TOL:g})")
    rate = fam.envelope_rate.reshape(-1, 2, 2).mean(axis=2)
    rate[:, [j for j in (0, 1) if j not in d.specified]] = np.nan
    ctrl = modal_controllability(d.A, d.B[:, :, _inputs(d.loop)])
    max_gain = float(np.abs(K).max())
    warnings += _control_warnings(d, ctrl, max_gain)
    info: dict[str, Any] = {
        "spec": d.spec, "slow": d.slow, "order": order,
        "sequence": d.sequence if loop == "lat" and d.slow == "placed" else None,
        "turning_points": d.turning_points, "validity": ratio, "weight": weight,
        "placed_poles": poles, "predicted_rate": rate, "iterations": n_eval,
        "fixed_point_residual": resid, "controllability": ctrl, "max_gain": max_gain,
        "min_separation": float(fam0.separation[:, [b for j in d.specified
                                                     for b in (2 * j, 2 * j + 1)]].min()),
    }
    return MIMOGainSchedule(f"gms-order{order}", loop, d.t, K, warnings, _assumptions(d, fam0),
                            info, d)


def frozen_schedule(ltv: LTVLike, loop: Loop, spec: ModeSpec | None = None, n_points: int = 8,
                    interpolation: Literal["linear", "nearest", "cubic"] = "linear",
                    t_range: tuple[float, float] | None = None,
                    sequence: Sequence_ = "aileron_first") -> MIMOGainSchedule:
    """Frozen gain scheduling: the order-0 design at ``n_points`` times, interpolated.

    Parameters
    ----------
    ltv : LTVLike
        Model.
    loop : {"long", "lat"}
        Loop.
    spec : ModeSpec, optional
        Specification.
    n_points : int
        Design points, equally spaced in time over ``t_range`` (one point: its midpoint).
    interpolation : {"linear", "nearest", "cubic"}
        Gain interpolation between the points (held constant outside).
    t_range : (float, float), optional
        Interval (s) of the design points, within the model; default the whole model.
    sequence : {"aileron_first", "rudder_first"}
        Lateral loop-at-a-time order.

    Returns
    -------
    MIMOGainSchedule
    """
    if isinstance(n_points, bool) or int(n_points) != n_points or n_points < 1:
        raise ValueError(f"n_points={n_points!r} must be a positive integer")
    if interpolation not in ("linear", "nearest", "cubic"):
        raise ValueError(f"interpolation={interpolation!r}: use 'linear', 'nearest' or 'cubic'")
    if interpolation == "cubic" and n_points < 4:
        raise ValueError(f"cubic interpolation needs n_points >= 4, got {n_points}")
    d = _design(ltv, loop, spec, sequence)
    lo, hi = float(d.t[0]), float(d.t[-1])
    t0, t1 = (lo, hi) if t_range is None else (float(t_range[0]), float(t_range[1]))
    if not lo <= t0 < t1 <= hi:
        raise ValueError(f"t_range={t_range!r} must be an increasing interval within "
                         f"[{lo}, {hi}] s")
    n = int(n_points)
    pts = np.linspace(t0, t1, n) if n > 1 else np.array([(t0 + t1) / 2])
    K = d.gains0(pts)
    fam0 = d.modes(d.place(d.poles), d.poles)
    ratio = d.validity(fam0)
    top = float(np.nanmax(ratio))
    warn = [f"frozen scheduling ignores the eigenvector rotation: closed-loop validity ratio "
            f"up to {top:.3g}"] if top > d.spec.r_max else []
    ctrl = modal_controllability(d.A, d.B[:, :, _inputs(d.loop)])
    max_gain = float(np.abs(K).max())
    warn += _control_warnings(d, ctrl, max_gain)
    return MIMOGainSchedule(
        f"frozen-{n}-{interpolation}", loop, pts, K, warn, _assumptions(d, fam0),
        {"spec": d.spec, "slow": d.slow, "points": pts, "interpolation": interpolation,
         "turning_points": d.turning_points, "validity": ratio, "controllability": ctrl,
         "max_gain": max_gain}, d, interpolation)


@dataclass(frozen=True)
class SpecDeviation:
    """Result of :func:`spec_deviation`.

    Parameters
    ----------
    deviation : float
        Largest per-pair deviation (-), NaN if no pair was measured.
    per_pair : dict of str to float
        ``d_i`` per pair name (NaN for a skipped pair and for an unspecified, ``"open"``
        slow pair).
    achieved, specified : ndarray, shape (n, 2)
        ``|z_i(t)|/|z_i(t_0)|`` and ``exp(-int sigma_i)`` per pair.
    initial_size : ndarray, shape (2,)
        Initial contribution of each pair to the balanced state.
    """

    deviation: float
    per_pair: dict[str, float]
    achieved: FloatArray
    specified: FloatArray
    initial_size: FloatArray


def spec_deviation(schedule: MIMOGainSchedule, t: ArrayLike, x: ArrayLike,
                   floor: float = 1e-3, min_fraction: float = 0.05) -> SpecDeviation:
    """Modal-envelope deviation of a flown episode from the specification (module notes).

    Parameters
    ----------
    schedule : MIMOGainSchedule
        The design (its specification and order-0 closed loop define the modes; only its
        specified pairs are measured).
    t : array_like, shape (n,)
        Increasing times (s) within the model.
    x : array_like, shape (n, 4)
        SI states of the loop at ``t``.
    floor : float
        Lowest specified envelope still compared (-).
    min_fraction : float
        A pair whose initial size is below this fraction of the other pair's is skipped.

    Returns
    -------
    SpecDeviation
    """
    tt = np.asarray(t, dtype=float)
    xx = np.asarray(x, dtype=float)
    if tt.ndim != 1 or tt.size < 2 or not np.all(np.diff(tt) > 0):
        raise ValueError("t must be strictly increasing with at least 2 times")
    if xx.shape != (tt.size, 4):
        raise ValueError(f"x has shape {xx.shape}, expected {(tt.size, 4)}")
    if not 0 < floor < 1:
        raise ValueError(f"floor={floor!r} must lie in (0, 1)")
    d = schedule._data()
    A, B = d.ltv.matrices(tt, d.loop)
    K0 = schedule.reference_gains(tt)
    Acl = np.asarray(A) - np.einsum("nim,nmj->nij", np.asarray(B)[:, :, _inputs(d.loop)], K0)
    fast, slow = GAUGE_STATES[d.loop]
    fam = modal_family(tt, Acl, output=[fast, fast, slow, slow],
                       reference=schedule.targets(tt))
    z = fam.amplitudes(xx)[:, [0, 2]]
    s0 = 1.0 / balance(Acl[:1])[0]
    size = 2 * np.abs(z[0]) * np.linalg.norm(fam.right[0][:, [0, 2]] * s0[:, None], axis=0)
    spec = np.exp(-cumulative_trapezoid(schedule.sigma(tt), tt, axis=0, initial=0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        ach = np.abs(z) / np.abs(z[0])
    per: dict[str, float] = {}
    for j, name in enumerate(PAIRS[d.loop]):
        if j not in d.specified or size[j] < min_fraction * size[1 - j] or size[j] == 0:
            per[name] = float("nan")
            continue
        w = spec[:, j] > floor
        per[name] = float(np.max(np.abs(np.log(ach[w, j] / spec[w, j]))))
    vals = [v for v in per.values() if np.isfinite(v)]
    return SpecDeviation(max(vals) if vals else float("nan"), per, np.asarray(ach),
                         np.asarray(spec), np.asarray(size))
