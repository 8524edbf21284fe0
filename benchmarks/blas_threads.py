"""The zero-order hold's matrix exponentials on one BLAS thread against the library default.

    MPLBACKEND=Agg python benchmarks/blas_threads.py [--busy 1] [--stack 2000]

:func:`hypergym.models.discretize.expm_stack` runs on one BLAS thread
(:mod:`hypergym.threads`). This times its body on stacks of random ``n x n`` matrices (``n`` of
the envs' augmented matrices: 6 to 17) with one thread and with the machine's cores as
OpenBLAS's threads, in one process, while ``--busy`` other processes spin on the cores (the
situation of a comparison run beside a training run or another user's job; ``--busy 0`` for a
quiet machine). It also checks that both give the same numbers where they do (some sizes
round differently on two threads: the reason for the pin, beside the time). Writes
``benchmarks/results/blas_threads.json``.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import time
from pathlib import Path
from typing import Any

import numpy as np
from _timing import time_call, write_results
from threadpoolctl import threadpool_limits


def _spin(stop: Any) -> None:
    """Busy work until ``stop`` is set (a stand-in for another job on the machine)."""
    x = 0.0
    while not stop.is_set():
        for _ in range(100_000):
            x += 1e-9


def main() -> None:
    """Time both settings at each size; print and write the results."""
    from hypergym.models import discretize

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--busy", type=int, default=1, help="spinning processes beside")
    parser.add_argument("--stack", type=int, default=2000, help="matrices per stack")
    args = parser.parse_args()
    cores = len(os.sched_getaffinity(0))
    ctx = mp.get_context("spawn")
    stop = ctx.Event()
    spinners = [ctx.Process(target=_spin, args=(stop,), daemon=True) for _ in range(args.busy)]
    for p in spinners:
        p.start()
    time.sleep(0.5)
    load = os.getloadavg()[0]  # the machine's load with the spinners: other work shows here
    rows: list[dict[str, Any]] = []
    try:
        rng = np.random.default_rng(0)
        for n in (6, 10, 14, 17):
            M = rng.normal(size=(args.stack, n, n)) * 0.05

            def run(M: np.ndarray = M) -> np.ndarray:
                return np.asarray(discretize._expm_stack(M))

            out: dict[str, Any] = {}
            for label, threads in (("one", 1), ("default", cores)):
                with threadpool_limits(threads, user_api="blas"):
                    t = time_call(run, repeats=5)
                out[label] = t
            rows.append({"n": n, "one_thread_s": out["one"].median,
                         "default_threads_s": out["default"].median, "threads": cores,
                         "ratio": out["default"].median / out["one"].median,
                         "same_bits": bool(np.array_equal(out["one"].result,
                                                          out["default"].result))})
    finally:
        stop.set()
        for p in spinners:
            p.join()
    for r in rows:
        print(f"{args.stack} exponentials of {r['n']}x{r['n']}: one thread "
              f"{1e3 * r['one_thread_s']:.1f} ms, {r['threads']} threads "
              f"{1e3 * r['default_threads_s']:.1f} ms ({r['ratio']:.2f}x), same bits "
              f"{r['same_bits']}")
    write_results(Path(__file__).parent / "results" / "blas_threads.json",
                  {"busy": args.busy, "stack": args.stack, "cores": cores,
                   "load_average_1min": load, "sizes": rows})


if __name__ == "__main__":  # spawned spinners: the guard is needed
    main()
