"""Train one policy of the RL protocol, or publish a finished run for the comparison.

    python scripts/train.py --family reentry_pitch --algo ppo --seed 0
    python scripts/train.py --publish --family reentry_pitch --algo ppo --seed 0

Training is :func:`controllers.rl.train.train_run` (task windows, fixed normalisation, the
zero-offset policy, ``hyperparams/<algo>.yml``, a progress bar and TensorBoard logs under
``OUT/tensorboard``), then the full-episode evaluation; both are skipped if already done.
``--publish`` copies the run into ``policies/<algo>_<family>/``, where ``hypergym compare``
finds its learned rows. The whole sweep is ``benchmarks/rl_protocol.py``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from controllers.compare.scenarios import POLICY_DIR
from controllers.rl.protocol import publish, run_one
from controllers.rl.tasks import FAMILIES
from controllers.rl.train import ALGORITHMS

OUT = Path(__file__).resolve().parents[1] / "benchmarks" / "results" / "rl"


def main() -> None:
    """Parse the arguments and train (or publish) one run."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--family", choices=FAMILIES, required=True)
    parser.add_argument("--algo", choices=ALGORITHMS, required=True)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=OUT, help="root folder of the sweep")
    parser.add_argument("--timesteps", type=int, default=None,
                        help="budget in place of the hyperparameter file's (a quick look)")
    parser.add_argument("--publish", action="store_true",
                        help=f"copy the finished run into {POLICY_DIR}")
    args = parser.parse_args()
    if args.publish:
        print(publish(args.out, POLICY_DIR, args.family, args.algo, args.seed))
    else:
        print(run_one(args.out, args.family, args.algo, args.seed, timesteps=args.timesteps,
                      progress_bar=True))


if __name__ == "__main__":
    main()
