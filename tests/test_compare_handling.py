"""The frozen-time handling-qualities band: pair damping, mode split, limits, local gains."""

import numpy as np
import pytest

from controllers.compare import Scenario
from controllers.compare import handling as hq
from controllers.compare.batch import fly_episode
from controllers.compare.scenarios import build_controllers


def _pair(zeta, omega):
    s = omega * (-zeta + 1j * np.sqrt(1 - zeta**2 + 0j))
    return np.array([s]), np.array([np.conj(s) if zeta < 1 else
                                    omega * (-zeta - np.sqrt(zeta**2 - 1))])


@pytest.mark.parametrize(("zeta", "omega"), [(0.3, 2.0), (0.7, 0.5), (1.0, 3.0)])
def test_pair_damping_recovers_an_oscillator(zeta, omega):
    s1, s2 = _pair(zeta, omega)
    z, w = hq.pair_damping(s1, s2)
    np.testing.assert_allclose([z[0], w[0]], [zeta, omega], rtol=1e-12)


def test_an_overdamped_pair_and_a_split_pair():
    z, w = hq.pair_damping(np.array([-1.0 + 0j]), np.array([-4.0 + 0j]))
    np.testing.assert_allclose([w[0], z[0]], [2.0, 5.0 / 4.0], rtol=1e-12)  # (s+1)(s+4)
    z, w = hq.pair_damping(np.array([1.0 + 0j]), np.array([-4.0 + 0j]))
    assert np.isnan(z[0]) and np.isnan(w[0])


def _pitch(zeta, omega, Z=1.0):
    """A frozen pitch loop with alpha row (-Z, 1), trace -2 zeta omega, determinant omega^2."""
    a22 = -2 * zeta * omega + Z
    return np.array([[[-Z, 1.0], [-Z * a22 - omega**2, a22]]])


@pytest.mark.parametrize(("zeta", "cap", "inside", "damped"), [
    (0.5, 0.5, True, True),
    (0.25, 0.5, False, False),   # short-period damping below 0.30
    (2.5, 0.5, False, False),    # above 2.0
    (0.5, 5.0, False, True),     # CAP above 3.6: only the frequency limit fails
    (0.5, 0.05, False, True),    # CAP below 0.085
])
def test_the_short_period_limits(zeta, cap, inside, damped):
    V, Z = 1000.0, 1.0
    n_alpha = V * Z / hq.G0
    A = _pitch(zeta, np.sqrt(cap * n_alpha), Z)
    got = hq.band(A, A, hq.PITCH, np.array([V]))
    assert got is not None
    assert (bool(got[0][0]), bool(got[1][0])) == (inside, damped)


def _lateral(dutch, roll):
    """A lateral loop (beta, p, r, phi): a Dutch-roll block in (beta, r), the roll/spiral
    block in (p, phi); each block is the companion form of its root pair."""
    A = np.zeros((1, 4, 4))
    for (i, j), (s1, s2) in (((0, 2), dutch), ((1, 3), roll)):
        tr, det = float(np.real(s1 + s2)[0]), float(np.real(s1 * s2)[0])
        A[0, i, i], A[0, i, j], A[0, j, i], A[0, j, j] = tr, -det, 1.0, 0.0
    return A


@pytest.mark.parametrize(("roll", "inside", "why"), [
    ((-2.0, -0.01), True, "roll 0.5 s, stable spiral"),
    ((-0.5, -0.01), False, "roll-mode time constant 2 s > 1.4 s"),
    ((-2.0, 0.05), False, "spiral doubles in 13.9 s < 20 s"),
    ((-2.0, 0.02), True, "spiral doubles in 34.7 s"),
])
def test_the_roll_spiral_limits_as_real_roots(roll, inside, why):
    dutch = _pair(0.3, 2.0)
    got = hq.band(_lateral(dutch, (np.array([roll[0] + 0j]), np.array([roll[1] + 0j]))),
                  np.zeros((1, 4, 4)), hq.LAT, np.array([1000.0]))
    assert got is not None and bool(got[0][0]) is inside, why


@pytest.mark.parametrize(("dutch", "roll", "inside", "damped"), [
    ((0.3, 2.0), (0.7, 1.0), True, True),    # coupled roll/spiral, zeta omega = 0.7
    ((0.3, 2.0), (0.7, 0.5), False, False),  # zeta omega = 0.35 < 0.5
    ((0.05, 2.0), (0.7, 1.0), False, False),  # Dutch-roll damping below 0.08
    ((0.5, 0.35), (0.7, 1.0), False, True),  # Dutch-roll frequency below 0.4 rad/s only
])
def test_the_dutch_roll_is_told_from_a_coupled_roll_spiral_by_its_sideslip(dutch, roll,
                                                                            inside, damped):
    got = hq.band(_lateral(_pair(*dutch), _pair(*roll)), np.zeros((1, 4, 4)), hq.LAT,
                  np.array([1000.0]))
    assert got is not None and (bool(got[0][0]), bool(got[1][0])) == (inside, damped)


