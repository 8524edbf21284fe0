"""``hypergym/ReentryPitch-v0``: spaces, reward, episode end, options, inputs, fidelity, render."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest

import hypergym  # noqa: F401
from hypergym.envs import DEFAULT_Q, DEFAULT_R, REENTRY_PITCH_ID, ReentryPitchEnv
from hypergym.envs.core import transitions
from hypergym.envs.randomization import SCALE_KEYS, default_ranges
from hypergym.envs.reentry_pitch import PITCH_JETS_OFF_QBAR, default_profile

DEG = math.pi / 180.0


@pytest.fixture(scope="module")
def env():
    return gym.make(REENTRY_PITCH_ID)


def test_observation_table_and_reward_formula(env):
    raw = env.unwrapped
    obs, info = env.reset(seed=0, options={"initial_state": (0.5 * DEG, -0.2 * DEG)})
    assert obs.dtype == np.float32 and env.observation_space.contains(obs)
    np.testing.assert_allclose(obs[:2], [0.5, -0.2], rtol=1e-6)
    assert obs[2] == 0.0 and info["t"] == pytest.approx(raw.config.t0)
    p = default_profile()
    assert float(p.interpolate("dynamic_pressure", t=info["t"])) == pytest.approx(
        PITCH_JETS_OFF_QBAR, rel=1e-3)
    np.testing.assert_allclose(obs[3:], [p.interpolate("mach", t=info["t"]),
                                         p.interpolate("dynamic_pressure", t=info["t"]) / 1e3],
                               rtol=1e-6)
    np.testing.assert_array_equal(env.observation_space.high, [20, 20, 1, 30, 20])
    obs, r, te, tr, info = env.step(np.array([0.3], dtype=np.float32))
    x, u = info["state"], info["delta_e"]
    assert u == pytest.approx(0.3 * math.radians(30.0), rel=1e-6)
    np.testing.assert_array_equal(info["controls"], [u])  # every env's info has "controls"
    assert info["cost_state"] == pytest.approx(x @ DEFAULT_Q @ x, rel=1e-12)
    assert info["cost_control"] == pytest.approx(DEFAULT_R[0, 0] * u * u, rel=1e-12)
    assert r == pytest.approx(-(info["cost_state"] + info["cost_control"]) * 0.1, rel=1e-12)
    assert info["cost_state"] == pytest.approx(np.sum(np.rad2deg(x) ** 2), rel=1e-12)
    np.testing.assert_allclose(obs[:2], np.rad2deg(x), rtol=1e-6)
    assert isinstance(r, float) and te is False and tr is False
    assert info["t"] == pytest.approx(raw.config.t0 + 0.1)


def test_actions_are_clipped(env):
    env.reset(seed=0)
    assert env.step(np.array([5.0]))[4]["delta_e"] == pytest.approx(math.radians(30.0))
    assert env.step(np.array([-7.0]))[4]["delta_e"] == pytest.approx(-math.radians(30.0))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_action_raises(env, bad):
    env.reset(seed=0)
    with pytest.raises(ValueError, match="not finite"):
        env.step(np.array([bad], dtype=np.float32))
    with pytest.raises(ValueError, match=r"exactly 1 number"):
        env.step(np.array([0.1, 0.2]))


def test_bad_options_raise_naming_them(env):
    with pytest.raises(ValueError, match="bogus"):
        env.reset(options={"bogus": 1.0})
    with pytest.raises(ValueError, match="C_m_q_scale"):
        env.reset(options={"C_m_q_scale": 50.0})
    with pytest.raises(ValueError, match="density_scale"):
        env.reset(options={"density_scale": float("nan")})
    with pytest.raises(ValueError, match="initial_state"):
        env.reset(options={"initial_state": (30 * DEG, 0.0)})


def test_bad_make_kwargs_raise_naming_them():
    with pytest.raises(TypeError, match="colour"):
        gym.make(REENTRY_PITCH_ID, colour="red")
    with pytest.raises(ValueError, match="Iyy_scale"):
        gym.make(REENTRY_PITCH_ID, randomize={"Iyy_scale": (0.2, 1.0)})
    with pytest.raises(ValueError, match="unknown scale factor"):
        gym.make(REENTRY_PITCH_ID, randomize={"mass_scale": (0.9, 1.1)})
    with pytest.raises(ValueError, match="turbulence"):
        gym.make(REENTRY_PITCH_ID, turbulence="hurricane")
    with pytest.raises(ValueError, match="fidelity"):
        gym.make(REENTRY_PITCH_ID, fidelity="exact")
    with pytest.raises(ValueError, match="randomize"):
        gym.make(REENTRY_PITCH_ID, fidelity="nonlinear", randomize=True)
    with pytest.raises(ValueError, match="sensor_noise"):
        gym.make(REENTRY_PITCH_ID, sensor_noise=-1.0)
    with pytest.raises(ValueError, match="dt"):
        gym.make(REENTRY_PITCH_ID, dt=0.0)
    with pytest.raises(ValueError, match="render_mode"):
        ReentryPitchEnv(render_mode="ascii")


def test_episode_end_truncation_and_the_end_of_the_profile():
    n = ReentryPitchEnv(dt=20.0).n_steps
    assert n == 55
    env = gym.make(REENTRY_PITCH_ID, dt=20.0)  # the registered 11,100-step limit is too long
    env.reset(seed=0)
    for _ in range(n):
        env.step(np.zeros(1, dtype=np.float32))
    with pytest.raises(RuntimeError, match="max_episode_steps=55"):
        env.step(np.zeros(1, dtype=np.float32))
    env = gym.make(REENTRY_PITCH_ID, dt=20.0, max_episode_steps=n)
    env.reset(seed=0)
    for k in range(n):
        obs, _r, te, tr, info = env.step(np.zeros(1, dtype=np.float32))
        assert not te and tr == (k == n - 1)
    assert obs[2] == 1.0 and info["t"] <= default_profile().t[-1]
    raw = env.unwrapped
    with pytest.raises(RuntimeError, match="end of the profile"):
        raw.step(np.zeros(1, dtype=np.float32))
    with pytest.raises(RuntimeError, match="reset"):
        ReentryPitchEnv(dt=20.0).step(np.zeros(1))


def test_divergence_terminates():
    env = gym.make(REENTRY_PITCH_ID)
    env.reset(seed=0, options={"initial_state": (0.0, 19.9 * DEG)})
    for _ in range(200):
        obs, _r, te, tr, info = env.step(np.ones(1, dtype=np.float32))
        if te:
            break
    assert te and not tr
    assert abs(info["state"][1]) > 20 * DEG or abs(info["state"][0]) > 20 * DEG
    assert env.observation_space.contains(obs)  # clipped to the bounds
    with pytest.raises(RuntimeError, match="terminated"):
        env.step(np.zeros(1, dtype=np.float32))


def test_options_set_scales_and_the_discrete_model(env):
    scales = {"C_m_q_scale": 3.0, "Iyy_scale": 0.9, "density_scale": 1.1}
    _, info = env.reset(seed=0, options=scales)
    expected = tuple(scales.get(k, 1.0) for k in SCALE_KEYS)
    assert tuple(info["scales"].values()) == expected
    Phi, Gamma = env.unwrapped.transitions()
    tab_Phi, tab_Gamma = transitions(env.unwrapped.config.plant, expected, True).table()
    np.testing.assert_array_equal(Phi[17], tab_Phi[17])
    np.testing.assert_array_equal(Gamma[17], tab_Gamma[17, :, :1])  # no turbulence: elevon
    _, info = env.reset(seed=0)
    assert tuple(info["scales"].values()) == (1.0,) * 6  # options apply to one reset only
    # with turbulence, the gust columns [u_g / V, alpha_g, q_g] as well
    turbulent = gym.make(REENTRY_PITCH_ID, turbulence="severe")
    turbulent.reset(seed=0, options=scales)
    Phi, Gamma = turbulent.unwrapped.transitions()
    np.testing.assert_array_equal(Phi[17], tab_Phi[17])
    np.testing.assert_array_equal(Gamma[17], tab_Gamma[17])


def test_randomisation_draws_log_uniformly_within_the_ranges():
    env = gym.make(REENTRY_PITCH_ID, randomize=True)
    ranges = default_ranges(default_profile().vehicle)
    draws = np.array([list(env.reset(seed=s)[1]["scales"].values()) for s in range(400)])
    for j, key in enumerate(SCALE_KEYS):
        lo, hi = ranges[key]
        assert np.all((draws[:, j] >= lo * (1 - 1e-12)) & (draws[:, j] <= hi * (1 + 1e-12)))
        u = (np.log(draws[:, j]) - np.log(lo)) / (np.log(hi) - np.log(lo))
        assert abs(u.mean() - 0.5) < 4 * np.sqrt(1 / 12 / 400)
    assert ranges["C_m_q_scale"] == pytest.approx((0.2, 7.0))
    assert ranges["Iyy_scale"] == pytest.approx((5 / 8.2, 8.5 / 8.2))
    one = gym.make(REENTRY_PITCH_ID, randomize={"C_m_alpha_scale": (0.8, 1.2)})
    s = one.reset(seed=3)[1]["scales"]
    assert 0.8 <= s["C_m_alpha_scale"] <= 1.2
    assert [v for k, v in s.items() if k != "C_m_alpha_scale"] == [1.0] * 5


def test_sensor_noise_statistics():
    sd = (0.2 * DEG, 0.1 * DEG)
    env = gym.make(REENTRY_PITCH_ID, sensor_noise=sd)
    env.reset(seed=4)
    err = []
    for _ in range(2000):
        obs, *_, info = env.step(np.zeros(1, dtype=np.float32))
        err.append(obs[:2] - np.rad2deg(info["state"]))
    std = np.std(np.array(err), axis=0)
    np.testing.assert_allclose(std, np.rad2deg(sd), rtol=4 / np.sqrt(2 * 2000))


def test_turbulence_perturbs_only_when_severe_on_the_shuttle_entry():
    def spread(severity):
        env = gym.make(REENTRY_PITCH_ID, turbulence=severity)
        env.reset(seed=0, options={"initial_state": (0.0, 0.0)})
        xs = [env.step(np.zeros(1, dtype=np.float32))[4]["state"] for _ in range(600)]
        return np.max(np.abs(xs), axis=0)

    # MIL-F-8785C: zero intensity for light and moderate turbulence above 65,000 ft
    assert np.all(spread("moderate") == 0.0)
    severe = spread("severe")
    print("peak |d_alpha|, |d_q| in 60 s of severe turbulence (deg, deg/s):",
          np.rad2deg(severe))
    assert 1e-4 * DEG < severe[0] < 1 * DEG


def test_nonlinear_fidelity_agrees_with_linear_for_small_perturbations():
    """Nonlinear minus linear: a reduction floor plus a part that shrinks with the amplitude."""
    eps = np.array([0.0, 0.01, 0.1, 0.2, 1.0, 2.0])  # deg of initial d_alpha; elevon alike
    n = 1000  # 100 s: about five short periods
    vec = gym.make_vec(REENTRY_PITCH_ID, num_envs=eps.size, vectorization_mode="vector_entry_point",
                       fidelity="nonlinear")
    lin = gym.make(REENTRY_PITCH_ID)
    x0 = np.stack([eps * DEG, 0.5 * eps * DEG], axis=1)
    vec.reset(seed=0, options={"initial_state": x0})
    lin.reset(seed=0, options={"initial_state": (1.0 * DEG, 0.5 * DEG)})
    nl, ln = [], []
    for k in range(n):
        a = 0.02 * math.sin(0.6 * 0.1 * k)
        nl.append(vec.step((eps * a)[:, None].astype(np.float32))[4]["state"])
        ln.append(lin.step(np.array([a], dtype=np.float32))[4]["state"])
    nl_a, lin_1 = np.array(nl), np.array(ln)  # (n, env, 2), (n, 2) for eps = 1 deg
    d = nl_a - nl_a[:, :1]  # remove the drift of the unperturbed nonlinear flight
    drift = np.max(np.abs(nl_a[:, 0, 0]))

    def rel(i):
        return np.max(np.abs(d[:, i] - eps[i] * lin_1)) / np.max(np.abs(eps[i] * lin_1))

    def nonlinearity(i, j):
        return np.max(np.abs(d[:, j] - 2 * d[:, i])) / np.max(np.abs(2 * d[:, i]))

    tiny, small, large = rel(1), rel(2), rel(4)
    nl_small, nl_large = nonlinearity(2, 3), nonlinearity(4, 5)
    print(f"nonlinear vs linear over 100 s: relative difference {tiny:.2e} at 0.01 deg, "
          f"{small:.2e} at 0.1 deg, {large:.2e} at 1 deg; nonlinearity |d(2e) - 2 d(e)| / "
          f"|2 d(e)| {nl_small:.2e} at 0.1 deg, {nl_large:.2e} at 1 deg; unperturbed drift "
          f"{np.rad2deg(drift):.2e} deg")
    # the difference shrinks with the amplitude to the floor of the model reduction
    assert tiny < 1e-3 and small < 5e-3 and large < 5e-2
    assert tiny < small < large
    assert nl_large / nl_small == pytest.approx(10.0, rel=0.3)  # second order in amplitude
    assert drift < 1e-3 * DEG


def test_render_rgb_array_and_headless_human(monkeypatch):
    env = gym.make(REENTRY_PITCH_ID, render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(20):
        env.step(env.action_space.sample())
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.shape[:2] == (360, 560) and frame.std() > 0
    env.close()
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        human = gym.make(REENTRY_PITCH_ID, render_mode="human")
        human.reset(seed=0)
        human.step(np.zeros(1, dtype=np.float32))
        assert human.render() is None
        human.close()
    assert env.metadata["render_fps"] == pytest.approx(10.0)
