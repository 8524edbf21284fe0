"""Tests of controllers.gms.modal against exact and independent answers."""

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid, solve_ivp
from scipy.linalg import expm

from controllers.gms.modal import modal_family


def _rot(th):
    c, s = np.cos(th), np.sin(th)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


def test_constant_matrix_exact_decomposition_zero_correction():
    A0 = np.array([[-0.1, 1.0, 0.0, 0.2], [-2.0, -0.3, 0.1, 0.0],
                   [0.0, 0.0, -0.02, 0.05], [0.0, 0.1, -0.05, -0.01]])
    t = np.linspace(0.0, 10.0, 21)
    fam = modal_family(t, np.broadcast_to(A0, (21, 4, 4)))
    V, W, lam = fam.right, fam.left, fam.eigenvalues
    # A v = lambda v and W V = I to round-off
    assert np.allclose(A0 @ V, V * lam[:, None, :], atol=1e-12 * np.abs(V).max())
    assert np.allclose(W @ V, np.eye(4), atol=1e-12)
    assert np.allclose(np.sort_complex(lam[0]), np.sort_complex(np.linalg.eigvals(A0)), rtol=1e-12)
    # gauge: the output component is one; a conjugate pair shares it
    assert np.allclose(V[:, fam.output, np.arange(4)], 1.0)
    assert np.allclose(V[:, :, fam.partner], V.conj())
    assert np.max(np.abs(fam.correction)) < 1e-13
    assert np.allclose(fam.envelope_rate, lam.real, atol=1e-13)


def test_rotating_family_correction_closed_form():
    # A = R(th) diag(l1, l2) R(th)^T: v_i = R e_i / (R e_i)_{k_i}; in the gauge with output
    # state 0 for mode 1 and state 1 for mode 2 both gauge factors are 1/cos(th), so
    # w_i^T v_i' = th' tan(th) exactly (R^T R' is antisymmetric).
    t = np.linspace(0.0, 20.0, 801)
    th = 0.6 * np.sin(0.05 * t)
    dth = 0.03 * np.cos(0.05 * t)
    R = _rot(th)
    A = R @ np.diag([-1.0, -0.2]) @ np.swapaxes(R, 1, 2)
    fam = modal_family(t, A, output=[0, 1])
    assert np.allclose(fam.eigenvalues, [-1.0, -0.2], atol=1e-12)
    exact = dth * np.tan(th)
    # spline derivative on h = 0.025 s: error O(h^4 th'''') ~ 1e-10, larger at the ends
    assert np.max(np.abs(fam.correction - exact[:, None])) < 1e-8
    # couplings: w_1^T v_2' = -th' and w_2^T v_1' = th' (same gauge factors)
    assert np.allclose(fam.couplings[:, 0, 1], -dth, atol=1e-8)
    assert np.allclose(fam.couplings[:, 1, 0], dth, atol=1e-8)
    # validity: cross term sqrt(th'^2)/0.8
    assert np.allclose(fam.validity.max(axis=1),
                       np.maximum(np.abs(exact) / 0.8, np.abs(dth) / 0.8), atol=1e-7)


def test_rotating_family_against_matrix_exponential():
    # th = w t: in rotating coordinates y = R^T x, y' = (L - w J) y is constant, so the exact
    # solution is expm; the GMS envelope of the slow mode differs from it at O(w / (l2 - l1))
    # = 0.025 (the fast mode, once decayed, is dominated by its forcing from the slow one).
    w = 0.01
    t = np.linspace(0.0, 30.0, 301)
    R = _rot(w * t)
    L = np.diag([-0.5, -0.1])
    A = R @ L @ np.swapaxes(R, 1, 2)
    fam = modal_family(t, A, output=[0, 1])
    x0 = np.array([1.0, 1.0])
    J = np.array([[0.0, -1.0], [1.0, 0.0]])
    x = np.array([R[i] @ expm((L - w * J) * ti) @ x0 for i, ti in enumerate(t)])
    z = np.abs(fam.amplitudes(x))
    pred = fam.predicted_envelope(1) * np.abs(z[0])
    err = np.abs(np.log(z / pred))
    assert np.max(err[:, 1]) < 2 * w / 0.4


@pytest.mark.parametrize(("bad", "message"), [("shape", r"A must have shape \(n_t, k, k\)"),
                                              ("order", "strictly increasing"),
                                              ("output", "output")])
def test_bad_inputs(bad, message):
    t = np.linspace(0, 1, 5)
    A = np.broadcast_to(-np.eye(2), (5, 2, 2))
    with pytest.raises(ValueError, match=message):
        if bad == "shape":
            modal_family(t, A[:, :1])
        elif bad == "order":
            modal_family(t[::-1], A)
        else:
            modal_family(t, A, output=[0, 5])


def _slow_complex(t, eps):
    """Complex pair with varying frequency and a slowly turning, stretching mode shape."""
    tau = eps * t
    om = 1.0 + 0.5 * tau
    sig = -0.01 - 0.01 * tau
    M = np.zeros((t.size, 2, 2))
    M[:, 0, 0] = M[:, 1, 1] = sig
    M[:, 0, 1], M[:, 1, 0] = om, -om
    T = _rot(0.8 * tau) @ np.stack([np.diag([1.0, 1.0 + 0.5 * np.sin(2 * x)]) for x in tau])
    return T @ M @ np.linalg.inv(T)


