"""Vehicle data: conversions at the boundary, fits, validation."""

import numpy as np
import pytest

from hypergym import units
from hypergym.vehicles import (
    BettsHeating,
    PolynomialInAlphaDeg,
    UncertainParameter,
    replace_fields,
    shuttle_alpha_schedule,
    shuttle_orbiter,
)


def test_shuttle_si_values_match_betts_imperial():
    v = shuttle_orbiter()
    # weight 203,000 lb at g0 = 32.174 ft/s^2 -> 6309.4 slug
    assert v.mass / units.SLUG == pytest.approx(203_000 / 32.174, rel=1e-5)
    assert v.reference_area / units.FT**2 == pytest.approx(2690.0)
    assert v.Iyy / (units.SLUG * units.FT**2) == pytest.approx(8.2e6)


def test_betts_fits_in_degrees():
    v = shuttle_orbiter()
    a = 30.0
    assert v.C_L(np.deg2rad(a)) == pytest.approx(-0.20704 + 0.029244 * a)
    assert v.C_D(np.deg2rad(a)) == pytest.approx(0.07854 - 0.61592e-2 * a + 0.621408e-3 * a**2)


def test_slopes_are_derivatives():
    v = shuttle_orbiter()
    a = np.deg2rad(np.array([15.0, 40.0]))
    da = 1e-6
    for f, df in ((v.C_L, v.C_L_alpha), (v.C_D, v.C_D_alpha)):
        np.testing.assert_allclose(df(a), (f(a + da) - f(a - da)) / (2 * da), rtol=1e-7)


def test_polynomial_horner():
    p = PolynomialInAlphaDeg((1.0, 2.0, 3.0))
    a = np.deg2rad(2.0)
    assert p.value(a) == pytest.approx(1 + 4 + 12)
    assert p.d_alpha(a) == pytest.approx((2 + 12) * 180 / np.pi)


def test_heating_matches_imperial_formula():
    rho_e, v_e, a = 1e-7, 20_000.0, 40.0  # slug/ft^3, ft/s, deg
    q_a = 1.0672181 - 0.19213774e-1 * a + 0.21286289e-3 * a**2 - 0.10117249e-5 * a**3
    q_btu = 17700 * np.sqrt(rho_e) * (1e-4 * v_e) ** 3.07 * q_a
    q_si = BettsHeating().heat_rate(rho_e * units.SLUG / units.FT**3, v_e * units.FT,
                                    np.deg2rad(a))
    assert q_si / units.BTU_PER_FT2_S == pytest.approx(q_btu, rel=1e-12)


def test_alpha_schedule():
    assert np.rad2deg(shuttle_alpha_schedule(20.0)) == pytest.approx(40.0)
    assert np.rad2deg(shuttle_alpha_schedule(2.5)) == pytest.approx(15.0)
    assert 27.0 < np.rad2deg(shuttle_alpha_schedule(6.5)) < 30.0  # monotone between nodes
    assert np.rad2deg(shuttle_alpha_schedule(7.0)) == pytest.approx(30.0)


def test_pitch_derivatives_have_ranges_and_sources():
    v = shuttle_orbiter()
    for name in ("C_m_alpha", "C_m_q", "C_m_alpha_dot", "C_m_delta_e"):
        p = getattr(v, name)
        assert p.contains(p.value), name
        assert p.source
    assert v.C_m_alpha.value < 0  # statically stable near alpha = 40 deg


def test_override_keeps_range():
    v = shuttle_orbiter(C_m_q=-12.0)
    assert v.C_m_q.value == -12.0
    assert (v.C_m_q.low, v.C_m_q.high) == (-35.0, -1.0)


def test_derived_groups():
    v = shuttle_orbiter()
    assert v.sigma == pytest.approx(v.mass * v.reference_length**2 / v.Iyy)
    assert v.nu == pytest.approx((v.Ixx - v.Izz) / v.Iyy)


def test_unknown_field():
    with pytest.raises(ValueError, match="unknown vehicle field.*'wingspan'"):
        shuttle_orbiter(wingspan=3.0)


def test_negative_mass():
    with pytest.raises(ValueError, match="mass=-1"):
        shuttle_orbiter(mass=-1.0)


def test_triangle_inequality():
    v = shuttle_orbiter()
    with pytest.raises(ValueError, match="triangle inequality"):
        replace_fields(v, Ixx=v.Iyy + v.Izz + 1.0)


def test_uncertain_parameter_validation():
    with pytest.raises(ValueError, match="empty"):
        UncertainParameter(0.0, 1.0, -1.0, "x")
