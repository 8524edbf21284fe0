"""Newtonian panel method: analytic limits, analytic derivatives, control deflections."""

import numpy as np
import pytest

from hypergym.vehicles.geometry import delta_body, flat_plate, wedge_elevon
from hypergym.vehicles.panel import (
    ControlSurface,
    PanelModel,
    lees_cp_max,
    lees_cp_max_derivative,
    wind_axis_coefficients,
)

ALPHAS = np.deg2rad([-30.0, -10.0, -2.0, 0.0, 3.0, 10.0, 25.0, 45.0, 70.0])


def plate_model(law="newtonian", n=16, controls=()):
    surf = flat_plate(2.0, 1.0, n=n)
    return PanelModel(surf, 2.0, 2.0, 1.0, (0.0, 0.0, 0.0), controls, law, 0.0)


def test_lees_stagnation_coefficient():
    # Rayleigh pitot limits for gamma = 1.4: M = 1 gives p0/p = 1.8929 -> 1.2756;
    # M -> infinity gives 1.8394 (Anderson, Hypersonic and High-Temperature Gas Dynamics)
    assert lees_cp_max(1.0) == pytest.approx((1.2 ** 3.5 - 1) / 0.7, rel=1e-12)
    assert lees_cp_max(1e4) == pytest.approx(1.8394, abs=2e-4)
    m = np.array([1.5, 5.0, 8.0, 30.0])
    fd = (lees_cp_max(m + 1e-6) - lees_cp_max(m - 1e-6)) / 2e-6
    np.testing.assert_allclose(lees_cp_max_derivative(m), fd, rtol=1e-6, atol=1e-9)
    assert np.all(np.diff(lees_cp_max(m)) > 0)
    with pytest.raises(ValueError, match="Mach >= 1"):
        lees_cp_max(0.8)


def test_flat_plate_newtonian_limit():
    """C_N = 2 sin^2 alpha on the windward face, nothing in the shadow, no axial force."""
    pm = plate_model()
    C = pm.coefficients(ALPHAS, 0.0, 6.0)
    expected_cn = 2 * np.sin(ALPHAS) ** 2 * np.sign(ALPHAS)
    np.testing.assert_allclose(-C[:, 2], expected_cn, atol=1e-14)
    np.testing.assert_allclose(C[:, [0, 1, 3, 4, 5]], 0.0, atol=1e-14)
    lift, drag, _ = wind_axis_coefficients(C, ALPHAS, 0.0)
    np.testing.assert_allclose(drag, 2 * np.abs(np.sin(ALPHAS)) ** 3, atol=1e-14)
    np.testing.assert_allclose(lift, expected_cn * np.cos(ALPHAS), atol=1e-14)


def test_flat_plate_sideslip_and_modified_law():
    pm = plate_model("modified")
    a, b, m = np.deg2rad(12.0), np.deg2rad(7.0), 6.0
    C = pm.coefficients(a, b, m)
    # normal velocity sin(delta) = sin(alpha) cos(beta); C_p,max from Lees
    assert -C[2] == pytest.approx(lees_cp_max(m) * (np.sin(a) * np.cos(b)) ** 2, rel=1e-13)


def test_flat_plate_pitch_damping_analytic():
    """Rotation-induced incidence: s(x) = sin(alpha) - 2 q_hat x / L on the lower face, so
    C_m_q = -(8/L^2) sin(alpha) * (1/S) int x^2 dA = -(2/3) sin(alpha) for a plate of chord L."""
    pm = plate_model(n=64)
    a = np.deg2rad(10.0)
    _, dC, _ = pm.derivatives(a, 0.0, 6.0)
    assert dC[4, 3] == pytest.approx(-2 / 3 * np.sin(a), rel=2e-3)
    assert dC[2, 3] == pytest.approx(0.0, abs=1e-14)  # antisymmetric about the centre


