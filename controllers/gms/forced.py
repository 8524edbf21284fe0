r"""Forced response by variation of parameters, and detection of resonant forcing.

Given an (approximate) fundamental pair :math:`Y_\pm = A\, e^{\lambda \pm \varphi}`
(amplitude ``A``, log-envelope ``lambda``, phase ``phi``; :math:`\varphi' = \sigma|\varphi'|`,
:math:`\sigma = i` for oscillatory, 1 for exponential motion) with analytic log-derivatives
:math:`Y_\pm'/Y_\pm = A'/A + \lambda' \pm \varphi'`, its Wronskian is analytic,
:math:`W = Y_+ Y_-' - Y_+' Y_- = -2 A^2 e^{2\lambda} \varphi'`, and the particular solution
with zero value and slope at :math:`x_0` is (P eq. 26)

.. math::

    y_p(x) = \tfrac12 \left[ Y_+(x) J_-(x) - Y_-(x) J_+(x) \right], \qquad
    J_\pm(x) = \int_{x_0}^{x} \frac{f(t)}{A(t) \varphi'(t)}
                 e^{\pm\varphi(t) - \lambda(t)}\, dt.

The integrals oscillate as fast as the solution. They are done by a Filon-type rule
(:func:`cumulative_exp_integral`): on each cell the amplitude and the exponent are linear and the
product is integrated exactly, so the error is :math:`O(h^2)` in the *slow* quantities
(curvature of the amplitude ``f/(A phi')`` and of the phase) however few grid points a cycle
of the solution has; the forcing itself must be resolved.
"""

from __future__ import annotations

from math import factorial

import numpy as np
from numpy.typing import NDArray

from controllers.gms.clock import ComplexArray, FloatArray, cumulative_trapezoid_integral

__all__ = ["cumulative_exp_integral", "particular_solution", "resonance_measure"]

_SERIES_RADIUS = 0.1
_E1 = np.array([1.0 / factorial(n + 1) for n in range(12)])  # (e^z - 1)/z
_E2 = np.array([1.0 / (factorial(n) * (n + 2)) for n in range(12)])  # int_0^1 s e^{sz} ds


def _phi_functions(z: ComplexArray) -> tuple[ComplexArray, ComplexArray]:
    r"""Return :math:`E_1 = \int_0^1 e^{sz}ds` and :math:`E_2 = \int_0^1 s e^{sz} ds`.

    Series (12 terms, truncation below 1e-22) for :math:`|z| < 0.1`, closed forms otherwise
    (cancellation error :math:`\lesssim 10^{-15}` there).
    """
    small = np.abs(z) < _SERIES_RADIUS
    e1 = np.empty_like(z)
    e2 = np.empty_like(z)
    zs = z[small]
    e1[small] = np.polynomial.polynomial.polyval(zs, _E1)
    e2[small] = np.polynomial.polynomial.polyval(zs, _E2)
    zb = z[~small]
    e1b = np.expm1(zb) / zb
    e1[~small] = e1b
    e2[~small] = (np.exp(zb) - e1b) / zb
    return e1, e2


def cumulative_exp_integral(
    x: FloatArray, p: NDArray[np.inexact], phi: NDArray[np.inexact]
) -> ComplexArray:
    r"""Cumulative :math:`\int_{x_0}^{x_j} p\, e^{\phi}\,dt`, exact for piecewise-linear p, phi.

    Parameters
    ----------
    x : ndarray
        Strictly increasing grid (units [x]).
    p : ndarray
        Slowly varying amplitude on ``x`` (real or complex).
    phi : ndarray
        Exponent on ``x`` (real or complex); may rotate fast (large imaginary increments per
        cell).

    Returns
    -------
    ndarray of complex
        The integral at every node, zero at ``x[0]``. Overflows if ``Re phi`` exceeds ~700.
    """
    out = np.zeros(x.size, dtype=complex)
    if x.size < 2:
        return out
    h = np.diff(x)
    dphi = np.diff(phi).astype(complex)
    e1, e2 = _phi_functions(dphi)
    cell = h * np.exp(phi[:-1]) * (p[:-1] * e1 + np.diff(p) * e2)
    out[1:] = np.cumsum(cell)
    return out


