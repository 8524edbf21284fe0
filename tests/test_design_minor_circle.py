"""Tests of controllers.design.minor_circle (GMS- and frozen-scheduled loop designs)."""

from dataclasses import dataclass

import control
import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid, solve_ivp

from controllers.design.minor_circle import (
    FIXED_POINT_TOL,
    ModeSpec,
    frozen_schedule,
    gms_schedule,
)
from controllers.design.spec_deviation import spec_deviation
from controllers.gms.modal import modal_family
from hypergym.models.minor_circle import minor_circle_ltv
from hypergym.trajectories import minor_circle_profile

BAND = np.log(1.25)
INPUTS = {"long": [1], "lat": [0, 1]}


@pytest.fixture(scope="module")
def ltv3():
    return minor_circle_ltv(minor_circle_profile(0.5, 1e-3))


@pytest.fixture(scope="module")
def ltv3_great():
    return minor_circle_ltv(minor_circle_profile(1.0, 1e-3))


@pytest.fixture(scope="module")
def ltv2():
    return minor_circle_ltv(minor_circle_profile(0.5, 1e-2))


@dataclass
class ConstantLTV:
    """An LTI plant in the LTVLike interface (the r_bar 0.5 matrices at t = 0)."""

    A: dict
    B: dict
    t: np.ndarray

    def matrices(self, t, block="long"):
        tt = np.asarray(t, dtype=float)
        return (np.broadcast_to(self.A[block], (*tt.shape, 4, 4)).copy(),
                np.broadcast_to(self.B[block], (*tt.shape, 4, 2)).copy())


def _closed_loop_eigs(ltv, loop, K, t):
    A, B = ltv.matrices(t, loop)
    return np.linalg.eigvals(A - B[:, :, INPUTS[loop]] @ K)


def _slow_coeffs(lam):
    """Sum and product of the two smallest-modulus eigenvalues (continuous through a
    turning point, where the roots themselves are ill-conditioned)."""
    lam = np.take_along_axis(lam, np.argsort(np.abs(lam), axis=-1), axis=-1)[..., :2]
    return np.stack([lam.sum(-1).real, lam.prod(-1).real], -1)


@pytest.mark.parametrize("loop", ["long", "lat"])
def test_frozen_poles_equal_targets(ltv3, loop):
    s0 = gms_schedule(ltv3, loop, order=0)
    t = np.linspace(0.0, ltv3.t[-1], 23)  # through cos(phi) = 0 near 46 s for "long"
    ev = _closed_loop_eigs(ltv3, loop, s0(t), t)
    tg = s0.design.targets(t)
    order = np.argsort(-np.abs(ev), axis=1)
    ev_fast = np.sort_complex(np.take_along_axis(ev, order[:, :2], axis=1))
    # the fast pair at the specification; the gain spline between fine-grid points adds O(h^4)
    assert np.max(np.abs(ev_fast - np.sort_complex(tg[:, :2])) / np.abs(tg[:, :2])) < 1e-8
    A, _ = ltv3.matrices(t, loop)
    if loop == "long":
        # the phugoid stays at the open-loop eigenvalues (an independent eigvals of A)
        assert s0.info["slow"] == "open" and np.all(np.isnan(s0.design.sigma(t)[:, 1]))
        ref = _slow_coeffs(np.linalg.eigvals(A))
    else:
        # the roll/spiral pair at the specification, from an independent eigvals of A: damping
        # zeta, frequency hypot(open slow, slow_floor x open fast) (ModeSpec.frequencies)
        spec = ModeSpec()
        lam = np.linalg.eigvals(A)
        lam = np.take_along_axis(lam, np.argsort(np.abs(lam), axis=1), axis=1)
        om_slow = np.sqrt(np.abs((lam[:, 0] * lam[:, 1]).real))
        om_fast = np.sqrt(np.abs((lam[:, 2] * lam[:, 3]).real))
        w = np.hypot(om_slow, spec.slow_floor * om_fast)
        ref = np.stack([-2.0 * spec.zeta * w, w**2], axis=-1)
    got = _slow_coeffs(ev)
    assert np.all(np.abs(got - ref) < 1e-6 * np.abs(ref))
    assert np.allclose(_slow_coeffs(tg), ref, rtol=1e-10)
    # the first-order design places its shifted poles exactly on the fine grid
    s1 = gms_schedule(ltv3, loop, order=1)
    d = s1.design
    ev1 = np.linalg.eigvals(d.A - d.B[:, :, INPUTS[loop]] @ s1.K)
    pp = s1.info["placed_poles"]
    o1 = np.argsort(-np.abs(ev1), axis=1)[:, :2]
    assert np.max(np.abs(np.sort_complex(np.take_along_axis(ev1, o1, axis=1))
                         - np.sort_complex(pp[:, :2])) / np.abs(pp[:, :2])) < 1e-8
    # the fixed point converged: predicted envelope rate equals -sigma where the
    # validity ratio is well below r_max (the open phugoid has no specified rate: NaN)
    assert s1.info["fixed_point_residual"] < FIXED_POINT_TOL
    small = s1.info["validity"] < 0.1
    assert np.all(small[:, 0]) and np.isnan(s1.info["predicted_rate"][:, 1]).all() == (
        loop == "long")
    assert np.allclose(s1.info["predicted_rate"][small], -s1.design.sigma(d.t)[small], rtol=1e-2)


