r"""Exact zero-order-hold discretisation of batches of two-state linear systems.

For ``x' = A x + G v`` with ``v`` held constant over a step ``h`` the exact discrete map is

.. math::

    x_{k+1} = \Phi x_k + \Gamma v_k, \qquad
    \exp\left(\begin{bmatrix} A & G \\ 0 & 0 \end{bmatrix} h\right)
        = \begin{bmatrix} \Phi & \Gamma \\ 0 & I \end{bmatrix}, \qquad
    \Phi = e^{A h}, \quad \Gamma = \Psi G, \quad \Psi = \int_0^h e^{A s}\, ds .

Here ``A`` is 2x2, so the matrix exponential of the augmented system reduces to two scalar
functions. With ``X = A h`` and the Cayley-Hamilton identity ``X^2 = tr(X) X - det(X) I``
every power series in ``X`` is ``c_0 I + c_1 X``; ``phi_1(X) = sum_k X^k / (k+1)!`` (so
``Phi = I + X phi_1(X)`` and ``Psi = h phi_1(X)``) is evaluated by Horner's rule on the pair
``(c_0, c_1)``:

.. math::

    S \leftarrow I + \frac{X S}{j}: \quad
    (c_0, c_1) \leftarrow \left(1 - \frac{c_1 \det X}{j},\; \frac{c_0 + c_1 \operatorname{tr} X}{j}
    \right), \qquad j = K + 1, \dots, 2 .

When ``||X||_inf > theta`` the step is first divided by ``2^s`` and the pair doubled ``s`` times
(``Phi(2h) = Phi(h)^2``, ``Psi(2h) = (I + Phi(h)) Psi(h)``), scaling and squaring as in any
``expm``. ``theta = 1/2`` and ``K = 13`` terms bound the truncation by
``theta^14 / 15! < 5e-17`` relative, below double-precision rounding.

Everything is elementwise on arrays of any common shape, with ``s`` chosen per element, so a
system gives bit-identical results whether it is discretised alone, in a batch of environments,
or in a table along a trajectory. It is much faster than :func:`scipy.linalg.expm` on stacked
6x6 augmented matrices (see ``benchmarks/env_speed.py``) and agrees with it to rounding
(``tests/test_envs_core.py``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["TAYLOR_TERMS", "THETA", "expm_zoh", "zoh_entries"]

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


def expm_zoh(A: ArrayLike, G: ArrayLike, h: float) -> tuple[FloatArray, FloatArray]:
    """Exact zero-order-hold discretisation of stacked two-state systems.

    Parameters
    ----------
    A : array_like, shape (..., 2, 2)
        State matrices (1/s).
    G : array_like, shape (..., 2, m)
        Input matrices (state units per input unit per s).
    h : float
        Hold interval (s), ``> 0``.

    Returns
    -------
    Phi : ndarray, shape (..., 2, 2)
        ``exp(A h)``.
    Gamma : ndarray, shape (..., 2, m)
        ``int_0^h exp(A s) ds G``.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.linalg import expm
    >>> A = np.array([[-0.1, 1.0], [-4.0, -0.2]]); G = np.array([[0.0], [1.0]])
    >>> Phi, Gamma = expm_zoh(A, G, 0.5)
    >>> M = np.zeros((3, 3)); M[:2, :2] = A; M[:2, 2:] = G
    >>> bool(np.allclose(np.hstack([Phi, Gamma]), expm(0.5 * M)[:2], rtol=1e-13, atol=1e-15))
    True
    """
    if not (np.isfinite(h) and h > 0):
        raise ValueError(f"hold interval h must be positive and finite, got {h!r} s")
    A = np.asarray(A, dtype=float)
    G = np.asarray(G, dtype=float)
    if A.shape[-2:] != (2, 2) or G.shape[-2] != 2:
        raise ValueError(f"expected A (..., 2, 2) and G (..., 2, m), got {A.shape}, {G.shape}")
    e = zoh_entries(A[..., 0, 0], A[..., 0, 1], A[..., 1, 0], A[..., 1, 1], h)
    Phi = np.stack([np.stack(e[0:2], -1), np.stack(e[2:4], -1)], -2)
    Psi = np.stack([np.stack(e[4:6], -1), np.stack(e[6:8], -1)], -2)
    return Phi, Psi @ G
