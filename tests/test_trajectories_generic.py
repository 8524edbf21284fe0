"""The generic vehicle's entry: it ends where it should, it can be trimmed all along, its
energy balances, and its bank reversals are smooth and where they were asked for."""

import numpy as np
import pytest
from scipy.integrate import simpson

from hypergym.trajectories.entry import GENERIC_ALPHA_SCHEDULE, QEGGuidance, generic_entry
from hypergym.vehicles import generic_hypersonic_vehicle
from hypergym.vehicles.trimmed import trim_elevon

REVERSALS = (5_000.0, 3_000.0)


@pytest.fixture(scope="module")
def entry():
    return generic_entry(reversals=REVERSALS)


def test_it_ends_at_mach_5_in_a_glide(entry):
    s = entry.summary()
    assert s["final_mach"] == pytest.approx(5.0, abs=1e-9)
    assert 600.0 < s["time_of_flight_s"] < 3000.0
    assert s["peak_load_factor"] < 2.5
    glide = entry.t > 300.0  # after the pull-out from the entry interface
    assert np.abs(np.rad2deg(entry.flight_path_angle[glide])).max() < 2.0
    assert np.all(np.diff(entry.xi) > 0)


def test_the_energy_balances(entry):
    """Lift does no work: E(t_f) - E(0) = -int (D/m) v dt (as for the Shuttle entry)."""
    work = -simpson(entry.drag_acceleration * entry.velocity, x=entry.t)
    assert work == pytest.approx(entry.energy[-1] - entry.energy[0], rel=1e-6)


def test_every_point_is_trimmable_on_its_schedule(entry):
    gv = generic_hypersonic_vehicle()
    lo, hi = gv.limits.delta_e
    alphas = np.rad2deg(entry.alpha)
    assert alphas.min() >= GENERIC_ALPHA_SCHEDULE[0][1] - 1e-9
    assert alphas.max() <= GENERIC_ALPHA_SCHEDULE[-1][1] + 1e-9
    for k in np.linspace(0, len(entry.t) - 1, 40).astype(int):
        assert lo < trim_elevon(gv, float(entry.alpha[k]), float(entry.mach[k])) < hi


def test_the_bank_reverses_at_the_asked_speeds_through_wings_level(entry):
    v, bank = entry.velocity, np.rad2deg(entry.bank)
    w = 300.0  # the default reversal width
    before = v > REVERSALS[0] + w / 2
    between = (v < REVERSALS[0] - w / 2) & (v > REVERSALS[1] + w / 2)
    after = v < REVERSALS[1] - w / 2
    assert np.all(bank[before] <= 0) and np.all(bank[between] >= 0) and np.all(bank[after] <= 0)
    assert bank[between].max() > 20 and bank[after].min() < -20  # real banks, not wings level
    # smooth: the largest change over one sample (0.4 s) is a roll rate of at most ~15 deg/s
    dt = np.diff(entry.t)
    rate = np.abs(np.diff(bank)) / dt
    assert rate[entry.t[1:] > 300.0].max() < 15.0


def test_without_reversals_the_bank_keeps_its_side():
    g = QEGGuidance(None, None, None)  # type: ignore[arg-type]
    assert g.reversals == () and g.bank_sign(7000.0) == -1.0
    g2 = QEGGuidance(None, None, None, reversals=(4000.0,), reversal_width=200.0)  # type: ignore[arg-type]
    assert g2.bank_sign(4101.0) == -1.0 and g2.bank_sign(3899.0) == 1.0
    assert g2.bank_sign(4000.0) == pytest.approx(0.0, abs=1e-15)


@pytest.mark.parametrize(("reversals", "width"), [((3000.0, 5000.0), 300.0),
                                                  ((5000.0, 4800.0), 300.0),
                                                  ((-1.0,), 300.0), ((float("nan"),), 300.0),
                                                  ((4000.0,), 0.0), ((4000.0,), float("inf"))])
def test_bad_reversals_are_named(reversals, width):
    with pytest.raises(ValueError, match="reversal"):
        QEGGuidance(None, None, None, reversals=reversals,  # type: ignore[arg-type]
                    reversal_width=width)
