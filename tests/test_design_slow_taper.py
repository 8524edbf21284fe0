"""The slow pair's constant frequency term and its taper (ModeSpec.slow_omega, slow_taper).

The taper (:mod:`controllers.design.slow_taper`) is checked against its formula recomputed
here from two untapered designs, and by what it is for: on r_bar = 0.5 the pitch attitude is
nearly uncontrollable where the bank passes 90 deg (t = 46 s), and there the untapered
phugoid placement's gains peak while the tapered ones do not; on r_bar = 0.1, just past the
open-loop phugoid's turning point, the gain cap does the same. The open-slow gain is checked
by the eigenvalues it leaves (numpy), the invariant subspace by its invariance.
"""

import numpy as np
import pytest

from controllers.design.minor_circle import ModeSpec, frozen_schedule, gms_schedule
from controllers.design.mode_spec import open_loop
from hypergym.models.minor_circle import minor_circle_ltv
from hypergym.trajectories import minor_circle_profile

SCALE = np.array([0.05 * 1.0e6, np.deg2rad(5.0)])  # N of thrust, rad of elevon
TAPERED = ModeSpec(zeta=0.95, kappa=2.0, slow_floor=0.0, slow_kappa=0.0, slow_omega=0.025,
                   slow_taper=True)
PLAIN = ModeSpec(zeta=0.95, kappa=2.0, slow_floor=0.0, slow_kappa=0.0, slow_omega=0.025)
OPEN_FREQUENCY = ModeSpec(zeta=0.95, kappa=2.0, slow_floor=0.0, slow_kappa=1.0)
KW = {"method": "eigenstructure", "input_scale": SCALE}


@pytest.fixture(scope="module")
def ltv():
    return minor_circle_ltv(minor_circle_profile(0.5, 1e-3))


def test_slow_omega_adds_a_constant_frequency_and_zero_keeps_the_old_targets():
    of, os_ = np.array([0.5, 1.0, 3.0]), np.array([0.01, 0.004, 0.001])
    spec = ModeSpec(slow_floor=0.3, slow_kappa=2.0, slow_omega=0.02)
    want = np.sqrt((2.0 * os_) ** 2 + (0.3 * of) ** 2 + 0.02**2)
    np.testing.assert_allclose(spec.frequencies(of, os_)[:, 1], want, rtol=1e-14)
    # without the constant term the targets are those of before, bit for bit
    old = ModeSpec(slow_floor=0.3, slow_kappa=2.0).frequencies(of, os_)[:, 1]
    assert np.array_equal(old, np.hypot(2.0 * os_, 0.3 * of))
    assert ModeSpec(slow_floor=0.0, slow_kappa=0.0, slow_omega=0.02).frequencies(
        of, os_)[:, 1] == pytest.approx(0.02, rel=1e-15)


@pytest.mark.parametrize("bad", [{"slow_omega": -0.01}, {"slow_omega": float("nan")},
                                 {"slow_omega": "0.02"}, {"slow_taper": "yes"},
                                 {"slow_taper": 1}])
def test_bad_slow_terms_are_refused_by_name(bad):
    with pytest.raises(ValueError, match=next(iter(bad))):
        ModeSpec(**bad)


def test_taper_is_its_formula_on_two_untapered_designs(ltv):
    d = gms_schedule(ltv, "long", TAPERED, order=0, **KW).design
    full = gms_schedule(ltv, "long", PLAIN, order=0, **KW).design
    base = gms_schedule(ltv, "long", OPEN_FREQUENCY, order=0, **KW).design
    _, _, os_, _, _ = open_loop(d.A)
    np.testing.assert_allclose(base.omega[:, 1], os_, rtol=1e-14)
    K1 = full.place(full.poles) / SCALE[None, :, None]
    K0 = base.place(base.poles) / SCALE[None, :, None]
    rho = np.linalg.norm(K1 - K0, axis=(1, 2)) / np.linalg.norm(K0, axis=(1, 2))
    w = (1 + rho**4) ** -0.25
    np.testing.assert_allclose(d.slow_weight, w, rtol=1e-9)
    np.testing.assert_allclose(d.omega[:, 1], os_ + w * (0.025 - os_), rtol=1e-9)
    np.testing.assert_array_equal(d.omega[:, 0], full.omega[:, 0])
    assert full.slow_weight is None
    # the target stays between the open-loop frequency and the specified one
    assert np.all((d.omega[:, 1] >= os_) & (d.omega[:, 1] <= 0.025))


def test_taper_leaves_the_nearly_uncontrollable_attitude_alone(ltv):
    g = gms_schedule(ltv, "long", TAPERED, order=0, **KW)
    g_plain = gms_schedule(ltv, "long", PLAIN, order=0, **KW)
    d = g.design
    w = d.slow_weight
    # w is about one while the bank is small and drops where it passes 90 deg (t = 46 s)
    assert np.all(w[d.t < 28.0] > 0.9)
    assert w.min() < 0.01 and 44.0 < d.t[np.argmin(w)] < 48.0
    assert any("tapered toward its open-loop frequency" in a for a in g.assumptions)
    assert not any("tapered toward" in a for a in g_plain.assumptions)

    def peak(s):
        k = np.abs(s.K / SCALE[None, :, None]).max(axis=(1, 2))
        return k.max() / np.median(k)

    # the untapered gains peak there by two orders of magnitude; the tapered ones do not
    assert peak(g_plain) > 100.0
    assert peak(g) < 3.0


