"""The minor-circle native vector envs: equality with N scalar envs, conventions and errors."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from gymnasium.wrappers.vector import RecordEpisodeStatistics
from rollouts import scalar_run, vector_run

import hypergym  # noqa: F401
from hypergym.envs import (
    MinorCircleLateralVectorEnv,
    MinorCircleLongitudinalVectorEnv,
    MinorCircleVectorEnv,
)
from hypergym.models.minor_circle_plant import MC_SCALE_KEYS

LONG, LAT, COUPLED = ("hypergym/MinorCircleLongitudinal-v0", "hypergym/MinorCircleLateral-v0",
                      "hypergym/MinorCircle-v0")
DEG = math.pi / 180
FAST = {"eps": 1e-2, "dt": 0.05}  # a 5.6 s program of 112 steps: autoresets within a test
NOISY = {**FAST, "turbulence": "severe", "randomize": True, "sensor_noise": 1e-3}
INFO_KEYS = ("state", "t", "cost_state", "cost_control", "controls")


def make_vec(env_id, n, **kwargs):
    return gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)


def _actions(n, m, steps, seed=0):
    """Gentle commands for the first half of the envs (they truncate), violent for the rest."""
    rng = np.random.default_rng(seed)
    amplitude = np.where(np.arange(n) < n // 2, 0.02, 1.0)[None, :, None]
    return (amplitude * rng.uniform(-1, 1, size=(steps, n, m))).astype(np.float32)


def test_make_vec_gives_the_native_vector_env():
    for env_id, cls, shape in ((LONG, MinorCircleLongitudinalVectorEnv, (1, 8)),
                               (LAT, MinorCircleLateralVectorEnv, (2, 8)),
                               (COUPLED, MinorCircleVectorEnv, (3, 12))):
        envs = make_vec(env_id, 8, **FAST)
        assert type(envs.unwrapped) is cls
        assert envs.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
        scalar = gym.make(env_id, **FAST)
        assert envs.single_action_space == scalar.action_space
        assert envs.single_observation_space == scalar.observation_space
        assert envs.action_space.shape == (8, shape[0])
        assert envs.observation_space.shape == (8, shape[1])
        obs, info = envs.reset(seed=0)
        assert obs.dtype == np.float32 and envs.observation_space.contains(obs)
        assert set(info["scales"]) >= set(MC_SCALE_KEYS) and info["_state"].all()
        obs, r, te, tr, info = envs.step(envs.action_space.sample())
        assert envs.observation_space.contains(obs)
        assert r.shape == te.shape == tr.shape == (8,) and r.dtype == np.float64
        assert info["state"].shape == (8, shape[1] - 4)
        assert info["controls"].shape == (8, shape[0])
        assert envs.unwrapped.n_steps == scalar.unwrapped.n_steps == 112
        assert envs.spec.id == env_id and envs.spec.kwargs["num_envs"] == 8


@pytest.mark.parametrize(("env_id", "kwargs"), [
    (LAT, NOISY),
    (COUPLED, NOISY),
    (LONG, {**NOISY, "thrust": True}),
    (LAT, {**FAST, "turbulence": "severe", "sensor_noise": (1e-3, 2e-3, 1e-3, 5e-3),
           "max_episode_steps": 40}),
])
def test_vector_env_equals_scalar_envs_bit_for_bit(env_id, kwargs):
    """Turbulence, sensor noise and randomisation on, through both kinds of autoreset."""
    n, seed = 4, 100
    m = gym.make(env_id, **{k: v for k, v in kwargs.items() if k != "max_episode_steps"}
                 ).action_space.shape[0]
    actions = _actions(n, m, 260)
    vec = vector_run(env_id, n, seed, actions, INFO_KEYS, **kwargs)
    ref = scalar_run(env_id, n, seed, actions, INFO_KEYS, **kwargs)
    assert len(vec) == len(ref)
    for x, y in zip(vec, ref, strict=True):
        np.testing.assert_array_equal(x, y)
    terminated, truncated = np.array(vec[5::9]), np.array(vec[6::9])
    assert terminated.any() and truncated.sum() >= 2  # both kinds of autoreset were exercised


def test_vector_env_equals_gymnasium_sync_vector_env():
    """Gymnasium's own vectorisation of the scalar env is the reference, autoresets included."""
    n, seed = 3, 7
    actions = _actions(n, 2, 150, seed=1)
    native = make_vec(LAT, n, **NOISY)
    sync = gym.make_vec(LAT, num_envs=n, vectorization_mode="sync", **NOISY)
    assert sync.metadata["autoreset_mode"] is native.metadata["autoreset_mode"]
    for x, y in zip(native.reset(seed=seed)[:1], sync.reset(seed=seed)[:1], strict=True):
        np.testing.assert_array_equal(x, y)
    for a in actions:
        for x, y in zip(native.step(a)[:4], sync.step(a)[:4], strict=True):
            np.testing.assert_array_equal(x, y)


def test_same_seed_gives_the_same_run_and_another_seed_another():
    actions = _actions(4, 2, 130)
    a = vector_run(LAT, 4, 3, actions, INFO_KEYS, **NOISY)
    b = vector_run(LAT, 4, 3, actions, INFO_KEYS, **NOISY)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)
    c = vector_run(LAT, 4, 4, actions, INFO_KEYS, **NOISY)
    assert not np.array_equal(a[0], c[0]) and not np.array_equal(a[-9], c[-9])
    # a list of seeds is a seed per sub-environment; seed=None draws fresh ones
    envs = make_vec(LAT, 2, **FAST)
    obs, _ = envs.reset(seed=[3, 4])
    np.testing.assert_array_equal(obs, make_vec(LAT, 2, **FAST).reset(seed=3)[0])
    obs2, _ = envs.reset()
    assert not np.array_equal(obs, obs2)


