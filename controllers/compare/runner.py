"""Run the comparison: every controller on every scenario over Monte Carlo seeds, resumable.

Each (scenario, controller) flies its seeds as one batch through the scenario's native vector
env (:mod:`controllers.compare.batch`; ``batch=False`` flies one episode at a time through the
scalar env, with the same results bit for bit). Each episode's metrics are written to
``DIR/episodes/<scenario>/<controller>/<seed>.json`` as soon as its batch finishes; a rerun
with the same ``DIR`` loads them instead of flying the episode again, so an interrupted
``hypergym compare --all`` resumes where it stopped. A learned policy's episodes carry its
file's fingerprint, so a policy republished under the same name is flown again rather than
read back. Episodes with the same seed see the same initial state, parameter draws and
disturbances whatever the controller.

Crash safety: every file (episode, ``results.json``) is written atomically
(:mod:`controllers.files`), so a run killed mid-write leaves the old file or the new one. A
cache entry that is unreadable anyway (truncated by something else, empty, ``{}``, a metric of
the wrong kind) is named in a :class:`CorruptEpisodeWarning` and in
``results["meta"]["recovered"]``, and the episode is flown again; one written before the
response criteria existed (:data:`~controllers.compare.metrics.CRITERIA_KEYS`) is flown again
without a warning. An ``out`` that is a file or cannot be written is refused before any episode
is flown.
"""

from __future__ import annotations

import tempfile
import time
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from controllers.compare.batch import fly_batch
from controllers.compare.metrics import (
    CRITERIA_KEYS,
    EpisodeRecord,
    aggregate,
    episode_metrics,
    episode_problem,
)
from controllers.compare.registry import REGISTRY
from controllers.compare.scenarios import (
    CONTROLLERS,
    DEFAULT_SPEC,
    Scenario,
    build_controllers,
    spec_function,
)
from controllers.files import CorruptFileError, atomic_write_json, read_json
from controllers.protocol import Controller

__all__ = ["CorruptEpisodeWarning", "check_output", "design_notes", "fly_episode",
           "run_comparison"]


class CorruptEpisodeWarning(RuntimeWarning):
    """A cached episode could not be read and is flown again (the message names the file)."""


def fly_episode(env: Any, controller: Controller, seed: int) -> EpisodeRecord:
    """Fly one episode of ``env`` under ``controller`` from ``reset(seed=seed)``."""
    obs, info = env.reset(seed=seed)
    controller.reset(seed=seed)
    base = env.unwrapped
    n = int(base.n_steps)
    m = int(env.action_space.shape[0])
    t = np.empty(n + 1)
    x = np.empty((n + 1, len(info["state"])))
    u = np.empty((n, m))
    act = np.empty((n, m))
    t[0], x[0] = info["t"], info["state"]
    cost, terminated, k = 0.0, False, 0
    while k < n:
        a = controller.act(obs, float(t[k]))
        obs, r, terminated, truncated, info = env.step(a)
        act[k] = a
        u[k] = info["controls"] if "controls" in info else info["delta_e"]
        cost -= float(r)
        k += 1
        t[k], x[k] = info["t"], info["state"]
        if terminated or truncated:
            break
    return EpisodeRecord(t[:k + 1], x[:k + 1], u[:k], act[:k], cost, bool(terminated),
                         float(base.config.dt))


def design_notes(controller: Controller) -> dict[str, list[str]]:
    """The warnings and stated assumptions of a scheduled design (empty for other kinds)."""
    sched = getattr(controller, "schedule", None)
    if sched is None:
        return {}
    warnings, assumptions = list(sched.warnings), list(sched.assumptions)
    return {k: v for k, v in (("warnings", warnings), ("assumptions", assumptions)) if v}


def _cache_path(out: Path, scenario: str, controller: str, seed: int) -> Path:
    return out / "episodes" / scenario / controller / f"{seed}.json"


