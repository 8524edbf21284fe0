"""The fixed normalisation as an SB3 ``VecEnvWrapper`` (constants from the env specs).

:class:`VecFixedNormalize` applies a :class:`~controllers.rl.tasks.Normalizer` to the
observations (including ``terminal_observation`` in the infos) and divides the rewards by its
``reward_scale``. Unlike ``VecNormalize`` it keeps no running statistics: the map is the same
at the first step of training and at evaluation, and a zero state stays a zero observation.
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
    """

    def __init__(self, venv: VecEnv, normalizer: Normalizer) -> None:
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

    def reset(self) -> Any:
        """Reset every environment; normalised observations."""
        obs: Any = self.venv.reset()
        return self.normalizer.observation(obs)

    def step_wait(self) -> Any:
        """Step; normalised observations (terminal ones too) and scaled rewards (float32)."""
        obs: Any
        obs, rewards, dones, infos = self.venv.step_wait()
        for info in infos:
            if "terminal_observation" in info:
                info["terminal_observation"] = self.normalizer.observation(
                    info["terminal_observation"])
        scaled = (np.asarray(rewards, dtype=np.float64) / self.normalizer.reward_scale)
        return self.normalizer.observation(obs), scaled.astype(np.float32), dones, infos
