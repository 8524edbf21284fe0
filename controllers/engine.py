"""Where the comparison's work units and the training runs execute: in process, or on Dask.

Every executor is a :class:`concurrent.futures.Executor`, so a caller submits work and
collects it with :func:`concurrent.futures.as_completed` the same way whichever it gets:

``"serial"`` (the default)
    In this process, one unit after another, when it is submitted. No service, no extra
    process: what ``hypergym compare`` always did.
``"processes"``
    A pool of spawned local processes (:class:`concurrent.futures.ProcessPoolExecutor`),
    each with one BLAS thread; optionally a fresh interpreter per task.
``"dask"``
    Dask distributed (:mod:`distributed`, an optional dependency, pinned in
    ``requirements.lock``). With an ``address`` (``"tcp://host:8786"``) it joins the
    scheduler of a running cluster, whose workers must have this package installed at the
    same version; without one it starts a :class:`distributed.LocalCluster` of ``workers``
    single-threaded worker processes (the Dask nanny gives each one BLAS thread) and stops it
    on exit. Scripts that start a local cluster need an ``if __name__ == "__main__":`` guard,
    as any spawning code does.

Why Dask distributed rather than Ray: ``benchmarks/engine_startup.py`` and the README's "The
comparison at scale".
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing as mp
import os
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

from hypergym.envs.validate import positive_int
from hypergym.threads import one_blas_thread

T = TypeVar("T")
R = TypeVar("R")

__all__ = ["EXECUTORS", "SerialExecutor", "check_executor", "default_workers", "open_executor",
           "run_units"]

EXECUTORS: tuple[str, ...] = ("serial", "processes", "dask")
"""The executor kinds :func:`open_executor` knows."""


class SerialExecutor(cf.Executor):
    """Runs each submitted call at once, in this process; its future is already done.

    An exception raised by the call is held by its future, as a pool's would be, so that one
    failed unit does not stop the others. The call runs with one BLAS thread, as the pool's
    and the local cluster's workers do (:mod:`hypergym.threads`).
    """

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future[Any]:
        """Call ``fn(*args, **kwargs)`` now; return a finished future holding the outcome."""
        future: cf.Future[Any] = cf.Future()
        try:
            with one_blas_thread():
                future.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # KeyboardInterrupt too: the caller re-raises it
            if not isinstance(exc, Exception):
                raise
            future.set_exception(exc)
        return future


def default_workers() -> int:
    """The number of cores this process may use (at least 1)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def check_executor(kind: Any, workers: Any = None, address: Any = None) -> int:
    """Check :func:`open_executor`'s arguments; the number of workers it would start.

    Raises
    ------
    ValueError
        Naming the bad value (:func:`open_executor`).
    """
    if kind not in EXECUTORS:
        raise ValueError(f"executor={kind!r} is not one of {list(EXECUTORS)}")
    if address is not None and (not isinstance(address, str) or not address):
        raise ValueError(f"address={address!r} must be a scheduler address such as "
                         "'tcp://host:8786'")
    if address is not None and kind != "dask":
        raise ValueError(f"address={address!r} needs executor='dask', not {kind!r}")
    if workers is None:
        return default_workers()
    return positive_int("workers", workers)


@contextlib.contextmanager
def open_executor(kind: str = "serial", *, workers: int | None = None,
                  address: str | None = None, fresh: bool = False) -> Iterator[cf.Executor]:
    """An executor of the given kind, shut down (and its local cluster stopped) on exit.

    Parameters
    ----------
    kind : {"serial", "processes", "dask"}
        Where the work runs (module notes).
    workers : int, optional
        Worker processes of a ``"processes"`` pool or of a local Dask cluster (default: the
        cores this process may use). Ignored by ``"serial"`` and when joining a cluster.
    address : str, optional
        Scheduler address of a running Dask cluster to join (``kind="dask"`` only).
    fresh : bool
        ``"processes"`` only: a new interpreter for every task (long tasks such as training
        runs, which should not inherit each other's memory), instead of processes that keep
        their caches (the nominal profiles) from task to task.

    Yields
    ------
    concurrent.futures.Executor

    Raises
    ------
    ValueError
        For an unknown kind, a workers count that is not a positive integer, or an address
        that is not a non-empty string or is given without ``kind="dask"``.
    ImportError
        For ``"dask"`` when :mod:`distributed` is not installed (the message says how).
    """
    n = check_executor(kind, workers, address)
    if kind == "serial":
        with SerialExecutor() as ex:
            yield ex
        return
    if kind == "processes":
        with cf.ProcessPoolExecutor(n, mp_context=mp.get_context("spawn"),
                                    initializer=_one_thread,
                                    max_tasks_per_child=1 if fresh else None) as pool:
            yield pool
        return
    try:
        from distributed import Client, LocalCluster
    except ImportError as exc:  # pragma: no cover - distributed is in requirements.lock
        raise ImportError("executor='dask' needs Dask distributed: pip install "
                          "distributed (pinned in requirements.lock)") from exc
    with contextlib.ExitStack() as stack:
        if address is None:
            cluster = stack.enter_context(LocalCluster(
                n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None))
            client = stack.enter_context(Client(cluster))
        else:
            client = stack.enter_context(Client(address))
        ex = client.get_executor(pure=False)
        try:
            yield ex
        finally:
            ex.shutdown(wait=False)


def _one_thread() -> None:
    """Initialise a pool process: one BLAS and OpenMP thread (torch reads the same variable).

    Effective when numpy and torch are imported after it, as in a spawned process whose main
    module does not import them at the top.
    """
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")


def run_units(ex: cf.Executor, fn: Callable[[T], R], units: Sequence[T], *,
              in_flight: int | None = None) -> Iterator[R]:
    """Yield ``fn(unit)`` for every unit as each finishes, keeping a bounded number running.

    Parameters
    ----------
    ex : concurrent.futures.Executor
        From :func:`open_executor`.
    fn : callable
        The job; it, the units and its results must pickle for a process pool or Dask.
    units : sequence
        The work.
    in_flight : int, optional
        Units submitted and not yet collected, at most (default: one for
        :class:`SerialExecutor`, so that each result is handed back before the next unit
        starts; all of them otherwise).

    Yields
    ------
    object
        Each unit's result, in the order they finish (the units' order when serial).

    Raises
    ------
    Exception
        The first failed unit's exception; the units not yet started are cancelled.
    """
    limit = in_flight if in_flight is not None else (
        1 if isinstance(ex, SerialExecutor) else max(1, len(units)))
    todo = iter(units)
    pending: set[cf.Future[R]] = set()

    def fill() -> None:
        for unit in todo:
            pending.add(ex.submit(fn, unit))
            if len(pending) >= limit:
                return

    try:
        fill()
        while pending:
            finished, _ = cf.wait(pending, return_when=cf.FIRST_COMPLETED)
            for future in finished:
                pending.discard(future)
                yield future.result()
            fill()
    finally:
        for future in pending:
            future.cancel()
