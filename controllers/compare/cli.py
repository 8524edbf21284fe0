"""``hypergym compare``: the controller comparison, registered as a ``hypergym`` plugin.

``hypergym`` never imports ``controllers``; this module is found through the
``hypergym.commands`` entry point group (see ``pyproject.toml``).
"""

from __future__ import annotations

import argparse
from fnmatch import fnmatch
from typing import Any

__all__ = ["register"]


def _run(args: argparse.Namespace) -> int:
    from controllers.compare.registry import REGISTRY
    from controllers.compare.report import write_report
    from controllers.compare.runner import run_comparison
    from controllers.compare.scenarios import scenarios

    names = tuple(args.controllers.split(",")) if args.controllers else tuple(REGISTRY)
    unknown = sorted(set(names) - set(REGISTRY))
    if unknown:
        raise ValueError(f"unknown controller(s) {unknown}; known: {list(REGISTRY)}")
    main, sweep = scenarios(full=args.all)
    if args.no_sweep:
        sweep = []
    if args.only:
        patterns = args.only.split(",")
        main = [s for s in main if any(fnmatch(s.name, p) for p in patterns)]
        sweep = [s for s in sweep if any(fnmatch(s.name, p) for p in patterns)]
        if not main and not sweep:
            raise ValueError(f"--only {args.only!r} matches no scenario")
    episodes = args.episodes if args.episodes is not None else (20 if args.all else 5)
    if args.executor is None:
        args.executor = "dask" if args.address else "serial"
    results = run_comparison(main + sweep, args.output, episodes=episodes, controllers=names,
                             progress=not args.quiet, batch=not args.per_episode,
                             executor=args.executor, workers=args.workers,
                             address=args.address, chunk=args.chunk,
                             group=not args.ungrouped)
    path = write_report(results, args.output, [s.name for s in main], [s.name for s in sweep])
    print(path.read_text().split("## Figures")[0])
    print(f"report: {path}\nresults: {args.output}/results.json")
    return 0


def register(sub: Any) -> None:
    """Add the ``compare`` subcommand to the ``hypergym`` parser's subparsers."""
    p = sub.add_parser(
        "compare", help="compare GMS, frozen-scheduled, LQR and learned controllers",
        description="Fly every controller on every scenario over Monte Carlo seeds and write "
                    "results.json and report.md into --output. Resumes from the episodes "
                    "already in --output.")
    p.add_argument("--output", default="reports/compare", help="output folder "
                   "(default: %(default)s)")
    p.add_argument("--all", action="store_true",
                   help="every scenario, the whole eps sweep, 20 episodes (default: the "
                        "representative subset, 5 episodes)")
    p.add_argument("--episodes", type=int, default=None, help="Monte Carlo episodes")
    p.add_argument("--controllers", default=None,
                   help="comma-separated subset (default: all available)")
    p.add_argument("--no-sweep", action="store_true", help="skip the variation-speed sweeps")
    p.add_argument("--only", default=None,
                   help="comma-separated shell patterns of scenario names, e.g. 'mc-lat-*' "
                        "(default: every scenario of the run)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--per-episode", action="store_true",
                   help="fly one episode at a time through the scalar env instead of each "
                        "controller's seeds as one batch through the vector env (the same "
                        "results, bit for bit; slower)")
    p.add_argument("--ungrouped", action="store_true",
                   help="send each controller's seeds as a job of its own, through its own "
                        "vector env, instead of every controller of a scenario through one "
                        "(the same results, bit for bit; more, smaller jobs for a cluster)")
    p.add_argument("--executor", choices=("serial", "processes", "dask"), default=None,
                   help="where the work units (one controller, one scenario, a batch of "
                        "seeds) run: in this process (serial, the default), a pool of local "
                        "processes, or Dask distributed: a local cluster, or the running one "
                        "at --address; the results are the same bit for bit")
    p.add_argument("--workers", type=int, default=None,
                   help="worker processes of a local pool or cluster (default: the cores)")
    p.add_argument("--address", default=None,
                   help="scheduler of a running Dask cluster to join, e.g. tcp://host:8786 "
                        "(implies --executor dask)")
    p.add_argument("--chunk", type=int, default=None,
                   help="seeds per work unit (default: all the episodes of a scenario and "
                        "controller in one unit)")
    p.set_defaults(func=_run)
