"""The re-entry pitch plant against independent answers: expm, solve_ivp, rebuilt models.

Numbers measured here are printed (run with ``-s``) and quoted in the closing report.
"""

from __future__ import annotations

import dataclasses
import itertools
from typing import Any

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from hypergym.envs.core import transitions
from hypergym.envs.kernels import pair_advance
from hypergym.envs.reentry_pitch import default_profile
from hypergym.models import PlanarTrim, reentry_pitch
from hypergym.models.discretize import EpisodeGrid, zoh, zoh_entries
from hypergym.models.pitch_plant import PitchPlant, continuous_coefficients, pitch_plant
from hypergym.vehicles import PolynomialInAlphaDeg, replace_fields

NOMINAL = (1.0,) * 6
T0 = 1000.0  # start of the accuracy windows (s): short period 6-10 s, coefficients still varying


@pytest.fixture(scope="module")
def profile():
    return default_profile()


@pytest.fixture(scope="module")
def model(profile):
    return reentry_pitch(profile)


def plant_of(profile, dt: float, t0: float) -> PitchPlant:
    """The pitch plant on the grid of whole steps of ``dt`` from ``t0`` to the end."""
    return pitch_plant(profile, EpisodeGrid.span(t0, float(profile.t[-1]), dt))


def rows_of(plant: PitchPlant, scales=NOMINAL, with_gusts: bool = True) -> list[Any]:
    """``[Phi_k, Gamma_k]`` of every step as nested lists (rows ``r0, r1`` per step)."""
    Phi, Gamma = transitions(plant, scales, with_gusts).table()
    return np.concatenate([Phi, Gamma], axis=-1).tolist()


# ----------------------------------------------------------------------------- discretisation
def test_core_table_matches_expm_along_profile(profile):
    plant = plant_of(profile, 0.1, T0)
    k = np.arange(0, plant.grid.n_steps, 97)
    Z, Ma, Mq, Md, Maero, Mqg, lt = continuous_coefficients(plant.parts[:, k], NOMINAL)
    M = np.zeros((k.size, 6, 6))
    M[:, 0, 0], M[:, 0, 1], M[:, 1, 0], M[:, 1, 1] = -Z, 1.0, Ma, Mq
    M[:, 1, 2], M[:, 0, 3], M[:, 0, 4], M[:, 1, 4], M[:, 1, 5] = Md, lt, -Z, Maero, Mqg
    E = expm(0.1 * M)[:, :2]
    Phi, Gamma = transitions(plant, NOMINAL, True).table()
    assert np.max(np.abs(Phi[k] - E[:, :, :2])) < 1e-15
    assert np.max(np.abs(Gamma[k] - E[:, :, 2:])) < 1e-15


def test_zoh_of_the_plant_is_elementwise(profile):
    plant = plant_of(profile, 0.1, 220.8)
    A, B, E = plant.system(np.arange(plant.grid.n_steps), NOMINAL, True)
    full = zoh(A, np.concatenate([B, E], axis=-1), 0.1)
    A, B, E = plant.system(np.arange(1000, 1010), NOMINAL, True)
    part = zoh(A, np.concatenate([B, E], axis=-1), 0.1)
    for a, b in zip(full, part, strict=True):
        np.testing.assert_array_equal(a[1000:1010], b)


# ------------------------------------------------------------------- coefficients and scaling
def test_parts_reassemble_the_model(profile, model):
    plant = plant_of(profile, 0.1, T0)
    tm = plant.grid.boundaries[:-1] + 0.05
    A, B = model.A(tm), model.B(tm)
    Z, Ma, Mq, Md, *_ = continuous_coefficients(plant.parts, NOMINAL)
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
    plant = plant_of(profile, 0.1, T0)
    tm = plant.grid.boundaries[:-1] + 0.05
    scales = list(NOMINAL)
    scales[index] = k
    Z, Ma, Mq, Md, Maero, Mqg, _ = continuous_coefficients(plant.parts, scales)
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
    plant = plant_of(profile, 0.1, T0)
    Z, Ma, Mq, _, Maero, _, _ = continuous_coefficients(plant.parts, NOMINAL)
    gg = plant.parts[3]
    np.testing.assert_allclose(Maero, Ma - gg, rtol=1e-12)
    # discretely: Gamma[:, alpha_g] = Psi (A e0 - [0, gg]) = (Phi - I) e0 - Psi [0, gg]
    p00, _, p10, _, _, s01, _, s11 = zoh_entries(-Z, 1.0, Ma, Mq, 0.1)
    _, Gamma = transitions(plant, NOMINAL, True).table()
    np.testing.assert_allclose(Gamma[:, 0, 2], p00 - 1.0 - s01 * gg, rtol=0,
                               atol=5e-16)  # ulp(1)
    np.testing.assert_allclose(Gamma[:, 1, 2], p10 - s11 * gg, rtol=0, atol=1e-15)
    # gravity-gradient-free vehicle (I_x = I_z): a constant alpha gust from x0 is the gust-free
    # motion from x0 + [alpha_g, 0], shifted back by alpha_g, exactly
    veh = profile.vehicle
    p0 = dataclasses.replace(profile, vehicle=replace_fields(veh, Ixx=veh.Izz))
    plant0 = plant_of(p0, 0.1, T0)
    assert np.all(plant0.parts[3] == 0.0)
    tab = rows_of(plant0)
    ag = np.deg2rad(0.3)
    x_g = x_f = (np.deg2rad(0.5), np.deg2rad(-0.2))
    x_f = (x_f[0] + ag, x_f[1])
    worst = 0.0
    for k in range(2000):
        r0, r1 = tab[k]
        x_g = pair_advance(r0, r1, *x_g, (0.0, 0.0, ag, 0.0))
        x_f = pair_advance(r0[:3], r1[:3], *x_f, (0.0,))
        worst = max(worst, abs(x_g[0] + ag - x_f[0]), abs(x_g[1] - x_f[1]))
    print(f"constant alpha gust vs shifted gust-free motion over 200 s: {worst:.2e} rad")
    assert worst < 1e-14


def test_dropped_airspeed_gust_moment_is_negligible(profile):
    """The u-gust's moment term 2 K C_m0 - K (L/V)(C_madot alpha0' + C_mq q0) is ~1e-3."""
    plant = plant_of(profile, 0.1, 220.8)
    tm = plant.grid.boundaries[:-1] + 0.05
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
    _, _, _, _, Maero, _, lt = continuous_coefficients(plant.parts, NOMINAL)
    ratio = np.max(np.abs(dropped) / np.abs(Maero))
    print(f"dropped u-gust moment / alpha-gust moment: max {ratio:.2e}")
    assert ratio < 2e-3
    # the kept lift term -2 a_L / V is -Z times 2 C_L / C_L_alpha (about 1.15 for the Shuttle)
    Z = continuous_coefficients(plant.parts, NOMINAL)[0]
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
    rows = rows_of(plant_of(profile, dt, T0), with_gusts=False)
    n = round((t_end - T0) / dt)
    x = [tuple(x0)]
    for k in range(n):
        x.append(pair_advance(*rows[k], *x[-1], (_u_of_t(T0 + k * dt),)))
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
        tab = rows_of(plant_of(profile, dt, T0), with_gusts=False)
        x = tuple(x0)
        for k in range(round(120.0 / dt)):
            x = pair_advance(*tab[k], x[0], x[1], (0.0,))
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
