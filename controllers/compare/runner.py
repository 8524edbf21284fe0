"""Run the comparison: every controller on every scenario over Monte Carlo seeds, resumable.

The work is cut into units, one controller on one scenario over a batch of seeds
(:class:`~controllers.compare.units.WorkUnit`; ``chunk`` seeds at most, by default all of
them), and each unit flies its seeds as one batch through the scenario's native vector env
(``batch=False`` flies one episode at a time through the scalar env, with the same results bit
for bit). The units of one scenario and seed batch travel as one job and fly through one
vector env, each controller on its own rows (``group=False`` sends each unit alone; the
results are the same bit for bit). The jobs run where the ``executor`` says
(:mod:`controllers.engine`): in this process one after another (the default: no service, no
extra process), in a pool of local processes, or on a Dask cluster, local or joined by
address; the results, ``results.json`` and the episode files are the same wherever they ran,
apart from the wall time. On a pool or a cluster every distinct nominal is built first, once,
by one job of its own, and shipped with the flight jobs that need it
(:mod:`controllers.compare.nominals`), which then go longest first.

This process owns the cache: each episode's metrics are written to
``DIR/episodes/<scenario>/<controller>/<seed>.json`` as soon as its job comes back, and a
rerun with the same ``DIR`` sends only the seeds the cache lacks, so an interrupted
``hypergym compare --all`` resumes where it stopped. A learned policy's episodes carry its
file's fingerprint, so a policy republished under the same name is flown again rather than
read back. Episodes with the same seed see the same initial state, parameter draws and
disturbances whatever the controller.

Crash safety: every file (episode, ``results.json``) is written atomically
(:mod:`controllers.files`), so a run killed mid-write leaves the old file or the new one. A
cache entry that is unreadable anyway (truncated by something else, empty, ``{}``, a metric of
the wrong kind) is named in a :class:`CorruptEpisodeWarning` and in
``results["meta"]["recovered"]``, and the episode is flown again; one written before the
response criteria or the specification check's leakage existed
(:data:`~controllers.compare.metrics.CRITERIA_KEYS`,
:data:`~controllers.compare.metrics.SPEC_KEYS`) is flown again without a warning. An ``out``
that is a file or cannot be written is refused before any episode is flown.
"""

from __future__ import annotations

import concurrent.futures as cf
import tempfile
import time
import warnings
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from controllers.compare.batch import fly_episode
from controllers.compare.metrics import CRITERIA_KEYS, SPEC_KEYS, aggregate, episode_problem
from controllers.compare.nominals import Nominal, build_nominals, nominal_key
from controllers.compare.registry import REGISTRY
from controllers.compare.scenarios import CONTROLLERS, DEFAULT_SPEC, POLICY_DIR, Scenario
from controllers.compare.units import Job, UnitResult, WorkUnit, design_notes, fly_job
from controllers.engine import check_executor, open_executor, run_units
from controllers.files import CorruptFileError, atomic_write_json, read_json
from hypergym.envs.validate import positive_int

__all__ = ["CorruptEpisodeWarning", "check_output", "design_notes", "fly_episode",
           "run_comparison"]


class CorruptEpisodeWarning(RuntimeWarning):
    """A cached episode could not be read and is flown again (the message names the file)."""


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


def _cached(path: Path, recovered: list[str]) -> dict[str, Any] | None:
    """The cached metrics at ``path``, or None to fly the episode (missing, old, corrupt).

    Whether a learned policy's entry is stale (another fingerprint) is for the unit to say:
    only it builds the controller.
    """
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
                      CorruptEpisodeWarning, stacklevel=4)
        return None
    if any(k not in m for k in (*CRITERIA_KEYS, *SPEC_KEYS)):  # written before those existed
        return None
    return m


def _chunks(seeds: list[int], chunk: int | None) -> Iterator[tuple[int, ...]]:
    size = len(seeds) if chunk is None else int(chunk)
    for i in range(0, len(seeds), size):
        yield tuple(seeds[i:i + size])


