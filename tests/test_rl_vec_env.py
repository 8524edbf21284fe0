"""The SB3 VecEnv over the native vector env: bit for bit a DummyVecEnv of scalar envs (same-step
autoresets, terminal observations, time-limit flags, infos, reset infos, seeds and options),
deterministic, and a VecEnv that SB3's wrappers and algorithms accept."""

from __future__ import annotations

import re

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from gymnasium.wrappers import TimeLimit
from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor, VecNormalize

import hypergym  # noqa: F401
from controllers.rl import NativeVecEnv, make_vec_env

REENTRY = "hypergym/ReentryPitch-v0"
LATERAL = "hypergym/MinorCircleLateral-v0"
NOISY = {"turbulence": "severe", "randomize": True, "sensor_noise": 1e-3}
# windows short enough that every sub-environment ends several episodes
CASES = {
    REENTRY: ({**NOISY, "window": (0.0, 500.0, 5.0)}, 4, 240,
              [{"start": 30.0}, {}, {"initial_state": [0.001, -0.002]}, {}]),
    LATERAL: ({"eps": 1e-2, "turbulence": "severe", "sensor_noise": 1e-3,
               "window": (0.0, 2.0, 1.0)}, 3, 150, [{}, {"start": 0.5}, {}]),
}


def assert_same(a, b, where=""):
    a, b = np.asarray(a), np.asarray(b)
    assert (a.dtype, a.shape) == (b.dtype, b.shape), where
    assert a.tobytes() == b.tobytes(), where


def assert_same_info(got, ref, where=""):
    assert set(got) == set(ref), f"{where}: keys {sorted(set(got) ^ set(ref))}"
    for key, value in ref.items():
        if isinstance(value, dict):
            assert_same_info(got[key], value, f"{where}[{key}]")
        else:
            assert type(got[key]) is type(value), f"{where}[{key}]"
            assert_same(got[key], value, f"{where}[{key}]")


