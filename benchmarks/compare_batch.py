"""Batched against per-episode Monte Carlo in the comparison, as a ratio in one process.

    python benchmarks/compare_batch.py [--episodes 20]

For a few (scenario, controller) pairs of ``hypergym compare --all`` (full-length episodes,
about 11,000 steps), flies ``--episodes`` seeds one episode at a time through the scalar env
(:func:`controllers.compare.runner.fly_episode`, the per-episode runner) and as one batch
through the native vector env (:func:`controllers.compare.batch.fly_batch`), checks that the
records are equal, and writes the wall times and their ratio to
``benchmarks/results/compare_batch.json``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import numpy as np
from _timing import write_results
from tqdm import tqdm

from controllers.compare import Scenario
from controllers.compare.batch import fly_batch
from controllers.compare.runner import fly_episode
from controllers.compare.scenarios import DISTURBED, MC_DISTURBED, build_controllers

CASES = (
    (Scenario("shuttle", "shuttle"), ("tv-lqr", "gms", "ppo")),
    (Scenario("shuttle-disturbed", "shuttle", env_kwargs=DISTURBED), ("tv-lqr", "gms")),
    (Scenario("mc-lat-r0.5-eps0.0001", "minor-circle", loop="lat", r_bar=0.5, eps=1e-4),
     ("tv-lqr", "gms", "ppo")),
    (Scenario("mc-lat-r0.5-disturbed", "minor-circle", loop="lat", r_bar=0.5, eps=1e-3,
              env_kwargs=MC_DISTURBED), ("tv-lqr", "gms")),
)


def main() -> None:
    """Time every case, print the table and write the JSON results."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=20, help="seeds per case")
    args = parser.parse_args()
    seeds = list(range(args.episodes))
    rows: list[dict[str, Any]] = []
    work = [(sc, name) for sc, names in CASES for name in names]
    for sc, name in tqdm(work, desc="cases"):
        env, venv = sc.make_env(), sc.make_vec_env(len(seeds))
        (scalar,), _ = build_controllers(sc, env, (name,))
        (batched,), _ = build_controllers(sc, venv, (name,))
        t0 = time.perf_counter()
        one = [fly_episode(env, scalar, s) for s in seeds]
        t1 = time.perf_counter()
        many = fly_batch(venv, batched, seeds)
        t2 = time.perf_counter()
        same = all(np.array_equal(a.x, b.x) and a.cost == b.cost for a, b in zip(one, many,
                                                                                  strict=True))
        rows.append({"scenario": sc.name, "controller": name, "steps": len(one[0].t) - 1,
                     "per_episode_s": t1 - t0, "batched_s": t2 - t1,
                     "speedup": (t1 - t0) / (t2 - t1), "equal": same})
        env.close()
        venv.close()
    for r in rows:
        print(f"{r['scenario']:24s} {r['controller']:8s} {r['steps']:6d} steps: per-episode "
              f"{r['per_episode_s']:6.2f} s, batched {r['batched_s']:6.2f} s, "
              f"{r['speedup']:.1f}x, equal {r['equal']}")
    total = sum(r["per_episode_s"] for r in rows) / sum(r["batched_s"] for r in rows)
    print(f"all cases: {total:.2f}x")
    write_results(Path(__file__).parent / "results" / "compare_batch.json",
                  {"episodes": args.episodes, "cases": rows, "overall_speedup": total})


if __name__ == "__main__":
    main()
