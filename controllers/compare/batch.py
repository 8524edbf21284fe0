"""Fly Monte Carlo episodes: one at a time through the scalar env, or as one batch.

:func:`fly_episode` flies one seed through a scenario's scalar env. :func:`fly_batch` is
:func:`fly_episode` for ``N`` seeds in one pass through its native vector env:
sub-environment ``i`` of the vector env reset with ``seed=seeds`` is the scalar env reset
with ``seeds[i]`` (bit for bit, :mod:`hypergym.envs.ltv_vector`), and every controller's batched
``act`` gives row by row what its single call gives (``tests/test_policies.py``), so each
episode's record equals the per-episode runner's bit for bit (``tests/test_compare_batch.py``).
:func:`fly_group` flies several controllers' batches through one vector env, each on its own
block of rows, with the same records as :func:`fly_batch` gives each alone.

A sub-environment whose episode has ended (divergence, or the end of the program) keeps being
stepped with the others: the vector env autoresets it and ignores its action, and its record
stops at its end.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from controllers.compare.metrics import EpisodeRecord
from controllers.joint_feedback import JointFeedback, feedback_groups
from controllers.protocol import Controller

__all__ = ["fly_batch", "fly_episode", "fly_group"]


def fly_episode(env: Any, controller: Controller, seed: int) -> EpisodeRecord:
    """Fly one episode of ``env`` under ``controller`` from ``reset(seed=seed)``."""
    obs, info = env.reset(seed=seed)
    controller.reset(seed=seed)
    base = env.unwrapped
    scales = np.asarray(base.scales, dtype=np.float64)
    n = int(base.n_steps)
    m = int(env.action_space.shape[0])
    t = np.empty(n + 1)
    x = np.empty((n + 1, len(info["state"])))
    u = np.empty((n, m))
    act = np.empty((n, m))
    seen = np.empty((n, len(obs)))
    t[0], x[0] = info["t"], info["state"]
    cost, terminated, k = 0.0, False, 0
    while k < n:
        seen[k] = obs
        a = controller.act(obs, float(t[k]))
        obs, r, terminated, truncated, info = env.step(a)
        act[k] = a
        u[k] = info["controls"] if "controls" in info else info["delta_e"]
        cost -= float(r)
        k += 1
        t[k], x[k] = info["t"], info["state"]
        if terminated or truncated:
            break
    return EpisodeRecord(t[:k + 1], x[:k + 1], u[:k], act[:k], cost, bool(terminated),
                         float(base.config.dt), seen[:k], scales)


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
        Row ``i``'s episode, as :func:`fly_episode` records it.

    Raises
    ------
    ValueError
        If the number of seeds is not the vector env's number of sub-environments.
    """
    n_env = int(venv.num_envs)
    if len(seeds) != n_env:
        raise ValueError(f"{len(seeds)} seeds for a vector env of {n_env} sub-environments")
    return fly_group(venv, [controller], seeds)[0]


