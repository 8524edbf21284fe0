"""Reinforcement learning on the hypergym environments with stable-baselines3.

:class:`NativeVecEnv` is an SB3 ``VecEnv`` over the native vector env (bit for bit a
``DummyVecEnv`` of scalar envs, faster); :func:`make_vec_env` makes one.
"""

from controllers.rl.vec_env import NativeVecEnv, make_vec_env

__all__ = ["NativeVecEnv", "make_vec_env"]
