"""Tests of controllers.gms.tracking: branches, pairs and assignments against exact answers."""

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from controllers.gms.tracking import (
    assign_nearest,
    conjugate_partners,
    initial_order,
    pair_separation,
    track_branches,
)


def test_tracking_keeps_conjugate_pairs_through_a_split():
    # pair -0.1 +- j(1 - t) turning into two real roots after t = 1, plus a real mode
    t = np.linspace(0.0, 2.0, 81)
    lam = []
    for ti in t:
        d = 1.0 - ti
        pair = [-0.1 + 1j * d, -0.1 - 1j * d] if d > 0 else [-0.1 + d, -0.1 - d]
        vals = np.array([*pair, -3.0 + 0j])
        lam.append(vals[np.random.default_rng(int(ti * 100)).permutation(3)])
    lam = np.array(lam)
    perm = track_branches(lam, t, predictor="linear", pairs=True)
    tracked = np.take_along_axis(lam, perm, axis=1)
    assert np.allclose(tracked[:, 0], -3.0)
    early = t < 1.0
    assert np.allclose(tracked[early, 1], np.conj(tracked[early, 2]))
    sep = pair_separation(tracked)
    assert np.argmin(sep[:, 1]) == np.argmin(np.abs(t - 1.0))


def test_tracking_follows_branches_not_lapack_order():
    rng = np.random.default_rng(7)
    t = np.linspace(0.0, 1.0, 201)
    branches = np.stack([2.0 - 3.0 * t + 0.5j, 1j * (1 + t), -1j * (1 + t), -1.2 + 2.0 * t],
                        axis=1)  # branches 0 and 3 pass through each other's real parts
    shuffled = np.array([row[rng.permutation(4)] for row in branches])
    perm = track_branches(shuffled)
    tracked = np.take_along_axis(shuffled, perm, axis=1)
    order = np.argsort([-abs(b) for b in branches[0]], kind="stable")
    np.testing.assert_array_equal(tracked, branches[:, order])


def test_linear_prediction_follows_crossing_real_branches():
    # two real branches crossing at t = 0.5 (slopes +-2): the previous value cannot tell them
    # apart at the crossing, the linear prediction carries each through it
    t = np.linspace(0.0, 1.0, 41)
    branches = np.stack([1.0 - 2.0 * t, -1.0 + 2.0 * t], axis=1).astype(complex)
    rng = np.random.default_rng(3)
    shuffled = np.array([row[rng.permutation(2)] for row in branches])
    tracked = np.take_along_axis(shuffled, track_branches(shuffled, t, predictor="linear"), axis=1)
    order = [0, 1] if tracked[0, 0] == branches[0, 0] else [1, 0]
    np.testing.assert_array_equal(tracked, branches[:, order])
    held = np.take_along_axis(shuffled, track_branches(shuffled), axis=1)
    assert np.any(held[:, 0].real[-1] * tracked[:, 0].real[-1] < 0)  # previous value swaps


def test_assign_nearest_equals_the_hungarian_optimum():
    # independent answer: scipy's Hungarian method row by row, on random clustered values
    rng = np.random.default_rng(11)
    target = rng.normal(size=(300, 5)) + 1j * rng.normal(size=(300, 5))
    values = target[:, ::-1] + 0.4 * (rng.normal(size=(300, 5)) + 1j * rng.normal(size=(300, 5)))
    perm = assign_nearest(values, target)
    for m in range(300):
        cost = np.abs(target[m][:, None] - values[m][None, :])
        best = cost[np.arange(5), linear_sum_assignment(cost)[1]].sum()
        assert sorted(perm[m].tolist()) == list(range(5))
        assert cost[np.arange(5), perm[m]].sum() == pytest.approx(best, rel=1e-14)


def test_reference_matching_and_initial_orders():
    lam = np.array([[-1.0 + 0j, 2.0 + 1j, 2.0 - 1j, 0.5 + 0j]])
    np.testing.assert_array_equal(initial_order(lam[0]), [1, 2, 0, 3])  # |k| down, +imag first
    np.testing.assert_array_equal(lam[0, initial_order(lam[0], "real")], np.sort_complex(lam[0]))
    ref = lam[:, [3, 0, 2, 1]] + 0.01
    np.testing.assert_array_equal(track_branches(lam, reference=ref), [[3, 0, 2, 1]])
    np.testing.assert_array_equal(conjugate_partners(lam[0]), [0, 2, 1, 3])
    np.testing.assert_array_equal(pair_separation(np.array([1.0, 1.5, 3.0])), [0.5, 0.5, 1.5])


def test_bad_tracking_input_is_named():
    with pytest.raises(ValueError, match="values must have shape"):
        track_branches(np.zeros(3))
    with pytest.raises(ValueError, match="predictor='cubic'"):
        track_branches(np.zeros((3, 2)), predictor="cubic")
    with pytest.raises(ValueError, match="reference has shape"):
        track_branches(np.zeros((3, 2)), reference=np.zeros((3, 3)))
    with pytest.raises(ValueError, match="order='size'"):
        initial_order(np.zeros(2, complex), "size")
