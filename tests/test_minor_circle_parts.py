"""Parts of the minor-circle LTV model against independently computed Jacobians and rates.

Tolerances. The split is exact in exact arithmetic (the truncation errors of the central
differences are affine in the scales and cancel), so what differs is round-off: a central
difference of ``F_i`` over a step ``h_j`` carries about ``eps |terms of F_i| / h_j``, where the
terms are the accelerations summed inside ``F_i`` before they cancel (thrust, gravity,
aerodynamic and Coriolis accelerations in the ``V, alpha, beta`` rows, the aerodynamic and
gyroscopic angular accelerations in the rate rows; see the round-off note of
:mod:`hypergym.models.minor_circle`). :func:`_roundoff` is that bound; the tests allow 100
times it. Numbers measured here are printed (run with ``-s``).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hypergym.flight import RigidBodyParams, from_local, to_local
from hypergym.flight.rigid_body import flight_condition, local_rates, rigid_body_rates
from hypergym.models import local_jacobian, minor_circle_ltv
from hypergym.models.minor_circle import STEP_SCALE
from hypergym.models.minor_circle_parts import (
    GUST_STATES,
    check_scales,
    minor_circle_parts,
)
from hypergym.trajectories import minor_circle_profile

EPS = float(np.finfo(float).eps)


@pytest.fixture(scope="module")
def profile():
    return minor_circle_profile(0.5, 1e-3, n_points=13)


@pytest.fixture(scope="module")
def parts(profile):
    return minor_circle_parts(profile)


@pytest.fixture(scope="module")
def nominal(profile):
    params = RigidBodyParams(profile.vehicle, profile.planet, profile.atmosphere)
    return params, to_local(profile.states, profile.planet), np.asarray(profile.control)


def _aero_loads(x, u, params):
    """Body-axis aerodynamic force (N) and moment (N m), written out from the coefficients."""
    veh = params.vehicle
    fc = flight_condition(x, params)
    b, L, S = veh.reference_span, veh.reference_length, veh.reference_area
    V = fc["V"]
    rates = x[..., 6:9] * np.stack([b / (2 * V), L / (2 * V), b / (2 * V)], axis=-1)
    C = veh.aero.coefficients(fc["alpha"], fc["beta"], fc["mach"], rates, u[..., 1:4])
    qS = (fc["qbar"] * S)[..., None]
    return qS * C[..., 0:3], qS * C[..., 3:6] * np.array([b, L, b])


def _steps(y, params):
    V = y[:, 0]
    k = STEP_SCALE
    rate = k["rate_hat"] * 2 * V / params.vehicle.reference_length
    a = np.full_like(V, k["angle"])
    hy = np.stack([k["speed"] * V, a, rate, a, a, rate, rate, a, a,
                   np.full_like(V, k["altitude"]), np.full_like(V, k["position"]),
                   np.full_like(V, k["position"])], axis=-1)
    d = np.full_like(V, k["deflection"])
    hu = np.stack([np.full_like(V, k["thrust_weights"] * params.vehicle.weight), d, d, d], -1)
    return hy, hu


def _roundoff(params, y, u, scale=1.0):
    """Round-off bounds (n, 12, 12) and (n, 12, 4) of the central differences (module notes)."""
    veh, pl = params.vehicle, params.planet
    x = from_local(y, pl)
    F, M = _aero_loads(x, u, params)
    om = x[:, 6:9]
    V, r = y[:, 0], pl.radius + y[:, 9]
    acc = (scale * np.linalg.norm(F, axis=1) + np.abs(u[:, 0])) / veh.mass + pl.mu / r**2 + \
        np.linalg.norm(om, axis=1) * V
    Iinv = np.linalg.inv(veh.inertia)
    gyro = np.cross(om, om @ veh.inertia.T)
    ang = scale * np.linalg.norm(M @ Iinv.T, axis=1) + np.linalg.norm(gyro @ Iinv.T, axis=1)
    w = np.linalg.norm(om, axis=1) + V / r
    tilt = 1 / np.cos(y[:, 3])
    S = np.stack([acc, acc / V, ang, w * tilt, acc / V, ang, ang, w * tilt**2, w * tilt**2, V,
                  V / r, V / r], axis=-1)
    hy, hu = _steps(y, params)
    return EPS * S[:, :, None] / hy[:, None, :], EPS * S[:, :, None] / hu[:, None, :]


def _assert_within(got, ref, bound, what):
    ratio = np.abs(got - ref) / bound
    print(f"{what}: max |diff| / round-off bound = {ratio.max():.3g}")
    assert ratio.max() <= 100.0


def test_parts_sum_to_the_ltv_model(profile, parts, nominal):
    ltv = minor_circle_ltv(profile)
    A, B, E = parts.system()
    assert A.shape == (13, 12, 12) and B.shape == (13, 12, 4) and E.shape == (13, 12, 6)
    bA, bB = _roundoff(*nominal)
    _assert_within(A, ltv.A, bA, "A_kin + A_force + A_moment vs minor_circle_ltv")
    _assert_within(B, ltv.B, bB, "B parts vs minor_circle_ltv")
    # structure: the force reaches only the V, alpha, beta rows, the moment only the rates
    assert np.all(parts.A_force[:, [2, 3, 5, 6, 7, 8, 9, 10, 11]] == 0)
    assert np.all(parts.A_moment[:, [0, 1, 3, 4, 7, 8, 9, 10, 11]] == 0)
    assert np.all(parts.B_kin[:, :, 1:] == 0) and np.all(parts.B_force[:, :, 0] == 0)


def test_the_model_is_affine_in_the_two_scales(parts, nominal):
    params, y, u = nominal
    A_ref, B_ref = local_jacobian(y, u, dataclasses.replace(params, force_scale=1.7,
                                                            moment_scale=0.6))
    A, B, _ = parts.system(force=1.7, moment=0.6)
    bA, bB = _roundoff(params, y, u, scale=1.7)
    _assert_within(A, A_ref, bA, "affinity (1.7, 0.6), A")
    _assert_within(B, B_ref, bB, "affinity (1.7, 0.6), B")


@pytest.mark.parametrize("k", [0.55, 1.8])
def test_inertia_scale_equals_the_scaled_vehicle(profile, parts, nominal, k):
    """``I -> k I`` divides the aerodynamic moment part by k; the gyroscopic term is kept."""
    params, y, u = nominal
    veh = profile.vehicle
    veh_k = dataclasses.replace(veh, Ixx=k * veh.Ixx, Iyy=k * veh.Iyy, Izz=k * veh.Izz,
                                Ixz=k * veh.Ixz)
    A_ref, B_ref = local_jacobian(y, u, dataclasses.replace(params, vehicle=veh_k))
    A, B, _ = parts.system(inertia=k)
    bA, bB = _roundoff(params, y, u)
    _assert_within(A, A_ref, bA, f"inertia x {k}, A")
    _assert_within(B, B_ref, bB, f"inertia x {k}, B")


@dataclasses.dataclass(frozen=True)
class _ScaledDensity:
    base: object
    k: float

    def __getattr__(self, name):
        return getattr(self.base, name)

    def density(self, h):
        return self.k * self.base.density(h)

    def density_gradient(self, h):
        return self.k * self.base.density_gradient(h)


def test_density_scale_equals_a_denser_atmosphere(parts, nominal):
    params, y, u = nominal
    atm = _ScaledDensity(params.atmosphere, 0.8)
    A_ref, B_ref = local_jacobian(y, u, dataclasses.replace(params, atmosphere=atm))
    A, B, _ = parts.system(density=0.8)
    bA, bB = _roundoff(params, y, u)
    _assert_within(A, A_ref, bA, "density x 0.8, A")
    _assert_within(B, B_ref, bB, "density x 0.8, B")


def test_force_moment_and_control_scales_combine(parts):
    A, B, E = parts.system(density=1.1, force=0.9, moment=1.3, inertia=1.2, control=0.7)
    f, m = 1.1 * 0.9, 1.1 * 1.3 / 1.2
    np.testing.assert_array_equal(A, parts.A_kin + f * parts.A_force + m * parts.A_moment)
    aero = f * parts.B_force + m * parts.B_moment
    np.testing.assert_allclose(B[..., 0], parts.B_kin[..., 0], rtol=0, atol=0)
    np.testing.assert_allclose(B[..., 1:], parts.B_kin[..., 1:] + 0.7 * aero[..., 1:],
                               rtol=1e-15, atol=0)
    np.testing.assert_allclose(E, f * parts.E_force + m * parts.E_moment, rtol=1e-15, atol=0)


def _gusty_rates(y, u, params, w):
    """Local rates with the aerodynamics at the air-relative motion and the body's kinematics."""
    x = from_local(y, params.planet)
    ya = y.copy()
    V = y[0]
    ya[list(GUST_STATES)] += np.array([w[0], w[1] / V, w[2] / V, w[3], w[4], w[5]])
    F0, M0 = _aero_loads(x, u, params)
    Fa, Ma = _aero_loads(from_local(ya, params.planet), u, params)
    xd = rigid_body_rates(0.0, x, u, params)
    xd[3:6] += (Fa - F0) / params.vehicle.mass
    xd[6:9] += np.linalg.solve(params.vehicle.inertia, Ma - M0)
    return local_rates(x, xd, params.planet)


