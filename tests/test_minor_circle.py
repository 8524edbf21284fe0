"""Speed program, dynamic nominal and LTV models on minor circles, with the nonlinear check."""

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from hypergym.flight import RigidBodyParams, rigid_body_rates, to_local
from hypergym.models import linearisation_check, local_jacobian, minor_circle_ltv
from hypergym.trajectories import minor_circle_profile

EPS = 1e-3
A1 = 1.0
"""These tests were written for the former default ``a1 = 1``: ``a1 eps = 1e-3`` (5.6 s, 171 g on
average), a fast program that stresses the dynamic nominal; they pass it explicitly."""


@pytest.fixture(scope="module")
def profiles():
    return {rb: minor_circle_profile(rb, EPS, a1=A1, n_points=13) for rb in (1.0, 0.5, 0.1)}


@pytest.fixture(scope="module")
def models(profiles):
    return {rb: minor_circle_ltv(p) for rb, p in profiles.items()}


@pytest.fixture(scope="module")
def short():
    """The first 150 airseconds (s = 0.2 to 0.35, 1.6 s) on the tightest circle."""
    return minor_circle_profile(0.1, EPS, a1=A1, n_points=9, t_star_end=150.0)


def test_speed_program(profiles):
    p = profiles[0.5]
    np.testing.assert_allclose(p.s, 0.2 + A1 * EPS * p.t_star, rtol=1e-14)
    L, vc = p.vehicle.reference_length, p.circular_speed
    t_quad = [quad(lambda ts: L / (2 * vc * (0.2 + A1 * EPS * ts)), 0, ts_k, epsabs=1e-13)[0]
              for ts_k in p.t_star]
    np.testing.assert_allclose(p.t, t_quad, rtol=1e-10, atol=1e-12)
    assert p.duration == pytest.approx(L * np.log(7) / (2 * vc * A1 * EPS), rel=1e-12)
    np.testing.assert_allclose(p.s_of_t(p.t), p.s, rtol=1e-12)
    np.testing.assert_allclose(p.t_star_of_t(p.t), p.t_star, rtol=1e-9, atol=1e-9)
    h = 1e-4
    dV = vc * (p.s_of_t(p.t + h) - p.s_of_t(p.t - h)) / (2 * h)
    np.testing.assert_allclose(p.acceleration, dV, rtol=1e-7)
    assert np.all(p.residual <= 1e-9)
    assert p.branch == "positive_lift" and profiles[1.0].branch == "upright"


def test_default_program_is_the_reports():
    """Default a1 = 0.1: eps = 1e-4 is R 5.3's "2 g over about 500 s" (1.2e5 airseconds)."""
    p = minor_circle_profile(0.5, 1e-4, n_points=3, nominal="quasi_steady")
    assert p.a1 == 0.1 and p.t_star[-1] == pytest.approx(1.2e5, rel=1e-12)
    assert 450.0 < p.duration < 600.0
    mean_g = (p.speed[-1] - p.speed[0]) / p.duration / 9.80665
    assert 1.5 < mean_g < 2.2


@pytest.mark.parametrize("nominal", ["dynamic", "quasi_steady"])
def test_the_6dof_model_follows_the_dynamic_nominal(short, nominal):
    """Flown with the trims' control history, the 6-DoF model stays on the dynamic nominal;
    the quasi-steady trims (no attitude rates) lose the bank by tens of degrees."""
    p = short if nominal == "dynamic" else minor_circle_profile(
        0.1, EPS, a1=A1, n_points=9, t_star_end=150.0, nominal="quasi_steady")
    params = RigidBodyParams(p.vehicle, p.planet, p.atmosphere)
    sol = solve_ivp(lambda t, x: rigid_body_rates(t, x, p.control_at(t), params),
                    (0, p.t[-1]), p.states[0], method="DOP853", rtol=1e-10, atol=1e-9,
                    t_eval=p.t)
    d = to_local(sol.y.T, p.planet) - to_local(p.states, p.planet)
    bank_err = np.rad2deg(np.abs(np.angle(np.exp(1j * d[:, 7])))).max()
    if nominal == "dynamic":
        assert np.abs(d[:, 0]).max() < 1e-6 * (p.speed[-1] - p.speed[0])
        assert np.rad2deg(np.abs(d[:, 1]).max()) < 1e-3
        assert bank_err < 0.05 and np.abs(d[:, 9]).max() < 0.01
    else:
        assert bank_err > 10.0


