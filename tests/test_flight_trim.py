"""Trim on minor circles: existence over the program, the force balance, equilibrium, failure."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hypergym.atmosphere import ussa1976
from hypergym.flight import DEFAULT_ALTITUDE, RigidBodyParams, betts_earth, trim_minor_circle
from hypergym.flight.rigid_body import local_rates, rigid_body_rates, to_local
from hypergym.vehicles import generic_hypersonic_vehicle

S_GRID = (0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4)


@pytest.fixture(scope="module")
def vehicle():
    return generic_hypersonic_vehicle()


@pytest.fixture(scope="module")
def trims(vehicle):
    return {(rb, s): trim_minor_circle(vehicle, rb, s) for rb in (1.0, 0.5, 0.1)
            for s in S_GRID}


def test_trim_exists_over_the_program(vehicle, trims):
    """Every circle, every speed ratio, at the default altitude, within the limits."""
    assert DEFAULT_ALTITUDE == 33_000.0
    lim = vehicle.limits
    for tr in trims.values():
        assert tr.residual <= 1e-9
        assert lim.alpha[0] <= tr.alpha <= lim.alpha[1]
        assert lim.thrust[0] <= tr.thrust <= lim.thrust[1]
        assert not lim.violations(tr.alpha, tr.thrust, tr.controls)
    # the bank pattern of the theory (sec. 4)
    assert abs(np.rad2deg(trims[1.0, 0.2].bank)) < 1e-6
    assert abs(np.rad2deg(trims[1.0, 1.4].bank)) == pytest.approx(180.0, abs=1e-6)
    assert 20 < np.rad2deg(trims[0.1, 0.2].bank) < 25
    assert 75 < np.rad2deg(trims[0.1, 0.6].bank) < 90
    assert np.rad2deg(trims[0.1, 1.0].bank) == pytest.approx(90.0, abs=1e-3)
    assert np.rad2deg(trims[0.5, 1.4].bank) > 100
    # symmetric flight on the great circle: no lateral controls
    for s in S_GRID:
        assert max(abs(trims[1.0, s].controls[1]), abs(trims[1.0, s].controls[2])) < 1e-12


def test_theory_force_balance(vehicle, trims):
    """(L + T sin alpha) cos(phi) = m g (1 - s^2), (...) sin(phi) = m g s^2 cot(theta_c) and
    T cos(alpha) = D: the theory's balance, with the small side force Y of the steady body
    rates (rotated by the bank) added."""
    pl = betts_earth()
    g = pl.mu / (pl.radius + DEFAULT_ALTITUDE) ** 2
    W = vehicle.mass * g
    for (rb, s), tr in trims.items():
        normal = tr.lift + tr.thrust * np.sin(tr.alpha)
        cot = np.sqrt(1 - rb**2) / rb
        Y = tr.side_force
        assert abs(Y) < 1e-4 * W
        up = normal * np.cos(tr.bank) - Y * np.sin(tr.bank)
        across = normal * np.sin(tr.bank) + Y * np.cos(tr.bank)
        assert up == pytest.approx(W * (1 - s**2), abs=1e-9 * W)
        assert across == pytest.approx(W * s**2 * cot, abs=1e-9 * W)
        assert tr.thrust * np.cos(tr.alpha) == pytest.approx(tr.drag, rel=1e-6)


def test_trim_is_a_relative_equilibrium(vehicle, trims):
    params = RigidBodyParams(vehicle, betts_earth(), ussa1976())
    for tr in trims.values():
        yd = local_rates(tr.state, rigid_body_rates(0.0, tr.state, tr.control, params),
                         params.planet)
        assert abs(yd[0]) < 1e-9  # m/s^2
        np.testing.assert_allclose(yd[1:9], 0.0, atol=1e-12)  # rad/s, rad/s^2
        assert abs(yd[9]) < 1e-9 and abs(yd[10]) < 1e-15  # m/s (round-off), rad/s
        assert yd[11] == pytest.approx(-tr.speed / ((6.371e6 + 33e3) * tr.r_bar), rel=1e-3)


def test_flying_the_trim_keeps_it(vehicle, trims):
    params = RigidBodyParams(vehicle, betts_earth(), ussa1976())
    tr = trims[0.1, 0.6]
    sol = solve_ivp(lambda t, x: rigid_body_rates(t, x, tr.control, params), (0, 2.0),
                    tr.state, method="DOP853", rtol=1e-10, atol=1e-9)
    y0, y1 = to_local(tr.state, params.planet), to_local(sol.y[:, -1], params.planet)
    np.testing.assert_allclose(y1[1:9], y0[1:9], atol=1e-8)
    assert abs(y1[0] - y0[0]) < 1e-6 and abs(y1[9] - y0[9]) < 1e-5


def test_bank_branches_on_the_great_circle(vehicle):
    up = trim_minor_circle(vehicle, 1.0, 1.4, branch="upright")
    inv = trim_minor_circle(vehicle, 1.0, 1.4)
    assert abs(up.bank) < 1e-9 and up.alpha < 0
    assert abs(abs(inv.bank) - np.pi) < 1e-9 and inv.alpha > 0


def test_acceleration_in_the_thrust(vehicle):
    a = 20.0  # m/s^2
    steady = trim_minor_circle(vehicle, 0.5, 0.8)
    acc = trim_minor_circle(vehicle, 0.5, 0.8, acceleration=a)
    params = RigidBodyParams(vehicle, betts_earth(), ussa1976())
    yd = local_rates(acc.state, rigid_body_rates(0.0, acc.state, acc.control, params),
                     params.planet)
    assert yd[0] == pytest.approx(a, rel=1e-9)
    np.testing.assert_allclose(yd[[1, 3, 4, 7]], 0.0, atol=1e-12)
    dT = (acc.thrust - steady.thrust) * np.cos(acc.alpha)
    assert dT == pytest.approx(vehicle.mass * a, rel=0.02)


def test_trim_fails_cleanly(vehicle):
    with pytest.raises(ValueError, match="alpha"):
        trim_minor_circle(vehicle, 0.1, 0.2, 45e3)  # too little lift up there
    with pytest.raises(ValueError, match="thrust"):
        trim_minor_circle(vehicle, 0.1, 1.4, 20e3)  # too much drag down there
    with pytest.raises(ValueError, match="r_bar"):
        trim_minor_circle(vehicle, 0.0, 0.5)
    with pytest.raises(ValueError, match="r_bar"):
        trim_minor_circle(vehicle, 1.2, 0.5)
    with pytest.raises(ValueError, match="speed ratio"):
        trim_minor_circle(vehicle, 0.5, -0.1)
