r"""The Dryden forming filters of MIL-F-8785C and their one state-space realisation.

The Dryden spectra of :mod:`hypergym.turbulence` are those of white noise through the
time-domain forming filters (:func:`forming_filters`; airspeed ``V`` in m/s, wingspan ``b`` and
scale lengths ``L`` in m, intensities ``sigma`` in m/s)

.. math::

    H_u = \sigma_u \sqrt{\frac{2 L_u}{\pi V}} \frac{1}{1 + \frac{L_u}{V} s}, \quad
    H_{v,w} = \sigma \sqrt{\frac{L}{\pi V}}
        \frac{1 + \sqrt{3} \frac{L}{V} s}{(1 + \frac{L}{V} s)^2}, \quad
    H_p = \frac{\sigma_w \sqrt{0.8 / V} (\pi / 4b)^{1/6}}
        {L_w^{1/3} (1 + \frac{4b}{\pi V} s)},

.. math::

    H_q = \frac{-s / V}{1 + \frac{4b}{\pi V} s} H_w, \qquad
    H_r = \frac{s / V}{1 + \frac{3b}{\pi V} s} H_v.

Noise convention. ``|H(j omega)|^2`` is the one-sided power spectral density of the output per
rad/s, so ``integral_0^inf |H|^2 d omega = sigma^2``. Equivalently each filter is driven by
continuous white noise of two-sided intensity ``pi`` (``E[n(t) n(t + tau)] = pi delta(tau)``);
this is where the standard's ``sqrt(pi / dt)`` scaling of a discrete white sequence comes from.
That zero-order-hold convention is not exact: for a first-order filter with time constant ``T``
it gives the stationary variance ``sigma^2 (2T / dt) tanh(dt / 2T)``, about
``1 - (dt / T)^2 / 12`` of the right one, and only ``0.4 sigma^2`` at ``dt = 5 T``.
:class:`DrydenGenerator` instead samples the exact discrete-time equivalent of the continuous
system (:func:`van_loan`), whose stationary covariance equals the continuous one for any ``dt``.

The rotary channels follow the transfer functions: ``q`` is the filtered rate of change of
``w`` and ``r`` of ``v`` (their filters are appended to the ``w`` and ``v`` filter states and
share their noise), while ``p`` has a noise channel of its own, so it is uncorrelated with
``u``, ``v``, ``w``, ``q`` and ``r``. Driving ``p``, ``q`` and ``r`` from one shared channel
would correlate them where the model has them independent.
"""

from __future__ import annotations

import control
import numpy as np
from numpy.typing import NDArray

from hypergym.turbulence._validation import _finite, _positive

__all__ = ["forming_filters", "forming_state_space"]

FloatArray = NDArray[np.float64]

# State layout of the forming-filter realisation: four independent groups, one noise each.
#   0      u:   xi_u                     (noise 0)
#   1-3    v:   xi_v1, xi_v2, r_hat      (noise 1)
#   4-6    w:   xi_w1, xi_w2, q_hat      (noise 2)
#   7      p:   p_hat                    (noise 3)
N_STATES = 8
_GROUPS = (slice(0, 1), slice(1, 4), slice(4, 7), slice(7, 8))
_SQRT3 = float(np.sqrt(3.0))


def _check_filter_args(
    V: float, b: float, sigma: tuple[float, float, float], L: tuple[float, float, float]
) -> tuple[float, float, tuple[float, ...], tuple[float, ...]]:
    V = _positive("airspeed V", V, "m/s")
    b = _positive("wingspan b", b, "m")
    lengths = tuple(_positive(f"scale length L_{c}", x, "m") for c, x in zip("uvw", L, strict=True))
    sigmas = tuple(
        _finite(f"intensity sigma_{c}", x, "m/s") for c, x in zip("uvw", sigma, strict=True)
    )
    for c, s in zip("uvw", sigmas, strict=True):
        if s < 0.0:
            raise ValueError(f"intensity sigma_{c} must be >= 0, got {s!r} m/s")
    return V, b, sigmas, lengths


