"""Arithmetic kernels of the env core: one step and the costs of a batch, row by row.

Row ``i`` of every result depends on row ``i`` of the inputs only, through one fixed sequence
of floating-point operations whatever the batch size, so ``N`` environments reproduce ``N``
environments of one bit for bit (:mod:`hypergym.envs.core`):

* two-state plants: :func:`pair_advance` and :func:`pair_cost`, written entry by entry with
  plain operators, which work alike on Python floats (the scalar env) and numpy columns;
* larger plants: :func:`step_rows` and :func:`quadratic_rows`, numpy's einsum loops (never one
  BLAS call over the batch, whose ``gemm`` rounds differently from ``gemv``).

The scalar env runs the larger plants on Python floats too, through :func:`float_matvec` and
:func:`float_quadratic`: generated functions that add the products in the order of numpy's
einsum loop (:func:`lane_order`), so that they round exactly as :func:`step_rows` and
:func:`quadratic_rows` do. That order belongs to the numpy build (its SIMD width), so
:func:`einsum_order_holds` checks it once per process on seeded random data; where it does not
hold, the scalar env steps through the einsum kernels instead.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["diagonal_quadratic", "einsum", "einsum_order_holds", "float_inside", "float_matvec",
           "float_observer", "float_quadratic", "lane_order", "pair_advance", "pair_cost",
           "quadratic_rows", "step_rows", "step_tuples"]

FloatArray = NDArray[np.float64]

try:  # np.einsum without its dispatch (optimize=False calls exactly this), a few us a call
    from numpy._core._multiarray_umath import c_einsum as einsum
except ImportError:  # pragma: no cover - another numpy layout
    einsum = np.einsum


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
    if len(v) == 1:  # the same sums, unrolled for the commonest case (one input, no gusts)
        v0 = v[0]
        return (r0[0] * x0 + r0[1] * x1 + r0[2] * v0, r1[0] * x0 + r1[1] * x1 + r1[2] * v0)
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
    return einsum("nij,nj->ni", M, z)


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
    return einsum("ni,ni->n", einsum("ij,nj->ni", W, x), x)


# ----------------------------------------------------------------- einsum's order, on floats
_LANES = 2
"""Doubles per SIMD register of numpy's baseline einsum loop (128 bits on x86-64-v2)."""
_UNROLL = 4
"""Registers per iteration of its unrolled main loop."""


def lane_order(length: int) -> tuple[tuple[int, ...], ...]:
    """The order in which numpy's einsum loop adds the ``length`` products of a dot product.

    Each of ``_LANES`` accumulators starts at ``+0.0`` and adds its products in the order
    returned (``acc = a_j * b_j + acc``); the result is the accumulators summed left to right.
    The main loop takes ``_LANES * _UNROLL`` products per iteration, last register first; the
    tail takes one register at a time.

    Parameters
    ----------
    length : int
        Number of products.

    Returns
    -------
    tuple of tuple of int
        The product indices of each accumulator, in order of addition.
    """
    lanes: list[list[int]] = [[] for _ in range(_LANES)]
    block = _LANES * _UNROLL
    i = 0
    while length - i >= block:
        for reg in reversed(range(_UNROLL)):
            for lane in range(_LANES):
                lanes[lane].append(i + reg * _LANES + lane)
        i += block
    while i < length:
        for lane in range(_LANES):
            if i + lane < length:
                lanes[lane].append(i + lane)
        i += _LANES
    return tuple(tuple(lane) for lane in lanes)


def _dot_source(terms: Sequence[tuple[str, str] | None], length: int) -> str:
    """A Python expression of a dot product of ``length`` terms, in einsum's order.

    ``terms[j]`` is the pair of operand expressions of product ``j``, or None to skip a
    product known to be an exact zero (an accumulator starts at ``+0.0`` and so never holds
    ``-0.0``: adding a zero product leaves it unchanged).
    """
    lanes = []
    for order in lane_order(length):
        acc = "0.0"
        for j in order:
            term = terms[j]
            if term is not None:
                acc = f"({term[0]} * {term[1]} + {acc})"
        lanes.append(acc)
    return " + ".join(lanes)


def step_tuples(rows: FloatArray) -> list[tuple[float, ...]]:
    """Each step's matrix of ``rows`` as one flat tuple of Python floats, in row order.

    Parameters
    ----------
    rows : ndarray, shape (c, n, w)
        The matrices of ``c`` steps (a chunk of a transition table).

    Returns
    -------
    list of tuple
        ``c`` tuples of ``n * w`` floats.

    Notes
    -----
    Tuples, not nested lists: the cyclic garbage collector stops tracking a tuple of floats at
    its first pass, so a held chunk never reaches the old generation. Nested lists did, and
    every few chunks they triggered a full collection over all of the process's objects.
    """
    c = rows.shape[0]
    return list(zip(*rows.reshape(c, -1).T.tolist(), strict=True))