@pytest.mark.parametrize("channel", range(6))
def test_constant_gust_equals_an_aerodynamic_offset(parts, nominal, channel):
    """``E w`` is the change of the rates when only the aerodynamics see the gust."""
    params, y, u = nominal
    E = parts.E_force + parts.E_moment
    worst = 0.0
    for i in (0, 6, 12):
        V = y[i, 0]
        step = [4e-5 * V, 4e-6 * V, 4e-6 * V, *(3 * [4e-6 * 2 * V
                                                     / params.vehicle.reference_length])]
        w = np.zeros(6)
        w[channel] = step[channel]
        ref = (_gusty_rates(y[i], u[i], params, w) - _gusty_rates(y[i], u[i], params, -w)) / (
            2 * step[channel])
        err = np.abs(E[i, :, channel] - ref).max() / np.abs(ref).max()
        worst = max(worst, err)
    print(f"gust channel {'uvwpqr'[channel]}: max |E - offset rates| / max = {worst:.2e}")
    assert worst < 1e-6


def test_gust_moment_rows_are_the_aerodynamic_columns_of_a(parts, nominal):
    """Where the kinematic map is the identity (rate rows) E is A_aero's columns / V."""
    _, y, _ = nominal
    Aa = parts.A_force + parts.A_moment
    V = y[:, 0, None, None]
    cols = Aa[:, :, list(GUST_STATES)] * np.array([1, 0, 0, 1, 1, 1]) + \
        Aa[:, :, list(GUST_STATES)] * np.array([0, 1, 1, 0, 0, 0]) / V
    E = parts.E_force + parts.E_moment
    rows = [2, 5, 6]
    np.testing.assert_allclose(E[:, rows], cols[:, rows], rtol=1e-7,
                               atol=1e-7 * np.abs(cols[:, rows]).max())
    # in the V row the up-gust also tilts the lift forward: E[V, w_g] - A_aero[V, alpha] / V
    # = lift / (m V)
    params, _, u = nominal
    x = from_local(y, params.planet)
    F, _ = _aero_loads(x, u, params)
    al = y[:, 1]
    lift = F[:, 0] * np.sin(al) - F[:, 2] * np.cos(al)
    tilt = E[:, 0, 2] - cols[:, 0, 2]
    np.testing.assert_allclose(tilt, lift / (params.vehicle.mass * y[:, 0]), rtol=1e-3)