@pytest.mark.parametrize("loop", ["long", "lat"])
def test_lti_plant_all_designs_equal_plain_state_feedback(ltv3, loop):
    A, B = ltv3.matrices(np.array([0.0]), loop)
    plant = ConstantLTV({loop: A[0]}, {loop: B[0]}, np.linspace(0.0, 50.0, 11))
    g0 = gms_schedule(plant, loop, order=0)
    g1 = gms_schedule(plant, loop, order=1)
    fr = frozen_schedule(plant, loop, n_points=5)
    t = np.linspace(0.0, 50.0, 7)
    poles = g0.design.targets(t[:1])[0]
    if loop == "long":
        # the short period at the targets, the phugoid kept at the open-loop eigenvalues
        lam = np.linalg.eigvals(A[0])
        lam = lam[np.argsort(-np.abs(lam))]
        assert np.allclose(poles[2:], np.sort_complex(lam[2:])[::-1], rtol=1e-10)
        ref = np.asarray(control.acker(A[0], B[0][:, [1]], poles))[None]
        ref2 = np.asarray(control.place(A[0], B[0][:, [1]], poles))[None]
        assert np.allclose(ref, ref2, rtol=1e-6)
    else:
        # loop at a time, aileron first: aileron on (p, phi) for the slow pair, then the
        # rudder places all four (python-control's acker for each single-input step)
        sub = [1, 3]
        ka = np.asarray(control.acker(A[0][np.ix_(sub, sub)], B[0][sub, :1], poles[2:]))
        Ka = np.zeros((1, 4))
        Ka[0, sub] = ka
        Kr = np.asarray(control.acker(A[0] - B[0][:, :1] @ Ka, B[0][:, 1:], poles))
        ref = np.vstack([Ka, Kr])[None]
    for s in (g0, g1, fr):
        assert np.allclose(s(t), ref, rtol=1e-8, atol=1e-10 * np.abs(ref).max()), s.name
    assert np.max(np.abs(g1.info["placed_poles"] - g0.info["placed_poles"])) < 1e-10


@pytest.mark.parametrize("interpolation", ["linear", "nearest", "cubic"])
def test_frozen_schedule_equals_order0_at_design_points(ltv3, interpolation):
    fr = frozen_schedule(ltv3, "lat", n_points=8, interpolation=interpolation)
    g0 = gms_schedule(ltv3, "lat", order=0)
    pts = fr.info["points"]
    assert np.allclose(fr(pts), g0.design.reference_gains(pts), rtol=1e-12, atol=1e-14)
    # spline of the fine-grid order-0 gains against a direct placement: O(h^4)
    assert np.allclose(g0(pts), g0.design.reference_gains(pts), rtol=1e-6, atol=1e-8)
    assert fr(pts).shape == (8, 2, 4)


def _episode(ltv, schedule, loop, pair, t0=0.0):
    """Fly the LTV loop from t0 and the pair's order-0 closed-loop mode shape until the
    specified envelope is 1e-3 (plus margin); return the deviation of that pair."""
    g0 = schedule if schedule.name == "gms-order0" else gms_schedule(ltv, loop, order=0)
    d = g0.design
    ts = np.array([t0])
    A, B = ltv.matrices(ts, loop)
    fam = modal_family(ts, A - B[:, :, INPUTS[loop]] @ g0(ts), reference=g0.design.targets(ts))
    x0 = np.real(fam.right[0][:, 2 * pair])
    tg = d.t[d.t >= t0]
    decay = cumulative_trapezoid(d.sigma(tg)[:, pair], tg, initial=0.0)
    reached = decay > np.log(1e3) + 0.5
    assert reached.any()  # the specified envelope reaches 1e-3 within the profile
    t_end = float(tg[np.argmax(reached)])

    def f(t, x):
        At, Bt = ltv.matrices(t, loop)
        return (At - Bt[:, INPUTS[loop]] @ schedule(t)) @ x

    tt = np.linspace(t0, t_end, 1500)
    sol = solve_ivp(f, (t0, t_end), x0, t_eval=tt, rtol=1e-10, atol=1e-16, method="DOP853")
    dev = spec_deviation(schedule, sol.t, sol.y.T)
    names = list(dev.per_pair)
    assert np.isnan(dev.per_pair[names[1 - pair]])  # the other pair: not excited or open
    return dev.per_pair[names[pair]]


