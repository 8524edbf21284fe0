r"""Clocks, Liouville invariant and the grid calculus of the GMS solution.

For the slowly varying linear equation

.. math::

    y'' + \omega_1(x) y' + \omega_0(x) y = f(x)

the generalized-multiple-scales (GMS) *clock* is a root of the frozen characteristic equation
:math:`k^2 + \omega_1 k + \omega_0 = 0`,

.. math::

    k = -\tfrac12 \omega_1 + i \sqrt{q}, \qquad q = \omega_0 - \tfrac14 \omega_1^2,

(theory.md section 2). The substitution :math:`y = z \exp(-\tfrac12 \int \omega_1)` gives the
Liouville normal form :math:`z'' + \Omega z = 0` with the invariant
:math:`\Omega = q - \tfrac12 \omega_1'`.

The independent variable ``x`` is whatever the caller integrates in (the papers use
``xi``, the number of reference lengths flown, which is dimensionless); ``k`` has units of
1/[x], ``q`` and ``Omega`` units of 1/[x]^2.

This module also holds the grid calculus shared by the solver: cumulative quadrature
(:func:`cumulative_integral`, composite Simpson, error :math:`O(h^4)`) and differentiation of
sampled coefficients (:func:`derivative`, second-order differences, error :math:`O(h^2)`).
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import cumulative_simpson, cumulative_trapezoid

__all__ = [
    "ComplexArray",
    "FloatArray",
    "IntArray",
    "clock",
    "cumulative_integral",
    "cumulative_trapezoid_integral",
    "derivative",
    "discriminant",
    "gms_slow_factor",
    "grid_derivative",
    "liouville_invariant",
    "second_derivative",
]

FloatArray = NDArray[np.float64]
"""A real array sampled on the grid."""
ComplexArray = NDArray[np.complex128]
"""A complex array sampled on the grid."""
IntArray = NDArray[np.intp]
"""Indices (branch permutations, grid nodes)."""


def cumulative_integral(y: FloatArray, x: FloatArray) -> FloatArray:
    r"""Cumulative integral :math:`\int_{x_0}^{x_j} y\,dx` by composite Simpson.

    Parameters
    ----------
    y : ndarray
        Integrand sampled on ``x`` (any units [y]).
    x : ndarray
        Strictly increasing grid (units [x]).

    Returns
    -------
    ndarray
        Integral at every grid point (units [y][x]), zero at ``x[0]``. The error is
        :math:`O(h^4 \max|y^{(4)}|)` per unit length (trapezoid for fewer than 3 points).
    """
    if y.size == 1:
        return np.zeros_like(y)
    return np.asarray(cumulative_simpson(y, x=x, initial=0.0))


def cumulative_trapezoid_integral(y: FloatArray, x: FloatArray) -> FloatArray:
    """Cumulative trapezoid integral, zero at ``x[0]`` (error :math:`O(h^2)`).

    Used for nonnegative integrands whose kinks Simpson would smear, and as the lower-order
    partner of :func:`cumulative_integral` in the grid-error estimate.

    Parameters
    ----------
    y : ndarray
        Integrand sampled on ``x``.
    x : ndarray
        Strictly increasing grid.

    Returns
    -------
    ndarray
        Cumulative integral, same length as ``x``.
    """
    if y.size == 1:
        return np.zeros_like(y)
    return np.asarray(cumulative_trapezoid(y, x=x, initial=0.0))


def derivative(y: FloatArray, x: FloatArray, edge_order: Literal[1, 2] = 2) -> FloatArray:
    r"""Derivative of a sampled function by second-order finite differences.

    Parameters
    ----------
    y : ndarray
        Samples on ``x``.
    x : ndarray
        Strictly increasing grid, at least 3 points.
    edge_order : {1, 2}, optional
        Order of the one-sided differences at the ends (``numpy.gradient``).

    Returns
    -------
    ndarray
        :math:`dy/dx` with error :math:`O(h^2 \max|y'''|)` (interior and, for
        ``edge_order=2``, the ends).
    """
    return np.asarray(np.gradient(y, x, edge_order=edge_order))


def grid_derivative(y: NDArray[Any], t: FloatArray) -> NDArray[Any]:
    """Derivative along axis 0 of real or complex samples (:func:`derivative` per entry).

    Parameters
    ----------
    y : ndarray, shape (N, ...)
        Samples on the grid.
    t : ndarray, shape (N,)
        Grid.

    Returns
    -------
    ndarray
        Same shape and kind as ``y``, error :math:`O(h^2)`.
    """
    flat = np.asarray(y).reshape(t.size, -1).T
    if np.iscomplexobj(flat):
        out = np.array([derivative(r.real, t) + 1j * derivative(r.imag, t) for r in flat])
    else:
        out = np.array([derivative(r, t) for r in flat])
    return np.asarray(out.T.reshape(np.shape(y)))


def second_derivative(y: FloatArray, x: FloatArray) -> FloatArray:
    r"""Second derivative of a sampled function by the compact three-point formula.

    Parameters
    ----------
    y : ndarray, shape (..., N)
        Samples on ``x`` (a stack of profiles along the last axis).
    x : ndarray, shape (N,)
        Strictly increasing grid, at least 3 points.

    Returns
    -------
    ndarray
        :math:`d^2y/dx^2` along the last axis: in the interior
        :math:`2[(y_{j+1}-y_j)/h_j - (y_j-y_{j-1})/h_{j-1}]/(h_j+h_{j-1})`, error
        :math:`h^2 y^{(4)}/12` on a uniform grid (plus :math:`(h_j-h_{j-1}) y'''/3` on an
        uneven one); at the ends linear extrapolation of the two nearest interior values, error
        :math:`O(h^2)`. (Differentiating :func:`derivative` twice would be first order at the
        ends.)
    """
    h = np.diff(x)
    slope = np.diff(y, axis=-1) / h
    out = np.empty_like(y)
    out[..., 1:-1] = 2.0 * np.diff(slope, axis=-1) / (h[1:] + h[:-1])
    if y.shape[-1] == 3:
        out[..., 0] = out[..., -1] = out[..., 1]
        return out
    out[..., 0] = out[..., 1] + (out[..., 1] - out[..., 2]) * (x[1] - x[0]) / (x[2] - x[1])
    out[..., -1] = out[..., -2] + (out[..., -2] - out[..., -3]) * (x[-1] - x[-2]) / (
        x[-2] - x[-3])
    return out


def discriminant(omega1: FloatArray, omega0: FloatArray) -> FloatArray:
    r"""Reduced discriminant :math:`q = \omega_0 - \omega_1^2/4` of the clock equation.

    Parameters
    ----------
    omega1, omega0 : ndarray
        Damping (1/[x]) and stiffness (1/[x]^2) coefficients.

    Returns
    -------
    ndarray
        ``q`` (1/[x]^2); the papers' :math:`D = |\omega_1^2 - 4\omega_0| = 4|q|`. The clock is
        complex (oscillatory motion) where ``q > 0`` and real where ``q < 0``.
    """
    return omega0 - 0.25 * omega1**2


def liouville_invariant(x: FloatArray, omega1: FloatArray, omega0: FloatArray) -> FloatArray:
    r"""Invariant :math:`\Omega = \omega_0 - \omega_1^2/4 - \omega_1'/2` of the Liouville form.

    Parameters
    ----------
    x : ndarray
        Grid.
    omega1, omega0 : ndarray
        Coefficients sampled on ``x``.

    Returns
    -------
    ndarray
        :math:`\Omega` (1/[x]^2), with :math:`\omega_1'` from :func:`derivative`.
    """
    return discriminant(omega1, omega0) - 0.5 * derivative(omega1, x)


def clock(omega1: FloatArray, omega0: FloatArray) -> ComplexArray:
    r"""The GMS clock, the root of :math:`k^2 + \omega_1 k + \omega_0 = 0` on a continuous branch.

    Parameters
    ----------
    omega1, omega0 : ndarray
        Coefficients sampled on the grid.

    Returns
    -------
    ndarray of complex
        :math:`k = -\omega_1/2 + i\sqrt{q}` where :math:`q \ge 0` (the root with
        :math:`k_i \ge 0`) and :math:`k = -\omega_1/2 + \sqrt{-q}` (the larger real root) where
        :math:`q < 0`. Both roots coincide where :math:`q = 0`, so the branch is continuous
        through a turning point. The other root is :math:`-\omega_1 - k`.
    """
    q = discriminant(omega1, omega0)
    root = np.sqrt(np.abs(q))
    k = (-0.5 * omega1).astype(complex)
    k += np.where(q >= 0.0, 1j * root, root)
    return k


def gms_slow_factor(x: FloatArray, omega1: FloatArray, omega0: FloatArray) -> ComplexArray:
    r"""The literal first-order GMS slow factor of theory.md section 2.

    .. math::

        A = (2k + \omega_1)^{-1/2}
            \exp\left(\tfrac12 \int_{x_0}^{x} \frac{\omega_1'}{2k + \omega_1}\,dx\right),

    the solution of :math:`k' A + (2k + \omega_1) A' = 0`. With :math:`2k + \omega_1 = 2i\sqrt q`
    its modulus is :math:`D^{-1/4}` and its phase is
    :math:`-\pi/4 - \tfrac14 \int \omega_1'/\sqrt q`.

    Parameters
    ----------
    x : ndarray
        Grid.
    omega1, omega0 : ndarray
        Coefficients on ``x``; ``q`` must not vanish on the grid.

    Returns
    -------
    ndarray of complex
        ``A`` at every grid point. The solver's ``slow="full"`` mode uses the Liouville-Green
        form instead, which agrees with ``A exp(int k)`` to first order (see
        :mod:`controllers.gms.second_order`); this function is the reference for that claim.
    """
    k = clock(omega1, omega0)
    s = 2.0 * k + omega1  # 2 i sqrt(q) or 2 sqrt(-q): never crosses the negative real axis
    integrand = derivative(omega1, x) / s
    phase = cumulative_integral(integrand.real, x) + 1j * cumulative_integral(integrand.imag, x)
    return np.asarray(s ** (-0.5) * np.exp(0.5 * phase))
