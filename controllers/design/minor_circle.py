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

Both inputs at once (``method="eigenstructure"``)
-------------------------------------------------
Both pairs are placed with two inputs by eigenstructure assignment
(:func:`controllers.design.eigenstructure.eigenstructure_place`): thrust and elevon for
``"long"`` (gains on ``[T, delta_e]``; the env's ``thrust=True``), aileron and rudder for
``"lat"``. With two inputs each target's eigenvector has two free entries
(:func:`~controllers.design.loop_design.desired_vectors`):

* ``"lat"``: the Dutch-roll vector has no bank and the roll/spiral vector no sideslip (one in
  the gauge state, zero in the other pair's), met exactly, so roll and sideslip are decoupled.
  On r_bar = 0.5, eps = 1e-3 its gains are at most 6.4 rad per SI unit and its validity ratio
  at most 0.018.
* ``"long"``: only the gauge entry (alpha for the short period, u for the phugoid) is set,
  and the freedom left goes to the least input measured in ``input_scale`` (the env's cost
  scales, 5 % of the weight and 5 deg): the elevon keeps the short period, the thrust joins
  where it is cheaper. The decoupled choice (the short period without speed, the phugoid
  without alpha) was tried first: it makes the thrust cancel every speed change of the short
  period, 24 weights per rad, and cost 208x the TV-LQR (r_bar = 0.5, eps = 1e-3, five
  episodes). Where the bank passes 90 deg the pitch attitude is nearly uncontrollable by
  thrust and elevon alike (``theta' = q cos(phi) + 1.6e-7 u``), and gains placing the phugoid
  peak there (3.5e3 input units per SI state at t = 45.2 s on r_bar = 0.5, eps = 1e-3, against
  18 for the rest of the placement). :attr:`ModeSpec.slow_taper` moves the phugoid target
  toward its open-loop frequency there (:mod:`controllers.design.slow_taper`),
  as the LQR leaves that mode nearly alone; its weight is below 0.01 from t = 44.9 to 46.8 s
  on r_bar = 0.5 (below 0.5 from 41.7 s on) and at least 0.94 on r_bar = 1. Just past the
  open-loop phugoid's turning point (two real roots) even a complex target at the open-loop
  frequency needs large gains (on r_bar = 0.1 up to 3.1e3, median 14, from t = 35.1 to
  38.1 s, the turning point at 35.1 s); there the slow pair's share of the gain is capped at
  the rest of it and the pair is left near its open-loop roots (3 % of that profile; nowhere
  on r_bar = 1 and 0.5).

The first-order correction and the frozen schedules are as for one input.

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

Both take ``hold``, the control step of the zero-order hold the gains are flown through (the
envs hold each action over ``dt``): the gains are then compensated for it by
:func:`~controllers.design.hold.hold_compensation`, ``K (I + dt/2 (A - B K))``, at every point
of the schedule. Uncompensated, the 50 ms hold of the minor-circle envs acts like a 25 ms
delay that rotates the sampled closed loop's modes: on ``mc-lat-es-r0.5`` (eps = 1e-3) it
moved one pair's amplitude into the other's modal coordinate early in the episode, by up to
exp(0.33) of a pair's specified envelope (initially three times smaller than the other pair),
while the same gains in continuous time kept every episode within exp(0.13).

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

from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike

from controllers.design.hold import hold_compensation
from controllers.design.loop_design import (
    LATERAL_SEQUENCES,
    METHODS,
    LoopDesign,
    LTVLike,
    Method,
    Sequence_,
    loop_design,
)
from controllers.design.mode_spec import LOOPS, PAIRS, Loop, ModeSpec
from controllers.design.placement import modal_controllability
from controllers.design.schedule import FROZEN_INTERPOLATIONS, GainSchedule, check_interpolation
from controllers.design.schedule_notes import (
    CONTROLLABILITY_TOL,
    assumptions,
    control_warnings,
    span,
)
from controllers.gms.clock import FloatArray
from controllers.gms.modal import ModalFamily

__all__ = [
    "CONTROLLABILITY_TOL",
    "LATERAL_SEQUENCES",
    "LOOPS",
    "METHODS",
    "LTVLike",
    "ModeSpec",
    "frozen_schedule",
    "gms_schedule",
]

N_ITERATIONS = 8
"""Most correction evaluations of the first-order fixed point (module notes)."""
FIXED_POINT_TOL = 1e-3
"""The fixed point stops when its residual is below this fraction of the smallest sigma."""
def _shift(d: LoopDesign, fam: ModalFamily, weight: FloatArray) -> FloatArray:
    """Real-part shift ``(n, 2)`` making the specified envelopes decay at sigma."""
    shift = fam.correction.real.reshape(-1, 2, 2).mean(axis=2) * weight
    shift[:, [j for j in (0, 1) if j not in d.specified]] = 0.0
    return np.asarray(shift, dtype=float)


def _check_hold(hold: float | None) -> None:
    if hold is not None and (isinstance(hold, bool) or not isinstance(
            hold, int | float | np.integer | np.floating) or not np.isfinite(hold)
            or not hold > 0):
        raise ValueError(f"hold={hold!r} must be None or a positive finite control step (s)")


def gms_schedule(ltv: LTVLike, loop: Loop, spec: ModeSpec | None = None,
                 order: Literal[0, 1] = 1, sequence: Sequence_ = "aileron_first",
                 method: Method = "loop_at_a_time", input_scale: ArrayLike | None = None,
                 hold: float | None = None) -> GainSchedule:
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
        Lateral loop-at-a-time order (ignored for ``"long"``, for ``slow="open"`` and for
        ``method="eigenstructure"``).
    method : {"loop_at_a_time", "eigenstructure"}
        Placement (:data:`METHODS`): ``"eigenstructure"`` places both pairs with both inputs
        (thrust and elevon for ``"long"``: gains on ``[T, delta_e]``), with the eigenvectors
        of the module notes.
    input_scale : array_like of 2 positive floats, optional
        Units of the two inputs in which the longitudinal eigenstructure design takes the
        least input (for example the env's cost scales: 5 % of the weight in N, 5 deg in rad);
        default unit columns of ``B``.
    hold : float, optional
        Control step (s) of the zero-order hold the gains will be flown through: the gains are
        then compensated for it (:func:`~controllers.design.hold.hold_compensation`, module
        notes); default None, the continuous-time gains.

    Returns
    -------
    GainSchedule

    Raises
    ------
    ValueError
        For a bad loop, order, sequence, spec or hold.
    """
    if order not in (0, 1) or isinstance(order, bool):
        raise ValueError(f"order={order!r} must be 0 or 1")
    _check_hold(hold)
    d = loop_design(ltv, loop, spec, sequence, method, input_scale)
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
                f"{span(d.t, bad)}: {what}")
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
    if hold is not None:
        K = hold_compensation(d.A, d.B[:, :, d.inputs], K, hold)
    rate = fam.envelope_rate.reshape(-1, 2, 2).mean(axis=2)
    rate[:, [j for j in (0, 1) if j not in d.specified]] = np.nan
    ctrl = modal_controllability(d.A, d.B[:, :, d.inputs])
    max_gain = float(np.abs(K).max())
    warnings += control_warnings(d, ctrl, max_gain)
    info: dict[str, Any] = {
        "spec": d.spec, "slow": d.slow, "order": order, "method": d.method,
        "sequence": (d.sequence if loop == "lat" and d.slow == "placed"
                     and d.method == "loop_at_a_time" else None),
        "turning_points": d.turning_points, "validity": ratio, "weight": weight,
        "placed_poles": poles, "predicted_rate": rate, "iterations": n_eval,
        "fixed_point_residual": resid, "controllability": ctrl, "max_gain": max_gain,
        "hold": hold,
        "min_separation": float(fam0.separation[:, [b for j in d.specified
                                                     for b in (2 * j, 2 * j + 1)]].min()),
    }
    return GainSchedule(f"gms-order{order}", d.t, K, "spline", tuple(warnings),
                        tuple(assumptions(d, fam0, hold)), {"loop": loop, **info}, model=ltv,
                        design=d)


def frozen_schedule(ltv: LTVLike, loop: Loop, spec: ModeSpec | None = None, n_points: int = 8,
                    interpolation: Literal["linear", "nearest", "cubic"] = "linear",
                    t_range: tuple[float, float] | None = None,
                    sequence: Sequence_ = "aileron_first",
                    method: Method = "loop_at_a_time", input_scale: ArrayLike | None = None,
                    hold: float | None = None) -> GainSchedule:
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
    method : {"loop_at_a_time", "eigenstructure"}
        Placement (:data:`METHODS`), as for :func:`gms_schedule`.
    input_scale : array_like of 2 positive floats, optional
        As for :func:`gms_schedule`.
    hold : float, optional
        As for :func:`gms_schedule`: each design point's gains compensated for a zero-order
        hold of this step (s).

    Returns
    -------
    GainSchedule
    """
    if isinstance(n_points, bool) or int(n_points) != n_points or n_points < 1:
        raise ValueError(f"n_points={n_points!r} must be a positive integer")
    check_interpolation(interpolation, int(n_points), FROZEN_INTERPOLATIONS)
    _check_hold(hold)
    d = loop_design(ltv, loop, spec, sequence, method, input_scale)
    lo, hi = float(d.t[0]), float(d.t[-1])
    t0, t1 = (lo, hi) if t_range is None else (float(t_range[0]), float(t_range[1]))
    if not lo <= t0 < t1 <= hi:
        raise ValueError(f"t_range={t_range!r} must be an increasing interval within "
                         f"[{lo}, {hi}] s")
    n = int(n_points)
    pts = np.linspace(t0, t1, n) if n > 1 else np.array([(t0 + t1) / 2])
    K = d.reference_gains(pts)
    if hold is not None:
        A, B = d.ltv.matrices(pts, d.loop)
        K = hold_compensation(A, np.asarray(B)[:, :, d.inputs], K, hold)
    fam0 = d.modes(d.place(d.poles), d.poles)
    ratio = d.validity(fam0)
    top = float(np.nanmax(ratio))
    warn = [f"frozen scheduling ignores the eigenvector rotation: closed-loop validity ratio "
            f"up to {top:.3g}"] if top > d.spec.r_max else []
    ctrl = modal_controllability(d.A, d.B[:, :, d.inputs])
    max_gain = float(np.abs(K).max())
    warn += control_warnings(d, ctrl, max_gain)
    return GainSchedule(
        f"frozen-{n}-{interpolation}", pts, K, interpolation, tuple(warn),
        tuple(assumptions(d, fam0, hold)),
        {"loop": loop, "spec": d.spec, "slow": d.slow, "method": d.method, "points": pts,
         "interpolation": interpolation, "turning_points": d.turning_points, "validity": ratio,
         "hold": hold,
         "controllability": ctrl, "max_gain": max_gain}, model=ltv, design=d)