def test_per_env_options_and_the_scales_they_set():
    n = 3
    envs = make_vec(LAT, n, **FAST)
    x0 = np.array([[1.0, 0.0, 0.0, 0.5], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.5, 1.0]]) * DEG
    moment = np.array([0.9, 1.0, 1.1])
    _, info = envs.reset(seed=0, options={"initial_state": x0, "moment_scale": moment,
                                          "density_scale": 1.1})
    np.testing.assert_array_equal(info["state"], x0)
    np.testing.assert_array_equal(info["scales"]["moment_scale"], moment)
    np.testing.assert_array_equal(info["scales"]["density_scale"], [1.1] * n)
    np.testing.assert_array_equal(envs.unwrapped.scales[:, 1], [1.0] * n)
    acts = np.full((n, 2), 0.01, dtype=np.float32)
    got = np.array([envs.step(acts)[4]["state"] for _ in range(70)])  # past a chunk boundary
    for i in range(n):
        e = gym.make(LAT, **FAST)
        e.reset(seed=i, options={"initial_state": x0[i], "moment_scale": moment[i],
                                 "density_scale": 1.1})
        ref = np.array([e.step(acts[i])[4]["state"] for _ in range(70)])
        np.testing.assert_array_equal(got[:, i], ref)


def test_bad_inputs_raise_naming_them():
    envs = make_vec(LAT, 3, **FAST)
    with pytest.raises(RuntimeError, match="reset"):
        envs.step(np.zeros((3, 2), dtype=np.float32))
    envs.reset(seed=0)
    bad = np.zeros((3, 2), dtype=np.float32)
    bad[1, 0] = np.nan
    with pytest.raises(ValueError, match=r"sub-environments \[1\] are not finite"):
        envs.step(bad)
    bad[1, 0], bad[2, 1] = 0.0, np.inf
    with pytest.raises(ValueError, match=r"sub-environments \[2\]"):
        envs.step(bad)
    for shape in ((2, 2), (3, 1), (3,), (6,), (3, 2, 1)):
        with pytest.raises(ValueError, match="shape"):
            envs.step(np.zeros(shape, dtype=np.float32))
    with pytest.raises(ValueError, match="bogus"):
        envs.reset(options={"bogus": 1})
    with pytest.raises(ValueError, match="moment_scale"):
        envs.reset(options={"moment_scale": np.array([1.0, 5.0, 1.0])})
    with pytest.raises(ValueError, match="initial_state"):
        envs.reset(options={"initial_state": np.ones((3, 4))})
    with pytest.raises(ValueError, match=r"seed must be .* sequence of 3"):
        envs.reset(seed=[1, 2])
    with pytest.raises(ValueError, match="max_episode_steps"):
        make_vec(LAT, 2, max_episode_steps=113, **FAST)
    with pytest.raises(ValueError, match="num_envs"):
        MinorCircleLateralVectorEnv(num_envs=0)
    with pytest.raises(ValueError, match="render_mode"):
        make_vec(LAT, 2, render_mode="human")
    with pytest.raises(ValueError, match="thrust"):
        make_vec(LAT, 2, thrust=True)
    with pytest.raises(TypeError, match="wingspan"):
        make_vec(LAT, 2, wingspan=3.0)
    # a one-input loop also takes actions of shape (N,)
    envs = make_vec(LONG, 2, **FAST)
    envs.reset(seed=0)
    envs.step(np.zeros(2, dtype=np.float32))


def test_truncation_at_the_end_of_the_program_and_episode_statistics():
    n = 4
    envs = RecordEpisodeStatistics(make_vec(LONG, n, **FAST))
    envs.reset(seed=0, options={"initial_state": np.zeros(4)})
    lengths = []
    for k in range(2 * 112 + 1):
        _, r, te, tr, info = envs.step(np.zeros((n, 1), dtype=np.float32))
        assert not te.any()
        assert tr.all() == (k in (111, 224)) and (tr.any() == tr.all())
        if k == 112:  # the autoreset step
            assert np.all(r == 0.0) and np.all(info["t"] == 0.0)
        if "episode" in info:
            lengths.append(info["episode"]["l"][info["_episode"]])
    np.testing.assert_array_equal(np.concatenate(lengths), [112] * (2 * n))


def test_observations_stay_in_the_space_with_every_disturbance():
    envs = make_vec(COUPLED, 16, **NOISY)
    envs.action_space.seed(0)
    obs, _ = envs.reset(seed=1)
    for _ in range(130):
        obs, r, _te, _tr, info = envs.step(envs.action_space.sample())
        assert envs.observation_space.contains(obs)
        assert np.all(np.isfinite(r)) and info["_state"].all()


def test_render_gives_one_frame_per_env():
    envs = make_vec(LAT, 2, render_mode="rgb_array", **FAST)
    envs.reset(seed=0)
    envs.action_space.seed(0)
    for _ in range(120):  # through an autoreset at the end of the program
        envs.step(envs.action_space.sample())
    frames = envs.render()
    assert len(frames) == 2
    for f in frames:
        assert f.dtype == np.uint8 and f.ndim == 3 and f.shape[2] == 3 and f.std() > 0
    envs.close()
