"""Train the learned policies the comparison uses.

    python scripts/train.py --algo ppo --timesteps 1500000 --out policies/ppo_reentry_pitch
    python scripts/train.py --algo sac --timesteps 150000 --out policies/sac_reentry_pitch
    python scripts/train.py --env mc-long --algo ppo --timesteps 1000000 \\
        --out policies/ppo_minor_circle_long
    python scripts/train.py --env mc-lat --algo sac --timesteps 100000 \\
        --out policies/sac_minor_circle_lat

Writes ``OUT.zip``, ``OUT.vecnormalize.pkl`` and ``OUT.json`` (budget and wall time) via
:func:`controllers.learned.train`, with a progress bar. The minor-circle policies are trained
on the three circles at once (one parallel environment per circle, cycled), with severe
turbulence and randomised parameters, at the default ``eps``; the observation's nominal bank
angle tells the circles apart.
"""

from __future__ import annotations

import argparse
import json

from controllers.learned import ALGORITHMS, TRAINING_ENV, train

ENVS = {"reentry-pitch": "hypergym/ReentryPitch-v0",
        "mc-long": "hypergym/MinorCircleLongitudinal-v0",
        "mc-lat": "hypergym/MinorCircleLateral-v0"}
CIRCLES = (1.0, 0.5, 0.1)


def main() -> None:
    parser = argparse.ArgumentParser(description="Train a PPO or SAC policy on a hypergym env")
    parser.add_argument("--algo", choices=ALGORITHMS, required=True)
    parser.add_argument("--env", choices=sorted(ENVS), default="reentry-pitch")
    parser.add_argument("--timesteps", type=int, required=True, help="training budget (steps)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", required=True, help="output stem, e.g. policies/ppo")
    parser.add_argument("--n-envs", type=int, default=4, help="parallel envs (PPO)")
    parser.add_argument("--log-std-init", type=float, default=None,
                        help="PPO's initial log std of the action noise (default -1)")
    args = parser.parse_args()
    kwargs: dict | list = dict(TRAINING_ENV)
    if args.env != "reentry-pitch":
        kwargs = [{**TRAINING_ENV, "r_bar": r} for r in CIRCLES]
    meta = train(args.algo, args.out, timesteps=args.timesteps, seed=args.seed,
                 env_id=ENVS[args.env], env_kwargs=kwargs, n_envs=args.n_envs,
                 log_std_init=args.log_std_init)
    print(json.dumps({k: meta[k] for k in ("algo", "timesteps", "seed", "wall_time_s")}))


if __name__ == "__main__":
    main()
