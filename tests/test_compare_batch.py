"""controllers.compare.batch: a batch of episodes through the vector env, row by row the
per-episode runner's, also where the rows end at different steps."""

import numpy as np
import pytest

from controllers.compare import Scenario
from controllers.compare.batch import fly_batch
from controllers.compare.runner import fly_episode
from controllers.compare.scenarios import build_controllers

# eps = 3e-3, lateral, open loop, randomised: some seeds diverge early, others fly the whole
# 375-step program (checked below)
SC = Scenario("mc-lat-r0.5-eps0.003", "minor-circle", loop="lat", r_bar=0.5, eps=3e-3,
              env_kwargs={"randomize": True})
SEEDS = [0, 1, 2, 3, 4, 5]


@pytest.mark.parametrize("name", ["open-loop", "tv-lqr"])
def test_rows_that_end_early_are_recorded_as_the_scalar_runner_records_them(name):
    env, venv = SC.make_env(), SC.make_vec_env(len(SEEDS))
    (scalar,), _ = build_controllers(SC, env, (name,))
    (batched,), _ = build_controllers(SC, venv, (name,))
    expected = [fly_episode(env, scalar, s) for s in SEEDS]
    got = fly_batch(venv, batched, SEEDS)
    if name == "open-loop":
        assert sorted({len(r.t) for r in expected}) != [376]  # some rows end early
        assert any(r.terminated for r in expected) and not all(r.terminated for r in expected)
    for a, b in zip(expected, got, strict=True):
        for field in ("t", "x", "controls", "action"):
            np.testing.assert_array_equal(getattr(b, field), getattr(a, field), err_msg=field)
        assert (b.cost, b.terminated, b.dt) == (a.cost, a.terminated, a.dt)
    if name == "tv-lqr":  # randomised: each sub-environment has its own model and solution
        assert len({id(s) for s in batched.solutions}) == len(SEEDS)


def test_bad_batches_are_named():
    venv = SC.make_vec_env(2)
    (ctrl,), _ = build_controllers(SC, venv, ("tv-lqr",))
    with pytest.raises(ValueError, match="3 seeds for a vector env of 2 sub-environments"):
        fly_batch(venv, ctrl, [0, 1, 2])
    venv.reset(seed=[0, 1])
    ctrl.reset()
    with pytest.raises(ValueError, match=r"acts on its whole batch, got observations of "
                                         r"shape \(4,\)"):
        ctrl.act(np.zeros(4, dtype=np.float32), 0.0)
    with pytest.raises(ValueError, match="index=2 must be an integer in 0..1"):
        venv.unwrapped.transitions(2)


def test_a_nominal_longer_than_the_registered_limit_is_flown_to_its_end():
    """Betts' entry is 21,779 steps of 0.1 s; the registered limit (the Shuttle entry's 11,100)
    must not cut the comparison's episodes short, scalar or batched."""
    sc = Scenario("betts70", "betts70")
    env, venv = sc.make_env(), sc.make_vec_env(1)
    n = env.unwrapped.n_steps
    assert n == venv.unwrapped.n_steps > 11_100
    (scalar,), _ = build_controllers(sc, env, ("open-loop",))
    (batched,), _ = build_controllers(sc, venv, ("open-loop",))
    a, (b,) = fly_episode(env, scalar, 3), fly_batch(venv, batched, [3])
    assert len(a.t) == len(b.t) == n + 1
    np.testing.assert_array_equal(a.x, b.x)
    assert a.cost == b.cost


def test_a_group_flies_each_controller_as_it_flies_alone():
    """Three controllers through one vector env of 3 x 6 rows: each one's records are its
    fly_batch records, also after the open loop's rows have all ended (it is then no longer
    asked to act, and the others fly on)."""
    from controllers.compare.batch import fly_group
    from hypergym.envs.row_block import RowBlock

    names = ("open-loop", "tv-lqr", "gms")
    seeds = [2, 5, 9, 11]  # the open loop diverges on each of them (at 199 to 309 steps)
    S = len(seeds)
    venv = SC.make_vec_env(len(names) * S)
    grouped = [build_controllers(SC, RowBlock(venv, c * S, S), (name,))[0][0]
               for c, name in enumerate(names)]
    from controllers.joint_feedback import feedback_groups

    assert feedback_groups(grouped, venv) == [[0], [1, 2]]  # TV-LQR and GMS act together
    calls = []
    real_act = grouped[0].act
    grouped[0].act = lambda obs, t: calls.append(len(obs)) or real_act(obs, t)
    got = fly_group(venv, grouped, seeds)
    for name, records in zip(names, got, strict=True):
        alone = SC.make_vec_env(S)
        (ctrl,), _ = build_controllers(SC, alone, (name,))
        for a, b in zip(fly_batch(alone, ctrl, seeds), records, strict=True):
            for field in ("t", "x", "controls", "action", "obs", "scales"):
                np.testing.assert_array_equal(getattr(b, field), getattr(a, field),
                                              err_msg=f"{name}: {field}")
            assert (b.cost, b.terminated) == (a.cost, a.terminated)
    assert max(len(r.t) for r in got[0]) < min(len(r.t) for r in got[1]) == 376
    assert len(calls) == max(len(r.t) for r in got[0]) - 1 and set(calls) == {S}


def test_bad_groups_are_named():
    from controllers.compare.batch import fly_group

    venv = SC.make_vec_env(5)
    (ctrl,), _ = build_controllers(SC, venv, ("open-loop",))
    with pytest.raises(ValueError, match=r"2 controller\(s\) and 2 seed\(s\) need a vector env "
                                         r"of 4 sub-environments, got 5"):
        fly_group(venv, [ctrl, ctrl], [0, 1])
    with pytest.raises(ValueError, match=r"0 controller\(s\)"):
        fly_group(venv, [], [0])
