"""Record the reference outputs of the controllers (``tests/data/controller_reference*.npz``).

Run from the repository root: ``.venv/bin/python tests/data/record_controller_reference.py``.

The file pins what the controllers compute before the controllers' refactor (the one theory
module, one gain-schedule type and the registry), so that the refactor can be checked to
reproduce it (``tests/test_controllers_reference.py``):

* **actions**: every designed controller of the comparison (TV-LQR, GMS of order 1 and 0,
  frozen-point schedules) on each scenario of :data:`SCENARIOS`, acting on observations at
  :data:`ACT_POINTS` times along the profile (a seeded reset started there). The states are
  small, so the actions are ``-K(t) x`` unclipped: the gains along each scenario's grid;
* **episodes**: the cost, termination and final state of those controllers flying the short
  scenarios of :data:`EPISODES` (clean and disturbed, :data:`EPISODE_SEEDS`), as
  ``hypergym compare`` flies them;
* **dominant_tf**: a time-varying second-order transfer function of order 0 and 1, its
  coefficients, poles and frequency response;
* **solve_linear**: the GMS solution of both minor-circle blocks (clocks, slow factors,
  amplitudes, total solution) as the minor-circle study computes it.

Rounding is machine-dependent (see ``record_reference_rollouts.py``): the file records the
kind of machine it was made on (``machine``), and the test replays it bit for bit on that kind
and to a stated tolerance elsewhere. Do not re-record unless a change of behaviour is intended.

Re-recorded on 2026-12-18, on the AVX2 machine that made it, when the minor-circle nominal's
Newton solve was pinned to one BLAS thread (``record_reference_rollouts.py``): the file replayed
bit for bit before that change; only its minor-circle episodes moved, by 9e-9 at most
(relative).

Extended on 2026-12-22 (issue 16) by the two-input designs (thrust and elevon; aileron and
rudder by eigenstructure assignment, also on the winged cone): every earlier array was
recorded again unchanged, bit for bit, and the new ones added.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from record_reference_rollouts import machine_key  # noqa: E402

from controllers.compare.runner import fly_episode  # noqa: E402
from controllers.compare.scenarios import (  # noqa: E402
    DISTURBED,
    MC_DISTURBED,
    Scenario,
    build_controllers,
)

OUT = HERE / "controller_reference.npz"
DESIGNED = ("tv-lqr", "gms", "gms-order0", "frozen-8", "frozen-4-nearest", "open-loop")
ACT_POINTS = 12
SCENARIOS = [
    Scenario("shuttle", "shuttle"),
    Scenario("betts70", "betts70"),
    Scenario("shuttle-x100", "shuttle", compression=100.0),
    *[Scenario(f"mc-{loop}-r{r:g}", "minor_circle", loop=loop, r_bar=r, eps=eps)
      for loop in ("long", "lat") for r in (1.0, 0.5, 0.1) for eps in (1e-3,)],
    *[Scenario(f"mc-{loop}-r0.5-eps0.01", "minor_circle", loop=loop, r_bar=0.5, eps=1e-2)
      for loop in ("long", "lat")],
    # the two-input designs, compensated for the env's hold (added 2026-12-22, issue 16)
    Scenario("mc-long-thrust-r0.5", "minor-circle", env_kwargs={"thrust": True}, loop="long",
             r_bar=0.5),
    *[Scenario(f"mc-lat-es-r{r:g}", "minor-circle", loop="lat", r_bar=r,
               method="eigenstructure") for r in (1.0, 0.1)],
]
EPISODES = [
    Scenario("shuttle-x100", "shuttle", compression=100.0),
    Scenario("shuttle-x100-disturbed", "shuttle", compression=100.0, env_kwargs=DISTURBED),
    *[Scenario(f"mc-{loop}-r0.5-eps0.01", "minor_circle", loop=loop, r_bar=0.5, eps=1e-2)
      for loop in ("long", "lat")],
    *[Scenario(f"mc-{loop}-r0.5-eps0.01-disturbed", "minor_circle", loop=loop, r_bar=0.5,
               eps=1e-2, env_kwargs=MC_DISTURBED) for loop in ("long", "lat")],
    Scenario("mc-long-thrust-r0.5-eps0.01", "minor-circle", env_kwargs={"thrust": True},
             loop="long", r_bar=0.5, eps=1e-2),
    Scenario("mc-lat-es-r0.5-eps0.01", "minor-circle", loop="lat", r_bar=0.5, eps=1e-2,
             method="eigenstructure"),
    # the cone's designs saturate at the action points' upsets: pinned by their episodes
    # (eps = 1e-3: the cone has no trim along the faster program)
    Scenario("mc-lat-es-cone-r0.5", "minor-circle", env_kwargs={"dt": 0.02}, loop="lat",
             r_bar=0.5, method="eigenstructure", vehicle="winged-cone"),
]
EPISODE_SEEDS = (0, 1)


def actions(scenario: Scenario) -> dict[str, np.ndarray]:
    """``{controller: (ACT_POINTS, m)}`` actions and the ``(ACT_POINTS,)`` times."""
    env = scenario.make_env()
    base = env.unwrapped
    t0, dt, n = float(base.config.t0), float(base.config.dt), int(base.n_steps)
    times = t0 + dt * np.round(np.linspace(0, n - 1, ACT_POINTS)).astype(int)
    obs = []
    for j, t in enumerate(times):
        o, _ = env.reset(seed=100 + j, options={"start": float(t - t0)})
        obs.append(o)
    controllers, skipped = build_controllers(scenario, env, DESIGNED)
    assert not skipped, skipped
    out = {"times": times}
    for c in controllers:
        rows = []
        for o, t in zip(obs, times, strict=True):
            c.reset(seed=0)
            rows.append(np.asarray(c.act(o, float(t)), dtype=np.float64))
        out[c.name] = np.array(rows)
    env.close()
    return out


def episodes(scenario: Scenario) -> dict[str, np.ndarray]:
    """``{controller: [cost, terminated, *final state] per seed}``."""
    env = scenario.make_env()
    controllers, skipped = build_controllers(scenario, env, DESIGNED)
    assert not skipped, skipped
    out = {}
    for c in controllers:
        rows = []
        for seed in EPISODE_SEEDS:
            rec = fly_episode(env, c, seed)
            rows.append([rec.cost, float(rec.terminated), *rec.x[-1]])
        out[c.name] = np.array(rows)
    env.close()
    return out


def transfer() -> dict[str, np.ndarray]:
    """A slowly varying second-order lag: coefficients, poles, frequency response."""
    from controllers.gms import dominant_tf

    t = np.linspace(0.0, 200.0, 401)
    num = [lambda s: 0.5 + 0.002 * s, lambda s: 4.0 + 0.01 * s]
    den = [np.ones_like(t), lambda s: 0.4 + 0.3 * np.sin(0.01 * s), lambda s: 4.0 + 0.02 * s]
    t_k = np.array([10.0, 75.5, 150.0])
    omega = np.logspace(-1, 1, 7)
    out: dict[str, np.ndarray] = {}
    for order in (0, 1):
        G = dominant_tf(num, den, t, order=order)
        out[f"order{order}|response"] = np.array([G.frequency_response(omega, tk)
                                                  for tk in t_k])
        out[f"order{order}|poles"] = np.array([np.sort_complex(G.poles(float(tk)))
                                               for tk in t_k])
    return out


def gms_linear() -> dict[str, np.ndarray]:
    """Both minor-circle blocks' GMS solutions (r_bar 0.5, eps 1e-3, 501 points)."""
    from controllers.minor_circle_study import build_circle, clock_solution

    model = build_circle(0.5, 1e-3)
    out: dict[str, np.ndarray] = {}
    for block in ("long", "lat"):
        sol = clock_solution(model, block, n=501)  # type: ignore[arg-type]
        for field in ("clocks", "slow", "amplitudes", "total"):
            out[f"{block}|{field}"] = np.asarray(getattr(sol, field))
    return out


def record() -> dict[str, Any]:
    """Every output, flattened to ``"{group}|{name}|..."`` arrays."""
    data: dict[str, Any] = {"machine": np.array(machine_key())}
    for sc in SCENARIOS:
        for name, arr in actions(sc).items():
            data[f"actions|{sc.name}|{name}"] = arr
    for sc in EPISODES:
        for name, arr in episodes(sc).items():
            data[f"episodes|{sc.name}|{name}"] = arr
    for key, arr in transfer().items():
        data[f"dominant_tf|{key}"] = arr
    for key, arr in gms_linear().items():
        data[f"solve_linear|{key}"] = arr
    return data


if __name__ == "__main__":
    data = record()
    np.savez_compressed(OUT, **data)
    print(f"wrote {len(data)} arrays to {OUT}", file=sys.stderr)