def test_frozen_poles_equal_the_tapered_targets(ltv):
    g0 = gms_schedule(ltv, "long", TAPERED, order=0, **KW)
    d = g0.design
    t = np.linspace(0.0, ltv.t[-1], 23)
    A, B = ltv.matrices(t, "long")
    ev = np.linalg.eigvals(A - B @ d.reference_gains(t))
    tg = d.targets(t)
    assert np.max(np.abs(np.sort_complex(ev) - np.sort_complex(tg))
                  / np.abs(tg).min(axis=1, keepdims=True)) < 1e-7
    # the specified decay of the phugoid is that of its tapered target
    np.testing.assert_allclose(d.sigma(t)[:, 1], -tg[:, 2].real, rtol=1e-6)
    # frozen scheduling places the same tapered targets at its points
    fr = frozen_schedule(ltv, "long", TAPERED, n_points=5, **KW)
    A5, B5 = ltv.matrices(fr.t, "long")
    ev5 = np.linalg.eigvals(A5 - B5 @ fr.K)
    tg5 = d.targets(fr.t)
    assert np.max(np.abs(np.sort_complex(ev5) - np.sort_complex(tg5))
                  / np.abs(tg5).min(axis=1, keepdims=True)) < 1e-7


@pytest.fixture(scope="module")
def ltv01():
    return minor_circle_ltv(minor_circle_profile(0.1, 1e-3))


def test_open_slow_gain_keeps_the_slow_pair_and_the_fast_placement(ltv01):
    from controllers.design.eigenstructure import eigenstructure_place
    from controllers.design.loop_design import desired_vectors
    from controllers.design.slow_taper import cap_slow_gain, open_slow_gain, slow_subspace

    d = gms_schedule(ltv01, "long", PLAIN, order=0, **KW).design
    # through the open-loop phugoid's turning point (t = 35.1 s), where it is double
    tp = next(x for n, x in d.turning_points if n == "phugoid")
    idx = np.flatnonzero(np.abs(d.t - tp) < 1.0)
    A, B = d.A[idx], d.B[idx] * SCALE[None, None, :]
    Z = slow_subspace(A)
    # invariant: A Z lies in the span of Z (its least-squares projection leaves nothing)
    AZ = A @ Z
    proj = Z @ np.linalg.solve(np.swapaxes(Z, 1, 2) @ Z, np.swapaxes(Z, 1, 2) @ AZ)
    assert np.max(np.linalg.norm(AZ - proj, axis=(1, 2)) / np.linalg.norm(AZ, axis=(1, 2))) \
        < 1e-6
    desired, mask = desired_vectors("long")
    res = eigenstructure_place(A, B, d.poles[idx], desired, mask)
    K0 = open_slow_gain(A, res.K, res.vectors)
    ev = np.linalg.eigvals(A - B @ K0)
    want = np.concatenate([d.poles[idx, :2], d.open_eigenvalues[idx, 2:]], axis=1)
    scale = np.abs(want).min(axis=1, keepdims=True)
    # the slow pair is double here: its roots are accurate to the square root of rounding
    assert np.max(np.abs(np.sort_complex(ev) - np.sort_complex(want)) / scale) < 1e-3
    fast = np.take_along_axis(ev, np.argsort(-np.abs(ev), axis=1)[:, :2], axis=1)
    assert np.max(np.abs(np.sort_complex(fast) - np.sort_complex(d.poles[idx, :2]))
                  / np.abs(d.poles[idx, :2])) < 1e-9
    # the cap: the slow share at most the rest, untouched where it is not larger
    Kc, c = cap_slow_gain(A, res.K, res.vectors)
    share = np.linalg.norm(Kc - K0, axis=(1, 2)) / np.linalg.norm(K0, axis=(1, 2))
    assert np.all(share <= 1.0 + 1e-12)
    assert np.array_equal(Kc[c == 1.0], res.K[c == 1.0])


def test_cap_removes_the_gain_peak_past_the_phugoid_turning_point(ltv01):
    g = gms_schedule(ltv01, "long", TAPERED, order=0, **KW)
    g_plain = gms_schedule(ltv01, "long", PLAIN, order=0, **KW)

    def peak(s):
        k = np.abs(s.K / SCALE[None, :, None]).max(axis=(1, 2))
        return k.max() / np.median(k)

    assert peak(g_plain) > 100.0
    assert peak(g) < 3.0
    # the fast pair stays placed everywhere, capped or not
    ev = np.linalg.eigvals(g.design.closed_loop(g.K))
    fast = np.take_along_axis(ev, np.argsort(-np.abs(ev), axis=1)[:, :2], axis=1)
    tg = g.design.poles[:, :2]
    assert np.max(np.abs(np.sort_complex(fast) - np.sort_complex(tg)) / np.abs(tg)) < 1e-7