def check_output(out: str | Path) -> Path:
    """The output folder, created, after checking that files can be written into it.

    Parameters
    ----------
    out : str or Path
        Folder for the episode cache, ``results.json`` and ``report.md``.

    Returns
    -------
    Path

    Raises
    ------
    ValueError
        If ``out`` (or a parent) is a file, or the folder cannot be created or written.
    """
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise ValueError(f"output {str(path)!r} is a file, not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
    except (FileExistsError, NotADirectoryError) as exc:
        raise ValueError(f"output {str(path)!r} cannot be a folder: {exc}") from None
    except OSError as exc:
        raise ValueError(f"output {str(path)!r} is not writable: {exc}") from None
    return path


def _cached(path: Path, mark: str | None, recovered: list[str]) -> dict[str, Any] | None:
    """The cached metrics at ``path``, or None to fly the episode (missing, stale, corrupt)."""
    if not path.exists():
        return None
    try:
        m = read_json(path)
        problem = episode_problem(m)
        if problem is not None:
            raise CorruptFileError(path, problem)
    except CorruptFileError as exc:
        recovered.append(f"{exc.path}: {exc.reason}")
        warnings.warn(f"{exc.path} is corrupt ({exc.reason}); flying that episode again",
                      CorruptEpisodeWarning, stacklevel=3)
        return None
    if any(k not in m for k in CRITERIA_KEYS):  # written before the response criteria
        return None
    return m if m.get("fingerprint") == mark else None


def run_comparison(scenarios: Sequence[Scenario], out: str | Path, *, episodes: int,
                   controllers: Sequence[str] = CONTROLLERS, seed0: int = 0,
                   progress: bool = True, batch: bool = True) -> dict[str, Any]:
    """Run (or resume) the comparison and return the results dictionary.

    Parameters
    ----------
    scenarios : sequence of Scenario
        What to fly.
    out : str or Path
        Output folder (episode cache, ``results.json``).
    episodes : int
        Monte Carlo episodes per scenario and controller (seeds ``seed0 ... seed0+N-1``).
    controllers : sequence of str
        Controller names (see :data:`~controllers.compare.scenarios.CONTROLLERS`).
    seed0 : int
        First seed.
    progress : bool
        Show a progress bar.
    batch : bool
        Fly each (scenario, controller)'s seeds as one batch through the scenario's native
        vector env (:func:`~controllers.compare.batch.fly_batch`; every seed is flown when one
        of them is missing from the cache), or one episode at a time through its scalar env
        (``False``). Both give the same results bit for bit.

    Returns
    -------
    dict
        ``{"scenarios": {name: {controller: aggregate}}, "skipped": [...], "meta": {...}}``.
    """
    from tqdm import tqdm

    if int(episodes) != episodes or episodes < 1:
        raise ValueError(f"episodes={episodes!r} must be a positive integer")
    unknown = sorted(set(controllers) - set(REGISTRY))
    if unknown:
        raise ValueError(f"unknown controller(s) {unknown}; known: {list(REGISTRY)}")
    out = check_output(out)
    seeds = list(range(seed0, seed0 + int(episodes)))
    recovered: list[str] = []
    unique: dict[str, Scenario] = {}
    for sc in scenarios:  # a scenario listed twice (a sweep point that is a main scenario)
        if unique.setdefault(sc.name, sc) != sc:  # flies once; two different ones clash
            raise ValueError(f"two different scenarios are named {sc.name!r}")
    scenarios = list(unique.values())
    results: dict[str, Any] = {"scenarios": {}, "skipped": [], "meta": {
        "episodes": int(episodes), "seeds": seeds, "spec": {
            "zeta": DEFAULT_SPEC.zeta, "kappa": DEFAULT_SPEC.kappa,
            "omega_min": DEFAULT_SPEC.omega_min}}}
    total = len(scenarios) * len(controllers) * len(seeds)
    t_start = time.perf_counter()
    with tqdm(total=total, desc="episodes", unit="ep", disable=not progress) as bar:
        for sc in scenarios:
            env = sc.make_vec_env(len(seeds)) if batch else sc.make_env()
            ctrls, skipped = build_controllers(sc, env, tuple(controllers))
            results["skipped"] += [f"{sc.name}: {s}" for s in skipped]
            bar.update(len(skipped) * len(seeds))
            check = None if sc.disturbed else spec_function(sc)
            error_index = 1 if sc.loop == "long" else 0  # d_alpha, or d_beta laterally
            to_obs = np.asarray(env.unwrapped.config.to_obs, dtype=float)
            per: dict[str, dict[int, dict[str, Any]]] = {}
            for ctrl in ctrls:
                bar.set_postfix_str(f"{sc.name} / {ctrl.name}")
                # a learned policy's episodes are cached with its file's fingerprint: a
                # republished policy of the same name is flown again, not read back
                mark = getattr(ctrl, "fingerprint", None)
                paths = {seed: _cache_path(out, sc.name, ctrl.name, seed) for seed in seeds}
                cached: dict[int, Any] = {seed: _cached(paths[seed], mark, recovered)
                                          for seed in seeds}
                missing = [seed for seed in seeds if cached[seed] is None]
                records: dict[int, EpisodeRecord] = {}
                if missing and batch:
                    records = dict(zip(seeds, fly_batch(env, ctrl, seeds), strict=True))
                for seed in seeds:
                    m = cached[seed]
                    if m is None:
                        rec = records[seed] if batch else fly_episode(env, ctrl, seed)
                        m = episode_metrics(rec, check, error_index, to_obs)
                        if mark is not None:
                            m["fingerprint"] = mark
                        atomic_write_json(paths[seed], m)
                    cached[seed] = m
                    if not batch:
                        bar.update(1)
                if batch:
                    bar.update(len(seeds))
                per[ctrl.name] = cached
            lqr = per.get("tv-lqr")
            notes = {c.name: design_notes(c) for c in ctrls if design_notes(c)}
            results["scenarios"][sc.name] = {
                "design_notes": notes,
                "profile": sc.profile, "compression": sc.compression,
                "disturbed": sc.disturbed, "loop": sc.loop, "r_bar": sc.r_bar, "eps": sc.eps,
                "controllers": {name: aggregate(v, lqr) for name, v in per.items()}}
            env.close()
    results["meta"]["wall_time_s"] = time.perf_counter() - t_start
    if recovered:
        results["meta"]["recovered"] = recovered
    atomic_write_json(out / "results.json", results)
    return results
