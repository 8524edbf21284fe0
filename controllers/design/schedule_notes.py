"""What a minor-circle schedule states about itself: its warnings and its assumptions.

:func:`control_warnings` names the time spans where a pair is nearly uncontrollable by the
inputs the design uses (:data:`CONTROLLABILITY_TOL`) or left open loop and unstable;
:func:`assumptions` lists what a schedule of :mod:`controllers.design.minor_circle` assumes
(decoupled blocks, complex targets and their separation, the eigenvector choice, the open slow
pair, the turning points and the first-order validity limit).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from controllers.design.loop_design import LoopDesign
from controllers.design.mode_spec import PAIRS, slow_pair
from controllers.gms.clock import FloatArray
from controllers.gms.modal import ModalFamily

__all__ = ["CONTROLLABILITY_TOL", "assumptions", "control_warnings", "span"]

CONTROLLABILITY_TOL = 1e-3
"""Modal controllability below which a schedule warns (notes of
:mod:`controllers.design.minor_circle`)."""


def span(t: FloatArray, bad: NDArray[np.bool_]) -> str:
    """Share of the profile and time range (s) where ``bad`` holds, as words."""
    frac = float(np.sum(np.diff(t)[bad[:-1] | bad[1:]]) / (t[-1] - t[0]))
    return f"{100 * frac:.1f} % of the profile, t = {t[bad].min():.4g} to {t[bad].max():.4g} s"


def control_warnings(d: LoopDesign, ctrl: FloatArray, max_gain: float) -> list[str]:
    """Warnings of nearly uncontrollable pairs and of an open, unstable slow pair.

    ``ctrl`` (n, 2) is the modal controllability (-), ``max_gain`` the schedule's largest
    gain (SI).
    """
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
                   f"{CONTROLLABILITY_TOL:g} on {span(d.t, low)}): {what}")
    if d.slow == "open":
        slow = slow_pair(d.open_eigenvalues)
        unstable = slow.real.max(axis=1) > 0
        if np.any(unstable):
            out.append(f"{PAIRS[d.loop][1]}: left open loop and unstable there (largest real "
                       f"part {slow.real.max():.3g} 1/s) on {span(d.t, unstable)}")
    return out


def assumptions(d: LoopDesign, fam: ModalFamily, hold: float | None = None) -> list[str]:
    """The stated assumptions of a schedule of ``d`` (``fam``: its order-0 closed loop).

    ``hold``: the control step (s) the gains are compensated for, or None.
    """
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
    if d.method == "eigenstructure":
        choice = ("the Dutch roll without bank and the roll/spiral pair without sideslip"
                  if d.loop == "lat" else
                  "the short period's alpha and the phugoid's speed set to one, the rest the "
                  "least input in the units " + str(None if d.input_scale is None
                                                     else d.input_scale.tolist()))
        out.append(f"both pairs placed with both inputs by eigenstructure assignment: {choice}")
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
    if d.slow_weight is not None:
        k = int(np.argmin(d.slow_weight))
        out.append(f"the {PAIRS[d.loop][1]} target is tapered toward its open-loop frequency "
                   f"where moving it needs more gain than the rest of the placement (weight "
                   f"down to {d.slow_weight[k]:.3g} at t = {d.t[k]:.4g} s): there it is "
                   f"nearly uncontrollable and left nearly where it is")
    if hold is not None:
        out.append(f"the gains are compensated for a zero-order hold of {hold:g} s, "
                   "K (I + dt/2 (A - B K)): the sampled loop follows the continuous design "
                   "to O(dt^2)")
    out.append(f"the first-order correction is applied where the closed-loop validity ratio "
               f"of a specified pair <= r_max = {d.spec.r_max} and tapered linearly to order "
               f"0 at 2 r_max")
    return out