def test_lateral_order1_meets_specification_eps_1e3(ltv3):
    # measured: order 1: Dutch roll 0.009, roll/spiral 0.035; order 0: 0.115, 0.236;
    # frozen-8 (linear): 0.278, 0.208 (band ln 1.25 = 0.223)
    g1 = gms_schedule(ltv3, "lat", order=1)
    assert not g1.warnings
    dev1 = [_episode(ltv3, g1, "lat", j) for j in (0, 1)]
    assert max(dev1) < 0.5 * BAND
    g0 = gms_schedule(ltv3, "lat", order=0)
    fr = frozen_schedule(ltv3, "lat", n_points=8)
    dev0 = [_episode(ltv3, g0, "lat", j) for j in (0, 1)]
    devf = [_episode(ltv3, fr, "lat", j) for j in (0, 1)]
    assert dev0[1] > BAND and max(devf) > BAND  # the baselines leave the band
    assert all(a < 0.5 * b for a, b in zip(dev1, dev0, strict=True))


@pytest.mark.parametrize("which", ["ltv3", "ltv3_great"])
def test_longitudinal_order1_meets_specification_eps_1e3(which, request):
    # measured deviations of the short-period envelope (band ln 1.25 = 0.223):
    #   r_bar 0.5, from t = 0: order 1 0.017, order 0 0.120, frozen-8 0.047;
    #              from t = 45 s (through cos(phi) = 0 and the phugoid turning point):
    #              order 1 0.0019, order 0 0.029, frozen-8 0.088
    #   r_bar 1.0, from t = 0: 0.017, 0.119, 0.046; from t = 45 s: 0.0019, 0.029, 0.088
    # largest gain 1.61 rad per SI unit on both (placing the phugoid: up to 1.7e6)
    ltv = request.getfixturevalue(which)
    g1 = gms_schedule(ltv, "long", order=1)
    assert g1.info["slow"] == "open" and g1.info["max_gain"] < 3.0
    dev1 = [_episode(ltv, g1, "long", 0, t0) for t0 in (0.0, 45.0)]
    assert max(dev1) < 0.25 * BAND
    g0 = gms_schedule(ltv, "long", order=0)
    assert _episode(ltv, g0, "long", 0) > 4 * dev1[0]


def test_longitudinal_warnings_and_assumptions(ltv3):
    g1 = gms_schedule(ltv3, "long", order=1)
    # only the short period is specified: no validity warning from the open phugoid, whose
    # turning point and weak elevon control are stated instead
    assert not any("too fast" in w for w in g1.warnings)
    ctrl = [w for w in g1.warnings if "nearly uncontrollable" in w]
    assert len(ctrl) == 1 and ctrl[0].startswith("phugoid") and "open loop" in ctrl[0]
    i = np.argmin(g1.info["controllability"][:, 1])
    assert 44.0 < g1.design.t[i] < 48.0  # cos(phi) ~ 0
    assert g1.info["controllability"][:, 0].min() > 0.5  # the short period stays controllable
    assert any("left open loop" in a for a in g1.assumptions)
    assert any("turning point at t = 47.3" in a and "only the short_period" in a
               for a in g1.assumptions)
    assert [n for n, _ in g1.info["turning_points"]] == ["phugoid"]
    # the placed phugoid: the gains act against the uncontrollable attitude
    gp = gms_schedule(ltv3, "long", ModeSpec(slow="placed"), order=0)
    assert gp.info["max_gain"] > 1e5 > 1e4 * g1.info["max_gain"]
    assert any("nearly uncontrollable" in w and "grow" in w for w in gp.warnings)


def test_lateral_open_slow_pair(ltv3):
    s = gms_schedule(ltv3, "lat", ModeSpec(slow="open"), order=1)
    assert np.all(s.K[:, 0] == 0)  # the rudder alone places the Dutch roll
    t = np.linspace(0.0, 50.0, 6)
    ev = _closed_loop_eigs(ltv3, "lat", s.design.reference_gains(t), t)
    A, _ = ltv3.matrices(t, "lat")
    assert np.allclose(_slow_coeffs(ev), _slow_coeffs(np.linalg.eigvals(A)), rtol=1e-8)
    assert np.isnan(s.info["validity"][:, 1]).all()


