"""The specification check's leakage: the other pair's first-order forcing of a pair."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from controllers.design.minor_circle import gms_schedule
from controllers.design.spec_deviation import SpecMeter, other_pair_forcing
from hypergym.models.minor_circle import minor_circle_ltv
from hypergym.trajectories.minor_circle import minor_circle_profile


@pytest.fixture(scope="module")
def lateral():
    """The r_bar = 0.5, eps = 1e-3 circle's order-0 lateral design and its closed loop."""
    ltv = minor_circle_ltv(minor_circle_profile(0.5, 1e-3))
    schedule = gms_schedule(ltv, "lat", order=0)
    t = np.linspace(ltv.t[0], ltv.t[0] + 28.0, 2801)
    d = schedule.design
    A, B = d.ltv.matrices(t, d.loop)
    Acl = np.asarray(A) - np.asarray(B)[:, :, d.inputs] @ d.reference_gains(t)
    return schedule, t, Acl


def test_forcing_is_the_amplitude_the_other_pair_leaks(lateral):
    # Start on the roll/spiral pair alone (the Dutch roll's amplitude zero) and integrate the
    # closed loop independently: once the Dutch roll's own transient has decayed, its whole
    # amplitude is the forced part, which the first-order formula must give.
    schedule, t, Acl = lateral
    fam, _, _ = SpecMeter(schedule)._basis(t)
    x0 = 2.0 * np.real(fam.right[0][:, 2])
    spline = CubicSpline(t, Acl, axis=0)
    sol = solve_ivp(lambda s, x: spline(s) @ x, (t[0], t[-1]), x0, t_eval=t,
                    method="DOP853", rtol=1e-10, atol=1e-14)
    z = fam.amplitudes(sol.y.T)
    assert abs(z[0, 0]) < 1e-12
    forced = other_pair_forcing(fam, z, 0)
    w = (t - t[0] >= 4.0) & (t - t[0] <= 26.0)
    ratio = np.abs(z[w, 0]) / forced[w]
    # What the first order leaves out: the Dutch roll's homogeneous part, which decays
    # relative to the forcing as exp(-(sigma_dr - sigma_rs)(t - t0)), and the next term of
    # the quasi-static expansion, |d/dt q| / (|q| |lambda_j - lambda_i|) with
    # q = C_ij / (lambda_j - lambda_i). Twice their largest values in the window bound the
    # error; the tolerance must stay well below the ratio's scale to mean anything.
    sigma = schedule.design.sigma(t)
    homogeneous = np.exp(-(sigma[w, 0] - sigma[w, 1]) * (t[w] - t[0])).max()
    gap = fam.eigenvalues[:, [2, 3]] - fam.eigenvalues[:, [0]]
    q = fam.couplings[:, 0, [2, 3]] / gap
    next_order = (np.abs(np.gradient(q, t, axis=0)) / (np.abs(q) * np.abs(gap)))[w].max()
    tol = 2.0 * (homogeneous + next_order)
    assert tol < 0.2
    assert np.max(np.abs(ratio - 1.0)) < tol


@dataclass
class _Constant:
    """An LTI plant in the LTV interface: the circle's lateral matrices at its start."""

    A: np.ndarray
    B: np.ndarray
    t: np.ndarray

    def matrices(self, t, block="lat"):
        tt = np.asarray(t, dtype=float)
        return (np.broadcast_to(self.A, (*tt.shape, 4, 4)).copy(),
                np.broadcast_to(self.B, (*tt.shape, 4, 2)).copy())


