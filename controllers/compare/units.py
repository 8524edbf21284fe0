"""The comparison's unit of work: one controller on one scenario over a batch of seeds.

A :class:`WorkUnit` holds everything a worker process needs (the scenario, the controller's
name, its seeds, the policy folder, and what the driver's cache already holds for those
seeds). :func:`fly_units` is the whole job for the units of one scenario and seed batch
(:func:`fly_unit` for one): it builds the scenario's environment, designs or loads the
controllers, flies the seeds the cache lacks and returns their metrics. It reads and writes
no file but the policy files, so a job runs the same in this process, in a pool of local
processes, or on a remote Dask worker (:mod:`controllers.engine`); the driver
(:func:`~controllers.compare.runner.run_comparison`) owns the cache.

The units fly through one native vector env of the scenario, a block of rows per controller
(:func:`~controllers.compare.batch.fly_group`: every seed of a unit when any of them is
missing) or, with ``batch=False``, one episode at a time through its scalar env
(:func:`~controllers.compare.batch.fly_episode`, the missing seeds only). Both give the same
metrics bit for bit, and so does each unit flown alone.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from controllers.compare import batch as flights
from controllers.compare.handling import (
    Frozen,
    episode_gains,
    group_gains,
    handling_metrics,
)
from controllers.compare.metrics import EpisodeRecord, SpecCheck, episode_metrics
from controllers.compare.nominals import Nominal, seed_nominals
from controllers.compare.scenarios import Scenario, build_controllers, spec_function
from controllers.joint_feedback import feedback_groups
from controllers.protocol import Controller
from hypergym.envs.row_block import RowBlock

__all__ = ["Job", "UnitResult", "WorkUnit", "design_notes", "fly_job", "fly_unit", "fly_units"]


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


@dataclass(frozen=True)
class Job:
    """What the driver sends a worker: the units of one scenario and seed batch.

    Attributes
    ----------
    units : tuple of WorkUnit
        Flown together (:func:`fly_units`).
    nominals : tuple of Nominal
        Nominals built elsewhere for the worker to take instead of building them
        (:mod:`controllers.compare.nominals`); empty in the driver's own process.
    """

    units: tuple[WorkUnit, ...]
    nominals: tuple[Nominal, ...] = ()


def fly_job(job: Job) -> list[UnitResult]:
    """:func:`fly_units` of the job's units, after handing this process the job's nominals."""
    seed_nominals(job.nominals)
    return fly_units(job.units)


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
    (result,) = fly_units((unit,))
    return result


def _check_group(units: Sequence[WorkUnit]) -> None:
    if not units:
        raise ValueError("a group of work units needs at least one unit")
    first = units[0]
    for u in units[1:]:
        if (u.scenario, u.seeds, u.batch) != (first.scenario, first.seeds, first.batch):
            raise ValueError(f"the units of a group share their scenario, seeds and batch flag; "
                             f"{u.controller!r} on {u.scenario.name!r} differs from "
                             f"{first.controller!r} on {first.scenario.name!r}")


def _build(unit: WorkUnit, env: Any) -> tuple[Controller | None, str | None]:
    kwargs = {} if unit.policy_dir is None else {"policy_dir": unit.policy_dir}
    built, skipped = build_controllers(unit.scenario, env, (unit.controller,), **kwargs)
    return (built[0], None) if built else (None, skipped[0])


def _missing(unit: WorkUnit, ctrl: Controller) -> list[int]:
    # a learned policy's episodes are cached with its file's fingerprint: a republished
    # policy of the same name is flown again, not read back
    mark = getattr(ctrl, "fingerprint", None)
    return [int(s) for s in unit.seeds if s not in unit.cached or unit.cached[s] != mark]


def _check(scenario: Scenario) -> SpecCheck | None:
    """The scenario's specification check, None when disturbed.

    One for all of a job's units: it keeps what depends only on the time grid.
    """
    return None if scenario.disturbed else spec_function(scenario)


def _metrics(unit: WorkUnit, env: Any, ctrl: Controller, records: dict[int, EpisodeRecord],
             gains: dict[int, Any], missing: list[int], check: SpecCheck | None,
             frozen: Frozen) -> dict[int, dict[str, Any]]:
    """The metrics of the ``missing`` seeds from their records and gains along them.

    ``check`` and ``frozen`` (the frozen plants at the samples) are shared by a job's units.
    """
    sc = unit.scenario
    error_index = 1 if sc.loop == "long" else 0  # d_alpha, or d_beta laterally
    to_obs = np.asarray(env.unwrapped.config.to_obs, dtype=float)
    mark = getattr(ctrl, "fingerprint", None)
    flown = list(records)
    hq = dict(zip(flown, handling_metrics(env, [records[s] for s in flown],
                                          [gains[s] for s in flown], frozen), strict=True))
    metrics: dict[int, dict[str, Any]] = {}
    for s in missing:
        m = episode_metrics(records[s], check, error_index, to_obs) | hq[s]
        if mark is not None:
            m["fingerprint"] = mark
        metrics[s] = m
    return metrics


def _fly_alone(unit: WorkUnit, check: SpecCheck | None, frozen: Frozen) -> UnitResult:
    """The unit's missing seeds one episode at a time through the scalar env."""
    t0 = time.perf_counter()
    env = unit.scenario.make_env()
    try:
        ctrl, skipped = _build(unit, env)
        if ctrl is None:
            return UnitResult(unit, skipped, {}, None, {}, time.perf_counter() - t0)
        missing = _missing(unit, ctrl)
        to_obs = np.asarray(env.unwrapped.config.to_obs, dtype=float)
        records, gains = {}, {}
        for s in missing:
            records[s] = flights.fly_episode(env, ctrl, s)
            (gains[s],) = episode_gains(ctrl, [records[s]], to_obs, batch=False)
        metrics = (_metrics(unit, env, ctrl, records, gains, missing, check, frozen)
                   if missing else {})
        return UnitResult(unit, None, design_notes(ctrl), getattr(ctrl, "fingerprint", None),
                          metrics, time.perf_counter() - t0)
    finally:
        env.close()


