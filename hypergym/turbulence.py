r"""Dryden turbulence (MIL-F-8785C / MIL-HDBK-1797): altitude rules, forming filters, generator.

The Dryden model treats turbulence as a stationary, homogeneous, frozen random field flown
through at the true airspeed ``V``. Its one-sided spatial spectra (spatial frequency
``Omega = omega / V`` in rad/m) are

.. math::

    \Phi_u(\Omega) = \sigma_u^2 \frac{2 L_u}{\pi} \frac{1}{1 + (L_u \Omega)^2}, \qquad
    \Phi_{v,w}(\Omega) = \sigma^2 \frac{L}{\pi}
        \frac{1 + 3 (L \Omega)^2}{(1 + (L \Omega)^2)^2},

and the time-domain forming filters (:func:`forming_filters`) are

.. math::

    H_u = \sigma_u \sqrt{\frac{2 L_u}{\pi V}} \frac{1}{1 + \frac{L_u}{V} s}, \quad
    H_{v,w} = \sigma \sqrt{\frac{L}{\pi V}}
        \frac{1 + \sqrt{3} \frac{L}{V} s}{(1 + \frac{L}{V} s)^2}, \quad
    H_p = \frac{\sigma_w \sqrt{0.8 / V} (\pi / 4b)^{1/6}}
        {L_w^{1/3} (1 + \frac{4b}{\pi V} s)},

.. math::

    H_q = \frac{-s / V}{1 + \frac{4b}{\pi V} s} H_w, \qquad
    H_r = \frac{s / V}{1 + \frac{3b}{\pi V} s} H_v.

Every formula is dimensionally homogeneous and is evaluated in SI units (m, m/s, rad/s, s); only
the empirical altitude rules (:func:`scale_lengths`, :func:`intensities`) are stated by the
standard in feet and knots, and are converted here, once.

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

References
----------
.. [1] MIL-F-8785C, *Military Specification: Flying Qualities of Piloted Airplanes*,
   5 November 1980, section 3.7 and figure 7.
.. [2] MIL-HDBK-1797, *Flying Qualities of Piloted Aircraft*, 19 December 1997, appendix A
   (atmospheric disturbance models).
.. [3] C. F. Van Loan, "Computing integrals involving the matrix exponential", IEEE Trans.
   Automatic Control 23(3), 395-404, 1978.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from types import MappingProxyType
from typing import Literal, get_args

import control
import numpy as np
from numpy.typing import NDArray
from scipy import linalg

from hypergym.units import FT

__all__ = [
    "CHANNELS",
    "EXCEEDANCE_PROBABILITY",
    "KNOT",
    "POE_ALTITUDES_FT",
    "POE_SIGMA_FPS",
    "SEVERITIES",
    "W20_KT",
    "DrydenGenerator",
    "DrydenTurbulence",
    "Severity",
    "discretise_group",
    "forming_filters",
    "forming_state_space",
    "high_altitude_intensity",
    "intensities",
    "scale_lengths",
    "van_loan",
]

FloatArray = NDArray[np.float64]
Severity = Literal["light", "moderate", "severe"]

SEVERITIES: tuple[Severity, ...] = get_args(Severity)
"""Turbulence severities, mildest first."""
CHANNELS = ("u", "v", "w", "p", "q", "r")
"""Output channels of :class:`DrydenGenerator`: u, v, w (m/s), p, q, r (rad/s)."""
KNOT = 1852.0 / 3600.0
"""One knot (m/s)."""
W20_KT = MappingProxyType({"light": 15.0, "moderate": 30.0, "severe": 45.0})
"""Wind speed at 20 ft for the low-altitude model (kt), MIL-F-8785C 3.7."""
EXCEEDANCE_PROBABILITY = MappingProxyType({"light": 1e-2, "moderate": 1e-3, "severe": 1e-5})
"""Probability of exceedance of the medium/high-altitude intensity of each severity (-)."""

POE_ALTITUDES_FT = (
    500.0, 1750.0, 3750.0, 7500.0, 15000.0, 25000.0,
    35000.0, 45000.0, 55000.0, 65000.0, 75000.0, 80000.0,
)  # fmt: skip
"""Altitudes of the intensity table :data:`POE_SIGMA_FPS` (ft)."""
POE_SIGMA_FPS = MappingProxyType(
    {
        "light": (6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0),
        "moderate": (8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0),
        "severe": (15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1),
    }
)
"""Medium/high-altitude rms intensity ``sigma_u = sigma_v = sigma_w`` (ft/s) at
:data:`POE_ALTITUDES_FT`, for probabilities of exceedance 1e-2 (light), 1e-3 (moderate) and
1e-5 (severe).

