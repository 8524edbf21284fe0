"""Episodes per second of the comparison against Dask workers on a local cluster.

    MPLBACKEND=Agg python benchmarks/compare_scaling.py [--workers 1 2] [--episodes 8]

Flies one fixed piece of ``hypergym compare`` (the six minor circles at eps = 1e-3, both
loops, with the TV-LQR, GMS and frozen-8 controllers, ``--episodes`` seeds in units of
``--chunk`` seeds) into a fresh output folder: first with the default serial executor in this
process, then on a local Dask cluster of each ``--workers`` count. Every run starts cold (the
driver's and the workers' nominal profiles are computed in the run) and is timed end to end,
the cluster's start-up included, as a user would see it; the start-up is also reported alone.
Each run's ``results.json`` is checked to equal the serial one, wall time apart. Writes
``benchmarks/results/compare_scaling.json`` and ``compare_scaling.png``.

On a machine of ``c`` cores, more than ``c`` workers only share the cores; the default runs
1 and 2 workers (this project's machines have 2 cores).
"""

from __future__ import annotations

import argparse
import json
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any

from _timing import write_results

from controllers.compare import Scenario, run_comparison
from controllers.compare.scenarios import MC_CIRCLES

RESULTS = Path(__file__).parent / "results"
CONTROLLERS = ("tv-lqr", "gms", "frozen-8")
SCENARIOS = [Scenario(f"mc-{loop}-r{r:g}", "minor-circle", loop=loop, r_bar=r, eps=1e-3)
             for loop in ("long", "lat") for r in MC_CIRCLES]


def _strip(results: dict[str, Any]) -> str:
    meta = {k: v for k, v in results["meta"].items() if k != "wall_time_s"}
    return json.dumps({**results, "meta": meta}, sort_keys=True)


def _run(out: Path, episodes: int, chunk: int, **executor: Any) -> tuple[float, dict[str, Any]]:
    if out.exists():
        shutil.rmtree(out)
    t0 = time.perf_counter()
    res = run_comparison(SCENARIOS, out, episodes=episodes, controllers=CONTROLLERS,
                         chunk=chunk, progress=False, **executor)
    return time.perf_counter() - t0, res


def _startup(workers: int) -> float:
    from controllers.engine import open_executor

    t0 = time.perf_counter()
    with open_executor("dask", workers=workers) as ex:
        ex.submit(abs, -1).result()
    return time.perf_counter() - t0


def main() -> None:
    """Time the serial run and each cluster size; print, write JSON and the figure."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--episodes", type=int, default=40)
    ap.add_argument("--chunk", type=int, default=10, help="seeds per work unit")
    args = ap.parse_args()
    episodes_total = len(SCENARIOS) * len(CONTROLLERS) * args.episodes
    rows: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory() as tmp:
        serial_s, serial = _run(Path(tmp) / "serial", args.episodes, args.chunk)
        rows.append({"executor": "serial", "workers": 1, "wall_s": serial_s,
                     "episodes_per_s": episodes_total / serial_s, "equal": True})
        print(f"serial: {serial_s:.1f} s, {episodes_total / serial_s:.2f} episodes/s")
        for w in args.workers:
            start = _startup(w)
            wall, res = _run(Path(tmp) / f"dask{w}", args.episodes, args.chunk,
                             executor="dask", workers=w)
            same = _strip(res) == _strip(serial)
            rows.append({"executor": "dask", "workers": w, "wall_s": wall,
                         "startup_s": start, "episodes_per_s": episodes_total / wall,
                         "equal": same})
            print(f"dask, {w} worker(s): {wall:.1f} s ({start:.1f} s of it to start the "
                  f"cluster), {episodes_total / wall:.2f} episodes/s, "
                  f"{serial_s / wall:.2f}x serial, results equal: {same}")
    write_results(RESULTS / "compare_scaling.json", {
        "scenarios": [s.name for s in SCENARIOS], "controllers": list(CONTROLLERS),
        "episodes_per_pair": args.episodes, "chunk": args.chunk,
        "episodes": episodes_total, "runs": rows})
    _figure(rows)


def _figure(rows: list[dict[str, Any]]) -> None:
    from controllers.figures import pyplot, save_figure

    fig, ax = pyplot().subplots(figsize=(5.0, 3.6))
    dask = [r for r in rows if r["executor"] == "dask"]
    base = rows[0]["episodes_per_s"]
    w = [r["workers"] for r in dask]
    ax.plot(w, [r["episodes_per_s"] for r in dask], "o-", label="Dask local cluster")
    ax.plot(w, [base * k for k in w], "k:", label="serial x workers (ideal)")
    ax.axhline(base, color="0.5", lw=1, label="serial, in process")
    ax.set_xlabel("workers")
    ax.set_ylabel("episodes per second")
    ax.set_xticks(w)
    ax.set_title("hypergym compare: 6 minor circles x 3 controllers", fontsize=9)
    ax.legend(fontsize=8)
    save_figure(fig, RESULTS / "compare_scaling.png")


if __name__ == "__main__":
    main()
