"""Arithmetic kernels of the env core: one step and the costs of a batch, row by row.

Row ``i`` of every result depends on row ``i`` of the inputs only, through one fixed sequence
of floating-point operations whatever the batch size, so ``N`` environments reproduce ``N``
environments of one bit for bit (:mod:`hypergym.envs.core`):

* two-state plants: :func:`pair_advance` and :func:`pair_cost`, written entry by entry with
  plain operators, which work alike on Python floats (the scalar env) and numpy columns;
* larger plants: :func:`step_rows` and :func:`quadratic_rows`, numpy's einsum loops (never one
  BLAS call over the batch, whose ``gemm`` rounds differently from ``gemv``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["pair_advance", "pair_cost", "quadratic_rows", "step_rows"]

FloatArray = NDArray[np.float64]

try:  # np.einsum without its dispatch (optimize=False calls exactly this), a few us a call
    from numpy._core._multiarray_umath import c_einsum as _einsum
except ImportError:  # pragma: no cover - another numpy layout
    _einsum = np.einsum


def pair_advance(r0: Sequence[Any], r1: Sequence[Any], x0: Any, x1: Any,
                 v: Sequence[Any]) -> tuple[Any, Any]:
    """One step of a two-state plant, entry by entry (floats or arrays alike).

    Parameters
    ----------
    r0, r1 : sequence
        Rows of ``[Phi_k, Gamma_k]``: ``2 + len(v)`` entries each.
    x0, x1 : float or ndarray
        The state (SI).
    v : sequence
        The held inputs, then the gusts (SI).

    Returns
    -------
    tuple
        The state after the step, each row summed left to right.
    """
    y0 = r0[0] * x0 + r0[1] * x1
    y1 = r1[0] * x0 + r1[1] * x1
    for j, vj in enumerate(v, 2):
        y0 = y0 + r0[j] * vj
        y1 = y1 + r1[j] * vj
    return y0, y1


def pair_cost(x0: Any, x1: Any, q: tuple[float, float, float]) -> Any:
    """``x' Q x`` of a two-state vector, ``q = (Q00, 2 Q01, Q11)`` (floats or arrays)."""
    return q[0] * x0 * x0 + q[1] * x0 * x1 + q[2] * x1 * x1


def step_rows(M: FloatArray, z: FloatArray) -> FloatArray:
    r"""Advance a batch of discrete systems one step each: ``x'_i = M_i z_i``.

    Parameters
    ----------
    M : ndarray, shape (N, n, n + m)
        ``[Phi_k, Gamma_k]`` of each system at its own step.
    z : ndarray, shape (N, n + m)
        ``[x; u; w]`` of each system: state (SI), held inputs (N, rad) and gusts (m/s, rad/s).

    Returns
    -------
    ndarray, shape (N, n)
        The states after the step (SI). Row ``i`` is summed in an order fixed by ``n + m``
        alone, whatever ``N``: ``step_rows(M, z)[i]`` equals
        ``step_rows(M[i:i + 1], z[i:i + 1])[0]`` exactly.
    """
    return _einsum("nij,nj->ni", M, z)


def quadratic_rows(x: FloatArray, W: FloatArray) -> FloatArray:
    r"""Quadratic forms ``x_i^T W x_i`` of a batch of vectors, row by row.

    Parameters
    ----------
    x : ndarray, shape (N, n)
        Vectors (SI: states or inputs).
    W : ndarray, shape (n, n)
        Weight matrix (inverse squared units of ``x``).

    Returns
    -------
    ndarray, shape (N,)
        The forms (dimensionless for Bryson weights). As for :func:`step_rows`, row ``i``
        does not depend on ``N`` or on the other rows, bit for bit.
    """
    return _einsum("ni,ni->n", _einsum("ij,nj->ni", W, x), x)
