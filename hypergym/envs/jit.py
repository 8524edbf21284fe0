r"""A compiled kernel of the vector env's step, where numba is installed.

Where numba imports, :func:`pair_step` does in one compiled call what
:class:`~hypergym.envs.vector_step.BatchStep` does in some twenty numpy calls for a two-state
plant with one input: the step ``y = r_0 x0 + r_1 x1 + r_2 u (+ r_j w_j)`` summed left to
right as :func:`~hypergym.envs.kernels.pair_advance` sums it, the costs ``(q0 x0) x0 + (q1 x0)
x1 + (q2 x1) x1`` and ``(r u) u``, the reward ``-(c_x + c_u) dt``, the divergence test and the
observation (with its sensor noise and clipping where the spec has them). Every operation is
an IEEE float64 ``*``, ``+``, ``/`` or comparison on the same operands in the same order as
numpy's elementwise loops, compiled without ``fastmath`` (LLVM then never contracts a product
and a sum into an FMA), so the results are the same bits. The gusts' BLAS products and every
random draw stay numpy's.

numba is the optional ``fast`` extra (installed by ``make``). Without it, or with
``HYPERGYM_NUMBA=0``, :data:`hypergym.compiled.ENABLED` is false and the numpy path runs,
with the same numbers (``tests/test_envs_jit.py``; and the vector env is checked against the
scalar one).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hypergym.compiled import ENABLED, njit

__all__ = ["ENABLED", "pair_step"]



@njit(cache=True)
def pair_step(M: Any, slots: Any, nominal: Any, k: Any, chunk: int, z: Any, u: Any, g: Any,
              gust_cols: Any, div: Any, q0: float, q1: float, q2: float, r: float, dt: float,
              limits: Any, to_obs: Any, noisy: bool, noise: Any, s: Any, high: Any, low: Any,
              sched: Any, times: Any, obs: Any, cost_state: Any, cost_control: Any,
              reward: Any, state: Any, t: Any) -> bool:  # pragma: no cover - compiled
    """One step of every row of a two-state, one-input plant; whether every row is inside.

    ``M (n_steps, 2, c)`` nominal transitions, ``slots (N, chunk, 2, c)`` the own chunks
    (rows not ``nominal``), ``z (c, N)`` whose first two rows hold the state (overwritten by
    the new one), ``u (N, 1)`` the held inputs, ``g (N, n_ch)`` the gust filters' outputs
    (their columns ``gust_cols`` divided by ``div[k]``). Fills ``obs (N, n_obs)`` float32,
    ``cost_state``, ``cost_control``, ``reward`` ``(N,)``, ``state (N, 2)`` and ``t (N,)``
    at the steps ``k + 1``.
    """
    N = k.shape[0]
    nw = gust_cols.shape[0]
    n_obs = obs.shape[1]
    inside = True
    for i in range(N):
        ki = k[i]
        R = M[ki] if nominal[i] else slots[i, ki % chunk]
        x0 = z[0, i]
        x1 = z[1, i]
        v = u[i, 0]
        y0 = R[0, 0] * x0 + R[0, 1] * x1
        y1 = R[1, 0] * x0 + R[1, 1] * x1
        y0 = y0 + R[0, 2] * v
        y1 = y1 + R[1, 2] * v
        for j in range(nw):
            wj = g[i, gust_cols[j]] / div[ki, j]
            y0 = y0 + R[0, 3 + j] * wj
            y1 = y1 + R[1, 3 + j] * wj
        z[0, i] = y0
        z[1, i] = y1
        state[i, 0] = y0
        state[i, 1] = y1
        cs = q0 * y0 * y0 + q1 * y0 * y1
        cs = cs + q2 * y1 * y1
        cc = r * v * v
        cost_state[i] = cs
        cost_control[i] = cc
        reward[i] = -(cs + cc) * dt
        if not (abs(y0) <= limits[0] and abs(y1) <= limits[1]):
            inside = False
        t[i] = times[ki + 1]
        for j in range(2, n_obs):
            obs[i, j] = sched[ki + 1, j]
        if noisy:
            for j in range(2):
                y = y0 if j == 0 else y1
                o = (noise[i, j] * s[j] + y) * to_obs[j]
                if not o <= high[j]:  # np.fmin: a NaN gives the bound
                    o = high[j]
                if o < low[j]:
                    o = low[j]
                obs[i, j] = np.float32(o)
        else:
            obs[i, 0] = np.float32(y0 * to_obs[0])
            obs[i, 1] = np.float32(y1 * to_obs[1])
    return inside
