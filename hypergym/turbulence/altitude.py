"""The Dryden altitude rules of MIL-F-8785C 3.7: scale lengths and rms intensities.

Below 1000 ft the closed-form low-altitude rules hold, in the wind speed at 20 ft
(:data:`W20_KT`); from 2000 ft the scale lengths are constant and the intensities come from
the probability-of-exceedance chart (:data:`POE_SIGMA_FPS`); in between the values are
interpolated linearly in altitude. The standard states these empirical rules in feet and
knots; they are converted here, once: every function takes the altitude in m and returns
scale lengths in m and intensities in m/s.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Literal, get_args

import numpy as np

from hypergym.turbulence._validation import _finite
from hypergym.units import FT

__all__ = [
    "EXCEEDANCE_PROBABILITY",
    "KNOT",
    "POE_ALTITUDES_FT",
    "POE_SIGMA_FPS",
    "SEVERITIES",
    "W20_KT",
    "Severity",
    "high_altitude_intensity",
    "intensities",
    "scale_lengths",
]

Severity = Literal["light", "moderate", "severe"]

SEVERITIES: tuple[Severity, ...] = get_args(Severity)
"""Turbulence severities, mildest first."""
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


# ----------------------------------------------------------------------------- validation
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

