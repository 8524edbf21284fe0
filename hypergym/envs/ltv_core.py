r"""Batched physics core of the minor-circle environments: exact ZOH of n-state LTV systems.

Model
-----
A loop of the minor-circle model (:mod:`hypergym.envs.minor_circle_config`) obeys

.. math::

    \dot x = A(t) x + B(t) u + E(t) w ,

with ``x`` the loop's state perturbations, ``u`` its inputs and ``w`` the air-relative gusts
acting on it (:mod:`hypergym.models.minor_circle_parts`). Step ``k`` runs from
``t_k = t_0 + k dt`` to ``t_{k+1}`` with ``u`` and ``w`` held; ``A``, ``B`` and ``E`` are
frozen at the step midpoint and the step is the exact zero-order hold of the frozen system,

.. math::

    x_{k+1} = \Phi_k x_k + \Gamma_k [u_k; w_k], \qquad
    \exp\left(\begin{bmatrix} A & [B\ E] \\ 0 & 0 \end{bmatrix} dt\right)
        = \begin{bmatrix} \Phi_k & \Gamma_k \\ 0 & I \end{bmatrix},

evaluated by :func:`scipy.linalg.expm` on the stack of augmented matrices. As for the re-entry
core (:mod:`hypergym.envs.core`) the only error is the variation of the coefficients within a
step, second order in ``dt``, and no spurious damping or growth is added to the oscillatory
modes at any ``dt`` (``tests/test_envs_ltv_core.py`` checks both against ``solve_ivp``).

Lazy tables. :class:`LazyTransitions` discretises an episode grid in chunks of
:data:`CHUNK` steps as the episode reaches them, so a reset with freshly drawn parameters costs
one chunk, not the whole program (an episode that diverges early never pays for the rest). A
chunk's values do not depend on which chunks were computed before it: the same parameters give
bit-identical transitions however the episode got there.

Batched stepping. :func:`step_rows` advances a batch of ``N`` systems, each by its own
``[Phi_k, Gamma_k]``, and :func:`quadratic_rows` evaluates their step costs; the scalar
environments call them with ``N = 1`` and the native vector environments
(:mod:`hypergym.envs.minor_circle_vector`) with ``N`` sub-environments. Row ``i`` of either
result depends on row ``i`` of the inputs only, through one fixed sequence of floating-point
operations that does not depend on ``N`` (``np.einsum``'s loops, never BLAS, whose ``gemv``
for one row and ``gemm`` for many round differently), so a batch of ``N`` reproduces ``N``
batches of one bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import linalg

__all__ = ["CHUNK", "LazyTransitions", "TransitionTable", "quadratic_rows", "step_rows",
           "transition_table", "zoh"]

CHUNK = 64
"""Steps discretised at a time by :class:`LazyTransitions`."""

FloatArray = NDArray[np.float64]


def zoh(A: FloatArray, G: FloatArray, dt: float) -> tuple[FloatArray, FloatArray]:
    """Exact zero-order-hold discretisation of a stack of systems ``x' = A x + G v``.

    Parameters
    ----------
    A : ndarray, shape (..., n, n)
        State matrices (1/s).
    G : ndarray, shape (..., n, m)
        Input matrices (state units per second per input unit).
    dt : float
        Step (s).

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
    """
    A = np.asarray(A, dtype=float)
    G = np.asarray(G, dtype=float)
    if A.ndim < 2 or A.shape[-1] != A.shape[-2] or G.shape[:-1] != A.shape[:-1]:
        raise ValueError(f"A must be (..., n, n) and G (..., n, m), got {A.shape} and "
                         f"{G.shape}")
    if not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be positive and finite, got {dt!r} s")
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(G))):
        raise ValueError("A and G must be finite")
    n, m = A.shape[-1], G.shape[-1]
    M = np.zeros((*A.shape[:-2], n + m, n + m))
    M[..., :n, :n] = A * dt
    M[..., :n, n:] = G * dt
    E = linalg.expm(M)
    return np.ascontiguousarray(E[..., :n, :n]), np.ascontiguousarray(E[..., :n, n:])


def step_rows(M: FloatArray, z: FloatArray) -> FloatArray:
    r"""Advance a batch of discrete systems one step each: ``x'_i = M_i z_i``.

    Parameters
    ----------
    M : ndarray, shape (N, n, n + m)
        ``[Phi_k, Gamma_k]`` of each system at its own step (:meth:`LazyTransitions.row`).
    z : ndarray, shape (N, n + m)
        ``[x; u; w]`` of each system: state (SI), held inputs (N, rad) and gusts (m/s, rad/s).

    Returns
    -------
    ndarray, shape (N, n)
        The states after the step (SI).

    Notes
    -----
    Row ``i`` is summed over ``j`` in an order fixed by ``n + m`` alone, whatever ``N`` (module
    notes): ``step_rows(M, z)[i]`` equals ``step_rows(M[i:i + 1], z[i:i + 1])[0]`` exactly.
    """
    return np.einsum("nij,nj->ni", M, z)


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
    return np.einsum("ni,ni->n", np.einsum("ij,nj->ni", W, x), x)


@dataclass(frozen=True, eq=False)
class TransitionTable:
    """Discrete model of one episode grid.

    Attributes
    ----------
    Phi : ndarray, shape (n_steps, n, n)
        State transitions of the steps.
    Gamma : ndarray, shape (n_steps, n, m_u + m_w)
        Input transitions: the inputs' columns, then the gusts'.
    n_inputs : int
        ``m_u``.
    """

    Phi: FloatArray
    Gamma: FloatArray
    n_inputs: int

    @property
    def n_steps(self) -> int:
        """Steps of the grid."""
        return int(self.Phi.shape[0])


def transition_table(A: FloatArray, B: FloatArray, E: FloatArray | None, dt: float
                     ) -> TransitionTable:
    """Discretise the step-midpoint matrices of an episode.

    Parameters
    ----------
    A : ndarray, shape (n_steps, n, n)
        State matrices at the step midpoints (1/s).
    B : ndarray, shape (n_steps, n, m_u)
        Input matrices (SI).
    E : ndarray, shape (n_steps, n, m_w), optional
        Gust input matrices (SI); None for no gusts.
    dt : float
        Step (s).
    """
    G = B if E is None else np.concatenate([B, E], axis=-1)
    Phi, Gamma = zoh(A, G, dt)
    return TransitionTable(Phi, Gamma, int(B.shape[-1]))


class LazyTransitions:
    """The transitions of an episode grid, discretised chunk by chunk on demand.

    Parameters
    ----------
    model : callable
        ``model(t) -> (A, B, E)`` at the step-midpoint times ``t`` (s), shapes
        ``(len(t), n, n)``, ``(len(t), n, m_u)`` and ``(len(t), n, m_w)`` or None for no gusts.
    t0, dt : float
        Start and step of the grid (s).
    n_steps : int
        Steps of the grid.
    cache : bool
        Keep the chunks computed (default); ``False`` recomputes a chunk at every request, for
        a caller that keeps its own copy (a vector env holding each sub-environment's current
        chunk, so that memory does not grow with ``N`` times the episode).
    """

    def __init__(self, model: Any, t0: float, dt: float, n_steps: int, *,
                 cache: bool = True) -> None:
        self.model = model
        self.t0, self.dt, self.n_steps = float(t0), float(dt), int(n_steps)
        self.cache = bool(cache)
        self._chunks: dict[int, FloatArray] = {}

    @property
    def n_chunks(self) -> int:
        """Chunks of the grid (the last one may hold fewer than :data:`CHUNK` steps)."""
        return -(-self.n_steps // CHUNK)

    def chunk(self, j: int) -> FloatArray:
        """``[Phi_k, Gamma_k]`` of steps ``k = j CHUNK ...`` as one ``(<= CHUNK, n, n + m)`` array.

        Do not write into it: with ``cache`` it is the stored chunk.
        """
        M = self._chunks.get(j)
        if M is None:
            if not 0 <= j < self.n_chunks:
                raise IndexError(f"chunk {j} is outside the {self.n_chunks} chunks of the grid")
            k = np.arange(j * CHUNK, min((j + 1) * CHUNK, self.n_steps))
            A, B, E = self.model(self.t0 + self.dt * (k + 0.5))
            tab = transition_table(A, B, E, self.dt)
            M = np.ascontiguousarray(np.concatenate([tab.Phi, tab.Gamma], axis=-1))
            if self.cache:
                self._chunks[j] = M
        return M

    def row(self, k: int) -> FloatArray:
        """``[Phi_k, Gamma_k]`` of step ``k`` as one ``(n, n + m)`` matrix."""
        return self.chunk(k // CHUNK)[k % CHUNK]

    def table(self) -> TransitionTable:
        """Every step (computing the chunks still missing)."""
        M = np.concatenate([self.chunk(j) for j in range(self.n_chunks)])
        n = M.shape[1]
        _A, B, _ = self.model(np.array([self.t0 + 0.5 * self.dt]))
        return TransitionTable(M[:, :, :n].copy(), M[:, :, n:].copy(), int(B.shape[-1]))
