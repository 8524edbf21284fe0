"""The hyperparameter search of the RL benchmark: an Optuna study per family and algorithm.

Run from the repository root::

    MPLBACKEND=Agg .venv/bin/python benchmarks/rl_tune.py                 # every study
    MPLBACKEND=Agg .venv/bin/python benchmarks/rl_tune.py --report        # the table only
    MPLBACKEND=Agg .venv/bin/python benchmarks/rl_tune.py --families minor_circle_lat --algos ppo

Each study (:mod:`controllers.rl.tune`) runs ``--trials`` trials of a quarter (PPO) or a third
(SAC, TD3) of the hyperparameter file's budget, trial 0 being the file's own block, scored on
the learning-curve seeds (never the evaluation seeds). Resumable trial by trial: a finished
trial is never rerun. Studies go two at a time (``--workers``), one torch and BLAS thread
each. The journals, summaries and ``results-tune.md`` go to ``benchmarks/results/rl/tune``.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # before numpy: one thread per study (see rl_protocol.py)

import argparse  # noqa: E402
import concurrent.futures as cf  # noqa: E402
import multiprocessing as mp  # noqa: E402
from pathlib import Path  # noqa: E402

from tqdm import tqdm  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results" / "rl" / "tune"


def _one(out: Path, fam: str, algo: str, n_trials: int) -> str:
    from controllers.rl.tune import tune

    s = tune(out, fam, algo, n_trials, log=lambda line: print(line, flush=True))
    best = s["best"]
    return (f"{fam} {algo}: {len(s['trials'])} trials, best "
            + ("none" if best is None else f"{best['ratio']:.3g}x (trial {best['number']})"))


def main(argv: list[str] | None = None) -> None:
    """Parse the arguments, run the missing trials, print the table."""
    from controllers.rl.tasks import FAMILIES
    from controllers.rl.train import ALGORITHMS
    from controllers.rl.tune import report

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument("--families", nargs="+", default=list(FAMILIES), choices=FAMILIES)
    ap.add_argument("--algos", nargs="+", default=["ppo", "sac", "td3"], choices=ALGORITHMS)
    ap.add_argument("--trials", type=int, default=6, help="finished trials per study")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--report", action="store_true", help="only gather the studies")
    args = ap.parse_args(argv)
    if args.trials < 1 or args.workers < 1:
        ap.error(f"--trials and --workers must be >= 1, got {args.trials}, {args.workers}")
    if not args.report:
        studies = [(f, a) for a in args.algos for f in args.families]
        spawn = mp.get_context("spawn")
        with cf.ProcessPoolExecutor(args.workers, mp_context=spawn,
                                    max_tasks_per_child=1) as pool, \
                tqdm(total=len(studies), desc="studies", unit="study") as bar:
            futures = {pool.submit(_one, args.out, f, a, args.trials): (f, a)
                       for f, a in studies}
            for fut in cf.as_completed(futures):
                try:
                    tqdm.write(fut.result())
                except Exception as exc:  # one failed study does not stop the others
                    f, a = futures[fut]
                    tqdm.write(f"{f} {a}: FAILED ({type(exc).__name__}: {exc})")
                bar.update(1)
    print(report(args.out))


if __name__ == "__main__":
    main()
