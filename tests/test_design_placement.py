"""Batched pole placement against python-control and exact eigenvalue answers."""

from __future__ import annotations

import control
import numpy as np
import pytest

from controllers.design import placement as pl


@pytest.fixture(scope="module")
def systems():
    """Twelve random 4-state single-input systems whose states span six decades of units."""
    rng = np.random.default_rng(11)
    scale = 10.0 ** rng.uniform(-3, 3, size=(12, 4))
    A = rng.standard_normal((12, 4, 4)) * scale[:, :, None] / scale[:, None, :]
    b = rng.standard_normal((12, 4)) * scale
    return A, b


def _poles(n, rng):
    w = rng.uniform(0.5, 3.0, size=(n, 2))
    s = w * (-0.6 + 0.8j)
    return np.stack([s[:, 0], s[:, 0].conj(), s[:, 1], s[:, 1].conj()], axis=-1)


def test_acker_places_the_poles_as_python_control_does(systems):
    A, b = systems
    poles = _poles(len(A), np.random.default_rng(2))
    K = pl.acker(A, b, pl.characteristic_polynomial(poles), np.abs(poles[:, 0]))
    for i in range(len(A)):
        ref = control.acker(A[i], b[i][:, None], poles[i])
        # the same gain, to the conditioning of the two computations (python-control's runs
        # in the raw units; measured 6.5e-14 relative, entry by entry, on these systems)
        np.testing.assert_allclose(K[i], np.asarray(ref).ravel(), rtol=1e-9)
        got = np.sort_complex(np.linalg.eigvals(A[i] - np.outer(b[i], K[i])))
        np.testing.assert_allclose(got, np.sort_complex(poles[i]), rtol=1e-8)


def test_the_polynomials_have_the_poles_as_roots():
    poles = _poles(5, np.random.default_rng(3))
    c = pl.characteristic_polynomial(poles)
    for i in range(5):
        np.testing.assert_allclose(np.sort_complex(np.roots(c[i])), np.sort_complex(poles[i]),
                                   rtol=1e-12)
    a, b = pl.pair_coefficients(np.array([[-1.0, -3.0]]))
    assert (a[0], b[0]) == (4.0, 3.0)  # (s + 1)(s + 3)


def test_modal_place_moves_the_fast_pair_and_keeps_the_rest():
    # a fast pair -0.5 +- 3j and a slow pair -0.1 +- 0.5j, in random coordinates
    rng = np.random.default_rng(5)
    blocks = np.zeros((8, 4, 4))
    blocks[:, :2, :2] = [[-0.5, 3.0], [-3.0, -0.5]]
    blocks[:, 2:, 2:] = [[-0.1, 0.5], [-0.5, -0.1]]
    V = rng.standard_normal((8, 4, 4))
    A = V @ blocks @ np.linalg.inv(V)
    b = rng.standard_normal((8, 4))
    target = np.tile([-2.0 + 2.0j, -2.0 - 2.0j], (8, 1))
    K = pl.modal_place(A, b, target)
    want = np.sort_complex(np.array([-2.0 + 2.0j, -2.0 - 2.0j, -0.1 + 0.5j, -0.1 - 0.5j]))
    for i in range(len(A)):
        got = np.sort_complex(np.linalg.eigvals(A[i] - np.outer(b[i], K[i])))
        np.testing.assert_allclose(got, want, rtol=1e-8, atol=1e-10)
    with pytest.raises(ValueError, match="nearly\\) double"):
        pl.modal_place(np.eye(4)[None] * -1.0, np.ones((1, 4)), np.array([[-2.0, -3.0]]))


def test_balance_equalises_rows_and_columns(systems):
    A, _ = systems
    s = pl.balance(A, sweeps=30)
    M = A * s[:, None, :] / s[:, :, None]
    off = ~np.eye(4, dtype=bool)
    rows = np.linalg.norm(np.where(off, M, 0.0), axis=2)
    cols = np.linalg.norm(np.where(off, M, 0.0), axis=1)
    np.testing.assert_allclose(rows, cols, rtol=1e-6)
    # and it is a similarity: the eigenvalues stay
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(M)),
                               np.sort_complex(np.linalg.eigvals(A)), rtol=1e-9)


def test_an_uncontrollable_mode_has_zero_modal_controllability():
    A = np.diag([-4.0, -3.0, -2.0, -1.0])[None]
    B = np.array([[[1.0], [1.0], [0.0], [1.0]]])  # the eigenvalue -2 is not reached
    c = pl.modal_controllability(A, B)
    assert c.shape == (1, 2) and c[0, 0] > 0.1 and c[0, 1] == 0.0
