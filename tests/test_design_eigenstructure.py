"""Eigenstructure assignment (controllers.design.eigenstructure) against exact answers and
python-control."""

import control
import numpy as np
import pytest

from controllers.design.eigenstructure import eigenstructure_place


def _system(seed, k=4, m=2):
    rng = np.random.default_rng(seed)
    return rng.normal(size=(k, k)), rng.normal(size=(k, m))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_full_eigenstructure_gives_back_its_gain(seed):
    """Poles and eigenvectors taken from A - B K0: the whole structure is specified and
    achievable, so the gain is K0 (Moore: n eigenvalues and vectors fix K with V invertible)."""
    A, B = _system(seed)
    K0 = np.random.default_rng(100 + seed).normal(size=(2, 4))
    lam, V0 = np.linalg.eig(A - B @ K0)
    order = np.lexsort((lam.imag < 0, lam.real))  # a complex pole before its conjugate
    lam, V0 = lam[order], V0[:, order]
    # the conjugate of a pair's first pole must come right after it
    i = 0
    while i < 4:
        if lam[i].imag != 0:
            j = i + 1 + int(np.argmin(np.abs(lam[i + 1:] - np.conj(lam[i]))))
            lam[[i + 1, j]], V0[:, [i + 1, j]] = lam[[j, i + 1]], V0[:, [j, i + 1]]
            if lam[i].imag < 0:
                lam[[i, i + 1]], V0[:, [i, i + 1]] = lam[[i + 1, i]], V0[:, [i + 1, i]]
            i += 2
        else:
            i += 1
    res = eigenstructure_place(A, B, lam, V0)
    # K0 of order one through one eigendecomposition and one solve of eigenvector matrices
    # of condition 1e1-1e2: rounding of order 1e-14 x condition, far inside 1e-8
    np.testing.assert_allclose(res.K, K0, rtol=1e-8, atol=1e-9)
    assert res.misfit.max() < 1e-9


@pytest.mark.parametrize("seed", [3, 4])
def test_one_input_is_ackermann(seed):
    """With one input the allowable subspaces are lines: the gain is the unique one, as
    python-control's acker and place give it, whatever the desired vectors."""
    A, b = _system(seed, m=1)
    poles = np.array([-1 + 2j, -1 - 2j, -3.0, -4.0])
    desired = np.random.default_rng(seed).normal(size=(4, 4)) + 0j
    res = eigenstructure_place(A, b, poles, desired)
    # Ackermann's formula goes through the controllability matrix (condition up to 1e4 here)
    np.testing.assert_allclose(res.K[0], np.ravel(control.acker(A, b, poles)), rtol=1e-7)
    np.testing.assert_allclose(res.K[0], np.ravel(control.place(A, b, poles)), rtol=1e-7)


def test_two_inputs_meet_two_specified_entries_of_each_vector_on_a_stack():
    """Two inputs: each eigenvector can meet two specified entries exactly (a decoupling zero
    and a normalisation), on every system of a stack; the closed-loop eigenvalues are the
    targets (against numpy's eigvals), and the stack equals its systems one by one."""
    sys = [_system(s) for s in (5, 6, 7)]
    A = np.stack([a for a, _ in sys])
    B = np.stack([b for _, b in sys])
    poles = np.tile(np.array([-1 + 1j, -1 - 1j, -2.0, -5.0]), (3, 1))
    desired = np.zeros((4, 4), dtype=complex)
    desired[0, 0], desired[0, 2] = 1.0, 1.0  # pair: x0 = 1, x3 = 0
    desired[1, 2], desired[2, 3] = 1.0, 1.0  # real poles: x1 = 1 and x2 = 0, x2 = 1 and x0 = 0
    spec = np.zeros((4, 4), dtype=bool)
    spec[[0, 3], 0] = True
    spec[[1, 2], 2] = True
    spec[[2, 0], 3] = True
    res = eigenstructure_place(A, B, poles, desired, spec)
    assert res.misfit.max() < 1e-10
    for i in range(3):
        got = np.sort_complex(np.linalg.eigvals(A[i] - B[i] @ res.K[i]))
        np.testing.assert_allclose(got, np.sort_complex(poles[i]), atol=1e-9)
        one = eigenstructure_place(A[i], B[i], poles[i], desired, spec)
        np.testing.assert_allclose(one.K, res.K[i], rtol=1e-12, atol=1e-13)


def test_bad_input_is_named():
    A, B = _system(8)
    with pytest.raises(ValueError, match="not its conjugate"):
        eigenstructure_place(A, B, [-1 + 1j, -2, -3, -4], np.eye(4))
    with pytest.raises(ValueError, match="do not agree"):
        eigenstructure_place(A, B, [-1, -2, -3], np.eye(4))
    lam = np.linalg.eigvals(A)
    real = lam[np.abs(lam.imag) == 0]
    if real.size:
        with pytest.raises(ValueError, match="nearly\\) an eigenvalue of A"):
            eigenstructure_place(A, B, [real[0].real, -2.0, -3.0, -4.0], np.eye(4))
    with pytest.raises(ValueError, match="specified has shape"):
        eigenstructure_place(A, B, [-1, -2, -3, -4], np.eye(4), np.ones((3, 3), bool))