def actions(rng, n, m, t):
    """40 steps of gentle commands, then 40 of full deflections (the envs diverge), and so on.

    The deflections hold a sign per sub-environment and burst (one per ``t // 80``).
    """
    if t % 80 < 40:
        return (0.05 * rng.uniform(-1.0, 1.0, size=(n, m))).astype(np.float32)
    sign = np.random.default_rng(t // 80).choice([-1.0, 1.0], size=(n, m))
    return sign.astype(np.float32)


@pytest.mark.parametrize("env_id", list(CASES))
def test_equals_dummy_vec_env_bit_for_bit(env_id):
    kw, n, steps, options = CASES[env_id]
    ref = DummyVecEnv([lambda: gym.make(env_id, **kw) for _ in range(n)])
    got = make_vec_env(env_id, n, env_kwargs=kw)
    m = got.action_space.shape[0]
    assert got.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    assert got.observation_space == ref.observation_space
    assert got.action_space == ref.action_space
    ref.seed(11)
    got.seed(11)
    assert_same(got.reset(), ref.reset(), "reset")
    rng = np.random.default_rng(0)
    ends = np.zeros(n, dtype=int)
    flags = set()
    for t in range(steps):
        if t == steps // 2:  # seeded reset with per-env options mid-run
            for venv in (got, ref):
                venv.seed(5)
                venv.set_options(options)
            assert_same(got.reset(), ref.reset(), f"reset at {t}")
        if t == steps // 2 + 25:  # an unseeded reset: the generators go on
            assert_same(got.reset(), ref.reset(), f"reset at {t}")
        a = actions(rng, n, m, t)
        obs, rew, dones, infos = got.step(a)
        r_obs, r_rew, r_dones, r_infos = ref.step(a)
        assert_same(obs, r_obs, f"obs at {t}")
        assert_same(rew, r_rew, f"rewards at {t}")
        assert_same(dones, r_dones, f"dones at {t}")
        for i in range(n):
            assert_same_info(infos[i], r_infos[i], f"info {i} at {t}")
            assert_same_info(got.reset_infos[i], ref.reset_infos[i], f"reset info {i} at {t}")
            assert ("terminal_observation" in infos[i]) == bool(dones[i])
            if dones[i]:
                flags.add(infos[i]["TimeLimit.truncated"])
        ends += dones
    assert obs.dtype == np.float32 and rew.dtype == np.float32 and dones.dtype == bool
    assert (ends >= 2).all(), f"too few autoresets in some sub-environments: {ends}"
    assert flags == {True, False}, "both terminations and truncations should occur"


def test_time_limit_truncates_as_the_scalar_env_time_limit():
    kw = {"dt": 0.5, "max_episode_steps": 7, "turbulence": "light"}
    ref = DummyVecEnv([lambda: gym.make(REENTRY, **kw) for _ in range(2)])
    got = make_vec_env(REENTRY, 2, env_kwargs={"dt": 0.5, "turbulence": "light"},
                       max_episode_steps=7)
    assert ref.env_is_wrapped(TimeLimit) == [True, True]
    ref.seed(0)
    got.seed(0)
    assert_same(got.reset(), ref.reset())
    for t in range(16):
        a = np.zeros((2, 1), dtype=np.float32)
        obs, rew, dones, infos = got.step(a)
        r_obs, r_rew, r_dones, r_infos = ref.step(a)
        assert_same(obs, r_obs)
        assert_same(rew, r_rew)
        assert dones.tolist() == r_dones.tolist() == [t % 7 == 6] * 2
        for i in range(2):
            assert_same_info(infos[i], r_infos[i])
            assert infos[i]["TimeLimit.truncated"] == (t % 7 == 6)


def test_same_seed_gives_the_same_run_and_another_seed_another():
    kw, n, _, _ = CASES[REENTRY]

    def run(seed):
        venv = make_vec_env(REENTRY, n, seed=seed, env_kwargs=kw)
        out = [venv.reset()]
        rng = np.random.default_rng(1)
        for t in range(80):
            obs, rew, dones, infos = venv.step(actions(rng, n, 1, t))
            out += [obs, rew, dones, *(i.get("terminal_observation", np.zeros(0)) for i in infos)]
        return out

    a, b, c = run(3), run(3), run(4)
    for x, y in zip(a, b, strict=True):
        assert_same(x, y)
    assert a[0].tobytes() != c[0].tobytes()


def test_sub_environment_i_is_the_scalar_env_seeded_seed_plus_i():
    venv = make_vec_env(LATERAL, 3, seed=20, env_kwargs={"eps": 1e-2, "sensor_noise": 1e-3})
    obs = venv.reset()
    for i in range(3):
        ref, _ = gym.make(LATERAL, eps=1e-2, sensor_noise=1e-3).reset(seed=20 + i)
        assert_same(obs[i], ref)


def test_vec_env_interface():
    venv = make_vec_env(LATERAL, 3, seed=0, env_kwargs={"eps": 1e-2, **NOISY})
    assert isinstance(venv, NativeVecEnv) and venv.num_envs == 3
    obs = venv.reset()
    assert obs.shape == (3, *venv.observation_space.shape)
    assert all(venv.observation_space.contains(o) for o in obs)
    assert set(venv.reset_infos[0]) == {"state", "t", "scales"}
    # attributes: shared ones, and per-sub-environment scale factors as the scalar env's tuple
    assert venv.get_attr("render_mode") == [None] * 3
    assert venv.get_attr("num_envs", indices=[0, -1]) == [3, 3]
    scales = venv.get_attr("scales")
    assert [tuple(r["scales"].values()) for r in venv.reset_infos] == scales
    assert venv.get_attr("scales", indices=2) == [scales[2]]
    assert venv.has_attr("config") and not venv.has_attr("no_such_attribute")
    with pytest.raises(IndexError, match="out of range"):
        venv.get_attr("render_mode", indices=[3])
    venv.set_attr("tag", "x")
    assert venv.get_attr("tag") == ["x"] * 3
    with pytest.raises(ValueError, match="indices=None"):
        venv.set_attr("tag", "y", indices=[0])
    assert venv.env_is_wrapped(TimeLimit) == [False] * 3
    with pytest.warns(UserWarning, match="render_mode"):
        assert venv.env_method("render", indices=[1]) == [None]
    # env_method("reset") resets sub-environments as the scalar env's reset does
    (o1, i1), = venv.env_method("reset", seed=9, indices=[1])
    ref_obs, ref_info = gym.make(LATERAL, eps=1e-2, **NOISY).reset(seed=9)
    assert_same(o1, ref_obs)
    assert_same_info(i1, ref_info)
    with pytest.raises(ValueError, match="indices=None"):
        venv.env_method("close", indices=[0])
    # SB3's wrappers take it
    wrapped = VecNormalize(VecMonitor(venv))
    wrapped.reset()
    episodes = 0
    for _ in range(80):
        _, rew, _, infos = wrapped.step(np.full((3, 2), 0.5, dtype=np.float32))
        episodes += sum("episode" in info for info in infos)
        assert rew.shape == (3,) and np.isfinite(rew).all()
    assert episodes >= 1
    wrapped.close()


def test_bad_input_is_refused_clearly():
    venv = make_vec_env(REENTRY, 2, seed=0, env_kwargs={"window": (0.0, 10.0, 1.0)})
    venv.reset()
    for shape in [(2, 2), (3, 1), (2, 1, 1), (1,)]:
        with pytest.raises(ValueError, match=rf"shape \(2, 1\) or \(2,\).*got shape "
                                             rf"{re.escape(str(shape))}"):
            venv.step(np.zeros(shape, dtype=np.float32))
    venv.step(np.zeros(2))  # (num_envs,) for one action
    with pytest.raises(ValueError, match="not finite"):
        venv.step(np.array([[0.0], [np.nan]]))
    with pytest.raises(RuntimeError, match="step_async"):
        venv.step_wait()
    with pytest.raises(ValueError, match="unknown reset option"):
        venv.set_options({"no_such_option": 1})
        venv.reset()
    with pytest.raises(TypeError, match="native hypergym vector env"):
        NativeVecEnv(gym.make_vec(REENTRY, num_envs=2, vectorization_mode="sync"))


def test_renders_one_frame_per_sub_environment():
    venv = make_vec_env(LATERAL, 2, seed=0, env_kwargs={"eps": 1e-2, "window": (0.0, 1.0, 0.2)},
                        render_mode="rgb_array")
    venv.reset()
    ended = False
    for _ in range(6):
        ended |= venv.step(np.zeros((2, 2), dtype=np.float32))[2].any()
    assert ended
    frames = venv.get_images()
    assert len(frames) == 2
    assert all(f.ndim == 3 and f.shape[2] == 3 and f.dtype == np.uint8 for f in frames)
    tiled = venv.render("rgb_array")
    assert tiled.ndim == 3 and tiled.shape[0] * tiled.shape[1] >= 2 * frames[0].shape[0] * \
        frames[0].shape[1]
    quiet = make_vec_env(LATERAL, 2, env_kwargs={"eps": 1e-2})
    with pytest.warns(UserWarning, match="rgb_array"):
        assert quiet.get_images() == [None, None]


def test_ppo_learns_on_it():
    from stable_baselines3 import PPO

    venv = make_vec_env(REENTRY, 2, seed=0, env_kwargs={"window": (0.0, 100.0, 2.0)})
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=32, n_epochs=1, seed=0,
                device="cpu")
    model.learn(64)
    assert model.num_timesteps == 64

