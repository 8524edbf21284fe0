"""hypergym.vehicles.trimmed: the generic vehicle as a pitch-trimmed point mass, checked
against its 6-DoF aerodynamic model off the table's nodes."""

import numpy as np
import pytest

from hypergym.vehicles import generic_hypersonic_vehicle
from hypergym.vehicles.panel import wind_axis_coefficients
from hypergym.vehicles.trimmed import (
    ALPHA_GRID,
    MACH_GRID,
    SuttonGraves,
    generic_point_mass,
    trim_elevon,
    trimmed_lift_to_drag,
)


@pytest.fixture(scope="module")
def gv():
    return generic_hypersonic_vehicle()


@pytest.fixture(scope="module")
def pm():
    return generic_point_mass()


@pytest.mark.parametrize(("alpha_deg", "mach"), [(0.0, 3.0), (7.3, 5.5), (22.0, 16.9),
                                                 (30.0, 30.0)])
def test_the_trim_elevon_zeroes_the_pitching_moment_inside_its_limits(gv, alpha_deg, mach):
    a = np.deg2rad(alpha_deg)
    de = trim_elevon(gv, a, mach)
    lo, hi = gv.limits.delta_e
    assert lo < de < hi
    cm = gv.aero.coefficients(a, 0.0, mach, (0.0, 0.0, 0.0), (de, 0.0, 0.0))[4]
    assert abs(cm) < 1e-12  # brentq to 1e-14 rad on a moment slope of order 0.05 per rad


def test_an_untrimmable_condition_is_named():
    far_aft = generic_hypersonic_vehicle(x_cg_ft=130.0)  # far behind the centre of pressure
    with pytest.raises(ValueError, match=r"no elevon in \[-30, 30\] deg trims alpha = 20 deg"):
        trim_elevon(far_aft, np.deg2rad(20.0), 10.0)


@pytest.mark.parametrize(("alpha_deg", "mach"), [(3.5, 4.5), (12.25, 9.0), (21.7, 17.0),
                                                 (28.9, 27.0)])
def test_the_splined_coefficients_are_the_model_at_trim_between_nodes(gv, pm, alpha_deg, mach):
    """Off the nodes (half-way in alpha and Mach), C_L and C_D of the point mass against the
    6-DoF coefficients at the elevon trimmed there: the bicubic spline on 1 deg x ~25 % Mach
    nodes of smooth data is good to 1e-4 of C_L (the Mach dependence is C_p,max's, smooth)."""
    a = np.deg2rad(alpha_deg)
    de = trim_elevon(gv, a, mach)
    C = gv.aero.coefficients(a, 0.0, mach, (0.0, 0.0, 0.0), (de, 0.0, 0.0))
    lift, drag, _ = wind_axis_coefficients(C, a, 0.0)
    assert pm.C_L(a, mach) == pytest.approx(float(lift), abs=1e-4)
    assert pm.C_D(a, mach) == pytest.approx(float(drag), abs=1e-4)


def test_the_alpha_derivatives_are_the_splines(pm):
    a, m, h = np.deg2rad(14.2), 11.0, 1e-6
    for coef, slope in ((pm.C_L, pm.C_L_alpha), (pm.C_D, pm.C_D_alpha)):
        fd = (coef(a + h, m) - coef(a - h, m)) / (2 * h)
        assert slope(a, m) == pytest.approx(fd, rel=1e-7)
    assert pm.C_L_alpha(a, m) > 0 and pm.C_D_alpha(a, m) > 0


def test_physical_shape_of_the_trimmed_polar(pm):
    """Lift grows with alpha, drag is least near zero lift, and the best lift-to-drag ratio of
    the thin delta lies at small alpha (3.5 near 5-10 deg); beyond the table alpha is refused."""
    a = ALPHA_GRID
    for m in MACH_GRID:
        assert np.all(np.diff(pm.C_L(a, m)) > 0)
        ld = trimmed_lift_to_drag(pm, a[1:], m)
        assert 3.0 < ld.max() < 4.0 and 3.0 <= np.rad2deg(a[1:][np.argmax(ld)]) <= 10.0
    with pytest.raises(ValueError, match=r"alpha = \[31.\] deg outside the trimmed C_L table"):
        pm.C_L(np.deg2rad([31.0]), 10.0)


def test_the_point_mass_keeps_the_vehicle_data(gv, pm):
    assert (pm.mass, pm.reference_area, pm.Iyy) == (gv.mass, gv.reference_area, gv.Iyy)
    assert pm.weight / pm.reference_area == pytest.approx(58.5 * 47.880259, rel=1e-6)
    assert pm.C_m_alpha.value < 0 and pm.C_m_q.value < 0 and pm.C_m_delta_e.value < 0
    assert pm.C_m_alpha.contains(pm.C_m_alpha.value)


def test_sutton_graves_is_its_formula():
    q = SuttonGraves(nose_radius=0.5).heat_rate(1e-4, 6000.0, 0.3)
    assert q == pytest.approx(1.7415e-4 * np.sqrt(1e-4 / 0.5) * 6000.0**3, rel=1e-15)