def test_a_loop_the_band_does_not_cover():
    assert hq.band(np.zeros((1, 8, 8)), np.zeros((1, 8, 8)), tuple("abcdefgh"),
                   np.ones(1)) is None


def test_sample_steps():
    np.testing.assert_array_equal(hq.sample_steps(5, 3), [0, 2, 4])
    assert len(hq.sample_steps(3)) == hq.SAMPLES
    with pytest.raises(ValueError, match="n_steps=0"):
        hq.sample_steps(0)


@pytest.fixture(scope="module")
def lateral_gms():
    sc = Scenario("mc-lat-fast", "minor-circle", loop="lat", r_bar=0.5, eps=1e-2)
    env = sc.make_env()
    (ctrl,), _ = build_controllers(sc, env, ("gms-order0",))
    rec = fly_episode(env, ctrl, 0)
    to_obs = np.asarray(env.unwrapped.config.to_obs, dtype=float)
    (K,) = hq.episode_gains(ctrl, [rec], to_obs, batch=False)
    return env, ctrl, rec, K


def test_the_local_gain_of_a_schedule_is_its_gain(lateral_gms):
    """Central differences of a linear law are exact but for the float32 rounding of the
    commands: each command is rounded by at most 2^-24 of itself, and the quotient divides
    that by the step 2h (in observation units)."""
    env, ctrl, rec, K = lateral_gms
    k = hq.sample_steps(len(rec.action))
    u_max = np.asarray(env.unwrapped.config.u_max, dtype=float)
    exact = -ctrl.gains(rec.t[k]) / u_max[:, None]
    to_obs = np.asarray(env.unwrapped.config.to_obs, dtype=float)
    bound = 2.0**-24 * 1.0 / (2 * hq.OBS_STEP) * to_obs.max() * 2  # |command| <= 1
    assert np.max(np.abs(K - exact)) <= bound


def test_the_frozen_closed_loop_of_the_order0_design_has_its_targets(lateral_gms):
    """The zeroth-order GMS lateral design places the Dutch roll at damping 0.7 and twice the
    open-loop frequency, and the roll/spiral pair at damping 0.7, frozen point by frozen
    point: the band's mode split must find exactly that. The gains are interpolated between
    the design's grid points, which leaves the placed damping off by up to 0.6 % of 0.7 and
    the ratio by up to 0.07 % here (measured); the tolerances are twice those."""
    env, _, rec, K = lateral_gms
    plant = env.unwrapped.config.plant
    k = hq.sample_steps(len(rec.action))
    A, B, _ = plant.system(k, tuple(rec.scales.tolist()), False)
    u_max = np.asarray(env.unwrapped.config.u_max, dtype=float)
    found = []
    for M in (A + B @ (u_max[:, None] * K), A):
        eig, vec = np.linalg.eig(M)
        (d1, d2), (r1, r2) = hq._lateral_pairs(eig.astype(complex), vec.astype(complex))
        found.append((hq.pair_damping(d1, d2), hq.pair_damping(r1, r2)))
    ((zd, wd), (zr, _)), ((_, wd_open), _) = found
    np.testing.assert_allclose(zd, 0.7, atol=0.0085)
    np.testing.assert_allclose(zr, 0.7, atol=0.0085)
    np.testing.assert_allclose(wd / wd_open, 2.0, atol=0.003)


@pytest.mark.parametrize("batch", [False, True])
def test_a_record_without_observations_is_refused_on_both_paths(lateral_gms, batch):
    import dataclasses

    env, ctrl, rec, _ = lateral_gms
    bare = dataclasses.replace(rec, obs=None)
    to_obs = np.asarray(env.unwrapped.config.to_obs, dtype=float)
    with pytest.raises(ValueError, match="a record has no observations"):
        hq.episode_gains(ctrl, [bare], to_obs, batch=batch)


def _groups_root_by_root(eig, vec):
    share = np.abs(vec[:, 0, :]) / (np.abs(vec[:, 0, :]) + np.abs(vec[:, 3, :]) + 1e-300)
    dutch, roll = [], []
    for k in range(len(eig)):
        g = hq._lateral_groups(eig[k], share[k])
        dutch.append(eig[k][g[0]])
        roll.append(eig[k][g[1]])
    return np.array(dutch), np.array(roll)


