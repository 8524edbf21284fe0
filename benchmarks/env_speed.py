"""Steps per second of the hypergym environments against Gymnasium's Pendulum-v1 and CartPole.

Run from the repository root (``MPLBACKEND=Agg .venv/bin/python benchmarks/env_speed.py``).
In one process it measures

* single environments made with ``gym.make`` (default wrappers): ``hypergym/ReentryPitch-v0``,
  ``hypergym/MinorCircleLongitudinal-v0``, ``hypergym/MinorCircleLateral-v0`` and the coupled
  ``hypergym/MinorCircle-v0`` (defaults, and with randomisation, turbulence and sensor noise)
  against ``Pendulum-v1``;
* native vector environments at ``N = 1024`` made with
  ``gym.make_vec(..., vectorization_mode="vector_entry_point")``: ReentryPitch and
  MinorCircleLateral (defaults) against Gymnasium's ``CartPoleVectorEnv``;
* the one-off cost of the transition table (11,100 steps) against ``scipy.linalg.expm`` on the
  stacked 6x6 augmented matrices.

Actions are random, drawn from the action space (seeded) before the timed loop, so the loop
times ``step`` (and the resets it needs) only; every env takes the same number of steps. Each
figure is the median of several repeats timed with ``time.perf_counter``; the competing envs
are timed alternately within each repeat so that machine load affects both alike, and the
ratio is the median of the per-repeat ratios. Results go to ``benchmarks/results/env_speed.json``.
"""

from __future__ import annotations

import gc
import platform
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import scipy
from _timing import write_results
from scipy.linalg import expm

import hypergym
from hypergym.envs.reentry_pitch import default_profile
from hypergym.models.discretize import EpisodeGrid, zoh
from hypergym.models.pitch_plant import continuous_coefficients, pitch_plant

ID = "hypergym/ReentryPitch-v0"
N_SINGLE = 20_000
N_VECTOR_STEPS = 300
NUM_ENVS = 1024
REPEATS = 7
GC_OFF = "--gc-off" in sys.argv[1:]
"""``--gc-off``: the cyclic garbage collector off during the single envs' timed loops, as
``timeit`` does (its passes land in some repeats and not others); results then go to
``env_speed-gc-off.json``."""
RESULTS = Path(__file__).resolve().parent / "results" / (
    "env_speed-gc-off.json" if GC_OFF else "env_speed.json")


def time_single(env: gym.Env, n: int) -> float:
    """Steps per second of ``n`` random-action steps (resetting at episode ends)."""
    env.reset(seed=0)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(n)]
    if GC_OFF:
        gc.disable()
    t0 = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    rate = n / (time.perf_counter() - t0)
    if GC_OFF:
        gc.enable()
    return rate


def time_vector(envs: Any, n: int) -> float:
    """Environment steps per second of ``n`` batched random-action steps."""
    envs.reset(seed=0)
    envs.action_space.seed(0)
    actions = [envs.action_space.sample() for _ in range(n)]
    t0 = time.perf_counter()
    for a in actions:
        envs.step(a)
    return n * envs.num_envs / (time.perf_counter() - t0)


def compare(make_a: Any, make_b: Any, timer: Any, n: int) -> dict[str, float]:
    """Alternate timings of two envs; medians of rates and of the per-repeat ratio."""
    a, b = make_a(), make_b()
    timer(a, min(n, 2000))  # warm up caches and code paths
    timer(b, min(n, 2000))
    ra, rb = [], []
    for _ in range(REPEATS):
        ra.append(timer(a, n))
        rb.append(timer(b, n))
    return {"rate": statistics.median(ra), "baseline_rate": statistics.median(rb),
            "ratio": statistics.median(x / y for x, y in zip(ra, rb, strict=True))}


