"""The RL benchmark protocol: train, evaluate and report every (family, algorithm, seed).

Run from the repository root::

    MPLBACKEND=Agg .venv/bin/python benchmarks/rl_protocol.py            # the whole sweep
    MPLBACKEND=Agg .venv/bin/python benchmarks/rl_protocol.py --report   # the table only

Resumable run by run (:mod:`controllers.rl.protocol`): a finished training or evaluation is
never redone, so the sweep can be stopped at any time and continued later, across sessions.
Runs go two at a time on a 2-core machine (``--workers``), each in its own process with one
torch thread: a local process pool by default, or Dask distributed (``--executor dask``: a
local cluster, or the running one at ``--address``, whose workers must share ``--out``;
:mod:`controllers.rl.sweep`). The results (``results.md``, ``curves-<family>.png``, each
run's ``run.json``, ``eval.json`` and ``policy.zip``) go to ``benchmarks/results/rl`` (``--out``).
"""

from __future__ import annotations

import os

# One thread per run: the runs go side by side on the cores, and idle OpenBLAS workers of one
# run spinning beside another run's stall its small matrix exponentials many-fold. Set before
# numpy is imported, and inherited by the spawned runs.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
from pathlib import Path  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results" / "rl"


def main(argv: list[str] | None = None) -> None:
    """Parse the arguments, run the missing runs, print the report."""
    from controllers.engine import EXECUTORS
    from controllers.rl.protocol import SEEDS, plan, report, report_ood
    from controllers.rl.sweep import jobs_for, run_sweep
    from controllers.rl.tasks import FAMILIES, HOLDOUT_FAMILIES, RESIDUAL_FAMILIES

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument("--families", nargs="+", default=list(FAMILIES),
                    choices=FAMILIES + HOLDOUT_FAMILIES + RESIDUAL_FAMILIES,
                    help="default: the benchmark's families (the held-out-circle splits and "
                         "the residual-only families on request)")
    ap.add_argument("--algos", nargs="+", default=list(SEEDS), choices=list(SEEDS))
    ap.add_argument("--seeds", type=int, default=None,
                    help="training seeds per algorithm (default: 5 PPO, 2 SAC, 2 TD3)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--executor", choices=EXECUTORS, default="processes",
                    help="where the runs go (default: %(default)s)")
    ap.add_argument("--address", default=None,
                    help="scheduler of a running Dask cluster (implies --executor dask)")
    ap.add_argument("--timesteps", type=int, default=None,
                    help="budget per run in place of the hyperparameter files' (a quick look)")
    ap.add_argument("--curriculum", action="store_true",
                    help="train in the families' curriculum stages (clean first); use its own "
                         "--out")
    ap.add_argument("--report", action="store_true", help="only gather the finished runs")
    ap.add_argument("--ood", action="store_true",
                    help="evaluate the finished runs out of distribution, then report")
    args = ap.parse_args(argv)
    if args.workers < 1:
        ap.error(f"--workers must be >= 1, got {args.workers}")
    seeds = {a: (args.seeds if args.seeds is not None else SEEDS[a]) for a in args.algos}
    if not args.report:
        jobs = jobs_for(args.out, plan(args.families, seeds), timesteps=args.timesteps,
                        curriculum=args.curriculum, ood=args.ood)
        statuses = run_sweep(jobs, executor="dask" if args.address else args.executor,
                             workers=args.workers, address=args.address)
        failed = [s for s in statuses if "FAILED" in s]
        if failed:
            # the tables leave out a run without results, so rewriting them now would drop
            # its rows silently; --report writes them from what is finished
            raise SystemExit(f"{len(failed)} of {len(statuses)} runs failed; the tables were "
                             "not rewritten (--report writes them from the finished runs):\n"
                             + "\n".join(failed))
    print(report(args.out))
    if args.ood:
        print(report_ood(args.out))


if __name__ == "__main__":
    main()
