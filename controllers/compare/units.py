"""The comparison's unit of work: one controller on one scenario over a batch of seeds.

A :class:`WorkUnit` holds everything a worker process needs (the scenario, the controller's
name, its seeds, the policy folder, and what the driver's cache already holds for those
seeds), and :func:`fly_unit` is the whole job: it builds the scenario's environment, designs
or loads the controller, flies the seeds the cache lacks and returns their metrics. It reads
and writes no file but the policy files, so a unit runs the same in this process, in a pool of
local processes, or on a remote Dask worker (:mod:`controllers.engine`); the driver
(:func:`~controllers.compare.runner.run_comparison`) owns the cache.

A unit flies through the scenario's native vector env (:func:`~controllers.compare.batch.
fly_batch`: every seed of the unit when any of them is missing) or, with ``batch=False``,
one episode at a time through its scalar env (:func:`~controllers.compare.batch.
fly_episode`, the missing seeds only). Both give the same metrics bit for bit.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from controllers.compare import batch as flights
from controllers.compare.handling import episode_gains, handling_metrics
from controllers.compare.metrics import episode_metrics
from controllers.compare.scenarios import Scenario, build_controllers, spec_function
from controllers.protocol import Controller

__all__ = ["UnitResult", "WorkUnit", "design_notes", "fly_unit"]


@dataclass(frozen=True)
class WorkUnit:
    """One controller on one scenario over a batch of seeds.

    Attributes
    ----------
    scenario : Scenario
        What to fly.
    controller : str
        Registry name of the controller.
    seeds : tuple of int
        The unit's seeds.
    cached : mapping of int to str or None
        Seeds whose episode the driver's cache holds, each with the fingerprint it was flown
        with (None for a designed controller). A seed absent here, or cached with another
        fingerprint than the built controller's, is flown.
    batch : bool
        Fly through the vector env (True) or one episode at a time (False).
    policy_dir : Path
        Where the learned policies are.
    """

    scenario: Scenario
    controller: str
    seeds: tuple[int, ...]
    cached: Mapping[int, str | None] = field(default_factory=dict)
    batch: bool = True
    policy_dir: Path | None = None


@dataclass
class UnitResult:
    """What a worker sends back for a :class:`WorkUnit`.

    Attributes
    ----------
    unit : WorkUnit
        The unit.
    skipped : str or None
        Why the controller could not be built (a missing or corrupt policy file, no design for
        the family), or None.
    notes : dict
        Its design notes (:func:`design_notes`).
    fingerprint : str or None
        The learned policy's file fingerprint (None for a designed controller).
    metrics : dict of int to dict
        The metrics of every seed that was flown, keyed by seed (cached seeds are absent).
    wall_time_s : float
        Wall time of the unit, building included (s).
    """

    unit: WorkUnit
    skipped: str | None
    notes: dict[str, list[str]]
    fingerprint: str | None
    metrics: dict[int, dict[str, Any]]
    wall_time_s: float


def design_notes(controller: Controller) -> dict[str, list[str]]:
    """The warnings and stated assumptions of a scheduled design (empty for other kinds)."""
    sched = getattr(controller, "schedule", None)
    if sched is None:
        return {}
    warnings, assumptions = list(sched.warnings), list(sched.assumptions)
    return {k: v for k, v in (("warnings", warnings), ("assumptions", assumptions)) if v}


def fly_unit(unit: WorkUnit) -> UnitResult:
    """Build the unit's controller and fly the seeds the cache lacks (module notes).

    Parameters
    ----------
    unit : WorkUnit

    Returns
    -------
    UnitResult
    """
    t0 = time.perf_counter()
    sc = unit.scenario
    seeds = [int(s) for s in unit.seeds]
    env = sc.make_vec_env(len(seeds)) if unit.batch else sc.make_env()
    try:
        kwargs = {} if unit.policy_dir is None else {"policy_dir": unit.policy_dir}
        built, skipped = build_controllers(sc, env, (unit.controller,), **kwargs)
        if not built:
            return UnitResult(unit, skipped[0], {}, None, {}, time.perf_counter() - t0)
        (ctrl,) = built
        # a learned policy's episodes are cached with its file's fingerprint: a republished
        # policy of the same name is flown again, not read back
        mark = getattr(ctrl, "fingerprint", None)
        missing = [s for s in seeds if s not in unit.cached or unit.cached[s] != mark]
        metrics: dict[int, dict[str, Any]] = {}
        if missing:
            check = None if sc.disturbed else spec_function(sc)
            error_index = 1 if sc.loop == "long" else 0  # d_alpha, or d_beta laterally
            to_obs = np.asarray(env.unwrapped.config.to_obs, dtype=float)
            # the controller is linearised where it acted, before the next reset re-solves a
            # TV-LQR for another episode
            if unit.batch:
                records = dict(zip(seeds, flights.fly_batch(env, ctrl, seeds), strict=True))
                gains = dict(zip(seeds, episode_gains(ctrl, [records[s] for s in seeds],
                                                      to_obs, batch=True), strict=True))
            else:
                records, gains = {}, {}
                for s in missing:
                    records[s] = flights.fly_episode(env, ctrl, s)
                    (gains[s],) = episode_gains(ctrl, [records[s]], to_obs, batch=False)
            flown = list(records)
            hq = dict(zip(flown, handling_metrics(env, [records[s] for s in flown],
                                                  [gains[s] for s in flown]), strict=True))
            for s in missing:
                m = episode_metrics(records[s], check, error_index, to_obs) | hq[s]
                if mark is not None:
                    m["fingerprint"] = mark
                metrics[s] = m
        return UnitResult(unit, None, design_notes(ctrl), mark, metrics,
                          time.perf_counter() - t0)
    finally:
        env.close()
