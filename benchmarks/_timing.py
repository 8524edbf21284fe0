"""Small wall-clock timing helper shared by the benchmarks.

``time_call`` runs a callable a few times with :func:`time.perf_counter` and returns the median
and the first result; slow callables are repeated fewer times so that a sweep stays affordable.
"""

from __future__ import annotations

import json
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Generic, TypeVar

__all__ = ["Timing", "time_call", "write_results"]

T = TypeVar("T")


@dataclass(frozen=True)
class Timing(Generic[T]):
    """Result of :func:`time_call`.

    Attributes
    ----------
    median : float
        Median wall-clock time of the runs (s).
    runs : tuple of float
        Every run's time (s), in order.
    result : object
        What the first run returned.
    """

    median: float
    runs: tuple[float, ...]
    result: T


def time_call(fn: Callable[[], T], repeats: int = 7, *, slow: float = 0.5,
              very_slow: float = 3.0) -> Timing[T]:
    """Time ``fn()`` with :func:`time.perf_counter`; median of up to ``repeats`` runs.

    Parameters
    ----------
    fn : callable
        The work to time, with no arguments (everything the user pays per call inside it).
    repeats : int, optional
        Number of runs for a fast callable (at least 1).
    slow, very_slow : float, optional
        If the first run takes longer than ``slow`` seconds, at most 3 runs are made; longer
        than ``very_slow``, only the first.

    Returns
    -------
    Timing
        Median, all run times and the first run's result.
    """
    if repeats < 1:
        raise ValueError(f"repeats must be >= 1, got {repeats}")
    start = time.perf_counter()
    result = fn()
    runs = [time.perf_counter() - start]
    if runs[0] > very_slow:
        total = 1
    elif runs[0] > slow:
        total = min(repeats, 3)
    else:
        total = repeats
    for _ in range(total - 1):
        start = time.perf_counter()
        fn()
        runs.append(time.perf_counter() - start)
    return Timing(median=statistics.median(runs), runs=tuple(runs), result=result)


def write_results(path: Path, results: dict[str, Any]) -> dict[str, Any]:
    """Write ``results`` as indented JSON to ``path`` atomically (folders made), say so.

    Through :func:`controllers.files.atomic_write_bytes`: a benchmark killed mid-write leaves
    the previous results whole. Returns ``results``.
    """
    from controllers.files import atomic_write_bytes

    atomic_write_bytes(path, (json.dumps(results, indent=2) + "\n").encode())
    print(f"written {path}")
    return results
