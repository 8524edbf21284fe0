"""The minor-circle environments: spaces, reward, episode end, options, model and errors."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import hypergym  # noqa: F401
from hypergym.envs.randomization import MC_SCALE_RANGES
from hypergym.models.discretize import zoh
from hypergym.models.minor_circle import minor_circle_ltv
from hypergym.models.minor_circle_plant import MC_SCALE_KEYS
from hypergym.trajectories import cached_profile

LONG, LAT, COUPLED = ("hypergym/MinorCircleLongitudinal-v0", "hypergym/MinorCircleLateral-v0",
                      "hypergym/MinorCircle-v0")
DEG = math.pi / 180


@pytest.fixture(scope="module")
def lat():
    return gym.make(LAT, disable_env_checker=True)


@pytest.fixture(scope="module")
def long():
    return gym.make(LONG, disable_env_checker=True)


def test_spaces_observation_table_and_reward_formula(long):
    env = long.unwrapped
    cfg = env.config
    assert env.action_space.shape == (1,) and env.observation_space.shape == (8,)
    obs, info = long.reset(seed=0)
    np.testing.assert_allclose(obs[:4], info["state"] * [1, 1 / DEG, 1 / DEG, 1 / DEG],
                               rtol=1e-6)
    assert obs[4] == 0 and obs[5] == pytest.approx(0.2, abs=1e-6)
    a = np.array([0.3], dtype=np.float32)
    obs, r, _te, _tr, info = long.step(a)
    x, u = info["state"], info["controls"]
    assert u[0] == pytest.approx(0.3 * 30 * DEG, rel=1e-6)
    assert r == pytest.approx(-(x @ cfg.Q @ x + u @ cfg.R @ u) * cfg.dt, rel=1e-12)
    assert obs[4] == pytest.approx(1 / env.n_steps)
    # the bank-angle observation is the nominal's
    k = env.n_steps // 2
    schedule, profile = cfg.schedule_rows[:, cfg.n_states:], cfg.plant.profile
    assert schedule[k, 2] == pytest.approx(
        np.interp(k * cfg.dt, profile.t, profile.bank) / DEG, rel=1e-5)


def test_actions_clip_and_bad_actions_raise(lat):
    lat.reset(seed=1)
    _, _, _, _, info = lat.step(np.array([3.0, -7.0], dtype=np.float32))
    np.testing.assert_allclose(info["controls"], [15 * DEG, -20 * DEG])
    for bad in (np.array([np.nan, 0.0]), np.array([0.0, np.inf]), np.zeros(3), "left"):
        with pytest.raises(ValueError, match="action"):
            lat.step(bad)


def test_bad_make_kwargs_raise_naming_them():
    cases = [({"r_bar": -0.5}, "r_bar"), ({"r_bar": 1.5}, "r_bar"), ({"eps": 0.0}, "eps"),
             ({"altitude": -100.0}, "altitude"), ({"dt": 0.0}, "dt"),
             ({"dt": 1e4}, "dt"), ({"turbulence": "extreme"}, "turbulence"),
             ({"Q": np.eye(3)}, "Q"), ({"limits": (1.0, -1.0, 1.0, 1.0)}, "limits"),
             ({"randomize": {"moment_scale": (0.1, 1.0)}}, "moment_scale"),
             ({"randomize": {"mass_scale": (0.9, 1.0)}}, "mass_scale"),
             ({"thrust": "yes"}, "thrust")]
    for kwargs, name in cases:
        with pytest.raises(ValueError, match=name):
            gym.make(LONG, **kwargs)
    with pytest.raises(ValueError, match="thrust"):
        gym.make(LAT, thrust=True)
    with pytest.raises(TypeError, match="wingspan"):
        gym.make(LAT, wingspan=3.0)


def test_bad_options_raise_naming_them(lat):
    with pytest.raises(ValueError, match="unknown reset option"):
        lat.reset(options={"gust": 1.0})
    with pytest.raises(ValueError, match="density_scale"):
        lat.reset(options={"density_scale": 2.0})
    with pytest.raises(ValueError, match="initial_state"):
        lat.reset(options={"initial_state": (0.0, 0.0, 0.0, 3.0)})
    with pytest.raises(ValueError, match="initial_state"):
        lat.reset(options={"initial_state": (0.0, 0.0)})


def test_episode_truncates_at_the_end_of_the_program_and_then_refuses():
    env = gym.make(LONG, eps=1e-2, disable_env_checker=True)  # a 5.6 s program
    env.reset(seed=0, options={"initial_state": np.zeros(4)})
    n = env.unwrapped.n_steps
    assert n == int(np.floor(env.unwrapped.config.plant.profile.t[-1] / 0.05 + 1e-9))
    for k in range(n):
        _, _, te, tr, info = env.step(np.zeros(1, dtype=np.float32))
        assert not te and tr == (k == n - 1)
    assert info["t"] == pytest.approx(n * 0.05)
    with pytest.raises(RuntimeError, match="truncated at its end"):
        env.step(np.zeros(1, dtype=np.float32))
    with pytest.raises(RuntimeError, match="reset"):
        gym.make(LONG, eps=1e-2, disable_env_checker=True).unwrapped.step(np.zeros(1))


def test_divergence_terminates():
    env = gym.make(LAT, disable_env_checker=True)
    env.reset(seed=0, options={"initial_state": (0.0, 0.0, 0.0, 44 * DEG)})
    for _ in range(200):
        _, _, te, tr, info = env.step(np.array([1.0, 0.0], dtype=np.float32))
        if te:
            break
    assert te and not tr
    assert np.any(np.abs(info["state"]) > env.unwrapped.config.limits)
    with pytest.raises(RuntimeError, match="terminated"):
        env.step(np.zeros(2, dtype=np.float32))


def test_options_set_scales_and_the_discrete_model(lat):
    _, info = lat.reset(seed=0, options={"moment_scale": 1.1, "density_scale": 0.9})
    assert info["scales"]["moment_scale"] == 1.1 and info["scales"]["force_scale"] == 1.0
    Phi, Gamma = lat.unwrapped.transitions()
    cfg = lat.unwrapped.config
    A, B, E = cfg.plant.system(np.arange(cfg.n_steps), (0.9, 1.0, 1.1, 1.0, 1.0), False)
    assert E is None
    k = cfg.n_steps // 3
    P, G = zoh(A[k], B[k], cfg.dt)
    np.testing.assert_allclose(Phi[k], P, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(Gamma[k], G, rtol=1e-12, atol=1e-15)
    # the nominal plant is the linearisation of minor_circle_ltv:
    # tests/test_models_minor_circle_plant.py


def test_randomisation_draws_log_uniformly_within_the_ranges():
    env = gym.make(LONG, randomize=True, disable_env_checker=True)
    draws = np.array([[env.reset(seed=s)[1]["scales"][k] for k in MC_SCALE_KEYS]
                      for s in range(200)])
    for j, key in enumerate(MC_SCALE_KEYS):
        lo, hi = MC_SCALE_RANGES[key]
        assert np.all((draws[:, j] >= lo) & (draws[:, j] <= hi))
        z = (np.log(draws[:, j]) - np.log(lo)) / (np.log(hi) - np.log(lo))
        # uniform on [0, 1]: mean 1/2 with standard error 1/sqrt(12 * 200) = 0.020
        assert abs(z.mean() - 0.5) < 4 * 0.0205


def test_sensor_noise_statistics():
    env = gym.make(LAT, sensor_noise=(1e-3, 2e-3, 1e-3, 5e-3), disable_env_checker=True)
    obs, info = env.reset(seed=3)
    errs = []
    for _ in range(400):
        obs, _, _, _, info = env.step(np.zeros(2, dtype=np.float32))
        errs.append(obs[:4] * DEG - info["state"])
    sd = np.std(errs, axis=0)
    # 400 samples: the standard deviation's relative standard error is 1/sqrt(800) = 3.5 %
    np.testing.assert_allclose(sd, [1e-3, 2e-3, 1e-3, 5e-3], rtol=4 * 0.035)


def test_turbulence_perturbs_only_when_severe_at_33_km():
    def final(turb):
        env = gym.make(LONG, turbulence=turb, disable_env_checker=True)
        env.reset(seed=0, options={"initial_state": np.zeros(4)})
        for _ in range(200):
            _, _, _, _, info = env.step(np.zeros(1, dtype=np.float32))
        return info["state"]

    assert np.all(final("light") == 0.0) and np.all(final(None) == 0.0)
    assert np.abs(final("severe")[1]) > 1e-5  # rad of angle of attack


@pytest.mark.parametrize("env_id", [LONG, LAT])
def test_zero_input_episode_follows_the_ltv_model(env_id):
    """An open-loop env trajectory against solve_ivp of MinorCircleLTV.matrices."""
    env = gym.make(env_id, disable_env_checker=True)
    x0 = np.array([1.0, 0.01, 0.0, 0.0]) if env_id == LONG else np.array([0.01, 0.0, 0.0,
                                                                            0.0])
    env.reset(seed=0, options={"initial_state": x0})
    n = 200
    for _ in range(n):
        _, _, _, _, info = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
    ltv = minor_circle_ltv(env.unwrapped.config.plant.profile)
    block = "long" if env_id == LONG else "lat"
    ref = solve_ivp(lambda t, y: ltv.matrices(t, block)[0] @ y, (0.0, n * 0.05), x0,
                    rtol=1e-11, atol=1e-14).y[:, -1]
    scale = np.array([0.01, 1, 1, 1]) if env_id == LONG else np.ones(4)
    err = np.linalg.norm((info["state"] - ref) * scale) / np.linalg.norm(ref * scale)
    assert err < 1e-5  # the midpoint ZOH's O(dt^2) error (tests/test_envs_ltv_core.py)


def test_great_circle_coupled_env_is_the_two_loops_side_by_side():
    """On the great circle the flight is symmetric and the loops decouple exactly."""
    prof = cached_profile(1.0, 1e-3, None)
    cp = gym.make(COUPLED, profile=prof, disable_env_checker=True)
    lo = gym.make(LONG, profile=prof, disable_env_checker=True)
    la = gym.make(LAT, profile=prof, disable_env_checker=True)
    x_long, x_lat = np.array([1.0, 0.01, 0.0, 0.002]), np.array([0.01, 0.005, 0.0, 0.01])
    cp.reset(seed=0, options={"initial_state": np.concatenate([x_long, x_lat])})
    lo.reset(seed=0, options={"initial_state": x_long})
    la.reset(seed=0, options={"initial_state": x_lat})
    for k in range(100):
        a = np.array([0.1 * np.sin(0.1 * k), 0.05, -0.05], dtype=np.float32)
        _, _, _, _, ic = cp.step(a)
        _, _, _, _, il = lo.step(a[:1])
        _, _, _, _, ia = la.step(a[1:])
    # the cross-coupling entries on the symmetric circle are finite-difference round-off
    np.testing.assert_allclose(ic["state"][:4], il["state"], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(ic["state"][4:], ia["state"], rtol=1e-6, atol=1e-9)


def test_thrust_action_changes_the_speed():
    env = gym.make(LONG, thrust=True, disable_env_checker=True)
    assert env.action_space.shape == (2,)
    env.reset(seed=0, options={"initial_state": np.zeros(4)})
    _, _, _, _, info = env.step(np.array([0.5, 0.0], dtype=np.float32))
    cfg = env.unwrapped.config
    assert info["controls"][0] == pytest.approx(0.5 * cfg.plant.profile.vehicle.weight)
    # thrust along the body axis accelerates: du > 0 after one step, ~ T/m dt
    assert info["state"][0] == pytest.approx(0.5 * 9.8 * cfg.dt, rel=0.1)


def test_render_rgb_array():
    env = gym.make(LAT, render_mode="rgb_array", disable_env_checker=True)
    env.reset(seed=0)
    for _ in range(5):
        env.step(env.action_space.sample())
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    env.close()


@pytest.mark.parametrize("r_bar", [0.5, 0.1])
def test_every_observation_of_a_program_is_in_the_space(r_bar):
    """The scheduling variables of the whole program (the bank passes 90 deg) are in bounds."""
    env = gym.make(LAT, r_bar=r_bar, disable_env_checker=True)
    cfg = env.unwrapped.config
    space = env.observation_space
    # the scheduling variables themselves (the observation rows are clipped to the bounds)
    n = cfg.n_steps
    schedule = np.concatenate([(np.arange(n + 1) / n)[:, None], cfg.plant.schedule],
                              axis=1).astype(np.float32)
    assert np.all(schedule >= space.low[4:]) and np.all(schedule <= space.high[4:])
    assert schedule[:, 2].max() > 90.0  # the case the bounds must cover
    np.testing.assert_array_equal(cfg.schedule_rows[:, 4:], schedule)
