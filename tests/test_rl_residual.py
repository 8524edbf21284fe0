"""The residual controller: a learned correction on top of the GMS-scheduled design."""

from __future__ import annotations

import json

import numpy as np
import pytest

from controllers.compare.runner import fly_episode
from controllers.compare.scenarios import scenarios
from controllers.rl.residual import (
    ResidualActor,
    ResidualWrapper,
    base_controller,
    residual_train_env,
    train_scenario,
)
from controllers.rl.tasks import family


class _Zero:
    """A residual actor that never corrects."""

    name = "zero"

    def act(self, obs, t):
        return np.zeros(2, dtype=np.float32)

    def actions(self, obs):
        return np.zeros((len(obs), 2), dtype=np.float32)


def _scenario(name):
    main, sweep = scenarios(full=True)
    return next(s for s in main + sweep if s.name == name)


def test_a_zero_correction_flies_exactly_the_design():
    sc = _scenario("mc-lat-r0.1")
    env = sc.make_env()
    design = fly_episode(env, base_controller(sc, env), seed=3)
    bound = ResidualActor(_Zero()).bind(sc, env)
    residual = fly_episode(env, bound, seed=3)
    assert residual.cost == design.cost  # the same commands, bit for bit
    np.testing.assert_array_equal(residual.x, design.x)
    env.close()


def test_the_wrapper_adds_the_design_command_to_the_action():
    fam = family("minor_circle_lat")
    env = residual_train_env(fam, 0)
    plain = fam.make_train_env(0)
    design = base_controller(train_scenario(fam, fam.train_kwargs[0]), plain)
    obs, _ = env.reset(seed=5)
    obs_p, info_p = plain.reset(seed=5)
    np.testing.assert_array_equal(obs, obs_p)
    correction = np.array([0.05, -0.02], dtype=np.float32)
    for _ in range(20):
        total = np.clip(design.act(obs_p, info_p["t"]) + correction, -1, 1).astype(np.float32)
        obs, r, *_ = env.step(correction)
        obs_p, r_p, _, _, info_p = plain.step(total)
        np.testing.assert_array_equal(obs, obs_p)
        assert r == r_p


def test_the_training_scenarios_follow_the_make_kwargs():
    lat = family("minor_circle_lat")
    radii = [train_scenario(lat, kw).r_bar for kw in lat.train_kwargs]
    assert radii == [kw["r_bar"] for kw in lat.train_kwargs]
    assert {train_scenario(lat, kw).loop for kw in lat.train_kwargs} == {"lat"}
    reentry = family("reentry_pitch")
    assert train_scenario(reentry, reentry.train_kwargs[0]).profile == "shuttle"


def test_the_eigenstructure_family_corrects_the_eigenstructure_design():
    """Its training scenarios carry the method, so the base is the design of the
    ``mc-lat-es-*`` scenarios it is evaluated on: at a zero correction, the same commands."""
    es, lat = family("minor_circle_lat_es"), family("minor_circle_lat")
    assert (es.env_id, es.train_kwargs) == (lat.env_id, lat.train_kwargs)
    assert {train_scenario(es, kw).method for kw in es.train_kwargs} == {"eigenstructure"}
    assert {train_scenario(lat, kw).method for kw in lat.train_kwargs} == {None}
    kw = next(k for k in es.train_kwargs if k["r_bar"] == 0.5 and "turbulence" not in k)
    env = es.make_train_env(es.train_kwargs.index(kw))
    obs, info = env.reset(seed=2)
    trained_on = base_controller(train_scenario(es, kw), env).act(obs, info["t"])
    evaluated_on = base_controller(_scenario("mc-lat-es-r0.5"), env).act(obs, info["t"])
    loop_at_a_time = base_controller(_scenario("mc-lat-r0.5"), env).act(obs, info["t"])
    np.testing.assert_array_equal(trained_on, evaluated_on)
    assert not np.array_equal(trained_on, loop_at_a_time)
    env.close()


def test_an_unbound_residual_actor_refuses_to_fly():
    with pytest.raises(RuntimeError, match="bind"):
        ResidualActor(_Zero()).act(np.zeros(9), 0.0)


def test_a_wrapper_step_before_reset_is_refused():
    fam = family("minor_circle_lat")
    env = fam.make_train_env(0)
    wrapped = ResidualWrapper(env, base_controller(train_scenario(fam, fam.train_kwargs[0]),
                                                   env))
    with pytest.raises(RuntimeError, match="reset"):
        wrapped.step(np.zeros(2, dtype=np.float32))


def test_a_residual_run_trains_loads_and_starts_from_the_design(tmp_path):
    from controllers.rl.protocol import load_actor, run_one

    status = run_one(tmp_path, "minor_circle_lat", "ppo-residual", 0, timesteps=2000,
                     seeds=(0,))
    assert "trained 3072 steps" in status
    folder = tmp_path / "minor_circle_lat" / "ppo-residual" / "seed0"
    meta = json.loads((folder / "run.json").read_text())
    assert meta["base"] == "gms" and meta["algo"] == "ppo-residual"
    actor = load_actor(folder)
    assert isinstance(actor, ResidualActor) and actor.base is None
    ev = json.loads((folder / "eval.json").read_text())
    assert ev["zero_state_action"]["max_abs"] < 1e-9
    # after one PPO update from a near-zero action head, the design still holds every circle
    assert not np.any(ev["clean"]["diverged"])


def test_bound_binds_only_a_controller_built_on_a_scenario():
    from controllers.policies import ZeroControl
    from controllers.protocol import bound

    sc = _scenario("mc-lat-r0.1")
    env = sc.make_env()
    plain = ZeroControl(2)
    assert bound(plain, sc, env) is plain
    residual = bound(ResidualActor(_Zero()), sc, env)
    assert isinstance(residual, ResidualActor) and residual.base is not None
    env.close()
