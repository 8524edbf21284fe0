"""The batched LTV core against independent answers: expm, solve_ivp, rebuilt models, Dryden.

Numbers measured here are printed (run with ``-s``) and quoted in the closing report.
"""

from __future__ import annotations

import dataclasses
import itertools
from typing import Any

import mpmath as mp
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from hypergym import turbulence as turb
from hypergym.envs.config import default_profile
from hypergym.envs.core import (
    BatchedLTV,
    advance,
    coefficient_parts,
    continuous_matrices,
    transition_coefficients,
    transition_rows,
    transition_table,
)
from hypergym.envs.discretize import expm_zoh, zoh_entries
from hypergym.envs.gusts import BatchedGusts, gust_tables
from hypergym.models import PlanarTrim, reentry_pitch
from hypergym.vehicles import PolynomialInAlphaDeg, replace_fields

NOMINAL = (1.0,) * 6
T0 = 1000.0  # start of the accuracy windows (s): short period 6-10 s, coefficients still varying


@pytest.fixture(scope="module")
def profile():
    return default_profile()


@pytest.fixture(scope="module")
def model(profile):
    return reentry_pitch(profile)


# ----------------------------------------------------------------------------- discretisation
@pytest.mark.parametrize("h", [1e-3, 0.1, 1.0, 5.0])
def test_zoh_equals_matrix_exponential_of_augmented_system(h):
    """Against scipy's expm of the 6x6 augmented matrix, and 40-digit mpmath for a few."""
    rng = np.random.default_rng(1)
    A = rng.normal(size=(300, 2, 2))
    G = rng.normal(size=(300, 2, 4))
    Phi, Gamma = expm_zoh(A, G, h)
    M = np.zeros((300, 6, 6))
    M[:, :2, :2], M[:, :2, 2:] = A, G
    ref = expm(M * h)[:, :2]
    got = np.concatenate([Phi, Gamma], axis=-1)
    rel = np.max(np.abs(got - ref) / np.max(np.abs(ref), axis=(1, 2), keepdims=True), axis=(1, 2))
    mp.mp.dps = 40
    worst = 0.0
    for i in np.argsort(rel)[-3:]:
        E = mp.expm(mp.matrix(M[i] * h))
        exact = np.array([[float(E[r, c]) for c in range(6)] for r in range(2)])
        worst = max(worst, float(np.max(np.abs(got[i] - exact)) / np.max(np.abs(exact))))
    print(f"h={h}: max relative difference to scipy expm {rel.max():.2e}, "
          f"to mpmath {worst:.2e}")
    assert worst < 1e-14
    assert rel.max() < 1e-11  # scipy's own error at h = 5 is about 1e-12


def test_zoh_is_bit_identical_alone_or_in_a_batch():
    rng = np.random.default_rng(2)
    a = rng.normal(size=(4, 50)) * np.array([[1.0], [1.0], [10.0], [0.1]])
    batch = zoh_entries(a[0], a[1], a[2], a[3], 0.7)
    for i in (0, 17, 49):
        alone = zoh_entries(a[0, i], a[1, i], a[2, i], a[3, i], 0.7)
        assert [float(b[i]) for b in batch] == [float(x) for x in alone]


def test_core_table_matches_expm_along_profile(profile):
    parts = coefficient_parts(profile, 0.1, T0)
    k = np.arange(0, parts.n_steps, 97)
    Z, Ma, Mq, Md, Maero, Mqg, lt = continuous_matrices(parts.parts[:, k], NOMINAL)
    M = np.zeros((k.size, 6, 6))
    M[:, 0, 0], M[:, 0, 1], M[:, 1, 0], M[:, 1, 1] = -Z, 1.0, Ma, Mq
    M[:, 1, 2], M[:, 0, 3], M[:, 0, 4], M[:, 1, 4], M[:, 1, 5] = Md, lt, -Z, Maero, Mqg
    E = expm(0.1 * M)[:, :2]
    ref = np.concatenate([E[:, :, :2].reshape(-1, 4), E[:, :, 2:].reshape(-1, 8)], axis=1).T
    got = transition_table(parts, NOMINAL)[:, k]
    assert np.max(np.abs(got - ref)) < 1e-15


