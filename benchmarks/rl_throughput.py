"""Throughput of SB3 training on hypergym: DummyVecEnv of scalar envs against NativeVecEnv.

Run from the repository root (``MPLBACKEND=Agg .venv/bin/python benchmarks/rl_throughput.py``).
In one process it measures, on ``hypergym/ReentryPitch-v0`` with task windows
(``window=(0.0, 1000.0, 30.0)``: 300-step episodes from random starts),

* training: SB3 PPO (``MlpPolicy``, default hyperparameters except ``n_steps=256``; 8 envs,
  ``device="cpu"``) learning for 20,480 env steps (ten rollouts of 2,048) through (a)
  ``DummyVecEnv([lambda: gym.make(id, **kw)] * 8)`` (the reference NativeVecEnv equals bit for
  bit; no ``Monitor``) and (b) :class:`controllers.rl.NativeVecEnv`; env steps per second of
  ``model.learn`` (rollouts and gradient steps), timed alternately, median of the repeats. With
  the same seeds both see the same data, so they end with the same policy (checked);
* raw stepping: random actions (drawn before the timed loop), no learning, at 8 and 64 envs.

Torch runs on one thread (the machine is shared; it also makes both runs deterministic). Results
go to ``benchmarks/results/rl_throughput.json``.
"""

from __future__ import annotations

import json
import platform
import statistics
import subprocess
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import stable_baselines3
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv

import hypergym  # noqa: F401
from controllers.rl import make_vec_env

ID = "hypergym/ReentryPitch-v0"
ENV_KWARGS: dict[str, Any] = {"window": (0.0, 1000.0, 30.0)}
N_ENVS = 8
N_STEPS = 256
TIMESTEPS = 20_000
LEARN_REPEATS = 3
RAW_ENVS = (8, 64)
RAW_STEPS = 40_000  # env steps per raw-stepping timing
RAW_REPEATS = 5
SEED = 0
RESULTS = Path(__file__).resolve().parent / "results" / "rl_throughput.json"


def dummy(n: int) -> VecEnv:
    """(a) DummyVecEnv of ``n`` scalar envs, seeded for its first reset."""
    venv = DummyVecEnv([lambda: gym.make(ID, **ENV_KWARGS) for _ in range(n)])
    venv.seed(SEED)
    return venv


def native(n: int) -> VecEnv:
    """(b) NativeVecEnv of ``n`` sub-environments, seeded for its first reset."""
    return make_vec_env(ID, n, seed=SEED, env_kwargs=ENV_KWARGS)


def learn(make: Any) -> tuple[float, int, list[np.ndarray]]:
    """Wall time (s) and steps of ``PPO.learn``, and the learnt parameters."""
    model = PPO("MlpPolicy", make(N_ENVS), n_steps=N_STEPS, seed=SEED, device="cpu")
    t0 = time.perf_counter()
    model.learn(TIMESTEPS)
    elapsed = time.perf_counter() - t0
    params = [p.detach().numpy().copy() for p in model.policy.parameters()]
    return elapsed, model.num_timesteps, params


def raw(venv: VecEnv, n_steps: int) -> float:
    """Env steps per second of random-action steps (SB3 autoresets included)."""
    venv.reset()
    rng = np.random.default_rng(SEED)
    shape = venv.action_space.shape
    assert shape is not None
    m = shape[0]
    actions = rng.uniform(-1.0, 1.0, size=(n_steps, venv.num_envs, m)).astype(np.float32)
    t0 = time.perf_counter()
    for a in actions:
        venv.step(a)
    return n_steps * venv.num_envs / (time.perf_counter() - t0)


def commit() -> str:
    """The repository's commit (and whether the work tree has changes)."""
    root = Path(__file__).resolve().parent.parent
    try:
        sha = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"],
                             capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain"],
                               capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return sha + ("+changes" if dirty else "")


def main() -> None:
    torch.set_num_threads(1)
    makers = {"dummy": dummy, "native": native}

    # training, alternately (a warm-up run of each first: process-wide caches, torch)
    runs: dict[str, list[float]] = {k: [] for k in makers}
    params: dict[str, list[np.ndarray]] = {}
    steps = 0
    for make in makers.values():
        model = PPO("MlpPolicy", make(N_ENVS), n_steps=N_STEPS, seed=SEED, device="cpu")
        model.learn(N_STEPS * N_ENVS)
    ratios = []
    for _ in range(LEARN_REPEATS):
        for name, make in makers.items():
            elapsed, steps, params[name] = learn(make)
            runs[name].append(steps / elapsed)
        ratios.append(runs["native"][-1] / runs["dummy"][-1])
    same_policy = all(np.array_equal(a, b)
                      for a, b in zip(params["dummy"], params["native"], strict=True))
    training = {name: {"steps_per_s": statistics.median(r), "runs": r}
                for name, r in runs.items()}
    training["ratio"] = statistics.median(ratios)  # type: ignore[assignment]

    # raw stepping
    stepping: dict[str, Any] = {}
    for n in RAW_ENVS:
        venvs = {name: make(n) for name, make in makers.items()}
        for venv in venvs.values():
            raw(venv, 200)  # warm-up
        rates: dict[str, list[float]] = {k: [] for k in venvs}
        for _ in range(RAW_REPEATS):
            for name, venv in venvs.items():
                rates[name].append(raw(venv, RAW_STEPS // n))
        stepping[str(n)] = {
            **{name: {"steps_per_s": statistics.median(r), "runs": r}
               for name, r in rates.items()},
            "ratio": statistics.median(b / a for a, b in zip(rates["dummy"], rates["native"],
                                                             strict=True)),
        }

    rows = [(f"PPO learn, n_envs={N_ENVS}, n_steps={N_STEPS}", training["dummy"]["steps_per_s"],
             training["native"]["steps_per_s"], training["ratio"])]
    rows += [(f"random actions, n_envs={n}", s["dummy"]["steps_per_s"],
              s["native"]["steps_per_s"], s["ratio"]) for n, s in stepping.items()]
    print(f"{ID}, window={ENV_KWARGS['window']}: env steps/s")
    print(f"{'':40s} {'DummyVecEnv':>12s} {'NativeVecEnv':>13s} {'ratio':>7s}")
    for label, a, b, r in rows:
        print(f"{label:40s} {a:12,.0f} {b:13,.0f} {r:7.2f}")
    print(f"identical learnt policies: {same_policy}")

    out = {
        "env_id": ID, "env_kwargs": ENV_KWARGS, "n_envs": N_ENVS, "n_steps": N_STEPS,
        "timesteps": steps, "learn_repeats": LEARN_REPEATS, "raw_steps": RAW_STEPS,
        "raw_repeats": RAW_REPEATS, "torch_threads": torch.get_num_threads(),
        "training": training, "raw_stepping": stepping, "identical_policies": same_policy,
        "commit": commit(), "python": platform.python_version(),
        "numpy": np.__version__, "gymnasium": gym.__version__,
        "stable_baselines3": stable_baselines3.__version__, "torch": torch.__version__,
        "machine": platform.machine(), "processor": platform.processor(),
    }
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(out, indent=2) + "\n")
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()
