r"""How far a flown minor-circle episode's modal envelopes are from the specification.

The measure of the module notes of :mod:`controllers.design.minor_circle`: the flown states
are split into the modal amplitudes of the specified order-0 closed loop (component gauge of
:mod:`controllers.gms.modal`), and each specified pair's envelope is compared with
:math:`\exp(-\int \sigma_i\,dt)` while that stays above a floor.

What the measure can resolve. A pair's modal amplitude is fed by the other pair through the
first-order coupling :math:`C_{ij} = w_i^T v_j'` (the rotation of the eigenvectors along the
profile, which no design of the pair removes): to first order the forced part of
:math:`z_i` is :math:`-\sum_j C_{ij} z_j / (\lambda_j - \lambda_i)` over the other pair's
branches ``j`` (:func:`other_pair_forcing`; against an independent integration of the closed
loop it is the leaked amplitude to within the next order, tested). Where it reaches a
sizeable share of the specified amplitude :math:`|z_i(t_0)| e^{-\int \sigma_i}` the measured
envelope is the two parts' interference, not the pair's own decay.
:attr:`SpecDeviation.leakage` is the largest ratio of the two over the compared window, per
pair: well below the tolerance band (``ln 1.25 = 0.22``), a deviation is the pair's own;
comparable with it or larger, the other pair's. ``benchmarks/spec_leakage.py`` measures it
on the comparison's episodes: on the lateral eigenstructure circles, which hold their
specification, at most 0.16 (Dutch roll) and 0.02 (roll/spiral); every short-period
violation of the thrust-and-elevon design (8 and 10 in 20 on r_bar = 1 and 0.5 at
eps = 1e-3) has a leakage of 0.28 to 2.2, none below, and 6 and 8 of them are within
:func:`interference_bound`; its phugoid violations (20 in 20) have at most 0.11 and are the
phugoid's own; on the generic entry's lateral loop the Dutch roll's is 0.23 to 0.76 in every
episode (11 of its 19 violations within the bound).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import cumulative_trapezoid

from controllers.design.loop_design import LoopDesign
from controllers.design.mode_spec import GAUGE_STATES, PAIRS
from controllers.design.placement import balance
from controllers.design.schedule import GainSchedule
from controllers.gms.clock import FloatArray
from controllers.gms.modal import modal_family
from hypergym.memo import SeededMemo

__all__ = ["SpecDeviation", "SpecMeter", "interference_bound", "other_pair_forcing",
           "spec_deviation"]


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
    leakage : dict of str to float
        Per pair, the largest ratio over the compared window of the first-order forcing by
        the other pair to the specified amplitude (-; module notes: well below the band, the
        deviation is the pair's own; comparable or larger, the other pair's). NaN where
        ``per_pair`` is.
    signed : dict of str to float
        Per pair, ``ln(achieved/specified)`` where its magnitude is largest (``per_pair``
        with its sign: negative for a dip below the envelope). NaN where ``per_pair`` is.
    """

    deviation: float
    per_pair: dict[str, float]
    achieved: FloatArray
    specified: FloatArray
    initial_size: FloatArray
    leakage: dict[str, float] = field(default_factory=dict)
    signed: dict[str, float] = field(default_factory=dict)

    def interference(self, band: float) -> bool | None:
        """Whether every pair outside ``band`` is within :func:`interference_bound`.

        Parameters
        ----------
        band : float
            The tolerance on :attr:`per_pair` (-), e.g. ``ln 1.25``.

        Returns
        -------
        bool or None
            None if no pair is outside the band (nothing to explain); True if the other
            pair's first-order forcing can cause every deviation outside it (the violation
            is not the pair's own decay); False if some deviation goes beyond that.
        """
        out = [name for name, v in self.per_pair.items() if np.isfinite(v) and v > band]
        if not out:
            return None
        return all(self.per_pair[n] <= interference_bound(self.leakage[n], self.signed[n])
                   for n in out)


