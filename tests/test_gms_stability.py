"""Amplitude-decay criterion and steep-entry critical altitude against numerical solutions."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline
from scipy.signal import find_peaks

from controllers.gms.stability import amplitude_criterion, steep_entry_stability
from hypergym.models import reentry_pitch
from hypergym.trajectories import steep_ballistic_entry


def test_criterion_exact_rates():
    x = np.linspace(0.0, 10.0, 2001)
    # constant coefficients: amplitude exp(-c1 x / 2) exactly
    c = amplitude_criterion(x, np.full_like(x, 0.3), np.full_like(x, 4.0))
    np.testing.assert_allclose(c.growth_rate, -0.15, rtol=1e-12)
    assert c.decaying.all() and c.onsets.size == 0
    # omega1 = 0, omega0 = exp(lam x): J0/Y0 amplitude ~ exp(-lam x / 4)
    lam = 0.5
    c = amplitude_criterion(x, np.zeros_like(x), 25 * np.exp(lam * x))
    np.testing.assert_allclose(c.growth_rate, -lam / 4, rtol=1e-5)


def test_criterion_bad_input():
    x = np.linspace(0, 1, 10)
    with pytest.raises(ValueError, match="shape"):
        amplitude_criterion(x, np.zeros(9), np.ones(10))
    with pytest.raises(ValueError, match="increasing"):
        amplitude_criterion(x[::-1], np.zeros(10), np.ones(10))
    with pytest.raises(ValueError, match="NaN"):
        amplitude_criterion(x, np.full(10, np.nan), np.ones(10))


@pytest.fixture(scope="module", params=[2.0, 1.0])
def unstable_steep_entry(request):
    """A steep entry made dynamically unstable (g1 < 0) by positive pitch damping."""
    p = steep_ballistic_entry(flight_path_angle=np.deg2rad(-30.0), final_altitude=15_000.0)
    return p, reentry_pitch(p, C_m_q=request.param, C_m_alpha_dot=0.0), request.param


def test_amplitude_grows_past_predicted_point_and_not_before(unstable_steep_entry):
    _, m, _ = unstable_steep_entry
    crit = amplitude_criterion(m.xi, m.omega1, m.omega0)
    assert crit.onsets.size == 1
    onset = crit.onsets[0]
    w1, w0 = CubicSpline(m.xi, m.omega1), CubicSpline(m.xi, m.omega0)
    sol = solve_ivp(lambda x, y: [y[1], -w1(x) * y[1] - w0(x) * y[0]], (0, m.xi[-1]),
                    [1e-3, 0.0], method="DOP853", rtol=1e-10, atol=1e-16, dense_output=True)
    x = np.linspace(0, m.xi[-1], 400_001)
    y = sol.sol(x)[0]
    peaks, _ = find_peaks(np.abs(y))
    xp, ap = x[peaks], np.abs(y[peaks])
    # tolerance: the peaks of |y| resolve the envelope only to within one local period
    period = 2 * np.pi / np.sqrt(np.interp(onset, m.xi, crit.Omega))
    before = xp < onset - period
    after = xp > onset + period
    assert np.all(np.diff(ap[before]) < 0), "amplitude grew before the predicted point"
    assert np.all(np.diff(ap[after]) > 0), "amplitude did not grow past the predicted point"
    assert before.sum() >= 4 and after.sum() >= 3


def test_closed_form_critical_distance_and_altitude(unstable_steep_entry):
    p, m, cmq = unstable_steep_entry
    veh, atm = p.vehicle, p.atmosphere
    a0 = p.alpha[0]
    crit = amplitude_criterion(m.xi, m.omega1, m.omega0)
    onset = crit.onsets[0]
    est = steep_entry_stability(
        C_L_alpha=veh.C_L_alpha(a0), C_D=veh.C_D(a0), C_m_alpha_dot=0.0, C_m_q=cmq,
        sigma=veh.sigma, beta=atm.beta, rho_s=atm.rho0, reference_area=veh.reference_area,
        reference_length=veh.reference_length, mass=veh.mass,
        flight_path_angle=p.flight_path_angle[0], h0=p.altitude[0], kappa=1.0)
    assert est.g1 < 0 and not est.stable
    # The closed form neglects gravity (absent here), V'/V's curvature and the planet's
    # curvature (the path angle drifts by ~1 deg): within 3 % of the distance flown, and
    # the critical altitude within 1.5 km (a quarter of a scale height)
    assert est.xi_c == pytest.approx(onset, rel=0.03)
    h_onset = float(p.interpolate("altitude", xi=onset))
    assert abs(est.h_c - h_onset) < 1500.0


def test_stable_vehicle_has_no_critical_altitude():
    p = steep_ballistic_entry(final_altitude=15_000.0)
    veh, atm = p.vehicle, p.atmosphere
    a0 = p.alpha[0]
    est = steep_entry_stability(
        C_L_alpha=veh.C_L_alpha(a0), C_D=veh.C_D(a0), C_m_alpha_dot=veh.C_m_alpha_dot.value,
        C_m_q=veh.C_m_q.value, sigma=veh.sigma, beta=atm.beta, rho_s=atm.rho0,
        reference_area=veh.reference_area, reference_length=veh.reference_length,
        mass=veh.mass, flight_path_angle=p.flight_path_angle[0], h0=p.altitude[0])
    assert est.stable and est.xi_c == np.inf
    m = reentry_pitch(p)
    assert amplitude_criterion(m.xi, m.omega1, m.omega0).decaying.all()
    with pytest.raises(ValueError, match="kappa"):
        steep_entry_stability(
            C_L_alpha=1.0, C_D=1.0, C_m_alpha_dot=0.0, C_m_q=0.0, sigma=1.0, beta=1e-4,
            rho_s=1.0, reference_area=1.0, reference_length=1.0, mass=1.0,
            flight_path_angle=-0.5, h0=1.0, kappa=3.0)
