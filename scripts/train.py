"""Train the learned policies the comparison uses.

    python scripts/train.py --algo ppo --timesteps 300000 --seed 0 --out policies/ppo_reentry_pitch
    python scripts/train.py --algo sac --timesteps 60000 --seed 0 --out policies/sac_reentry_pitch

Writes ``OUT.zip``, ``OUT.vecnormalize.pkl`` and ``OUT.json`` (budget and wall time) via
:func:`controllers.learned.train`, with a progress bar.
"""

from __future__ import annotations

import argparse
import json

from controllers.learned import ALGORITHMS, train


def main() -> None:
    parser = argparse.ArgumentParser(description="Train a PPO or SAC policy on ReentryPitch-v0")
    parser.add_argument("--algo", choices=ALGORITHMS, required=True)
    parser.add_argument("--timesteps", type=int, required=True, help="training budget (steps)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", required=True, help="output stem, e.g. policies/ppo")
    parser.add_argument("--n-envs", type=int, default=4, help="parallel envs (PPO)")
    args = parser.parse_args()
    meta = train(args.algo, args.out, timesteps=args.timesteps, seed=args.seed,
                 n_envs=args.n_envs)
    print(json.dumps({k: meta[k] for k in ("algo", "timesteps", "seed", "wall_time_s")}))


if __name__ == "__main__":
    main()
