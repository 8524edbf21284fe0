r"""Clock sets of order-n and vector GMS: tracking, mode labels, turning points, validity.

The clocks of :math:`\sum_i w_i(t) y^{(i)} = 0` (roots of :math:`P(k; t) = \sum_i w_i k^i`)
or of :math:`x' = A(t) x` (eigenvalues :math:`\lambda_j(t)`) are found pointwise in an
arbitrary order (LAPACK's). :func:`controllers.gms.tracking.track_branches` turns them into
continuous branches :math:`k_j(t)`, :func:`label_modes` names the branches from their values
at ``t[0]`` (short period, phugoid, Dutch roll, roll, spiral) and :func:`find_turning_points`
locates where two branches meet.

Turning points of a real system. For two clocks :math:`k_j, k_l` the *pair discriminant*

.. math::

    D_{jl}(t) = (k_j - k_l)^2

is real whenever the two are a complex-conjugate pair (:math:`D = -4 (\operatorname{Im}
k_j)^2 < 0`) or both real (:math:`D = (k_j - k_l)^2 > 0`), and is a smooth function of the
coefficients there (for a quadratic factor it is its discriminant), while :math:`k_j` itself has
a square-root branch point. A sign change of :math:`D_{jl}` between two nodes where the pair is
conjugate or real is a turning point, located by linear interpolation of :math:`D_{jl}`
(:func:`controllers.gms.turning_points.locate_sign_changes`; error :math:`O(h^2)`):
``"oscillatory->real"`` (:math:`D` from negative to positive: the phugoid turning
non-oscillatory), ``"real->oscillatory"`` (positive to negative: roll and spiral coalescing into
an oscillatory roll-spiral pair). A zero of :math:`D` without a sign change, or a local minimum
of :math:`|k_j - k_l|` below ``coalescence_tol`` times the clocks' size (found by a parabola
through three nodes) is a ``"coalescence"``. At all of them :math:`P'(k_j) \to 0` (the
eigenvector basis degenerates) and the first-order solution of both clocks fails.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from controllers.gms.clock import ComplexArray, FloatArray
from controllers.gms.tracking import conjugate_partners
from controllers.gms.turning_points import locate_sign_changes

__all__ = [
    "SYSTEMS",
    "TurningPoint",
    "find_turning_points",
    "label_modes",
    "validity_masks",
]

TurningKind = Literal["coalescence", "oscillatory->real", "real->oscillatory"]
System = Literal["generic", "longitudinal", "lateral"]
SYSTEMS: tuple[str, ...] = ("generic", "longitudinal", "lateral")
"""The mode-labelling rules :func:`label_modes` knows."""

_PAIR_TOL = 1e-10  # relative tolerance for "conjugate" / "real" at t[0]


@dataclass(frozen=True)
class TurningPoint:
    """A point where two clocks meet.

    Attributes
    ----------
    time : float
        Location (units of ``t``).
    kind : {"coalescence", "oscillatory->real", "real->oscillatory"}
        What happens to the pair there (module docstring).
    clocks : tuple of int
        Indices of the two clocks (columns of ``GMSLinearSolution.clocks``).
    modes : tuple of str
        Their mode labels, without repetition.
    index : int
        First grid index with ``t[index] >= time``: the two clocks' contributions are NaN from
        there on.
    """

    time: float
    kind: TurningKind
    clocks: tuple[int, int]
    modes: tuple[str, ...]
    index: int


def _units(k0: ComplexArray) -> list[tuple[int, ...]]:
    """Conjugate pairs (matched to ``_PAIR_TOL``) and real singletons of the clocks at ``t[0]``."""
    scale = float(np.max(np.abs(k0))) or 1.0
    partner = conjugate_partners(k0, _PAIR_TOL)
    units: list[tuple[int, ...]] = []
    for j in range(k0.size):
        m = int(partner[j])
        if m == j or abs(k0[m] - np.conj(k0[j])) > _PAIR_TOL * scale:
            units.append((j,))
        elif j < m:
            units.append((j, m))
    return units


def _generic(k0: ComplexArray, units: list[tuple[int, ...]]) -> tuple[str, ...]:
    labels = [""] * k0.size
    order = sorted(units, key=lambda u: -abs(k0[u[0]]))
    for i, unit in enumerate(order):
        for j in unit:
            labels[j] = f"mode {i}"
    return tuple(labels)


def label_modes(k0: ComplexArray, system: System = "generic") -> tuple[tuple[str, ...], str]:
    r"""Mode label of every clock from the clocks at the first grid point.

    Rules (``units`` are the conjugate pairs and the real clocks):

    - ``"generic"`` (any ``n``): units sorted by decreasing :math:`|k|` are ``"mode 0"``,
      ``"mode 1"``, ...; the two members of a pair share a label.
    - ``"longitudinal"`` (``n = 4``, states :math:`u, \alpha, q, \theta`): the two clocks of
      largest :math:`|k|` are ``"short period"``, the two of smallest :math:`|k|` are
      ``"phugoid"`` (two oscillatory pairs, or a pair and two real roots past a turning point),
      provided that split keeps every conjugate pair together.
    - ``"lateral"`` (``n = 4``, states :math:`\beta, p, r, \phi`): with one pair and two real
      clocks, the pair is ``"dutch roll"``, the real clock of larger :math:`|k|` ``"roll"``
      and the other ``"spiral"``; with two pairs, the one of larger :math:`|\operatorname{Im}
      k|` is ``"dutch roll"`` and the other ``"roll-spiral"`` (roll and spiral coalesced).

    Anything else (wrong ``n``, a split pair, four real lateral clocks) falls back to the
    generic labels, with a warning.

    Parameters
    ----------
    k0 : ndarray of complex, shape (n,)
        Clocks at ``t[0]`` (a real system's clocks are real or come in exact conjugate pairs,
        as LAPACK returns them).
    system : {"generic", "longitudinal", "lateral"}
        Which rule to apply.

    Returns
    -------
    labels : tuple of str
        One label per clock.
    warning : str
        Empty, or why the generic labels were used.

    Raises
    ------
    ValueError
        For an unknown ``system``.
    """
    if system not in SYSTEMS:
        raise ValueError(f"system must be one of {SYSTEMS}, got {system!r}")
    units = _units(k0)
    generic = _generic(k0, units)
    if system == "generic":
        return generic, ""
    if k0.size != 4:
        return generic, f"{system} labels need 4 clocks, got {k0.size}; generic labels used"
    labels = [""] * 4
    pairs = [u for u in units if len(u) == 2]
    reals = [u[0] for u in units if len(u) == 1]
    if system == "longitudinal":
        order = np.argsort(np.abs(k0), kind="stable")
        slow = set(order[:2].tolist())
        if any(len(slow.intersection(u)) == 1 for u in pairs):
            return generic, ("longitudinal labels ambiguous (a conjugate pair straddles the "
                             "two smallest and two largest |k|); generic labels used")
        for j in range(4):
            labels[j] = "phugoid" if j in slow else "short period"
        return tuple(labels), ""
    if len(pairs) == 1:
        big, small = sorted(reals, key=lambda j: -abs(k0[j]))
        labels[big], labels[small] = "roll", "spiral"
        for j in pairs[0]:
            labels[j] = "dutch roll"
        return tuple(labels), ""
    if len(pairs) == 2:
        dr, rs = sorted(pairs, key=lambda u: -abs(k0[u[0]].imag))
        for j in dr:
            labels[j] = "dutch roll"
        for j in rs:
            labels[j] = "roll-spiral"
        return tuple(labels), ""
    return generic, "lateral labels need an oscillatory pair; generic labels used"


def _kind(p: FloatArray, t: FloatArray, time: float) -> TurningKind:
    """Classify a zero of the pair discriminant ``p`` at ``time`` by its sign on each side."""
    before = p[:np.searchsorted(t, time, side="left")]
    after = p[np.searchsorted(t, time, side="right"):]
    sb = np.sign(before[-1]) if before.size else 0.0
    sa = np.sign(after[0]) if after.size else 0.0
    if sb < 0.0 < sa:
        return "oscillatory->real"
    if sa < 0.0 < sb:
        return "real->oscillatory"
    return "coalescence"


def _near_minima(t: FloatArray, f: FloatArray, limit: FloatArray) -> list[float]:
    """Times of local minima of ``f = |k_j - k_l|^2`` at most ``limit`` (parabola vertex)."""
    out: list[float] = []
    n_t = t.size
    if f[0] <= limit[0] and (n_t == 1 or f[0] <= f[1]):
        out.append(float(t[0]))
    interior = np.flatnonzero((f[1:-1] <= f[:-2]) & (f[1:-1] < f[2:])) + 1
    for i in interior:
        t3, f3 = t[i - 1:i + 2], f[i - 1:i + 2]
        c2, c1, c0 = np.polyfit(t3 - t[i], f3, 2)
        tv = -c1 / (2.0 * c2) if c2 > 0.0 else 0.0
        tv = float(np.clip(tv, t3[0] - t[i], t3[2] - t[i]))
        fmin = max(min(c0 + c1 * tv + c2 * tv**2, f[i]), 0.0)
        if fmin <= limit[i]:
            out.append(float(t[i] + tv))
    if n_t > 1 and f[-1] <= limit[-1] and f[-1] < f[-2]:
        out.append(float(t[-1]))
    return out


def find_turning_points(
    t: FloatArray,
    clocks: ComplexArray,
    labels: tuple[str, ...],
    *,
    coalescence_tol: float = 1e-3,
    related_tol: float = 1e-8,
) -> tuple[TurningPoint, ...]:
    r"""Turning points of a tracked set of clocks of a real system.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Strictly increasing grid.
    clocks : ndarray of complex, shape (N, n)
        Continuous branches (:func:`controllers.gms.tracking.track_branches`).
    labels : tuple of str
        Mode label of each clock.
    coalescence_tol : float, optional
        A local minimum of :math:`|k_j - k_l|` below this fraction of
        :math:`\max(|k_j|, |k_l|)` is a coalescence.
    related_tol : float, optional
        The pair counts as conjugate-or-real at a node when
        :math:`|\operatorname{Im} D_{jl}| \le` ``related_tol`` :math:`|D_{jl}|`.

    Returns
    -------
    tuple of TurningPoint
        Sorted by time. Sign changes of :math:`D_{jl}` are located by linear interpolation
        (error :math:`O(h^2 D''/D')`); coalescences to the vertex of the parabola through three
        nodes. A minimum within two cells of a located sign change of the same pair is the same
        turning point and is not repeated.
    """
    n = clocks.shape[1]
    found: list[TurningPoint] = []
    for j in range(n):
        for m in range(j + 1, n):
            d = (clocks[:, j] - clocks[:, m]) ** 2
            related = (np.abs(d.imag) <= related_tol * np.abs(d)) | (d == 0.0)
            p = np.where(related, d.real, np.nan)
            names = tuple(dict.fromkeys((labels[j], labels[m])))
            times = [float(x) for x in locate_sign_changes(t, p)]
            kinds: list[TurningKind] = [_kind(p, t, x) for x in times]
            size = np.maximum(np.abs(clocks[:, j]), np.abs(clocks[:, m]))
            for x in _near_minima(t, np.abs(d), (coalescence_tol * size) ** 2):
                i = min(int(np.searchsorted(t, x)), t.size - 1)
                window = 2.0 * (t[min(i + 1, t.size - 1)] - t[max(i - 1, 0)])
                if all(abs(x - y) > window for y in times):
                    times.append(x)
                    kinds.append("coalescence")
            for x, kind in zip(times, kinds, strict=True):
                index = int(np.searchsorted(t, x, side="left"))
                found.append(TurningPoint(x, kind, (j, m), names, index))
    return tuple(sorted(found, key=lambda tp: (tp.time, tp.clocks)))


def validity_masks(
    t: FloatArray,
    domain: NDArray[np.intp],
    criteria: list[tuple[str, FloatArray, float]],
    labels: tuple[str, ...],
) -> tuple[NDArray[np.bool_], list[str]]:
    """Per-clock validity: the leading run of nodes meeting every criterion.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Grid.
    domain : ndarray of int, shape (n,)
        Number of leading nodes before each clock's first turning point.
    criteria : list of (str, ndarray, float)
        ``(description, value, limit)`` with ``value`` of shape (N, n); a node is valid for
        clock ``j`` when ``value[:, j] <= limit`` (NaN fails).
    labels : tuple of str
        Mode labels, for the messages.

    Returns
    -------
    mask : ndarray of bool, shape (N, n)
        True on ``[0, first failure)`` of each clock (a prefix: the error accumulates from
        ``t[0]``, so a node past a failure is not claimed either).
    reasons : list of str
        One message per clock whose mask ends before its domain does.
    """
    n_t, n = t.size, domain.size
    mask = np.zeros((n_t, n), dtype=bool)
    reasons: list[str] = []
    for j in range(n):
        first = int(domain[j])
        why = ""
        for text, value, limit in criteria:
            bad = np.flatnonzero(~(value[:first, j] <= limit))
            if bad.size and bad[0] < first:
                first = int(bad[0])
                why = f"{text} = {value[first, j]:.3g} > {limit:.3g}"
        mask[:first, j] = True
        if why:
            reasons.append(f"{labels[j]} (clock {j}): {why} at t={t[first]:.6g}; not claimed "
                           "from there on")
    return mask, reasons