def test_jacobian_structure_and_steps(profiles, models):
    p, m = profiles[0.1], models[0.1]
    params = RigidBodyParams(p.vehicle, p.planet, p.atmosphere)
    y = to_local(p.states, p.planet)
    A2, B2 = local_jacobian(y, p.control, params, step_factor=2.0)
    scale = np.abs(m.A).max(axis=2, keepdims=True) + 1e-30
    assert np.max(np.abs(A2 - m.A) / scale) < 1e-6
    assert np.max(np.abs(B2 - m.B) / (np.abs(m.B).max(axis=2, keepdims=True) + 1e-30)) < 1e-6
    phi, theta = y[:, 7], y[:, 3]
    np.testing.assert_allclose(m.A[:, 1, 2], 1.0, rtol=1e-4)  # alpha' <- q (plus Z_q/mV)
    np.testing.assert_allclose(m.A[:, 3, 2], np.cos(phi), atol=1e-7)  # theta' <- q
    np.testing.assert_allclose(m.A[:, 3, 6], -np.sin(phi), atol=1e-7)  # theta' <- r
    np.testing.assert_allclose(m.A[:, 7, 5], 1.0, rtol=1e-7)  # phi' <- p
    np.testing.assert_allclose(m.A[:, 8, 6], np.cos(phi) / np.cos(theta), rtol=1e-6)
    assert m.A.shape == (13, 12, 12) and m.B.shape == (13, 12, 4)
    assert m.B_long.shape == (13, 4, 2) and m.B_lat.shape == (13, 4, 2)


def test_characteristic_polynomials(models):
    m = models[0.5]
    for k in (0, 6, 12):
        for w, A in ((m.w_long[k], m.A_long[k]), (m.w_lat[k], m.A_lat[k])):
            assert w[4] == 1.0
            roots = np.sort_complex(np.roots(w[::-1]))
            eig = np.sort_complex(np.linalg.eigvals(A))
            np.testing.assert_allclose(roots, eig, rtol=1e-6, atol=1e-9)
    A_s, _, wl_s, _ = m.in_airseconds()
    f = m.airsecond_factor
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(A_s[3, :4, :4])),
                               np.sort_complex(np.linalg.eigvals(m.A_long[3])) * f[3],
                               rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(wl_s[:, 0], m.w_long[:, 0] * f**4, rtol=1e-12)


def test_modes_are_the_expected_ones(models):
    """Short period and Dutch roll: damped oscillations, faster as the vehicle speeds up.

    (Whether roll and spiral form a complex pair is a finding: here they do near s = 0.2-0.3
    on the tight circles at this eps, a pair of turning points.)"""
    for m in models.values():
        for block in ("long", "lat"):
            ev = m.eigenvalues(block)
            fast = ev[np.arange(len(ev)), np.argmax(np.abs(ev), axis=1)]
            assert np.all(fast.real < 0) and np.all(np.abs(fast.imag) > 0.3)  # rad/s
            assert np.abs(fast[-1].imag) > 4 * np.abs(fast[0].imag)


def test_coupling_on_each_circle(models):
    c1, c5, c01 = (models[rb].coupling() for rb in (1.0, 0.5, 0.1))
    # symmetric flight on the great circle: exactly decoupled
    assert max(np.max(v) for v in c1.values()) < 1e-9
    # banked flight: theta' = q cos(phi) - r sin(phi) couples the blocks at order one,
    # and the eigenvalues move
    for c in (c5, c01):
        assert c["long_from_lat"].max() > 0.5
        assert c["eigenvalue_shift"].max() > 1e-3
    assert c01["long_from_lat"].min() > c5["long_from_lat"].min()


def test_linearisation_check(short):
    chk = linearisation_check(short, duration=1.0, dt=0.01, sizes=(1e-3, 1e-4))
    assert chk.relative_error[1] < 1e-3
    assert 0.95 < chk.order < 1.05  # shrinks linearly with the perturbation
    ratio = chk.relative_error[0] / chk.relative_error[1]
    assert 9.0 < ratio < 11.0
    assert np.all(chk.relative_error_long < 1e-2) and np.all(chk.relative_error_lat < 1e-2)
    # the profile's own A(t) (splined over its grid) does as well: the nominal is followed
    assert chk.profile_model_error[1] < 2 * chk.relative_error[1]
    assert np.max(np.abs(chk.nonlinear[1, :, 4])) > 0.5e-4  # beta was excited


def test_bad_programs_fail_cleanly(short):
    with pytest.raises(ValueError, match="eps"):
        minor_circle_profile(0.5, -1e-3, a1=A1)
    with pytest.raises(ValueError, match="delta_a"):
        minor_circle_profile(0.5, 1e-2, a1=A1, n_points=9)  # the bank cannot roll that fast
    with pytest.raises(ValueError, match="leaves the profile"):
        linearisation_check(short, duration=5.0)
