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
FAST = {"hypergym/ReentryPitch-v0": {"dt": 0.5, "max_episode_steps": 2220},
        "hypergym/ReentryLateral-v0": {"dt": 0.5}, "hypergym/Reentry-v0": {"dt": 0.5}}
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


def test_reset_subenvs_resets_those_as_scalar_envs_and_leaves_the_others_alone():
    env_id = "hypergym/MinorCircleLateral-v0"
    kw = kwargs(env_id, window=(0.0, 2.0, 3.0))
    m = gym.make(env_id, **kw).action_space.shape[0]
    acts = actions(m, seed=2)[:30]

    def run(reset_at):
        envs = gym.make_vec(env_id, num_envs=N, vectorization_mode="vector_entry_point", **kw)
        out = [envs.reset(seed=4)[0]]
        for t, a in enumerate(acts):
            if t == reset_at:
                obs, info = envs.unwrapped.reset_subenvs([2, 0], seeds=[40, None])
                out.append((obs, info))
            out.append(envs.step(a))
        return out

    plain, mixed = run(None), run(10)
    # the others' steps (sub-environment 1) go on as if nothing happened
    for t in range(30):
        a, b = plain[1 + t], mixed[1 + t + (t >= 10)]
        for x, y in zip(a[:4], b[:4], strict=True):
            assert np.asarray(x)[1].tobytes() == np.asarray(y)[1].tobytes()
    # sub-environment 2 is a scalar env reset with seed 40, sub-environment 0 goes on with its
    # own generator (a scalar env's reset() without a seed) after 10 steps
    obs, info = mixed[11]
    ref2 = gym.make(env_id, **kw)
    ref0 = gym.make(env_id, **kw)
    ref0.reset(seed=4)
    for a in acts[:10]:
        _, _, te, tr, _ = ref0.step(a[0])
        assert not (te or tr)  # (the gentle commands of the first steps)
    for j, (i, ref, seed) in enumerate([(2, ref2, 40), (0, ref0, None)]):
        o, inf = ref.reset(seed=seed)
        assert obs[j].tobytes() == o.tobytes()
        assert info["state"][j].tobytes() == inf["state"].tobytes() and info["t"][j] == inf["t"]
        assert tuple(v[j] for v in info["scales"].values()) == tuple(inf["scales"].values())
        for t in range(10, 30):  # the next steps are ordinary ones, not a NEXT_STEP reset
            step = mixed[1 + t + 1]
            o, r, te, tr, _ = ref.step(acts[t][i])
            assert step[0][i].tobytes() == o.tobytes() and step[1][i] == r
            assert (step[2][i], step[3][i]) == (te, tr)
            if te or tr:
                break


def test_reset_subenvs_refuses_bad_indices_seeds_and_options():
    envs = gym.make_vec("hypergym/MinorCircleLateral-v0", num_envs=N, eps=1e-2,
                        vectorization_mode="vector_entry_point").unwrapped
    with pytest.raises(RuntimeError, match="reset"):
        envs.reset_subenvs([0])
    envs.reset_subenvs(range(N))  # every sub-environment: a first reset from OS entropy
    for bad in ([0, 0], [N], [-1], [0.5], [True], 1, [[0]], ["0"]):
        with pytest.raises(ValueError, match="indices"):
            envs.reset_subenvs(bad)
    for seeds in ([-1], [1.5], ["1"], [1, 2]):
        with pytest.raises(ValueError, match="seed"):
            envs.reset_subenvs([1], seeds=seeds)
    with pytest.raises(ValueError, match="unknown reset option"):
        envs.reset_subenvs([1], options=[{"bad": 1}])
    obs, info = envs.reset_subenvs([], seeds=[])
    assert obs.shape == (0, envs.single_observation_space.shape[0])
    assert info["state"].shape[0] == info["t"].shape[0] == 0


def test_reset_subenvs_restarts_the_frames_of_those_it_resets():
    envs = gym.make_vec("hypergym/MinorCircleLateral-v0", num_envs=2, eps=1e-2,
                        vectorization_mode="vector_entry_point", render_mode="rgb_array")
    envs.reset(seed=0)
    for _ in range(3):
        envs.step(np.zeros((2, 2), dtype=np.float32))
    envs.unwrapped.reset_subenvs([1])
    assert envs.unwrapped._starts.tolist() == [0, 3]
    u = envs.unwrapped._history[-1][2]
    assert np.isnan(u[1]).all() and not np.isnan(u[0]).any()
    envs.step(np.zeros((2, 2), dtype=np.float32))
    frames = envs.render()
    assert len(frames) == 2 and all(f.dtype == np.uint8 for f in frames)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_transitions_of_a_sub_environment_are_its_scalar_envs(env_id):
    """Randomised: each sub-environment's discrete model is the scalar env's with its seed."""
    kw = kwargs(env_id, randomize=True)
    kw.pop("max_episode_steps", None)
    venv = gym.make_vec(env_id, num_envs=3, vectorization_mode="vector_entry_point",
                        max_episode_steps=None, **kw)
    venv.reset(seed=[4, 9, 4])
    env = gym.make(env_id, max_episode_steps=None, disable_env_checker=True, **kw)
    for i, seed in enumerate([4, 9, 4]):
        env.reset(seed=seed)
        for a, b in zip(venv.unwrapped.transitions(i), env.unwrapped.transitions(), strict=True):
            np.testing.assert_array_equal(a, b)
    phi = [venv.unwrapped.transitions(i)[0] for i in range(3)]
    assert np.array_equal(phi[0], phi[2]) and not np.array_equal(phi[0], phi[1])
