"""The controller registry: one entry adds a controller to the comparison."""

from __future__ import annotations

import numpy as np
import pytest

from controllers.compare import Scenario
from controllers.compare.registry import REGISTRY, Entry, register, scheduled_designs
from controllers.compare.scenarios import CONTROLLERS, build_controllers
from controllers.policies import ZeroControl

SHORT = Scenario("shuttle-x100", "shuttle", compression=100.0)
CIRCLE = Scenario("mc-lat-fast", "minor-circle", loop="lat", r_bar=0.5, eps=1e-2)


def test_every_builtin_controller_is_registered_for_both_families():
    assert CONTROLLERS == tuple(REGISTRY)
    assert CONTROLLERS[0] == "tv-lqr" and "gms" in CONTROLLERS and "open-loop" in CONTROLLERS
    for name, entry in REGISTRY.items():
        assert entry.description and entry.reentry is not None, name
        assert entry.minor_circle is not None, name
        assert entry.learned == (name in ("ppo", "sac", "td3", "ppo-residual")), name
    assert scheduled_designs() == ("gms", "gms-order0", "frozen-8", "frozen-4-nearest")


def test_a_registered_scheduled_design_is_ranked_by_the_report(monkeypatch):
    from controllers.compare.report import _favours

    monkeypatch.setitem(REGISTRY, "gms-x", Entry("a new schedule (test)", scheduled=True))
    a = {"cost_ratio_to_lqr": {"mean": 1.0}, "spec_violations": 0, "half_time_s": {"mean": 1.0},
         "not_halved": 0, "overshoot": {"mean": 0.1}, "hq_share": None}
    worse = {**a, "cost_ratio_to_lqr": {"mean": 2.0}}
    row = _favours({"scenarios": {"s": {"controllers": {"gms": worse, "gms-x": a}}}}, ["s"])[-1]
    assert row.startswith("| s | gms-x | gms, gms-x |")


class _Hold:
    """A test controller: a constant command."""

    def __init__(self, name: str, m: int, value: float) -> None:
        self.name, self.m, self.value = name, m, value

    def reset(self, profile=None, seed=None):
        pass

    def act(self, obs, t):
        return np.full(self.m, self.value, dtype=np.float32)


def test_one_entry_adds_a_controller_and_a_missing_design_is_named(monkeypatch):
    # the entry is what register() stores; monkeypatch removes it again afterwards
    monkeypatch.setitem(REGISTRY, "hold",
                        Entry("a held command (test)", reentry=lambda ctx: _Hold("hold", 1, 0.1)))
    env = SHORT.make_env()
    ctrls, skipped = build_controllers(SHORT, env, ("hold", "open-loop"))
    assert [c.name for c in ctrls] == ["hold", "open-loop"] and skipped == []
    assert isinstance(ctrls[1], ZeroControl)
    env.close()
    env = CIRCLE.make_env()
    ctrls, skipped = build_controllers(CIRCLE, env, ("hold",))
    env.close()
    assert ctrls == [] and skipped == ["hold: no design for the minor_circle_lat scenarios"]


def test_register_refuses_bad_entries_by_name():
    with pytest.raises(ValueError, match="'gms' is already registered"):
        register("gms", REGISTRY["gms"])
    with pytest.raises(ValueError, match="non-empty string"):
        register("", REGISTRY["gms"])
    with pytest.raises(TypeError, match="entry must be an Entry, got dict"):
        register("new", {"description": "x"})  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"unknown controller\(s\) \['pid'\]"):
        build_controllers(SHORT, None, ("pid",))


def test_a_design_error_is_not_hidden_as_a_skip(monkeypatch):
    def broken(ctx):
        raise FileNotFoundError("a design's own missing file")

    monkeypatch.setitem(REGISTRY, "gms", Entry("broken", broken, broken))
    env = SHORT.make_env()
    with pytest.raises(FileNotFoundError, match="design's own"):
        build_controllers(SHORT, env, ("gms",))
    env.close()


def test_a_policy_without_a_design_is_found_by_its_env_and_a_residual_by_its_design(tmp_path):
    # The eigenstructure scenarios fly the loop-at-a-time scenarios' env: plain PPO is the
    # same policy on both and flies the same episode, bit for bit; the residual corrects one
    # design, so the eigenstructure scenarios fly a residual of their own
    # (ppo-residual_minor_circle_lat_es), and say which file is missing where it is not.
    import shutil

    from controllers.compare.batch import fly_episode
    from controllers.compare.scenarios import POLICY_DIR

    es = Scenario("mc-lat-es-fast", "minor-circle", loop="lat", r_bar=0.5, eps=1e-2,
                  method="eigenstructure")
    env_es, env = es.make_env(), CIRCLE.make_env()
    (ppo_es, res_es), skipped = build_controllers(es, env_es, ("ppo", "ppo-residual"))
    (ppo, res), _ = build_controllers(CIRCLE, env, ("ppo", "ppo-residual"))
    assert not skipped
    assert ppo_es.fingerprint == ppo.fingerprint  # one policy: the env's
    assert res_es.fingerprint != res.fingerprint  # one residual per design
    only_lat = tmp_path / "policies"
    for name in ("ppo_minor_circle_lat", "ppo-residual_minor_circle_lat"):
        shutil.copytree(POLICY_DIR / name, only_lat / name)
    _, skipped = build_controllers(es, env_es, ("ppo", "ppo-residual"), policy_dir=only_lat)
    assert len(skipped) == 1 and "ppo-residual_minor_circle_lat_es" in skipped[0]
    a, b = fly_episode(env_es, ppo_es, 3), fly_episode(env, ppo, 3)
    assert a.cost == b.cost and np.array_equal(a.x, b.x)
