"""hypergym.models.entry_6dof: the generic vehicle's entry as a 6-DoF nominal, and its LTV
models, checked against the 6-DoF model itself."""

import numpy as np
import pytest

from hypergym.models.entry_6dof import Q_MIN, entry_ltv, entry_nominal
from hypergym.models.minor_circle import linearisation_check
from hypergym.trajectories import generic_entry
from hypergym.vehicles.trimmed import trim_elevon


@pytest.fixture(scope="module")
def entry():
    return generic_entry(rtol=1e-9)


@pytest.fixture(scope="module")
def nominal(entry):
    return entry_nominal(entry, n_points=401)


@pytest.fixture(scope="module")
def ltv(nominal):
    return entry_ltv(nominal)


def test_the_nominal_starts_after_the_jet_phase_and_flies_the_profile(entry, nominal):
    q = np.asarray(entry.interpolate("dynamic_pressure", t=nominal.t))
    assert q[0] >= Q_MIN and q[0] < 1.2 * Q_MIN and q.min() >= Q_MIN
    y = nominal.local
    np.testing.assert_allclose(y[:, 0], entry.interpolate("velocity", t=nominal.t), rtol=1e-12)
    np.testing.assert_allclose(y[:, 1], entry.interpolate("alpha", t=nominal.t), atol=1e-12)
    assert np.abs(y[:, 4]).max() < 1e-12  # no sideslip
    bank = np.asarray(entry.interpolate("bank", t=nominal.t))
    banked = np.abs(bank) > np.deg2rad(10.0)
    assert np.all(np.sign(y[banked, 7]) == np.sign(bank[banked]))  # roll attitude follows bank
    assert np.sign(bank).min() < 0 < np.sign(bank).max()  # the reversals are in it


def test_the_controls_give_the_nominal_angular_acceleration_within_limits(nominal):
    assert nominal.moment_residual.max() < 1e-9  # rad/s^2
    lim = nominal.vehicle.limits
    de, da, dr = nominal.control[:, 1:].T
    assert np.all((lim.delta_e[0] < de) & (de < lim.delta_e[1]))
    assert np.all((lim.delta_a[0] < da) & (da < lim.delta_a[1]))
    assert np.all((lim.delta_r[0] < dr) & (dr < lim.delta_r[1]))
    assert np.all(nominal.control[:, 0] == 0.0)  # no thrust
    # in the steady glide the elevon is the pitch trim, up to the rate terms (< 0.3 deg)
    k = int(np.argmin(np.abs(nominal.t - 500.0)))
    y = nominal.local[k]
    mach = float(nominal.profile.interpolate("mach", t=nominal.t[k]))
    assert de[k] == pytest.approx(trim_elevon(nominal.vehicle, y[1], mach), abs=np.deg2rad(0.3))


def test_the_lateral_modes_along_the_entry(ltv):
    """A lightly damped Dutch roll (0.2-2 rad/s) at every point, none unstable."""
    ev = np.linalg.eigvals(ltv.A_lat)
    dutch = np.abs(ev.imag).max(axis=1)
    assert np.all((0.2 < dutch) & (dutch < 2.0))
    assert ev.real.max() < 1e-3  # 1/s: neutral at most (the spiral near zero)


def test_the_linear_model_is_the_6dof_model_to_first_order(nominal, ltv):
    """Two perturbation sizes from t ~ 520 s: the linear model's error against the nonlinear
    difference shrinks in proportion to the size (slope 1), laterally as well."""
    chk = linearisation_check(nominal, start_index=100, duration=1.0, dt=0.005,
                              sizes=(1e-3, 1e-4), ltv=ltv)
    assert chk.order == pytest.approx(1.0, abs=0.05)
    assert chk.relative_error[0] < 0.02 and chk.relative_error_lat[0] < 0.02
    assert chk.profile_model_error[0] < 0.02  # the splined model on the nominal's grid


def test_blocks_and_bad_input(entry, ltv):
    A, B = ltv.matrices(ltv.t[[3, 7]], "lat")
    np.testing.assert_allclose(A, ltv.A_lat[[3, 7]], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(B, ltv.B_lat[[3, 7]], rtol=1e-12, atol=1e-15)
    assert ltv.matrices(ltv.t[5], "long")[1].shape == (4, 1)
    with pytest.raises(ValueError, match="block='roll' must be one of"):
        ltv.matrices(ltv.t[5], "roll")
    with pytest.raises(ValueError, match="times must be finite and within"):
        ltv.matrices(ltv.t[0] - 10.0)
    with pytest.raises(ValueError, match="never reaches q_min=1000000.0 Pa"):
        entry_nominal(entry, q_min=1e6)
    with pytest.raises(ValueError, match="n_points=3 must be at least 4"):
        entry_nominal(entry, n_points=3)
    with pytest.raises(ValueError, match="pass the nominal's LTV model as ltv="):
        linearisation_check(ltv.nominal)


def test_a_time_compressed_nominal_is_the_same_model_passed_faster(nominal, ltv):
    """Compressed tenfold about the profile's start: the same samples at mapped times, the
    same A and B at each (the model is pointwise in the states), the profile compressed
    alike; 1 returns the nominal; the nonlinear env refuses it by its factor."""
    import gymnasium as gym

    import hypergym  # noqa: F401

    fast = nominal.time_compressed(10.0)
    t0 = nominal.profile.t[0]
    np.testing.assert_allclose(fast.t - t0, (nominal.t - t0) / 10.0, rtol=1e-15)
    assert fast.time_compression == 10.0 and nominal.time_compression == 1.0
    assert nominal.time_compressed(1.0) is nominal
    fast_ltv = entry_ltv(fast)
    np.testing.assert_array_equal(fast_ltv.A, ltv.A)
    np.testing.assert_array_equal(fast_ltv.B, ltv.B)
    mach = np.asarray(nominal.profile.interpolate("mach", t=nominal.t[50]))
    np.testing.assert_allclose(fast.profile.interpolate("mach", t=fast.t[50]), mach,
                               rtol=1e-12)
    with pytest.raises(ValueError, match="time-compressed by 10"):
        gym.make("hypergym/ReentryLateral-v0", profile=fast, fidelity="nonlinear")
