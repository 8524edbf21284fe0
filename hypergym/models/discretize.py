r"""Exact zero-order-hold discretisation of LTV plants on an episode grid.

One module for every plant of hypergym:

* :class:`EpisodeGrid` is the control grid of an episode: start ``t0``, step ``dt`` and the
  number of whole steps to the end of the nominal, computed once (and refused past
  :data:`MAX_STEPS`).
* :func:`zoh` is the exact zero-order hold of ``x' = A x + G v`` for any state dimension
  ``n``: :func:`scipy.linalg.expm` of the augmented matrix, with a closed-form fast path for
  ``n = 2`` (:func:`zoh_entries`, below).
* :class:`LazyTransitions` is the one transition table: a plant's step-midpoint matrices,
  discretised chunk by chunk as an episode reaches them.

ZOH. For ``x' = A x + G v`` with ``v`` held constant over a step ``h`` the exact discrete map is

.. math::

    x_{k+1} = \Phi x_k + \Gamma v_k, \qquad
    \exp\left(\begin{bmatrix} A & G \\ 0 & 0 \end{bmatrix} h\right)
        = \begin{bmatrix} \Phi & \Gamma \\ 0 & I \end{bmatrix}, \qquad
    \Phi = e^{A h}, \quad \Gamma = \Psi G, \quad \Psi = \int_0^h e^{A s}\, ds .

The two-state fast path. When ``A`` is 2x2 the matrix exponential of the augmented system
reduces to two scalar functions. With ``X = A h`` and the Cayley-Hamilton identity
``X^2 = tr(X) X - det(X) I`` every power series in ``X`` is ``c_0 I + c_1 X``;
``phi_1(X) = sum_k X^k / (k+1)!`` (so ``Phi = I + X phi_1(X)`` and ``Psi = h phi_1(X)``) is
evaluated by Horner's rule on the pair ``(c_0, c_1)``:

.. math::

    S \leftarrow I + \frac{X S}{j}: \quad
    (c_0, c_1) \leftarrow \left(1 - \frac{c_1 \det X}{j},\; \frac{c_0 + c_1 \operatorname{tr} X}{j}
    \right), \qquad j = K + 1, \dots, 2 .

When ``||X||_inf > theta`` the step is first divided by ``2^s`` and the pair doubled ``s`` times
(``Phi(2h) = Phi(h)^2``, ``Psi(2h) = (I + Phi(h)) Psi(h)``), scaling and squaring as in any
``expm``. ``theta = 1/2`` and ``K = 13`` terms bound the truncation by
``theta^14 / 15! < 5e-17`` relative, below double-precision rounding. ``Gamma = Psi G`` is
formed entry by entry (``Psi_i0 G_0j + Psi_i1 G_1j``), never through BLAS, so that it does
not depend on the batch either.

Everything in the fast path is elementwise on arrays of any common shape, with ``s`` chosen
per element, so a system gives bit-identical results whether it is discretised alone, in a
batch of environments, or in a table along a trajectory. It is much faster than
:func:`scipy.linalg.expm` on stacked augmented matrices (see ``benchmarks/env_speed.py``)
and agrees with it to rounding (``tests/test_models_discretize.py``). The general path calls
:func:`scipy.linalg.expm` on the stack, which treats every matrix of the stack on its own.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import linalg

from hypergym.threads import one_blas_thread

__all__ = ["CHUNK", "MAX_STEPS", "TAYLOR_TERMS", "THETA", "EpisodeGrid", "LazyTransitions",
           "expm_stack", "transition_rows", "zoh", "zoh_entries"]

FloatArray = NDArray[np.float64]

THETA = 0.5
"""Largest ``||A h||_inf`` evaluated without scaling and squaring (-)."""
TAYLOR_TERMS = 13
"""Terms of the truncated series of ``phi_1`` (truncation below ``5e-17`` relative)."""
_INV_J = tuple(1.0 / j for j in range(TAYLOR_TERMS + 1, 1, -1))


def zoh_entries(a00: Any, a01: Any, a10: Any, a11: Any, h: float) -> tuple[Any, ...]:
    """Return ``Phi`` and ``Psi`` of the 2x2 systems ``A = [[a00, a01], [a10, a11]]``.

    Parameters
    ----------
    a00, a01, a10, a11 : float or ndarray
        Entries of ``A`` (1/s), broadcastable to a common shape.
    h : float
        Hold interval (s), ``> 0``.

    Returns
    -------
    tuple
        ``(Phi00, Phi01, Phi10, Phi11, Psi00, Psi01, Psi10, Psi11)`` (-, s), arrays of the
        common shape. ``Gamma = Psi G`` for any input matrix ``G``.
    """
    y00, y01, y10, y11 = (np.multiply(a, h) for a in (a00, a01, a10, a11))
    norm = np.maximum(np.abs(y00) + np.abs(y01), np.abs(y10) + np.abs(y11))
    s: Any = 0.0
    s_max = 0
    if np.size(norm) and np.max(norm) > THETA:
        with np.errstate(divide="ignore"):
            s = np.maximum(np.ceil(np.log2(norm / THETA)), 0.0)
        s_max = int(np.max(s))
    if s_max:
        scale = np.exp2(-s)
        y00, y01, y10, y11 = y00 * scale, y01 * scale, y10 * scale, y11 * scale
    tr = y00 + y11
    det = y00 * y11 - y01 * y10
    # Horner for phi_1(Y) on the pair (c0, c1) of c0 I + c1 Y
    c0: Any = 1.0
    c1: Any = 0.0
    for inv_j in _INV_J:
        c0, c1 = 1.0 - c1 * det * inv_j, (c0 + c1 * tr) * inv_j
    # Phi = I + Y phi_1(Y) = p I + q Y ; Psi = (h / 2^s) (c0 I + c1 Y)
    p = 1.0 - c1 * det
    q = c0 + c1 * tr
    for j in range(s_max):
        m = j < s
        p2 = p * p - q * q * det
        q2 = 2.0 * p * q + q * q * tr
        onep = 1.0 + p
        d0 = onep * c0 - q * c1 * det
        d1 = onep * c1 + q * c0 + q * c1 * tr
        p, q = np.where(m, p2, p), np.where(m, q2, q)
        c0, c1 = np.where(m, d0, c0), np.where(m, d1, c1)
    hs = h * np.exp2(-s) if s_max else h
    return (
        p + q * y00, q * y01, q * y10, p + q * y11,
        hs * (c0 + c1 * y00), hs * (c1 * y01), hs * (c1 * y10), hs * (c0 + c1 * y11),
    )


def zoh(A: ArrayLike, G: ArrayLike, dt: float) -> tuple[FloatArray, FloatArray]:
    """Exact zero-order-hold discretisation of a stack of systems ``x' = A x + G v``.

    Parameters
    ----------
    A : array_like, shape (..., n, n)
        State matrices (1/s).
    G : array_like, shape (..., n, m)
        Input matrices (state units per second per input unit).
    dt : float
        Hold interval (s), ``> 0``.

    Returns
    -------
    Phi : ndarray, shape (..., n, n)
        ``exp(A dt)``.
    Gamma : ndarray, shape (..., n, m)
        ``int_0^dt exp(A s) ds G``.

    Raises
    ------
    ValueError
        For mismatched shapes, non-finite entries or a non-positive ``dt``.

    Notes
    -----
    ``n = 2`` takes the closed form of :func:`zoh_entries` (module notes); any other ``n``
    takes :func:`scipy.linalg.expm` of the augmented matrices.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.linalg import expm
    >>> A = np.array([[-0.1, 1.0], [-4.0, -0.2]]); G = np.array([[0.0], [1.0]])
    >>> Phi, Gamma = zoh(A, G, 0.5)
    >>> M = np.zeros((3, 3)); M[:2, :2] = A; M[:2, 2:] = G
    >>> bool(np.allclose(np.hstack([Phi, Gamma]), expm(0.5 * M)[:2], rtol=1e-13, atol=1e-15))
    True
    """
    A = np.asarray(A, dtype=float)
    G = np.asarray(G, dtype=float)
    if A.ndim < 2 or A.shape[-1] != A.shape[-2] or G.shape[:-1] != A.shape[:-1]:
        raise ValueError(f"A must be (..., n, n) and G (..., n, m), got {A.shape} and "
                         f"{G.shape}")
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be positive and finite, got {dt!r} s")
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(G))):
        raise ValueError("A and G must be finite")
    n, m = A.shape[-1], G.shape[-1]
    if n == 2:
        e = zoh_entries(A[..., 0, 0], A[..., 0, 1], A[..., 1, 0], A[..., 1, 1], dt)
        Phi = np.stack([np.stack(e[0:2], -1), np.stack(e[2:4], -1)], -2)
        g0, g1 = G[..., 0, :], G[..., 1, :]
        # Psi G entry by entry: the same operations for any batch (module notes)
        Gamma = np.stack([e[4][..., None] * g0 + e[5][..., None] * g1,
                          e[6][..., None] * g0 + e[7][..., None] * g1], -2)
        return Phi, Gamma
    M = np.zeros((*A.shape[:-2], n + m, n + m))
    M[..., :n, :n] = A * dt
    M[..., :n, n:] = G * dt
    E = expm_stack(M.reshape(-1, n + m, n + m)).reshape(M.shape)
    return np.ascontiguousarray(E[..., :n, :n]), np.ascontiguousarray(E[..., :n, n:])


def expm_stack(M: FloatArray) -> FloatArray:
    """:func:`scipy.linalg.expm` of each matrix of a stack ``(k, n, n)``, bit for bit.

    scipy's ``expm`` treats a stack matrix by matrix in Python: the bandwidth check, the
    choice of Pade order and scaling (``pick_pade_structure``), the Pade approximant
    (``pade_UV_calc``) and the squarings. This runs the same steps with the same compiled
    kernels for the generic (not triangular, not diagonal) matrices, without the per-call
    overhead of the public function (about half its time on the 6x6 to 17x17 augmented
    matrices of the envs), and hands any other matrix to ``scipy.linalg.expm`` itself.
    ``tests/test_models_discretize.py`` checks the identity on random stacks, so a scipy that
    changes these internals fails there rather than changing the environments; without them
    this is ``scipy.linalg.expm``.
    """
    with one_blas_thread():  # small matrices: BLAS threads only cost (hypergym.threads)
        return _expm_stack(M)


def _expm_stack(M: FloatArray) -> FloatArray:
    if _pade is None:
        return np.asarray(linalg.expm(M))
    pick_pade_structure, pade_UV_calc = _pade
    out = np.empty_like(M)
    n = M.shape[-1]
    work = np.empty((5, n, n))
    mask = np.tril(M, -1).any(axis=(-2, -1)) & np.triu(M, 1).any(axis=(-2, -1))
    generic = [bool(g) for g in np.atleast_1d(mask)]
    for i in range(M.shape[0]):
        if generic[i]:
            work[0] = M[i]
            order, s = pick_pade_structure(work)
            if order >= 0 and pade_UV_calc(work, order) == 0:
                e = work[0]
                for _ in range(s):
                    e = e @ e
                out[i] = e
                continue
        out[i] = linalg.expm(M[i])  # triangular, diagonal, or an error to report
    return out


try:  # the compiled steps of scipy.linalg.expm (see expm_stack)
    from scipy.linalg._matfuncs_expm import pade_UV_calc as _uv
    from scipy.linalg._matfuncs_expm import pick_pade_structure as _pick

    _pade: tuple[Any, Any] | None = (_pick, _uv)
except ImportError:  # pragma: no cover - another scipy layout
    _pade = None


def transition_rows(A: FloatArray, B: FloatArray, E: FloatArray | None, dt: float
                    ) -> FloatArray:
    """``[Phi, Gamma]`` of the :func:`zoh` of ``x' = A x + [B E] [u; w]``, one row per step.

    Parameters
    ----------
    A : ndarray, shape (k, n, n)
        State matrices (1/s).
    B : ndarray, shape (k, n, m_u)
        Input matrices (SI).
    E : ndarray, shape (k, n, m_w), or None
        Gust matrices (SI), None for no gust columns.
    dt : float
        Step (s).

    Returns
    -------
    ndarray, shape (k, n, n + m_u + m_w)
        Contiguous.
    """
    Phi, Gamma = zoh(A, B if E is None else np.concatenate([B, E], axis=-1), dt)
    return np.ascontiguousarray(np.concatenate([Phi, Gamma], axis=-1))


MAX_STEPS = 10_000_000
"""Most control steps an episode grid may hold (a guard against ``dt`` typed far too small:
``dt = 1e-6 s`` on the 1,110 s Shuttle entry would be 1.1e9 steps and several GiB)."""


@dataclass(frozen=True)
class EpisodeGrid:
    """The control grid of an episode: ``t_k = t0 + k dt``, ``k = 0 .. n_steps``.

    Build it with :meth:`span`, which computes ``n_steps`` once and checks it.

    Attributes
    ----------
    t0 : float
        Start (s).
    dt : float
        Control step (s).
    n_steps : int
        Whole steps of the grid.
    """

    t0: float
    dt: float
    n_steps: int

    @classmethod
    def span(cls, t0: float, t_end: float, dt: float) -> EpisodeGrid:
        """The grid of whole steps of ``dt`` from ``t0`` to at most ``t_end``.

        Raises
        ------
        ValueError
            If no whole step fits, or the grid would exceed :data:`MAX_STEPS` (naming ``dt``).
        """
        duration = float(t_end) - float(t0)
        if not duration / dt <= MAX_STEPS:
            raise ValueError(f"dt={dt!r} s gives {duration / dt:.3g} steps over the "
                             f"{duration:.6g} s episode, more than the limit of "
                             f"{MAX_STEPS:,} steps")
        n_steps = int(np.floor(duration / dt + 1e-9))
        if n_steps < 1:
            raise ValueError(f"dt={dt!r} s is longer than the episode ({duration:.6g} s)")
        return cls(float(t0), float(dt), n_steps)

    @cached_property
    def boundaries(self) -> FloatArray:
        """Step boundaries ``t0 + k dt``, ``k = 0 .. n_steps`` (s)."""
        return np.asarray(self.t0 + self.dt * np.arange(self.n_steps + 1), dtype=np.float64)

    def midpoints(self, k: NDArray[np.intp]) -> FloatArray:
        """Midpoints ``t0 + (k + 1/2) dt`` of steps ``k`` (s)."""
        return np.asarray(self.t0 + self.dt * (k + 0.5), dtype=np.float64)

    @property
    def t_end(self) -> float:
        """End of the last whole step (s)."""
        return self.t0 + self.n_steps * self.dt


CHUNK = 64
"""Steps discretised at a time by :class:`LazyTransitions`."""
ARRAY_CHUNKS = 64
"""Chunks discretised at a time by :meth:`LazyTransitions.array` (4,096 steps: the
intermediate arrays stay small)."""


class LazyTransitions:
    """The transitions of an episode grid, discretised chunk by chunk on demand.

    Chunk ``j`` holds steps ``j c`` to ``(j + 1) c - 1`` (``c = steps_per_chunk``) as one array
    ``[Phi_k, Gamma_k]`` of shape ``(<= c, n, n + m)``, the :func:`zoh` of the plant's
    matrices at those steps. A chunk's values do not depend on which chunks were computed
    before it, so the same parameters give bit-identical transitions however an episode got
    there (and whatever its start).

    Parameters
    ----------
    model : callable
        ``model(k) -> (A, B, E)`` at the midpoints of the steps ``k`` (an integer array),
        shapes ``(len(k), n, n)``, ``(len(k), n, m_u)`` and ``(len(k), n, m_w)``, or ``E``
        None for no gust input.
    grid : EpisodeGrid
        The episode grid.
    cache : bool
        Keep the chunks computed (default); ``False`` recomputes a chunk at every request, for
        a caller that keeps its own copy (a vector env holding each sub-environment's current
        chunk, so that memory does not grow with ``N`` times the episode).
    """

    def __init__(self, model: Callable[[NDArray[np.intp]], tuple[Any, Any, Any]],
                 grid: EpisodeGrid, *, cache: bool = True, steps_per_chunk: int = 0) -> None:
        self.model = model
        self.grid = grid
        self.cache = bool(cache)
        self.steps_per_chunk = int(steps_per_chunk) or CHUNK
        self._chunks: dict[int, FloatArray] = {}

    @property
    def n_steps(self) -> int:
        """Steps of the grid."""
        return self.grid.n_steps

    @property
    def n_chunks(self) -> int:
        """Chunks of the grid (the last one may hold fewer steps)."""
        return -(-self.grid.n_steps // self.steps_per_chunk)

    def chunk(self, j: int) -> FloatArray:
        """``[Phi_k, Gamma_k]`` of the steps of chunk ``j``, ``(<= steps_per_chunk, n, n + m)``.

        Do not write into it: with ``cache`` it is the stored chunk.
        """
        M = self._chunks.get(j)
        if M is None:
            if not 0 <= j < self.n_chunks:
                raise IndexError(f"chunk {j} is outside the {self.n_chunks} chunks of the grid")
            c = self.steps_per_chunk
            k = np.arange(j * c, min((j + 1) * c, self.grid.n_steps))
            M = transition_rows(*self.model(k), self.grid.dt)
            if self.cache:
                self._chunks[j] = M
        return M

    def row(self, k: int) -> FloatArray:
        """``[Phi_k, Gamma_k]`` of step ``k`` as one ``(n, n + m)`` matrix."""
        c = self.steps_per_chunk
        return self.chunk(k // c)[k % c]

    def array(self) -> FloatArray:
        """``[Phi_k, Gamma_k]`` of every step, ``(n_steps, n, n + m)`` (computed once, kept)."""
        full = self._chunks.get(-1)
        if full is None:
            # many chunks per call of the model and of zoh: both are row by row, so the rows
            # are the chunks' (which :meth:`chunk` gives), with less per-call overhead
            n, c = self.grid.n_steps, self.steps_per_chunk * ARRAY_CHUNKS
            full = np.concatenate([transition_rows(*self.model(np.arange(a, min(a + c, n))),
                                                   self.grid.dt) for a in range(0, n, c)])
            if self.cache:
                self._chunks[-1] = full
        return full

    def table(self) -> tuple[FloatArray, FloatArray]:
        """``Phi (n_steps, n, n)`` and ``Gamma (n_steps, n, m)`` of every step."""
        M = self.array()
        n = M.shape[1]
        return M[:, :, :n].copy(), M[:, :, n:].copy()
