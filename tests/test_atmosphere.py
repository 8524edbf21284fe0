"""The atmosphere models against the 1976 standard's printed tables and exact identities."""

import numpy as np
import pytest

from hypergym import units
from hypergym.atmosphere import USSA1976, ExponentialAtmosphere, betts_exponential, ussa1976

# U.S. Standard Atmosphere 1976 (NOAA-S/T 76-1562), geometric altitude tables:
# z (m), T (K), p (Pa), rho (kg/m^3), a (m/s; defined below 86 km only).
PUBLISHED = [
    (0.0, 288.150, 1.01325e5, 1.2250, 340.29),
    (11_000.0, 216.774, 2.2700e4, 3.6480e-1, 295.15),
    (20_000.0, 216.650, 5.5293e3, 8.8910e-2, 295.07),
    (50_000.0, 270.650, 7.9779e1, 1.0269e-3, 329.80),
    (86_000.0, 186.87, 3.7338e-1, 6.958e-6, 274.10),
]
# Above 86 km the standard integrates species number densities; the ussa1976 package's
# integration departs from the printed table by up to ~1.3 % in p and ~0.8 % in rho at 120 km
# and ~2.5 % / 1.6 % at 150 km (measured against these values), so the upper levels are held
# to 3 %.
PUBLISHED_UPPER = [
    (120_000.0, 360.00, 2.5381e-3, 2.222e-8),
    (150_000.0, 634.39, 4.5422e-4, 2.076e-9),
]


@pytest.mark.parametrize(("z", "T", "p", "rho", "a"), PUBLISHED)
def test_ussa1976_matches_printed_table_below_86km(z, T, p, rho, a):
    atm = ussa1976()
    # The table prints 5 significant figures: 1e-4 relative covers rounding; the
    # temperature at 86 km is the kinetic one (186.87 K) while the package returns the
    # molecular-scale temperature (186.946 K), 4e-4 apart.
    assert atm.density(z) == pytest.approx(rho, rel=1e-4)
    assert atm.pressure(z) == pytest.approx(p, rel=1e-4)
    assert atm.temperature(z) == pytest.approx(T, rel=5e-4)
    assert atm.speed_of_sound(z) == pytest.approx(a, rel=1e-4)


@pytest.mark.parametrize(("z", "T", "p", "rho"), PUBLISHED_UPPER)
def test_ussa1976_upper_atmosphere(z, T, p, rho):
    atm = ussa1976()
    assert atm.temperature(z) == pytest.approx(T, rel=1e-4)
    assert atm.pressure(z) == pytest.approx(p, rel=0.03)
    assert atm.density(z) == pytest.approx(rho, rel=0.03)


def test_interpolation_matches_package_between_nodes():
    import ussa1976 as pkg

    atm = ussa1976()
    z = np.linspace(123.0, 149_877.0, 157)  # off the 25 m table nodes
    ref = pkg.compute(z=z, variables=["rho", "p"])
    assert np.max(np.abs(atm.density(z) / ref["rho"].values - 1)) < 1e-5
    assert np.max(np.abs(atm.pressure(z) / ref["p"].values - 1)) < 1e-5


def test_density_gradient_is_derivative():
    atm = ussa1976()
    z = np.array([5e3, 30e3, 60e3, 100e3])
    dz = 1.0
    fd = (atm.density(z + dz) - atm.density(z - dz)) / (2 * dz)
    np.testing.assert_allclose(atm.density_gradient(z), fd, rtol=1e-5)


def test_vectorised_shapes():
    atm = ussa1976()
    z = np.linspace(0, 120e3, 12).reshape(3, 4)
    assert atm.density(z).shape == (3, 4)
    assert np.ndim(atm.density(1000.0)) == 0


def test_exponential_is_betts():
    atm = betts_exponential()
    assert atm.rho0 == pytest.approx(0.002378 * units.SLUG / units.FT**3)
    h = units.ft_to_m(23_800.0)
    assert atm.density(h) == pytest.approx(atm.rho0 / np.e, rel=1e-14)
    assert atm.density_gradient(h) == pytest.approx(-atm.density(h) / h, rel=1e-14)
    # isothermal hydrostatics: dp/dh = -rho g0
    z = np.array([1e3, 5e4])
    fd = (atm.pressure(z + 1) - atm.pressure(z - 1)) / 2
    np.testing.assert_allclose(fd, -atm.density(z) * units.G0, rtol=1e-6)


@pytest.mark.parametrize("bad", [-1.0, 400_001.0, np.nan])
def test_exponential_out_of_range(bad):
    with pytest.raises(ValueError, match="altitude"):
        ExponentialAtmosphere().density(bad)


@pytest.mark.parametrize("bad", [-0.5, 300_000.5])
def test_ussa_out_of_range_names_value_and_range(bad):
    with pytest.raises(ValueError, match=r"outside the USSA1976 range \[0, 300000\]"):
        ussa1976().density(np.array([1000.0, bad]))


def test_bad_construction():
    with pytest.raises(ValueError, match="h_max"):
        USSA1976(h_max=50_000.0)
    with pytest.raises(ValueError, match="rho0"):
        ExponentialAtmosphere(rho0=-1.0)
