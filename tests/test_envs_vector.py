"""The native vector env: Gymnasium conventions and equality with N scalar envs."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from rollouts import scalar_run, vector_run

import hypergym  # noqa: F401
from hypergym.envs import REENTRY_PITCH_ID, ReentryPitchVectorEnv

DEG = math.pi / 180.0
SHORT = {"dt": 5.0, "max_episode_steps": 20}  # 100 s episodes: many autoresets in a test


def make_vec(n, **kwargs):
    return gym.make_vec(REENTRY_PITCH_ID, num_envs=n, vectorization_mode="vector_entry_point",
                        **kwargs)


def test_make_vec_gives_the_native_vector_env():
    envs = make_vec(8)
    assert isinstance(envs.unwrapped, ReentryPitchVectorEnv)
    assert envs.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    obs, info = envs.reset(seed=0)
    assert obs.shape == (8, 5) and obs.dtype == np.float32
    assert envs.observation_space.contains(obs)
    assert envs.single_action_space.shape == (1,) and envs.action_space.shape == (8, 1)
    obs, r, te, tr, info = envs.step(envs.action_space.sample())
    assert envs.observation_space.contains(obs)
    assert r.shape == te.shape == tr.shape == (8,) and info["state"].shape == (8, 2)
    assert envs.unwrapped.max_episode_steps == gym.spec(REENTRY_PITCH_ID).max_episode_steps


@pytest.mark.parametrize("kwargs", [
    {},
    {"randomize": True},
    {"turbulence": "severe"},
    {"sensor_noise": (0.2 * DEG, 0.1 * DEG)},
    {"turbulence": "severe", "sensor_noise": 0.2 * DEG, "randomize": True},
])
def test_vector_env_equals_scalar_envs_bit_for_bit(kwargs):
    """Every sub-environment draws its noise from its own generator, as a scalar env does."""
    n, seed = 4, 100
    rng = np.random.default_rng(0)
    # gentle commands for two envs (they truncate), violent ones for two (they terminate)
    amplitude = np.array([0.01, 0.01, 1.5, 1.5])[:, None]
    actions = (amplitude * rng.uniform(-1, 1, size=(120, n, 1))).astype(np.float32)
    vec = vector_run(REENTRY_PITCH_ID, n, seed, actions, **SHORT, **kwargs)
    ref = scalar_run(REENTRY_PITCH_ID, n, seed, actions, **SHORT, **kwargs)
    for x, y in zip(vec, ref, strict=True):
        np.testing.assert_array_equal(x, y)
    terminated, truncated = np.array(vec[4::5]), np.array(vec[5::5])
    assert terminated.any() and truncated.any()  # both kinds of autoreset were exercised


@pytest.mark.parametrize("noise", [{}, {"turbulence": "severe", "sensor_noise": 0.2 * DEG}])
def test_nonlinear_vector_env_equals_scalar_envs(noise):
    n, seed = 2, 3
    actions = np.random.default_rng(1).uniform(-0.2, 0.2, size=(15, n, 1)).astype(np.float32)
    kw = {"fidelity": "nonlinear", "dt": 1.0, "max_episode_steps": 10, **noise}
    vec = vector_run(REENTRY_PITCH_ID, n, seed, actions, **kw)
    ref = scalar_run(REENTRY_PITCH_ID, n, seed, actions, **kw)
    for x, y in zip(vec, ref, strict=True):
        np.testing.assert_array_equal(x, y)


def test_per_env_options():
    n = 3
    envs = make_vec(n)
    scales = np.array([0.5, 1.0, 2.0])
    x0 = np.array([[0.1, 0.0], [0.2, 0.0], [0.3, 0.01]]) * DEG
    _obs, info = envs.reset(seed=0, options={"C_m_q_scale": scales, "initial_state": x0,
                                            "density_scale": 1.1})
    np.testing.assert_array_equal(info["state"], x0)
    core = envs.unwrapped.core
    assert not core.is_nominal.any()
    np.testing.assert_array_equal(core.scales[:, 3], scales)
    np.testing.assert_array_equal(core.scales[:, 0], [1.1] * 3)
    acts = np.zeros((n, 1), dtype=np.float32)
    got = [envs.step(acts)[4]["state"] for _ in range(30)]
    for i in range(n):
        e = gym.make(REENTRY_PITCH_ID)
        e.reset(options={"C_m_q_scale": scales[i], "initial_state": x0[i], "density_scale": 1.1})
        ref = [e.step(acts[i])[4]["state"] for _ in range(30)]
        np.testing.assert_array_equal(np.array(got)[:, i], np.array(ref))


def test_bad_inputs_raise():
    envs = make_vec(3)
    envs.reset(seed=0)
    with pytest.raises(ValueError, match=r"sub-environments \[1\]"):
        envs.step(np.array([[0.0], [np.nan], [0.0]], dtype=np.float32))
    for shape in ((2, 1), (3, 1, 1), (1, 3), (3, 2), (6,)):  # (N, m) or (N,) only
        with pytest.raises(ValueError, match="shape"):
            envs.step(np.zeros(shape, dtype=np.float32))
    envs.step(np.zeros(3, dtype=np.float32))
    with pytest.raises(ValueError, match="bogus"):
        envs.reset(options={"bogus": 1})
    with pytest.raises(ValueError, match="C_m_alpha_scale"):
        envs.reset(options={"C_m_alpha_scale": np.array([1.0, 5.0, 1.0])})
    with pytest.raises(ValueError, match="max_episode_steps"):
        make_vec(2, dt=0.2)  # the registered limit is for dt = 0.1 s
    with pytest.raises(ValueError, match="num_envs"):
        ReentryPitchVectorEnv(num_envs=0)


def test_turbulence_noise_and_randomisation_stay_in_the_spaces():
    envs = make_vec(16, turbulence="severe", sensor_noise=0.5 * DEG, randomize=True, **SHORT)
    obs, _ = envs.reset(seed=1)
    for _ in range(60):
        obs, r, _te, _tr, info = envs.step(envs.action_space.sample())
        assert envs.observation_space.contains(obs)
        assert np.all(np.isfinite(r)) and info["_state"].all()


def test_render_gives_one_frame_per_env():
    envs = make_vec(2, render_mode="rgb_array", **SHORT)
    envs.reset(seed=0)
    for _ in range(25):  # through an autoreset
        envs.step(envs.action_space.sample())
    frames = envs.render()
    assert len(frames) == 2
    for f in frames:
        assert f.dtype == np.uint8 and f.ndim == 3 and f.shape[2] == 3
    envs.close()