def run_comparison(scenarios: Sequence[Scenario], out: str | Path, *, episodes: int,
                   controllers: Sequence[str] = CONTROLLERS, seed0: int = 0,
                   progress: bool = True, batch: bool = True, executor: str = "serial",
                   workers: int | None = None, address: str | None = None,
                   chunk: int | None = None, policy_dir: str | Path = POLICY_DIR,
                   group: bool = True) -> dict[str, Any]:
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
        Show a progress bar (episodes, flown or read from the cache).
    batch : bool
        Fly each unit's seeds as one batch through the scenario's native vector env
        (:func:`~controllers.compare.batch.fly_batch`; every seed of the unit is flown when
        one of them is missing from the cache), or one episode at a time through its scalar
        env (``False``). Both give the same results bit for bit.
    executor : {"serial", "processes", "dask"}
        Where the units run (:func:`controllers.engine.open_executor`); the results are the
        same bit for bit.
    workers : int, optional
        Worker processes of a local pool or cluster (default: the usable cores).
    address : str, optional
        Scheduler address of a running Dask cluster to join (``executor="dask"``).
    chunk : int, optional
        Seeds per unit (default: all of them, one unit per scenario and controller). Smaller
        units spread one pair over several workers; each unit designs its controller again.
    policy_dir : str or Path
        Where the learned policies are (on a cluster: a path every worker can read).
    group : bool
        Send the units of one scenario and seed batch (every controller) as one job, flown
        through one vector env (:func:`~controllers.compare.units.fly_units`: the same results
        bit for bit, with one env step for all controllers), or each unit alone (``False``:
        more, smaller jobs to spread over workers). Only with ``batch``.

    Returns
    -------
    dict
        ``{"scenarios": {name: {controller: aggregate}}, "skipped": [...], "meta": {...}}``.

    Raises
    ------
    ValueError
        For episodes, workers or chunk that are not positive integers, an unknown controller
        or executor, two different scenarios of one name, or an unusable ``out``.
    """
    from tqdm import tqdm

    episodes = positive_int("episodes", episodes)
    if chunk is not None:
        chunk = positive_int("chunk", chunk)
    unknown = sorted(set(controllers) - set(REGISTRY))
    if unknown:
        raise ValueError(f"unknown controller(s) {unknown}; known: {list(REGISTRY)}")
    check_executor(executor, workers, address)
    out = check_output(out)
    seeds = list(range(int(seed0), int(seed0) + episodes))
    recovered: list[str] = []
    unique: dict[str, Scenario] = {}
    for sc in scenarios:  # a scenario listed twice (a sweep point that is a main scenario)
        if unique.setdefault(sc.name, sc) != sc:  # flies once; two different ones clash
            raise ValueError(f"two different scenarios are named {sc.name!r}")
    scenarios = list(unique.values())
    results: dict[str, Any] = {"scenarios": {}, "skipped": [], "meta": {
        "episodes": episodes, "seeds": seeds, "spec": {
            "zeta": DEFAULT_SPEC.zeta, "kappa": DEFAULT_SPEC.kappa,
            "omega_min": DEFAULT_SPEC.omega_min}}}
    cache: dict[tuple[str, str, int], dict[str, Any] | None] = {}
    jobs: list[Job] = []
    for sc in scenarios:
        for part in _chunks(seeds, chunk):
            units = []
            for name in controllers:
                have = {}
                for s in part:
                    m = cache[sc.name, name, s] = _cached(_cache_path(out, sc.name, name, s),
                                                          recovered)
                    if m is not None:
                        have[s] = m.get("fingerprint")
                units.append(WorkUnit(sc, name, part, have, batch, Path(policy_dir)))
            jobs += [Job(tuple(units))] if group and batch else [Job((u,)) for u in units]
    done: dict[tuple[str, str], list[UnitResult]] = {}
    t_start = time.perf_counter()
    with tqdm(total=len(scenarios) * len(controllers) * len(seeds), unit="ep",
              disable=not progress) as bar, \
            open_executor(executor, workers=workers, address=address) as ex:
        # on a pool or a cluster each nominal is built once, anywhere, and shipped
        flown = run_units(ex, fly_job, jobs) if executor == "serial" else _shipped(ex, jobs)
        for job in flown:
            for res in job:
                u = res.unit
                for s, m in res.metrics.items():  # written as each job comes back: resumable
                    # no fsync: an entry a power cut leaves empty fails its read-back check
                    # and is flown again (controllers.files)
                    atomic_write_json(_cache_path(out, u.scenario.name, u.controller, s), m,
                                      durable=False)
                    cache[u.scenario.name, u.controller, s] = m
                done.setdefault((u.scenario.name, u.controller), []).append(res)
                bar.update(len(u.seeds))
            bar.set_postfix_str(f"{job[0].unit.scenario.name} / "
                                f"{', '.join(r.unit.controller for r in job)}")
    for sc in scenarios:
        per: dict[str, dict[int, dict[str, Any]]] = {}
        notes: dict[str, dict[str, list[str]]] = {}
        for name in controllers:
            first = done[sc.name, name][0]
            if first.skipped is not None:
                results["skipped"].append(f"{sc.name}: {first.skipped}")
                continue
            per[name] = {s: _entry(cache, sc.name, name, s) for s in seeds}
            if first.notes:
                notes[name] = first.notes
        lqr = per.get("tv-lqr")
        results["scenarios"][sc.name] = {
            "design_notes": notes,
            "profile": sc.profile, "compression": sc.compression,
            "disturbed": sc.disturbed, "loop": sc.loop, "r_bar": sc.r_bar, "eps": sc.eps,
            "fidelity": sc.fidelity, "twin": sc.twin, "thrust": sc.thrust,
            "method": sc.method, "vehicle": sc.vehicle,
            "controllers": {name: aggregate(v, lqr) for name, v in per.items()}}
    results["meta"]["wall_time_s"] = time.perf_counter() - t_start
    if recovered:
        results["meta"]["recovered"] = recovered
    atomic_write_json(out / "results.json", results)
    return results


def _shipped(ex: cf.Executor, jobs: list[Job]) -> Iterator[list[UnitResult]]:
    """Fly the jobs on ``ex`` with their nominals built there first, each one once.

    One :func:`~controllers.compare.nominals.build_nominals` job per distinct nominal is
    submitted at once; as each comes back, the flight jobs on it are submitted with it,
    longest first (episode steps times rows), so that the workers start flying while other
    nominals are still being built, and the short jobs come last. Yields each flight job's
    results as it finishes (the results do not depend on the order).

    Raises
    ------
    Exception
        The first failed job's exception; the jobs not yet started are cancelled.
    """
    waiting: dict[tuple[str, tuple[Any, ...]], list[Job]] = {}
    for job in jobs:
        waiting.setdefault(nominal_key(job.units[0].scenario), []).append(job)
    pending: dict[cf.Future[Any], bool] = {}  # future -> whether it is a flight job
    try:
        for group in waiting.values():
            scenarios = list({j.units[0].scenario.name: j.units[0].scenario
                              for j in group}.values())
            pending[ex.submit(build_nominals, scenarios)] = False
        while pending:
            finished, _ = cf.wait(pending, return_when=cf.FIRST_COMPLETED)
            for future in finished:
                if pending.pop(future):
                    yield future.result()
                    continue
                nom: Nominal = future.result()
                size = {id(j): nom.steps[j.units[0].scenario.name] * len(j.units)
                        * len(j.units[0].seeds) for j in waiting[nom.memo, nom.key]}
                for job in sorted(waiting.pop((nom.memo, nom.key)), key=lambda j: size[id(j)],
                                  reverse=True):
                    pending[ex.submit(fly_job, Job(job.units, (nom,)))] = True
    finally:
        for future in pending:
            future.cancel()


def _entry(cache: dict[tuple[str, str, int], dict[str, Any] | None], scenario: str,
           controller: str, seed: int) -> dict[str, Any]:
    m = cache[scenario, controller, seed]
    if m is None:  # pragma: no cover - every unit came back, or run_units raised
        raise RuntimeError(f"no episode for {scenario} / {controller} / seed {seed}")
    return m
