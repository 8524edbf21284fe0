"""Rollouts shared by the vector-env tests: a native vector env, and N scalar envs driven by
hand with Gymnasium's NEXT_STEP autoreset (the reference it must equal bit for bit)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

import hypergym  # noqa: F401

RESET_KEYS = ("state", "t")
"""Info keys of a reset that are recorded (those asked for)."""


def _on_reset(key: str, info: dict[str, Any], m: int) -> Any:
    """What a vector env reports under ``key`` on the step that autoresets an env."""
    if key in RESET_KEYS:
        return info[key]
    return np.zeros(m) if key == "controls" else 0.0


def vector_run(env_id: str, n: int, seed: Any, actions: np.ndarray,
               keys: tuple[str, ...] = ("state",), **kwargs: Any) -> list[np.ndarray]:
    """``[obs, reset info...]`` then ``[obs, r, terminated, truncated, info...]`` per step."""
    envs = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)
    obs, info = envs.reset(seed=seed)
    out = [obs, *(info[k] for k in keys if k in RESET_KEYS)]
    for a in actions:
        obs, r, te, tr, info = envs.step(a)
        out += [obs, r, te, tr, *(info[k] for k in keys)]
    return out


def scalar_run(env_id: str, n: int, seed: int, actions: np.ndarray,
               keys: tuple[str, ...] = ("state",), **kwargs: Any) -> list[np.ndarray]:
    """The same record from ``n`` scalar envs seeded ``seed + i``, autoreset by hand."""
    envs = [gym.make(env_id, **kwargs) for _ in range(n)]
    resets = [e.reset(seed=seed + i) for i, e in enumerate(envs)]
    out = [np.array([o for o, _ in resets]),
           *(np.array([i[k] for _, i in resets]) for k in keys if k in RESET_KEYS)]
    m = actions.shape[-1]
    done = [False] * n
    for a in actions:
        rows = []
        for i, e in enumerate(envs):
            if done[i]:
                o, info = e.reset()
                rows.append((o, 0.0, False, False, *(_on_reset(k, info, m) for k in keys)))
                done[i] = False
            else:
                o, r, te, tr, info = e.step(a[i])
                rows.append((o, r, te, tr, *(info[k] for k in keys)))
                done[i] = te or tr
        out += [np.array([row[j] for row in rows]) for j in range(4 + len(keys))]
    return out
