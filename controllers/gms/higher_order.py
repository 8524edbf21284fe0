r"""First-order GMS of slowly varying n-th order scalar equations and vector systems.

Scalar form (theory.md section 3, R 2.3): coefficients in *descending* powers, as numpy and
python-control order polynomials,

.. math::

    w_n(t)\, y^{(n)} + w_{n-1}(t)\, y^{(n-1)} + \dots + w_0(t)\, y = 0, \qquad
    P(k; t) = \sum_{i=0}^{n} w_i(t)\, k^i .

The clocks :math:`k_j(t)` are the roots of :math:`P`, tracked continuously
(:func:`controllers.gms.tracking.track_branches`). Substituting :math:`y = A\, e^{\int k}` gives
:math:`P(k) A + [P'(k) A' + \tfrac12 P''(k) k' A] + O(\epsilon^2) = 0` (:math:`' = d/dt`
on :math:`A, k`; :math:`P' = \partial P/\partial k`); the bracket vanishes for

.. math::

    A_j = P'(k_j)^{-1/2} \exp\Big(\tfrac12 \int_{t_0}^{t}
          \frac{(\partial_t P')(k_j)}{P'(k_j)}\, dt\Big), \qquad
    \frac{A_j'}{A_j} = \frac{P''(k_j)\, (\partial_t P)(k_j)}{2 P'(k_j)^2}, \quad
    k_j' = -\frac{(\partial_t P)(k_j)}{P'(k_j)},

with :math:`(\partial_t P)(k) = \sum_i w_i'(t) k^i` (coefficient derivatives by second-order
differences) and :math:`P'(k_j)^{-1/2}` on the branch continuous from the principal value at
:math:`t_0`. For :math:`n = 2`, :math:`w_2 = 1` this is
:func:`controllers.gms.clock.gms_slow_factor`. The total is
:math:`y = \sum_j c_j A_j e^{\int k_j}`.

Initial conditions :math:`y^{(m)}(t_0)`, :math:`m < n`, are met with the first-order
derivatives of the approximate fundamental set,

.. math::

    y_j^{(m)} \approx \Big[k_j^m + m\, k_j^{m-1} \frac{A_j'}{A_j}
        + \binom{m}{2} k_j^{m-2} k_j'\Big] y_j ,

the terms of order :math:`\epsilon^0, \epsilon^1` of the exact derivative (exact for
:math:`m \le 1`; the neglected :math:`A'', k'', (A'/A)^2, \dots` are :math:`O(\epsilon^2)`),
so the fit adds no error beyond the first-order one. The fast solution
:math:`\sum_j c_j^f e^{\int k_j}` is fitted with :math:`y_j^{(m)} = k_j^m y_j`.

The scalar expansion is computed in :mod:`controllers.gms.scalar`.

Vector form :math:`x' = A(t) x`: :mod:`controllers.gms.vector`. Turning points, mode labels and
validity: :mod:`controllers.gms.modes`. Past the first turning point of a clock its
contribution, and so ``fast`` and ``total``, are NaN (no connection formulas).

Slowness of clock :math:`j`: :math:`\rho_j = |k_j'| / \min_{l \ne j} |k_j - k_l|^2`, the
relative size of the neglected coupling of clock :math:`j` into the others (from the
companion form); for :math:`n = 2`, :math:`w_1` constant, :math:`\rho = |q'|/(8|q|^{3/2})`, so
the default ``rho_max = 0.125`` is the second-order solver's :math:`|q'|/|q|^{3/2} \le 1`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from controllers.gms.clock import ComplexArray, FloatArray
from controllers.gms.inputs import _grid, _positive, _real_finite, _sample
from controllers.gms.modes import (
    System,
    TurningPoint,
    find_turning_points,
    label_modes,
    validity_masks,
)
from controllers.gms.scalar import _polynomial_clocks, _scalar_expansion
from controllers.gms.turning_points import first_sign_change
from controllers.gms.vector import GAUGES, Gauge, eigensystem, vector_expansion

__all__ = ["GMSLinearSolution", "solve_linear"]

Coefficients = ArrayLike | Sequence[ArrayLike | Callable[[FloatArray], ArrayLike]] | Callable[
    [FloatArray], ArrayLike]
"""Scalar coefficients: an (n+1, N) array, n+1 rows (arrays or callables), or a callable."""
Matrices = ArrayLike | Callable[[FloatArray], ArrayLike]
"""System matrices: an (N, n, n) array or a vectorised callable of ``t``."""


@dataclass(frozen=True)
class GMSLinearSolution:
    """First-order GMS solution of a scalar n-th order equation or a vector system.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Grid.
    clocks : ndarray of complex, shape (N, n)
        Roots of :math:`P` or eigenvalues of :math:`A`, on continuous branches.
    fast, total : ndarray, shape (N,) scalar or (N, n) vector
        Fast and slow x fast solutions (real); NaN from the first turning point on.
    contributions, fast_contributions : ndarray of complex, shape (N, n) or (N, n, n)
        Each clock's term; NaN past that clock's first turning point.
    labels : tuple of str
        Mode label of each clock (:func:`controllers.gms.modes.label_modes`).
    valid_clocks : ndarray of bool, shape (N, n)
        Where each clock's term is claimed (before its turning points, slow, resolved).
    valid : ndarray of bool, shape (N,)
        All clocks valid.
    turning_points : tuple of TurningPoint
        Every turning point on the grid, by time.
    slowness : ndarray, shape (N, n)
        Local slowness of each clock (module docstrings).
    slow : ndarray of complex, shape (N, n)
        Slow factors: :math:`A_j` (scalar), :math:`c_j/c_j(t_0)` (vector, reference gauge; ones
        in the transport gauge).
    amplitudes : ndarray of complex, shape (n,)
        Fitted constants :math:`c_j`.
    eigenvectors, left_eigenvectors : ndarray of complex or None
        Vector systems: ``eigenvectors[i, :, j]`` is :math:`v_j`, ``left_eigenvectors[i, j, :]``
        is :math:`w_j`, in the chosen gauge.
    gauge : str or None
        ``"reference"`` or ``"transport"`` (vector systems).
    kind : str
        ``"scalar"`` or ``"vector"``.
    warnings : tuple of str
        Turning points, validity limits, labelling notes.
    """

    t: FloatArray
    clocks: ComplexArray
    fast: FloatArray
    total: FloatArray
    contributions: ComplexArray
    fast_contributions: ComplexArray
    labels: tuple[str, ...]
    valid_clocks: NDArray[np.bool_]
    valid: NDArray[np.bool_]
    turning_points: tuple[TurningPoint, ...]
    slowness: FloatArray
    slow: ComplexArray
    amplitudes: ComplexArray
    eigenvectors: ComplexArray | None
    left_eigenvectors: ComplexArray | None
    gauge: str | None
    kind: str
    warnings: tuple[str, ...]

    def __post_init__(self) -> None:
        for value in vars(self).values():
            if isinstance(value, np.ndarray):
                value.flags.writeable = False

    @property
    def modes(self) -> tuple[str, ...]:
        """Distinct mode labels in clock order."""
        return tuple(dict.fromkeys(self.labels))

    def _columns(self, label: str) -> list[int]:
        cols = [j for j, name in enumerate(self.labels) if name == label]
        if not cols:
            raise ValueError(f"no mode labelled {label!r}; modes are {self.modes}")
        return cols

    def mode(self, label: str, fast: bool = False) -> FloatArray:
        """Real response of one mode: the sum of its clocks' terms.

        Parameters
        ----------
        label : str
            A mode label.
        fast : bool, optional
            The fast instead of the total solution.

        Returns
        -------
        ndarray
            Shape (N,) or (N, n); NaN past the mode's first turning point.
        """
        terms = self.fast_contributions if fast else self.contributions
        return np.asarray(terms[:, self._columns(label)].sum(axis=1).real)

    def mode_valid(self, label: str) -> NDArray[np.bool_]:
        """Where every clock of the mode ``label`` is valid."""
        return np.asarray(self.valid_clocks[:, self._columns(label)].all(axis=1))


def _t_grid(t: ArrayLike) -> FloatArray:
    return _grid(t, "t")


def _coefficient_rows(coefficients: Coefficients, t: FloatArray) -> FloatArray:
    raw = coefficients(t) if callable(coefficients) else coefficients
    rows = list(raw) if isinstance(raw, Sequence) else None
    if rows is None:
        arr = np.asarray(raw)
        if arr.ndim != 2:
            raise ValueError(f"coefficients must have shape (n+1, N) = (n+1, {t.size}), "
                             f"got {arr.shape}")
        rows = list(arr)
    if len(rows) < 2:
        raise ValueError(f"coefficients need n+1 >= 2 rows (w_n, ..., w_0), got {len(rows)}")
    n = len(rows) - 1
    return np.array([_sample(f"coefficients[{i}] (w_{n - i})", r, t) for i, r in
                     enumerate(rows)])


def _matrices(A: Matrices, t: FloatArray) -> FloatArray:
    arr = np.asarray(A(t) if callable(A) else A)
    if arr.ndim != 3 or arr.shape[0] != t.size or arr.shape[1] != arr.shape[2]:
        raise ValueError(f"A must have shape (N, n, n) with N = {t.size}, got {arr.shape}")
    return _real_finite(arr, "A", lambda i: f" at t={float(t[i])!r}")


def _initial_state(x0: ArrayLike | None, n: int, what: str) -> FloatArray:
    if x0 is None:
        raise ValueError(f"x0 is required: {what}")
    arr = np.asarray(x0)
    if arr.shape != (n,):
        raise ValueError(f"x0 must have shape ({n},) ({what}), got {arr.shape}")
    return _real_finite(arr, "x0")


def _domains(tps: tuple[TurningPoint, ...], n: int, n_t: int) -> NDArray[np.intp]:
    domain = np.full(n, n_t, dtype=np.intp)
    for tp in tps:
        for j in tp.clocks:
            domain[j] = min(domain[j], tp.index)
    return domain


def _cells(k: ComplexArray) -> FloatArray:
    n = k.shape[1]
    gap = np.abs(k[:, :, None] - k[:, None, :])
    gap[:, np.arange(n), np.arange(n)] = np.inf
    sep = gap.min(axis=2)
    cell = np.zeros(k.shape)
    cell[1:] = np.abs(np.diff(k, axis=0)) / np.minimum(sep[1:], sep[:-1])
    return cell


def _turning_notes(tps: tuple[TurningPoint, ...], t: FloatArray,
                   domain: NDArray[np.intp]) -> list[str]:
    notes = []
    for tp in tps:
        first = all(domain[j] == tp.index for j in tp.clocks)
        tail = (f"; their terms, fast and total are NaN from t={t[tp.index]:.6g} on"
                if first and tp.index < t.size else " (after an earlier turning point of "
                "these clocks)" if not first else "")
        what = (" (roll and spiral coalesce into a roll-spiral oscillation)"
                if tp.kind == "real->oscillatory" and set(tp.modes) == {"roll", "spiral"}
                else "")
        notes.append(f"turning point ({tp.kind}) of {' / '.join(tp.modes)} (clocks "
                     f"{tp.clocks[0]}, {tp.clocks[1]}) at t={tp.time:.6g}{what}{tail}; "
                     "first-order solution not valid beyond")
    return notes


def solve_linear(
    t: ArrayLike,
    coefficients: Coefficients | None = None,
    A: Matrices | None = None,
    x0: ArrayLike | None = None,
    *,
    system: System = "generic",
    gauge: Gauge = "reference",
    rho_max: float = 0.125,
    cell_max: float = 0.25,
    coalescence_tol: float = 1e-3,
) -> GMSLinearSolution:
    r"""First-order GMS solution of a scalar n-th order equation or of :math:`x' = A(t) x`.

    Parameters
    ----------
    t : array_like
        Strictly increasing grid, at least 3 points. It must resolve the coefficients and the
        clocks' motion, not the oscillation.
    coefficients : array_like, sequence or callable, optional
        Scalar equation :math:`\sum_i w_i y^{(i)} = 0`: shape (n+1, N), *descending* order
        ``[w_n, w_{n-1}, ..., w_0]``; rows may be vectorised callables of ``t``. :math:`w_n`
        must not vanish.
    A : array_like or callable, optional
        Vector system: real matrices of shape (N, n, n) or a vectorised callable returning
        them. Give exactly one of ``coefficients`` and ``A``.
    x0 : array_like, shape (n,)
        Scalar: :math:`y(t_0), y'(t_0), \dots, y^{(n-1)}(t_0)`; vector: :math:`x(t_0)`.
    system : {"generic", "longitudinal", "lateral"}
        Mode-labelling rule (:func:`controllers.gms.modes.label_modes`).
    gauge : {"reference", "transport"}
        Eigenvector gauge of a vector system (:mod:`controllers.gms.vector`); the solution does
        not depend on it.
    rho_max, cell_max : float
        A clock is valid while its slowness is at most ``rho_max`` and it moves by at most
        ``cell_max`` of its distance to the nearest other clock per grid cell.
    coalescence_tol : float
        Relative clock separation below which a close approach is a coalescence.

    Returns
    -------
    GMSLinearSolution
        Errors are first order: :math:`O(\epsilon)` over :math:`O(1/\epsilon)` fast time, for
        coefficients :math:`w_i(\epsilon t)`; exact (to rounding) for constant coefficients.

    Raises
    ------
    ValueError
        Wrong shapes, a non-increasing or non-finite grid, NaN or inf in the data, complex
        data, neither or both of ``coefficients`` and ``A``, a vanishing leading coefficient,
        clocks coinciding at ``t[0]``, unknown ``system`` or ``gauge``, nonpositive thresholds.
    """
    tg = _t_grid(t)
    if (coefficients is None) == (A is None):
        raise ValueError("give exactly one of coefficients (scalar equation) and A (vector "
                         "system)")
    if gauge not in GAUGES:
        raise ValueError(f"gauge must be one of {GAUGES}, got {gauge!r}")
    rho_max, cell_max = _positive("rho_max", rho_max), _positive("cell_max", cell_max)
    coalescence_tol = _positive("coalescence_tol", coalescence_tol)
    if coefficients is not None:
        w = _coefficient_rows(coefficients, tg)
        n = w.shape[0] - 1
        lead = first_sign_change(w[0])
        if lead < tg.size:
            raise ValueError(f"the leading coefficient w_{n} (coefficients[0]) vanishes or "
                             f"changes sign by t={float(tg[lead])!r}: a singular point")
        y0 = _initial_state(x0, n, "y and its first n-1 derivatives at t[0]")
        k = _polynomial_clocks(w)
    else:
        assert A is not None
        mats = _matrices(A, tg)
        n = mats.shape[1]
        y0 = _initial_state(x0, n, "the state at t[0]")
        eig = eigensystem(tg, mats)
        k = eig.eigenvalues
    labels, label_note = label_modes(k[0], system)
    tps = find_turning_points(tg, k, labels, coalescence_tol=coalescence_tol)
    domain = _domains(tps, n, tg.size)
    for tp in tps:
        if tp.index == 0:
            raise ValueError(f"clocks {tp.clocks} ({' / '.join(tp.modes)}) coincide at t[0] "
                             f"= {float(tg[0])!r}: the first-order solution cannot be fitted there")
    if coefficients is not None:
        exp = _scalar_expansion(tg, w, k, y0, domain)
        kind, used_gauge = "scalar", None
    else:
        exp = vector_expansion(tg, mats, y0, eig, domain, gauge)
        kind, used_gauge = "vector", gauge

    contributions = np.array(exp.contributions)
    fast_contributions = np.array(exp.fast_contributions)
    for j, d in enumerate(domain):
        contributions[d:, j] = np.nan
        fast_contributions[d:, j] = np.nan
    total_c = contributions.sum(axis=1)
    fast_c = fast_contributions.sum(axis=1)
    notes = ([label_note] if label_note else []) + _turning_notes(tps, tg, domain) + exp.notes
    finite = np.isfinite(total_c)
    if finite.any():
        scale = float(np.max(np.abs(total_c[finite]))) or 1.0
        residue = float(np.max(np.abs(total_c[finite].imag))) / scale
        if residue > 1e-8:
            notes.append(f"imaginary residue {residue:.2g} of the total (conjugate clocks not "
                         "tracked as pairs); its real part is returned")
    criteria = [("slowness", exp.slowness, rho_max),
                ("clock step per cell / separation", _cells(k), cell_max), *exp.criteria]
    valid_clocks, reasons = validity_masks(tg, domain, criteria, labels)
    notes += reasons
    return GMSLinearSolution(
        t=tg, clocks=k, fast=np.asarray(fast_c.real), total=np.asarray(total_c.real),
        contributions=contributions, fast_contributions=fast_contributions, labels=labels,
        valid_clocks=valid_clocks, valid=np.asarray(valid_clocks.all(axis=1)), turning_points=tps,
        slowness=exp.slowness, slow=exp.slow, amplitudes=exp.amplitudes,
        eigenvectors=exp.right, left_eigenvectors=exp.left, gauge=used_gauge, kind=kind,
        warnings=tuple(notes),
    )
