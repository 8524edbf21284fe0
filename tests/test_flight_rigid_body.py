"""6-DoF rigid body: quaternion conventions, normalisation, invariants, local coordinates."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hypergym.atmosphere import ussa1976
from hypergym.flight import betts_earth
from hypergym.flight.rigid_body import (
    RigidBodyParams,
    dcm_from_quaternion,
    euler_from_quaternion,
    flight_condition,
    from_local,
    local_rates,
    quaternion_from_euler,
    quaternion_multiply,
    rigid_body_rates,
    to_local,
)
from hypergym.flight.trim import circle_state
from hypergym.vehicles import generic_hypersonic_vehicle


class ZeroAero:
    """No aerodynamic loads (free flight)."""

    def coefficients(self, alpha, beta=0.0, mach=10.0, rates=(0, 0, 0), controls=(0, 0, 0)):
        shape = np.broadcast_shapes(np.shape(alpha), np.shape(beta), np.shape(mach),
                                    np.shape(rates)[:-1], np.shape(controls)[:-1])
        return np.zeros((*shape, 6))


def rot(axis, a):
    c, s = np.cos(a), np.sin(a)
    return {0: np.array([[1, 0, 0], [0, c, s], [0, -s, c]]),
            1: np.array([[c, 0, -s], [0, 1, 0], [s, 0, c]]),
            2: np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]])}[axis]


@pytest.fixture(scope="module")
def params():
    return RigidBodyParams(generic_hypersonic_vehicle(), betts_earth(), ussa1976())


@pytest.fixture(scope="module")
def free_params():
    veh = generic_hypersonic_vehicle().with_aero(ZeroAero())
    return RigidBodyParams(veh, betts_earth(), ussa1976())


def test_quaternion_conventions():
    """Thesis eq. 9 (Euler -> quaternion), eq. 13 (direction cosines), eqs. 14-16 (back)."""
    ph, th, ps = 0.3, -0.2, 1.1
    q = quaternion_from_euler(ph, th, ps)
    c, s = np.cos, np.sin
    eq9 = [c(ph / 2) * c(th / 2) * c(ps / 2) + s(ph / 2) * s(th / 2) * s(ps / 2),
           s(ph / 2) * c(th / 2) * c(ps / 2) - c(ph / 2) * s(th / 2) * s(ps / 2),
           c(ph / 2) * s(th / 2) * c(ps / 2) + s(ph / 2) * c(th / 2) * s(ps / 2),
           c(ph / 2) * c(th / 2) * s(ps / 2) - s(ph / 2) * s(th / 2) * c(ps / 2)]
    np.testing.assert_allclose(q, eq9, atol=1e-15)
    np.testing.assert_allclose(dcm_from_quaternion(q), rot(0, ph) @ rot(1, th) @ rot(2, ps),
                               atol=1e-15)
    np.testing.assert_allclose(euler_from_quaternion(q), [ph, th, ps], atol=1e-15)
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=(2, 4))
    np.testing.assert_allclose(dcm_from_quaternion(quaternion_multiply(a, b)),
                               dcm_from_quaternion(b) @ dcm_from_quaternion(a), atol=1e-15)


def test_local_coordinates_round_trip_and_rates(params):
    pl = params.planet
    y = np.array([2000.0, 0.1, 0.01, 0.05, 0.02, -0.01, 0.03, 1.2, -1.5, 33e3, 0.3, 0.2])
    x = from_local(y, pl)
    np.testing.assert_allclose(to_local(x, pl), y, rtol=1e-12, atol=1e-12)
    xd = rigid_body_rates(0.0, x, [1e6, -0.05, 0.01, 0.02], params)
    h = 1e-4
    fd = (to_local(x + h * xd, pl) - to_local(x - h * xd, pl)) / (2 * h)
    yd = local_rates(x, xd, pl)
    np.testing.assert_allclose(yd[:9], fd[:9], rtol=1e-6, atol=1e-10)
    np.testing.assert_allclose(yd[9:], fd[9:], rtol=1e-6, atol=1e-6)  # positions: round-off


def test_quaternion_normalisation_term(free_params):
    """With the eq. 12 term, n = |q|^2 obeys dn/dt = 2 k (1 - n) n (a logistic law)."""
    x0 = circle_state(1.0, 1.0, 33e3, 0.0, 0.0, free_params.planet)
    x0[6:9] = 0.0
    x0[9:13] *= np.sqrt(1.05)
    k = free_params.quaternion_gain
    sol = solve_ivp(lambda t, x: rigid_body_rates(t, x, np.zeros(4), free_params), (0, 3.0),
                    x0, rtol=1e-10, atol=1e-12, t_eval=[1.0, 3.0])
    n = np.sum(sol.y[9:13] ** 2, axis=0)
    n_exact = 1 / (1 + (1 / 1.05 - 1) * np.exp(-2 * k * sol.t))
    np.testing.assert_allclose(n, n_exact, rtol=1e-8)


def test_circular_orbit_and_torque_free_rotation(free_params):
    """No aerodynamics: s = 1 on a great circle is a circular orbit; the body pitching at
    the orbital rate keeps its attitude in the local frame."""
    pl = free_params.planet
    x0 = circle_state(1.0, 1.0, 33e3, np.deg2rad(5.0), 0.0, pl)
    sol = solve_ivp(lambda t, x: rigid_body_rates(t, x, np.zeros(4), free_params),
                    (0, 300.0), x0, method="DOP853", rtol=1e-11, atol=1e-9)
    y0, y1 = to_local(x0, pl), to_local(sol.y[:, -1], pl)
    assert abs(y1[9] - y0[9]) < 1e-3  # altitude (m)
    np.testing.assert_allclose(y1[[0, 1, 3, 4, 7]], y0[[0, 1, 3, 4, 7]], atol=1e-9)
    # an asymmetric tumble conserves angular momentum (inertial) and rotational energy
    x1 = x0.copy()
    x1[6:9] = [0.3, -0.2, 0.5]
    sol = solve_ivp(lambda t, x: rigid_body_rates(t, x, np.zeros(4), free_params), (0, 20.0),
                    x1, method="DOP853", rtol=1e-11, atol=1e-12)
    inertia = free_params.vehicle.inertia

    def invariants(x):
        H = dcm_from_quaternion(x[9:13]).T @ inertia @ x[6:9]
        return H, 0.5 * x[6:9] @ inertia @ x[6:9]

    H0, E0 = invariants(x1)
    H1, E1 = invariants(sol.y[:, -1])
    np.testing.assert_allclose(H1, H0, rtol=1e-8, atol=1e-8 * np.linalg.norm(H0))
    assert E1 == pytest.approx(E0, rel=1e-8)


def test_energy_and_angular_momentum_balances(params):
    """d(V^2/2 - mu/r)/dt = (F_a + F_T).v / m and d(H_I)/dt = C_IB M_a along the equations."""
    veh, pl = params.vehicle, params.planet
    y = np.array([3000.0, 0.15, 0.02, 0.1, 0.03, -0.05, 0.04, 0.7, -1.4, 33e3, 0.4, 0.1])
    x = from_local(y, pl)
    u = np.array([2e6, -0.1, 0.02, -0.03])
    xd = rigid_body_rates(0.0, x, u, params)
    fc = flight_condition(x, params)
    b, L, S = veh.reference_span, veh.reference_length, veh.reference_area
    rates = x[6:9] * np.array([b, L, b]) / (2 * fc["V"])
    C = veh.aero.coefficients(fc["alpha"], fc["beta"], fc["mach"], rates, u[1:])
    force = fc["qbar"] * S * C[:3] + u[0] * np.array([1.0, 0, 0])
    moment = fc["qbar"] * S * C[3:] * np.array([b, L, b])
    r = np.linalg.norm(x[:3])
    energy_rate = x[3:6] @ xd[3:6] + pl.mu / r**3 * (x[:3] @ xd[:3])
    assert energy_rate == pytest.approx(force @ x[3:6] / veh.mass, rel=1e-12)
    Cbi = dcm_from_quaternion(x[9:13])
    # dH_I/dt = C_IB (I w_dot + w x I w) for a quaternion derivative consistent with w
    inertia = veh.inertia
    dH = Cbi.T @ (inertia @ xd[6:9] + np.cross(x[6:9], inertia @ x[6:9]))
    np.testing.assert_allclose(dH, Cbi.T @ moment, rtol=1e-12, atol=1e-6)


def test_batched_equals_single(params):
    rng = np.random.default_rng(5)
    y0 = np.array([3000.0, 0.1, 0.0, 0.1, 0.0, 0.0, 0.0, 0.5, -1.5, 33e3, 0.3, 0.0])
    ys = y0 + rng.normal(scale=[10, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.1, 0.1, 10, 0.1,
                                0.1], size=(5, 12))
    xs = from_local(ys, params.planet)
    us = np.column_stack([np.full(5, 1e6), rng.normal(scale=0.05, size=(5, 3))])
    batch = rigid_body_rates(0.0, xs, us, params)
    single = np.array([rigid_body_rates(0.0, x, u, params) for x, u in zip(xs, us, strict=True)])
    np.testing.assert_allclose(batch, single, rtol=1e-13, atol=1e-13)


def test_panel_and_table_aero_give_the_same_motion(params):
    veh = params.vehicle
    panel = RigidBodyParams(veh.with_aero(veh.panels), params.planet, params.atmosphere)
    x = circle_state(0.5, 0.4, 33e3, np.deg2rad(8.0), np.deg2rad(30.0), params.planet,
                     beta=np.deg2rad(0.5))
    u = np.array([3e6, np.deg2rad(-3.0), 0.01, -0.01])
    a, b = rigid_body_rates(0.0, x, u, params), rigid_body_rates(0.0, x, u, panel)
    np.testing.assert_allclose(a[3:9], b[3:9], rtol=0.0,
                               atol=2e-3 * np.abs(b[3:9]).max())
