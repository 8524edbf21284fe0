"""Task windows: episodes that start anywhere along the profile and last a given duration."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import hypergym  # noqa: F401
from hypergym.envs import ENV_IDS

KW = {"hypergym/ReentryPitch-v0": {}, "hypergym/ReentryLateral-v0": {}, "hypergym/Reentry-v0": {}}
DEFAULT_KW = {"eps": 1e-3}


def make(env_id, **extra):
    return gym.make(env_id, **KW.get(env_id, DEFAULT_KW), **extra)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_window_starts_in_its_range_and_truncates_after_its_duration(env_id):
    env = make(env_id, window=(5.0, 20.0, 3.0))
    u = env.unwrapped
    n = u.config.n_states
    m = env.action_space.shape[0]
    starts = []
    for seed in range(6):
        obs, info = env.reset(seed=seed)
        k0 = round((info["t"] - u.config.t0) / u.config.dt)
        starts.append(info["t"] - u.config.t0)
        # the progress row is the progress along the whole profile
        assert obs[n] == pytest.approx(k0 / u.n_steps, abs=1e-6)
        steps, truncated, terminated = 0, False, False
        while not (terminated or truncated):
            obs, _, terminated, truncated, info = env.step(np.zeros(m, dtype=np.float32))
            steps += 1
        assert not terminated and truncated  # the window's end is a truncation
        assert steps == round(3.0 / u.config.dt)
        with pytest.raises(RuntimeError, match="truncated"):
            env.step(np.zeros(m, dtype=np.float32))
    assert all(5.0 - 1e-9 <= s <= 20.0 + u.config.dt for s in starts)
    assert len(set(np.round(starts, 6))) > 1  # drawn, not fixed


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_start_option_fixes_the_start_with_or_without_a_window(env_id):
    env = make(env_id)
    u = env.unwrapped
    _, info = env.reset(seed=0, options={"start": 10.0})
    assert info["t"] == pytest.approx(u.config.t0 + 10.0)
    windowed = make(env_id, window=(0.0, 30.0, 2.0))
    _, info = windowed.reset(seed=0, options={"start": 12.0})
    assert info["t"] == pytest.approx(u.config.t0 + 12.0)


def test_a_late_start_without_window_truncates_itself_at_the_end_of_the_profile():
    env = gym.make("hypergym/ReentryPitch-v0", dt=1.0, max_episode_steps=None)
    u = env.unwrapped
    env.reset(seed=0, options={"start": (u.n_steps - 3) * 1.0})
    flags = [env.step(np.zeros(1, dtype=np.float32))[3] for _ in range(3)]
    assert flags == [False, False, True]


def test_default_is_the_whole_profile():
    env = make("hypergym/MinorCircleLateral-v0")
    _, info = env.reset(seed=0, options={"initial_state": np.zeros(4)})
    assert info["t"] == env.unwrapped.config.t0
    steps, done = 0, False
    while not done:
        _, _, te, tr, _ = env.step(np.zeros(2, dtype=np.float32))
        steps += 1
        done = te or tr
    assert tr and steps == env.unwrapped.n_steps


@pytest.mark.parametrize("window", [(1.0, 2.0), "abc", (3.0, 1.0, 2.0), (-1.0, 2.0, 1.0),
                                    (0.0, 1.0, 0.0), (0.0, 1e9, 1.0), (0.0, float("nan"), 1.0)])
def test_bad_windows_are_refused_naming_the_window(window):
    with pytest.raises(ValueError, match="window"):
        make("hypergym/MinorCircleLateral-v0", window=window)


@pytest.mark.parametrize("start", [-1.0, 1e9, "1", float("nan")])
def test_bad_start_options_are_refused(start):
    env = make("hypergym/MinorCircleLateral-v0")
    with pytest.raises(ValueError, match="start"):
        env.reset(seed=0, options={"start": start})


def test_start_none_is_the_default_start():
    env = make("hypergym/MinorCircleLateral-v0")
    assert env.reset(seed=0, options={"start": None})[0].tobytes() == env.reset(seed=0)[0].tobytes()
