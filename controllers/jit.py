r"""Compiled kernels of the controllers' batched laws, where numba is installed.

Each kernel does, element by element, the IEEE float64 operations of the numpy code it stands
for, on the same operands in the same order, compiled without ``fastmath`` (so LLVM never
contracts a product and a sum into an FMA): the same bits, in one compiled call instead of a
numpy call per operation.

* :func:`pitch_actions`: :func:`controllers.policies._pitch_actions` of a batch.
* :func:`table_pitch_actions`: the same law with each row's gains looked up in a table of
  every row at every step (:class:`controllers.joint_feedback.JointFeedback`).
* :func:`tanh_rows`: :func:`controllers.rl.actor.tanh` of a 2-D array (the C library's
  ``exp``, which numpy's float64 ``exp`` also calls where it has no vectorised one of its
  own: everywhere but on AVX-512).
* :func:`riccati_2x1`: the backward recursion of
  :func:`controllers.design.lqr._riccati_2x1`, a compiled loop over the steps.

numba is the optional ``fast`` extra (installed by ``make``). Without it, or with
``HYPERGYM_NUMBA=0``, :data:`hypergym.compiled.ENABLED` is false and the numpy code runs,
with the same numbers (``tests/test_jit.py``). The compiled code is cached next to the module
(``cache=True``): the first run after an install or an edit compiles it (about 2 s for the
env's and these).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hypergym.compiled import ENABLED, njit

__all__ = ["ENABLED", "pitch_actions", "riccati_2x1", "table_pitch_actions", "tanh_rows"]



@njit(cache=True)
def _pitch_law(k_alpha: float, k_q: float, o_alpha: Any, o_q: Any, delta_max: float,
               deg: float) -> Any:  # pragma: no cover - compiled
    """One row of ``_pitch_actions``: ``clip(-(k_a o_a + k_q o_q) deg / delta_max, -1, 1)``.

    The observations cast to float64, the command rounded to float32 once.
    """
    d = k_alpha * np.float64(o_alpha) + k_q * np.float64(o_q)
    d = -d
    d = d * deg
    d = d / delta_max
    if d < -1.0:  # np.maximum and np.minimum: a NaN stays NaN
        d = np.float64(-1.0)
    if d > 1.0:
        d = np.float64(1.0)
    return np.float32(d)


@njit(cache=True)
def pitch_actions(K: Any, obs: Any, delta_max: float, deg: float,
                  out: Any) -> None:  # pragma: no cover - compiled
    """``out[i, 0]``: the pitch law of row ``i`` with its gains ``K[i] (2,)``."""
    for i in range(K.shape[0]):
        out[i, 0] = _pitch_law(K[i, 0], K[i, 1], obs[i, 0], obs[i, 1], delta_max, deg)


@njit(cache=True)
def riccati_2x1(Ph: Any, G: Any, q11: float, q12: float, q22: float, r: float, P: Any,
                K: Any) -> None:  # pragma: no cover - compiled
    """The recursion of :func:`controllers.design.lqr._riccati_2x1`, plant by plant."""
    M, N = G.shape[0], G.shape[1]
    for i in range(M):
        p11, p12, p22 = P[i, N, 0, 0], P[i, N, 0, 1], P[i, N, 1, 1]
        for k in range(N - 1, -1, -1):
            a, b, c, d = Ph[i, k, 0, 0], Ph[i, k, 0, 1], Ph[i, k, 1, 0], Ph[i, k, 1, 1]
            g1, g2 = G[i, k, 0], G[i, k, 1]
            pg1 = p11 * g1 + p12 * g2
            pg2 = p12 * g1 + p22 * g2
            gpg = g1 * pg1 + g2 * pg2
            gpf1 = pg1 * a + pg2 * c
            gpf2 = pg1 * b + pg2 * d
            s = r + gpg
            k1 = gpf1 / s
            k2 = gpf2 / s
            a11 = a - g1 * k1
            a12 = b - g1 * k2
            a21 = c - g2 * k1
            a22 = d - g2 * k2
            b11 = p11 * a11 + p12 * a21
            b12 = p11 * a12 + p12 * a22
            b21 = p12 * a11 + p22 * a21
            b22 = p12 * a12 + p22 * a22
            n11 = q11 + a * b11 + c * b21
            n12 = q12 + a * b12 + c * b22
            n21 = q12 + b * b11 + d * b21
            n22 = q22 + b * b12 + d * b22
            p11 = n11
            p12 = 0.5 * (n12 + n21)
            p22 = n22
            K[i, k, 0, 0] = k1
            K[i, k, 0, 1] = k2
            P[i, k, 0, 0] = p11
            P[i, k, 0, 1] = p12
            P[i, k, 1, 0] = p12
            P[i, k, 1, 1] = p22


@njit(cache=True)
def table_pitch_actions(table: Any, bits: Any, t_bits: Any, obs: Any, delta_max: float,
                        deg: float, out: Any) -> bool:  # pragma: no cover - compiled
    """:func:`pitch_actions` of row ``i`` with the gains ``table[k_i, i, 0]`` of its step.

    ``k_i`` is the step whose time has the bits ``t_bits[i]`` (``bits``: the step times'
    bits, increasing as the times are), as :meth:`controllers.policies.StepTimes.steps` finds
    it; False (``out`` unusable) if a row's time is no step's.
    """
    n = bits.shape[0]
    for i in range(t_bits.shape[0]):
        # the times are positive or zero, so their bits increase with them: a binary search
        k = np.searchsorted(bits, t_bits[i])
        if k >= n or bits[k] != t_bits[i]:
            return False
        out[i, 0] = _pitch_law(table[k, i, 0, 0], table[k, i, 0, 1], obs[i, 0], obs[i, 1],
                               delta_max, deg)
    return True


@njit(cache=True)
def tanh_rows(v: Any, out: Any) -> None:  # pragma: no cover - compiled
    """``out = sign(v) (1 - e) / (e + 1)`` with ``e = exp(-2 |v|)``, for a 2-D ``v``.

    The operations of :func:`controllers.rl.actor.tanh`, element by element.
    """
    n, m = v.shape
    for i in range(n):
        for j in range(m):
            x = v[i, j]
            e = math.exp(-2.0 * abs(x))
            out[i, j] = math.copysign((1.0 - e) / (e + 1.0), x)
