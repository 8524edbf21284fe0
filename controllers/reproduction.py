"""Reproduction of the shuttle-entry paper's GMS results (P figures 1-6) on any entry profile.

:func:`shuttle_gms_study` solves the unified angle-of-attack equation of
:func:`hypergym.models.reentry_pitch` along a profile four ways, for the paper's sine-like and
cosine-like initial conditions and for the forced response:

* numerically (scipy ``solve_ivp``, DOP853, ``rtol = 1e-12``, on cubic splines of the sampled
  coefficients: the reference);
* GMS-total and GMS-fast (:func:`controllers.gms.solve_second_order`, on the samples);
* frozen coefficients (at the start of the profile).

It reports ``max |approximation - numerical| / max |numerical|`` for each, the error bound's
ratio to the actual error, and the fraction of the profile where the bound is valid.
:func:`controllers.reproduction_figures.plot_shuttle_study` draws the six figures.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from controllers.gms import (
    GMSSolution,
    cosine_like,
    liouville_invariant,
    sine_like,
    slowness,
    solve_second_order,
)
from hypergym.models import PitchModel

__all__ = [
    "CaseResult",
    "ShuttleStudy",
    "shuttle_gms_study",
    "slow_start",
]

FloatArray = NDArray[np.float64]


def _numerical(model: PitchModel, y0: float, dy0: float, forcing: FloatArray | None,
               rtol: float = 1e-12) -> FloatArray:
    w1 = CubicSpline(model.xi, model.omega1)
    w0 = CubicSpline(model.xi, model.omega0)
    f = CubicSpline(model.xi, forcing) if forcing is not None else None

    def rhs(x: float, y: FloatArray) -> list[float]:
        rhs_f = float(f(x)) if f is not None else 0.0
        return [y[1], rhs_f - float(w1(x)) * y[1] - float(w0(x)) * y[0]]

    # absolute tolerances from the expected amplitude: the initial one, or the quasi-static
    # forced response f / omega0
    k = np.sqrt(np.abs(model.omega0))
    amp = max(abs(y0), abs(dy0) / k[0],
              float(np.max(np.abs(forcing) / np.abs(model.omega0))) if forcing is not None
              else 0.0)
    atol = [1e-3 * rtol * amp, 1e-3 * rtol * amp * float(np.max(k))]
    sol = solve_ivp(rhs, (model.xi[0], model.xi[-1]), [y0, dy0], method="DOP853", rtol=rtol,
                    atol=atol, t_eval=model.xi)
    if sol.status != 0:
        raise RuntimeError(f"reference integration failed: {sol.message}")
    return np.asarray(sol.y[0])


@dataclass(frozen=True)
class CaseResult:
    """One initial-condition case: the solutions and their relative errors.

    Attributes
    ----------
    name : str
        ``"sine-like"``, ``"cosine-like"`` or ``"forced"``.
    numerical : ndarray
        Reference solution on ``xi``.
    gms : GMSSolution
        The GMS solution (total, fast, frozen, bound, validity).
    errors : dict
        ``max |approx - numerical| / max |numerical|`` for ``"total"``, ``"fast"``,
        ``"frozen"``.
    bound_ratio : tuple of float
        (min, max) of ``error_bound / |total - numerical|`` where valid and where the error
        is at its running maximum (homogeneous cases).
    valid_fraction : float
        Fraction of the profile's ``xi`` range where the bound is valid.
    """

    name: str
    numerical: FloatArray
    gms: GMSSolution
    errors: dict[str, float]
    bound_ratio: tuple[float, float]
    valid_fraction: float


def _relative(a: FloatArray, ref: FloatArray) -> float:
    ok = np.isfinite(a)
    return float(np.max(np.abs(a[ok] - ref[ok])) / np.max(np.abs(ref)))


def _bound_ratio(sol: GMSSolution, ref: FloatArray) -> tuple[float, float]:
    """(min, max) of bound / error at the local maxima of the error.

    Only where the solution's envelope is above 1e-6 of its start: below it the reference's
    absolute tolerance (1e-15 of the amplitude) is no longer small against the GMS error.
    """
    from scipy.signal import find_peaks

    err = np.abs(sol.total - ref)
    env = np.maximum.accumulate(np.abs(ref)[::-1])[::-1]
    ok = sol.valid & np.isfinite(sol.error_bound) & (env > 1e-6 * env[0])
    peaks, _ = find_peaks(np.where(ok, err, 0.0))
    peaks = peaks[ok[peaks] & (err[peaks] > 0)]
    if peaks.size == 0:
        return (float("nan"), float("nan"))
    ratio = sol.error_bound[peaks] / err[peaks]
    return (float(ratio.min()), float(ratio.max()))


def _case(model: PitchModel, name: str, y0: float, dy0: float,
          forcing: FloatArray | None) -> CaseResult:
    ref = _numerical(model, y0, dy0, forcing)
    sol = solve_second_order(model.xi, model.omega1, model.omega0, y0, dy0, forcing=forcing)
    errors = {k: _relative(getattr(sol, k), ref) for k in ("total", "fast", "frozen")}
    span = model.xi[-1] - model.xi[0]
    valid_span = float(np.sum(np.diff(model.xi)[sol.valid[:-1] & sol.valid[1:]]))
    return CaseResult(name, ref, sol, errors,
                      _bound_ratio(sol, ref) if forcing is None else (np.nan, np.nan),
                      valid_span / span)


@dataclass(frozen=True)
class ShuttleStudy:
    """The paper's comparisons along one profile.

    Attributes
    ----------
    model : PitchModel
        The pitch model the study solved.
    cases : dict of CaseResult
        ``"sine-like"``, ``"cosine-like"``, ``"forced"``.
    cycles : float
        Number of oscillation cycles over the profile.
    meta : dict
        Profile name and summary.
    """

    model: PitchModel
    cases: dict[str, CaseResult]
    cycles: float
    meta: dict[str, Any] = field(default_factory=dict)

    def table(self) -> list[dict[str, Any]]:
        """Rows of headline numbers, one per case."""
        rows = []
        for c in self.cases.values():
            rows.append({"profile": self.meta.get("profile", ""), "case": c.name,
                         "gms_total": c.errors["total"], "gms_fast": c.errors["fast"],
                         "frozen": c.errors["frozen"], "bound_over_error_min": c.bound_ratio[0],
                         "bound_over_error_max": c.bound_ratio[1],
                         "bound_valid_fraction": c.valid_fraction,
                         "profile_fraction_claimed": c.valid_fraction
                         * self.meta.get("analysed_fraction", 1.0)})
        return rows


def _from_index(model: PitchModel, i0: int) -> PitchModel:
    arrays = {name: getattr(model, name)[i0:] for name in
              ("xi", "t", "omega1", "omega0", "f", "b", "delta", "Z", "M_alpha", "M_q",
               "M_delta")}
    return dataclasses.replace(model, profile=model.profile.resample(model.t[i0:]), **arrays)


def slow_start(model: PitchModel, rho_max: float = 0.05) -> int:
    """Index from which the slowness ``|Omega'|/|Omega|^1.5`` stays below ``rho_max``.

    High in the atmosphere the density changes faster than the pitch oscillation turns
    (on the Shuttle entry the slowness is about 3 at 400,000 ft and falls below 0.05 near
    72 km): no slowly-varying analysis is claimed there, and the paper's comparisons start
    below it.
    """
    P = liouville_invariant(model.xi, model.omega1, model.omega0)
    r = slowness(P, np.gradient(P, model.xi))
    bad = np.nonzero(~(r < rho_max))[0]
    if bad.size == 0:
        return 0
    if bad[-1] >= model.xi.size - 10:
        raise ValueError(f"the slowness never stays below {rho_max} on this profile")
    return int(bad[-1] + 1)


def shuttle_gms_study(model: PitchModel, start: int | None = None) -> ShuttleStudy:
    """Run the paper's comparisons (sine-like, cosine-like and forced) along ``model``.

    Parameters
    ----------
    model : PitchModel
        The angle-of-attack model along a profile.
    start : int, optional
        Sample index where the initial conditions are set; default :func:`slow_start`.

    Returns
    -------
    ShuttleStudy
    """
    i0 = slow_start(model) if start is None else int(start)
    full = model
    model = _from_index(model, i0) if i0 else model
    x, w1, w0 = model.xi, model.omega1, model.omega0
    cases = {
        "sine-like": _case(model, "sine-like", *sine_like(x, w1, w0), None),
        "cosine-like": _case(model, "cosine-like", *cosine_like(x, w1, w0), None),
        "forced": _case(model, "forced", 0.0, 0.0, model.f),
    }
    q = w0 - w1**2 / 4
    cycles = float(np.trapezoid(np.sqrt(np.clip(q, 0, None)), x) / (2 * np.pi))
    p = full.profile
    return ShuttleStudy(model, cases, cycles, {
        "profile": p.name, "start_index": i0, "start_xi": float(full.xi[i0]),
        "start_time_s": float(full.t[i0]), "start_altitude_m": float(p.altitude[i0]),
        "analysed_fraction": float((full.xi[-1] - full.xi[i0]) / (full.xi[-1] - full.xi[0]))})
