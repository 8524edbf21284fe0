"""Every registered hypergym id against Gymnasium's and stable-baselines3's checkers."""

from __future__ import annotations

import importlib
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.utils.passive_env_checker import (
    env_reset_passive_checker,
    env_step_passive_checker,
)
from gymnasium.wrappers import PassiveEnvChecker

import hypergym
from hypergym.envs import ENV_IDS, REENTRY_PITCH_ID, REENTRY_PITCH_MAX_EPISODE_STEPS
from hypergym.envs.reentry_pitch import default_profile

# determinism must also hold with every source of randomness switched on
NOISY = {"turbulence": "severe", "randomize": True, "sensor_noise": (1e-3, 1e-3)}
MC_NOISY = {"turbulence": "severe", "randomize": True, "sensor_noise": 1e-3}
VECTOR_IDS = tuple(i for i in ENV_IDS if gym.spec(i).vector_entry_point is not None)


def _noisy(env_id):
    return NOISY if env_id == REENTRY_PITCH_ID else MC_NOISY


def _x0(env_id):
    return (0.01, 0.0) if env_id == REENTRY_PITCH_ID else 0.01 * np.ones(
        gym.make(env_id, disable_env_checker=True).observation_space.shape[0] - 4)


@pytest.fixture(scope="module", autouse=True)
def _profile():
    default_profile()  # compute the Shuttle entry once per worker


def test_import_registers_every_id():
    assert REENTRY_PITCH_ID in ENV_IDS
    for env_id in ENV_IDS:
        spec = gym.spec(env_id)
        assert env_id.startswith("hypergym/") and env_id.endswith("-v0")
        assert isinstance(spec.entry_point, str)
        # scalar and native vector env of the family's module, both exported by hypergym.envs
        for entry in (spec.entry_point, spec.vector_entry_point):
            module, name = entry.split(":")
            assert getattr(importlib.import_module(module), name) is getattr(hypergym.envs, name)
    assert VECTOR_IDS == ENV_IDS
    hypergym.envs.register_envs()  # idempotent, no "overriding" warning
    assert gym.spec(REENTRY_PITCH_ID).max_episode_steps == REENTRY_PITCH_MAX_EPISODE_STEPS


def test_registered_time_limit_is_the_end_of_the_profile():
    env = gym.make(REENTRY_PITCH_ID)
    assert env.unwrapped.n_steps == REENTRY_PITCH_MAX_EPISODE_STEPS
    cfg = env.unwrapped.config
    t_end = cfg.plant.profile.t[-1]
    assert cfg.t0 + cfg.n_steps * cfg.dt <= t_end < cfg.t0 + (cfg.n_steps + 1) * cfg.dt


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_gymnasium_check_env_without_warnings(env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make(env_id).unwrapped)
        check_env(gym.make(env_id, **_noisy(env_id)).unwrapped, skip_render_check=True)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_sb3_check_env_without_warnings(env_id):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(gym.make(env_id).unwrapped, warn=True)
        sb3_check_env(gym.make(env_id, **_noisy(env_id)), warn=True)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_passive_checker_without_warnings(env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = PassiveEnvChecker(gym.make(env_id, disable_env_checker=True).unwrapped)
        env.reset(seed=1)
        for _ in range(5):
            env.step(env.action_space.sample())
        raw = gym.make(env_id, disable_env_checker=True).unwrapped
        env_reset_passive_checker(raw, seed=3, options={"initial_state": _x0(env_id)})
        env_step_passive_checker(raw, np.full(raw.action_space.shape, 0.5, dtype=np.float32))


def _rollout(env, seed, n):
    obs, info = env.reset(seed=seed)
    env.action_space.seed(seed)
    out = [obs, info["state"]]
    for _ in range(n):
        obs, r, te, tr, info = env.step(env.action_space.sample())
        out += [obs, np.array([r, te, tr]), info["state"], info["controls"]]
        if te or tr:
            obs, info = env.reset()
            out += [obs, info["state"]]
    return out


@pytest.mark.parametrize("env_id", ENV_IDS)
@pytest.mark.parametrize("case", ["clean", "noisy", "coarse"])
def test_same_seed_gives_bit_identical_trajectories(env_id, case):
    kwargs = {"clean": {}, "noisy": _noisy(env_id)}.get(case)
    if kwargs is None:  # a coarse step (and, for re-entry, a short time limit)
        kwargs = ({**NOISY, "dt": 5.0, "max_episode_steps": 30} if env_id == REENTRY_PITCH_ID
                  else {**MC_NOISY, "dt": 0.5})
    a = _rollout(gym.make(env_id, **kwargs), 11, 300)
    b = _rollout(gym.make(env_id, **kwargs), 11, 300)
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)
    c = _rollout(gym.make(env_id, **kwargs), 12, 300)
    assert any(not np.array_equal(x, y) for x, y in zip(a, c, strict=False))


@pytest.mark.parametrize("env_id", VECTOR_IDS)
def test_vector_same_seed_gives_bit_identical_trajectories(env_id):
    # short episodes: several autoresets in 50 steps (the minor-circle program at dt = 0.5 s
    # has 112 steps)
    kwargs = ({"dt": 5.0, **NOISY} if env_id == REENTRY_PITCH_ID else {"dt": 0.5, **MC_NOISY})

    def run():
        envs = gym.make_vec(env_id, num_envs=4, vectorization_mode="vector_entry_point",
                            max_episode_steps=20, **kwargs)
        envs.action_space.seed(5)
        out = list(envs.reset(seed=5)[:1])
        for _ in range(50):
            obs, r, te, tr, info = envs.step(envs.action_space.sample())
            out += [obs, r, te, tr, info["state"]]
        return out

    for x, y in zip(run(), run(), strict=True):
        np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_sb3_ppo_smoke_training(env_id):
    from stable_baselines3 import PPO

    env = gym.make(env_id)
    model = PPO("MlpPolicy", env, n_steps=128, batch_size=64, n_epochs=2, seed=0, device="cpu")
    model.learn(total_timesteps=256)
    obs, _ = env.reset(seed=0)
    action, _ = model.predict(obs, deterministic=True)
    assert env.action_space.contains(action)
