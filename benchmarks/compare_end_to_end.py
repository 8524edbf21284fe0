"""``hypergym compare`` end to end, batched against per-episode, as ratios in one process.

    MPLBACKEND=Agg python benchmarks/compare_end_to_end.py [--episodes 20]

Runs :func:`controllers.compare.runner.run_comparison` on a slice of ``--all``
(:data:`SCENARIOS`: both entries, clean and disturbed, and a lateral and a longitudinal
circle, one of them disturbed), for the designed controllers and then for the learned ones,
each into an empty folder, so that every design, flight, metric and cache write is timed as a
user's run pays it:

* ``per_episode``: one episode at a time through the scalar env (``--per-episode``), serial;
* ``batched``: the default, every controller of a scenario through one vector env, serial;
* ``processes``: the default on a pool of ``--workers`` local processes
  (``--executor processes``), whose start-up, imports and nominals (each worker computes the
  nominals of its scenarios) are inside its time.

The serial paths share this process's nominals and imports, so both are done first and timed
apart: the nominals of the scenarios, and the imports of torch, stable-baselines3 and
``torch._dynamo`` (which the first policy load imports, through the optimizer that SB3's
``load`` builds): the first learned run would otherwise pay them alone; and numba's one-time
set-up with the compiled kernels' loads (:func:`_warm`), which the first timed path would
otherwise pay alone. The pool's workers pay all of these inside its time. The ratios are given
both ways: ``speedup`` of the flights alone (the serial paths' times without the nominals)
and ``speedup_cold``, every path with the nominals as a fresh ``hypergym compare`` pays
them (a serial path's time plus the nominals' ``nominal_s``; the pool computes its own, each
one once: :mod:`controllers.compare.nominals`). Checks that every path gives the same
``results.json`` (wall times apart) and writes ``benchmarks/results/compare_end_to_end.json``.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path
from typing import Any

from _timing import write_results

SCENARIOS = ("shuttle", "shuttle-disturbed", "mc-lat-r0.5", "mc-long-r0.5-disturbed")
DESIGNED = ("tv-lqr", "gms", "gms-order0", "frozen-8", "frozen-4-nearest", "open-loop")
LEARNED = ("ppo", "ppo-residual")


def _strip(results: dict[str, Any]) -> dict[str, Any]:
    """The results without what differs between two runs of the same work (wall times)."""
    out = json.loads(json.dumps(results))
    out["meta"].pop("wall_time_s", None)
    return out


def _warm() -> float:
    """Pay numba's one-time set-up and the compiled kernels' loads once, before any timing.

    The first compiled call of a process sets numba up (about 0.35 s) and each kernel's first
    call loads it from the cache: whichever path ran first would pay that alone (the batched
    one; the per-episode runner calls the Riccati and tanh kernels too). A short comparison of
    both kinds of controller on the 100x-compressed Shuttle, clean and disturbed, one episode,
    on both paths. Returns its wall time (s).
    """
    from controllers.compare import Scenario
    from controllers.compare.runner import run_comparison
    from controllers.compare.scenarios import DISTURBED

    tiny = [Scenario("shuttle-x100", "shuttle", compression=100.0),
            Scenario("shuttle-x100-disturbed", "shuttle", compression=100.0,
                     env_kwargs=DISTURBED)]
    t0 = time.perf_counter()
    for batch in (True, False):
        with tempfile.TemporaryDirectory() as tmp:
            run_comparison(tiny, Path(tmp), episodes=1, controllers=DESIGNED + LEARNED,
                           progress=False, batch=batch)
    return time.perf_counter() - t0


def main() -> None:
    """Time both paths for each controller group; print and write the results."""
    from controllers.compare.runner import run_comparison
    from controllers.compare.scenarios import scenarios

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    main_sc, sweep = scenarios(full=True)
    by_name = {s.name: s for s in main_sc + sweep}
    chosen = [by_name[n] for n in SCENARIOS]
    t0 = time.perf_counter()
    for sc in chosen:
        sc.nominal()
    nominal_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    import torch._dynamo  # noqa: F401  (imported by the first optimizer SB3's load builds)

    import controllers.rl  # noqa: F401  (torch and stable-baselines3)

    import_s = time.perf_counter() - t0
    warm_s = _warm()
    groups: list[dict[str, Any]] = []
    for label, names in (("designed", DESIGNED), ("learned", LEARNED)):
        timing: dict[str, float] = {}
        found: dict[str, Any] = {}
        paths: tuple[tuple[str, dict[str, Any]], ...] = (
            ("batched", {}), ("processes", {"executor": "processes", "workers": args.workers}),
            ("per_episode", {"batch": False}))
        for path, kwargs in paths:
            with tempfile.TemporaryDirectory() as tmp:
                t = time.perf_counter()
                found[path] = run_comparison(chosen, Path(tmp) / "out", episodes=args.episodes,
                                             controllers=names, progress=True, **kwargs)
                timing[path] = time.perf_counter() - t
        base = timing["per_episode"]
        cold = base + nominal_s
        groups.append({"group": label, "controllers": list(names),
                       "batched_s": timing["batched"], "processes_s": timing["processes"],
                       "per_episode_s": base, "speedup": base / timing["batched"],
                       "speedup_processes": base / timing["processes"],
                       "speedup_cold": cold / (timing["batched"] + nominal_s),
                       "speedup_processes_cold": cold / timing["processes"],
                       "equal": all(_strip(found[p]) == _strip(found["per_episode"])
                                    for p in ("batched", "processes"))})
    print(f"nominals of {len(chosen)} scenarios: {nominal_s:.1f} s, imports of torch, "
          f"stable-baselines3 and torch._dynamo: {import_s:.1f} s, the compiled kernels' "
          f"set-up (a warm-up comparison): {warm_s:.1f} s (once per process)")
    for g in groups:
        print(f"{g['group']} ({', '.join(g['controllers'])}): per-episode "
              f"{g['per_episode_s']:.1f} s, batched {g['batched_s']:.1f} s "
              f"({g['speedup']:.2f}x), {args.workers} processes {g['processes_s']:.1f} s "
              f"({g['speedup_processes']:.2f}x), equal {g['equal']}; with the nominals: "
              f"batched {g['speedup_cold']:.2f}x, {args.workers} processes "
              f"{g['speedup_processes_cold']:.2f}x")
    write_results(Path(__file__).parent / "results" / "compare_end_to_end.json",
                  {"episodes": args.episodes, "scenarios": list(SCENARIOS),
                   "workers": args.workers, "nominal_s": nominal_s, "import_s": import_s,
                   "warm_s": warm_s,
                   "groups": groups})


if __name__ == "__main__":  # the process pool spawns: the guard is needed
    main()
