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


def test_modal_growth_of_a_constant_system_is_the_real_part():
    """x' = A x with A constant: each mode's amplitude is |c v_k| e^{Re(lambda) t}, so the
    growth rate is Re(lambda) exactly (the derivative of a straight line)."""
    from controllers.gms import modal_growth, solve_linear

    t = np.linspace(0.0, 20.0, 401)
    A = np.array([[-0.1, 2.0, 0.0], [-2.0, -0.1, 0.3], [0.0, 0.0, -0.5]])
    sol = solve_linear(t, A=np.repeat(A[None], t.size, 0), x0=np.array([1.0, 0.0, 1.0]))
    g = modal_growth(t, sol.contributions, output=0)
    np.testing.assert_allclose(g, np.broadcast_to(sol.clocks.real, g.shape), atol=1e-9)


def test_modal_growth_is_the_scalar_amplitude_criterion_for_one_oscillator():
    """y'' + w1 y' + w0 y = 0 with slowly varying coefficients, as a companion system: the
    growth of the oscillation's y amplitude equals R 6.4's d ln(amplitude)/dt (an independent
    formula, Liouville-Green). Both amplitudes are first order, so they may differ at second
    order in the slowness (about 1e-3 here, so about 1e-6 of the rate); measured: 4.5e-8
    against a slow part of 3.7e-3. The test allows 1e-3 of the slow part."""
    from controllers.gms import modal_growth, solve_linear

    t = np.linspace(0.0, 200.0, 4001)
    w1 = 0.02 + 0.01 * np.sin(0.01 * t)
    w0 = (2.0 + np.sin(0.015 * t)) ** 2
    A = np.zeros((t.size, 2, 2))
    A[:, 0, 1], A[:, 1, 0], A[:, 1, 1] = 1.0, -w0, -w1
    sol = solve_linear(t, A=A, x0=np.array([1.0, 0.0]))
    g = modal_growth(t, sol.contributions, output=0)[:, 0]
    ref = amplitude_criterion(t, w1, w0).growth_rate
    inner = slice(50, -50)  # away from the grid ends (one-sided differences)
    slow = ref - (-w1 / 2)  # the part of the rate that the slow variation adds
    assert np.abs(slow[inner]).max() > 0.2 * np.abs(w1 / 2).max()  # a real slow part
    assert np.nanmax(sol.slowness) < 2e-3
    assert np.abs(g[inner] - ref[inner]).max() < 1e-3 * np.abs(slow[inner]).max()


def test_modal_growth_bad_input():
    from controllers.gms import modal_growth

    with pytest.raises(ValueError, match=r"contributions must be \(N, n, n\)"):
        modal_growth(np.arange(5.0), np.zeros((5, 2)), 0)
    with pytest.raises(ValueError, match="output=2 must be a state index in 0..1"):
        modal_growth(np.arange(5.0), np.zeros((5, 2, 2)), 2)
