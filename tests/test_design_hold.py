"""Zero-order-hold compensation of continuous gains (controllers.design.hold).

The reference is the exact sampled loop: ``Phi = e^{A h}`` and ``Gamma = int_0^h e^{A s} ds B``
from one matrix exponential of the augmented matrix ``[[A, B], [0, 0]] h`` (scipy), against
the designed ``e^{(A - B K) h}``.
"""

import numpy as np
import pytest
from scipy.linalg import expm

from controllers.design.hold import hold_compensation
from controllers.design.minor_circle import ModeSpec, frozen_schedule, gms_schedule
from hypergym.models.minor_circle import minor_circle_ltv
from hypergym.trajectories import minor_circle_profile


def _plant(seed=0):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(4, 4))
    B = rng.normal(size=(4, 2))
    K = rng.normal(size=(2, 4))
    return A, B, K


def _step_error(A, B, K, flown, h):
    """``||Phi - Gamma K_flown - e^{(A - BK) h}||``: one held step against the design ``K``."""
    M = np.zeros((6, 6))
    M[:4, :4], M[:4, 4:] = A, B
    E = expm(M * h)
    Phi, Gamma = E[:4, :4], E[:4, 4:]
    return float(np.linalg.norm(Phi - Gamma @ flown - expm((A - B @ K) * h)))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_one_held_step_matches_the_continuous_loop_to_third_order(seed):
    A, B, K = _plant(seed)
    hs = [1e-2, 5e-3, 2.5e-3]
    plain = [_step_error(A, B, K, K, h) for h in hs]
    comp = [_step_error(A, B, K, hold_compensation(A, B, K, h), h) for h in hs]
    order_plain = np.log2(np.array(plain[:-1]) / np.array(plain[1:]))
    order_comp = np.log2(np.array(comp[:-1]) / np.array(comp[1:]))
    # the uncompensated step is off at second order, the compensated one at third
    np.testing.assert_allclose(order_plain, 2.0, atol=0.1)
    np.testing.assert_allclose(order_comp, 3.0, atol=0.1)
    assert comp[-1] < plain[-1]


def test_the_compensation_is_the_stated_formula_on_a_stack():
    rng = np.random.default_rng(3)
    A, B, K = rng.normal(size=(5, 4, 4)), rng.normal(size=(5, 4, 2)), rng.normal(size=(5, 2, 4))
    got = hold_compensation(A, B, K, 0.05)
    for i in range(5):
        want = K[i] @ (np.eye(4) + 0.025 * (A[i] - B[i] @ K[i]))
        np.testing.assert_allclose(got[i], want, rtol=1e-13, atol=1e-14)


@pytest.mark.parametrize("dt", [0.0, -0.05, float("nan"), float("inf"), True, "0.05", None])
def test_bad_step_is_refused_by_name(dt):
    A, B, K = _plant()
    with pytest.raises(ValueError, match="dt="):
        hold_compensation(A, B, K, dt)


def test_mismatched_shapes_are_refused():
    A, B, K = _plant()
    with pytest.raises(ValueError, match="shapes"):
        hold_compensation(A, B, K.T, 0.05)


@pytest.fixture(scope="module")
def ltv():
    return minor_circle_ltv(minor_circle_profile(0.5, 1e-3))


SPEC = ModeSpec(slow_floor=1.0)


@pytest.mark.parametrize("order", [0, 1])
def test_gms_schedule_with_a_hold_is_its_continuous_schedule_compensated(ltv, order):
    plain = gms_schedule(ltv, "lat", SPEC, order, method="eigenstructure")
    held = gms_schedule(ltv, "lat", SPEC, order, method="eigenstructure", hold=0.05)
    d = plain.design
    want = hold_compensation(d.A, d.B[:, :, d.inputs], plain.K, 0.05)
    np.testing.assert_allclose(held.K, want, rtol=1e-12, atol=1e-12)
    assert held.info["hold"] == 0.05 and plain.info["hold"] is None
    assert any("zero-order hold of 0.05 s" in a for a in held.assumptions)
    assert not np.allclose(held.K, plain.K)


def test_frozen_schedule_compensates_each_design_point(ltv):
    plain = frozen_schedule(ltv, "lat", SPEC, 4, method="eigenstructure")
    held = frozen_schedule(ltv, "lat", SPEC, 4, method="eigenstructure", hold=0.05)
    A, B = ltv.matrices(plain.t, "lat")
    np.testing.assert_allclose(held.K, hold_compensation(A, B, plain.K, 0.05), rtol=1e-12,
                               atol=1e-12)


@pytest.mark.parametrize("hold", [0.0, -1.0, float("nan"), True, "0.05"])
def test_schedules_refuse_a_bad_hold_by_name(ltv, hold):
    with pytest.raises(ValueError, match="hold="):
        gms_schedule(ltv, "lat", SPEC, 0, method="eigenstructure", hold=hold)
    with pytest.raises(ValueError, match="hold="):
        frozen_schedule(ltv, "lat", SPEC, 4, method="eigenstructure", hold=hold)


def test_the_two_input_scenarios_are_compensated_for_their_env_step():
    from controllers.compare.scenarios import hold_of, scenarios

    main, sweep = scenarios(full=True)
    by_name = {s.name: s for s in main + sweep}
    for name in ("mc-long-thrust-r0.5", "mc-lat-es-r1", "mc-lat-es-cone-r0.5"):
        s = by_name[name]
        env = s.make_env()
        assert hold_of(s) == env.unwrapped.config.dt
    assert hold_of(by_name["mc-lat-es-cone-r0.5"]) != hold_of(by_name["mc-lat-es-r1"])
    # the one-input designs and the re-entry and entry designs fly their continuous gains
    for name in ("mc-long-r0.5", "mc-lat-r1", "shuttle", "entry-lat"):
        assert hold_of(by_name[name]) is None