def test_analytic_derivatives_match_finite_differences():
    """The forward-mode derivatives agree with central differences of the force routine."""
    ft = 0.3048
    body = delta_body(150 * ft, np.deg2rad(75), 0.2, 1 * ft, n_face=3, n_around=6,
                      n_along=4, n_nose=6)
    el = wedge_elevon(-150 * ft, 5 * ft, 35 * ft, 15 * ft, np.deg2rad(4), n_chord=2,
                      n_span=3, name="elevon_right")
    ctrl = (ControlSurface("elevon_right", (-150 * ft, 0, 0), (0, 1, 0), (1, 1, 0)),)
    pm = PanelModel(body + el, 515.6, 45.72, 25.0, (-31.0, 0.0, 0.2), ctrl, "modified", 1e-3)
    x0 = np.array([0.12, 0.03, 0.01, -0.02, 0.015, -0.15, 0.05, 0.0])
    C, dC, dM = pm.derivatives(x0[0], x0[1], 7.0, x0[2:5], x0[5:8])

    def f(x, mach=7.0):
        return pm.coefficients(x[0], x[1], mach, x[2:5], x[5:8])

    h = 1e-6
    fd = np.column_stack([(f(x0 + h * e) - f(x0 - h * e)) / (2 * h) for e in np.eye(8)])
    np.testing.assert_allclose(dC, fd, atol=1e-8)
    np.testing.assert_allclose(dM, (f(x0, 7 + 1e-4) - f(x0, 7 - 1e-4)) / 2e-4, atol=1e-10)
    P, dP, F, dF = pm.split(x0[0], x0[1], x0[2:5], x0[5:8])
    np.testing.assert_allclose(pm.cp_max(7.0) * P + F, C, atol=1e-15)
    np.testing.assert_allclose(pm.cp_max(7.0) * dP + dF, dC, atol=1e-14)


def test_deflection_rotates_the_panels():
    """A plate hinged at its leading edge and deflected by delta sees alpha + delta."""
    surf = flat_plate(1.0, 1.0, n=4, name="flap")
    ctrl = (ControlSurface("flap", (0.5, 0.0, 0.0), (0.0, 1.0, 0.0), (1.0, 0.0, 0.0)),)
    pm = PanelModel(surf, 1.0, 1.0, 1.0, (0.5, 0.0, 0.0), ctrl, "newtonian", 0.0)
    a, d = np.deg2rad(8.0), np.deg2rad(12.0)
    C = pm.coefficients(a, 0.0, 6.0, controls=(d, 0.0, 0.0))
    cn = 2 * np.sin(a + d) ** 2  # normal to the deflected plate
    np.testing.assert_allclose(C[[0, 2]], [-cn * np.sin(d), -cn * np.cos(d)], atol=1e-14)
    # moment about the hinge: the plate's centre is 0.5 aft, rotated down
    assert C[4] == pytest.approx(-0.5 * cn, rel=1e-12)


def test_lateral_symmetry_of_a_symmetric_body():
    ft = 0.3048
    body = delta_body(150 * ft, np.deg2rad(75), 0.2, 1 * ft, n_face=3, n_around=6,
                      n_along=4, n_nose=6)
    pm = PanelModel(body, 515.6, 45.72, 25.0, (-31.0, 0.0, 0.0), (), "modified", 1e-3)
    a = np.deg2rad(7.0)
    C0 = pm.coefficients(a, 0.0, 6.0)
    np.testing.assert_allclose(C0[[1, 3, 5]], 0.0, atol=1e-15)
    Cp, Cm = pm.coefficients(a, 0.05, 6.0), pm.coefficients(a, -0.05, 6.0)
    np.testing.assert_allclose(Cp[[1, 3, 5]], -Cm[[1, 3, 5]], rtol=1e-10, atol=1e-16)
    np.testing.assert_allclose(Cp[[0, 2, 4]], Cm[[0, 2, 4]], rtol=1e-10, atol=1e-16)
