"""A sweep of training runs (seeds x algorithms x task families) as parallel jobs.

Each job is one run of the protocol (:func:`controllers.rl.protocol.run_one`: train unless
finished, evaluate unless done; or :func:`~controllers.rl.protocol.run_ood`), and the jobs go
to an executor of :mod:`controllers.engine`: a pool of local processes (the default), a local
Dask cluster, or a running one joined by address. A job writes its own files (``run.json``,
``policy.zip``, ``eval.json``) atomically into ``OUT/<family>/<algo>/seed<k>/``, so a sweep
that is stopped keeps every finished run, and a rerun does only the rest. On a cluster ``OUT``
must be a folder every worker can write (a shared file system).

A failed job is reported in its status line and does not stop the others.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from controllers.engine import check_executor, open_executor, run_units
from controllers.rl.evaluate import EVAL_SEEDS

__all__ = ["SweepJob", "jobs_for", "run_job", "run_sweep"]


@dataclass(frozen=True)
class SweepJob:
    """One run of a sweep.

    Attributes
    ----------
    out : Path
        Root folder of the sweep.
    family, algo : str
        Task family and algorithm.
    seed : int
        Training seed.
    timesteps : int or None
        Budget in place of the hyperparameter file's.
    curriculum : bool
        Train in the family's curriculum stages.
    ood : bool
        Evaluate a finished run out of distribution instead of training.
    eval_seeds : tuple of int
        Evaluation seeds.
    """

    out: Path
    family: str
    algo: str
    seed: int
    timesteps: int | None = None
    curriculum: bool = False
    ood: bool = False
    eval_seeds: tuple[int, ...] = tuple(EVAL_SEEDS)


def run_job(job: SweepJob) -> str:
    """Run one job; its one-line status, ``"... FAILED (...)"`` if it raised."""
    from controllers.rl.protocol import run_one, run_ood

    try:
        if job.ood:
            return run_ood(job.out, job.family, job.algo, job.seed, seeds=job.eval_seeds)
        return run_one(job.out, job.family, job.algo, job.seed, timesteps=job.timesteps,
                       curriculum=job.curriculum, seeds=job.eval_seeds)
    except Exception as exc:  # one failed run does not stop the sweep
        return (f"{job.family} {job.algo} seed {job.seed}: FAILED "
                f"({type(exc).__name__}: {exc})")


def run_sweep(jobs: Sequence[SweepJob], *, executor: str = "processes",
              workers: int | None = None, address: str | None = None,
              progress: bool = True, on_status: Callable[[str], None] | None = None
              ) -> list[str]:
    """Run every job where ``executor`` says; their status lines, in the order they finish.

    Parameters
    ----------
    jobs : sequence of SweepJob
        The runs (:func:`controllers.rl.protocol.plan` gives the default sweep's).
    executor : {"serial", "processes", "dask"}
        Where the jobs run (:func:`controllers.engine.open_executor`).
    workers : int, optional
        Local worker processes (default: the usable cores).
    address : str, optional
        Scheduler of a running Dask cluster to join.
    progress : bool
        Show a progress bar of runs.
    on_status : callable, optional
        Called with each status line as its job finishes (default: written above the bar).

    Returns
    -------
    list of str
    """
    from tqdm import tqdm

    check_executor(executor, workers, address)
    statuses: list[str] = []
    with tqdm(total=len(jobs), desc="runs", unit="run", disable=not progress) as bar, \
            open_executor(executor, workers=workers, address=address,
                          fresh=executor == "processes") as ex:
        for status in run_units(ex, run_job, list(jobs)):
            statuses.append(status)
            (on_status or tqdm.write)(status)
            bar.update(1)
    return statuses


def jobs_for(out: str | Path, runs: Sequence[tuple[str, str, int]], *,
             timesteps: int | None = None, curriculum: bool = False, ood: bool = False,
             eval_seeds: Sequence[int] = EVAL_SEEDS) -> list[SweepJob]:
    """The :class:`SweepJob` of every ``(family, algo, seed)`` of ``runs``, sharing options."""
    return [SweepJob(Path(out), f, a, int(s), timesteps, curriculum, ood, tuple(eval_seeds))
            for f, a, s in runs]