def particular_solution(
    x: FloatArray,
    f: FloatArray,
    amplitude: FloatArray,
    log_envelope: FloatArray,
    phase: NDArray[np.inexact],
    dphase: NDArray[np.inexact],
) -> FloatArray:
    r"""Variation-of-parameters particular solution on the pair :math:`A e^{\lambda \pm \varphi}`.

    Parameters
    ----------
    x : ndarray
        Grid (units [x]).
    f : ndarray
        Forcing on ``x`` (units [y]/[x]^2).
    amplitude : ndarray
        ``A`` > 0.
    log_envelope : ndarray
        :math:`\lambda`, e.g. :math:`-\tfrac12\int\omega_1`.
    phase, dphase : ndarray
        :math:`\varphi` (zero at ``x[0]``; imaginary for oscillatory motion) and its analytic
        derivative, nonzero.

    Returns
    -------
    ndarray
        :math:`y_p` with :math:`y_p(x_0) = y_p'(x_0) = 0` (real part; the imaginary part is
        rounding for real data).
    """
    weight = f / (amplitude * dphase)
    j_plus = cumulative_exp_integral(x, weight, phase - log_envelope)
    y_plus = amplitude * np.exp(log_envelope + phase)
    if np.iscomplexobj(phase) and not np.any(phase.real) and not np.any(dphase.real):
        # Oscillatory pair: Y_- = conj(Y_+) and J_- = -conj(J_+), so y_p = -Re(Y_+ conj(J_+)).
        return np.asarray(-(y_plus * np.conj(j_plus)).real)
    j_minus = cumulative_exp_integral(x, weight, -phase - log_envelope)
    y_minus = amplitude * np.exp(log_envelope - phase)
    return np.asarray((0.5 * (y_plus * j_minus - y_minus * j_plus)).real)


def resonance_measure(
    x: FloatArray,
    f: FloatArray,
    df: FloatArray,
    d2f: FloatArray,
    omega1: FloatArray,
    omega0: FloatArray,
    k: ComplexArray,
) -> FloatArray:
    r"""Local distance of the forcing's exponent rate from the clock, :math:`\approx |n' - k|/|k|`.

    A forcing :math:`f = \operatorname{Re} e^{n(x)}` is resonant when :math:`n' \approx k`.
    The log-derivative :math:`f'/f` is singular at the zeros of a real forcing, so the
    test uses the frozen operator instead: :math:`f'' + \omega_1 f' + \omega_0 f =
    \operatorname{Re}[((n'-k)(n'-\bar k) + n'') e^n]`, which vanishes at resonance. The
    measure is the ratio of its root-mean-square to that of
    :math:`|f''| + |\omega_1 f'| + |\omega_0 f|` over one local period :math:`2\pi/|k|`;
    for light damping and :math:`n' = k(1 + \delta)` it equals :math:`|\delta|` to first
    order, plus :math:`O(|n''|/|k|^2)` from the forcing's own slow variation.

    Parameters
    ----------
    x : ndarray
        Grid.
    f, df, d2f : ndarray
        Forcing and its first two derivatives (the forcing must be resolved by the grid).
    omega1, omega0 : ndarray
        Coefficients.
    k : ndarray of complex
        Clock.

    Returns
    -------
    ndarray
        Measure at every node; ``inf`` where the forcing vanishes over the window.
    """
    residual = d2f + omega1 * df + omega0 * f
    scale = np.abs(d2f) + np.abs(omega1 * df) + np.abs(omega0 * f)
    s_res = cumulative_trapezoid_integral(residual**2, x)
    s_scale = cumulative_trapezoid_integral(scale**2, x)
    rate = np.maximum(np.abs(k), np.abs(omega1 + k))  # the larger root modulus
    half = np.full(x.size, np.inf)
    np.divide(np.pi, rate, out=half, where=rate > 0.0)
    lo = np.clip(x - half, x[0], x[-1])
    hi = np.clip(x + half, x[0], x[-1])
    num = np.interp(hi, x, s_res) - np.interp(lo, x, s_res)
    den = np.interp(hi, x, s_scale) - np.interp(lo, x, s_scale)
    out = np.full(x.size, np.inf)
    np.divide(num, den, out=out, where=den > 0.0)
    return np.asarray(np.sqrt(np.maximum(out, 0.0)))
