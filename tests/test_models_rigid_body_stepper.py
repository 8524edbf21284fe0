"""The 6-DoF nonlinear-fidelity mode (hypergym.models.rigid_body_stepper) in the envs."""

from __future__ import annotations

import importlib
import math
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import hypergym  # noqa: F401
from hypergym.models.rigid_body_stepper import MAX_PHASE, substeps_for

DEG = math.pi / 180
BENCH_DIR = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture(scope="module")
def bench():
    """benchmarks/nonlinear_fidelity.py: the open-loop flights and their 12-state reference."""
    sys.path.insert(0, str(BENCH_DIR))
    try:
        yield importlib.import_module("nonlinear_fidelity")
    finally:
        sys.path.remove(str(BENCH_DIR))


@pytest.mark.parametrize("case", ["minor-circle", "entry"])
def test_nonlinear_mode_is_the_full_linear_model_to_first_order(bench, case):
    """Two upset sizes, open loop (the coupled loops on the r_bar = 0.5 circle from 10 s, and
    the entry's from 300 s; the benchmark's flights): the 6-DoF env's states against solve_ivp
    of the 12-state linear model (the nominal's own Jacobian, splined over its grid). The
    difference relative to the response shrinks in proportion to the size (slope 1), which is
    what a nonlinear model linearised correctly does, and what an error of the stepper's sign,
    scale, axes or nominal would not."""
    env_id, start = bench.CASES[case]
    errors = []
    for size in (1.0, 0.1):
        x0 = size * bench.DIRECTION
        env, t0, x = bench.fly(env_id, x0, start, "nonlinear")
        ref = bench.full_linear(case, env, x0, t0)
        scale = 1.0 / np.abs(ref).max(axis=0)  # each state relative to its own response
        errors.append(np.abs((x - ref) * scale).max())
    slope = math.log10(errors[0] / errors[1])
    # at a tenth of the upset, a few per cent of each state's own response at most (the
    # entry's yaw rate responds least: 4 %, 40 % at the whole upset)
    assert errors[1] < 0.05
    assert 0.85 < slope < 1.15, errors


@pytest.mark.parametrize("env_id", ["hypergym/MinorCircleLateral-v0", "hypergym/Reentry-v0"])
def test_the_unperturbed_env_stays_on_the_nominal(bench, env_id):
    """The nominal is an exact solution of the flown equations: from a zero state, the zero
    command keeps the perturbation at the RK4 and spline-evaluation round-off."""
    _, _, x = bench.fly(env_id, np.zeros(8 if env_id.endswith("Reentry-v0") else 4), 20.0,
                        "nonlinear")
    assert np.abs(x).max() < 1e-9


def test_vector_env_is_the_scalar_env_bit_for_bit():
    """Three sub-environments, two seeds and a command each, against the scalar env."""
    env_id = "hypergym/MinorCircleLateral-v0"
    kw = {"fidelity": "nonlinear", "max_episode_steps": 40}
    venv = gym.make_vec(env_id, num_envs=3, vectorization_mode="vector_entry_point", **kw)
    obs_v, _ = venv.reset(seed=[3, 4, 5])
    rng = np.random.default_rng(1)
    acts = rng.uniform(-0.3, 0.3, (25, 3, 2)).astype(np.float32)
    traj_v = [obs_v]
    for a in acts:
        obs_v, *_ = venv.step(a)
        traj_v.append(obs_v)
    for i, seed in enumerate((3, 4, 5)):
        env = gym.make(env_id, disable_env_checker=True, **kw)
        obs, _ = env.reset(seed=seed)
        traj = [obs]
        for a in acts:
            obs, *_ = env.step(a[i])
            traj.append(obs)
        np.testing.assert_array_equal(np.array(traj), np.array(traj_v)[:, i])


def test_bad_fidelity_arguments_are_refused_by_name():
    with pytest.raises(ValueError, match="fidelity"):
        gym.make("hypergym/MinorCircleLateral-v0", fidelity="6dof")
    with pytest.raises(ValueError, match="randomize is not available with fidelity"):
        gym.make("hypergym/ReentryLateral-v0", fidelity="nonlinear", randomize=True)
    with pytest.raises(ValueError, match="turbulence='light' is not available"):
        gym.make("hypergym/MinorCircleLongitudinal-v0", fidelity="nonlinear",
                 turbulence="light")
    with pytest.raises(ValueError, match="dt=-1"):
        substeps_for(-1.0, 2.0)
    # rho h at most MAX_PHASE, with the fewest sub-steps
    n = substeps_for(0.05, 4.7)
    assert 0.05 * 4.7 / n <= MAX_PHASE < 0.05 * 4.7 / (n - 1)


def test_a_free_state_beyond_its_limit_ends_the_episode():
    """The lateral loop on the 6-DoF leaves the longitudinal motion free: an angle of attack
    30 deg off the nominal (beyond the coupled loop's 20 deg) terminates the episode, in the
    scalar env and in row 1 of a vector env alone, though every lateral state is inside its
    limits; at 10 deg off, nothing ends. At 30 deg off the state is also past the vehicle's
    aerodynamic table (45 deg): the row is marked and ended, and the batch does not raise."""
    from hypergym.flight.rigid_body import from_local

    env_id = "hypergym/ReentryLateral-v0"
    env = gym.make(env_id, fidelity="nonlinear", disable_env_checker=True)
    venv = gym.make_vec(env_id, num_envs=3, vectorization_mode="vector_entry_point",
                        fidelity="nonlinear")
    for off_deg, ends in ((10.0, False), (30.0, True)):
        env.reset(seed=0, options={"initial_state": np.zeros(4)})
        core = env.unwrapped.core
        st = core.stepper
        y = st.local_nominal[[0]].copy()
        y[0, 1] += off_deg * DEG
        core.nl_state[0] = from_local(y, st.nominal.planet)[0]
        assert not st.outside(core.nl_state, np.zeros(1, np.intp), env.unwrapped.config
                              .free_limits)[0] or ends
        _, _, terminated, _, info = env.step(np.zeros(2, dtype=np.float32))
        assert terminated is ends
        assert np.all(np.abs(info["state"]) <= env.unwrapped.config.limits)
        venv.reset(seed=[0, 1, 2], options={"initial_state": np.zeros((3, 4))})
        vcore = venv.unwrapped.core
        vcore.nl_state[1] = from_local(y, st.nominal.planet)[0]
        _, _, term, _, _ = venv.step(np.zeros((3, 2), dtype=np.float32))
        assert term.tolist() == [False, ends, False]
