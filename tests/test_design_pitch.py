"""Pitch-loop designs: reference answers (LTI pole placement, python-control gain
scheduling), the GMS envelope prediction against simulation, and frozen vs GMS under fast
variation."""

import control
import gymnasium as gym
import numpy as np
import pytest

import hypergym  # noqa: F401
from controllers.design.pitch import (
    PitchSpec,
    frozen_schedule,
    gms_schedule,
    predicted_envelope,
    simulate_pitch_loop,
)
from hypergym.models import PitchModel, reentry_pitch
from hypergym.trajectories import shuttle_entry


def _model(t, Z, Ma, Mq, Md):
    n = t.size
    nan = np.full(n, np.nan)
    return PitchModel(profile=None, xi=t, t=t, omega1=nan, omega0=nan, f=nan, b=nan,  # type: ignore[arg-type]
                      delta=nan, sigma=1.0, nu=0.0, Z=Z * np.ones(n), M_alpha=Ma * np.ones(n),
                      M_q=Mq * np.ones(n), M_delta=Md * np.ones(n))


def _varying(eps):
    t = np.linspace(0.0, 1.0 / eps, 4001)
    s = eps * t
    return PitchModel(profile=None, xi=t, t=t, omega1=t * np.nan, omega0=t * np.nan,  # type: ignore[arg-type]
                      f=t * np.nan, b=t * np.nan, delta=t * np.nan, sigma=1.0, nu=0.0,
                      Z=0.05 + 0.1 * s, M_alpha=-(0.2 + 1.8 * s**2), M_q=-(0.02 + 0.1 * s),
                      M_delta=-(0.2 + 1.5 * s))


SPEC = PitchSpec(zeta=0.7, kappa=1.5, omega_min=0.01)


def test_lti_designs_equal_pole_placement():
    m = _model(np.linspace(0, 100, 101), 0.1, -0.8, -0.05, -0.6)
    A, B = m.A(0.0), m.B(0.0)
    wn = SPEC.omega_n(m, 0.0)
    target = np.roots([1, 2 * SPEC.zeta * wn, wn**2])
    K_ref = control.place(A, B, target)
    for sched in (frozen_schedule(m, SPEC, 5), gms_schedule(m, SPEC, 0), gms_schedule(m, SPEC, 1)):
        assert sched(np.array([0.0, 50.0])).shape == (2, 1, 2)  # (t, m, n)
        np.testing.assert_allclose(sched(np.array([0.0, 50.0]))[:, 0], np.vstack([K_ref, K_ref]),
                                   rtol=1e-10, err_msg=sched.name)


def test_frozen_poles_at_design_points():
    m = _varying(0.01)
    sched = frozen_schedule(m, SPEC, 6)
    for ti, K in zip(sched.info["points"], sched.info["point_gains"], strict=True):
        poles = np.sort_complex(np.linalg.eigvals(m.A(ti) - m.B(ti) @ K[None, :]))
        wn = SPEC.omega_n(m, ti)
        target = np.sort_complex(np.roots([1, 2 * SPEC.zeta * wn, wn**2]))
        np.testing.assert_allclose(poles, target, rtol=1e-9)


def test_frozen_linear_interpolation_equals_python_control_gainsched():
    m = _varying(0.01)
    sched = frozen_schedule(m, SPEC, 5, interpolation="linear")
    pts, gains = sched.info["points"], sched.info["point_gains"]
    sys = control.ss(m.A(0.0), m.B(0.0), np.eye(2), np.zeros((2, 1)))
    # python-control schedules on controller inputs: use xd[0] = t and feed x + xd, so
    # that its law u = ud - K(mu) (x - xd) is -K(t) x
    ctrl, _ = control.create_statefbk_iosystem(
        sys, (gains[:, None, :], pts[:, None]), gainsched_indices=[0],
        gainsched_method="linear")
    x = np.array([0.3, -0.1])
    for t in (pts[0], 0.37 * pts[-1], pts[-1]):
        xd = np.array([t, 0.0])
        u_pc = ctrl.output(0.0, [], np.concatenate([xd, [0.0], x + xd]))
        np.testing.assert_allclose(u_pc, -sched(t) @ x, rtol=1e-12)