def test_splines_and_blocks(profile, parts):
    ltv = minor_circle_ltv(profile)
    t = 0.5 * (profile.t[1:] + profile.t[:-1])
    for block, (n, m, g) in {"long": (4, 2, 3), "lat": (4, 2, 3), "coupled": (8, 4, 6),
                             "full": (12, 4, 6)}.items():
        A, B = parts.matrices(t, block)
        A_ref, B_ref = ltv.matrices(t, block)
        assert A.shape == (12, n, n) and B.shape == (12, n, m)
        assert parts.gust_matrix(t, block).shape == (12, n, g)
        np.testing.assert_allclose(A, A_ref, rtol=1e-9, atol=1e-12 * np.abs(A_ref).max())
        np.testing.assert_allclose(B, B_ref, rtol=1e-9, atol=1e-12 * np.abs(B_ref).max())
    on_grid = parts.system(profile.t)
    for a, b in zip(on_grid, parts.system(), strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-13 * np.abs(b).max())
    # one scale per environment at one time
    A, B, E = parts.system(10.0, "long", density=np.array([0.8, 1.0, 1.2]))
    assert A.shape == (3, 4, 4) and B.shape == (3, 4, 2) and E.shape == (3, 4, 3)
    np.testing.assert_allclose(A[1], parts.matrices(10.0, "long")[0], rtol=1e-15)
    with pytest.raises(ValueError, match="within the profile"):
        parts.system(profile.t[-1] + 1.0)
    with pytest.raises(ValueError, match="unknown block"):
        parts.system(block="pitch")


@pytest.mark.parametrize(("name", "value", "text"), [
    ("density", -0.5, "-0.5"), ("force", float("nan"), "nan"), ("moment", float("inf"), "inf"),
    ("inertia", 0.0, "0.0"), ("control", [1.0, -2.0], "-2.0")])
def test_bad_scales_raise(parts, name, value, text):
    with pytest.raises(ValueError, match=rf"{name} scale .*{text}"):
        parts.system(**{name: value})
    with pytest.raises(ValueError, match="unknown scale"):
        check_scales(Iyy=1.0)
