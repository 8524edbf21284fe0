"""controllers.design.schedule.GainSchedule: one type for every design, exact interpolation."""

import numpy as np
import pytest

from controllers.design import minor_circle as mc
from controllers.design import pitch
from controllers.design.schedule import GainSchedule
from hypergym.models import reentry_pitch
from hypergym.models.minor_circle import minor_circle_ltv
from hypergym.trajectories import minor_circle_profile, shuttle_entry


def test_every_design_returns_the_one_type_with_its_shape():
    m = reentry_pitch(shuttle_entry())
    ltv = minor_circle_ltv(minor_circle_profile(1.0, 1e-3))
    cases = [(pitch.gms_schedule(m, order=1), (1, 2)), (pitch.frozen_schedule(m), (1, 2)),
             (mc.frozen_schedule(ltv, "long", n_points=4), (1, 4)),
             (mc.frozen_schedule(ltv, "lat", n_points=4), (2, 4))]
    for s, shape in cases:
        assert isinstance(s, GainSchedule) and s.shape == shape, s.name
        assert s(np.array([s.interval[0], s.interval[1]])).shape == (2, *shape)
        assert isinstance(s.warnings, tuple) and isinstance(s.assumptions, tuple)


def test_interpolation_between_points_equals_numpy_interp_and_holds_outside():
    t = np.array([0.0, 1.0, 3.0])
    K = np.arange(18.0).reshape(3, 2, 3) ** 1.5
    s = GainSchedule("lin", t, K, "linear")
    tq = np.array([-1.0, 0.0, 0.4, 1.0, 2.2, 3.0, 5.0])
    expected = np.stack([[np.interp(tq, t, K[:, i, j]) for j in range(3)] for i in range(2)])
    np.testing.assert_allclose(s(tq), np.moveaxis(expected, -1, 0), rtol=1e-15, atol=0)
    near = GainSchedule("near", t, K, "nearest")(np.array([0.4, 2.5, 9.0]))
    np.testing.assert_array_equal(near, K[[0, 2, 2]])
    spline = GainSchedule("spl", np.linspace(0.0, 3.0, 5), np.ones((5, 1, 1)), "spline")
    np.testing.assert_array_equal(spline(np.array([-4.0, 7.0])), np.ones((2, 1, 1)))
    one = GainSchedule("one", np.array([2.0]), K[:1], "linear")
    np.testing.assert_array_equal(one(np.array([0.0, 9.0])), K[[0, 0]])


def test_bad_schedules_are_named():
    K = np.zeros((3, 1, 2))
    with pytest.raises(ValueError, match="strictly increasing"):
        GainSchedule("x", np.array([0.0, 2.0, 1.0]), K)
    with pytest.raises(ValueError, match=r"K must have shape \(n_t, m, n\) with n_t = 3"):
        GainSchedule("x", np.array([0.0, 1.0, 2.0]), np.zeros((3, 2)))
    bad = K.copy()
    bad[1, 0, 1] = np.nan
    with pytest.raises(ValueError, match=r"K is not finite at t = 1.0 s \(row 1\)"):
        GainSchedule("x", np.array([0.0, 1.0, 2.0]), bad)
    with pytest.raises(ValueError, match="interpolation='quadratic'"):
        GainSchedule("x", np.array([0.0, 1.0, 2.0]), K, "quadratic")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="cubic interpolation needs n_points >= 4, got 3"):
        GainSchedule("x", np.array([0.0, 1.0, 2.0]), K, "cubic")