def forming_filters(
    V: float, b: float, sigma: tuple[float, float, float], L: tuple[float, float, float]
) -> dict[str, control.TransferFunction]:
    """Return the continuous Dryden forming filters of MIL-F-8785C.

    Parameters
    ----------
    V : float
        True airspeed (m/s), ``> 0``.
    b : float
        Wingspan (m), ``> 0``.
    sigma : tuple of float
        ``(sigma_u, sigma_v, sigma_w)`` rms intensities (m/s), ``>= 0``.
    L : tuple of float
        ``(L_u, L_v, L_w)`` scale lengths (m), ``> 0``.

    Returns
    -------
    dict of str to control.TransferFunction
        ``H_u, H_v, H_w`` (m/s per unit noise) and ``H_p, H_q, H_r`` (rad/s per unit noise),
        keyed ``"u" ... "r"``, normalised so that ``|H(j omega)|^2`` is the one-sided PSD per
        rad/s (see the module docstring).
    """
    V, b, (s_u, s_v, s_w), (l_u, l_v, l_w) = _check_filter_args(V, b, sigma, L)

    def transverse(s: float, length: float) -> tuple[FloatArray, FloatArray]:
        t = length / V
        k = s * np.sqrt(length / (np.pi * V))
        return np.array([k * _SQRT3 * t, k]), np.array([t * t, 2.0 * t, 1.0])

    num_v, den_v = transverse(s_v, l_v)
    num_w, den_w = transverse(s_w, l_w)
    t_pq = 4.0 * b / (np.pi * V)
    t_r = 3.0 * b / (np.pi * V)
    k_p = s_w * np.sqrt(0.8 / V) * (np.pi / (4.0 * b)) ** (1.0 / 6.0) / l_w ** (1.0 / 3.0)
    deriv = np.array([1.0 / V, 0.0])
    return {
        "u": control.tf([s_u * np.sqrt(2.0 * l_u / (np.pi * V))], [l_u / V, 1.0]),
        "v": control.tf(num_v, den_v),
        "w": control.tf(num_w, den_w),
        "p": control.tf([k_p], [t_pq, 1.0]),
        "q": control.tf(-np.polymul(deriv, num_w), np.polymul(den_w, [t_pq, 1.0])),
        "r": control.tf(np.polymul(deriv, num_v), np.polymul(den_v, [t_r, 1.0])),
    }


def _realization(
    V: float, b: float, sigma: tuple[float, ...], L: tuple[float, ...]
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Return ``(A, B, C)`` of the forming filters for noise of two-sided intensity pi.

    The translational states are time-scale invariant: ``xi`` of a filter with pole ``-a``
    obeys ``xi' = -a xi + sqrt(a) n`` (cascaded for v, w), so their stationary covariance does
    not depend on ``V / L`` and the outputs ``u = sqrt(2/pi) xi_u`` and
    ``w = (sqrt(3) xi_1 + (1 - sqrt(3)) xi_2) / sqrt(pi)`` (per unit sigma) neither. The rotary
    states are the unit-sigma outputs themselves.
    """
    l_u, l_v, l_w = L
    s_u, s_v, s_w = sigma
    A = np.zeros((N_STATES, N_STATES))
    B = np.zeros((N_STATES, 4))
    C = np.zeros((6, N_STATES))
    a_u = V / l_u
    A[0, 0], B[0, 0], C[0, 0] = -a_u, np.sqrt(a_u), s_u * np.sqrt(2.0 / np.pi)
    c_p = np.pi * V / (4.0 * b)
    # (group offset, pole a, noise, output row, rotary row, rotary pole, rotary sign, sigma)
    for i0, a, col, row, rot_row, c_rot, sign, s in (
        (1, V / l_v, 1, 1, 5, np.pi * V / (3.0 * b), 1.0, s_v),
        (4, V / l_w, 2, 2, 4, c_p, -1.0, s_w),
    ):
        i1, ir = i0 + 1, i0 + 2
        A[i0, i0], B[i0, col] = -a, np.sqrt(a)
        A[i1, i1], A[i1, i0] = -a, a
        C[row, i0], C[row, i1] = s * _SQRT3 / np.sqrt(np.pi), s * (1.0 - _SQRT3) / np.sqrt(np.pi)
        # d/dt of the unit-sigma output, then the first-order rotary lag with gain sign/V:
        # y' = (a/sqrt(pi)) ((1 - 2 sqrt3) xi_1 - (1 - sqrt3) xi_2) + sqrt(3 a / pi) n
        g = sign * c_rot / V
        A[ir, ir] = -c_rot
        A[ir, i0] = g * a * (1.0 - 2.0 * _SQRT3) / np.sqrt(np.pi)
        A[ir, i1] = -g * a * (1.0 - _SQRT3) / np.sqrt(np.pi)
        B[ir, col] = g * np.sqrt(3.0 * a / np.pi)
        C[rot_row, ir] = s
    k_p = np.sqrt(0.8 / V) * (np.pi / (4.0 * b)) ** (1.0 / 6.0) / l_w ** (1.0 / 3.0)
    A[7, 7], B[7, 3], C[3, 7] = -c_p, c_p * k_p, s_w
    return A, B, C


def forming_state_space(
    V: float, b: float, sigma: tuple[float, float, float], L: tuple[float, float, float]
) -> control.StateSpace:
    """Return one state-space realisation of all six forming filters.

    Parameters
    ----------
    V, b, sigma, L
        As in :func:`forming_filters` (m/s, m, m/s, m).

    Returns
    -------
    control.StateSpace
        Continuous system with 8 states, 4 inputs (independent noises driving u; v and r;
        w and q; p) and 6 outputs ``[u, v, w, p, q, r]`` (m/s, rad/s). Its transfer from
        input 0 to u is ``H_u``, from 1 to v and r ``H_v`` and ``H_r``, from 2 to w and q
        ``H_w`` and ``H_q``, from 3 to p ``H_p``; every other entry is zero.
    """
    V, b, sigmas, lengths = _check_filter_args(V, b, sigma, L)
    A, B, C = _realization(V, b, sigmas, lengths)
    return control.ss(A, B, C, np.zeros((6, 4)))
