"""Dryden gusts along an episode grid (:mod:`hypergym.envs.gusts`): the generator, the spectra,
determinism and batching, for the re-entry pitch plant (channels ``u, w, q``) and the
minor-circle plants (all six channels).

Numbers measured here are printed (run with ``-s``).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import linalg
from scipy.integrate import quad

from hypergym import turbulence as turb
from hypergym.envs.gusts import BatchedGusts, dryden_tables
from hypergym.envs.reentry_pitch import GUST_UPDATE_INTERVAL, default_profile
from hypergym.models.discretize import EpisodeGrid
from hypergym.models.minor_circle_plant import minor_circle_plant
from hypergym.models.pitch_plant import pitch_plant
from hypergym.trajectories import cached_profile, minor_circle_profile

CHANNELS = turb.CHANNELS
UPDATE_INTERVAL = 10.0
"""The update interval of the minor-circle tables in the tests below (s)."""


@pytest.fixture(scope="module")
def entry():
    return default_profile()


@pytest.fixture(scope="module")
def profile():
    return minor_circle_profile(0.5, 1e-3, n_points=9)


def pitch_tables(profile, grid, severity="severe"):
    return dryden_tables(pitch_plant(profile, grid), severity, GUST_UPDATE_INTERVAL)


def mc_tables(profile, grid, severity="severe", update_interval=UPDATE_INTERVAL):
    return dryden_tables(minor_circle_plant(profile, "coupled", False, grid), severity,
                         update_interval)


def normals(rng, n, tables):
    return rng.standard_normal((n, tables.n_states))


# -------------------------------------------------------------------- re-entry pitch plant
def test_batched_gusts_equal_dryden_generator_at_one_condition(entry):
    """Within one update interval, fed the generator's noise, the gusts are the generator's."""
    dt, n_env = 0.1, 4
    tables = pitch_tables(entry, EpisodeGrid(220.8, dt, 50))
    assert tables.Ad_T.shape[0] == 1 and tables.n_states == 4
    assert tables.channels == ("u", "w", "q")
    kept = np.concatenate(tables.groups)
    t_mid = 220.8 + 0.5 * tables.steps_per_interval * dt  # the interval midpoint
    V = float(entry.interpolate("velocity", t=t_mid))
    h = float(entry.interpolate("altitude", t=t_mid))
    gen = turb.DrydenGenerator(turb.DrydenTurbulence(V, h, entry.vehicle.span, "severe", dt),
                               n_env, np.random.default_rng(7))
    replay = np.random.default_rng(7)  # the generator's own draws, replayed
    gusts = BatchedGusts(tables, n_env)
    gusts.reset(slice(None), replay.standard_normal((n_env, 8))[:, kept])
    k = np.zeros(n_env, dtype=np.intp)
    ref, got = [gen.value[:, [0, 2, 4]]], [gusts.value(k)]
    for _ in range(49):
        ref.append(gen.step()[:, [0, 2, 4]])
        gusts.step(k, replay.standard_normal((n_env, 8))[:, kept])
        got.append(gusts.value(k))
    ref_a, got_a = np.array(ref), np.array(got)
    assert np.std(ref_a[..., 1]) > 0.5  # severe: about 1.6 m/s rms at 76 km
    np.testing.assert_allclose(got_a, ref_a, rtol=1e-12, atol=1e-14 * np.abs(ref_a).max())


def test_gusts_per_env_intervals(entry):
    tables = pitch_tables(entry, EpisodeGrid(220.8, 0.1, 1000))
    assert tables.steps_per_interval == 100 and tables.Ad_T.shape[0] == 10
    gusts = BatchedGusts(tables, 3)
    rng = np.random.default_rng(0)
    gusts.reset(slice(None), normals(rng, 3, tables))
    k = np.array([0, 150, 999])
    z = rng.standard_normal((3, 4))
    x_before = gusts._x.copy()
    v_mixed = gusts.value(k)
    gusts.step(k, z)
    for i in range(3):
        j = min(k[i] // 100, 9)
        np.testing.assert_allclose(v_mixed[i], x_before[i] @ tables.C_T[j], rtol=1e-14)
        x_new = x_before[i] @ tables.Ad_T[j] + z[i] @ tables.F_T[j]
        np.testing.assert_allclose(gusts._x[i], x_new, rtol=1e-14)


@pytest.mark.parametrize("plant_kind", ["pitch", "minor_circle"])
def test_last_interval_condition_is_clipped_to_the_end_of_the_nominal(entry, profile,
                                                                      plant_kind):
    """The flight condition of a short last interval, whose midpoint is past the end of the
    nominal, is taken at the end of the nominal (module notes), as before the core was
    unified: the re-entry grid of dt = 0.3 s ends with 1 step of an interval of 33, the
    minor-circle program at its default dt = 0.05 s with 7 of 20."""
    if plant_kind == "pitch":
        grid = EpisodeGrid.span(220.8, float(entry.t[-1]), 0.3)
        plant = pitch_plant(entry, grid)
        interval, t_end = GUST_UPDATE_INTERVAL, float(entry.t[-1])
        V = float(entry.interpolate("velocity", t=t_end))
        h = float(entry.interpolate("altitude", t=t_end))
        b = entry.vehicle.span
    else:
        grid = EpisodeGrid.span(0.0, float(profile.t[-1]), 0.05)
        plant = minor_circle_plant(profile, "coupled", False, grid)
        interval, t_end = 1.0, float(profile.t[-1])
        V = float(profile.circular_speed * profile.s_of_t(t_end))
        h, b = profile.altitude, profile.vehicle.reference_span
    m = round(interval / grid.dt)
    n_int = -(-grid.n_steps // m)
    assert grid.t0 + grid.dt * ((n_int - 1) * m + 0.5 * m) > t_end  # the case to cover
    tables = dryden_tables(plant, "severe", interval)
    assert tables.Ad_T.shape[0] == n_int
    gen = turb.DrydenGenerator(turb.DrydenTurbulence(V, h, b, "severe", grid.dt), 1,
                               np.random.default_rng(0))
    kept = np.concatenate(tables.groups)
    np.testing.assert_allclose(tables.Ad_T[-1], gen._Ad_T[np.ix_(kept, kept)], rtol=1e-13,
                               atol=1e-15)


# -------------------------------------------------------------- minor circle: six channels
def _sigma2(V, b, h, severity="severe"):
    """Variance of each channel: the integral of |H(j omega)|^2 of the transfer functions."""
    H = turb.forming_filters(V, b, turb.intensities(h, severity), turb.scale_lengths(h))
    out = []
    for c in CHANNELS:
        num, den = (np.asarray(a[0][0], dtype=float) for a in (H[c].num, H[c].den))

        def psd(w, num=num, den=den):
            return abs(np.polyval(num, 1j * w) / np.polyval(den, 1j * w)) ** 2

        out.append(quad(psd, 0, np.inf, limit=200, epsabs=0, epsrel=1e-10)[0])
    return np.array(out)


def test_tables_follow_the_speed_program(profile):
    dt, n = 0.1, 450
    grid = EpisodeGrid(0.0, dt, n)
    tables = mc_tables(profile, grid)
    assert tables.steps_per_interval == 100 and tables.Ad_T.shape == (5, 8, 8)
    assert tables.C_T.shape == (5, 8, 6) and tables.n_states == 8
    assert tables.channels == CHANNELS
    np.testing.assert_array_equal(np.concatenate(tables.groups), np.arange(8))
    # the exact speed program is the profile's speed on its grid
    np.testing.assert_allclose(profile.circular_speed * profile.s_of_t(profile.t), profile.speed,
                               rtol=1e-12)
    # interval j's transition is the generator's at its midpoint speed
    b, h = profile.vehicle.reference_span, profile.altitude
    for j in (0, 4):
        V = profile.circular_speed * profile.s_of_t(dt * (100 * j + 50))
        gen = turb.DrydenGenerator(turb.DrydenTurbulence(float(V), h, b, "severe", dt), 1,
                                   np.random.default_rng(0))
        np.testing.assert_allclose(tables.Ad_T[j], gen._Ad_T, rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(tables.C_T[j], gen._C_T, rtol=1e-13, atol=0)
    for sev in ("light", "moderate"):  # MIL-F-8785C: zero above 65,000 ft
        assert np.all(mc_tables(profile, grid, sev).C_T == 0)
    # the grid refuses a non-positive step, the tables a non-positive update interval
    with pytest.raises(ValueError, match="dt"):
        EpisodeGrid.span(0.0, 45.0, -0.1)
    with pytest.raises(ValueError, match="update_interval"):
        mc_tables(profile, grid, update_interval=0.0)


def test_stationary_covariance_does_not_depend_on_speed(profile):
    """Frozen field: every filter state is a spatial quantity (module notes)."""
    b, h = profile.vehicle.reference_span, profile.altitude
    P = []
    for V in (profile.speed[0], profile.speed[-1]):
        sys = turb.forming_state_space(float(V), b, turb.intensities(h, "severe"),
                                       turb.scale_lengths(h))
        B = np.asarray(sys.B) * np.sqrt(np.pi)
        P.append(linalg.solve_continuous_lyapunov(np.asarray(sys.A), -B @ B.T))
    np.testing.assert_allclose(P[0], P[1], rtol=0, atol=1e-13)


def test_equal_to_dryden_generator_within_one_interval(profile):
    dt, n_env, t0 = 0.05, 4, 12.0
    tables = mc_tables(profile, EpisodeGrid(t0, dt, 150))
    assert tables.Ad_T.shape[0] == 1
    t_mid = t0 + 0.5 * tables.steps_per_interval * dt
    V = float(profile.circular_speed * profile.s_of_t(t_mid))
    gen = turb.DrydenGenerator(
        turb.DrydenTurbulence(V, profile.altitude, profile.vehicle.reference_span, "severe", dt),
        n_env, np.random.default_rng(3))
    replay = np.random.default_rng(3)  # the generator's own draws, replayed
    gusts = BatchedGusts(tables, n_env)
    gusts.reset(slice(None), replay.standard_normal((n_env, 8)))
    k = np.zeros(n_env, dtype=np.intp)
    ref, got = [gen.value], [gusts.value(k)]
    for _ in range(149):
        ref.append(gen.step())
        gusts.step(k, replay.standard_normal((n_env, 8)))
        got.append(gusts.value(k))
    ref_a, got_a = np.array(ref), np.array(got)
    assert got_a.shape == (150, n_env, 6) and np.std(ref_a[..., 2]) > 0.5
    scale = np.abs(ref_a).max(axis=(0, 1))
    err = np.abs(got_a - ref_a).max(axis=(0, 1)) / scale
    print("generator vs tables, max error / max value per channel:", err)
    assert np.all(err < 1e-12)


def test_stationary_variance_over_a_long_run(profile):
    """Variance of each channel over 30 s (three speed updates, V from 1580 to 2670 m/s).

    Snapshots 1.7 s apart (5 correlation times ``L_u / V`` of the slowest channel at the lowest
    speed) across 4000 environments are treated as independent: ``N`` = 18 x 4000 samples, so
    the sample variance has a relative standard deviation ``sqrt(2 / N)`` = 0.53 %; the test
    allows 5 of them.
    """
    dt, n_env, n = 0.05, 4000, 600
    tables = mc_tables(profile, EpisodeGrid(0.0, dt, n))
    b, h = profile.vehicle.reference_span, profile.altitude
    ref = _sigma2(float(profile.speed[0]), b, h)
    np.testing.assert_allclose(ref, _sigma2(float(profile.speed[-1]), b, h), rtol=1e-7)
    L_u = turb.scale_lengths(h)[0]
    every = int(np.ceil(5 * L_u / profile.speed[0] / dt))
    rng = np.random.default_rng(11)
    gusts = BatchedGusts(tables, n_env)
    gusts.reset(slice(None), normals(rng, n_env, tables))
    snaps = [gusts.value(np.zeros(n_env, dtype=np.intp))]
    for k in range(n):
        gusts.step(np.full(n_env, k), normals(rng, n_env, tables))
        if (k + 1) % every == 0:
            snaps.append(gusts.value(np.full(n_env, k + 1)))
    samples = np.concatenate(snaps)
    var = np.mean(samples**2, axis=0)
    tol = 5 * np.sqrt(2 / len(samples))
    rel = var / ref - 1
    print("rms (m/s, rad/s):", np.sqrt(ref), "relative variance error:", rel, f"tol {tol:.3g}")
    assert np.all(np.abs(rel) < tol)


def test_same_seed_same_gusts(profile):
    tables = mc_tables(profile, EpisodeGrid(3.0, 0.1, 300))

    def run(seed):
        rng = np.random.default_rng(seed)
        g = BatchedGusts(tables, 5)
        g.reset(slice(None), normals(rng, 5, tables))
        k = np.array([0, 40, 80, 120, 160])
        out = [g.value(k)]
        for i in range(140):
            g.step(k + i, normals(rng, 5, tables))
            out.append(g.value(k + i + 1))
        return np.array(out)

    a, b = run(5), run(5)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, run(6))


@pytest.mark.parametrize("rowwise", [True, False])
def test_batched_gusts_do_not_depend_on_the_batch(rowwise):
    """Row i of the gusts is the same for a batch of N and for a batch of one, also when the
    environments are in different update intervals."""
    rng = np.random.default_rng(0)
    grid = EpisodeGrid(0.0, 0.05, 112)
    tables = mc_tables(cached_profile(0.5, 1e-2, None), grid, update_interval=1.0)
    N = 33
    batch = BatchedGusts(tables, N, rowwise=rowwise)
    ones = [BatchedGusts(tables, 1, rowwise=rowwise) for _ in range(N)]
    z0 = normals(rng, N, tables)
    batch.reset(np.arange(N), z0)
    for i, g in enumerate(ones):
        g.reset(slice(None), z0[i:i + 1])
    for step in range(60):
        k = np.full(N, step) if step < 30 else step + np.arange(N)  # shared, then mixed
        w = normals(rng, N, tables)
        v = batch.value(k)
        batch.step(k, w)
        for i, g in enumerate(ones):
            np.testing.assert_array_equal(v[i], g.value(k[i:i + 1])[0])
            g.step(k[i:i + 1], w[i:i + 1])