# ------------------------------------------------------------------- coefficients and scaling
def test_parts_reassemble_the_model(profile, model):
    parts = coefficient_parts(profile, 0.1, T0)
    tm = parts.t[:-1] + 0.05
    A, B = model.A(tm), model.B(tm)
    Z, Ma, Mq, Md, *_ = continuous_matrices(parts.parts, NOMINAL)
    np.testing.assert_allclose(Z, -A[:, 0, 0], rtol=1e-13)
    np.testing.assert_allclose(Ma, A[:, 1, 0], rtol=1e-12)
    np.testing.assert_allclose(Mq, A[:, 1, 1], rtol=1e-12)
    np.testing.assert_allclose(Md, B[:, 1, 0], rtol=1e-13)


class ScaledAtmosphere:
    """An atmosphere whose density is ``k`` times another's (for the density-scale check)."""

    def __init__(self, base: Any, k: float) -> None:
        self.base, self.k = base, k
        self.h_min, self.h_max = base.h_min, base.h_max

    def density(self, h):
        return self.k * np.asarray(self.base.density(h))

    def density_gradient(self, h):
        return self.k * np.asarray(self.base.density_gradient(h))

    def __getattr__(self, name):
        return getattr(self.base, name)


def _rebuilt(profile, key, k):
    veh = profile.vehicle
    if key == "density":
        return reentry_pitch(dataclasses.replace(profile, atmosphere=ScaledAtmosphere(
            profile.atmosphere, k)))
    if key == "C_L_alpha":
        lift = PolynomialInAlphaDeg(tuple(k * c for c in veh.lift.coefficients))
        return reentry_pitch(profile, replace_fields(veh, lift=lift))
    if key == "Iyy":
        return reentry_pitch(profile, replace_fields(veh, Iyy=k * veh.Iyy))
    return reentry_pitch(profile, **{key: k * getattr(veh, key).value})


@pytest.mark.parametrize("index,key,k", [
    (0, "density", 1.17), (1, "C_L_alpha", 0.93), (2, "C_m_alpha", 1.3), (3, "C_m_q", 4.0),
    (4, "C_m_delta_e", 0.8), (5, "Iyy", 0.85),
])
def test_scale_factors_equal_rebuilt_model(profile, index, key, k):
    """Scaling the parts is exact: it equals rebuilding the model with the changed data."""
    parts = coefficient_parts(profile, 0.1, T0)
    tm = parts.t[:-1] + 0.05
    scales = list(NOMINAL)
    scales[index] = k
    Z, Ma, Mq, Md, Maero, Mqg, _ = continuous_matrices(parts.parts, scales)
    m2 = _rebuilt(profile, key, k)
    A, B = m2.A(tm), m2.B(tm)
    for got, ref in ((Z, -A[:, 0, 0]), (Ma, A[:, 1, 0]), (Mq, A[:, 1, 1]), (Md, B[:, 1, 0])):
        np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-15)
    # the gust terms: alpha-gust = aerodynamic part of M_alpha, q-gust = C_m_q part of M_q
    gg = reentry_pitch(m2.profile, m2.vehicle, C_m_alpha=0.0, C_m_alpha_dot=0.0).A(tm)[:, 1, 0]
    np.testing.assert_allclose(Maero, A[:, 1, 0] - gg, rtol=1e-9)
    no_q = reentry_pitch(m2.profile, m2.vehicle, C_m_q=0.0).A(tm)[:, 1, 1]
    np.testing.assert_allclose(Mqg, A[:, 1, 1] - no_q, rtol=1e-9)