Source: MIL-F-8785C figure 7 ("Turbulence severity and exceedance probability", p. 49; the same
chart is reproduced in MIL-HDBK-1797 appendix A). The numbers are the digitisation of that chart
used, digit for digit, by the MathWorks Aerospace Blockset Dryden blocks and by JSBSim
(``FGWinds.cpp``, ``POE_Table``, "Figure 7 from p. 49 of MIL-F-8785C"); they were not checked
here against a scan of the printed chart. They are readings of plotted curves, so their
precision is that of a chart reading (a few tenths of ft/s at best), and the standard gives no
finer values. Below 2000 ft the table is not used (the low-altitude rules apply)."""

_LOW_FT = 1000.0  # the low-altitude rules hold up to here (ft)
_HIGH_FT = 2000.0  # the medium/high-altitude rules hold from here (ft)
_MIN_FT = 10.0  # the low-altitude rules are singular at h = 0: clamp (ft)
_LU_HIGH_FT = 1750.0  # L_u = 2 L_v = 2 L_w above 2000 ft (ft)

# State layout of the forming-filter realisation: four independent groups, one noise each.
#   0      u:   xi_u                     (noise 0)
#   1-3    v:   xi_v1, xi_v2, r_hat      (noise 1)
#   4-6    w:   xi_w1, xi_w2, q_hat      (noise 2)
#   7      p:   p_hat                    (noise 3)
N_STATES = 8
_GROUPS = (slice(0, 1), slice(1, 4), slice(4, 7), slice(7, 8))
_SQRT3 = float(np.sqrt(3.0))


# ----------------------------------------------------------------------------- validation
def _finite(name: str, value: float, unit: str) -> float:
    x = float(value)
    if not np.isfinite(x):
        raise ValueError(f"{name} must be finite, got {value!r} {unit}")
    return x


def _positive(name: str, value: float, unit: str) -> float:
    x = _finite(name, value, unit)
    if x <= 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r} {unit}")
    return x


def _altitude(h: float) -> float:
    x = _finite("altitude h", h, "m")
    if x < 0.0:
        raise ValueError(f"altitude h must be >= 0, got {h!r} m")
    return x


def _severity(severity: str) -> Severity:
    if severity not in SEVERITIES:
        raise ValueError(f"unknown turbulence severity {severity!r}; expected one of {SEVERITIES}")
    return severity


# ------------------------------------------------------------------------- altitude rules
def _low_lengths_ft(h_ft: float) -> tuple[float, float, float]:
    hf = max(h_ft, _MIN_FT)
    l_uv = hf / (0.177 + 0.000823 * hf) ** 1.2
    return l_uv, l_uv, hf


def _low_sigmas(h_ft: float, severity: Severity) -> tuple[float, float, float]:
    hf = max(h_ft, _MIN_FT)
    sigma_w = 0.1 * W20_KT[severity] * KNOT
    sigma_uv = sigma_w / (0.177 + 0.000823 * hf) ** 0.4
    return sigma_uv, sigma_uv, sigma_w


def _blend(
    h_ft: float, low: tuple[float, float, float], high: tuple[float, float, float]
) -> tuple[float, float, float]:
    t = (h_ft - _LOW_FT) / (_HIGH_FT - _LOW_FT)
    a, b, c = ((1.0 - t) * lo + t * hi for lo, hi in zip(low, high, strict=True))
    return a, b, c


def high_altitude_intensity(h: float, severity: Severity) -> float:
    """Return the medium/high-altitude rms intensity of MIL-F-8785C figure 7.

    Linear interpolation of :data:`POE_SIGMA_FPS` in altitude, held constant outside the
    tabulated range (500-80,000 ft), converted to m/s.

    Parameters
    ----------
    h : float
        Altitude above ground (m), ``>= 0``.
    severity : {"light", "moderate", "severe"}
        Probability of exceedance 1e-2, 1e-3 or 1e-5.

    Returns
    -------
    float
        ``sigma_u = sigma_v = sigma_w`` (m/s).
    """
    h_ft = _altitude(h) / FT
    row = POE_SIGMA_FPS[_severity(severity)]
    return float(np.interp(h_ft, POE_ALTITUDES_FT, row)) * FT


def scale_lengths(h: float) -> tuple[float, float, float]:
    """Return the Dryden scale lengths at an altitude (MIL-F-8785C 3.7).

    * ``h < 1000 ft``: ``L_w = h``, ``L_u = L_v = h / (0.177 + 0.000823 h)^1.2`` (h in ft),
      with ``h`` clamped below at 10 ft, where the rule is singular.
    * ``h >= 2000 ft``: ``L_u = 2 L_v = 2 L_w = 1750 ft``.
    * in between: linear interpolation in ``h`` between the values at 1000 and 2000 ft.

    Parameters
    ----------
    h : float
        Altitude above ground (m), ``>= 0``.

    Returns
    -------
    tuple of float
        ``(L_u, L_v, L_w)`` (m).

    Raises
    ------
    ValueError
        If ``h`` is negative or not finite.
    """
    h_ft = _altitude(h) / FT
    high = (_LU_HIGH_FT, _LU_HIGH_FT / 2.0, _LU_HIGH_FT / 2.0)
    if h_ft <= _LOW_FT:
        lengths = _low_lengths_ft(h_ft)
    elif h_ft >= _HIGH_FT:
        lengths = high
    else:
        lengths = _blend(h_ft, _low_lengths_ft(_LOW_FT), high)
    l_u, l_v, l_w = (x * FT for x in lengths)
    return l_u, l_v, l_w


def intensities(h: float, severity: Severity) -> tuple[float, float, float]:
    """Return the Dryden rms intensities at an altitude (MIL-F-8785C 3.7).

    * ``h < 1000 ft``: ``sigma_w = 0.1 W_20``, ``sigma_u = sigma_v = sigma_w /
      (0.177 + 0.000823 h)^0.4`` (h in ft, clamped below at 10 ft), with ``W_20`` =
      15/30/45 kt for light/moderate/severe (:data:`W20_KT`).
    * ``h >= 2000 ft``: ``sigma_u = sigma_v = sigma_w`` from the probability-of-exceedance
      chart (:func:`high_altitude_intensity`).
    * in between: linear interpolation in ``h`` between the values at 1000 and 2000 ft.

    Parameters
    ----------
    h : float
        Altitude above ground (m), ``>= 0``.
    severity : {"light", "moderate", "severe"}
        Turbulence severity.

    Returns
    -------
    tuple of float
        ``(sigma_u, sigma_v, sigma_w)`` (m/s).

    Raises
    ------
    ValueError
        If ``h`` is negative or not finite, or ``severity`` is unknown.
    """
    h_ft = _altitude(h) / FT
    sev = _severity(severity)
    if h_ft <= _LOW_FT:
        return _low_sigmas(h_ft, sev)
    s_high = high_altitude_intensity(max(h_ft, _HIGH_FT) * FT, sev)
    if h_ft >= _HIGH_FT:
        return s_high, s_high, s_high
    return _blend(h_ft, _low_sigmas(_LOW_FT, sev), (s_high, s_high, s_high))


# -------------------------------------------------------------------------- forming filters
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


# -------------------------------------------------------------------------- discretisation
def van_loan(A: FloatArray, B: FloatArray, dt: float) -> tuple[FloatArray, FloatArray]:
    r"""Return the exact discrete equivalent of ``x' = A x + B n`` with unit white noise.

    For ``E[n(t) n(t + tau)^T] = I delta(tau)`` the sampled state obeys
    ``x[k+1] = A_d x[k] + e[k]`` with independent ``e[k] ~ N(0, Q_d)``, where

    .. math::

        A_d = e^{A\,dt}, \qquad Q_d = \int_0^{dt} e^{A s} B B^T e^{A^T s}\, ds,

    both read off one matrix exponential (Van Loan 1978):
    ``expm([[-A, B B^T], [0, A^T]] dt) = [[., G], [0, A_d^T]]``, ``Q_d = A_d G``. For
    ``||A|| dt > 1`` the exponential is taken over ``dt / 2^k`` and the pair is doubled ``k``
    times (``Q_d(2h) = Q_d(h) + A_d(h) Q_d(h) A_d(h)^T``, ``A_d(2h) = A_d(h)^2``), which is exact
    and cannot overflow.

    Parameters
    ----------
    A : ndarray, shape (n, n)
        State matrix (1/s).
    B : ndarray, shape (n, m)
        Noise input matrix.
    dt : float
        Sampling interval (s), ``> 0``.

    Returns
    -------
    A_d : ndarray, shape (n, n)
        State transition matrix over ``dt``.
    Q_d : ndarray, shape (n, n)
        Covariance of the noise accumulated over ``dt`` (symmetrised).
    """
    dt = _positive("time step dt", dt, "s")
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    n = A.shape[0]
    # expm(-A dt) overflows for dt far beyond the fastest time constant: evaluate the exponential
    # over dt / 2^k with ||A|| dt / 2^k <= 1 and double k times, Q(2h) = Q(h) + A_d Q(h) A_d^T
    # (a sum of positive semi-definite terms, no cancellation).
    norm = float(np.linalg.norm(A, 1)) * dt
    k = max(0, int(np.ceil(np.log2(norm)))) if norm > 1.0 else 0
    h = dt / 2.0**k
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n] = -A
    M[:n, n:] = B @ B.T
    M[n:, n:] = A.T
    E = linalg.expm(M * h)
    A_d = E[n:, n:].T
    Q_d = A_d @ E[:n, n:]
    for _ in range(k):
        Q_d = Q_d + A_d @ Q_d @ A_d.T
        A_d = A_d @ A_d
    return A_d, 0.5 * (Q_d + Q_d.T)


def _factor(Q: FloatArray) -> FloatArray:
    """Return ``F`` with ``F F^T = Q`` (Cholesky; eigen-factor if only semi-definite)."""
    factor: FloatArray
    try:
        factor = np.linalg.cholesky(Q).astype(np.float64, copy=False)
    except np.linalg.LinAlgError:
        lam, U = np.linalg.eigh(0.5 * (Q + Q.T))
        factor = U * np.sqrt(np.clip(lam, 0.0, None))
    return factor


def discretise_group(A: FloatArray, B: FloatArray, dt: float, *, stationary: bool = True
                     ) -> tuple[FloatArray, FloatArray, FloatArray | None]:
    """Exact discretisation of one independent group of forming filters ``x' = A x + B n``.

    Parameters
    ----------
    A : ndarray, shape (n, n)
        State matrix of the group (1/s).
    B : ndarray, shape (n, m)
        Noise input (per unit-intensity white noise).
    dt : float
        Step (s).
    stationary : bool
        Also return the factor of the stationary covariance.

    Returns
    -------
    A_d : ndarray, shape (n, n)
        Transition over ``dt`` (:func:`van_loan`).
    F : ndarray, shape (n, n)
        Factor of the discrete noise covariance, ``F F^T = Q_d``.
    P_factor : ndarray, shape (n, n) or None
        Factor of the stationary covariance ``P`` (``A P + P A^T + B B^T = 0``).
    """
    A_d, Q_d = van_loan(A, B, dt)
    P_factor = None
    if stationary:
        P = linalg.solve_continuous_lyapunov(A, -B @ B.T)
        P_factor = _factor(0.5 * (P + P.T))
    return A_d, _factor(0.5 * (Q_d + Q_d.T)), P_factor


# ----------------------------------------------------------------------------- parameters
@dataclass(frozen=True)
class DrydenTurbulence:
    """Parameters of a Dryden turbulence field at one flight condition.

    Parameters
    ----------
    V : float
        True airspeed (m/s), ``> 0``.
    h : float
        Altitude above ground (m), ``>= 0``.
    b : float
        Wingspan (m), ``> 0``; sets the rotary filters.
    severity : {"light", "moderate", "severe"}
        Turbulence severity (see :func:`intensities`).
    dt : float
        Sampling interval of the generator (s), ``> 0``.

    Raises
    ------
    ValueError
        If a value is out of range (the message names it).
    """

    V: float
    h: float
    b: float
    severity: Severity = "moderate"
    dt: float = 0.01

    def __post_init__(self) -> None:
        object.__setattr__(self, "V", _positive("airspeed V", self.V, "m/s"))
        object.__setattr__(self, "h", _altitude(self.h))
        object.__setattr__(self, "b", _positive("wingspan b", self.b, "m"))
        object.__setattr__(self, "dt", _positive("time step dt", self.dt, "s"))
        _severity(self.severity)

    @property
    def scale_lengths(self) -> tuple[float, float, float]:
        """``(L_u, L_v, L_w)`` at ``h`` (m)."""
        return scale_lengths(self.h)

    @property
    def intensities(self) -> tuple[float, float, float]:
        """``(sigma_u, sigma_v, sigma_w)`` at ``h`` (m/s)."""
        return intensities(self.h, self.severity)

    @property
    def filters(self) -> dict[str, control.TransferFunction]:
        """Forming filters ``H_u ... H_r`` at this condition (:func:`forming_filters`)."""
        return forming_filters(self.V, self.b, self.intensities, self.scale_lengths)

    @property
    def state_space(self) -> control.StateSpace:
        """All six filters as one system (:func:`forming_state_space`)."""
        return forming_state_space(self.V, self.b, self.intensities, self.scale_lengths)

    def with_condition(self, V: float, h: float) -> DrydenTurbulence:
        """Return a copy at another airspeed ``V`` (m/s) and altitude ``h`` (m)."""
        return dataclasses.replace(self, V=V, h=h)


# ------------------------------------------------------------------------------ generator
class DrydenGenerator:
    """Batched, exact-in-distribution sampler of Dryden turbulence.

    Simulates ``n_envs`` independent realisations of the forming filters of ``params``,
    sampled every ``params.dt`` with the exact discrete equivalent of the continuous system
    (:func:`van_loan`, one Cholesky factor per independent noise group). The state is drawn
    from the stationary distribution at :meth:`reset`, so every sample, the first included,
    has the continuous model's variance and correlations for any ``dt``. All randomness comes
    from the given :class:`numpy.random.Generator`: one seed gives bit-identical output.

    Parameters
    ----------
    params : DrydenTurbulence
        Flight condition, severity and time step.
    n_envs : int
        Number of independent realisations, ``>= 1``.
    rng : numpy.random.Generator
        Source of all random draws.

    Notes
    -----
    :meth:`set_flight_condition` changes ``V`` and ``h`` and rebuilds the discretisation while
    keeping the state. The translational filter states are kept in time-scale invariant
    coordinates (their stationary covariance does not depend on ``V / L``), so ``u, v, w``
    change only through ``sigma`` and stay stationary across the change; the rotary states are
    kept as unit-intensity rates and relax to the new statistics within their lag
    ``3b / (pi V)`` or ``4b / (pi V)``. One flight condition is shared by all ``n_envs``.
    """

    def __init__(self, params: DrydenTurbulence, n_envs: int, rng: np.random.Generator) -> None:
        if not isinstance(params, DrydenTurbulence):
            raise TypeError(f"params must be a DrydenTurbulence, got {type(params).__name__}")
        if isinstance(n_envs, bool) or int(n_envs) != n_envs or n_envs < 1:
            raise ValueError(f"n_envs must be a positive integer, got {n_envs!r}")
        self._n_envs = int(n_envs)
        self._rng = self._check_rng(rng)
        self._build(params)
        self._x = np.zeros((self._n_envs, N_STATES))
        self.reset()

    @staticmethod
    def _check_rng(rng: np.random.Generator) -> np.random.Generator:
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        return rng

    def _build(self, params: DrydenTurbulence) -> None:
        A, B, C = _realization(params.V, params.b, params.intensities, params.scale_lengths)
        B = B * np.sqrt(np.pi)  # unit-intensity noise in, intensity-pi noise into the filters
        A_d = np.zeros_like(A)
        F = np.zeros_like(A)
        P_factor = np.zeros_like(A)
        for g in _GROUPS:
            A_d[g, g], F[g, g], P_factor[g, g] = discretise_group(A[g, g], B[g], params.dt)
        self._params = params
        self._Ad_T = A_d.T.copy()
        self._F_T = F.T.copy()
        self._P_T = P_factor.T.copy()
        self._C_T = C.T.copy()

    @property
    def params(self) -> DrydenTurbulence:
        """Current parameters (flight condition, severity, time step)."""
        return self._params

    @property
    def n_envs(self) -> int:
        """Number of independent realisations."""
        return self._n_envs

    @property
    def state(self) -> FloatArray:
        """Copy of the filter state, shape ``(n_envs, 8)`` (unit-intensity coordinates)."""
        return self._x.copy()

    @property
    def value(self) -> FloatArray:
        """Current turbulence ``[u, v, w, p, q, r]``, shape ``(n_envs, 6)`` (m/s, rad/s)."""
        return self._x @ self._C_T

    def reset(
        self, rng: np.random.Generator | None = None, mask: NDArray[np.bool_] | None = None
    ) -> FloatArray:
        """Draw the state from the stationary distribution.

        Parameters
        ----------
        rng : numpy.random.Generator, optional
            New source of random draws; the current one is kept if omitted.
        mask : ndarray of bool, shape (n_envs,), optional
            Realisations to redraw (all if omitted); the others are untouched.

        Returns
        -------
        ndarray, shape (n_envs, 6)
            Turbulence ``[u, v, w, p, q, r]`` after the reset (m/s, rad/s).
        """
        if rng is not None:
            self._rng = self._check_rng(rng)
        if mask is None:
            self._x = self._rng.standard_normal((self._n_envs, N_STATES)) @ self._P_T
        else:
            sel = np.asarray(mask, dtype=bool)
            if sel.shape != (self._n_envs,):
                raise ValueError(f"mask must have shape ({self._n_envs},), got {sel.shape}")
            z = self._rng.standard_normal((int(sel.sum()), N_STATES))
            self._x[sel] = z @ self._P_T
        return self.value

    def step(self) -> FloatArray:
        """Advance every realisation by ``params.dt``.

        Returns
        -------
        ndarray, shape (n_envs, 6)
            Turbulence ``[u, v, w, p, q, r]`` at the new time (m/s, rad/s).
        """
        z = self._rng.standard_normal((self._n_envs, N_STATES))
        self._x = self._x @ self._Ad_T + z @ self._F_T
        return self.value

    def simulate(self, n_steps: int) -> FloatArray:
        """Advance ``n_steps`` steps and return every output.

        Parameters
        ----------
        n_steps : int
            Number of steps, ``>= 0``.

        Returns
        -------
        ndarray, shape (n_steps, n_envs, 6)
            Outputs of successive :meth:`step` calls (m/s, rad/s).
        """
        if int(n_steps) != n_steps or n_steps < 0:
            raise ValueError(f"n_steps must be a non-negative integer, got {n_steps!r}")
        out = np.empty((int(n_steps), self._n_envs, 6))
        for k in range(int(n_steps)):
            out[k] = self.step()
        return out

    def set_flight_condition(self, V: float, h: float) -> None:
        """Move to airspeed ``V`` (m/s) and altitude ``h`` (m), keeping the filter state.

        Recomputes the scale lengths, intensities and the exact discretisation. Raises
        :class:`ValueError` for a non-positive ``V`` or a negative ``h``.
        """
        self._build(self._params.with_condition(V, h))
