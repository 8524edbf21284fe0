"""The fixed normalisation as an SB3 ``VecEnvWrapper`` (constants from the env specs).

:class:`VecFixedNormalize` applies a :class:`~controllers.rl.tasks.Normalizer` to the
observations (including ``terminal_observation`` in the infos) and divides the rewards by its
``reward_scale``. Unlike ``VecNormalize`` it keeps no running statistics: the map is the same
at the first step of training and at evaluation, and a zero state stays a zero observation.

A *terminal penalty* can be added to the (scaled) reward of a step that terminates on a
divergence limit (not of one truncated at the end of a window). Without it a diverged episode
simply stops paying: its value after termination is zero, the best value there is when every
reward is a cost, so from a large enough state a learner that bootstraps (SAC, TD3) could find
diving out through the limits cheaper than regulating back. The penalty prices termination.
Measured, it does not stop SAC's divergence on the minor circle (``benchmarks/rl_offpolicy.py``):
that divergence has another cause. The default is no penalty.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from controllers.rl.tasks import Normalizer

__all__ = ["VecFixedNormalize"]


class VecFixedNormalize(VecEnvWrapper):
    """Fixed observation and reward scaling of a vector env (module notes).

    Parameters
    ----------
    venv : VecEnv
        The environments (raw observations and rewards).
    normalizer : Normalizer
        The constants.
    terminal_penalty : float
        Subtracted from the scaled reward of a step that terminates (a state beyond its
        divergence limits; ``TimeLimit.truncated`` false), in scaled reward units; >= 0.
    """

    def __init__(self, venv: VecEnv, normalizer: Normalizer,
                 terminal_penalty: float = 0.0) -> None:
        from gymnasium import spaces

        box: Any = venv.observation_space
        n_obs = box.shape[0]
        if len(normalizer.scale) != n_obs:
            raise ValueError(f"the normaliser has {len(normalizer.scale)} rows but the "
                             f"observations have {n_obs}")
        low = normalizer.observation(box.low)
        high = normalizer.observation(box.high)
        space = spaces.Box(np.minimum(low, high), np.maximum(low, high), dtype=np.float32)
        super().__init__(venv, observation_space=space)
        self.normalizer = normalizer
        try:
            penalty = float(terminal_penalty)
        except (TypeError, ValueError):
            penalty = float("nan")
        if isinstance(terminal_penalty, bool) or not (np.isfinite(penalty) and penalty >= 0.0):
            raise ValueError(f"terminal_penalty must be finite and >= 0, got {terminal_penalty!r}")
        self.terminal_penalty = penalty

    def reset(self) -> Any:
        """Reset every environment; normalised observations."""
        obs: Any = self.venv.reset()
        return self.normalizer.observation(obs)

    def step_wait(self) -> Any:
        """Step: normalised observations (terminal ones too), scaled rewards (float32).

        The terminal penalty is subtracted from the rewards of terminated steps.
        """
        obs: Any
        obs, rewards, dones, infos = self.venv.step_wait()
        scaled = (np.asarray(rewards, dtype=np.float64) / self.normalizer.reward_scale)
        for i, info in enumerate(infos):
            if "terminal_observation" in info:
                info["terminal_observation"] = self.normalizer.observation(
                    info["terminal_observation"])
            if dones[i] and not info.get("TimeLimit.truncated", False):
                scaled[i] -= self.terminal_penalty
        return self.normalizer.observation(obs), scaled.astype(np.float32), dones, infos