# ------------------------------------------------------------------------------ gust input E
def test_constant_alpha_gust_is_an_aerodynamic_alpha_offset(profile):
    """E[:, alpha_g] = A[:, 0] - [0, M_alpha^gg]; discretely Gamma_alpha = (Phi - I) e0 + ..."""
    parts = coefficient_parts(profile, 0.1, T0)
    Z, Ma, Mq, _, Maero, _, _ = continuous_matrices(parts.parts, NOMINAL)
    gg = parts.parts[3]
    np.testing.assert_allclose(Maero, Ma - gg, rtol=1e-12)
    # discretely: Gamma[:, alpha_g] = Psi (A e0 - [0, gg]) = (Phi - I) e0 - Psi [0, gg]
    p00, _, p10, _, _, s01, _, s11 = zoh_entries(-Z, 1.0, Ma, Mq, 0.1)
    tab = transition_table(parts, NOMINAL)
    np.testing.assert_allclose(tab[6], p00 - 1.0 - s01 * gg, rtol=0, atol=5e-16)  # ulp(1)
    np.testing.assert_allclose(tab[10], p10 - s11 * gg, rtol=0, atol=1e-15)
    # gravity-gradient-free vehicle (I_x = I_z): a constant alpha gust from x0 is the gust-free
    # motion from x0 + [alpha_g, 0], shifted back by alpha_g, exactly
    veh = profile.vehicle
    p0 = dataclasses.replace(profile, vehicle=replace_fields(veh, Ixx=veh.Izz))
    parts0 = coefficient_parts(p0, 0.1, T0)
    assert np.all(parts0.parts[3] == 0.0)
    tab = transition_table(parts0, NOMINAL)
    ag = np.deg2rad(0.3)
    x_g = x_f = (np.deg2rad(0.5), np.deg2rad(-0.2))
    x_f = (x_f[0] + ag, x_f[1])
    worst = 0.0
    for k in range(2000):
        x_g = advance(tab[:, k], *x_g, 0.0, (0.0, ag, 0.0))
        x_f = advance(tab[:, k], *x_f, 0.0)
        worst = max(worst, abs(x_g[0] + ag - x_f[0]), abs(x_g[1] - x_f[1]))
    print(f"constant alpha gust vs shifted gust-free motion over 200 s: {worst:.2e} rad")
    assert worst < 1e-14


def test_dropped_airspeed_gust_moment_is_negligible(profile):
    """The u-gust's moment term 2 K C_m0 - K (L/V)(C_madot alpha0' + C_mq q0) is ~1e-3."""
    parts = coefficient_parts(profile, 0.1, 220.8)
    tm = parts.t[:-1] + 0.05
    trim = PlanarTrim(profile)
    veh = profile.vehicle
    L, V = veh.reference_length, profile.interpolate("velocity", t=tm)
    gam = profile.interpolate("flight_path_angle", t=tm)
    r = profile.planet.radius + profile.interpolate("altitude", t=tm)
    g = profile.planet.mu / r**2
    a0, a0d = trim.alpha0(tm), trim.alpha0(tm, 1)
    q0, q0d = trim.q0_spline(tm), trim.q0_spline(tm, 1)
    torque = 1.5 * g / r * veh.nu * np.sin(2 * (gam + a0))
    K = profile.interpolate("dynamic_pressure", t=tm) * veh.reference_area * L / veh.Iyy
    damping = veh.C_m_alpha_dot.value * a0d + veh.C_m_q.value * q0
    dropped = 2 * (q0d + torque) - K * L / V * damping
    _, _, _, _, Maero, _, lt = continuous_matrices(parts.parts, NOMINAL)
    ratio = np.max(np.abs(dropped) / np.abs(Maero))
    print(f"dropped u-gust moment / alpha-gust moment: max {ratio:.2e}")
    assert ratio < 2e-3
    # the kept lift term -2 a_L / V is -Z times 2 C_L / C_L_alpha (about 1.15 for the Shuttle)
    Z = continuous_matrices(parts.parts, NOMINAL)[0]
    cl, cla = veh.C_L(a0), veh.C_L_alpha(a0)
    np.testing.assert_allclose(lt, -Z * 2 * cl / cla, rtol=1e-6)


# ------------------------------------------------------------- accuracy against solve_ivp
def _reference(model, x0, u_of_t, t_eval):
    """solve_ivp (DOP853, rtol 1e-12) of the LTV ODE, one segment per 1 s of held input."""
    def f(t, x, u):
        return model.A(t) @ x + model.B(t)[:, 0] * u

    out = [np.asarray(x0, dtype=float)]
    x = out[0]
    for ta, tb in itertools.pairwise(t_eval):
        u = u_of_t(ta)
        x = solve_ivp(f, (ta, tb), x, method="DOP853", rtol=1e-12, atol=1e-16,
                      args=(u,)).y[:, -1]
        out.append(x)
    return np.array(out).T


def _u_of_t(t):
    """An elevon input held over 1 s intervals (representable at dt = 0.02, 0.2 and 1)."""
    return float(np.deg2rad(0.5) * np.sin(0.37 * np.floor(t - T0 + 1e-9)))


