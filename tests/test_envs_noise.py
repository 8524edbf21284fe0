"""Per-environment noise streams (hypergym.envs.noise) against one stream per environment."""

from __future__ import annotations

import numpy as np

from hypergym.envs.noise import NormalStream, NormalStreams


def test_streams_of_a_batch_are_each_environments_own_through_refills_and_clears():
    """Draws of all environments (at one position: the sliced draw; at several: the indexed
    one), of some of them, and clears of some, past several block refills: environment ``i``
    always gets what its own NormalStream fed the same generator gets, bit for bit."""
    n, shape = 5, (3,)
    seeds = [11, 12, 13, 14, 15]
    batch = NormalStreams(n, shape)
    rngs = [np.random.default_rng(s) for s in seeds]
    own = [NormalStream(shape) for _ in range(n)]
    own_rngs = [np.random.default_rng(s) for s in seeds]
    steps = batch.steps
    plan = ["all"] * (steps + 3) + ["some"] * 7 + ["all"] * (2 * steps) + ["clear"] + \
        ["all"] * (steps + 1) + ["clear-all"] + ["all"] * (steps + 2)
    rng = np.random.default_rng(0)
    for what in plan:
        if what == "all":
            got = batch.next(rngs)
            for i in range(n):
                assert got[i].tobytes() == own[i].next(own_rngs[i]).tobytes()
        elif what == "some":
            idx = np.flatnonzero(rng.random(n) < 0.5)
            got = batch.next(rngs, idx)
            for row, i in zip(got, idx, strict=True):
                assert row.tobytes() == own[i].next(own_rngs[i]).tobytes()
        else:
            idx = np.arange(n) if what == "clear-all" else np.array([1, 3])
            batch.clear(idx)
            for i in idx:
                own[i].clear()


def test_a_draw_of_all_is_a_copy_that_a_refill_leaves_alone():
    batch = NormalStreams(3, (2,))
    rngs = [np.random.default_rng(s) for s in (1, 2, 3)]
    first = batch.next(rngs)
    kept = first.copy()
    for _ in range(3 * batch.steps):
        batch.next(rngs)  # refills the blocks in place
    np.testing.assert_array_equal(first, kept)
