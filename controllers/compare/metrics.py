r"""Per-episode metrics of the comparison and their aggregation.

Every metric is computed from the environment's own quantities: the reward (the quadratic
cost ``(x'Qx + u'Ru) dt``), the true state in ``info["state"]`` and the applied inputs
(``info["delta_e"]`` of the re-entry env, ``info["controls"]`` of the minor-circle envs). The
*error* of a scenario is its primary regulated angle: ``d_alpha`` for re-entry and the
longitudinal minor circle, ``d_beta`` for the lateral one.

Specification compliance (clean scenarios only) is a callable ``check(record) -> deviation``
per scenario: :func:`pitch_spec_check` for re-entry (below) and the modal check of
:func:`controllers.design.spec_deviation.spec_deviation` for the minor circles. For re-entry the
specification of
:data:`~controllers.compare.scenarios.DEFAULT_SPEC` asks the angle-of-attack envelope to follow
``exp(-int sigma dt)``. The achieved envelope is estimated from the state as

.. math:: E = \sqrt{a^2 + \left(\frac{\dot a + \sigma a}{\omega_d}\right)^2},
          \qquad \dot a = dq - Z a ,

which is exact for the specified damped oscillation ``exp(-sigma t) cos(omega_d t + phi)``.
Over the window where the specified envelope is above 1e-3 of its start, the deviation is
``max |ln((E/E_0) / spec)|``; an episode violates the specification when it exceeds
``ln 1.25`` (outside a +-25 % band).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from controllers.design.pitch import PitchSpec
from hypergym.memo import SeededMemo
from hypergym.models import PitchModel

__all__ = ["CRITERIA_KEYS", "EPISODE_KEYS", "HALF", "HQ_KEYS", "SPEC_BAND", "SPEC_KEYS",
           "EpisodeRecord", "PitchSpecMeter", "SpecCheck", "SpecOutcome", "aggregate",
           "episode_metrics", "episode_problem", "pitch_spec_check", "response_criteria"]

FloatArray = NDArray[np.float64]
SPEC_BAND = math.log(1.25)
"""Allowed ``|ln(achieved / specified)|`` of the envelope."""
_DEG = 180.0 / math.pi


@dataclass
class EpisodeRecord:
    """What one episode produced (SI units, rad).

    Attributes
    ----------
    t : ndarray
        Times of the states ``(n + 1,)`` (s).
    x : ndarray
        True states ``(n + 1, n_x)`` (SI).
    controls : ndarray
        Applied inputs ``(n,)`` or ``(n, m)`` (rad).
    action : ndarray
        Normalised commands ``(n,)`` or ``(n, m)``.
    cost : float
        Sum of the step costs (minus the return).
    terminated : bool
        Whether the episode hit a divergence limit.
    dt : float
        Control step (s).
    obs : ndarray or None
        The observations the controller acted on, ``(n, n_obs)`` (the handling-qualities band
        linearises the controller there, :mod:`controllers.compare.handling`).
    scales : ndarray or None
        The episode's scale factors (:attr:`hypergym.envs.ltv_vector.LTVVectorEnv.scales`).
    """

    t: FloatArray
    x: FloatArray
    controls: FloatArray
    action: FloatArray
    cost: float
    terminated: bool
    dt: float
    obs: FloatArray | None = None
    scales: FloatArray | None = None


class SpecOutcome(NamedTuple):
    """What a specification check finds in one episode.

    Attributes
    ----------
    deviation : float
        The largest ``|ln(achieved/specified envelope)|`` (-; NaN if undefined).
    leakage : float or None
        For a modal check, the first-order forcing of the most deviating pair by the other
        pair, relative to its specified amplitude
        (:attr:`controllers.design.spec_deviation.SpecDeviation.leakage`); None otherwise.
    interference : bool or None
        For a modal check outside the band, whether that forcing can cause every deviation
        outside it (:meth:`~controllers.design.spec_deviation.SpecDeviation.interference`):
        then the violation is not the design's own decay. None otherwise.
    """

    deviation: float
    leakage: float | None = None
    interference: bool | None = None


SpecCheck = Callable[[EpisodeRecord], SpecOutcome]
"""A scenario's specification check of an episode."""