def _zoh_run(profile, dt, x0, t_end):
    parts = coefficient_parts(profile, dt, T0)
    n = round((t_end - T0) / dt)
    rows = transition_rows(parts, NOMINAL, 0, n)
    x = [tuple(x0)]
    for k in range(n):
        x.append(advance(rows[k], *x[-1], _u_of_t(T0 + k * dt)))
    return T0 + dt * np.arange(n + 1), np.array(x).T


def test_zoh_matches_solve_ivp_and_does_not_depend_on_dt(profile, model):
    x0 = np.array([np.deg2rad(1.0), 0.0])
    t_end = T0 + 300.0
    t_common = T0 + np.arange(301.0)
    ref = _reference(model, x0, _u_of_t, t_common)
    scale = np.max(np.abs(ref), axis=1, keepdims=True)
    errs = {}
    for dt in (0.02, 0.1, 0.2, 1.0):
        _t, x = _zoh_run(profile, dt, x0, t_end)
        stride = round(1.0 / dt)
        errs[dt] = float(np.max(np.abs(x[:, ::stride] - ref) / scale))
    print("ZOH max relative error vs solve_ivp over 300 s:",
          ", ".join(f"dt={dt}: {e:.2e}" for dt, e in errs.items()))
    assert errs[0.1] < 2e-6
    assert errs[1.0] < 2e-4
    # the error is that of freezing the coefficients over a step: second order in dt
    assert errs[0.2] / errs[0.1] == pytest.approx(4.0, rel=0.2)
    assert max(errs.values()) < 1e-3


def _envelope(model, t, x):
    """sqrt(d_alpha^2 + (d_q / omega)^2) with the frozen short-period frequency omega(t)."""
    om = np.sqrt(-model.A(t)[:, 1, 0])
    return np.hypot(x[0], x[1] / om)


def _explicit(model, x0, h, t_end, method):
    n = round((t_end - T0) / h)
    x = np.array(x0, dtype=float)

    def f(t, y):
        return model.A(t) @ y

    for k in range(n):
        t = T0 + k * h
        if method == "euler":
            x = x + h * f(t, x)
        elif method == "rk2":
            k1 = f(t, x)
            x = x + 0.5 * h * (k1 + f(t + h, x + h * k1))
        else:
            k1 = f(t, x)
            k2 = f(t + h / 2, x + h / 2 * k1)
            k3 = f(t + h / 2, x + h / 2 * k2)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + f(t + h, x + h * k3))
    return x


def test_coarse_explicit_integrators_change_the_envelope_and_zoh_does_not(profile, model):
    """Fixed-step explicit integration adds spurious damping (RK4) or growth (Euler, RK2)."""
    x0 = np.array([np.deg2rad(1.0), 0.0])
    t_end = T0 + 120.0
    ref = _reference(model, x0, lambda t: 0.0, T0 + np.arange(121.0))[:, -1]
    env_ref = _envelope(model, np.array([t_end]), ref[:, None])[0]
    period = 2 * np.pi / np.sqrt(-model.A(np.array([T0, t_end]))[:, 1, 0])
    ratios = {}
    for name, h in (("euler", 0.1), ("rk2", 0.5), ("rk4", 1.0), ("rk4", 1.5)):
        xe = _explicit(model, x0, h, t_end, name)
        ratios[f"{name} h={h}"] = _envelope(model, np.array([t_end]), xe[:, None])[0] / env_ref
    for dt in (0.2, 1.0):
        parts = coefficient_parts(profile, dt, T0)
        tab = transition_table(parts, NOMINAL)
        x = tuple(x0)
        for k in range(round(120.0 / dt)):
            x = advance(tab[:, k], x[0], x[1], 0.0)
        env_zoh = _envelope(model, np.array([t_end]), np.array(x)[:, None])[0]
        ratios[f"zoh dt={dt}"] = env_zoh / env_ref
    print(f"short period {period.min():.1f}-{period.max():.1f} s; envelope after 120 s relative "
          "to solve_ivp:", ", ".join(f"{k}: {v:.6f}" for k, v in ratios.items()))
    assert ratios["euler h=0.1"] > 1.5  # spurious growth
    assert ratios["rk2 h=0.5"] > 1.05  # spurious growth
    assert ratios["rk4 h=1.0"] < 0.99  # spurious damping
    assert ratios["rk4 h=1.5"] < 0.9
    assert abs(ratios["zoh dt=0.2"] - 1) < 1e-5
    assert abs(ratios["zoh dt=1.0"] - 1) < 1e-4


