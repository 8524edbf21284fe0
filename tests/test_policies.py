"""The controller wrappers in the minor-circle environments: exact answers only."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import hypergym  # noqa: F401
from controllers.design.schedule import GainSchedule
from controllers.policies import TVLQR, ScheduledFeedback, ZeroControl, env_io

LAT = "hypergym/MinorCircleLateral-v0"


def _constant(K, t):
    """A constant schedule K(t) = K on the interval t (s)."""
    return GainSchedule("constant", np.asarray(t, float), np.stack([K] * len(t)), "linear")


def test_constant_schedule_is_plain_state_feedback():
    env = gym.make(LAT, disable_env_checker=True)
    K = np.array([[0.1, 0.2, -0.3, 0.4], [-0.2, 0.05, 0.3, 0.1]])
    ctrl = ScheduledFeedback(_constant(K, [0.0, 10.0]), env, [0, 1])
    obs, info = env.reset(seed=0)
    for _ in range(20):
        a = ctrl.act(obs, 0.0)
        obs, _, _, _, info_next = env.step(a)
        u_expected = -K @ info["state"]  # rad; within the limits here, so not clipped
        np.testing.assert_allclose(info_next["controls"], u_expected, rtol=1e-6, atol=1e-12)
        info = info_next
    with pytest.raises(ValueError, match="inputs"):
        ScheduledFeedback(_constant(K, [0.0, 10.0]), env, [0])
    with pytest.raises(ValueError, match=r"columns \[0, 3\] must lie in 0..1"):
        ScheduledFeedback(_constant(K, [0.0, 10.0]), env, [0, 3])


def test_tvlqr_cost_equals_its_predicted_optimum():
    """Unsaturated and undisturbed, the episode cost under the TV-LQR is x0' P0 x0 exactly."""
    env = gym.make(LAT, eps=1e-2, disable_env_checker=True)
    ctrl = TVLQR(env)
    x0 = np.array([0.005, 0.005, -0.002, 0.01])
    obs, info = env.reset(seed=0, options={"initial_state": x0})
    ctrl.reset()
    cost, done = 0.0, False
    while not done:
        obs, r, te, tr, info = env.step(ctrl.act(obs, info["t"]))
        cost -= r
        done = te or tr
    assert ctrl.solution is not None
    cfg = env.unwrapped.config
    # the recursion's cost counts x_0'Q x_0 dt, which the environment (charging x_1..x_N)
    # does not; the observation is float32, so the state it carries is rounded to 6e-8
    predicted = ctrl.solution.cost(x0) - cfg.dt * x0 @ cfg.Q @ x0
    assert cost == pytest.approx(predicted, rel=1e-5)


def test_zero_control_and_io_scales():
    env = gym.make(LAT, disable_env_checker=True)
    to_state, u_max = env_io(env)
    np.testing.assert_allclose(to_state, np.pi / 180)
    np.testing.assert_allclose(u_max, np.radians([15.0, 20.0]))
    assert ZeroControl(2).act(np.zeros(8), 0.0).shape == (2,)


@pytest.mark.parametrize("family", ["reentry", "long", "lat"])
def test_a_batch_of_observations_acts_as_the_single_calls_bit_for_bit(family):
    """Every registered controller: ``act`` on ``(N, n_obs)`` at times ``(N,)`` equals the
    single calls stacked, bit for bit (the learned policies too: one row and many go through
    the same numpy layers)."""
    from controllers.compare import Scenario
    from controllers.compare.scenarios import CONTROLLERS, build_controllers

    sc = (Scenario("shuttle-x100", "shuttle", compression=100.0) if family == "reentry" else
          Scenario(f"mc-{family}", "minor-circle", loop=family, r_bar=0.5, eps=1e-2))
    env = sc.make_env()
    base = env.unwrapped
    t0, dt = float(base.config.t0), float(base.config.dt)
    rng = np.random.default_rng(4)
    ks = rng.integers(0, base.n_steps, size=64)
    obs, times = [], []
    for j, k in enumerate(ks):  # observations spread along the profile, some saturating
        o, _ = env.reset(seed=int(j), options={"start": float(k * dt)})
        obs.append(o * (1.0 if j % 4 else 40.0))
        times.append(t0 + float(k) * dt)
    obs_b, t_b = np.array(obs), np.array(times)
    ctrls, skipped = build_controllers(sc, env, CONTROLLERS)
    assert len(ctrls) + len(skipped) == len(CONTROLLERS)
    for c in ctrls:
        c.reset(seed=0)
        single = np.array([c.act(o, t) for o, t in zip(obs, times, strict=True)])
        batch = c.act(obs_b, t_b)
        assert batch.shape == single.shape == (len(ks), env.action_space.shape[0]), c.name
        assert batch.dtype == np.float32, c.name
        np.testing.assert_array_equal(batch, single, err_msg=c.name, strict=True)
    env.close()


@pytest.mark.parametrize("family", ["reentry", "lat"])
def test_a_batch_at_one_step_acts_as_the_single_calls_bit_for_bit(family):
    """A batch of sub-environments at one step of the profile (the learned actors take the
    zero-state part of such a batch once): every batch size, odd and even, equals the single
    calls stacked, bit for bit."""
    from controllers.compare import Scenario
    from controllers.compare.scenarios import build_controllers

    sc = (Scenario("shuttle-x100", "shuttle", compression=100.0) if family == "reentry" else
          Scenario("mc-lat", "minor-circle", loop="lat", r_bar=0.5, eps=1e-2))
    for n_env in (1, 2, 3, 4, 7, 20, 21):
        venv = sc.make_vec_env(n_env)
        ctrls, _ = build_controllers(sc, venv, ("ppo", "ppo-residual", "gms"))
        obs, info = venv.reset(seed=list(range(n_env)))
        for c in ctrls:
            c.reset(seed=0)
        for _ in range(3):
            obs = obs * np.float32(30.0)  # some saturating
            for c in ctrls:
                batch = c.act(obs, info["t"])
                single = np.array([c.act(o, float(t)) for o, t in zip(obs, info["t"],
                                                                        strict=True)])
                np.testing.assert_array_equal(batch, single, err_msg=c.name, strict=True)
                assert batch.tobytes() == single.tobytes(), c.name
            obs, _, _, _, info = venv.step(ctrls[0].act(obs, info["t"]))
        venv.close()


@pytest.mark.parametrize("family", ["reentry", "lat"])
def test_the_actor_hidden_part_of_a_batch_at_one_step_is_the_single_rows_bit_for_bit(family):
    """In float64, before the float32 action hides most last bits: the zero-state part taken
    once for a batch at one step gives every row the single row's hidden values, for odd and
    even batches."""
    from controllers.compare import Scenario
    from controllers.compare.scenarios import build_controllers

    sc = (Scenario("shuttle-x100", "shuttle", compression=100.0) if family == "reentry" else
          Scenario("mc-lat", "minor-circle", loop="lat", r_bar=0.5, eps=1e-2))
    env = sc.make_env()
    (actor,), _ = build_controllers(sc, env, ("ppo",))
    n0 = actor._n0
    assert n0 is not None
    rng = np.random.default_rng(7)
    n_obs = env.observation_space.shape[0]
    for n_env in (2, 3, 4, 5, 20, 21):
        z = rng.standard_normal((n_env, n_obs))
        z[:, n0:] = z[0, n0:]  # one step of the profile: the same schedule rows
        batch = actor._hidden(z)
        for i in range(n_env):
            assert batch[i].tobytes() == actor._hidden(z[i:i + 1])[0].tobytes(), (n_env, i)
    env.close()