def test_no_leakage_in_the_lti_limit():
    # Frozen coefficients: the eigenvectors do not turn, so the coupling and the leakage are
    # exact zeros, and a pair started alone stays alone.
    ltv = minor_circle_ltv(minor_circle_profile(0.5, 1e-3))
    A, B = ltv.matrices(ltv.t[:1], "lat")
    plant = _Constant(A[0], B[0], np.linspace(0.0, 50.0, 11))
    schedule = gms_schedule(plant, "lat", order=0)
    t = np.linspace(0.0, 20.0, 401)
    fam, _, _ = SpecMeter(schedule)._basis(t)
    assert np.all(fam.couplings[:, :2, 2:] == 0.0)
    rng = np.random.default_rng(3)
    x = rng.normal(size=(t.size, 4))
    dev = SpecMeter(schedule)(t, x)
    assert set(dev.leakage) == set(dev.per_pair) == {"dutch_roll", "roll_spiral"}
    assert all(np.isfinite(dev.per_pair[n]) and dev.leakage[n] == 0.0 for n in dev.per_pair)


def test_leakage_is_undefined_where_the_deviation_is(lateral):
    # A pair that starts too small to measure has neither a deviation nor a leakage.
    schedule, t, _ = lateral
    fam, _, _ = SpecMeter(schedule)._basis(t)
    x = np.tile(2.0 * np.real(fam.right[0][:, 2]), (t.size, 1))
    dev = SpecMeter(schedule)(t, x)
    assert np.isnan(dev.per_pair["dutch_roll"]) and np.isnan(dev.leakage["dutch_roll"])
    assert np.isfinite(dev.leakage["roll_spiral"])


def test_interference_bound_is_the_envelope_of_own_plus_forced_part():
    from controllers.design.spec_deviation import interference_bound

    # own part on the envelope plus a forced part of relative size L: ratio in [1 - L, 1 + L]
    # (log1p against log: equal to rounding)
    assert interference_bound(0.5, 1.0) == pytest.approx(np.log(1.5), rel=1e-15)
    assert interference_bound(0.5, -1.0) == pytest.approx(-np.log(0.5), rel=1e-15)
    assert interference_bound(1.0, -1.0) == np.inf and interference_bound(2.0, -0.3) == np.inf
    assert interference_bound(2.0, 0.3) == pytest.approx(np.log(3.0), rel=1e-15)
    assert np.isnan(interference_bound(np.nan, 1.0)) and np.isnan(interference_bound(0.1, np.nan))


def test_interference_needs_every_pair_outside_the_band_within_its_bound():
    from controllers.design.spec_deviation import SpecDeviation

    def dev(per, leak, signed):
        return SpecDeviation(max(per.values()), per, np.zeros((1, 2)), np.zeros((1, 2)),
                             np.ones(2), leak, signed)

    band = np.log(1.25)
    inside = dev({"a": 0.1, "b": 0.2}, {"a": 0.9, "b": 0.9}, {"a": -0.1, "b": 0.2})
    assert inside.interference(band) is None  # nothing to explain
    # a dip of 0.5 needs a leakage of at least 1 - e^-0.5 = 0.39; a rise of 0.5, e^0.5 - 1
    dip = dev({"a": 0.5, "b": 0.1}, {"a": 0.40, "b": 0.0}, {"a": -0.5, "b": 0.1})
    assert dip.interference(band) is True
    rise = dev({"a": 0.5, "b": 0.1}, {"a": 0.40, "b": 0.0}, {"a": 0.5, "b": 0.1})
    assert rise.interference(band) is False
    both = dev({"a": 0.5, "b": 0.3}, {"a": 0.40, "b": 0.01}, {"a": -0.5, "b": -0.3})
    assert both.interference(band) is False  # b is outside the band and not explained


def test_signed_extreme_is_the_deviation_with_its_sign(lateral):
    # the meter's signed value is the largest |ln(achieved/specified)| with its sign, and the
    # deviation is its magnitude, bit for bit
    schedule, t, _ = lateral
    rng = np.random.default_rng(11)
    x = rng.normal(size=(t.size, 4)) * [1.0, 0.01, 0.01, 0.01]
    d = SpecMeter(schedule)(t, x)
    for name, v in d.per_pair.items():
        if np.isfinite(v):
            assert abs(d.signed[name]) == v
