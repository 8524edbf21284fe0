"""Bad input to the environments gets a clear error naming the bad value; numpy scalars pass."""

from __future__ import annotations

import tracemalloc

import gymnasium as gym
import numpy as np
import pytest

import hypergym  # noqa: F401
from hypergym.envs import ENV_IDS
from hypergym.envs.validate import positive_int
from hypergym.models.discretize import MAX_STEPS, EpisodeGrid

LAT = "hypergym/MinorCircleLateral-v0"
PITCH = "hypergym/ReentryPitch-v0"


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_step_after_termination_raises(env_id):
    env = gym.make(env_id, max_episode_steps=None)
    env.reset(seed=0)
    m = env.action_space.shape[0]
    terminated = False
    for _ in range(5000):
        _, _, terminated, truncated, _ = env.step(np.ones(m, dtype=np.float32))
        if terminated or truncated:
            break
    assert terminated
    with pytest.raises(RuntimeError, match="terminated"):
        env.step(np.zeros(m, dtype=np.float32))
    env.reset(seed=1)  # and a reset starts again
    env.step(np.zeros(m, dtype=np.float32))


@pytest.mark.parametrize("kwargs", [
    {"eps": np.float32(1e-3)},
    {"r_bar": np.float32(0.5)},
    {"r_bar": np.int64(1)},
    {"dt": np.float64(0.05)},
    {"altitude": np.int64(33000)},
])
def test_numpy_scalars_are_accepted(kwargs):
    env = gym.make(LAT, **kwargs)
    env.reset(seed=0)
    env.step(np.zeros(2, dtype=np.float32))


def test_numpy_scalars_give_the_same_env_as_python_numbers():
    a = gym.make(LAT, r_bar=np.int64(1), dt=np.float32(0.25))
    b = gym.make(LAT, r_bar=1.0, dt=float(np.float32(0.25)))
    assert a.reset(seed=3)[0].tobytes() == b.reset(seed=3)[0].tobytes()


@pytest.mark.parametrize(("env_id", "kwargs", "name"), [
    (LAT, {"dt": "0.1"}, "dt"),
    (LAT, {"dt": None}, "dt"),
    (LAT, {"dt": 1 + 0j}, "dt"),
    (LAT, {"r_bar": True}, "r_bar"),
    (LAT, {"r_bar": "0.5"}, "r_bar"),
    (LAT, {"eps": float("nan")}, "eps"),
    (LAT, {"eps": 0}, "eps"),
    (LAT, {"r_bar": 1.5}, "r_bar"),
    (LAT, {"thrust": 1}, "thrust"),
    (LAT, {"Q": [1, 2, 3]}, "Q"),
    (LAT, {"R": "1"}, "R"),
    (LAT, {"limits": [1, 2]}, "limits"),
    (LAT, {"sensor_noise": -1.0}, "sensor_noise"),
    (LAT, {"turbulence": "strong"}, "turbulence"),
    ("hypergym/MinorCircle-v0", {"loop": "pitch"}, "loop"),
    (PITCH, {"dt": "0.1"}, "dt"),
    (PITCH, {"Q": [1, 2, 3]}, "Q"),
    (PITCH, {"fidelity": "exact"}, "fidelity"),
    (PITCH, {"start_dynamic_pressure": "20"}, "start_dynamic_pressure"),
    (PITCH, {"initial_bounds": (1.0, 0.0)}, "initial_bounds"),
])
def test_bad_make_kwargs_are_refused_naming_them(env_id, kwargs, name):
    with pytest.raises(ValueError, match=name):
        gym.make(env_id, **kwargs)


@pytest.mark.parametrize("env_id", [PITCH, LAT])
def test_unknown_make_kwarg_is_a_type_error_naming_it(env_id):
    with pytest.raises(TypeError, match="colour"):
        gym.make(env_id, colour="red")


@pytest.mark.parametrize("dt", [1e-6, 1e-300, 5e-324])
@pytest.mark.parametrize("env_id", [PITCH, LAT])
def test_grids_past_the_step_limit_are_refused_up_front(env_id, dt):
    gym.make(env_id)  # the nominal profiles are built (and cached) outside the measurement
    tracemalloc.start()
    with pytest.raises(ValueError, match=r"dt=.*steps.*limit"):
        gym.make(env_id, dt=dt)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    # refused before the grid is built: 10 million steps of float64 would be 80 MB
    assert peak < 8e6


def test_episode_grid_limit():
    grid = EpisodeGrid.span(0.0, 10.0, 1e-6)
    assert grid.n_steps == 10_000_000 == MAX_STEPS
    with pytest.raises(ValueError, match="limit"):
        EpisodeGrid.span(0.0, 10.0, 0.99e-6)


@pytest.mark.parametrize("env_id", [PITCH, LAT])
@pytest.mark.parametrize("action", [True, "0.1", 0.1 + 0j, None, [np.nan], [np.inf],
                                    [1.0, 2.0, 3.0]])
def test_bad_actions_are_refused(env_id, action):
    env = gym.make(env_id, disable_env_checker=True)
    env.reset(seed=0)
    m = env.action_space.shape[0]
    if isinstance(action, list) and len(action) == 1:
        action = action * m
    if isinstance(action, bool | str | complex) or action is None:
        action = [action] * m if m > 1 else action
    with pytest.raises(ValueError, match="action"):
        env.step(action)


@pytest.mark.parametrize("env_id", [PITCH, LAT])
def test_numpy_and_python_actions_are_accepted_alike(env_id):
    env = gym.make(env_id, disable_env_checker=True)
    m = env.action_space.shape[0]
    results = []
    for action in ([0.25] * m, np.full(m, 0.25, dtype=np.float32), np.full(m, 0.25),
                   tuple([0.25] * m)):
        env.reset(seed=0)
        results.append(env.step(action)[0].tobytes())
    assert len(set(results)) == 1
    env.reset(seed=0)
    env.step(np.zeros(m, dtype=np.int64))  # integer zeros are a valid command


@pytest.mark.parametrize("state", [[1e-3 + 1j, 0.0], ["0", "0"], [True, False], [np.nan, 0.0]])
def test_bad_initial_states_are_refused(state):
    env = gym.make(PITCH)
    with pytest.raises(ValueError, match="initial_state"):
        env.reset(seed=0, options={"initial_state": state})


@pytest.mark.parametrize("value", [True, "1.0", float("nan"), 1 + 0j])
def test_bad_scale_factors_are_refused_naming_them(value):
    env = gym.make(LAT)
    with pytest.raises(ValueError, match="moment_scale"):
        env.reset(seed=0, options={"moment_scale": value})
    env.reset(seed=0, options={"moment_scale": np.float32(1.1)})  # numpy scalars pass


def test_unknown_reset_option_is_refused_naming_it():
    env = gym.make(LAT)
    with pytest.raises(ValueError, match="colour"):
        env.reset(seed=0, options={"colour": 1})


@pytest.mark.parametrize("value", [1, 7, np.int64(3), np.uint8(2)])
def test_positive_int_accepts_python_and_numpy_integers(value):
    assert positive_int("n", value) == int(value)
    assert type(positive_int("n", value)) is int


@pytest.mark.parametrize("value", [0, -2, True, np.bool_(True), 2.0, "2", None, float("nan")])
def test_positive_int_refuses_by_name(value):
    with pytest.raises(ValueError, match=r"^n=.* must be a positive integer$"):
        positive_int("n", value)
