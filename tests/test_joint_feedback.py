"""Several state-feedback controllers acting as one (controllers.joint_feedback)."""

import numpy as np
import pytest

from controllers.joint_feedback import JointFeedback, act_jointly, feedback_groups


@pytest.mark.parametrize("scenario", ["shuttle-x100-disturbed", "mc-long-fast"])
def test_state_feedback_controllers_act_jointly_as_each_acts_alone(scenario):
    """The scheduled designs and the TV-LQR on blocks of one vector env: grouped by how their
    gains act (the open loop apart), and one joint call gives each row its own controller's
    action bit for bit, at the step times and off them (the gains evaluated there)."""
    from controllers.compare import Scenario
    from controllers.compare.scenarios import build_controllers
    from hypergym.envs.row_block import RowBlock

    sc = {"shuttle-x100-disturbed": Scenario("shuttle-x100-disturbed", "shuttle",
                                             compression=100.0,
                                             env_kwargs={"turbulence": "severe",
                                                         "randomize": True}),
          "mc-long-fast": Scenario("mc-long-fast", "minor-circle", loop="long", r_bar=0.5,
                                   eps=1e-2)}[scenario]
    names = ("gms", "open-loop", "tv-lqr", "frozen-8")
    S = 3
    venv = sc.make_vec_env(len(names) * S)
    ctrls = [build_controllers(sc, RowBlock(venv, i * S, S), (n,))[0][0]
             for i, n in enumerate(names)]
    obs, info = venv.reset(seed=[4, 5, 6] * len(names))
    for c in ctrls:
        c.reset()
    groups = feedback_groups(ctrls, venv)
    assert groups == [[0, 2, 3], [1]]
    rng = np.random.default_rng(0)
    blocks = [slice(i * S, (i + 1) * S) for i in range(len(names))]
    tables = {tuple(g): JointFeedback([ctrls[i] for i in g], [blocks[i] for i in g])
              for g in groups if len(g) > 1}
    for t in (info["t"], info["t"] + 0.37, info["t"] + rng.uniform(0, 5, len(info["t"]))):
        for grp in (g for g in groups if len(g) > 1):
            alone = np.concatenate([ctrls[i].act(obs[blocks[i]], t[blocks[i]]) for i in grp])
            once = act_jointly([ctrls[i] for i in grp], obs, t, [blocks[i] for i in grp])
            np.testing.assert_array_equal(once, alone)
            # the kept actor: its table at the step times, the controllers' look-ups off them
            np.testing.assert_array_equal(tables[tuple(grp)].act(obs, t), alone)
        obs = obs + rng.normal(0, 0.5, obs.shape).astype(np.float32)



def test_joint_feedback_rows_out_of_order_and_bad_arguments():
    """Blocks given out of order (not one contiguous run of rows) act on their own rows, and
    a mismatch of controllers and row slices is refused with the counts."""
    from controllers.compare import Scenario
    from controllers.compare.scenarios import build_controllers
    from hypergym.envs.row_block import RowBlock

    sc = Scenario("mc-lat-fast", "minor-circle", loop="lat", r_bar=0.5, eps=1e-2)
    names = ("gms", "tv-lqr", "frozen-8")
    S = 2
    venv = sc.make_vec_env(len(names) * S)
    ctrls = [build_controllers(sc, RowBlock(venv, i * S, S), (n,))[0][0]
             for i, n in enumerate(names)]
    obs, info = venv.reset(seed=[1, 2] * len(names))
    for c in ctrls:
        c.reset()
    order = [2, 0]  # rows 4-5 then 0-1
    blocks = [slice(i * S, (i + 1) * S) for i in order]
    joint = JointFeedback([ctrls[i] for i in order], blocks)
    alone = np.concatenate([ctrls[i].act(obs[b], info["t"][b])
                            for i, b in zip(order, blocks, strict=True)])
    np.testing.assert_array_equal(joint.act(obs, info["t"]), alone)
    with pytest.raises(ValueError, match="2 controller"):
        JointFeedback(ctrls[:2], blocks[:1])