def test_the_batched_lateral_grouping_is_the_root_by_root_one():
    """Every pattern of roots: two conjugate pairs, one pair and two real roots, four real
    roots, repeated roots, and a row that fits none (NaN); the same roots, bit for bit."""
    rng = np.random.default_rng(11)
    mats = [rng.normal(size=(4, 4)) for _ in range(600)]
    mats += [np.diag(rng.normal(size=4)) + np.triu(rng.normal(size=(4, 4)), 1)
             for _ in range(100)]  # four real roots
    mats += [np.diag([-1.0, -1.0, -2.0, -2.0]), np.eye(4), np.zeros((4, 4))]  # repeated
    A = np.array(mats)
    eig, vec = (np.asarray(a, dtype=np.complex128) for a in np.linalg.eig(A))
    eig[-1, 2] = np.nan  # fits no pattern: the root-by-root rule
    patterns = {int(n) for n in (eig.imag > 0).sum(axis=1)}
    assert patterns == {0, 1, 2}
    (d1, d2), (r1, r2) = hq._lateral_pairs(eig, vec)
    dutch, roll = _groups_root_by_root(eig, vec)
    np.testing.assert_array_equal(np.stack([d1, d2], axis=1), dutch)
    np.testing.assert_array_equal(np.stack([r1, r2], axis=1), roll)


def test_controllers_that_flew_together_are_linearised_as_each_alone():
    """group_gains on the TV-LQR, two scheduled designs and the open loop after fly_group: each
    record's gains equal episode_gains of its controller alone, bit for bit."""
    from controllers.compare.batch import fly_group
    from controllers.joint_feedback import feedback_groups
    from hypergym.envs.row_block import RowBlock

    sc = Scenario("mc-lat-fast-disturbed", "minor-circle", loop="lat", r_bar=0.5, eps=1e-2,
                  env_kwargs={"randomize": True})
    names, seeds = ("tv-lqr", "open-loop", "gms", "frozen-8"), [3, 4, 5]
    S = len(seeds)
    venv = sc.make_vec_env(len(names) * S)
    ctrls = [build_controllers(sc, RowBlock(venv, i * S, S), (n,))[0][0]
             for i, n in enumerate(names)]
    flown = fly_group(venv, ctrls, seeds)
    to_obs = np.asarray(venv.unwrapped.config.to_obs, dtype=float)
    groups = feedback_groups(ctrls, venv)
    assert groups == [[0, 2, 3], [1]]
    together = hq.group_gains(ctrls, groups, flown, to_obs)
    for c, ctrl in enumerate(ctrls):
        alone = hq.episode_gains(ctrl, flown[c], to_obs, batch=True)
        assert len(together[c]) == S
        for a, b in zip(alone, together[c], strict=True):
            np.testing.assert_array_equal(a, b)
    assert np.abs(together[0][0]).max() > 0  # the TV-LQR's gains are not zero


@pytest.mark.parametrize(("name", "n_seeds"), [("shuttle-x100", 21), ("mc-lat-fast-disturbed", 3)])
def test_rowwise_controllers_are_linearised_on_all_samples_at_once_as_one_by_one(name, n_seeds):
    """The learned actors, a scheduled design and the open loop say ``rowwise``: every sample
    of every record in one batch per state and sign (4,200 rows for 21 records: as large as a
    comparison's batch of 20 seeds, where BLAS may split the rows among threads), the same
    gains, bit for bit, as the per-episode path's single calls."""
    from controllers.compare.batch import fly_group
    from hypergym.envs.row_block import RowBlock

    sc = (Scenario(name, "shuttle", compression=100.0) if name == "shuttle-x100" else
          Scenario(name, "minor-circle", loop="lat", r_bar=0.5, eps=1e-2,
                   env_kwargs={"randomize": True}))
    names, seeds = ("ppo", "ppo-residual", "gms", "open-loop"), list(range(3, 3 + n_seeds))
    S = len(seeds)
    venv = sc.make_vec_env(len(names) * S)
    ctrls = [build_controllers(sc, RowBlock(venv, i * S, S), (n,))[0][0]
             for i, n in enumerate(names)]
    assert all(c.rowwise for c in ctrls)
    flown = fly_group(venv, ctrls, seeds)
    to_obs = np.asarray(venv.unwrapped.config.to_obs, dtype=float)
    for ctrl, recs in zip(ctrls, flown, strict=True):
        together = hq.episode_gains(ctrl, recs, to_obs, batch=True)
        alone = hq.episode_gains(ctrl, recs, to_obs, batch=False)
        for a, b in zip(together, alone, strict=True):
            assert a.shape == (hq.SAMPLES, *b.shape[1:])
            assert a.tobytes() == b.tobytes(), ctrl.name
    venv.close()