def table_cost() -> dict[str, float]:
    """Seconds to build one transition table: hypergym's ZOH vs stacked scipy expm."""
    profile = default_profile()
    plant = pitch_plant(profile, EpisodeGrid.span(220.77, float(profile.t[-1]), 0.1))
    n_steps = plant.grid.n_steps
    scales = (1.0,) * 6
    ours = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        A, B, E = plant.system(np.arange(n_steps), scales, True)
        zoh(A, np.concatenate([B, E], axis=-1), 0.1)
        ours.append(time.perf_counter() - t0)
    Z, Ma, Mq, Md, Maero, Mqg, lt = continuous_coefficients(plant.parts, scales)
    M = np.zeros((n_steps, 6, 6))
    M[:, 0, 0], M[:, 0, 1], M[:, 1, 0], M[:, 1, 1] = -Z, 1.0, Ma, Mq
    M[:, 1, 2], M[:, 0, 3], M[:, 0, 4], M[:, 1, 4], M[:, 1, 5] = Md, lt, -Z, Maero, Mqg
    sp = []
    for _ in range(3):
        t0 = time.perf_counter()
        expm(0.1 * M)
        sp.append(time.perf_counter() - t0)
    return {"steps": n_steps, "hypergym_zoh_s": statistics.median(ours),
            "scipy_expm_stacked_s": statistics.median(sp)}


def main() -> dict[str, Any]:
    """Run every measurement, print the table and write the JSON results."""
    default_profile()
    results: dict[str, Any] = {
        "python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
        "gymnasium": gym.__version__, "hypergym": hypergym.__version__,
        "machine": platform.machine(), "repeats": REPEATS,
        "single_steps": N_SINGLE, "vector_steps": N_VECTOR_STEPS, "num_envs": NUM_ENVS,
    }
    single = {
        "ReentryPitch-v0 (defaults)": {},
        "ReentryPitch-v0 (randomize)": {"randomize": True},
        "ReentryPitch-v0 (randomize, severe turbulence, sensor noise)":
            {"randomize": True, "turbulence": "severe", "sensor_noise": 1e-3},
    }
    noisy = {"randomize": True, "turbulence": "severe", "sensor_noise": 1e-3}
    for mc in ("MinorCircleLongitudinal-v0", "MinorCircleLateral-v0", "MinorCircle-v0"):
        single[f"{mc} (defaults)"] = {}
        single[f"{mc} (randomize, severe turbulence, sensor noise)"] = noisy
    rows = []
    for name, kw in single.items():
        env_id = "hypergym/" + name.split(" ")[0]
        r = compare(lambda kw=kw, env_id=env_id: gym.make(env_id, **kw),
                    lambda: gym.make("Pendulum-v1"), time_single, N_SINGLE)
        results[f"single: {name}"] = r
        rows.append((name, "Pendulum-v1", r))

    def vec(env_id: str, **kw: Any) -> Any:
        return gym.make_vec(env_id, num_envs=NUM_ENVS, vectorization_mode="vector_entry_point",
                            **kw)

    vector = {
        f"ReentryPitch-v0 vector N={NUM_ENVS} (defaults)": {},
        f"ReentryPitch-v0 vector N={NUM_ENVS} (randomize)": {"randomize": True},
        f"ReentryPitch-v0 vector N={NUM_ENVS} (randomize, severe turbulence, sensor noise)":
            {"randomize": True, "turbulence": "severe", "sensor_noise": 1e-3},
        f"MinorCircleLateral-v0 vector N={NUM_ENVS} (defaults)": {},
    }
    for name, kw in vector.items():
        env_id = "hypergym/" + name.split(" ")[0]
        r = compare(lambda kw=kw, env_id=env_id: vec(env_id, **kw), lambda: vec("CartPole-v1"),
                    time_vector, N_VECTOR_STEPS)
        results[f"vector: {name}"] = r
        rows.append((name, f"CartPoleVectorEnv N={NUM_ENVS}", r))
    results["transition table"] = table_cost()

    width = max(len(r[0]) for r in rows)
    print(f"{'environment':<{width}}  {'steps/s':>12}  {'baseline':<22} {'steps/s':>12}  ratio")
    for name, base, r in rows:
        print(f"{name:<{width}}  {r['rate']:>12,.0f}  {base:<22} {r['baseline_rate']:>12,.0f}"
              f"  {r['ratio']:.2f}x")
    tc = results["transition table"]
    print(f"transition table of {tc['steps']} steps: hypergym ZOH {tc['hypergym_zoh_s'] * 1e3:.1f}"
          f" ms, scipy.linalg.expm on stacked 6x6 {tc['scipy_expm_stacked_s'] * 1e3:.0f} ms")
    return write_results(RESULTS, results)


if __name__ == "__main__":
    main()
