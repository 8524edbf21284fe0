"""Dryden turbulence against independent answers.

Statistical tolerances are derived, not tuned: every check allows ``Z = 4`` standard errors,
computed from the sample size and the model's correlation functions (or, where no closed form is
at hand, from the scatter between independent realisations).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy import integrate, linalg, signal

from hypergym import turbulence as turb

Z = 4.0  # standard errors allowed in every statistical check
FT_M = 0.3048  # international foot (m), restated here on purpose
KT_MS = 1852.0 / 3600.0  # knot (m/s)
IDX = {c: i for i, c in enumerate("uvwpqr")}

# Condition A: statistics. Moderate turbulence at 6 km (19,685 ft), 300 m/s, span 24 m.
PARAMS_A = turb.DrydenTurbulence(V=300.0, h=6000.0, b=24.0, severity="moderate", dt=0.02)
N_ENVS_A, N_STEPS_A = 200, 4000


def variance(H) -> float:
    """Analytic variance int_0^inf |H(j w)|^2 dw of a python-control transfer function."""
    return integrate.quad(lambda w: abs(H(1j * w)) ** 2, 0.0, np.inf, limit=500)[0]


def covariance(Ha, Hb) -> float:
    """Analytic covariance int_0^inf Re(Ha conj(Hb)) dw of two filters on one noise."""
    return integrate.quad(
        lambda w: (Ha(1j * w) * np.conj(Hb(1j * w))).real, 0.0, np.inf, limit=500
    )[0]


def rho_u(tau: np.ndarray, V: float, L: float) -> np.ndarray:
    """Dryden longitudinal correlation function exp(-V tau / L)."""
    return np.exp(-V * np.abs(tau) / L)


def rho_vw(tau: np.ndarray, V: float, L: float) -> np.ndarray:
    """Dryden transverse correlation function (1 - x / 2) exp(-x), x = V tau / L."""
    x = V * np.abs(tau) / L
    return (1.0 - 0.5 * x) * np.exp(-x)


def se_mean_square(rho: np.ndarray, n: int, n_envs: int) -> float:
    """Relative standard error of mean(x^2) over n_envs Gaussian series of length n.

    Var(mean x_t^2) / sigma^4 = 2 / (n^2 n_envs) sum_{|k|<n} (n - |k|) rho(k)^2, rho(k) at k >= 0.
    """
    k = np.arange(n)
    weights = np.where(k == 0, n, 2 * (n - k))
    return float(np.sqrt(2.0 * np.sum(weights * rho[:n] ** 2) / (n**2 * n_envs)))


def se_cross(rho_a: np.ndarray, rho_b: np.ndarray, n: int, n_envs: int) -> float:
    """Bartlett standard error of the lag-0 correlation of two independent series."""
    k = np.arange(n)
    weights = np.where(k == 0, n, 2 * (n - k))
    return float(np.sqrt(np.sum(weights * rho_a[:n] * rho_b[:n]) / (n**2 * n_envs)))


def folded_psd(H, f: np.ndarray, fs: float, n_alias: int = 400) -> np.ndarray:
    """One-sided PSD per Hz of the process sampled at fs: 2 pi sum_k |H(j 2 pi (f + k fs))|^2.

    |H(j w)|^2 is the one-sided PSD per rad/s; per Hz it is 2 pi |H|^2, and sampling folds the
    two-sided spectrum pi |H|^2 onto [-fs/2, fs/2] (aliasing), doubled again for one side.
    """
    grid = np.asarray(f)[None, :] + np.arange(-n_alias, n_alias + 1)[:, None] * fs
    resp = np.abs(H(2j * np.pi * grid.ravel())) ** 2
    return 2 * np.pi * resp.reshape(grid.shape).sum(axis=0)


def batch_se(per_env: np.ndarray) -> float:
    """Standard error of a mean over independent realisations."""
    return float(per_env.std(ddof=1) / np.sqrt(per_env.size))


@pytest.fixture(scope="module")
def run_a() -> np.ndarray:
    gen = turb.DrydenGenerator(PARAMS_A, N_ENVS_A, np.random.default_rng(20240611))
    return gen.simulate(N_STEPS_A)  # (n_steps, n_envs, 6)


# ----------------------------------------------------------------------------- altitude rules
def test_low_altitude_rules_match_formulas() -> None:
    for h_ft in (10.0, 100.0, 500.0, 999.0):
        d = 0.177 + 0.000823 * h_ft
        L_u, L_v, L_w = turb.scale_lengths(h_ft * FT_M)
        assert L_w == pytest.approx(h_ft * FT_M, rel=1e-12)
        assert L_u == pytest.approx(h_ft / d**1.2 * FT_M, rel=1e-12)
        assert L_v == pytest.approx(L_u, rel=1e-12)
        for sev, w20 in zip(turb.SEVERITIES, (15.0, 30.0, 45.0), strict=True):
            s_u, s_v, s_w = turb.intensities(h_ft * FT_M, sev)
            assert s_w == pytest.approx(0.1 * w20 * KT_MS, rel=1e-12)
            assert s_u == pytest.approx(0.1 * w20 * KT_MS / d**0.4, rel=1e-12)
            assert s_v == pytest.approx(s_u, rel=1e-12)
    # below 10 ft the (singular at 0) rule is clamped at 10 ft
    assert turb.scale_lengths(0.0) == turb.scale_lengths(10.0 * FT_M)
    assert turb.intensities(0.0, "severe") == turb.intensities(10.0 * FT_M, "severe")


@pytest.mark.parametrize(
    ("h_ft", "severity", "sigma_fps"),
    [
        (15000.0, "moderate", 8.0),
        (25000.0, "severe", 20.0),
        (45000.0, "severe", 15.1),
        (30000.0, "moderate", 0.5 * (6.6 + 5.0)),
        (2000.0, "moderate", 9.6 + (10.6 - 9.6) * 250.0 / 2000.0),
        (5000.0, "light", 7.4 + (6.7 - 7.4) * 1250.0 / 3750.0),
        (60000.0, "light", 0.0),
        (80000.0, "severe", 5.1),
        (100000.0, "severe", 5.1),  # held above the table
        (300000.0, "moderate", 0.0),
    ],
)
def test_high_altitude_table(h_ft: float, severity: turb.Severity, sigma_fps: float) -> None:
    sig = turb.intensities(h_ft * FT_M, severity)
    assert sig == pytest.approx((sigma_fps * FT_M,) * 3, rel=1e-12, abs=1e-15)
    assert turb.scale_lengths(h_ft * FT_M) == pytest.approx(
        (1750.0 * FT_M, 875.0 * FT_M, 875.0 * FT_M), rel=1e-12
    )


def test_transition_layer_is_linear_between_1000_and_2000_ft() -> None:
    for sev in turb.SEVERITIES:
        lo_s = np.array(turb.intensities(1000.0 * FT_M, sev))
        hi_s = np.array(turb.intensities(2000.0 * FT_M, sev))
        lo_l = np.array(turb.scale_lengths(1000.0 * FT_M))
        hi_l = np.array(turb.scale_lengths(2000.0 * FT_M))
        assert lo_l == pytest.approx(1000.0 * FT_M)  # the low rule gives 1000 ft at 1000 ft
        for t in (0.25, 0.5, 0.9):
            h = (1000.0 + 1000.0 * t) * FT_M
            assert turb.intensities(h, sev) == pytest.approx((1 - t) * lo_s + t * hi_s, rel=1e-12)
            assert turb.scale_lengths(h) == pytest.approx((1 - t) * lo_l + t * hi_l, rel=1e-12)


def test_bad_inputs_raise_naming_the_value() -> None:
    with pytest.raises(ValueError, match=r"-5\.0"):
        turb.scale_lengths(-5.0)
    with pytest.raises(ValueError, match=r"-1\.5"):
        turb.intensities(-1.5, "light")
    with pytest.raises(ValueError, match="extreme"):
        turb.intensities(100.0, "extreme")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="nan"):
        turb.scale_lengths(float("nan"))
    for kwargs, text in (
        ({"V": 0.0}, "V"),
        ({"V": -3.0}, "-3.0"),
        ({"dt": 0.0}, "dt"),
        ({"dt": -0.1}, "-0.1"),
        ({"h": -2.0}, "-2.0"),
        ({"b": 0.0}, "b"),
        ({"severity": "mild"}, "mild"),
    ):
        args = {"V": 100.0, "h": 1000.0, "b": 10.0, "severity": "light", "dt": 0.01} | kwargs
        with pytest.raises(ValueError, match=text):
            turb.DrydenTurbulence(**args)  # type: ignore[arg-type]
    gen = turb.DrydenGenerator(PARAMS_A, 2, np.random.default_rng(0))
    with pytest.raises(ValueError, match="-10"):
        gen.set_flight_condition(300.0, -10.0)
    with pytest.raises(ValueError, match="0.0"):
        gen.set_flight_condition(0.0, 100.0)
    with pytest.raises(ValueError, match="n_envs"):
        turb.DrydenGenerator(PARAMS_A, 0, np.random.default_rng(0))


# ----------------------------------------------------------------------------- filters
def test_state_space_realises_the_transfer_functions() -> None:
    p = turb.DrydenTurbulence(V=2000.0, h=150.0, b=24.0, severity="severe")
    H, sys = p.filters, p.state_space
    (s_u, s_v, s_w), (L_u, L_v, L_w) = p.intensities, p.scale_lengths
    V, b = p.V, p.b
    # steady-state gains straight from the standard's formulas
    assert H["u"](0).real == pytest.approx(s_u * np.sqrt(2 * L_u / (np.pi * V)), rel=1e-12)
    assert H["v"](0).real == pytest.approx(s_v * np.sqrt(L_v / (np.pi * V)), rel=1e-12)
    k_p = s_w * np.sqrt(0.8 / V) * (np.pi / (4 * b)) ** (1 / 6) / L_w ** (1 / 3)
    assert H["p"](0).real == pytest.approx(k_p, rel=1e-12)
    w = np.logspace(-3, 4, 40)
    G = sys(1j * w)  # (6 outputs, 4 inputs, n_w)
    routes = {"u": 0, "v": 1, "r": 1, "w": 2, "q": 2, "p": 3}
    expected = np.zeros_like(G)
    for c, j in routes.items():
        expected[IDX[c], j] = H[c](1j * w)
    # H_q(jw) = -(jw/V) H_w / (1 + 4b/(pi V) jw), written out independently of the module
    Hq = -(1j * w / V) * H["w"](1j * w) / (1 + 4 * b / (np.pi * V) * 1j * w)
    np.testing.assert_allclose(H["q"](1j * w), Hq, rtol=1e-12)
    np.testing.assert_allclose(G, expected, rtol=1e-9, atol=1e-14 * np.abs(expected).max())


@pytest.mark.parametrize("dt", [1e-4, 0.02, 0.5, 30.0])
def test_van_loan_is_the_exact_discretisation(dt: float) -> None:
    p = turb.DrydenTurbulence(V=300.0, h=6000.0, b=24.0)
    sys = p.state_space
    A, B = sys.A, sys.B * np.sqrt(np.pi)
    A_d, Q_d = turb.van_loan(A, B, dt)
    np.testing.assert_allclose(A_d, linalg.expm(A * dt), rtol=1e-10, atol=1e-13)
    # stationarity for any dt: the discrete Lyapunov solution equals the continuous one
    P = linalg.solve_continuous_lyapunov(A, -B @ B.T)
    P_d = linalg.solve_discrete_lyapunov(A_d, Q_d)
    np.testing.assert_allclose(P_d, P, rtol=1e-8, atol=1e-10 * np.abs(P).max())
    if dt <= 0.5:  # direct quadrature of int_0^dt e^{As} B B^T e^{A^T s} ds
        Q_ref = integrate.quad_vec(
            lambda s: linalg.expm(A * s) @ B @ B.T @ linalg.expm(A.T * s), 0.0, dt, epsrel=1e-11
        )[0]
        np.testing.assert_allclose(Q_d, Q_ref, rtol=1e-8, atol=1e-12 * np.abs(Q_ref).max())


# ----------------------------------------------------------------------------- variances
def test_long_run_variance_equals_sigma_squared(run_a: np.ndarray) -> None:
    p, n, E = PARAMS_A, N_STEPS_A, N_ENVS_A
    (s_u, s_v, s_w), (L_u, L_v, L_w) = p.intensities, p.scale_lengths
    tau = np.arange(n) * p.dt
    for c, s, rho in (
        ("u", s_u, rho_u(tau, p.V, L_u)),
        ("v", s_v, rho_vw(tau, p.V, L_v)),
        ("w", s_w, rho_vw(tau, p.V, L_w)),
    ):
        x = run_a[..., IDX[c]]
        ratio = np.mean(x**2) / s**2
        se = se_mean_square(rho, n, E)
        print(f"{c}: var/sigma^2 = {ratio:.4f}, AR standard error {se:.4f}")
        assert abs(ratio - 1.0) < Z * se
        # the scatter between realisations agrees with the AR standard error
        se_batch = batch_se(np.mean(x**2, axis=0) / s**2)
        assert 0.75 < se_batch / se < 1.33
    H = p.filters
    for c in "pqr":
        x = run_a[..., IDX[c]]
        ref = variance(H[c])
        ratio = np.mean(x**2) / ref
        se = batch_se(np.mean(x**2, axis=0) / ref)
        print(f"{c}: var/analytic = {ratio:.4f} (analytic rms {np.sqrt(ref):.5f}), se {se:.4f}")
        assert abs(ratio - 1.0) < Z * se


def test_variance_is_exact_for_a_coarse_step() -> None:
    """dt = 4.9 T_p: the sqrt(pi/dt) zero-order hold would give var_p = 0.40 sigma_p^2."""
    p = turb.DrydenTurbulence(V=300.0, h=6000.0, b=24.0, severity="severe", dt=0.5)
    n, E = 1000, 200
    y = turb.DrydenGenerator(p, E, np.random.default_rng(7)).simulate(n)
    (s_u, _, s_w), (L_u, _, L_w) = p.intensities, p.scale_lengths
    tau = np.arange(n) * p.dt
    T_p = 4 * p.b / (np.pi * p.V)
    var_p = variance(p.filters["p"])
    zoh_p = (2 * T_p / p.dt) * np.tanh(p.dt / (2 * T_p))  # ZOH-convention variance ratio
    for c, ref, rho in (
        ("u", s_u**2, rho_u(tau, p.V, L_u)),
        ("w", s_w**2, rho_vw(tau, p.V, L_w)),
        ("p", var_p, np.exp(-tau / T_p)),
    ):
        ratio = np.mean(y[..., IDX[c]] ** 2) / ref
        se = se_mean_square(rho, n, E)
        print(f"dt=0.5 {c}: var ratio {ratio:.4f}, se {se:.4f}")
        assert abs(ratio - 1.0) < Z * se
    assert zoh_p == pytest.approx(0.40, abs=0.01)
    assert abs(np.mean(y[..., IDX["p"]] ** 2) / var_p - zoh_p) > 10 * Z * se


def test_flight_condition_change_keeps_translational_statistics() -> None:
    E = 4000
    gen = turb.DrydenGenerator(PARAMS_A, E, np.random.default_rng(3))
    for _ in range(5):
        gen.step()
    gen.set_flight_condition(V=900.0, h=120.0)  # low altitude: other L and sigma
    y = gen.step()
    sig = gen.params.intensities
    assert gen.params.V == 900.0 and gen.params.h == 120.0
    for c, s in zip("uvw", sig, strict=True):
        ratio = np.mean(y[:, IDX[c]] ** 2) / s**2
        assert abs(ratio - 1.0) < Z * np.sqrt(2.0 / E)  # E independent Gaussian samples


# ----------------------------------------------------------------------------- spectra
def test_welch_psd_matches_analytic_spectrum() -> None:
    p = turb.DrydenTurbulence(V=1500.0, h=6000.0, b=24.0, severity="severe", dt=0.005)
    E, n, M = 32, 16384, 2048
    y = turb.DrydenGenerator(p, E, np.random.default_rng(11)).simulate(n)
    fs = 1.0 / p.dt
    f, G = signal.welch(y, fs=fs, window="hann", nperseg=M, detrend=False, axis=0)
    G = G.mean(axis=1)  # (n_f, 6): average over realisations too
    df = fs / M
    # statistical spread of a band mean: K segments (50 % overlap) x m correlated Hann bins
    win = signal.get_window("hann", M)
    k_env = (n - M) // (M // 2) + 1
    rho_seg = np.sum(win[: M // 2] * win[M // 2 :]) / np.sum(win**2)
    c_seg = 1.0 + 2.0 * (1.0 - 1.0 / k_env) * rho_seg**2
    rho_bin = np.abs(np.fft.fft(win**2)) / np.sum(win**2)
    K = E * k_env
    edges = np.geomspace(3 * df, 0.4 * fs, 9)
    H = p.filters
    for c in "uvwpqr":
        g_ref = folded_psd(H[c], f, fs)
        worst, errs = 0.0, []
        for lo, hi in itertools.pairwise(edges):
            band = (f >= lo) & (f < hi)
            m = int(band.sum())
            d = np.arange(m)[:, None] - np.arange(m)[None, :]
            c_bin = np.sum(rho_bin[np.abs(d)] ** 2) / m**2
            rel_sd = np.sqrt(c_seg * c_bin / K)
            # resolution bias of the Hann window: (df^2 / 6) G''/G
            fb = f[band]
            g_mid = folded_psd(H[c], fb, fs)
            g2 = (folded_psd(H[c], fb + df, fs) - 2 * g_mid + folded_psd(H[c], fb - df, fs)) / df**2
            bias = np.max(np.abs(g2 / g_mid)) * df**2 / 6
            err = G[band, IDX[c]].mean() / g_ref[band].mean() - 1.0
            worst = max(worst, abs(err) / (Z * rel_sd + bias))
            assert abs(err) < Z * rel_sd + bias, (c, lo, hi, err, rel_sd, bias)
            errs.append(f"{100 * err:+.1f}/{100 * (Z * rel_sd + bias):.1f}")
        print(f"PSD {c}: band error/tolerance (%) {' '.join(errs)}")
        print(f"PSD {c}: worst |band error| / tolerance = {worst:.2f}")


# ----------------------------------------------------------------------------- correlation
def test_cross_correlations(run_a: np.ndarray) -> None:
    p, n, E = PARAMS_A, N_STEPS_A, N_ENVS_A
    _, (L_u, _, L_w) = p.intensities, p.scale_lengths
    tau = np.arange(n) * p.dt
    T_p = 4 * p.b / (np.pi * p.V)

    def corr(a: str, b: str) -> tuple[float, np.ndarray]:
        x, y = run_a[..., IDX[a]], run_a[..., IDX[b]]
        pooled = np.sum(x * y) / np.sqrt(np.sum(x**2) * np.sum(y**2))
        per_env = np.sum(x * y, 0) / np.sqrt(np.sum(x**2, 0) * np.sum(y**2, 0))
        return float(pooled), per_env

    # independent channels, Bartlett standard errors from the analytic correlation functions
    for a, b, rho_a, rho_b in (
        ("u", "w", rho_u(tau, p.V, L_u), rho_vw(tau, p.V, L_w)),
        ("p", "w", np.exp(-tau / T_p), rho_vw(tau, p.V, L_w)),
    ):
        r, _ = corr(a, b)
        se = se_cross(rho_a, rho_b, n, E)
        print(f"corr({a},{b}) = {r:+.4f}, se {se:.4f}")
        assert abs(r) < Z * se
    for a, b in (("p", "q"), ("p", "r"), ("q", "r"), ("u", "q")):
        r, per_env = corr(a, b)
        print(f"corr({a},{b}) = {r:+.4f}, se {batch_se(per_env):.4f}")
        assert abs(r) < Z * batch_se(per_env)
    # q from w and r from v: correlated as the transfer functions say
    H = p.filters
    for a, b in (("q", "w"), ("r", "v")):
        pred = covariance(H[a], H[b]) / np.sqrt(variance(H[a]) * variance(H[b]))
        r, per_env = corr(a, b)
        print(f"corr({a},{b}) = {r:+.4f}, predicted {pred:+.4f}, se {batch_se(per_env):.4f}")
        assert abs(pred) > 0.3
        assert abs(r - pred) < Z * batch_se(per_env)


# ----------------------------------------------------------------------------- determinism
def test_same_seed_gives_identical_output() -> None:
    def run(seed: int) -> np.ndarray:
        gen = turb.DrydenGenerator(PARAMS_A, 8, np.random.default_rng(seed))
        a = gen.simulate(200)
        gen.set_flight_condition(V=350.0, h=5000.0)
        b = gen.simulate(100)
        c = gen.reset(np.random.default_rng(seed + 1))
        mask = np.arange(8) % 2 == 0
        before = gen.value
        d = gen.reset(mask=mask)
        assert np.array_equal(d[~mask], before[~mask])
        assert not np.array_equal(d[mask], before[mask])
        return np.concatenate([a.reshape(-1), b.reshape(-1), c.ravel(), d.ravel()])

    first, second = run(123), run(123)
    assert np.array_equal(first, second)
    assert not np.array_equal(first, run(124))