def fly_group(venv: Any, controllers: Sequence[Controller], seeds: Sequence[int]
              ) -> list[list[EpisodeRecord]]:
    """:func:`fly_batch` of several controllers at once, each on its own block of rows.

    Controller ``c`` flies rows ``c S .. (c + 1) S - 1`` of ``venv`` (``S = len(seeds)``),
    reset with the seeds in order, and must have been built on that block
    (:class:`~hypergym.envs.row_block.RowBlock`). A row's episode depends only on its seed and
    its actions (the vector env is row by row), and each controller acts on the same rows at
    the same times as it would alone, so each one's records are :func:`fly_batch`'s, bit for
    bit; one env step serves every controller. State-feedback controllers act together, in one
    call on all their rows (:class:`controllers.joint_feedback.JointFeedback`, row by row their own
    actions). A controller whose episodes have all ended is no longer asked to act (its rows
    get zero actions, which the env ignores).

    Parameters
    ----------
    venv : gymnasium.vector.VectorEnv
        A scenario's native vector env of ``len(controllers) * len(seeds)`` rows.
    controllers : sequence of Controller
        One per block.
    seeds : sequence of int
        The seeds of every block.

    Returns
    -------
    list of list of EpisodeRecord
        Per controller, the episode of each seed.

    Raises
    ------
    ValueError
        If the vector env does not have one block of ``len(seeds)`` rows per controller.
    """
    n_env, S, C = int(venv.num_envs), len(seeds), len(controllers)
    if C < 1 or S < 1 or n_env != C * S:
        raise ValueError(f"{C} controller(s) and {S} seed(s) need a vector env of {C * S} "
                         f"sub-environments, got {n_env}")
    obs, info = venv.reset(seed=[int(s) for s in seeds] * C)
    for ctrl in controllers:
        ctrl.reset(seed=int(seeds[0]))
    base = venv.unwrapped
    scales = np.array(base.scales, dtype=np.float64)  # before an autoreset draws new ones
    n = int(base.n_steps)
    m = int(base.config.n_actions)
    t = np.empty((n + 1, n_env))
    x = np.empty((n + 1, n_env, np.shape(info["state"])[1]))
    u = np.empty((n, n_env, m))
    act = np.empty((n, n_env, m))
    seen = np.empty((n, n_env, obs.shape[1]))
    cost = np.zeros(n_env)
    length = np.full(n_env, n)
    terminated = np.zeros(n_env, dtype=bool)
    active = np.ones(n_env, dtype=bool)
    blocks = [slice(c * S, (c + 1) * S) for c in range(C)]
    # state-feedback controllers act together, in one call on all their rows (the same
    # actions: act_jointly); the others one by one
    together = feedback_groups(list(controllers), venv) if C > 1 else [[0]]
    flying = list(range(C))  # the controllers with an episode still going
    joint: dict[tuple[int, ...], JointFeedback] = {}
    calls = _calls(controllers, together, flying, blocks, joint)
    a = np.zeros((n_env, m), dtype=np.float32)
    t[0], x[0] = info["t"], info["state"]
    k = 0
    every = True  # no episode has ended yet: every row is active (fewer numpy calls a step)
    while k < n:
        seen[k] = obs
        if C == 1:
            a = controllers[0].act(obs, t[k])
        else:
            for actor, rows in calls:
                if isinstance(actor, JointFeedback):
                    a[rows] = actor.act(obs, t[k])
                else:
                    a[rows] = actor.act(obs[rows], t[k, rows])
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
            if C > 1:
                flying = [c for c in flying if active[blocks[c]].any()]
                calls = _calls(controllers, together, flying, blocks, joint)
                a = np.zeros((n_env, m), dtype=np.float32)  # the ended blocks' rows: zero
    length[active] = k
    records = [EpisodeRecord(t[:length[i] + 1, i].copy(), x[:length[i] + 1, i].copy(),
                             u[:length[i], i].copy(), act[:length[i], i].copy(), float(cost[i]),
                             bool(terminated[i]), float(base.config.dt),
                             seen[:length[i], i].copy(), scales[i].copy()) for i in range(n_env)]
    return [records[b] for b in blocks]


def _calls(controllers: Sequence[Controller], together: list[list[int]], flying: list[int],
           blocks: list[slice], joint: dict[tuple[int, ...], JointFeedback]
           ) -> list[tuple[Any, Any]]:
    """The act calls of a step: each group's flying controllers, with the rows they fill.

    A group of several acts through one :class:`JointFeedback`, kept in ``joint`` (by its
    controllers) for the steps that follow.
    """
    out: list[tuple[Any, Any]] = []
    for grp in together:
        live = tuple(c for c in grp if c in flying)
        if len(live) == 1:
            out.append((controllers[live[0]], blocks[live[0]]))
        elif live:
            if live not in joint:
                joint[live] = JointFeedback([controllers[c] for c in live],
                                            [blocks[c] for c in live])
            actor = joint[live]
            out.append((actor, actor.take))
    return out
