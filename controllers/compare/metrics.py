r"""Per-episode metrics of the comparison and their aggregation.

Every metric is computed from the environment's own quantities: the reward (the quadratic
cost ``(x'Qx + u'Ru) dt``), the true state in ``info["state"]`` and the applied deflection
``info["delta_e"]``.

Specification compliance (clean scenarios only). The specification of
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
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from controllers.design.pitch import PitchSpec
from hypergym.models import PitchModel

__all__ = ["SPEC_BAND", "EpisodeRecord", "aggregate", "episode_metrics"]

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
        True states ``(n + 1, 2)`` (rad, rad/s).
    delta_e : ndarray
        Applied deflections ``(n,)`` (rad).
    action : ndarray
        Normalised commands ``(n,)``.
    cost : float
        Sum of the step costs (minus the return).
    terminated : bool
        Whether the episode hit a divergence limit.
    dt : float
        Control step (s).
    """

    t: FloatArray
    x: FloatArray
    delta_e: FloatArray
    action: FloatArray
    cost: float
    terminated: bool
    dt: float


def _spec_deviation(rec: EpisodeRecord, model: PitchModel, spec: PitchSpec) -> float:
    t = rec.t
    sig = spec.sigma(model, t)
    wd = spec.omega_n(model, t) * math.sqrt(1 - spec.zeta**2)
    Z = -model.A(t)[:, 0, 0]
    a, dq = rec.x[:, 0], rec.x[:, 1]
    E = np.sqrt(a**2 + ((dq - Z * a + sig * a) / wd) ** 2)
    spec_env = np.exp(-np.concatenate([[0.0], np.cumsum(0.5 * (sig[1:] + sig[:-1])
                                                        * np.diff(t))]))
    window = spec_env >= 1e-3
    if E[0] == 0 or not window.any():
        return float("nan")
    with np.errstate(divide="ignore"):
        dev = np.abs(np.log(E[window] / E[0] / spec_env[window]))
    return float(np.max(dev))


def episode_metrics(rec: EpisodeRecord, model: PitchModel | None,
                    spec: PitchSpec | None) -> dict[str, Any]:
    """Scalar metrics of one episode.

    Parameters
    ----------
    rec : EpisodeRecord
        The episode.
    model, spec : PitchModel and PitchSpec, optional
        For the specification deviation (clean scenarios); None skips it.

    Returns
    -------
    dict
        ``cost``, ``ise_deg2s`` (integral of ``d_alpha^2``, deg^2 s), ``peak_alpha_deg``,
        ``effort_deg2s`` (integral of ``delta_e^2``, deg^2 s), ``saturation_s`` (time at the
        elevon limit), ``diverged``, ``spec_deviation`` and ``spec_violation``.
    """
    dt = rec.dt
    dev = _spec_deviation(rec, model, spec) if model is not None and spec is not None else None
    return {
        "cost": float(rec.cost),
        "ise_deg2s": float(np.sum((rec.x[1:, 0] * _DEG) ** 2) * dt),
        "peak_alpha_deg": float(np.max(np.abs(rec.x[:, 0])) * _DEG),
        "effort_deg2s": float(np.sum((rec.delta_e * _DEG) ** 2) * dt),
        "saturation_s": float(np.sum(np.abs(rec.action) >= 0.999) * dt),
        "diverged": bool(rec.terminated),
        "spec_deviation": dev,
        "spec_violation": None if dev is None else bool(not dev <= SPEC_BAND),
    }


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
    for key in ("cost", "ise_deg2s", "peak_alpha_deg", "effort_deg2s", "saturation_s",
                "spec_deviation"):
        out[key] = _stats([per_seed[s][key] for s in seeds])
    if lqr is not None:
        out["cost_ratio_to_lqr"] = _stats([per_seed[s]["cost"] / lqr[s]["cost"]
                                           for s in seeds if s in lqr])
    out["divergences"] = int(sum(per_seed[s]["diverged"] for s in seeds))
    flags = [per_seed[s]["spec_violation"] for s in seeds]
    out["spec_violations"] = None if any(f is None for f in flags) else int(sum(flags))
    return out