def _built_on_blocks(units: Sequence[WorkUnit], venv: Any
                     ) -> list[tuple[Controller | None, str | None, RowBlock]]:
    S = len(units[0].seeds)
    out = []
    for c, unit in enumerate(units):
        block = RowBlock(venv, c * S, S)
        ctrl, skipped = _build(unit, block)
        out.append((ctrl, skipped, block))
    return out


def fly_units(units: Sequence[WorkUnit]) -> list[UnitResult]:
    """:func:`fly_unit` of units of one scenario and one seed batch, flown together.

    With ``batch``, every unit whose controller could be built and lacks seeds in the cache
    flies through one vector env, on its own block of rows
    (:func:`~controllers.compare.batch.fly_group`): the same metrics, bit for bit, as each
    unit flown alone, with one env step for all of them. The controllers are built on their
    blocks of an env with a block per unit; if some unit then has nothing to fly (a skipped
    controller, a fully cached one), the others are built again on a smaller env. Without
    ``batch``, each unit flies its missing seeds one episode at a time.

    Parameters
    ----------
    units : sequence of WorkUnit
        Sharing their scenario, seeds and ``batch`` flag.

    Returns
    -------
    list of UnitResult
        In the units' order. ``wall_time_s`` is the group's, shared out equally.

    Raises
    ------
    ValueError
        If the group is empty or its units differ in scenario, seeds or ``batch``.
    """
    _check_group(units)
    check = _check(units[0].scenario)
    frozen: Frozen = {}
    if not units[0].batch:
        return [_fly_alone(u, check, frozen) for u in units]
    t0 = time.perf_counter()
    sc = units[0].scenario
    seeds = [int(s) for s in units[0].seeds]
    S = len(seeds)
    venv = sc.make_vec_env(len(units) * S)
    try:
        built = _built_on_blocks(units, venv)
        flying = [c for c, (ctrl, _, _) in enumerate(built)
                  if ctrl is not None and _missing(units[c], ctrl)]
        metrics: dict[int, dict[int, dict[str, Any]]] = {}
        if flying:
            env = venv
            if len(flying) < len(units):  # the flyers built again, on blocks of their own env
                env = sc.make_vec_env(len(flying) * S)
                for c, again in zip(flying, _built_on_blocks([units[c] for c in flying], env),
                                    strict=True):
                    built[c] = again
            try:
                ctrls = [ctrl for c in flying if (ctrl := built[c][0]) is not None]
                flown = flights.fly_group(env, ctrls, seeds)
                # the controllers are linearised where they acted, before the next reset
                # re-solves a TV-LQR for another episode
                to_obs = np.asarray(env.unwrapped.config.to_obs, dtype=float)
                all_gains = group_gains(ctrls, feedback_groups(ctrls, env), flown, to_obs)
                for c, ctrl, records, gains in zip(flying, ctrls, flown, all_gains,
                                                   strict=True):
                    block = built[c][2]
                    metrics[c] = _metrics(units[c], block, ctrl,
                                          dict(zip(seeds, records, strict=True)),
                                          dict(zip(seeds, gains, strict=True)),
                                          _missing(units[c], ctrl), check, frozen)
            finally:
                if env is not venv:
                    env.close()
        share = (time.perf_counter() - t0) / len(units)
        return [UnitResult(u, skipped, {} if ctrl is None else design_notes(ctrl),
                           getattr(ctrl, "fingerprint", None), metrics.get(c, {}), share)
                for c, (u, (ctrl, skipped, _)) in enumerate(zip(units, built, strict=True))]
    finally:
        venv.close()
