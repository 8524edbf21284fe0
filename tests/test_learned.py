"""Learned policies: train, save, load, act; the numpy actor equals SB3's predict."""

import numpy as np
import pytest

from controllers.learned import LearnedPolicy, train


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_train_save_load_and_act(algo, tmp_path):
    meta = train(algo, tmp_path / algo, timesteps=256 if algo == "sac" else 512, seed=0,
                 n_envs=2, progress_bar=False,
                 env_kwargs={"start_dynamic_pressure": 0.5e4})
    assert meta["timesteps"] in (256, 512) and meta["wall_time_s"] > 0
    pol = LearnedPolicy(tmp_path / algo)
    rng = np.random.default_rng(0)
    for _ in range(20):
        obs = np.array([rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(0, 1),
                        rng.uniform(3, 25), rng.uniform(0, 15)], dtype=np.float32)
        a = pol.act(obs, 0.0)
        assert a.shape == (1,) and a.dtype == np.float32 and -1 <= a[0] <= 1
        # float64 numpy actor against SB3's float32 torch forward pass
        np.testing.assert_allclose(a, pol.predict_sb3(obs), atol=1e-5)


def test_missing_policy_says_how_to_make_it(tmp_path):
    with pytest.raises(FileNotFoundError, match="scripts/train.py"):
        LearnedPolicy(tmp_path / "nothing")


def test_bad_algo(tmp_path):
    with pytest.raises(ValueError, match="algo"):
        train("dqn", tmp_path / "x", timesteps=10)  # type: ignore[arg-type]
