"""Accuracy of the minor-circle env core and the cost of a randomised reset.

Run from the repository root (``.venv/bin/python benchmarks/minor_circle_env.py``). It prints

* the relative error of the midpoint ZOH (:mod:`hypergym.models.discretize`) against
  ``solve_ivp`` of the LTV blocks with the same held input, over 10 s of r_bar = 0.5,
  eps = 1e-3, at dt = 0.2, 0.1 and 0.05 s (second order: about 4x per halving);
* the mean episode length of the randomised, turbulent, noisy lateral env under random actions,
  and the time of a reset and its first step (the resets set that configuration's speed in
  ``benchmarks/env_speed.py``).

Results go to ``benchmarks/results/minor_circle_env.json``.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
from scipy.integrate import solve_ivp

import hypergym  # noqa: F401
from hypergym.models.discretize import zoh
from hypergym.models.minor_circle import minor_circle_ltv
from hypergym.trajectories import cached_profile

RESULTS = Path(__file__).resolve().parent / "results" / "minor_circle_env.json"


def zoh_error(loop: str, dt: float, T: float = 10.0) -> float:
    """Relative error (state norm, speed in units of 100 m/s) of the stepped ZOH at ``T``."""
    ltv = minor_circle_ltv(cached_profile(0.5, 1e-3, None))
    x0 = np.array([1.0, 0.01, 0.005, 0.01]) if loop == "long" else np.array(
        [0.01, 0.01, 0.005, 0.01])
    scale = np.array([0.01, 1.0, 1.0, 1.0]) if loop == "long" else np.ones(4)
    col = 1 if loop == "long" else 0  # elevon, aileron
    n = round(T / dt)
    A, B = ltv.matrices(dt * (np.arange(n) + 0.5), loop)
    u = 0.01 * np.sin(0.3 * dt * np.arange(n))
    Phi, Gamma = zoh(A, B[:, :, col:col + 1], dt)
    x, ref = x0.copy(), x0.copy()
    for k in range(n):
        x = Phi[k] @ x + Gamma[k][:, 0] * u[k]

        def rhs(t: float, y: np.ndarray, k: int = k) -> np.ndarray:
            Ak, Bk = ltv.matrices(t, loop)
            return Ak @ y + Bk[:, col] * u[k]

        ref = solve_ivp(rhs, (k * dt, (k + 1) * dt), ref, rtol=1e-11, atol=1e-14).y[:, -1]
    return float(np.linalg.norm((x - ref) * scale) / np.linalg.norm(ref * scale))


def randomised_resets(steps: int = 5000, resets: int = 50) -> dict[str, float]:
    """Episode length under random actions and the time of a reset plus its first step."""
    env = gym.make("hypergym/MinorCircleLateral-v0", randomize=True, turbulence="severe",
                   sensor_noise=1e-3)
    env.reset(seed=0)
    env.action_space.seed(0)
    lengths, n = [], 0
    for _ in range(steps):
        _, _, te, tr, _ = env.step(env.action_space.sample())
        n += 1
        if te or tr:
            lengths.append(n)
            n = 0
            env.reset()
    t0 = time.perf_counter()
    for s in range(resets):
        env.reset(seed=s)
        env.step(np.zeros(2, dtype=np.float32))
    return {"mean_episode_steps": float(np.mean(lengths)),
            "reset_and_first_step_ms": (time.perf_counter() - t0) / resets * 1e3}


def main() -> None:
    """Measure, print and write the JSON results."""
    out: dict[str, object] = {
        "zoh_error": {loop: {f"{dt:g}": zoh_error(loop, dt) for dt in (0.2, 0.1, 0.05)}
                      for loop in ("long", "lat")},
        "randomised_lateral": randomised_resets()}
    print(json.dumps(out, indent=2))
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