class PitchSpecMeter:
    """The re-entry pitch specification's deviation of episodes, the grid's part kept.

    What depends only on an episode's times (the model's ``Z``, the specified ``sigma`` and
    ``omega_d``, the envelope and its window) is computed once per time grid and kept for the
    ``keep`` most recent grids: a Monte Carlo batch shares its grid. The deviation is that of a
    fresh computation, bit for bit (the same operations).

    Parameters
    ----------
    model : PitchModel
        The nominal's pitch model.
    spec : PitchSpec
        The specification.
    keep : int
        Grids kept.
    """

    def __init__(self, model: PitchModel, spec: PitchSpec, keep: int = 4) -> None:
        self.model = model
        self.spec = spec
        self._grids = SeededMemo(self._grid, maxsize=int(keep))

    def _grid(self, key: bytes) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray,
                                          NDArray[np.bool_]]:
        """The grid's part, for the times whose float64 bytes are ``key``."""
        t = np.frombuffer(key, dtype=np.float64)
        model, spec = self.model, self.spec
        sig = spec.sigma(model, t)
        wd = spec.omega_n(model, t) * math.sqrt(1 - spec.zeta**2)
        Z = -model.A(t)[:, 0, 0]
        spec_env = np.exp(-np.concatenate([[0.0], np.cumsum(0.5 * (sig[1:] + sig[:-1])
                                                            * np.diff(t))]))
        return sig, wd, Z, spec_env, spec_env >= 1e-3

    def deviation(self, rec: EpisodeRecord) -> float:
        """``max |ln((E / E_0) / spec)|`` over the window (module notes; NaN if undefined)."""
        t = np.ascontiguousarray(rec.t, dtype=np.float64)
        sig, wd, Z, spec_env, window = self._grids(t.tobytes())
        a, dq = rec.x[:, 0], rec.x[:, 1]
        E = np.sqrt(a**2 + ((dq - Z * a + sig * a) / wd) ** 2)
        if E[0] == 0 or not window.any():
            return float("nan")
        with np.errstate(divide="ignore"):
            dev = np.abs(np.log(E[window] / E[0] / spec_env[window]))
        return float(np.max(dev))

    def __call__(self, rec: EpisodeRecord) -> SpecOutcome:
        """The episode's :class:`SpecOutcome` (its deviation alone)."""
        return SpecOutcome(self.deviation(rec))


def pitch_spec_check(model: PitchModel, spec: PitchSpec) -> SpecCheck:
    """The re-entry pitch specification check (module notes) on ``model``: a meter."""
    return PitchSpecMeter(model, spec)


HALF = 0.5
"""Fraction of the initial upset that :func:`response_criteria` times the decay to."""


def response_criteria(rec: EpisodeRecord, to_obs: FloatArray, error_index: int = 0
                      ) -> dict[str, float | None]:
    r"""Designer-neutral response criteria of one episode, beside the envelope specification.

    Parameters
    ----------
    rec : EpisodeRecord
        The episode.
    to_obs : ndarray, shape (n_x,)
        Scale of each state to the env's observation units (deg, deg/s, m/s), so that the
        upset is measured in the units a pilot reads.
    error_index : int
        Column of ``rec.x`` holding the error angle (rad).

    Returns
    -------
    dict
        ``half_time_s``: time from the start after which the scaled state norm
        :math:`\|x\|` stays at or below half its initial value (None if it never does within
        the episode, or the episode starts at rest). ``overshoot``: the error angle's first
        excursion past zero, between its first and second zero crossings, over its first peak
        (0 if it does not cross zero; None if it starts at zero and never moves).
    """
    t = rec.t
    size = np.linalg.norm(rec.x * to_obs, axis=1)
    half: float | None = None
    if size[0] > 0:
        above = np.flatnonzero(size > HALF * size[0])
        last = int(above[-1]) if above.size else -1
        if last < size.size - 1:
            half = float(t[last + 1] - t[0])
    e = rec.x[:, error_index]
    over: float | None = None
    nonzero = np.flatnonzero(e != 0.0)
    if nonzero.size:
        sign = np.sign(e[nonzero[0]])
        cross = np.flatnonzero(np.sign(e) == -sign)
        if cross.size == 0:
            over = 0.0
        else:
            z1 = int(cross[0])
            back = np.flatnonzero(np.sign(e[z1:]) == sign)
            z2 = z1 + int(back[0]) if back.size else e.size
            peak = float(np.max(np.abs(e[:z1])))
            over = float(np.max(-sign * e[z1:z2]) / peak) if peak > 0 else None
    return {"half_time_s": half, "overshoot": over}


