"""Domain randomisation: scale factors on density, aerodynamic derivatives and inertia.

A draw is a vector of six positive scale factors, in the order of :data:`SCALE_NAMES`, that
multiply the nominal values the LTV pitch model is built from:

========================  =============================================================
key                       multiplies
========================  =============================================================
``density_scale``         air density along the profile (every aerodynamic term)
``C_L_alpha_scale``       lift-curve slope ``C_L_alpha`` (the lift at trim is kept)
``C_m_alpha_scale``       static stability ``C_m_alpha``
``C_m_q_scale``           pitch damping ``C_m_q``
``C_m_delta_e_scale``     elevon effectiveness ``C_m_delta_e``
``Iyy_scale``             pitch inertia ``I_y`` (``I_x``, ``I_z`` kept)
========================  =============================================================

Ranges (:func:`default_ranges`). The three pitching-moment derivatives take the range of the
vehicle's :class:`~hypergym.vehicles.UncertainParameter` divided by its value (for the Shuttle
``C_m_alpha`` [0.577, 1.346], ``C_m_q`` [0.2, 7.0], ``C_m_delta_e`` [0.72, 1.28]). ``I_y``
follows the Shuttle's documented inertia range 5e6-8.5e6 slug ft^2 about 8.2e6, [0.610, 1.037];
``density`` is [0.8, 1.2] (day-to-day variability of the upper atmosphere about the standard)
and ``C_L_alpha`` [0.9, 1.1] (an assumed 10 % uncertainty of the lift fit; the sources give no
range). A value outside its range raises :class:`ValueError` naming it, in ``reset(options=...)``
and in the ``randomize`` make-kwarg alike.

Draws are log-uniform over the range (uniform in ``ln k``, so that halving and doubling are
equally likely; ``C_m_q`` spans a factor 35) and come from the generator handed in, the
environment's ``np_random``, in the order of :data:`SCALE_NAMES`; a factor that is not
randomised is 1 and consumes no draw.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hypergym.envs.validate import real
from hypergym.models.pitch_plant import PITCH_SCALE_KEYS
from hypergym.vehicles import Vehicle

__all__ = [
    "C_L_ALPHA_RANGE",
    "DENSITY_RANGE",
    "IYY_RANGE",
    "MC_SCALE_RANGES",
    "NOMINAL_SCALES",
    "SCALE_KEYS",
    "SCALE_NAMES",
    "check_scale",
    "default_ranges",
    "draw_scales",
    "parse_randomize",
]

FloatArray = NDArray[np.float64]

SCALE_KEYS = PITCH_SCALE_KEYS
"""Keys of the re-entry scale factors in ``reset(options=...)`` and in the ``randomize`` dict
(the pitch plant's, :data:`~hypergym.models.pitch_plant.PITCH_SCALE_KEYS`)."""
SCALE_NAMES = tuple(key.removesuffix("_scale") for key in SCALE_KEYS)
"""The randomised quantities, in the order of a scale vector."""
NOMINAL_SCALES = (1.0,) * len(SCALE_NAMES)
"""All factors at their nominal value."""

DENSITY_RANGE = (0.8, 1.2)
"""Range of the density scale factor (-)."""
C_L_ALPHA_RANGE = (0.9, 1.1)
"""Range of the lift-curve-slope scale factor (-), an assumed +-10 %."""
IYY_RANGE = (5.0e6 / 8.2e6, 8.5e6 / 8.2e6)
"""Range of the pitch-inertia scale factor (-): the Shuttle's 5e6-8.5e6 slug ft^2 about 8.2e6."""


MC_SCALE_RANGES: dict[str, tuple[float, float]] = {
    "density_scale": (0.8, 1.2), "force_scale": (0.9, 1.1), "moment_scale": (0.8, 1.2),
    "inertia_scale": (0.9, 1.1), "control_scale": (0.8, 1.2)}
"""Documented ranges of the minor-circle scale factors
(:data:`~hypergym.models.minor_circle_plant.MC_SCALE_KEYS`): density as for the re-entry env
(day-to-day variability about the standard); the aerodynamic force and moment coefficients
+-10 % and +-20 % (assumed: the panel method's Newtonian coefficients carry no stated
uncertainty, and moments, differences of forces, are the less certain); the inertia +-10 % (the
uniform-pyramid estimate); control effectiveness +-20 % (assumed, as for the Shuttle's
``C_m_delta_e``)."""


def _derivative_range(vehicle: Vehicle, name: str) -> tuple[float, float]:
    par = getattr(vehicle, name)
    if par.value == 0.0:
        return 1.0, 1.0
    lo, hi = sorted((par.low / par.value, par.high / par.value))
    return float(lo), float(hi)


def default_ranges(vehicle: Vehicle) -> dict[str, tuple[float, float]]:
    """Documented range of every scale factor for ``vehicle`` (keys :data:`SCALE_KEYS`)."""
    return {
        "density_scale": DENSITY_RANGE,
        "C_L_alpha_scale": C_L_ALPHA_RANGE,
        "C_m_alpha_scale": _derivative_range(vehicle, "C_m_alpha"),
        "C_m_q_scale": _derivative_range(vehicle, "C_m_q"),
        "C_m_delta_e_scale": _derivative_range(vehicle, "C_m_delta_e"),
        "Iyy_scale": IYY_RANGE,
    }


def check_scale(key: str, value: Any, ranges: Mapping[str, tuple[float, float]]) -> float:
    """Validate one scale factor against its documented range and return it as a float.

    Raises
    ------
    ValueError
        For an unknown key, a non-finite value or a value outside the range (named).
    """
    if key not in ranges:
        raise ValueError(f"unknown scale factor {key!r}; known: {list(ranges)}")
    x = real(key, value)  # a real number: not a bool, a string or NaN
    lo, hi = ranges[key]
    tol = 1e-12 * max(1.0, abs(hi))
    if not np.isfinite(x) or x < lo - tol or x > hi + tol:
        raise ValueError(f"{key}={value!r} is outside its documented range [{lo:.6g}, {hi:.6g}]")
    return x


def parse_randomize(
    randomize: bool | Mapping[str, Any], ranges: Mapping[str, tuple[float, float]]
) -> dict[str, tuple[float, float]]:
    """Turn the ``randomize`` make-kwarg into ``{key: (low, high)}`` of the factors to draw.

    Parameters
    ----------
    randomize : bool or mapping
        ``False`` (nothing), ``True`` (every factor over its documented range) or a mapping
        from keys of :data:`SCALE_KEYS` to ``(low, high)`` sub-ranges of the documented ones.
    ranges : mapping
        The documented ranges (:func:`default_ranges`).

    Raises
    ------
    ValueError
        For an unknown key, a malformed range or one outside the documented range.
    """
    if randomize is False or randomize is None:
        return {}
    if randomize is True:
        return {k: r for k, r in ranges.items() if r[0] < r[1]}
    if not isinstance(randomize, Mapping):
        raise ValueError(f"randomize must be a bool or a dict of ranges, got {randomize!r}")
    out: dict[str, tuple[float, float]] = {}
    for key, rng in randomize.items():
        try:
            lo_v, hi_v = rng
        except (TypeError, ValueError):
            raise ValueError(
                f"randomize[{key!r}] must be a (low, high) pair, got {rng!r}") from None
        lo = check_scale(key, lo_v, ranges)
        hi = check_scale(key, hi_v, ranges)
        if lo > hi:
            raise ValueError(f"randomize[{key!r}] has low {lo} > high {hi}")
        out[key] = (lo, hi)
    return out


def draw_scales(
    draws: Mapping[str, tuple[float, float]], rng: np.random.Generator,
    fixed: Mapping[str, float] | None = None, keys: Sequence[str] = SCALE_KEYS,
) -> tuple[float, ...]:
    """Draw one scale vector (order ``keys``, by default :data:`SCALE_KEYS`).

    Parameters
    ----------
    draws : mapping
        ``{key: (low, high)}`` of the factors to draw (:func:`parse_randomize`).
    rng : numpy.random.Generator
        Source of the draws (the environment's ``np_random``).
    fixed : mapping, optional
        Validated factors set explicitly (``reset(options=...)``); they take precedence and
        consume no draw.
    keys : sequence of str
        The scale factors of the vector, in order (another environment's own set).
    """
    fixed = fixed or {}
    out = []
    for key in keys:
        if key in fixed:
            out.append(float(fixed[key]))
        elif key in draws:
            lo, hi = draws[key]
            out.append(float(np.exp(rng.uniform(np.log(lo), np.log(hi)))))
        else:
            out.append(1.0)
    return tuple(out)
