"""The LTV pitch model: its algebra, its agreement with the nonlinear planar equations."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from hypergym.models import planar_trim, reentry_pitch
from hypergym.models.pitch_check import linearisation_check, planar_jacobian
from hypergym.trajectories import shuttle_entry


@pytest.fixture(scope="module")
def model():
    return reentry_pitch(shuttle_entry())


def test_state_space_entries_are_the_planar_jacobian(model):
    """A(t), B(t) of the reduced model are the (alpha, q) block of the nonlinear Jacobian."""
    t = model.t[::200]
    A_full, B_full = planar_jacobian(planar_trim(model.profile), t)
    A_red, B_red = model.A(t), model.B(t)
    # central differences with steps 1e-8 rad, 1e-9 rad/s: truncation and round-off ~1e-7
    np.testing.assert_allclose(A_full[:, 3:, 3:], A_red, rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(B_full[:, 3:, :], B_red, rtol=1e-6, atol=1e-14)


def test_unified_equation_equals_time_domain_model(model):
    """a'' + omega1 a' + omega0 a = 0 in xi is the same motion as x' = A(t) x in t."""
    p = model.profile
    t_end = 600.0
    x0 = np.array([1e-3, 0.0])
    sol_t = solve_ivp(lambda t, x: model.A(t) @ x, (0, t_end), x0, method="DOP853",
                      rtol=1e-11, atol=1e-15, dense_output=True)
    w1, w0 = CubicSpline(model.xi, model.omega1), CubicSpline(model.xi, model.omega0)
    xi_end = float(p.interpolate("xi", t=t_end))
    # a' = (L/V) a_dot and a_dot = dq - Z a with dq(0) = 0
    L, V0 = p.vehicle.reference_length, p.velocity[0]
    y0 = np.array([x0[0], L / V0 * (-model.Z[0] * x0[0])])
    sol_x = solve_ivp(lambda xi, y: [y[1], -w1(xi) * y[1] - w0(xi) * y[0]], (0, xi_end), y0,
                      method="DOP853", rtol=1e-11, atol=1e-15, dense_output=True)
    t = np.linspace(0, t_end, 400)
    a_t = sol_t.sol(t)[0]
    a_x = sol_x.sol(p.interpolate("xi", t=t))[0]
    # the coefficient splines on the 4001-sample grid limit the agreement to ~1e-6
    assert np.max(np.abs(a_x - a_t)) < 1e-5 * np.max(np.abs(a_t))


def test_omega0_close_to_restated_form(model):
    """The terms the reduction drops (speed perturbation) are small against omega0."""
    diff = np.abs(model.omega0 - model.omega0_restated())
    assert np.max(diff / np.abs(model.omega0)) < 5e-3


def test_oscillatory_and_slowly_varying_along_shuttle_entry(model):
    disc = model.omega0 - model.omega1**2 / 4
    assert np.all(disc > 0)  # no turning point: oscillatory all the way
    cycles = np.trapezoid(np.sqrt(disc), model.xi) / (2 * np.pi)
    assert 50 < cycles < 200


def test_derivative_overrides(model):
    m2 = reentry_pitch(model.profile, C_m_q=2 * model.vehicle.C_m_q.value)
    d_omega1 = m2.omega1 - model.omega1
    np.testing.assert_allclose(d_omega1, -model.delta * model.sigma * model.vehicle.C_m_q.value,
                               rtol=1e-9)
    with pytest.raises(ValueError, match="unknown vehicle field"):
        reentry_pitch(model.profile, C_m_x=1.0)


def test_linearisation_error_shrinks_linearly(model):
    """Nonlinear planar flight against the full Jacobian model over 500 s (~50 cycles)."""
    small = linearisation_check(model, np.deg2rad(0.1), t_end=500.0, n_out=1001)
    large = linearisation_check(model, np.deg2rad(0.4), t_end=500.0, n_out=1001)
    # the linearisation error is quadratic in the perturbation, so relative to it linear
    assert large.full_rel_diff / small.full_rel_diff == pytest.approx(4.0, rel=0.1)
    assert small.full_rel_diff < 1e-4
    # the reduction (speed, radius, flight-path angle held nominal) costs more, but little
    assert small.reduced_rel_diff < 1e-3
    # the trim moment keeps the nonlinear nominal on the profile
    assert small.nominal_drift < 1e-4


def test_time_compression(model):
    p = model.profile
    pc = p.time_compressed(10.0)
    mc = reentry_pitch(pc)
    t = p.t[100:3000:500]
    tc = p.t[0] + (t - p.t[0]) / 10.0
    np.testing.assert_allclose(mc.A(tc), model.A(t), rtol=1e-12, atol=1e-15)
    assert mc.compression == 10.0 and np.isnan(mc.omega1).all()  # no distance-domain model
    assert pc.time_compressed(0.1).time_compression == pytest.approx(1.0)
    with pytest.raises(ValueError, match="time-compressed"):
        planar_trim(pc)
    with pytest.raises(ValueError, match="must be positive"):
        p.time_compressed(0.0)


def test_coefficients_between_grid_points_interpolate_the_model(model):
    # at the grid points the splines return the model's own samples, to the rounding of a
    # cubic evaluated at the end of its interval (the last node: measured 1.4e-16 relative)
    for name in ("Z", "M_alpha", "M_q", "M_delta"):
        np.testing.assert_allclose(model.coefficient(name, model.t), getattr(model, name),
                                   rtol=1e-14, atol=0.0)
    # and the same matrices as A and B
    t = 0.5 * (model.t[10:20] + model.t[11:21])
    A, B = model.A(t), model.B(t)
    np.testing.assert_array_equal(A[:, 0, 0], -model.coefficient("Z", t))
    np.testing.assert_array_equal(B[:, 1, 0], model.coefficient("M_delta", t))
    # Z' against central differences of the samples: both second order or better in the grid
    # spacing, measured 5.6e-4 apart relative to max|Z'| on these 200 points
    i = slice(200, 400)
    fd = np.gradient(model.Z, model.t)[i]
    dz = model.coefficient("Z", model.t, 1)[i]
    assert np.max(np.abs(dz - fd)) < 1e-3 * np.max(np.abs(dz))
    with pytest.raises(ValueError, match="name must be one of"):
        model.coefficient("M_beta", t)