def episode_metrics(rec: EpisodeRecord, spec_check: SpecCheck | None = None,
                    error_index: int = 0, to_obs: FloatArray | None = None) -> dict[str, Any]:
    """Scalar metrics of one episode.

    Parameters
    ----------
    rec : EpisodeRecord
        The episode.
    spec_check : callable, optional
        The scenario's specification check (clean scenarios); None skips it.
    error_index : int
        Column of ``rec.x`` holding the error angle (rad).
    to_obs : ndarray, optional
        The env's state-to-observation scales; with them the :func:`response_criteria` are
        added.

    Returns
    -------
    dict
        ``cost``, ``ise_deg2s`` (integral of the squared error, deg^2 s), ``peak_error_deg``,
        ``effort_deg2s`` (integral of the squared deflections, deg^2 s), ``saturation_s``
        (time with an input at its limit), ``diverged``, ``spec_deviation`` and
        ``spec_violation``, ``spec_leakage`` and ``spec_interference`` (:class:`SpecOutcome`;
    the latter only for a violation); ``half_time_s`` and ``overshoot`` with ``to_obs``.
    """
    dt = rec.dt
    found = spec_check(rec) if spec_check is not None else None
    dev = None if found is None else found.deviation
    violation = None if dev is None else bool(not dev <= SPEC_BAND)
    e = rec.x[:, error_index] * _DEG
    u = np.reshape(rec.controls, (len(rec.controls), -1)) * _DEG
    a = np.reshape(rec.action, (len(rec.action), -1))
    return {
        "cost": float(rec.cost),
        "ise_deg2s": float(np.sum(e[1:] ** 2) * dt),
        "peak_error_deg": float(np.max(np.abs(e))),
        "effort_deg2s": float(np.sum(u**2) * dt),
        "saturation_s": float(np.sum(np.any(np.abs(a) >= 0.999, axis=1)) * dt),
        "diverged": bool(rec.terminated),
        "spec_deviation": dev,
        "spec_violation": violation,
        "spec_leakage": None if found is None else found.leakage,
        "spec_interference": found.interference if found is not None and violation else None,
    } | ({} if to_obs is None else response_criteria(rec, to_obs, error_index))


EPISODE_KEYS: tuple[str, ...] = ("cost", "ise_deg2s", "peak_error_deg", "effort_deg2s",
                                  "saturation_s", "diverged", "spec_deviation", "spec_violation")
