r"""The dominant transfer function sampled on a grid: :class:`GMSTransferFunction`.

:math:`G_0 = B/P` or :math:`G_1 = G_0 - (P_p/P)\,\partial_t G_0` of
:math:`\sum_i a_i(t)\, y^{(i)} = \sum_j b_j(t)\, u^{(j)}` (R 9.6, 9.7; theory.md, *Control*;
derived in :mod:`controllers.gms.transfer`, whose ``dominant_tf`` builds it). Coefficients in
descending powers on a strictly increasing grid ``t`` (checked in
:mod:`controllers.gms.transfer_inputs`), cubic Hermite between nodes; ``omega`` in rad per
unit of ``t``. It gives :math:`G(s, t_k)`, its partial derivatives, frequency responses,
python-control objects at one time, the frozen poles (the GMS clocks), the zeros and the
response from rest to an input (:mod:`controllers.gms.transfer_response`).
"""

from __future__ import annotations

import copy
from collections.abc import Callable

import control
import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import CubicHermiteSpline

from controllers.gms.clock import ComplexArray, FloatArray
from controllers.gms.transfer_inputs import (
    CoefficientSpec,
    _grid,
    _order,
    _rates,
    _real_finite,
    _rows,
)
from controllers.gms.transfer_response import (
    Coefficients,
    modal_forced_response,
    pole_rates,
    poly_derivative_rows,
    poly_values,
    track_poles,
)

__all__ = ["GMSTransferFunction"]


