"""hypergym/ReentryLateral-v0: its model is the entry's lateral LTV block, its observations the
nominal's schedule, and bad input is named. (The checkers, determinism, the vector env's bit
identity and the windows are the ENV_IDS tests of tests/test_envs_*.py.)"""

import gymnasium as gym
import numpy as np
import pytest

import hypergym  # noqa: F401
from hypergym.models.entry_6dof import entry_ltv
from hypergym.models.entry_plant import generic_entry_nominal

ID = "hypergym/ReentryLateral-v0"


@pytest.fixture(scope="module")
def env():
    return gym.make(ID)


def test_the_plant_is_the_lateral_block_of_the_entry_linearisation(env):
    """The env's A and B (parameter-free parts summed, nominal scale factors) at step
    midpoints against entry_ltv's lateral block, splined the same way: equal to the parts'
    finite-difference round-off (1e-6 of each matrix's largest entry)."""
    plant = env.unwrapped.config.plant
    ltv = entry_ltv(generic_entry_nominal())
    k = np.array([10, 3000, 9000, 14000])
    A, B, _ = plant.system(k, plant.nominal_scales, False)
    A_ref, B_ref = ltv.matrices(plant.grid.midpoints(k), "lat")
    for a, b in ((A, A_ref), (B, B_ref)):
        scale = np.abs(b).max(axis=(1, 2), keepdims=True)
        assert np.all(np.abs(a - b) <= 1e-6 * scale)


def test_the_observation_carries_the_nominal_schedule(env):
    obs, info = env.reset(seed=3)
    p = generic_entry_nominal().profile
    t = info["t"]
    assert obs[4] == 0.0  # progress
    assert obs[5] == pytest.approx(float(p.interpolate("mach", t=t)), rel=1e-6)
    assert obs[6] == pytest.approx(np.rad2deg(float(p.interpolate("bank", t=t))), abs=1e-4)
    assert obs[7] == pytest.approx(float(p.interpolate("dynamic_pressure", t=t)) / 1e3, rel=1e-6)
    assert env.unwrapped.config.obs_names[:4] == ("d_beta", "dp", "dr", "d_phi")


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="profile must be an EntryNominal, got str"):
        gym.make(ID, profile="generic")
    with pytest.raises(TypeError, match="eps"):
        gym.make(ID, eps=1e-3)
    with pytest.raises(ValueError, match="dt"):
        gym.make(ID, dt=float("nan"))


def test_the_coupled_env_is_the_eight_state_block_with_the_lateral_one_inside(env):
    """hypergym/Reentry-v0: A, B of the eight states (elevon, aileron, rudder) against
    entry_ltv's coupled local model rows 0-7, and its lateral corner is the lateral env's."""
    coupled = gym.make("hypergym/Reentry-v0")
    assert coupled.action_space.shape == (3,) and coupled.observation_space.shape == (12,)
    plant = coupled.unwrapped.config.plant
    ltv = entry_ltv(generic_entry_nominal())
    k = np.array([20, 7000, 14000])
    A, B, _ = plant.system(k, plant.nominal_scales, False)
    A12, B12 = ltv.matrices(plant.grid.midpoints(k), "coupled")
    for a, b in ((A, A12[:, :8, :8]), (B, B12[:, :8, 1:])):
        scale = np.abs(b).max(axis=(1, 2), keepdims=True)
        assert np.all(np.abs(a - b) <= 1e-6 * scale)
    lat = env.unwrapped.config.plant
    A_lat, B_lat, _ = lat.system(k, lat.nominal_scales, False)
    np.testing.assert_allclose(A[:, 4:, 4:], A_lat, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(B[:, 4:, 1:], B_lat, rtol=1e-12, atol=1e-15)
    assert np.abs(A[:, :4, 4:]).max() > 0  # the bank couples the loops
    with pytest.raises(TypeError, match="loop"):
        gym.make("hypergym/ReentryLateral-v0", loop="coupled")