class SpecMeter:
    """:func:`spec_deviation` of one design, for many episodes on the same grids.

    Everything but the episode's states (the design's closed loop, its modal family and the
    specified envelopes) depends only on the time grid, so it is computed once per grid and
    kept (the few most recent grids): a Monte Carlo batch of one scenario shares its grid, and
    an episode that ended early has its own. The results are those of a fresh computation,
    bit for bit.

    Parameters
    ----------
    schedule : GainSchedule
        The design (:func:`spec_deviation`).
    floor, min_fraction : float
        As in :func:`spec_deviation`.
    keep : int
        Grids kept.
    """

    def __init__(self, schedule: GainSchedule, floor: float = 1e-3,
                 min_fraction: float = 0.05, keep: int = 4) -> None:
        if not 0 < floor < 1:
            raise ValueError(f"floor={floor!r} must lie in (0, 1)")
        if not isinstance(schedule.design, LoopDesign):
            raise ValueError(f"schedule {schedule.name!r} carries no minor-circle design data")
        self.schedule = schedule
        self.floor = float(floor)
        self.min_fraction = float(min_fraction)
        self.keep = int(keep)
        self._bases = SeededMemo(self._basis, maxsize=self.keep)

    def _basis(self, key: bytes) -> tuple[Any, FloatArray, FloatArray]:
        """The grid's part, for the times whose float64 bytes are ``key``."""
        tt = np.frombuffer(key, dtype=np.float64)
        d = self.schedule.design
        assert isinstance(d, LoopDesign)
        A, B = d.ltv.matrices(tt, d.loop)
        K0 = d.reference_gains(tt)
        Acl = np.asarray(A) - np.einsum("nim,nmj->nij",
                                        np.asarray(B)[:, :, d.inputs], K0)
        fast, slow = GAUGE_STATES[d.loop]
        fam = modal_family(tt, Acl, output=[fast, fast, slow, slow], reference=d.targets(tt))
        s0 = 1.0 / balance(Acl[:1])[0]
        spec = np.exp(-cumulative_trapezoid(d.sigma(tt), tt, axis=0, initial=0.0))
        return fam, s0, spec

    def __call__(self, t: ArrayLike, x: ArrayLike) -> SpecDeviation:
        """The deviation of the episode flown at times ``t`` (s) with SI states ``x``."""
        tt = np.asarray(t, dtype=float)
        xx = np.asarray(x, dtype=float)
        if tt.ndim != 1 or tt.size < 2 or not np.all(np.diff(tt) > 0):
            raise ValueError("t must be strictly increasing with at least 2 times")
        if xx.shape != (tt.size, 4):
            raise ValueError(f"x has shape {xx.shape}, expected {(tt.size, 4)}")
        d = self.schedule.design
        assert isinstance(d, LoopDesign)
        fam, s0, spec = self._bases(np.ascontiguousarray(tt).tobytes())
        z_all = fam.amplitudes(xx)
        z = z_all[:, [0, 2]]
        size = 2 * np.abs(z[0]) * np.linalg.norm(fam.right[0][:, [0, 2]] * s0[:, None],
                                                 axis=0)
        with np.errstate(divide="ignore", invalid="ignore"):
            ach = np.abs(z) / np.abs(z[0])
        per: dict[str, float] = {}
        leak: dict[str, float] = {}
        signed: dict[str, float] = {}
        for j, name in enumerate(PAIRS[d.loop]):
            if (j not in d.specified or size[j] < self.min_fraction * size[1 - j]
                    or size[j] == 0):
                per[name] = leak[name] = signed[name] = float("nan")
                continue
            w = spec[:, j] > self.floor
            r = np.log(ach[w, j] / spec[w, j])
            k = int(np.argmax(np.abs(r)))  # the first of the largest, as max would give
            per[name] = float(np.abs(r[k]))
            signed[name] = float(r[k])
            leak[name] = _leakage(fam, z_all, 2 * j, w, spec[:, j])
        vals = [v for v in per.values() if np.isfinite(v)]
        return SpecDeviation(max(vals) if vals else float("nan"), per, np.asarray(ach),
                             spec.copy(), np.asarray(size), leak, signed)


def interference_bound(leakage: float, sign: float) -> float:
    """The largest deviation the other pair's first-order forcing can cause on its own (-).

    A pair whose own part follows the specification, ``A e^{-int sigma}``, plus a forced part
    up to ``leakage`` times that, has ``ln(achieved/specified)`` within
    ``[ln(1 - leakage), ln(1 + leakage)]``: the bound is ``ln(1 + leakage)`` for a rise above
    the envelope (``sign > 0``) and ``-ln(1 - leakage)`` for a dip below it (infinite from
    ``leakage = 1``: the two parts can cancel).

    Parameters
    ----------
    leakage : float
        :attr:`SpecDeviation.leakage` of the pair (-).
    sign : float
        The sign of the pair's largest ``ln(achieved/specified)``
        (:attr:`SpecDeviation.signed`).

    Returns
    -------
    float
        The bound (-); NaN where ``leakage`` or ``sign`` is.
    """
    if not (np.isfinite(leakage) and np.isfinite(sign)):
        return float("nan")
    if sign > 0:
        return float(np.log1p(leakage))
    return float(-np.log1p(-leakage)) if leakage < 1.0 else float("inf")


def other_pair_forcing(fam: Any, z: Any, i: int) -> FloatArray:
    r"""First-order forced part of modal amplitude ``i`` driven by the other pair.

    With :math:`x = V z`, :math:`z_i' = \lambda_i z_i - \sum_j C_{ij} z_j`; while ``z_j``
    follows its own mode, the particular solution is
    :math:`-\sum_j C_{ij} z_j / (\lambda_j - \lambda_i)` (the module notes).

    Parameters
    ----------
    fam : ModalFamily
        The closed loop's tracked family (:func:`controllers.gms.modal.modal_family`) on the
        episode's grid, four branches: one pair in branches 0-1, the other in 2-3.
    z : ndarray, shape (n_t, 4)
        The modal amplitudes of the episode (``fam.amplitudes(x)``).
    i : int
        The branch whose forcing is wanted.

    Returns
    -------
    ndarray, shape (n_t,)
        ``|sum_j C_ij z_j / (lambda_j - lambda_i)|`` over the other pair's branches ``j``, in
        the units of ``z``.
    """
    other = [2, 3] if i < 2 else [0, 1]
    C = fam.couplings[:, i, other]
    gap = fam.eigenvalues[:, other] - fam.eigenvalues[:, [i]]
    return np.asarray(np.abs(np.sum(C * np.asarray(z)[:, other] / gap, axis=1)))


def _leakage(fam: Any, z: Any, i: int, window: Any, spec: FloatArray) -> float:
    """Largest :func:`other_pair_forcing` over ``window`` relative to ``|z_i(t0)| spec``."""
    forced = other_pair_forcing(fam, z, i)[window]
    return float(np.max(forced / (np.abs(z[0, i]) * spec[window])))


def spec_deviation(schedule: GainSchedule, t: ArrayLike, x: ArrayLike,
                   floor: float = 1e-3, min_fraction: float = 0.05) -> SpecDeviation:
    """Modal-envelope deviation of a flown episode from the specification (module notes).

    Parameters
    ----------
    schedule : GainSchedule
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

    See Also
    --------
    SpecMeter : the same for many episodes of one design, its grid work done once.
    """
    return SpecMeter(schedule, floor, min_fraction, keep=1)(t, x)
