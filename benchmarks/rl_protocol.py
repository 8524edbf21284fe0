"""The RL benchmark protocol: train, evaluate and report every (family, algorithm, seed).

Run from the repository root::

    MPLBACKEND=Agg .venv/bin/python benchmarks/rl_protocol.py            # the whole sweep
    MPLBACKEND=Agg .venv/bin/python benchmarks/rl_protocol.py --report   # the table only

Resumable run by run (:mod:`controllers.rl.protocol`): a finished training or evaluation is
never redone, so the sweep can be stopped at any time and continued later, across sessions.
Runs go two at a time on a 2-core machine (``--workers``), each in its own process with one
torch thread. The results (``results.md``, ``curves-<family>.png``, each run's ``run.json``,
``eval.json`` and ``policy.zip``) go to ``benchmarks/results/rl`` (``--out``).
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import sys
from pathlib import Path

from tqdm import tqdm

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results" / "rl"


def main(argv: list[str] | None = None) -> None:
    """Parse the arguments, run the missing runs, print the report."""
    from controllers.rl.protocol import SEEDS, plan, report, run_one
    from controllers.rl.tasks import FAMILIES

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument("--families", nargs="+", default=list(FAMILIES), choices=FAMILIES)
    ap.add_argument("--algos", nargs="+", default=list(SEEDS), choices=list(SEEDS))
    ap.add_argument("--seeds", type=int, default=None,
                    help="training seeds per algorithm (default: 5 PPO, 2 SAC, 2 TD3)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--timesteps", type=int, default=None,
                    help="budget per run in place of the hyperparameter files' (a quick look)")
    ap.add_argument("--report", action="store_true", help="only gather the finished runs")
    args = ap.parse_args(argv)
    if args.workers < 1:
        ap.error(f"--workers must be >= 1, got {args.workers}")
    seeds = {a: (args.seeds if args.seeds is not None else SEEDS[a]) for a in args.algos}
    if not args.report:
        runs = plan(args.families, seeds)
        with cf.ProcessPoolExecutor(args.workers, max_tasks_per_child=1) as pool, \
                tqdm(total=len(runs), desc="runs", unit="run") as bar:
            futures = {pool.submit(run_one, args.out, f, a, s, timesteps=args.timesteps): (f, a, s)
                       for f, a, s in runs}
            for fut in cf.as_completed(futures):
                try:
                    tqdm.write(fut.result())
                except Exception as exc:  # one failed run does not stop the sweep
                    f, a, s = futures[fut]
                    tqdm.write(f"{f} {a} seed {s}: FAILED ({type(exc).__name__}: {exc})")
                bar.update(1)
    print(report(args.out))


if __name__ == "__main__":
    sys.exit(main())