class GMSTransferFunction:
    r"""Dominant transfer function of a slowly varying linear system, sampled on a grid.

    Represents :math:`G_0 = B/P` (``order=0``) or :math:`G_1 = G_0 - (P_p/P)\,\partial_t G_0`
    (``order=1``) of :math:`\sum a_i(t) y^{(i)} = \sum b_j(t) u^{(j)}` (see the module
    docstring). Build it with :func:`dominant_tf`.

    Parameters
    ----------
    num, den : array_like or callable
        Coefficients in descending powers (:data:`CoefficientSpec`); ``den[0]`` must not
        vanish on the grid and the system must be proper (after dropping numerator rows that
        are identically zero).
    t : array_like
        Strictly increasing grid, at least 3 points.
    order : {0, 1}
        Order of the slow-variation expansion.

    Raises
    ------
    ValueError
        For a bad grid, shapes that do not match ``t``, non-finite values, a leading
        denominator coefficient that is zero somewhere, an improper system or a bad order.

    Attributes
    ----------
    t : ndarray
        The grid.
    num, den : ndarray
        Coefficient samples, shape ``(n_coef, N)``.
    num_rate, den_rate : ndarray
        Their time derivatives on the grid.
    order : int
        0 or 1.
    """

    def __init__(self, num: CoefficientSpec, den: CoefficientSpec, t: ArrayLike,
                 order: int = 0) -> None:
        grid = _grid(t)
        numr = _rows("num", num, grid)
        denr = _rows("den", den, grid)
        zero = np.flatnonzero(denr[0] == 0.0)
        if zero.size:
            j = int(zero[0])
            raise ValueError(
                f"den[0] (the leading denominator coefficient) is zero at t[{j}] = "
                f"{float(grid[j])!r}"
            )
        keep = np.flatnonzero(np.any(numr != 0.0, axis=1))
        numr = numr[keep[0]:] if keep.size else numr[-1:]
        if numr.shape[0] > denr.shape[0]:
            raise ValueError(
                f"num has degree {numr.shape[0] - 1} > den degree {denr.shape[0] - 1}: the "
                "system is improper"
            )
        self._order = _order(order)
        self._t = grid
        self._num, self._den = numr, denr
        self._num_rate, self._den_rate = _rates(numr, grid), _rates(denr, grid)
        for arr in (self._t, self._num, self._den, self._num_rate, self._den_rate):
            arr.flags.writeable = False
        self._num_spline = CubicHermiteSpline(grid, numr, self._num_rate, axis=1)
        self._den_spline = CubicHermiteSpline(grid, denr, self._den_rate, axis=1)
        self._clocks = track_poles(grid, denr, self._den_rate)
        self._clocks.flags.writeable = False

    # -- attributes ---------------------------------------------------------------------
    @property
    def t(self) -> FloatArray:
        """The grid."""
        return self._t

    @property
    def num(self) -> FloatArray:
        """Numerator coefficient samples, descending powers, shape ``(m + 1, N)``."""
        return self._num

    @property
    def den(self) -> FloatArray:
        """Denominator coefficient samples, descending powers, shape ``(n + 1, N)``."""
        return self._den

    @property
    def num_rate(self) -> FloatArray:
        """:math:`d b_j / dt` on the grid (zero rows for constant coefficients)."""
        return self._num_rate

    @property
    def den_rate(self) -> FloatArray:
        """:math:`d a_i / dt` on the grid (zero rows for constant coefficients)."""
        return self._den_rate

    @property
    def order(self) -> int:
        """Order of the slow-variation expansion (0 or 1)."""
        return self._order

    @property
    def clocks(self) -> ComplexArray:
        r"""The GMS clocks: frozen poles :math:`P(\lambda_j(t), t) = 0`, shape ``(n, N)``.

        Row ``j`` is one pole followed continuously along the grid (at ``t[0]`` sorted by real
        then imaginary part; afterwards matched to the prediction
        :math:`\lambda_j + \lambda_j' \Delta t` by minimal total distance).
        """
        return self._clocks

    @property
    def clock_rates(self) -> ComplexArray:
        r""":math:`d\lambda_j/dt = -P_t(\lambda_j)/P_p(\lambda_j)` along :attr:`clocks`."""
        return pole_rates(self._clocks.T, self._den, self._den_rate).T

    @property
    def slowness(self) -> float:
        r"""Expansion parameter estimate :math:`\epsilon = \max_{t, j}|\lambda_j'|/|\lambda_j|^2`.

        The relative change of a clock over one of its own time constants
        (:math:`1/|\lambda_j|`); ``inf`` if a pole is at the origin, 0 for an LTI system.
        The first-order correction is :math:`O(\epsilon)` and its error :math:`O(\epsilon^2)`.
        """
        if self._clocks.shape[0] == 0:
            return 0.0
        rate = np.abs(self.clock_rates)
        if not np.any(rate):
            return 0.0
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = rate / np.abs(self._clocks) ** 2
        return float(np.nanmax(np.where(rate == 0.0, 0.0, ratio)))

    def with_order(self, order: int) -> GMSTransferFunction:
        """The same system at another expansion order (shares the read-only arrays)."""
        use = _order(order)
        if use == self._order:
            return self
        other = copy.copy(self)
        other._order = use
        return other

    # -- evaluation ---------------------------------------------------------------------
    def _times(self, t_k: ArrayLike) -> tuple[FloatArray, bool]:
        arr = np.asarray(t_k)
        scalar = arr.ndim == 0
        if arr.ndim > 1:
            raise ValueError(f"t_k must be a scalar or 1-D, got shape {arr.shape}")
        arr = _real_finite("t_k", np.atleast_1d(arr), lambda j: "")
        out = np.flatnonzero((arr < self._t[0]) | (arr > self._t[-1]))
        if out.size:
            raise ValueError(
                f"t_k = {float(arr[out[0]])!r} is outside the grid "
                f"[{float(self._t[0])!r}, {float(self._t[-1])!r}]"
            )
        return arr, scalar

    def _clock_prediction(self, times: FloatArray) -> ComplexArray:
        """The tracked clocks linearly interpolated to ``times`` (labels for the poles)."""
        k = self._clocks
        out = np.empty((k.shape[0], times.size), dtype=complex)
        for j, row in enumerate(k):
            out[j] = np.interp(times, self._t, row.real) + 1j * np.interp(times, self._t, row.imag)
        return out

    def coefficients(self, t_k: ArrayLike) -> Coefficients:
        """Interpolated coefficients and their time derivatives at ``t_k`` (1-D).

        Returns
        -------
        Coefficients
            ``num``, ``num_rate``, ``den``, ``den_rate``, each of shape ``(n_coef, len(t_k))``;
            exact samples at grid nodes of constant rows.
        """
        times, _ = self._times(np.atleast_1d(np.asarray(t_k, dtype=float)))
        return Coefficients(
            np.asarray(self._num_spline(times)),
            np.asarray(self._num_spline(times, 1)),
            np.asarray(self._den_spline(times)),
            np.asarray(self._den_spline(times, 1)),
        )

    def _values(self, s: np.ndarray, times: FloatArray, order: int,
                which: str = "G") -> ComplexArray:
        c = self.coefficients(times)
        flat = np.asarray(s, dtype=complex).ravel()
        B, Bt = poly_values(c.num, flat), poly_values(c.num_rate, flat)
        P, Pt = poly_values(c.den, flat), poly_values(c.den_rate, flat)
        Pp = poly_values(poly_derivative_rows(c.den), flat)
        if which == "p":
            Bp = poly_values(poly_derivative_rows(c.num), flat)
            return (Bp * P - B * Pp) / P**2
        dG0 = (Bt * P - B * Pt) / P**2
        if which == "t":
            return dG0
        G = B / P
        if order == 1:
            G = G - Pp / P * dG0
        return G

    def _shaped(self, values: ComplexArray, s: np.ndarray, scalar: bool) -> ComplexArray:
        shape = np.shape(s)
        if scalar:
            return values[0].reshape(shape)
        return values.reshape((values.shape[0], *shape))

    def evaluate(self, s: ArrayLike, t_k: ArrayLike) -> ComplexArray:
        r"""Values :math:`G(s, t_k)` at this object's order, at complex ``s``.

        Parameters
        ----------
        s : array_like of complex
            Laplace variable (any shape).
        t_k : float or 1-D array_like
            Times inside the grid.

        Returns
        -------
        ndarray of complex
            Shape of ``s`` for scalar ``t_k``, else ``(len(t_k),) + s.shape``.
        """
        times, scalar = self._times(t_k)
        sv = np.asarray(s)
        return self._shaped(self._values(sv, times, self._order), sv, scalar)

    __call__ = evaluate

    def partial_p(self, s: ArrayLike, t_k: ArrayLike) -> ComplexArray:
        r""":math:`\partial G_0/\partial p = (B_p P - B P_p)/P^2` at ``s``, ``t_k``."""
        times, scalar = self._times(t_k)
        sv = np.asarray(s)
        return self._shaped(self._values(sv, times, 0, "p"), sv, scalar)

    def partial_t(self, s: ArrayLike, t_k: ArrayLike) -> ComplexArray:
        r""":math:`\partial G_0/\partial t = (B_t P - B P_t)/P^2` at ``s``, ``t_k``."""
        times, scalar = self._times(t_k)
        sv = np.asarray(s)
        return self._shaped(self._values(sv, times, 0, "t"), sv, scalar)

    def frequency_response(self, omega: ArrayLike, t_k: ArrayLike) -> ComplexArray:
        r"""Complex frequency response :math:`G(j\omega, t_k)` at this object's order.

        Parameters
        ----------
        omega : array_like
            Angular frequencies (rad per unit of ``t``).
        t_k : float or 1-D array_like
            Times inside the grid.

        Returns
        -------
        ndarray of complex
            Shape of ``omega`` for scalar ``t_k``, else ``(len(t_k),) + omega.shape``.
            For ``u = cos(omega t)`` the steady response is
            :math:`\operatorname{Re}(G e^{j\omega t})` to :math:`O(\epsilon^{order + 1})`.
        """
        w = np.asarray(omega, dtype=float)
        return self.evaluate(1j * w, t_k)

    def frd(self, omega: ArrayLike, t_k: float) -> control.FrequencyResponseData:
        """:meth:`frequency_response` at one time as python-control ``FrequencyResponseData``."""
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        return control.frd(self.frequency_response(w, float(t_k)), w)

    def _polynomials(self, t_k: float) -> tuple[FloatArray, FloatArray, FloatArray | None]:
        """``(numerator, denominator, correction)`` of the rational function at ``t_k``."""
        times, _ = self._times(float(t_k))
        c = self.coefficients(times)
        b, a = c.num[:, 0], c.den[:, 0]
        if self._order == 0:
            return b, a, None
        bt, at = c.num_rate[:, 0], c.den_rate[:, 0]
        ap = np.polyder(a) if a.size > 1 else np.zeros(1)
        corr = np.polymul(ap, np.polysub(np.polymul(bt, a), np.polymul(b, at)))
        if not np.any(corr):
            return b, a, None
        a2 = np.polymul(a, a)
        return np.polysub(np.polymul(b, a2), corr), np.polymul(a, a2), corr

    def at(self, t_k: float) -> control.TransferFunction:
        r"""The transfer function at one time, as a python-control object.

        Order 0: ``control.tf(B, P)``, the frozen transfer function. Order 1:
        ``control.tf(B P^2 - P_p (B_t P - B P_t), P^3)``; where the correction vanishes
        (constant coefficients) ``control.tf(B, P)`` itself.

        Parameters
        ----------
        t_k : float
            A time inside the grid.

        Returns
        -------
        control.TransferFunction
        """
        n, d, _ = self._polynomials(t_k)
        return control.tf(n, d)

    def poles(self, t_k: float) -> ComplexArray:
        """Poles of :meth:`at` (``t_k``): the frozen poles, each three times at order 1.

        Computed from :math:`P` alone, so a triple pole is not split by root-finding.
        """
        _, _, corr = self._polynomials(t_k)
        c = self.coefficients(float(t_k))
        lam = np.sort_complex(np.roots(c.den[:, 0]).astype(complex))
        return lam if corr is None else np.sort_complex(np.repeat(lam, 3))

    def zeros(self, t_k: float) -> ComplexArray:
        r"""Zeros of :meth:`at` (``t_k``), the roots of its numerator.

        At order 1 the numerator has degree :math:`m + 2n`: the shifted frozen zeros and
        :math:`2n` zeros at :math:`O(\epsilon^{1/2})` from the poles.
        """
        n, _, _ = self._polynomials(t_k)
        return np.sort_complex(np.roots(n).astype(complex))

    def forced_response(self, t_eval: ArrayLike, u: ArrayLike | Callable[[FloatArray], ArrayLike],
                        order: int | None = None) -> np.ndarray:
        r"""GMS response from rest to the input ``u`` (frozen-pole modal solution).

        See :func:`controllers.gms.transfer_response.modal_forced_response`: order 0 is the
        frozen-pole modal solution, order 1 adds the slow amplitude factor and the first-order
        modal coupling; for constant coefficients both equal ``control.forced_response``
        (``u`` linear between samples, zero initial state).

        Parameters
        ----------
        t_eval : array_like
            Strictly increasing times inside the grid, resolving the clocks and ``u``.
        u : array_like or callable
            Input samples on ``t_eval`` (real or complex) or a callable of ``t``.
        order : {0, 1}, optional
            Defaults to :attr:`order`.

        Returns
        -------
        ndarray
            Output on ``t_eval``; real for real ``u``.
        """
        times, _ = self._times(_grid(t_eval, "t_eval", 2))
        uu = np.asarray(u(times) if callable(u) else u)
        if uu.ndim == 0:
            uu = np.full(times.shape, uu)
        if uu.shape != times.shape:
            raise ValueError(f"u must have the shape of t_eval {times.shape}, got {uu.shape}")
        if not np.issubdtype(uu.dtype, np.number):
            raise ValueError(f"u must be numeric, got dtype {uu.dtype}")
        bad = np.flatnonzero(~np.isfinite(uu))
        if bad.size:
            raise ValueError(f"u[{bad[0]}] = {uu[bad[0]].item()!r} is not finite")
        use = self._order if order is None else _order(order)
        return modal_forced_response(times, uu, self.coefficients(times), use,
                                     self._clock_prediction(times))

    def __repr__(self) -> str:
        return (
            f"GMSTransferFunction(order={self._order}, degree {self._num.shape[0] - 1}/"
            f"{self._den.shape[0] - 1}, t in [{self._t[0]:g}, {self._t[-1]:g}], "
            f"N={self._t.size}, slowness={self.slowness:.3g})"
        )
