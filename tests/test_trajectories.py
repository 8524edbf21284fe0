"""Entry trajectories: convergence, energy consistency, an exact ballistic solution, errors."""

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson, simpson
from scipy.optimize import brentq

from hypergym.trajectories import (
    EndConditions,
    shallow_glide_entry,
    shuttle_entry,
    simulate_entry,
    steep_ballistic_entry,
)


@pytest.fixture(scope="module")
def shuttle():
    return shuttle_entry()


def test_shuttle_entry_ends_at_terminal_area_interface(shuttle):
    s = shuttle.summary()
    assert s["final_mach"] == pytest.approx(2.5, abs=1e-9)
    # "near 80,000 ft": the QEG nominal reaches Mach 2.5 between 60,000 and 90,000 ft
    assert 60_000 * 0.3048 < s["final_altitude_m"] < 90_000 * 0.3048
    assert 900.0 < s["time_of_flight_s"] < 2500.0
    assert s["peak_load_factor"] < 2.5  # Shuttle entries stay below 2.5 g
    assert np.all(np.diff(shuttle.xi) > 0)


def test_halving_tolerance_changes_end_state_little():
    """Halving rtol (1e-10 -> 5e-11) moves the end state by < 1e-6 relative in h and v and
    by < 1 m of position; the end time by < 1e-3 s."""
    a = shuttle_entry(rtol=1e-10, n_samples=101)
    b = shuttle_entry(rtol=5e-11, n_samples=101)
    ea, eb = a.meta["end_state"], b.meta["end_state"]
    assert abs(ea[0] - eb[0]) < 1e-6 * ea[0]
    assert abs(ea[3] - eb[3]) < 1e-6 * ea[3]
    r = a.planet.radius
    assert r * abs(ea[1] - eb[1]) < 1.0 and r * abs(ea[2] - eb[2]) < 1.0
    assert abs(a.duration - b.duration) < 1e-3


def test_energy_consistency(shuttle):
    """Lift does no work: E(t_f) - E(0) = -int (D/m) v dt."""
    p = shuttle
    d_e = p.energy[-1] - p.energy[0]
    work = -simpson(p.drag_acceleration * p.velocity, x=p.t)
    # Simpson on 4000 panels of a C^1 integrand (the guidance clips make kinks) is good to
    # ~1e-7 of the integral; the integrator's rtol is 1e-10.
    assert work == pytest.approx(d_e, rel=1e-6)


def test_profile_interpolation(shuttle):
    p = shuttle
    t = np.array([100.0, 700.0, 1200.0])
    xi = p.interpolate("xi", t=t)
    np.testing.assert_allclose(p.time_at_xi(xi), t, rtol=1e-9)
    np.testing.assert_allclose(p.interpolate("altitude", xi=xi),
                               p.interpolate("altitude", t=t), rtol=1e-12)
    # h' = v sin(gamma) from the spline derivative
    hdot = p.interpolate("altitude", t=t, derivative=1)
    v, g = p.interpolate("velocity", t=t), p.interpolate("flight_path_angle", t=t)
    np.testing.assert_allclose(hdot, v * np.sin(g), rtol=1e-5)
    # L dxi/dt = V
    np.testing.assert_allclose(p.interpolate("xi", t=t, derivative=1) *
                               p.vehicle.reference_length, v, rtol=1e-7)
    assert p.interpolate("mach", t=t).shape == (3,)


def test_profile_interpolation_out_of_range(shuttle):
    with pytest.raises(ValueError, match="outside the profile's range"):
        shuttle.interpolate("altitude", t=[shuttle.t[-1] + 10.0])
    with pytest.raises(ValueError, match="unknown quantity"):
        shuttle.interpolate("altitud", t=[1.0])


def test_steep_ballistic_is_an_exact_straight_line():
    """Without lift and gravity the path is a straight line in inertial space and
    v(s) = v0 exp(-(S C_D / 2m) int_0^s rho(h(s')) ds')."""
    p = steep_ballistic_entry(gravity=False)
    veh, atm, R = p.vehicle, p.atmosphere, p.planet.radius
    r0, g0, v0 = R + p.altitude[0], p.flight_path_angle[0], p.velocity[0]

    def radius(s):
        return np.sqrt(r0**2 + s**2 + 2 * r0 * s * np.sin(g0))

    s = p.xi * veh.reference_length  # path length flown
    s_fine = np.linspace(0.0, s[-1], 200_001)
    k = 0.5 * veh.reference_area * veh.C_D(p.alpha[0]) / veh.mass
    integral = cumulative_simpson(atm.density(radius(s_fine) - R), x=s_fine, initial=0.0)
    v_exact = v0 * np.exp(-k * np.interp(s, s_fine, integral))
    np.testing.assert_allclose(p.altitude, radius(s) - R, rtol=1e-8, atol=1e-3)
    np.testing.assert_allclose(np.sin(p.flight_path_angle), (s + r0 * np.sin(g0)) / radius(s),
                               rtol=1e-8)
    np.testing.assert_allclose(p.velocity, v_exact, rtol=1e-7)
    s_end = brentq(lambda x: radius(x) - R - 15_000.0, 0.0, 1e6)
    assert s[-1] == pytest.approx(s_end, rel=1e-8)


def test_shallow_glide_oscillates():
    """Started off equilibrium, the glide shows the long-period trajectory oscillation."""
    p = shallow_glide_entry()
    sign_changes = np.count_nonzero(np.diff(np.sign(np.diff(p.flight_path_angle))) != 0)
    assert sign_changes >= 4


def test_unreachable_end_conditions():
    with pytest.raises(ValueError, match="end Mach 30.0 cannot be reached"):
        shuttle_entry(final_mach=30.0)
    with pytest.raises(ValueError, match="end altitude .* cannot be reached"):
        steep_ballistic_entry(final_altitude=200_000.0)
    with pytest.raises(ValueError, match="cannot be reached: the vehicle hit the altitude floor"):
        shallow_glide_entry(final_velocity=50.0, n_samples=11)


def test_bad_inputs():
    with pytest.raises(ValueError, match="at least one"):
        EndConditions()
    with pytest.raises(ValueError, match="mach=-1"):
        EndConditions(mach=-1.0)
    with pytest.raises(ValueError, match="must be negative"):
        steep_ballistic_entry(flight_path_angle=0.1)
    p = shuttle_entry(n_samples=11)
    with pytest.raises(ValueError, match="7 finite numbers"):
        simulate_entry(np.zeros(3), lambda t, y: (0.0, 0.0), EndConditions(mach=2.0),
                       p.vehicle, p.atmosphere, p.planet)
    with pytest.raises(ValueError, match="altitude -1000 m is outside"):
        shuttle_entry(altitude=-1000.0)
