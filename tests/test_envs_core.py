"""The batched core of the environments (:mod:`hypergym.envs.core`): transitions per
environment and arithmetic kernels that do not depend on the batch."""

from __future__ import annotations

import numpy as np
import pytest

from hypergym.envs.core import LTVCore, nominal_transitions, transitions
from hypergym.envs.kernels import pair_advance, quadratic_rows, step_rows
from hypergym.envs.reentry_pitch import ReentryPitchParams
from hypergym.envs.spec import ResetOptions


def test_batched_on_the_fly_equals_tables_bit_for_bit():
    """``N`` environments with their own scale factors step with the transitions of their own
    tables, computed on the fly chunk by chunk; back at the nominal they share one table."""
    spec = ReentryPitchParams(turbulence="severe").spec()
    plant = spec.plant
    rng = np.random.default_rng(3)
    n = 5
    scales = np.exp(rng.uniform(-0.2, 0.2, size=(6, n)))
    core = LTVCore(spec, n, per_env_chunks=True)
    core.rngs = [np.random.default_rng(i) for i in range(n)]
    keys = plant.scale_keys
    # +-20 % on every factor, beyond some documented ranges: set directly, not as options
    core.reset(core.all, [ResetOptions(dict(zip(keys, scales[:, i].tolist(), strict=True)),
                                       None, None) for i in range(n)])
    assert not core.is_nominal.any()
    k = rng.integers(0, plant.grid.n_steps, size=n)
    c = core.load_chunks(k)
    for i in range(n):
        s = tuple(float(v) for v in scales[:, i])
        np.testing.assert_array_equal(core.scales[i], s)
        row = transitions(plant, s, True, cache=False).row(int(k[i]))
        np.testing.assert_array_equal(c[i], row)
        Phi, Gamma = transitions(plant, s, True).table()
        np.testing.assert_array_equal(row, np.concatenate([Phi[k[i]], Gamma[k[i]]], axis=-1))
    core.reset(core.all, [spec.parse_options(None)] * n)
    assert core.is_nominal.all()
    np.testing.assert_array_equal(core.load_chunks(k), nominal_transitions(plant, True).array()[k])


def test_the_batched_core_does_not_depend_on_the_batch():
    """Row i of every batched product is the same for a batch of N and for a batch of one."""
    rng = np.random.default_rng(0)
    for n, c in ((4, 9), (8, 17), (4, 6)):
        M, z = rng.standard_normal((257, n, c)), rng.standard_normal((257, c))
        W = rng.standard_normal((n, n))
        full, quad = step_rows(M, z), quadratic_rows(z[:, :n], W)
        for i in (0, 100, 256):
            np.testing.assert_array_equal(full[i], step_rows(M[i:i + 1], z[i:i + 1])[0])
            np.testing.assert_array_equal(quad[i], quadratic_rows(z[i:i + 1, :n], W)[0])
    # the two-state kernel, on numpy columns and on Python floats alike
    M, z = rng.standard_normal((257, 2, 6)), rng.standard_normal((257, 6))
    y0, y1 = pair_advance([M[:, 0, j] for j in range(6)], [M[:, 1, j] for j in range(6)],
                          z[:, 0], z[:, 1], [z[:, j] for j in range(2, 6)])
    for i in (0, 100, 256):
        r0, r1 = M[i].tolist()
        zi = z[i].tolist()
        assert (float(y0[i]), float(y1[i])) == pair_advance(r0, r1, zi[0], zi[1], zi[2:])


def test_diagonal_costs_of_a_batch_equal_einsum_bit_for_bit():
    from hypergym.envs.core import _diagonal_form
    from hypergym.envs.kernels import einsum_order_holds, quadratic_rows

    rng = np.random.default_rng(7)
    for n in (2, 3, 4, 8):
        W = np.diag(rng.random(n) * np.exp2(rng.integers(-10, 10, n)))
        W[0, 0] = 0.0  # a zero weight too
        x = rng.standard_normal((513, n)) * np.exp2(rng.integers(-40, 40, (513, n)))
        x[5] = 0.0
        x[6, 0] = -0.0
        f = _diagonal_form(W)
        if not einsum_order_holds():
            assert f is None
            continue
        got = np.asarray(f(x))
        want = quadratic_rows(x, W)
        assert np.array_equal(got, want) and not np.signbit(got).any()
    assert _diagonal_form(np.ones((3, 3))) is None  # a full matrix stays with einsum
    assert _diagonal_form(np.eye(1)) is None
    assert _diagonal_form(np.diag([1.0, -0.0])) is None  # a signed zero weight too


@pytest.mark.parametrize("n", [1, 2, 3, 4, 8])
@pytest.mark.parametrize("order", ["C", "F"])
def test_outside_flags_every_state_beyond_its_limit_and_nan(n, order):
    from types import SimpleNamespace

    core = SimpleNamespace(n=n, spec=SimpleNamespace(limits=np.arange(1.0, n + 1.0)))
    rng = np.random.default_rng(n)
    x = np.asarray(rng.uniform(-1.5, 1.5, (64, n)) * np.arange(1.0, n + 1.0), order=order)
    x[3, -1] = np.nan
    x[4] = np.arange(1.0, n + 1.0)  # on the limits: inside
    want = ~(np.abs(x) <= core.spec.limits).all(axis=1)
    got = LTVCore._outside(core, x)  # type: ignore[arg-type]  (needs only n and limits)
    np.testing.assert_array_equal(got, want)
    assert got[3] and not got[4]
    # a row whose free 6-DoF states left their limits is outside as well
    core.nl_outside = np.zeros(64, dtype=bool)
    core._outside = lambda y: LTVCore._outside(core, y)  # type: ignore[arg-type]
    np.testing.assert_array_equal(LTVCore.outside(core, x), want)  # type: ignore[arg-type]
    core.nl_outside[4] = True
    assert LTVCore.outside(core, x)[4]  # type: ignore[arg-type]