def test_gms_envelope_prediction_matches_simulation():
    """GMS closed-loop analysis of each design against the simulated envelope."""
    m = _varying(0.02)
    for sched in (gms_schedule(m, SPEC, 1), frozen_schedule(m, SPEC, 8)):
        t, x, _ = simulate_pitch_loop(m, sched, [0.01, 0.0], dt=0.01)
        pred = predicted_envelope(sched, t)
        peaks = np.nonzero((np.abs(x[1:-1, 0]) > np.abs(x[:-2, 0]))
                           & (np.abs(x[1:-1, 0]) >= np.abs(x[2:, 0])))[0] + 1
        ratio = np.abs(x[peaks, 0]) / pred[peaks]
        ratio = ratio[pred[peaks] > 1e-8]
        # the peaks of |alpha| sit within a fraction of a cycle of the envelope's tangency;
        # the first-order envelope is good to O(eps) = a few per cent here
        assert np.ptp(np.log(ratio)) < 0.1, sched.name


def _peak_log_spread(t, a, reference):
    peaks = np.nonzero((np.abs(a[1:-1]) > np.abs(a[:-2])) & (np.abs(a[1:-1]) >= np.abs(a[2:])))[0]
    peaks += 1
    keep = reference[peaks] > 1e-6
    return float(np.ptp(np.log(np.abs(a[peaks][keep]) / reference[peaks][keep])))


def test_gms_holds_the_specified_decay_where_frozen_does_not():
    """Simulated peaks of |alpha| against the specified envelope exp(-int sigma dt)."""
    m = _varying(0.05)
    spread = {}
    for sched in (gms_schedule(m, SPEC, 1), gms_schedule(m, SPEC, 0),
                  frozen_schedule(m, SPEC, 16)):
        t, x, _ = simulate_pitch_loop(m, sched, [0.01, 0.0], dt=0.005)
        sig = SPEC.sigma(m, t)
        spec_env = np.exp(-np.concatenate([[0.0], np.cumsum(np.diff(t) * sig[:-1])]))
        spread[sched.name] = _peak_log_spread(t, x[:, 0], spec_env)
    # a constant ratio (spread 0) means the specified decay is met; the peaks' offset from
    # the envelope's tangency costs a few per cent
    assert spread["gms-order1"] < 0.05
    assert spread["gms-order0"] > 4 * spread["gms-order1"]
    assert spread["frozen-16-linear"] > 4 * spread["gms-order1"]


def test_bad_specs():
    with pytest.raises(ValueError, match="zeta"):
        PitchSpec(zeta=1.2)
    m = _varying(0.01)
    with pytest.raises(ValueError, match="n_points"):
        frozen_schedule(m, SPEC, 0)
    with pytest.raises(ValueError, match="interpolation='spline'"):
        frozen_schedule(m, SPEC, 4, interpolation="spline")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="cubic interpolation needs n_points >= 4, got 3"):
        frozen_schedule(m, SPEC, 3, interpolation="cubic")
    with pytest.raises(ValueError, match="order"):
        gms_schedule(m, SPEC, 2)  # type: ignore[arg-type]


def test_schedule_warnings_are_a_field_as_for_the_minor_circle():
    from controllers.compare.runner import design_notes
    from controllers.policies import ScheduledFeedback

    # the 100x compressed entry: the first-order correction is not valid on part of it
    m = reentry_pitch(shuttle_entry()).time_compressed(100.0)
    s = gms_schedule(m, order=1)
    assert s.warnings and "first-order correction not valid" in s.warnings[0]
    assert "warnings" not in s.info and s.assumptions == ()
    env = gym.make("hypergym/ReentryPitch-v0", disable_env_checker=True)  # for its scaling
    notes = design_notes(ScheduledFeedback(s, env))
    assert notes == {"warnings": list(s.warnings)}
    # at the real speed the correction fails only at a kink of the nominal (0.6 %)
    real = gms_schedule(reentry_pitch(shuttle_entry()), order=1)
    assert real.info["first_order_fraction"] > s.info["first_order_fraction"]
    assert "0.6 %" in real.warnings[0]
