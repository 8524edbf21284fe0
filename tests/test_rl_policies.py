"""The committed policies: each loads, flies full profiles better than the open loop without
diverging (a quality floor, not the benchmark), and was trained with the committed
hyperparameter files.

A run is published to ``policies/`` only if it passes this floor: seed 0 of PPO and of the
residual PPO (on the GMS design) does in every family; seed 0 of SAC and TD3 does not in any
(the RL benchmark's table reports them), so the comparison skips those rows and says why."""

from __future__ import annotations

import json

import numpy as np
import pytest

from controllers.compare.runner import fly_episode
from controllers.compare.scenarios import POLICY_DIR
from controllers.policies import ZeroControl
from controllers.protocol import bound
from controllers.rl.protocol import load_actor
from controllers.rl.tasks import FAMILIES, RESIDUAL_FAMILIES, family
from controllers.rl.train import ALGORITHMS, hyperparameters

POLICIES = [(algo, fam) for fam in FAMILIES + RESIDUAL_FAMILIES for algo in ALGORITHMS
            if (POLICY_DIR / f"{algo}_{fam}").is_dir()]


def test_every_family_has_a_committed_policy():
    assert {fam for _, fam in POLICIES} == set(FAMILIES + RESIDUAL_FAMILIES)
    assert {algo for algo, fam in POLICIES if fam in RESIDUAL_FAMILIES} == {"ppo-residual"}
SEEDS = (0, 1)
"""Two of the comparison's seeds: a floor, so a few episodes suffice."""


@pytest.mark.parametrize(("algo", "fam"), POLICIES, ids=[f"{a}-{f}" for a, f in POLICIES])
def test_committed_policy_beats_the_open_loop_on_full_profiles(algo, fam):
    actor = load_actor(POLICY_DIR / f"{algo}_{fam}")
    for sc in family(fam).scenarios("clean")[:1] + family(fam).scenarios("disturbed")[:1]:
        env = sc.make_env()
        flown = bound(actor, sc, env)  # a residual policy is bound to the scenario's design
        for seed in SEEDS:
            learned = fly_episode(env, flown, seed)
            open_loop = fly_episode(env, ZeroControl(int(env.action_space.shape[0])), seed)
            assert not learned.terminated, f"{sc.name} seed {seed} diverged"
            assert len(learned.t) == env.unwrapped.n_steps + 1  # the full profile
            assert learned.cost < open_loop.cost, (sc.name, seed, learned.cost, open_loop.cost)
        env.close()


@pytest.mark.parametrize(("algo", "fam"), POLICIES, ids=[f"{a}-{f}" for a, f in POLICIES])
def test_committed_policy_was_trained_with_the_committed_hyperparameters(algo, fam):
    meta = json.loads((POLICY_DIR / f"{algo}_{fam}" / "run.json").read_text())
    assert meta["hyperparameters"] == hyperparameters(algo, fam)
    assert meta["timesteps"] >= meta["hyperparameters"]["n_timesteps"]
    assert meta["seed"] == 0 and meta["algo"] == algo and meta["family"] == fam
    for key in ("wall_time_s", "versions", "normalizer", "train_kwargs", "curve"):
        assert key in meta


@pytest.mark.parametrize(("algo", "fam"), POLICIES, ids=[f"{a}-{f}" for a, f in POLICIES])
def test_committed_policy_has_no_offset_at_zero_error(algo, fam):
    ev = json.loads((POLICY_DIR / f"{algo}_{fam}" / "eval.json").read_text())
    assert np.abs(np.array(ev["zero_state_action"]["action"])).max() < 1e-6