@lru_cache(maxsize=32)
def float_matvec(n_rows: int, length: int) -> Callable[[Sequence[float], Sequence[float]],
                                                        tuple[float, ...]]:
    """``M z`` on Python floats, rounded as :func:`step_rows` rounds one row.

    Parameters
    ----------
    n_rows, length : int
        Shape of ``M``.

    Returns
    -------
    callable
        ``f(M, z) -> tuple`` of ``n_rows`` floats, ``M`` the ``n_rows`` rows of ``length``
        floats flattened in row order (one of :func:`step_tuples`' tuples) and ``z`` a
        sequence of ``length`` floats (SI).
    """
    zs = [f"z{j}" for j in range(length)]
    lines = ["def matvec(M, z):", f"    {', '.join(zs)}, = z"]
    for i in range(n_rows):
        terms = [(f"M[{i * length + j}]", zs[j]) for j in range(length)]
        lines.append(f"    y{i} = {_dot_source(terms, length)}")
    lines.append(f"    return ({', '.join(f'y{i}' for i in range(n_rows))},)")
    scope: dict[str, Any] = {}
    exec("\n".join(lines), scope)
    fn: Callable[[Sequence[float], Sequence[float]], tuple[float, ...]] = scope["matvec"]
    return fn


def float_quadratic(W: FloatArray) -> Callable[[Sequence[float]], float]:
    """``x' W x`` on Python floats, rounded as :func:`quadratic_rows` rounds one row.

    The exact zeros of ``W`` are skipped, which changes nothing for a finite ``x``
    (:func:`_dot_source`).

    Parameters
    ----------
    W : ndarray, shape (n, n)
        Weight matrix (inverse squared units of ``x``).

    Returns
    -------
    callable
        ``f(x) -> float`` for a sequence ``x`` of ``n`` floats.
    """
    W = np.asarray(W, dtype=np.float64)
    n = W.shape[0]
    xs = [f"x{j}" for j in range(n)]
    lines = ["def quadratic(x):", f"    {', '.join(xs)}, = x"]
    for i in range(n):
        terms: list[tuple[str, str] | None] = [
            None if W[i, j] == 0.0 else (repr(float(W[i, j])), xs[j]) for j in range(n)]
        lines.append(f"    y{i} = {_dot_source(terms, n)}")
    lines.append(f"    return {_dot_source([(f'y{i}', xs[i]) for i in range(n)], n)}")
    scope: dict[str, Any] = {"inf": math.inf, "nan": math.nan}
    exec("\n".join(lines), scope)
    fn: Callable[[Sequence[float]], float] = scope["quadratic"]
    return fn


def diagonal_quadratic(d: FloatArray) -> Callable[[FloatArray], FloatArray]:
    """``x' diag(d) x`` of every row of a batch, rounded as :func:`quadratic_rows` rounds it.

    For non-negative weights only (not even ``-0.0``). Each product is ``(d_j x_j) x_j``, which
    is then never ``-0.0``; so the ``+0.0`` that starts each of einsum's accumulators, and the
    empty accumulators, change nothing, and the products are summed in :func:`lane_order`'s
    order alone: two passes over the batch and ``n - 1`` column additions, against ``4 n``
    passes for :func:`float_quadratic` applied to columns. Zero weights are skipped, as
    :func:`float_quadratic` skips them (the same for a finite ``x``).

    Parameters
    ----------
    d : ndarray, shape (n,)
        The weights (inverse squared units of ``x``), each ``>= +0.0``.

    Returns
    -------
    callable
        ``f(x) -> ndarray (N,)`` for ``x`` of shape ``(N, n)``.
    """
    d = np.array(d, dtype=np.float64)
    if np.signbit(d).any():
        raise ValueError(f"diagonal_quadratic needs weights >= +0.0, got {d.tolist()}")
    lanes = [[j for j in order if d[j] != 0.0] for order in lane_order(d.size)]
    lanes = [lane for lane in lanes if lane]
    if len(lanes) == 2 and all(b == a + 1 for a, b in zip(*lanes, strict=False)):
        return _paired_quadratic(d, lanes[0], lanes[1])

    def quadratic(x: FloatArray) -> FloatArray:
        t = x * d
        t *= x
        total = None
        for lane in lanes:
            acc = t[:, lane[0]]
            for j in lane[1:]:
                acc = t[:, j] + acc
            total = acc if total is None else total + acc
        return np.zeros(x.shape[0]) if total is None else np.ascontiguousarray(total)

    return quadratic