def test_eps_1e2_schedule_warns(ltv2):
    s = gms_schedule(ltv2, "lat", order=1)
    assert any("too fast" in w for w in s.warnings)
    # the specified short period stays valid (ratio 0.18): measured order 1 0.062, order 0
    # 0.545, frozen-8 0.573 from t = 0
    g = gms_schedule(ltv2, "long", order=1)
    assert not any("too fast" in w for w in g.warnings)
    assert _episode(ltv2, g, "long", 0) < BAND


def test_turning_points_and_assumptions(ltv3):
    s = gms_schedule(ltv3, "lat", order=1)
    (name, t_tp), = s.info["turning_points"]
    assert name == "roll_spiral" and 15.0 < t_tp < 35.0
    lam = ltv3.eigenvalues("lat")
    slow = np.sort(np.abs(lam), axis=1)[:, :2]
    i = np.searchsorted(ltv3.t, t_tp)
    # the roll/spiral pair is complex before the turning point and two distinct real roots
    # after it (the eigenvalues of the plant, not the schedule's search)
    assert np.abs(np.imag(lam[i - 2])).min() > 0
    after = lam[i + 1][np.argsort(np.abs(lam[i + 1]))[:2]]
    assert np.all(np.abs(after.imag) <= 1e-12 * np.abs(after)) and slow[i + 1, 1] > slow[i + 1, 0]
    assert any("minimum modal separation" in a for a in s.assumptions)


@pytest.mark.parametrize("kwargs", [{"zeta": 1.0}, {"zeta": -0.1}, {"kappa": 0.0},
                                    {"slow_floor": 3.0}, {"r_max": 0.0}, {"slow": "closed"},
                                    {"zeta": float("nan")}])
def test_bad_spec(kwargs):
    key = next(iter(kwargs))
    with pytest.raises(ValueError, match=key):
        ModeSpec(**kwargs)


def test_bad_arguments(ltv3):
    with pytest.raises(ValueError, match="loop"):
        gms_schedule(ltv3, "yaw")
    with pytest.raises(ValueError, match="order"):
        gms_schedule(ltv3, "long", order=2)
    with pytest.raises(ValueError, match="sequence"):
        gms_schedule(ltv3, "lat", sequence="both")
    with pytest.raises(ValueError, match="n_points"):
        frozen_schedule(ltv3, "lat", n_points=0)
    with pytest.raises(ValueError, match="interpolation"):
        frozen_schedule(ltv3, "lat", interpolation="quadratic")
    with pytest.raises(ValueError, match="t_range"):
        frozen_schedule(ltv3, "lat", t_range=(10.0, 1e4))
    s = gms_schedule(ltv3, "lat", order=0)
    with pytest.raises(ValueError, match="shape"):
        spec_deviation(s, np.linspace(0, 1, 5), np.zeros((5, 3)))


def test_rudder_first_alternative(ltv3):
    a = gms_schedule(ltv3, "lat", order=0, sequence="aileron_first")
    r = gms_schedule(ltv3, "lat", order=0, sequence="rudder_first")
    t = np.linspace(0, 50, 6)
    assert np.allclose(np.sort_complex(_closed_loop_eigs(ltv3, "lat", r(t), t)),
                       np.sort_complex(r.design.targets(t)), rtol=1e-8)
    assert np.abs(a.K).max() < 0.7 * np.abs(r.K).max()


def test_spec_meter_equals_fresh_computations_over_grids(ltv3):
    """The meter keeps each grid's basis; every episode's result is a fresh one's, bit for bit."""
    from controllers.design.spec_deviation import SpecMeter

    schedule = gms_schedule(ltv3, "lat", order=0)
    t = np.linspace(ltv3.t[0], ltv3.t[0] + 20.0, 401)
    rng = np.random.default_rng(5)
    meter = SpecMeter(schedule, keep=2)
    cases = [(t, rng.normal(size=(401, 4)) * [1.0, 0.01, 0.01, 0.01]) for _ in range(3)]
    cases.append((t[:200], cases[0][1][:200]))  # an episode that ended early: its own grid
    cases.append((t, cases[1][1]))
    for tt, x in cases:
        got, fresh = meter(tt, x), spec_deviation(schedule, tt, x)
        assert got.deviation == fresh.deviation or (np.isnan(got.deviation)
                                                    and np.isnan(fresh.deviation))
        np.testing.assert_array_equal(got.achieved, fresh.achieved)
        np.testing.assert_array_equal(got.specified, fresh.specified)
        np.testing.assert_array_equal(got.initial_size, fresh.initial_size)
    assert len(meter._bases) == 2
    got.specified[:] = 0.0  # a caller's change does not reach the kept basis
    np.testing.assert_array_equal(meter(t, cases[1][1]).specified, fresh.specified)
