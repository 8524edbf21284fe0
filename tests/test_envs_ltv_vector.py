"""The one native vector env: equal to N scalar envs and to SyncVectorEnv, bit for bit, for
every registered id with turbulence, randomisation, sensor noise and task windows on; one
seeding rule and one action rule for all."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import SyncVectorEnv
from rollouts import scalar_run, vector_run

import hypergym  # noqa: F401
from hypergym.envs import ENV_IDS

# short programs and windows, so that terminations, truncations and autoresets all happen
FAST = {"hypergym/ReentryPitch-v0": {"dt": 0.5, "max_episode_steps": 2220}}
DEFAULT_FAST = {"eps": 1e-2}
NOISY = {"turbulence": "severe", "randomize": True, "sensor_noise": 1e-3}
N = 3
STEPS = 160


def kwargs(env_id, **extra):
    return {**FAST.get(env_id, DEFAULT_FAST), **NOISY, **extra}


def actions(n_actions, seed=0):
    """Gentle commands, then full deflections of random sign (the envs diverge), then gentle."""
    rng = np.random.default_rng(seed)
    a = 0.02 * rng.uniform(-1, 1, size=(STEPS, N, n_actions))
    a[60:100] = rng.choice([-1.0, 1.0], size=(N, n_actions))
    return a.astype(np.float32)


def assert_same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        x, y = np.asarray(x), np.asarray(y)
        assert x.shape == y.shape
        assert x.astype(y.dtype).tobytes() == y.tobytes()


@pytest.mark.parametrize("env_id", ENV_IDS)
@pytest.mark.parametrize("window", [None, (0.0, 2.0, 3.0)])
def test_vector_env_equals_n_scalar_envs_bit_for_bit(env_id, window):
    kw = kwargs(env_id, window=window)
    acts = actions(gym.make(env_id, **kw).action_space.shape[0])
    ref = scalar_run(env_id, N, 11, acts, **kw)
    got = vector_run(env_id, N, 11, acts, **kw)
    assert_same(got, ref)
    ended = np.array(got[4::5]) | np.array(got[5::5])  # terminated | truncated
    assert ended.sum() >= N, "too few episode ends: the test would not cover autoresets"


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_vector_env_equals_gymnasium_sync_vector_env(env_id):
    kw = kwargs(env_id)
    native = gym.make_vec(env_id, num_envs=N, vectorization_mode="vector_entry_point", **kw)
    sync = SyncVectorEnv([lambda: gym.make(env_id, **kw) for _ in range(N)])
    a_obs, _ = native.reset(seed=3)
    b_obs, _ = sync.reset(seed=3)
    assert a_obs.tobytes() == b_obs.tobytes()
    for a in actions(native.single_action_space.shape[0], seed=1):
        for x, y in zip(native.step(a)[:4], sync.step(a)[:4], strict=True):
            assert np.asarray(x).tobytes() == np.asarray(y, dtype=np.asarray(x).dtype).tobytes()


@pytest.mark.parametrize("seed", ["123", 1.5, 2.0, True, [1, 2], [1, 2, "3"], -1, {"a": 1}])
def test_bad_seeds_are_refused_naming_the_seed(seed):
    envs = gym.make_vec("hypergym/MinorCircleLateral-v0", num_envs=N, eps=1e-2,
                        vectorization_mode="vector_entry_point")
    with pytest.raises(ValueError, match="seed"):
        envs.reset(seed=seed)


def test_numpy_integer_seeds_are_accepted():
    envs = gym.make_vec("hypergym/MinorCircleLateral-v0", num_envs=N, eps=1e-2,
                        vectorization_mode="vector_entry_point")
    a, _ = envs.reset(seed=np.int64(5))
    b, _ = envs.reset(seed=[5, 6, np.int32(7)])
    c, _ = envs.reset(seed=np.array([5, 6, 7]))
    assert a.tobytes() == b.tobytes() == c.tobytes()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_one_action_rule_for_every_vector_env(env_id):
    envs = gym.make_vec(env_id, num_envs=N, vectorization_mode="vector_entry_point",
                        **FAST.get(env_id, DEFAULT_FAST))
    envs.reset(seed=0)
    m = envs.single_action_space.shape[0]
    envs.step(np.zeros((N, m), dtype=np.float32))
    envs.step(np.zeros((N, m), dtype=np.float64).tolist())
    if m == 1:
        envs.step(np.zeros(N))
    bad_shapes = [(N, m, 1), (m * N,), (N + 1, m)] + ([(m, N)] if m != N else [])
    for shape in bad_shapes:
        if m == 1 and shape == (N,):
            continue
        with pytest.raises(ValueError, match="shape"):
            envs.step(np.zeros(shape))
    for bad in (np.zeros((N, m), dtype=bool), np.full((N, m), "0"),
                np.zeros((N, m), dtype=complex)):
        with pytest.raises(ValueError, match="real"):
            envs.step(bad)
    nan = np.zeros((N, m))
    nan[1, 0] = np.nan
    with pytest.raises(ValueError, match=r"sub-environments \[1\]"):
        envs.step(nan)


def test_vector_env_renders_a_frame_per_sub_environment():
    envs = gym.make_vec("hypergym/MinorCircleLateral-v0", num_envs=2, eps=1e-2,
                        vectorization_mode="vector_entry_point", render_mode="rgb_array")
    envs.reset(seed=0)
    for _ in range(3):
        envs.step(np.zeros((2, 2), dtype=np.float32))
    frames = envs.render()
    assert len(frames) == 2
    assert all(f.ndim == 3 and f.shape[2] == 3 and f.dtype == np.uint8 for f in frames)
    assert frames[0].std() > 0
