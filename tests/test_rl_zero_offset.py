"""Zero-offset policies: zero action at zero error; the numpy actor equals SB3's predict."""

from __future__ import annotations

import numpy as np
import pytest
import stable_baselines3 as sb3
import torch
from stable_baselines3.common.vec_env import DummyVecEnv

from controllers.rl import zero_offset as zo
from controllers.rl.actor import NumpyActor
from controllers.rl.normalize import VecFixedNormalize
from controllers.rl.tasks import family

CASES = [("ppo", zo.ZeroOffsetPPOPolicy), ("sac", zo.ZeroOffsetSACPolicy),
         ("td3", zo.ZeroOffsetTD3Policy), ("ppo", "MlpPolicy")]


@pytest.fixture(scope="module")
def setting():
    fam = family("minor_circle_lat")
    norm = fam.normalizer()
    venv = VecFixedNormalize(DummyVecEnv([lambda: fam.make_train_env(0)]), norm)
    return fam, norm, venv


def _model(algo, policy, venv, n_states):
    kw = {"policy_kwargs": {"n_states": n_states}} if policy != "MlpPolicy" else {}
    model = getattr(sb3, algo.upper())(policy, venv, seed=0, device="cpu", **kw)
    with torch.no_grad():  # away from the initialisation, so that nothing is trivially zero
        gen = torch.Generator().manual_seed(1)
        for p in model.policy.parameters():
            p.add_(0.3 * torch.randn(p.shape, generator=gen))
    return model


def _raw_observations(venv, n=64):
    """Raw observations of real episodes (states and schedule as the env produces them)."""
    env = venv.venv.envs[0]
    rng = np.random.default_rng(0)
    obs, _ = env.reset(seed=5)
    out = [obs]
    while len(out) < n:
        obs, _, term, trunc, _ = env.step(rng.uniform(-0.3, 0.3, 2).astype(np.float32))
        out.append(obs)
        if term or trunc:
            obs, _ = env.reset()
    return np.array(out)


@pytest.mark.parametrize(("algo", "policy"), CASES,
                         ids=[f"{a}-{p if isinstance(p, str) else 'zero-offset'}"
                              for a, p in CASES])
def test_numpy_actor_equals_sb3_predict_on_the_normalised_path(setting, algo, policy):
    """The actor on raw observations against SB3's predict fed what VecFixedNormalize feeds
    it. SB3 evaluates in float32 and the actor in float64: a dot product over a layer of
    width 128 carries up to ~128 x 6e-8 of the sum of its |terms|, which with the perturbed
    weights here (pre-activations of order 10) is ~1e-4 of a unit action at most."""
    _, norm, venv = setting
    model = _model(algo, policy, venv, norm.n_states)
    raw = _raw_observations(venv)
    ours = NumpyActor(model, norm).actions(raw)
    theirs, _ = model.predict(venv.normalizer.observation(raw), deterministic=True)
    np.testing.assert_allclose(ours, np.clip(theirs, -1, 1), atol=1e-4)


@pytest.mark.parametrize(("algo", "policy"), CASES[:3], ids=["ppo", "sac", "td3"])
def test_zero_offset_policy_commands_nothing_at_zero_error(setting, algo, policy, tmp_path):
    _, norm, venv = setting
    model = _model(algo, policy, venv, norm.n_states)
    raw = _raw_observations(venv)
    raw[:, :norm.n_states] = 0.0
    theirs, _ = model.predict(norm.observation(raw), deterministic=True)
    assert np.abs(theirs).max() < 1e-6
    assert np.abs(NumpyActor(model, norm).actions(raw)).max() < 1e-12
    # and it survives saving and loading as SB3's own policies do
    model.save(tmp_path / "m")
    again = type(model).load(tmp_path / "m", device="cpu")
    full = _raw_observations(venv)
    np.testing.assert_array_equal(NumpyActor(again, norm).actions(full),
                                  NumpyActor(model, norm).actions(full))


def test_an_ordinary_policy_has_an_offset(setting):
    _, norm, venv = setting
    model = _model("ppo", "MlpPolicy", venv, norm.n_states)
    raw = _raw_observations(venv)
    raw[:, :norm.n_states] = 0.0
    assert np.abs(NumpyActor(model, norm).actions(raw)).max() > 1e-3


def test_zero_offset_policy_needs_n_states(setting):
    _, _, venv = setting
    with pytest.raises(ValueError, match="n_states"):
        sb3.PPO(zo.ZeroOffsetPPOPolicy, venv, device="cpu")
    with pytest.raises(ValueError, match="n_states"):
        zo.ZeroStateDifference(torch.nn.Identity(), 0)


def test_fixed_normalisation_of_terminal_observations_and_rewards(setting):
    fam, norm, _ = setting
    raw = DummyVecEnv([lambda: fam.make_train_env(0)])
    wrapped = VecFixedNormalize(DummyVecEnv([lambda: fam.make_train_env(0)]), norm)
    raw.seed(7)
    wrapped.seed(7)
    np.testing.assert_array_equal(wrapped.reset(), norm.observation(raw.reset()))
    a = np.full((1, 2), 0.9, dtype=np.float32)  # diverges: terminal observations occur
    seen_terminal = False
    for _ in range(400):
        o1, r1, d1, i1 = raw.step(a)
        o2, r2, d2, i2 = wrapped.step(a)
        np.testing.assert_array_equal(o2, norm.observation(o1))
        np.testing.assert_array_equal(r2, (r1.astype(np.float64) / norm.reward_scale)
                                      .astype(np.float32))
        assert (d1 == d2).all()
        if d1[0]:
            seen_terminal = True
            np.testing.assert_array_equal(i2[0]["terminal_observation"],
                                          norm.observation(i1[0]["terminal_observation"]))
    assert seen_terminal


def test_terminal_penalty_on_terminations_only(setting):
    """The penalty is subtracted on a divergence, never on a window's truncation."""
    fam, norm, _ = setting
    raw = DummyVecEnv([lambda: fam.make_train_env(0)])
    penalty = 250.0
    wrapped = VecFixedNormalize(DummyVecEnv([lambda: fam.make_train_env(0)]), norm,
                                terminal_penalty=penalty)
    raw.seed(3)
    wrapped.seed(3)
    raw.reset()
    wrapped.reset()
    kinds = set()
    for _ in range(900):
        # diverge for the first episode (full aileron and rudder), then fly open loop, which
        # stays inside the limits until its window ends
        a = np.full((1, 2), 0.9 if not kinds else 0.0, dtype=np.float32)
        _, r1, d1, i1 = raw.step(a)
        _, r2, _, _ = wrapped.step(a)
        scaled = (r1.astype(np.float64) / norm.reward_scale)
        if d1[0] and not i1[0]["TimeLimit.truncated"]:
            kinds.add("terminated")
            scaled = scaled - penalty
        elif d1[0]:
            kinds.add("truncated")
        np.testing.assert_array_equal(r2, scaled.astype(np.float32))
        if kinds == {"terminated", "truncated"}:
            break
    assert kinds == {"terminated", "truncated"}


@pytest.mark.parametrize("bad", [-1.0, float("nan"), float("inf"), "big", None, True])
def test_terminal_penalty_refuses_bad_values(setting, bad):
    fam, norm, _ = setting
    with pytest.raises(ValueError, match="terminal_penalty"):
        VecFixedNormalize(DummyVecEnv([lambda: fam.make_train_env(0)]), norm,
                          terminal_penalty=bad)
