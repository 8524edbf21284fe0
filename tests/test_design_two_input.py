"""Two-input minor-circle designs (controllers.design.minor_circle, method="eigenstructure").

Longitudinal on thrust and elevon, lateral on aileron and rudder, both pairs of each loop
placed at once. The references are computed here independently of
:func:`controllers.design.eigenstructure.eigenstructure_place`: each closed-loop eigenvector
and its input direction solve ``[lambda I - A, -B] [v; w] = 0`` with the stated entries of
``v`` (scipy's null space), and ``K = -W V^{-1}``.
"""

import control
import numpy as np
import pytest
from scipy.linalg import null_space

from controllers.design.loop_design import desired_vectors
from controllers.design.minor_circle import ModeSpec, frozen_schedule, gms_schedule
from hypergym.models.minor_circle import minor_circle_ltv
from hypergym.trajectories import minor_circle_profile

SCALE = (0.05 * 1.0e6, np.deg2rad(5.0))  # N of thrust, rad of elevon
THRUST_SPEC = ModeSpec(zeta=0.7, kappa=2.0, slow_floor=0.0, slow_kappa=5.0)
CASES = {"long": (THRUST_SPEC, SCALE), "lat": (ModeSpec(slow_floor=1.0), None)}


@pytest.fixture(scope="module")
def ltv3():
    return minor_circle_ltv(minor_circle_profile(0.5, 1e-3))


class ConstantLTV:
    """An LTI plant in the LTVLike interface."""

    def __init__(self, loop, A, B):
        self.loop, self.A, self.B = loop, A, B
        self.t = np.linspace(0.0, 50.0, 11)

    def matrices(self, t, block="long"):
        tt = np.asarray(t, dtype=float)
        return (np.broadcast_to(self.A, (*tt.shape, 4, 4)).copy(),
                np.broadcast_to(self.B, (*tt.shape, 4, 2)).copy())


def _reference_gain(A, B, poles, loop, scale):
    """The gain of the stated eigenstructure, by null spaces (module notes)."""
    desired, mask = desired_vectors(loop)
    s = np.ones(2) if scale is None else np.asarray(scale)
    V, Wm = [], []
    for j in (0, 2):  # one member of each conjugate pair
        lam = poles[j]
        N = null_space(np.hstack([lam * np.eye(4) - A, -B]))  # (6, 2): all (v, w) pairs
        rows = np.flatnonzero(mask[:, j])
        C, d = N[rows, :], desired[rows, j]
        if len(rows) == 2:  # both entries met exactly
            c = np.linalg.solve(C, d)
        else:  # one entry met, the least scaled input among the rest: min |Nw c / s|
            G = N[4:, :] / s[:, None]
            H = G.conj().T @ G
            # minimise c^H H c subject to C c = d (Lagrange)
            Hi = np.linalg.solve(H, C.conj().T)
            c = Hi @ np.linalg.solve(C @ Hi, d)
        v, w = N[:4] @ c, N[4:] @ c
        V += [v.real, v.imag]
        Wm += [w.real, w.imag]
    return -np.column_stack(Wm) @ np.linalg.inv(np.column_stack(V))


@pytest.mark.parametrize("loop", ["long", "lat"])
def test_lti_limit_equals_the_eigenstructure_and_places_what_control_place_places(ltv3, loop):
    spec, scale = CASES[loop]
    A, B = ltv3.matrices(np.array([0.0]), loop)
    plant = ConstantLTV(loop, A[0], B[0])
    kw = {"method": "eigenstructure", "input_scale": scale}
    g0 = gms_schedule(plant, loop, spec, order=0, **kw)
    g1 = gms_schedule(plant, loop, spec, order=1, **kw)
    fr = frozen_schedule(plant, loop, spec, n_points=5, **kw)
    poles = g0.design.targets(np.array([0.0]))[0]
    ref = _reference_gain(A[0], B[0], poles, loop, scale)
    t = np.linspace(0.0, 50.0, 7)
    for s in (g0, g1, fr):
        # an LTI plant has no eigenvector rotation: the first-order correction is zero
        assert np.allclose(s(t), ref[None], rtol=1e-7, atol=1e-9 * np.abs(ref).max()), s.name
    # python-control's multi-input placement (another choice of eigenvectors) places the same
    # poles; the two gains differ, as the freedom of two inputs allows
    Kp = np.asarray(control.place(A[0], B[0], poles))
    for K in (ref, Kp):
        ev = np.linalg.eigvals(A[0] - B[0] @ K)
        assert np.allclose(np.sort_complex(ev), np.sort_complex(poles), rtol=1e-8)
    assert not np.allclose(Kp, ref, rtol=1e-3)
    # the single-input limit: with the elevon alone the longitudinal design is Ackermann's
    if loop == "long":
        g = gms_schedule(plant, "long", ModeSpec(slow="placed"), order=0)
        p = g.design.targets(np.array([0.0]))[0]
        assert np.allclose(g(t[:1])[0], np.asarray(control.acker(A[0], B[0][:, [1]], p)),
                           rtol=1e-7)


