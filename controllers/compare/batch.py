"""Fly a batch of Monte Carlo episodes at once through a scenario's native vector env.

:func:`fly_batch` is :func:`controllers.compare.runner.fly_episode` for ``N`` seeds in one
pass: sub-environment ``i`` of the vector env reset with ``seed=seeds`` is the scalar env reset
with ``seeds[i]`` (bit for bit, :mod:`hypergym.envs.ltv_vector`), and every controller's batched
``act`` gives row by row what its single call gives (``tests/test_policies.py``), so each
episode's record equals the per-episode runner's bit for bit (``tests/test_compare_batch.py``).

A sub-environment whose episode has ended (divergence, or the end of the program) keeps being
stepped with the others: the vector env autoresets it and ignores its action, and its record
stops at its end.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from controllers.compare.metrics import EpisodeRecord
from controllers.protocol import Controller

__all__ = ["fly_batch"]


def fly_batch(venv: Any, controller: Controller, seeds: Sequence[int]) -> list[EpisodeRecord]:
    """Fly one episode per seed of ``venv`` (``num_envs == len(seeds)``) under ``controller``.

    Parameters
    ----------
    venv : gymnasium.vector.VectorEnv
        A scenario's native vector env (:meth:`~controllers.compare.scenarios.Scenario.
        make_vec_env`); the controller must have been built on it.
    controller : Controller
        Acts on the whole batch, ``(N, n_obs)`` observations at times ``(N,)``.
    seeds : sequence of int
        One seed per sub-environment.

    Returns
    -------
    list of EpisodeRecord
        Row ``i``'s episode, as :func:`~controllers.compare.runner.fly_episode` records it.

    Raises
    ------
    ValueError
        If the number of seeds is not the vector env's number of sub-environments.
    """
    n_env = int(venv.num_envs)
    if len(seeds) != n_env:
        raise ValueError(f"{len(seeds)} seeds for a vector env of {n_env} sub-environments")
    obs, info = venv.reset(seed=[int(s) for s in seeds])
    controller.reset(seed=int(seeds[0]))
    base = venv.unwrapped
    n = int(base.n_steps)
    m = int(base.config.n_actions)
    t = np.empty((n + 1, n_env))
    x = np.empty((n + 1, n_env, np.shape(info["state"])[1]))
    u = np.empty((n, n_env, m))
    act = np.empty((n, n_env, m))
    cost = np.zeros(n_env)
    length = np.full(n_env, n)
    terminated = np.zeros(n_env, dtype=bool)
    active = np.ones(n_env, dtype=bool)
    t[0], x[0] = info["t"], info["state"]
    k = 0
    every = True  # no episode has ended yet: every row is active (fewer numpy calls a step)
    while k < n:
        a = controller.act(obs, t[k])
        obs, r, term, trunc, info = venv.step(a)
        act[k] = a
        u[k] = info["controls"]
        # the scalar runner's sum, episode by episode: one float64 subtraction per row
        if every:
            cost -= r
        else:
            cost[active] -= r[active]
        k += 1
        t[k], x[k] = info["t"], info["state"]
        if np.count_nonzero(term) or np.count_nonzero(trunc):
            ended = active & (term | trunc)
            length[ended] = k
            terminated |= ended & term
            active &= ~ended
            every = bool(active.all())
            if not active.any():
                break
    length[active] = k
    return [EpisodeRecord(t[:length[i] + 1, i].copy(), x[:length[i] + 1, i].copy(),
                          u[:length[i], i].copy(), act[:length[i], i].copy(), float(cost[i]),
                          bool(terminated[i]), float(base.config.dt)) for i in range(n_env)]
