"""GMS of the generic entry's lateral-directional modes (controllers.gms on the LTV model of
hypergym.models.entry_6dof): the turning points are where the frozen roots change kind, and
a Dutch roll upset is the numerical solution to the first-order error."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from controllers.gms import solve_linear
from hypergym.models.entry_6dof import entry_ltv, entry_nominal
from hypergym.trajectories import generic_entry


@pytest.fixture(scope="module")
def ltv():
    return entry_ltv(entry_nominal(generic_entry(rtol=1e-9), n_points=801))


def test_the_turning_points_are_where_the_roll_spiral_roots_change_kind(ltv):
    """Independent of the GMS tracking: the frozen roots with the two smallest imaginary
    parts (the roll and spiral) are complex or real; each change of kind between grid points
    is one turning point of the roll/spiral clocks, within a grid cell."""
    t = ltv.t
    sol = solve_linear(t, A=ltv.A_lat, x0=np.array([np.deg2rad(1.0), 0.0, 0.0, 0.0]),
                       system="lateral")
    ev = np.linalg.eigvals(ltv.A_lat)
    small = np.sort(np.abs(ev.imag), axis=1)[:, :2]
    dutch = np.sort(np.abs(ev.imag), axis=1)[:, 2:]
    assert np.all(dutch > 0.2)  # the Dutch roll stays oscillatory: it has no turning point
    complex_pair = small.max(axis=1) > 1e-9
    changes = t[1:][complex_pair[1:] != complex_pair[:-1]]
    found = np.array([tp.time for tp in sol.turning_points])
    assert len(found) == len(changes) >= 2
    cell = float(np.max(np.diff(t)))
    assert np.all(np.abs(found - changes) <= cell)
    assert all(set(tp.modes) <= {"roll", "spiral", "roll-spiral"} for tp in sol.turning_points)


def test_a_dutch_roll_upset_is_the_numerical_solution_to_first_order(ltv):
    """1 deg of sideslip in the frozen Dutch roll mode at 1,300 s, to Mach 5 (about 58
    cycles): GMS-total (with the slow factor) within 3e-3 of solve_ivp on the splined model in
    every state, relative to its largest value; GMS-fast (frozen amplitude) several times
    worse. The slowness is about 1e-3, so a first-order error of that size is expected."""
    sel = ltv.t >= 1300.0
    tg, A = ltv.t[sel], ltv.A_lat[sel]
    w, V = np.linalg.eig(A[0])
    j = int(np.argmax(np.abs(w.imag)))
    x0 = 2.0 * (V[:, j] / V[0, j] * np.deg2rad(1.0)).real
    sol = solve_linear(tg, A=A, x0=x0, system="lateral")
    dr = [i for i, label in enumerate(sol.labels) if label == "dutch roll"]
    assert len(dr) == 2 and sol.valid_clocks[:, dr].all()
    assert np.nanmax(sol.slowness[:, dr]) < 3e-3
    ref = solve_ivp(lambda tt, x: ltv.matrices(tt, "lat")[0] @ x, (tg[0], tg[-1]), x0,
                    t_eval=tg, rtol=1e-11, atol=1e-15, method="DOP853")
    scale = np.abs(ref.y.T).max(axis=0)
    total = np.nansum(sol.contributions[:, dr], axis=1).real
    fast = np.nansum(sol.fast_contributions[:, dr], axis=1).real
    e_total = np.abs(total - ref.y.T).max(axis=0) / scale
    e_fast = np.abs(fast - ref.y.T).max(axis=0) / scale
    assert e_total.max() < 3e-3
    assert np.all(e_fast > 1.5 * e_total)


def test_the_dutch_roll_decays_where_its_frozen_root_is_unstable(ltv):
    """At the start of the nominal the frozen Dutch roll root has a positive real part, yet
    its sideslip amplitude decays (the dynamic pressure rises fast there, and the amplitude
    with it falls): GMS's growth rate (modal_growth) is negative, and so is the slope of
    log |beta| through the numerical solution's peaks over the first 40 s (measured: -0.01578
    against -0.01574 1/s); the test allows 5 %."""
    from scipy.signal import find_peaks

    from controllers.gms import modal_growth

    sel = ltv.t <= ltv.t[0] + 40.0
    tg, A = ltv.t[sel], ltv.A_lat[sel]
    w, V = np.linalg.eig(A[0])
    j = int(np.argmax(np.abs(w.imag)))
    assert w[j].real > 0  # frozen: unstable
    x0 = 2.0 * (V[:, j] / V[0, j] * np.deg2rad(1.0)).real
    sol = solve_linear(tg, A=A, x0=x0, system="lateral")
    dr = [i for i, label in enumerate(sol.labels) if label == "dutch roll"]
    g = modal_growth(tg, sol.contributions, output=0)[:, dr[0]]
    assert np.nanmax(g[1:-1]) < 0
    dense = np.linspace(tg[0], tg[-1], 8001)
    ref = solve_ivp(lambda tt, x: ltv.matrices(tt, "lat")[0] @ x, (tg[0], tg[-1]), x0,
                    t_eval=dense, rtol=1e-11, atol=1e-15, method="DOP853")
    peaks, _ = find_peaks(np.abs(ref.y[0]))
    slope = np.polyfit(dense[peaks], np.log(np.abs(ref.y[0][peaks])), 1)[0]
    assert slope < 0
    assert slope == pytest.approx(float(np.mean(g[1:-1])), rel=0.05)
