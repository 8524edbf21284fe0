"""The 6-DoF nonlinear-fidelity mode against the linear models, and its cost per step.

    MPLBACKEND=Agg python benchmarks/nonlinear_fidelity.py

For the coupled minor-circle env (``r_bar = 0.5``, from 10 s) and the coupled entry env (from
300 s), open loop for 60 steps from an upset ``size * d`` (``d``: 0.5 m/s, 0.2 deg of alpha
and beta, 0.5 deg/s of roll rate), each state relative to its own largest response:

* ``nonlinear_vs_full``: the 6-DoF env against ``solve_ivp`` of the 12-state linear model
  (the nominal's Jacobian, splined over its grid): the linearisation error, which shrinks in
  proportion to the size (slope 1);
* ``ltv_env_vs_full``: the linear env (the 8-state block, ZOH) against the same: what the
  8-state model leaves out (the altitude, heading and position states), the same at every
  size; ``altitude_held_vs_full``: the 12-state model with the altitude's column removed
  (the altitude held at the nominal) against the full one, which shows whose part it is.

Then the time of a scalar env step, nonlinear over linear, in this process (200 steps each).
Writes ``benchmarks/results/nonlinear_fidelity.json``.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import numpy as np
from _timing import write_results

DEG = math.pi / 180
STEPS = 60
CASES = {"minor-circle": ("hypergym/MinorCircle-v0", 10.0),
         "entry": ("hypergym/Reentry-v0", 300.0)}
DIRECTION = np.array([0.5, 0.2 * DEG, 0.0, 0.0, 0.2 * DEG, 0.5 * DEG, 0.0, 0.0])
NAMES = ("du", "d_alpha", "dq", "d_theta", "d_beta", "dp", "dr", "d_phi")


def fly(env_id: str, x0: np.ndarray, start: float, fidelity: str) -> tuple[Any, float, Any]:
    """Open loop for :data:`STEPS` steps from ``x0`` at ``start`` (s): env, t0, states."""
    import gymnasium as gym

    env = gym.make(env_id, fidelity=fidelity, disable_env_checker=True)
    _, info = env.reset(seed=0, options={"initial_state": x0, "start": start})
    t0, xs = float(info["t"]), [info["state"]]
    for _ in range(STEPS):
        *_, info = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
        xs.append(info["state"])
    return env.unwrapped, t0, np.array(xs)


def full_linear(case: str, env: Any, x0: np.ndarray, t0: float,
                drop: tuple[int, ...] = ()) -> np.ndarray:
    """``solve_ivp`` of the 12-state linear model from the loop perturbation ``x0``.

    At the step times of :func:`fly`, the loop's states; ``drop``: states held at the
    nominal (their columns removed).
    """
    from scipy.integrate import solve_ivp
    from scipy.interpolate import CubicSpline

    from hypergym.models.entry_6dof import entry_ltv
    from hypergym.models.minor_circle import minor_circle_ltv

    plant = env.config.plant
    if case == "entry":
        ltv = entry_ltv(plant.profile)
        A = CubicSpline(ltv.t, ltv.A, axis=0)
    else:
        A = CubicSpline(plant.profile.t, minor_circle_ltv(plant.profile).A, axis=0)
    y0 = np.zeros(12)
    y0[list(plant.loop.rows)] = x0
    t_eval = t0 + env.config.dt * np.arange(STEPS + 1)
    keep = np.ones(12)
    keep[list(drop)] = 0.0  # the dropped states' columns: as if held at the nominal
    sol = solve_ivp(lambda t, y: A(t) @ (keep * y), (t0, t_eval[-1]), y0, method="DOP853",
                    t_eval=t_eval, rtol=1e-11, atol=1e-14)
    return np.asarray(sol.y.T[:, list(plant.loop.rows)])


def _step_time(env_id: str, fidelity: str, n: int = 200) -> float:
    import gymnasium as gym

    env = gym.make(env_id, fidelity=fidelity, disable_env_checker=True)
    env.reset(seed=0)
    a = np.zeros(env.action_space.shape or (), dtype=np.float32)
    for _ in range(n):  # the first pass discretises the linear env's chunks
        env.step(a)
    env.reset(seed=0)
    t = time.perf_counter()
    for _ in range(n):
        env.step(a)
    return (time.perf_counter() - t) / n


def main() -> None:
    """Measure, print and write the results."""
    import hypergym  # noqa: F401

    out: dict[str, Any] = {"steps": STEPS, "direction": DIRECTION.tolist(), "cases": {}}
    for case, (env_id, start) in CASES.items():
        rows: dict[str, Any] = {}
        for size in (1.0, 0.1, 0.01):
            x0 = size * DIRECTION
            env, t0, nl = fly(env_id, x0, start, "nonlinear")
            _, _, lin = fly(env_id, x0, start, "linear")
            ref = full_linear(case, env, x0, t0)
            no_h = full_linear(case, env, x0, t0, drop=(9,))
            scale = np.abs(ref).max(axis=0)
            rows[f"{size:g}"] = {
                "nonlinear_vs_full": dict(zip(NAMES, (np.abs(nl - ref).max(axis=0) / scale)
                                              .tolist(), strict=True)),
                "ltv_env_vs_full": dict(zip(NAMES, (np.abs(lin - ref).max(axis=0) / scale)
                                            .tolist(), strict=True)),
                "altitude_held_vs_full": dict(zip(NAMES, (np.abs(no_h - ref).max(axis=0)
                                                          / scale).tolist(), strict=True))}
            row = rows[f"{size:g}"]
            worst = max(row["nonlinear_vs_full"].values())
            print(f"{case} size {size:g}: 6-DoF vs 12-state linear {worst:.3g} (worst state); "
                  f"8-state env vs 12-state linear, du {row['ltv_env_vs_full']['du']:.3g} "
                  f"(altitude held: {row['altitude_held_vs_full']['du']:.3g})")
        lat_id = {"minor-circle": "hypergym/MinorCircleLateral-v0",
                  "entry": "hypergym/ReentryLateral-v0"}[case]
        lin_s, nl_s = _step_time(lat_id, "linear"), _step_time(lat_id, "nonlinear")
        print(f"{lat_id}: a scalar step {nl_s * 1e3:.2f} ms nonlinear, {lin_s * 1e6:.1f} us "
              f"linear ({nl_s / lin_s:.0f}x)")
        out["cases"][case] = {"env_id": env_id, "start_s": start, "sizes": rows,
                              "step_time_env": lat_id, "linear_step_s": lin_s,
                              "nonlinear_step_s": nl_s, "ratio": nl_s / lin_s}
    write_results(Path(__file__).parent / "results" / "nonlinear_fidelity.json", out)


if __name__ == "__main__":
    main()