"""The keys of :func:`episode_metrics`, which a cached episode must hold."""
HQ_KEYS: tuple[str, ...] = ("hq_share", "hq_damping_share")
"""The shares of an episode inside the frozen-time handling-qualities band and inside its
damping limits (:mod:`controllers.compare.handling`)."""
CRITERIA_KEYS: tuple[str, ...] = ("half_time_s", "overshoot", *HQ_KEYS)
"""The designer-neutral criteria (:func:`response_criteria` and :data:`HQ_KEYS`); a cached
episode without them predates them and is flown again (not corrupt)."""
SPEC_KEYS: tuple[str, ...] = ("spec_leakage", "spec_interference")
"""The specification check's leakage fields (:class:`SpecOutcome`); a cached episode without
them predates them and is flown again (not corrupt)."""


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def episode_problem(m: Any) -> str | None:
    """Why ``m`` is not the metrics of one episode (:func:`episode_metrics`), or None.

    Parameters
    ----------
    m : object
        What a cache file held.

    Returns
    -------
    str or None
        The first problem found: not an object, a missing key, a metric that is not a number,
        ``diverged`` not a boolean, a specification field of the wrong kind.
    """
    if not isinstance(m, dict):
        return f"a JSON {type(m).__name__}, not an object"
    missing = [k for k in EPISODE_KEYS if k not in m]
    if missing:
        return f"missing {missing}"
    for key in EPISODE_KEYS[:5]:
        if not _is_number(m[key]):
            return f"{key} = {m[key]!r} is not a number"
    if not isinstance(m["diverged"], bool):
        return f"diverged = {m['diverged']!r} is not true or false"
    if m["spec_deviation"] is not None and not _is_number(m["spec_deviation"]):
        return f"spec_deviation = {m['spec_deviation']!r} is neither a number nor null"
    if m["spec_violation"] is not None and not isinstance(m["spec_violation"], bool):
        return f"spec_violation = {m['spec_violation']!r} is neither true, false nor null"
    for key in CRITERIA_KEYS:
        if m.get(key) is not None and not _is_number(m[key]):
            return f"{key} = {m[key]!r} is neither a number nor null"
    if m.get("spec_leakage") is not None and not _is_number(m["spec_leakage"]):
        return f"spec_leakage = {m['spec_leakage']!r} is neither a number nor null"
    if m.get("spec_interference") is not None and not isinstance(m["spec_interference"], bool):
        return (f"spec_interference = {m['spec_interference']!r} is neither true, false nor "
                "null")
    return None


def _stats(values: Sequence[float]) -> dict[str, float]:
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], dtype=float)
    if v.size == 0:
        return {"mean": float("nan"), "p95": float("nan")}
    return {"mean": float(np.mean(v)), "p95": float(np.percentile(v, 95))}


def aggregate(per_seed: dict[int, dict[str, Any]], lqr: dict[int, dict[str, Any]] | None
              ) -> dict[str, Any]:
    """Mean and 95th percentile of each metric over seeds, and the cost ratio to LQR.

    Parameters
    ----------
    per_seed : dict
        Seed -> metrics of one controller.
    lqr : dict or None
        Seed -> metrics of the time-varying LQR on the same seeds (same initial states and
        disturbances).
    """
    seeds = sorted(per_seed)
    out: dict[str, Any] = {"episodes": len(seeds)}
    for key in ("cost", "ise_deg2s", "peak_error_deg", "effort_deg2s", "saturation_s",
                "spec_deviation"):
        out[key] = _stats([per_seed[s][key] for s in seeds])
    if lqr is not None:
        out["cost_ratio_to_lqr"] = _stats([per_seed[s]["cost"] / lqr[s]["cost"]
                                           for s in seeds if s in lqr])
    if all(k in per_seed[s] for s in seeds for k in CRITERIA_KEYS):
        out["half_time_s"] = _stats([per_seed[s]["half_time_s"] for s in seeds])
        out["not_halved"] = int(sum(per_seed[s]["half_time_s"] is None for s in seeds))
        out["overshoot"] = _stats([per_seed[s]["overshoot"] for s in seeds])
        for key in HQ_KEYS:  # the mean share, and the worst episode's
            shares = [per_seed[s][key] for s in seeds if per_seed[s][key] is not None]
            # a mean of equal shares can round below their minimum (0.35 -> 0.3499...)
            lo = float(np.min(shares)) if shares else 0.0
            out[key] = ({"mean": float(np.clip(np.mean(shares), lo, np.max(shares))),
                         "min": lo} if shares else None)
    out["divergences"] = int(sum(per_seed[s]["diverged"] for s in seeds))
    flags = [per_seed[s]["spec_violation"] for s in seeds]
    out["spec_violations"] = None if any(f is None for f in flags) else int(sum(flags))
    # of those, the violations the other pair's first-order forcing can cause on its own
    out["spec_interference"] = (None if out["spec_violations"] is None else
                                int(sum(per_seed[s].get("spec_interference") is True
                                        for s in seeds)))
    return out
