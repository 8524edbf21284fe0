"""The RL tasks: training windows, evaluation scenarios and the fixed normalisation."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import hypergym  # noqa: F401
from controllers.rl.tasks import FAMILIES, WINDOW_STEPS, Normalizer, family


@pytest.fixture(scope="module")
def reentry():
    return family("reentry_pitch")


def test_reentry_normalizer_constants_by_hand(reentry):
    """States over the dispersion (1 deg, 0.5 deg/s); reward over dt b'Qb = 0.1 (1 + 1/4)
    with the Bryson weights Q = diag(1/(1 deg)^2, 1/(1 deg/s)^2)."""
    n = reentry.normalizer()
    assert n.n_states == 2
    assert n.offset[:2] == (0.0, 0.0)
    np.testing.assert_allclose(n.scale[:2], (1.0, 0.5), rtol=1e-12)
    np.testing.assert_allclose(n.reward_scale, 0.1 * (1.0 + 0.25), rtol=1e-12)


@pytest.mark.parametrize("name", FAMILIES)
def test_schedule_rows_map_into_unit_interval(name):
    fam = family(name)
    norm = fam.normalizer()
    for i in range(len(fam.train_kwargs)):
        env = fam.make_train_env(i)
        rows = env.unwrapped.config.schedule_rows
        z = norm.observation(rows)[:, norm.n_states:]
        assert np.all(np.abs(z) <= 1.0 + 1e-6)
        # a zero state is a zero observation
        assert np.all(norm.observation(rows)[:, :norm.n_states] == 0.0)
        env.close()


@pytest.mark.parametrize("name", FAMILIES)
def test_training_windows_cover_the_profile(name):
    fam = family(name)
    for kw in fam.train_kwargs:
        env = gym.make(fam.env_id, max_episode_steps=None, **{k: v for k, v in kw.items()
                                                              if k != "window"})
        spec = env.unwrapped.config
        lo, hi, dur = kw["window"]
        assert lo == 0.0
        assert dur == pytest.approx(WINDOW_STEPS * spec.dt)
        assert hi + dur == pytest.approx(spec.n_steps * spec.dt)  # the last window ends at the end
        env.close()


def test_a_window_episode_truncates_after_its_duration(reentry):
    env = reentry.make_train_env(0)
    env.reset(seed=3)
    k = 0
    while True:
        _, _, term, trunc, _ = env.step(np.zeros(1, dtype=np.float32))
        k += 1
        if term or trunc:
            break
    assert trunc and not term and k == WINDOW_STEPS


def test_evaluation_is_on_the_comparison_scenarios(reentry):
    assert [s.name for s in reentry.scenarios("clean")] == ["shuttle"]
    assert [s.name for s in reentry.scenarios("disturbed")] == ["shuttle-disturbed"]
    lat = family("minor_circle_lat")
    assert [s.name for s in lat.scenarios("clean")] == ["mc-lat-r1", "mc-lat-r0.5", "mc-lat-r0.1"]
    with pytest.raises(ValueError, match="condition"):
        lat.scenarios("noisy")
    es = family("minor_circle_lat_es")  # the eigenstructure scenarios, as the comparison flies
    assert [s.name for s in es.scenarios("clean")] == [
        "mc-lat-es-r1", "mc-lat-es-r0.5", "mc-lat-es-r0.1"]
    assert [s.name for s in es.scenarios("disturbed")] == ["mc-lat-es-r0.5-disturbed"]
    assert {s.method for s in es.scenarios("clean") + es.scenarios("disturbed")} == {
        "eigenstructure"}
    assert es.normalizer() == lat.normalizer()  # the same env and tasks


def test_normalizer_json_roundtrip_and_bad_input(reentry):
    n = reentry.normalizer()
    assert Normalizer.from_json(n.to_json()) == n
    with pytest.raises(ValueError, match="not a normaliser"):
        Normalizer.from_json({"offset": [0.0]})
    with pytest.raises(ValueError, match="zero offset"):
        Normalizer(offset=(1.0, 0.0), scale=(1.0, 1.0), reward_scale=1.0, n_states=1)
    with pytest.raises(ValueError, match="scale"):
        Normalizer(offset=(0.0,), scale=(0.0,), reward_scale=1.0, n_states=1)
    with pytest.raises(ValueError, match="reward_scale"):
        Normalizer(offset=(0.0,), scale=(1.0,), reward_scale=float("nan"), n_states=1)
    with pytest.raises(ValueError, match="unknown family"):
        family("cartpole")


@pytest.mark.parametrize("name", ["minor_circle_long_holdout", "minor_circle_lat_holdout"])
def test_holdout_split_never_trains_on_the_judged_circle(name):
    fam = family(name)
    assert sorted({kw["r_bar"] for kw in fam.train_kwargs}) == [0.1, 1.0]
    assert [s.r_bar for s in fam.scenarios("clean") + fam.scenarios("disturbed")] == [0.5, 0.5]


@pytest.mark.parametrize("name", FAMILIES)
def test_the_curriculum_goes_from_clean_to_every_task(name):
    from controllers.compare.scenarios import is_disturbed

    fam = family(name)
    stages = fam.curriculum()
    ends = [end for end, _ in stages]
    assert ends == sorted(ends) and ends[-1] == 1.0 and len(set(ends)) == len(ends)
    assert stages[-1][1] == fam.train_kwargs
    for _, tasks in stages[:-1]:
        assert tasks and not any(is_disturbed(k) for k in tasks)
    if name.startswith("minor_circle"):
        assert {k["r_bar"] for k in stages[0][1]} == {1.0}  # the great circle first


def test_a_curriculum_run_trains_every_stage(tmp_path):
    import json

    from controllers.rl.train import train_run

    # 6 envs x 512 steps a rollout: the stages end at 0.2, 0.5 and 1.0 of 9216 steps, one
    # rollout each
    meta = train_run("minor_circle_lat", "ppo", 0, tmp_path, timesteps=9216,
                     progress_bar=False, tensorboard=False, curriculum=True)
    assert meta["timesteps"] == 9216
    saved = json.loads((tmp_path / "minor_circle_lat" / "ppo" / "seed0" / "run.json")
                       .read_text())
    assert [s["end"] for s in saved["curriculum"]] == [0.2, 0.5, 1.0]
    assert len(saved["curriculum"][0]["train_kwargs"]) == 1
