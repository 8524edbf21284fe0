"""Start-up time and memory of a 2-worker local cluster of Dask distributed or Ray.

    python -m venv /tmp/eng-dask && /tmp/eng-dask/bin/pip install distributed==2026.11.0
    /tmp/eng-dask/bin/python benchmarks/engine_startup.py dask
    python -m venv /tmp/eng-ray && /tmp/eng-ray/bin/pip install ray==2.61.0
    /tmp/eng-ray/bin/python benchmarks/engine_startup.py ray

The measurements behind the choice of distributed engine (README, "The comparison at
scale"). Run each engine in its own fresh venv, so that the install size
(``du -sm <venv>/lib/python3.11/site-packages``) and time are the engine's own. Reports the
import time, the time to a cluster of two single-threaded worker processes that has run its
first task, the time of 200 tiny tasks, and the resident memory of every process involved
(the driver included), read from ``/proc``.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Iterable


def _children() -> dict[int, list[int]]:
    kids: dict[int, list[int]] = {}
    for p in os.listdir("/proc"):
        if p.isdigit():
            try:
                with open(f"/proc/{p}/stat") as f:
                    ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            except OSError:
                continue
            kids.setdefault(ppid, []).append(int(p))
    return kids


def resident_mb(roots: Iterable[int]) -> tuple[float, int]:
    """Total resident memory (MB) of ``roots`` and their descendants, and their count."""
    kids, seen, todo = _children(), set(), list(roots)
    while todo:
        q = todo.pop()
        if q not in seen:
            seen.add(q)
            todo += kids.get(q, [])
    total_kb = 0
    for q in seen:
        try:
            with open(f"/proc/{q}/status") as f:
                total_kb += sum(int(line.split()[1]) for line in f if line.startswith("VmRSS"))
        except OSError:
            continue
    return total_kb / 1024, len(seen)


def square(x: int) -> int:
    """The task."""
    return x * x


def main(engine: str) -> None:
    """Measure one engine and print one line."""
    t0 = time.perf_counter()
    if engine == "dask":
        from distributed import Client, LocalCluster

        t_import = time.perf_counter() - t0
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
        assert client.submit(square, 3).result() == 9
        t_up = time.perf_counter() - t0
        mem = resident_mb([os.getpid()])
        t1 = time.perf_counter()
        total = sum(client.gather(client.map(square, range(200))))
        t_tasks = time.perf_counter() - t1
        client.close()
        cluster.close()
    elif engine == "ray":
        import ray

        t_import = time.perf_counter() - t0
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
        remote = ray.remote(square)
        assert ray.get(remote.remote(3)) == 9
        t_up = time.perf_counter() - t0
        # ray's daemons are not the driver's children: every process named after ray
        pids = []
        for p in os.listdir("/proc"):
            if p.isdigit():
                try:
                    with open(f"/proc/{p}/cmdline", "rb") as f:
                        if b"ray" in f.read():
                            pids.append(int(p))
                except OSError:
                    continue
        mem = resident_mb([*pids, os.getpid()])
        t1 = time.perf_counter()
        total = sum(ray.get([remote.remote(i) for i in range(200)]))
        t_tasks = time.perf_counter() - t1
        ray.shutdown()
    else:
        raise SystemExit(f"engine must be 'dask' or 'ray', got {engine!r}")
    assert total == sum(i * i for i in range(200))
    print(f"{engine}: import {t_import:.2f} s, cluster up and first task {t_up:.2f} s, "
          f"200 tasks {t_tasks:.2f} s, memory {mem[0]:.0f} MB in {mem[1]} processes")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "dask")