def _paired_quadratic(d: FloatArray, lane0: list[int], lane1: list[int]
                      ) -> Callable[[FloatArray], FloatArray]:
    """:func:`diagonal_quadratic` where the two lanes take neighbouring columns side by side.

    Where lane 1 adds column ``j + 1`` whenever lane 0 adds column ``j`` (every weight of a
    pair non-zero), both accumulators advance in one addition of two-column slices, and only
    the columns one lane has past the other's end are added one by one: the same additions.
    """
    both = lane0[:len(lane1)]
    tail0, tail1 = lane0[len(both):], lane1[len(both):]

    def quadratic(x: FloatArray) -> FloatArray:
        t = x * d
        t *= x
        acc = t[:, both[0]:both[0] + 2]
        for j in both[1:]:
            acc = t[:, j:j + 2] + acc
        a0, a1 = acc[:, 0], acc[:, 1]
        for j in tail0:
            a0 = t[:, j] + a0
        for j in tail1:
            a1 = t[:, j] + a1
        return a0 + a1

    return quadratic


@lru_cache(maxsize=1)
def einsum_order_holds(max_length: int = 40, trials: int = 16) -> bool:
    """Whether this numpy's einsum adds products in :func:`lane_order`'s order.

    Compares :func:`float_matvec` and :func:`float_quadratic` with :func:`step_rows` and
    :func:`quadratic_rows` bit for bit on seeded random operands of every length up to
    ``max_length``, spread over many binades so that any other order would round differently.
    """
    rng = np.random.default_rng(20261216)
    for length in range(1, max_length + 1):
        f = float_matvec(1, length)
        for _ in range(trials):
            M = rng.standard_normal((1, 1, length)) * np.exp2(rng.integers(-30, 30, (1, 1, length)))
            z = rng.standard_normal((1, length)) * np.exp2(rng.integers(-30, 30, (1, length)))
            if f(M[0, 0].tolist(), z[0].tolist())[0] != step_rows(M, z)[0, 0]:
                return False
        if length <= 12:
            W = rng.standard_normal((length, length))
            x = rng.standard_normal((1, length))
            if float_quadratic(W)(x[0].tolist()) != quadratic_rows(x, W)[0]:
                return False
    return True


def float_observer(scale: FloatArray, high: FloatArray) -> Callable[[Sequence[float]],
                                                                     list[float]]:
    """The measured part of an observation on Python floats, as the batched core computes it.

    ``v_i = x_i * scale_i`` clipped to ``[-high_i, high_i]``: ``min`` first, then ``max``,
    so that a NaN is observed at ``+high_i`` as with ``np.fmin`` then ``np.maximum``.

    Parameters
    ----------
    scale : ndarray, shape (n,)
        Factors from the state (SI) to the observation's units.
    high : ndarray, shape (n,)
        Bounds of the observed values (observation units).

    Returns
    -------
    callable
        ``f(x) -> list`` of ``n`` floats for a sequence ``x`` of ``n`` floats.
    """
    n = len(scale)
    lines = ["def observe(x):", f"    {', '.join(f'x{i}' for i in range(n))}, = x"]
    for i, (f, h) in enumerate(zip(np.asarray(scale, float).tolist(),
                                   np.asarray(high, float).tolist(), strict=True)):
        lines += [f"    v{i} = x{i} * {f!r}", f"    v{i} = v{i} if v{i} <= {h!r} else {h!r}",
                  f"    v{i} = v{i} if v{i} >= {-h!r} else {-h!r}"]
    lines.append(f"    return [{', '.join(f'v{i}' for i in range(n))}]")
    scope: dict[str, Any] = {"inf": math.inf}
    exec("\n".join(lines), scope)
    fn: Callable[[Sequence[float]], list[float]] = scope["observe"]
    return fn


def float_inside(limits: FloatArray) -> Callable[[Sequence[float]], bool]:
    """Whether a state is within its divergence limits, on Python floats (a NaN is not).

    Parameters
    ----------
    limits : ndarray, shape (n,)
        Divergence limits of the states (SI).

    Returns
    -------
    callable
        ``f(x) -> bool`` for a sequence ``x`` of ``n`` floats.
    """
    lim = np.asarray(limits, float).tolist()
    test = " and ".join(f"abs(x[{i}]) <= {li!r}" for i, li in enumerate(lim))
    scope: dict[str, Any] = {"inf": math.inf}
    exec(f"def inside(x):\n    return {test}", scope)
    fn: Callable[[Sequence[float]], bool] = scope["inside"]
    return fn
