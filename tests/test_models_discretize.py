"""The exact ZOH of :mod:`hypergym.models.discretize` against independent answers: expm,
40-digit mpmath, quadrature; batching and the lazy chunked table.

Numbers measured here are printed (run with ``-s``).
"""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest
from scipy.integrate import quad_vec
from scipy.linalg import expm

from hypergym.models.discretize import (
    ARRAY_CHUNKS,
    CHUNK,
    EpisodeGrid,
    LazyTransitions,
    expm_stack,
    zoh,
    zoh_entries,
)
from hypergym.models.minor_circle import minor_circle_ltv
from hypergym.trajectories import cached_profile


@pytest.fixture(scope="module")
def ltv():
    return minor_circle_ltv(cached_profile(0.5, 1e-3, None))


# ------------------------------------------------------------------- two states: closed form
@pytest.mark.parametrize("h", [1e-3, 0.1, 1.0, 5.0])
def test_zoh_equals_matrix_exponential_of_augmented_system(h):
    """Against scipy's expm of the 6x6 augmented matrix, and 40-digit mpmath for a few."""
    rng = np.random.default_rng(1)
    A = rng.normal(size=(300, 2, 2))
    G = rng.normal(size=(300, 2, 4))
    Phi, Gamma = zoh(A, G, h)
    M = np.zeros((300, 6, 6))
    M[:, :2, :2], M[:, :2, 2:] = A, G
    ref = expm(M * h)[:, :2]
    got = np.concatenate([Phi, Gamma], axis=-1)
    rel = np.max(np.abs(got - ref) / np.max(np.abs(ref), axis=(1, 2), keepdims=True), axis=(1, 2))
    mp.mp.dps = 40
    worst = 0.0
    for i in np.argsort(rel)[-3:]:
        E = mp.expm(mp.matrix(M[i] * h))
        exact = np.array([[float(E[r, c]) for c in range(6)] for r in range(2)])
        worst = max(worst, float(np.max(np.abs(got[i] - exact)) / np.max(np.abs(exact))))
    print(f"h={h}: max relative difference to scipy expm {rel.max():.2e}, "
          f"to mpmath {worst:.2e}")
    assert worst < 1e-14
    assert rel.max() < 1e-11  # scipy's own error at h = 5 is about 1e-12


def test_zoh_is_bit_identical_alone_or_in_a_batch():
    rng = np.random.default_rng(2)
    a = rng.normal(size=(4, 50)) * np.array([[1.0], [1.0], [10.0], [0.1]])
    batch = zoh_entries(a[0], a[1], a[2], a[3], 0.7)
    for i in (0, 17, 49):
        alone = zoh_entries(a[0, i], a[1, i], a[2, i], a[3, i], 0.7)
        assert [float(b[i]) for b in batch] == [float(x) for x in alone]
    # and zoh's Gamma = Psi G, formed entry by entry
    A = np.moveaxis(a, 0, -1).reshape(50, 2, 2)
    G = rng.normal(size=(50, 2, 3))
    Phi, Gamma = zoh(A, G, 0.7)
    for i in (0, 17, 49):
        P1, G1 = zoh(A[i], G[i], 0.7)
        np.testing.assert_array_equal(Phi[i], P1)
        np.testing.assert_array_equal(Gamma[i], G1)


# -------------------------------------------------------------------- any n: scipy's expm
def test_zoh_equals_exponential_and_quadrature():
    rng = np.random.default_rng(0)
    A = rng.normal(size=(3, 4, 4))
    G = rng.normal(size=(3, 4, 5))
    Phi, Gamma = zoh(A, G, 0.3)
    for a, g, ph, ga in zip(A, G, Phi, Gamma, strict=True):
        np.testing.assert_allclose(ph, expm(0.3 * a), rtol=1e-13, atol=1e-14)
        integral, _ = quad_vec(lambda s, a=a: expm(s * a), 0.0, 0.3, epsabs=1e-14)
        # quadrature of the exponential: ~1e-13 of the entries
        np.testing.assert_allclose(ga, integral @ g, rtol=1e-10, atol=1e-12)


def test_zoh_rejects_bad_input():
    with pytest.raises(ValueError, match="dt"):
        zoh(np.eye(2)[None], np.ones((1, 2, 1)), -1.0)
    with pytest.raises(ValueError, match="finite"):
        zoh(np.full((1, 2, 2), np.nan), np.ones((1, 2, 1)), 0.1)
    with pytest.raises(ValueError, match=r"\(\.\.\., n, n\)"):
        zoh(np.ones((1, 2, 3)), np.ones((1, 2, 1)), 0.1)


# ------------------------------------------------------------------------------- lazy table
def test_lazy_chunks_are_the_table_whatever_the_order(ltv):
    n = 3 * CHUNK + 5
    grid = EpisodeGrid(0.0, 0.05, n)

    def model(k):
        A, B = ltv.matrices(grid.midpoints(k), "lat")
        return A, B, None

    full_Phi, full_Gamma = zoh(*model(np.arange(n))[:2], 0.05)
    lazy = LazyTransitions(model, grid)
    for k in (2 * CHUNK + 3, 7, n - 1, CHUNK):  # chunks computed out of order
        row = lazy.row(k)
        np.testing.assert_array_equal(row[:, :4], full_Phi[k])
        np.testing.assert_array_equal(row[:, 4:], full_Gamma[k])
    Phi, Gamma = lazy.table()
    np.testing.assert_array_equal(Phi, full_Phi)
    np.testing.assert_array_equal(Gamma, full_Gamma)
    assert Gamma.shape[-1] == 2 and Phi.shape[0] == n and lazy.n_steps == n


def test_the_whole_table_is_its_chunks_over_several_calls(ltv):
    """A table longer than one call of array() (ARRAY_CHUNKS chunks): its rows are the
    chunks', computed one at a time."""
    n = ARRAY_CHUNKS * CHUNK + 2 * CHUNK + 9
    grid = EpisodeGrid(0.0, 0.01, n)

    def model(k):
        A, B = ltv.matrices(grid.midpoints(k), "long")
        return A, B, None

    table = LazyTransitions(model, grid, cache=False).array()
    lazy = LazyTransitions(model, grid)
    by_chunk = np.concatenate([lazy.chunk(j) for j in range(lazy.n_chunks)])
    assert table.shape[0] == n and table.tobytes() == by_chunk.tobytes()


@pytest.mark.parametrize("scale", [1e-3, 0.1, 1.0, 10.0, 30.0])
def test_expm_stack_is_scipy_expm_bit_for_bit(scale):
    """The fast loop over a stack runs scipy's own steps: identical bits, or it must fail."""
    rng = np.random.default_rng(int(scale * 1000))
    M = rng.standard_normal((40, 9, 9)) * scale
    M[:20, 5:, :] = 0.0  # the augmented [A G; 0 0] structure of a ZOH
    M[30] = np.triu(M[30])  # triangular and diagonal matrices take scipy's own branches
    M[31] = np.tril(M[31])
    M[32] = np.diag(np.diag(M[32]))
    M[33] = 0.0
    assert expm_stack(M).tobytes() == expm(M).tobytes()