@pytest.mark.parametrize("loop", ["long", "lat"])
def test_frozen_poles_equal_the_targets_along_the_circle(ltv3, loop):
    spec, scale = CASES[loop]
    g0 = gms_schedule(ltv3, loop, spec, order=0, method="eigenstructure", input_scale=scale)
    d = g0.design
    t = np.linspace(0.0, ltv3.t[-1], 23)  # through 90 deg of bank near 46 s
    A, B = ltv3.matrices(t, loop)
    K = d.reference_gains(t)
    Acl = A - B @ K
    ev, vec = np.linalg.eig(Acl)
    tg = d.targets(t)
    assert np.max(np.abs(np.sort_complex(ev) - np.sort_complex(tg)) / np.abs(tg)
                  .min(axis=1, keepdims=True)) < 1e-7
    # the spline of the fine-grid gains keeps the fast pair within O(h^4)
    ev_s = np.linalg.eigvals(A - B @ g0(t))
    fast = np.take_along_axis(ev_s, np.argsort(-np.abs(ev_s), axis=1)[:, :2], axis=1)
    assert np.max(np.abs(np.sort_complex(fast) - np.sort_complex(tg[:, :2]))
                  / np.abs(tg[:, :2])) < 1e-6
    if loop == "lat":
        # the stated eigenvectors: no bank in the Dutch roll, no sideslip in the roll/spiral
        order = np.argsort(-np.abs(ev), axis=1)
        vec = np.take_along_axis(vec, order[:, None, :], axis=2)
        dr, rs = vec[:, :, 0], vec[:, :, 2]
        assert np.max(np.abs(dr[:, 3] / dr[:, 0])) < 1e-8
        assert np.max(np.abs(rs[:, 0] / rs[:, 3])) < 1e-8
    # order 1 places its shifted poles exactly on the fine grid
    g1 = gms_schedule(ltv3, loop, spec, order=1, method="eigenstructure", input_scale=scale)
    ev1 = np.linalg.eigvals(g1.design.closed_loop(g1.K))
    pp = g1.info["placed_poles"]
    assert np.max(np.abs(np.sort_complex(ev1) - np.sort_complex(pp))
                  / np.abs(pp).min(axis=1, keepdims=True)) < 1e-7
    assert g1.info["method"] == "eigenstructure" and g1.info["slow"] == "placed"
    assert any("eigenstructure assignment" in a for a in g1.assumptions)
    assert g1.K.shape[1] == 2


def test_thrust_spec_places_the_phugoid_at_five_times_its_open_loop_frequency(ltv3):
    g0 = gms_schedule(ltv3, "long", THRUST_SPEC, order=0, method="eigenstructure",
                      input_scale=SCALE)
    d = g0.design
    lam = np.linalg.eigvals(d.A)
    lam = np.take_along_axis(lam, np.argsort(np.abs(lam), axis=1), axis=1)
    om = np.sqrt(np.abs((lam[:, 0] * lam[:, 1]).real))
    tg = d.poles[:, 2:]
    assert np.allclose(np.abs(tg[:, 0]), 5.0 * om, rtol=1e-8)
    assert np.allclose(-tg[:, 0].real / np.abs(tg[:, 0]), 0.7, rtol=1e-12)


def test_bad_two_input_arguments(ltv3):
    with pytest.raises(ValueError, match="method"):
        gms_schedule(ltv3, "lat", method="both")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="slow"):
        gms_schedule(ltv3, "long", ModeSpec(slow="open"), method="eigenstructure")
    with pytest.raises(ValueError, match="input_scale"):
        gms_schedule(ltv3, "long", input_scale=SCALE)  # loop at a time takes none
    for bad in ((0.0, 1.0), (1.0, float("nan")), (1.0, 2.0, 3.0), ("a", 1.0)):
        with pytest.raises(ValueError, match="input_scale"):
            frozen_schedule(ltv3, "long", method="eigenstructure", input_scale=bad)
    with pytest.raises(ValueError, match="slow_kappa"):
        ModeSpec(slow_kappa=-1.0)
    with pytest.raises(ValueError, match="all zero"):
        ModeSpec(slow_floor=0.0, slow_kappa=0.0)


def test_spec_takes_numpy_scalars_and_refuses_strings_and_bools():
    spec = ModeSpec(zeta=np.float32(0.7), kappa=np.int64(2), slow_floor=np.float64(0.0),
                    slow_kappa=np.float64(5.0))
    assert spec.frequencies(1.0, 0.01)[1] == pytest.approx(0.05)
    for bad in ({"zeta": "0.7"}, {"kappa": True}, {"slow_kappa": float("nan")}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            ModeSpec(**bad)