def _envelope_error(eps):
    t_end = 1.0 / eps
    t = np.linspace(0.0, t_end, 4001)
    A = _slow_complex(t, eps)
    fam = modal_family(t, A, output=0)

    def f(tt, x):
        return _slow_complex(np.array([tt]), eps)[0] @ x

    sol = solve_ivp(f, (0.0, t_end), [1.0, 0.0], t_eval=t, rtol=1e-11, atol=1e-14,
                    method="DOP853")
    z = np.abs(fam.amplitudes(sol.y.T)[:, 0])
    pred = np.abs(z[0]) * fam.predicted_envelope(1)[:, 0]
    frozen = np.abs(z[0]) * fam.predicted_envelope(0)[:, 0]
    return (np.max(np.abs(np.log(z / pred))), np.max(np.abs(np.log(z / frozen))),
            float(fam.validity.max()))


def test_gms_envelope_error_shrinks_with_slowness():
    e1, _f1, r1 = _envelope_error(0.02)
    e2, f2, r2 = _envelope_error(0.005)
    # first order: the error is the neglected coupling, O(eps); the frozen (order-0) error
    # is the integrated correction over t ~ 1/eps, O(1), and does not shrink
    assert e2 < e1
    assert 0.5 * 4 < e1 / e2 < 2.0 * 4
    assert e1 < 0.1 and f2 > 5 * e2
    assert r2 < r1


def _turning_family(t):
    """A fast real mode and a slow pair turning from complex to real at t = 1 (a Jordan
    block there), mixed by a slowly turning similarity."""
    c = t - 1.0
    M = np.zeros((t.size, 3, 3))
    M[:, 0, 0] = -3.0
    M[:, 1, 1] = M[:, 2, 2] = -0.1
    M[:, 1, 2] = 1.0
    M[:, 2, 1] = 0.04 * c
    th = 0.3 * t
    T = np.zeros((t.size, 3, 3))
    T[:, 0, 0] = T[:, 1, 1] = np.cos(th)
    T[:, 0, 1], T[:, 1, 0] = -np.sin(th), np.sin(th)
    T[:, 2, 2] = 1.0
    T[:, 0, 2] = 0.5
    return T @ M @ np.linalg.inv(T)


def test_block_validity_through_a_turning_point_of_the_block():
    t = np.linspace(0.0, 2.0, 402)  # no grid point exactly at the turning point t = 1
    fam = modal_family(t, _turning_family(t), output=0)
    assert np.allclose(fam.block_validity([0, 1, 2]), fam.validity)
    r = fam.block_validity([0])[:, 0]
    near = np.abs(t - 1.0) < 0.02
    # the slow pair's own eigenvectors are singular at the turning point; the block term
    # -w'^T P v' (module notes) stays finite and smooth through it
    assert np.all(np.isfinite(r)) and np.max(np.abs(np.diff(r))) < 0.05 * r.max()
    assert np.ptp(r[near]) < 0.02 * r.max()
    # away from it the block term is sqrt|sum_j C_0j C_j0| over the pair
    C = fam.couplings
    far = np.abs(t - 1.0) > 0.3
    block = np.sqrt(np.abs(C[:, 0, 1] * C[:, 1, 0] + C[:, 0, 2] * C[:, 2, 0]))
    block /= np.abs(fam.eigenvalues[:, :1] - fam.eigenvalues[:, 1:]).min(axis=1)
    own = np.abs(fam.correction[:, 0]) / fam.separation[:, 0]
    assert np.allclose(r[far], np.maximum(own, block)[far], rtol=1e-4)


def test_slow_correction_is_gauge_covariant():
    # v -> g v changes c by g'/g, so the transported vector exp(-int c) v is the same in every
    # gauge up to its value at t0: the component and the reference gauge must agree on it.
    t = np.linspace(0.0, 20.0, 801)
    R = _rot(0.6 * np.sin(0.05 * t))
    A = R @ np.diag([-1.0, -0.2]) @ np.swapaxes(R, 1, 2)
    transported = []
    for gauge in ("component", "reference"):
        fam = modal_family(t, A, output=[0, 1], gauge=gauge)
        factor = np.exp(-cumulative_trapezoid(fam.correction, t, axis=0, initial=0.0))
        vec = fam.right * factor[:, None, :]
        transported.append(vec / vec[:1, [0, 1], [0, 1]][:, None, :])  # v_i(t0) = e_i
    # trapezoid error h^2 T max|c''| / 12 ~ 6e-4 * 20 * 2e-4 / 12 ~ 2e-7 on c ~ 0.02 /s
    assert np.all(np.isfinite(transported))
    np.testing.assert_allclose(transported[0], transported[1], rtol=0, atol=1e-6)
    assert fam.gauge == "reference" and np.all(fam.output == -1)
    np.testing.assert_allclose(fam.alignment[0], 1.0, atol=1e-15)


def test_unknown_modal_option_is_named():
    t = np.linspace(0.0, 1.0, 5)
    A = np.broadcast_to(np.diag([-1.0, -2.0]), (5, 2, 2))
    for kw, bad in (("gauge", "unit"), ("left", "pinv"), ("derivative", "fd")):
        with pytest.raises(ValueError, match=f"{kw}='{bad}' must be one of"):
            modal_family(t, A, **{kw: bad})