# --------------------------------------------------------------------- batched core and rows
def test_batched_on_the_fly_equals_tables_bit_for_bit(profile):
    parts = coefficient_parts(profile, 0.1, 220.8)
    rng = np.random.default_rng(3)
    n = 5
    scales = np.exp(rng.uniform(-0.2, 0.2, size=(6, n)))
    core = BatchedLTV(parts, n)
    core.set_scales(np.arange(n), scales)
    assert not core.shared
    k = rng.integers(0, parts.n_steps, size=n)
    c = core.coefficients(k)
    for i in range(n):
        s = tuple(float(v) for v in scales[:, i])
        row = transition_rows(parts, s, int(k[i]), int(k[i]) + 1, cached=False)[0]
        assert [float(ci[i]) for ci in c] == row
        assert row == transition_table(parts, s)[:, k[i]].tolist()
    core.set_scales(np.arange(n), np.ones((6, n)))
    assert core.shared


def test_transition_coefficients_are_elementwise(profile):
    parts = coefficient_parts(profile, 0.1, 220.8)
    full = transition_coefficients(parts.parts, NOMINAL, 0.1)
    part = transition_coefficients(parts.parts[:, 1000:1010], NOMINAL, 0.1)
    for a, b in zip(full, part, strict=True):
        np.testing.assert_array_equal(np.broadcast_to(a, (parts.n_steps,))[1000:1010], b)


# ------------------------------------------------------------------------------------- gusts
def test_batched_gusts_equal_dryden_generator_at_one_condition(profile):
    """Within one update interval, fed the generator's noise, the gusts are the generator's."""
    dt, n_env = 0.1, 4
    tables = gust_tables(profile, (220.8, dt, 50), "severe", profile.vehicle.span)
    assert tables.Ad_T.shape[0] == 1 and tables.n_states == 4
    kept = np.concatenate(tables.groups)
    t_mid = 220.8 + 0.5 * tables.steps_per_interval * dt  # the interval midpoint
    V = float(profile.interpolate("velocity", t=t_mid))
    h = float(profile.interpolate("altitude", t=t_mid))
    gen = turb.DrydenGenerator(turb.DrydenTurbulence(V, h, profile.vehicle.span, "severe", dt),
                               n_env, np.random.default_rng(7))
    replay = np.random.default_rng(7)  # the generator's own draws, replayed
    gusts = BatchedGusts(tables, n_env)
    gusts.reset(slice(None), replay, noise=replay.standard_normal((n_env, 8))[:, kept])
    k = np.zeros(n_env, dtype=np.intp)
    ref, got = [gen.value[:, [0, 2, 4]]], [gusts.value(k)]
    for _ in range(49):
        ref.append(gen.step()[:, [0, 2, 4]])
        gusts.step(k, replay, noise=replay.standard_normal((n_env, 8))[:, kept])
        got.append(gusts.value(k))
    ref_a, got_a = np.array(ref), np.array(got)
    assert np.std(ref_a[..., 1]) > 0.5  # severe: about 1.6 m/s rms at 76 km
    np.testing.assert_allclose(got_a, ref_a, rtol=1e-12, atol=1e-14 * np.abs(ref_a).max())


def test_gusts_per_env_intervals(profile):
    tables = gust_tables(profile, (220.8, 0.1, 1000), "severe", profile.vehicle.span)
    assert tables.steps_per_interval == 100 and tables.Ad_T.shape[0] == 10
    gusts = BatchedGusts(tables, 3)
    rng = np.random.default_rng(0)
    gusts.reset(slice(None), rng)
    k = np.array([0, 150, 999])
    z = rng.standard_normal((3, 4))
    x_before = gusts._x.copy()
    v_mixed = gusts.value(k)
    gusts.step(k, rng, noise=z)
    for i in range(3):
        j = min(k[i] // 100, 9)
        np.testing.assert_allclose(v_mixed[i], x_before[i] @ tables.C_T[j], rtol=1e-14)
        x_new = x_before[i] @ tables.Ad_T[j] + z[i] @ tables.F_T[j]
        np.testing.assert_allclose(gusts._x[i], x_new, rtol=1e-14)
