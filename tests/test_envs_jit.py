"""The vector env's compiled step (hypergym.envs.jit) against its numpy path, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from controllers.compare import Scenario
from controllers.compare.scenarios import DISTURBED
from hypergym.envs import jit

pytestmark = pytest.mark.skipif(not jit.ENABLED, reason="numba is not installed (or disabled)")

KINDS = {
    "clean": {},
    "disturbed": DISTURBED,  # gusts, own transitions of every row, sensor noise and clipping
    "noise-only": {"sensor_noise": (1.745e-4, 1.745e-4)},
}


def _fly(kwargs, compiled, monkeypatch, n_env=7, n_steps=600):
    """Steps of a Shuttle vector env (100x compressed, 111 steps an episode) under saturated
    actions: rows 0-2 hold full deflection, which drives them out of their limits
    (terminations), the others random commands past the limits; every row ends (at a limit or
    the end of the profile) and is reset several times."""
    with monkeypatch.context() as m:
        m.setattr(jit, "ENABLED", compiled)
        venv = Scenario("shuttle-x100", "shuttle", compression=100.0,
                        env_kwargs=kwargs).make_vec_env(n_env)
    fast = venv.unwrapped._fast
    assert fast.jit is compiled
    rng = np.random.default_rng(4)
    obs, info = venv.reset(seed=list(range(10, 10 + n_env)))
    out = [obs.tobytes(), info["state"].tobytes()]
    used = 0
    for _ in range(n_steps):
        a = rng.uniform(-3.0, 3.0, size=(n_env, 1)).astype(np.float32)
        a[:3] = 1.0
        obs, r, term, trunc, info = venv.step(a)
        used += fast.fresh
        out += [obs.tobytes(), r.tobytes(), term.tobytes(), trunc.tobytes(),
                info["state"].tobytes(), info["t"].tobytes(), info["controls"].tobytes(),
                info["cost_state"].tobytes(), info["cost_control"].tobytes()]
        out.append((np.count_nonzero(term), np.count_nonzero(trunc)))
    venv.close()
    return out, used


@pytest.mark.parametrize("kind", list(KINDS))
def test_the_compiled_step_is_the_numpy_step_bit_for_bit(kind, monkeypatch):
    ours, used = _fly(KINDS[kind], True, monkeypatch)
    theirs, none = _fly(KINDS[kind], False, monkeypatch)
    assert none == 0 and used > 0
    ends = np.sum([v for v in ours if isinstance(v, tuple)], axis=0)
    assert ends[0] > 0 and ends[1] > 0  # terminations and truncations, then resets, after
    assert used < 600  # which a step takes the numpy path (the rows just reset: blank rows)
    assert ours == theirs


def test_the_compiled_step_is_only_for_two_state_one_input_plants():
    venv = Scenario("mc-lat-fast", "minor-circle", loop="lat", r_bar=0.5,
                    eps=1e-2).make_vec_env(2)
    assert venv.unwrapped._fast.jit is False
    venv.close()
