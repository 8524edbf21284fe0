"""Six-channel Dryden gusts along a minor circle: the generator, the spectra, determinism.

Numbers measured here are printed (run with ``-s``).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import linalg
from scipy.integrate import quad

from hypergym import turbulence as turb
from hypergym.envs.gusts import BatchedGusts
from hypergym.envs.gusts_minor_circle import CHANNELS, minor_circle_gust_tables
from hypergym.trajectories import minor_circle_profile


@pytest.fixture(scope="module")
def profile():
    return minor_circle_profile(0.5, 1e-3, n_points=9)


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
    tables = minor_circle_gust_tables(profile, (0.0, dt, n), "severe")
    assert tables.steps_per_interval == 100 and tables.Ad_T.shape == (5, 8, 8)
    assert tables.C_T.shape == (5, 8, 6) and tables.n_states == 8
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
        assert np.all(minor_circle_gust_tables(profile, (0.0, dt, n), sev).C_T == 0)
    with pytest.raises(ValueError, match="dt > 0"):
        minor_circle_gust_tables(profile, (0.0, -0.1, n))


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
    tables = minor_circle_gust_tables(profile, (t0, dt, 150), "severe")
    assert tables.Ad_T.shape[0] == 1
    t_mid = t0 + 0.5 * tables.steps_per_interval * dt
    V = float(profile.circular_speed * profile.s_of_t(t_mid))
    gen = turb.DrydenGenerator(
        turb.DrydenTurbulence(V, profile.altitude, profile.vehicle.reference_span, "severe", dt),
        n_env, np.random.default_rng(3))
    replay = np.random.default_rng(3)  # the generator's own draws, replayed
    gusts = BatchedGusts(tables, n_env)
    gusts.reset(slice(None), replay, noise=replay.standard_normal((n_env, 8)))
    k = np.zeros(n_env, dtype=np.intp)
    ref, got = [gen.value], [gusts.value(k)]
    for _ in range(149):
        ref.append(gen.step())
        gusts.step(k, replay, noise=replay.standard_normal((n_env, 8)))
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
    tables = minor_circle_gust_tables(profile, (0.0, dt, n), "severe")
    b, h = profile.vehicle.reference_span, profile.altitude
    ref = _sigma2(float(profile.speed[0]), b, h)
    np.testing.assert_allclose(ref, _sigma2(float(profile.speed[-1]), b, h), rtol=1e-7)
    L_u = turb.scale_lengths(h)[0]
    every = int(np.ceil(5 * L_u / profile.speed[0] / dt))
    rng = np.random.default_rng(11)
    gusts = BatchedGusts(tables, n_env)
    gusts.reset(slice(None), rng)
    snaps = [gusts.value(0)]
    for k in range(n):
        gusts.step(k, rng)
        if (k + 1) % every == 0:
            snaps.append(gusts.value(k + 1))
    samples = np.concatenate(snaps)
    var = np.mean(samples**2, axis=0)
    tol = 5 * np.sqrt(2 / len(samples))
    rel = var / ref - 1
    print("rms (m/s, rad/s):", np.sqrt(ref), "relative variance error:", rel, f"tol {tol:.3g}")
    assert np.all(np.abs(rel) < tol)


def test_same_seed_same_gusts(profile):
    tables = minor_circle_gust_tables(profile, (3.0, 0.1, 300), "severe")

    def run(seed):
        rng = np.random.default_rng(seed)
        g = BatchedGusts(tables, 5)
        g.reset(slice(None), rng)
        k = np.array([0, 40, 80, 120, 160])
        out = [g.value(k)]
        for i in range(140):
            g.step(k + i, rng)
            out.append(g.value(k + i + 1))
        return np.array(out)

    a, b = run(5), run(5)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, run(6))
