"""What the README's shortest training examples give, on the comparison's Shuttle entry.

Run from the repository root (``MPLBACKEND=Agg .venv/bin/python benchmarks/rl_readme_example.py``).
It trains, with one torch thread,

* ``old``: the five-line example of earlier READMEs, PPO's defaults on full episodes with
  disturbances on and no normalisation (200,000 steps);
* ``new``: the README's example now, PPO with the zero-offset policy on the re-entry family's
  task windows and fixed normalisation (100,000 steps);

and flies each on the full clean Shuttle entry (the comparison's ``shuttle`` scenario, seeds
0-19), with the open loop and the TV-LQR on the same seeds. It prints the cost over the
TV-LQR's (median over the 20 episodes) and the open loop's over each, and writes
``benchmarks/results/rl_readme_example.json``.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import numpy as np

RESULTS = Path(__file__).resolve().parent / "results" / "rl_readme_example.json"


class _Predict:
    """A Controller over SB3's ``predict`` on raw observations (the old example's policy)."""

    name = "old"

    def __init__(self, model: Any) -> None:
        self.model = model

    def reset(self, profile: Any = None, seed: int | None = None) -> None:
        """Nothing to reset."""

    def act(self, obs: Any, t: float) -> Any:
        """The deterministic action."""
        return self.model.predict(obs, deterministic=True)[0]


def main() -> dict[str, Any]:
    """Train both examples, evaluate, print and write the results."""
    import gymnasium as gym
    import torch
    from stable_baselines3 import PPO

    import hypergym  # noqa: F401
    from controllers.policies import ZeroControl
    from controllers.protocol import Controller
    from controllers.rl import NumpyActor, ZeroOffsetPPOPolicy, evaluate, family, training_env

    torch.set_num_threads(1)
    fam = family("reentry_pitch")
    scenarios = fam.scenarios("clean")
    seeds = tuple(range(20))
    out: dict[str, Any] = {"scenario": "shuttle", "seeds": list(seeds)}

    t0 = time.perf_counter()
    env = gym.make("hypergym/ReentryPitch-v0", turbulence="severe", randomize=True)
    old = PPO("MlpPolicy", env, seed=0, device="cpu").learn(200_000)
    out["old_train_s"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    venv = training_env("reentry_pitch", n_envs=8, seed=0)  # task windows, fixed normalisation
    new = PPO(ZeroOffsetPPOPolicy, venv, policy_kwargs={"n_states": 2}, seed=0,
              device="cpu").learn(100_000)
    out["new_train_s"] = time.perf_counter() - t0

    ctrls: dict[str, Controller] = {
        "old": _Predict(old), "new": NumpyActor(new, venv.normalizer, "new"),
        "open-loop": ZeroControl()}
    for name, ctrl in ctrls.items():
        ev = evaluate(ctrl, scenarios, seeds)
        out[name] = {"median_ratio": float(np.median(ev.ratio)),
                     "diverged": int(ev.diverged.sum()), "cost": ev.cost.tolist()}
    ol = np.asarray(out["open-loop"]["cost"])
    for name in ("old", "new"):
        out[name]["open_loop_over_policy"] = float(np.median(ol / np.asarray(out[name]["cost"])))
    for name in ("old", "new", "open-loop"):
        r = out[name]
        extra = (f", open loop / policy {r['open_loop_over_policy']:.3g}"
                 if "open_loop_over_policy" in r else "")
        print(f"{name}: cost / TV-LQR {r['median_ratio']:.3g} (median of 20), "
              f"{r['diverged']} diverged{extra}")
    print(f"training: old {out['old_train_s']:.0f} s, new {out['new_train_s']:.0f} s")
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(out, indent=2) + "\n")
    return out


if __name__ == "__main__":
    main()
