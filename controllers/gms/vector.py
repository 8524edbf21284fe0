r"""First-order GMS of a slowly varying vector system :math:`x' = A(t)\, x`.

With the eigenvalues :math:`\lambda_j(t)` as clocks and right and left eigenvectors
:math:`A v_j = \lambda_j v_j`, :math:`w_j^T A = \lambda_j w_j^T`, :math:`w_j^T v_l =
\delta_{jl}` (theory.md section 3, R 9.2),

.. math::

    x(t) \approx \sum_j c_j(t)\, v_j(t)\, e^{\int_{t_0}^t \lambda_j}, \qquad
    c_j' = -(w_j^T v_j')\, c_j, \qquad c_j(t_0) = w_j^T(t_0)\, x_0 .

Substituting the sum into the equation and projecting on :math:`w_l` gives :math:`c_l' +
\sum_j c_j (w_l^T v_j') e^{\int(\lambda_j - \lambda_l)} = 0`; the slow equation keeps the
non-oscillating term :math:`j = l`. The neglected couplings are
:math:`w_l^T v_j' = w_l^T A' v_j / (\lambda_j - \lambda_l)` and, integrated against the
oscillating factor, change :math:`c_l` by that over :math:`\lambda_j - \lambda_l`: the error is
first order in the slowness.

Gauge. An eigenvector is defined up to a factor :math:`g_j(t)`; :math:`c_j v_j` is not
(:math:`v \to g v` gives :math:`w \to w/g` and :math:`w^T v' \to w^T v' + g'/g`, so
:math:`c \to c/g`). The *reference gauge* used here fixes the factor pointwise,

.. math::

    u_j^H v_j(t) = 1, \qquad u_j = v_j(t_0),\ \|v_j(t_0)\| = 1,

with :math:`v_j(t_0)`'s largest component real and positive (so a real eigenvector stays real
and a conjugate pair stays conjugate). Then :math:`w_j^T v_j' \ne 0` in general and
:math:`c_j(t) = c_j(t_0) \exp(-\int w_j^T v_j')` carries the slow correction, with
:math:`v_j'` by second-order differences of the gauge-fixed :math:`v_j`. It fails only if
:math:`v_j` turns through 90 degrees from its initial direction (checked: valid while
:math:`|u_j^H \hat v_j| \ge 0.1`). The *transport gauge* (``gauge="transport"``),
:math:`w_j^T v_j' = 0`, is the same solution with :math:`v_j \to v_j c_j/c_j(t_0)`: there
:math:`c_j` is constant and the slow correction sits in the eigenvectors.

Left eigenvectors come from the eigenvectors of :math:`A^T` (matched to the tracked
eigenvalues), each normalised by :math:`w_j^T v_j = 1` on its own, so a simple eigenvalue's
pair stays accurate while two *other* eigenvalues coalesce (the inverse of the eigenvector
matrix would not be).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from controllers.gms.clock import ComplexArray, FloatArray, cumulative_integral, grid_derivative
from controllers.gms.modal import ModalFamily, modal_family

__all__ = [
    "Gauge",
    "ModalExpansion",
    "cumulative_complex_integral",
    "eigensystem",
    "vector_expansion",
]

Gauge = Literal["reference", "transport"]
GAUGES: tuple[str, ...] = ("reference", "transport")
GAUGE_MIN = 0.1
r"""Smallest :math:`|u_j^H \hat v_j|` (cosine to the initial direction) still claimed valid."""


@dataclass(frozen=True)
class ModalExpansion:
    """The modal sum of a first-order GMS solution (scalar or vector).

    Attributes
    ----------
    contributions, fast_contributions : ndarray of complex
        Each clock's term of the total and of the fast solution, shape (N, n) for a scalar
        equation and (N, n, m) for an m-state system.
    slow : ndarray of complex, shape (N, n)
        Slow factor of each clock (``A_j`` or ``c_j/c_j(t_0)``).
    amplitudes : ndarray of complex, shape (n,)
        Constants fitted to the initial conditions.
    slowness : ndarray, shape (N, n)
        Local slowness of each clock.
    criteria : list of (str, ndarray, float)
        Extra validity criteria (see :func:`controllers.gms.modes.validity_masks`).
    right, left : ndarray of complex or None
        Eigenvectors in the chosen gauge (vector systems only).
    notes : list of str
        Diagnostics.
    """

    contributions: ComplexArray
    fast_contributions: ComplexArray
    slow: ComplexArray
    amplitudes: ComplexArray
    slowness: FloatArray
    criteria: list[tuple[str, FloatArray, float]]
    right: ComplexArray | None
    left: ComplexArray | None
    notes: list[str]


def cumulative_complex_integral(y: ComplexArray, t: FloatArray) -> ComplexArray:
    r"""Cumulative Simpson integral along axis 0 of complex samples of shape (N, n).

    Parameters
    ----------
    y : ndarray of complex, shape (N, n)
        Integrands.
    t : ndarray, shape (N,)
        Grid.

    Returns
    -------
    ndarray of complex, shape (N, n)
        :math:`\int_{t_0}^{t_i} y\,dt` (:func:`clock.cumulative_integral`, error
        :math:`O(h^4)`).
    """
    re = cumulative_integral(np.ascontiguousarray(y.real.T), t)
    im = cumulative_integral(np.ascontiguousarray(y.imag.T), t)
    return np.asarray((re + 1j * im).T)


def eigensystem(t: FloatArray, A: FloatArray) -> ModalFamily:
    """The vector solution's modes of ``A(t)`` (module docstring).

    :func:`controllers.gms.modal.modal_family` with the reference gauge, left eigenvectors
    from :math:`A^T`, differenced derivatives and tracking by the previous value.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Grid.
    A : ndarray, shape (N, n, n)
        Real system matrices on the grid.

    Returns
    -------
    ModalFamily
    """
    return modal_family(t, A, gauge="reference", left="transpose", derivative="differences",
                        predictor="previous", pairs=False)


def vector_expansion(
    t: FloatArray,
    A: FloatArray,
    x0: FloatArray,
    eig: ModalFamily,
    domain: NDArray[np.intp],
    gauge: Gauge = "reference",
) -> ModalExpansion:
    r"""The first-order modal sum of :math:`x' = A x` (module docstring).

    Parameters
    ----------
    t : ndarray, shape (N,)
        Grid.
    A : ndarray, shape (N, n, n)
        System matrices.
    x0 : ndarray, shape (n,)
        :math:`x(t_0)`.
    eig : ModalFamily
        From :func:`eigensystem` (reference gauge, differenced derivatives).
    domain : ndarray of int, shape (n,)
        First node past each clock's first turning point (``N`` if none).
    gauge : {"reference", "transport"}
        Which gauge the returned eigenvectors and slow factors are in (the sum is the same).

    Returns
    -------
    ModalExpansion
        ``contributions[i, j] = c_j(t_i) v_j(t_i) exp(int lambda_j)``; the fast terms keep
        :math:`c_j(t_0)` with the reference-gauge :math:`v_j(t)`. The slowness is
        :math:`\rho_j = \max(|\lambda_j'|/\delta_j^2,\ \|v_j' - (w_j^T v_j') v_j\| /
        (\|v_j\| \delta_j))`, :math:`\delta_j = \min_{l \ne j} |\lambda_j - \lambda_l|`: the
        relative size of the neglected couplings (for two clocks it is the scalar one).
    """
    n_t, n = eig.eigenvalues.shape
    held = eig.held(domain)
    lam = held.eigenvalues
    right = np.swapaxes(held.right, 1, 2)  # (N, j, r)
    left = held.left  # (N, j, r)
    d_right = np.swapaxes(held.d_right, 1, 2)
    alpha = held.correction  # w_j^T v_j'
    log_slow = -cumulative_complex_integral(alpha, t)
    phase = cumulative_complex_integral(lam, t)
    c0 = left[0] @ x0.astype(complex)
    fast = (c0 * np.exp(phase))[:, :, None] * right
    total = fast * np.exp(log_slow)[:, :, None]

    lam_rate = np.einsum("ijr,irs,ijs->ij", left, grid_derivative(A, t), right)
    gap = np.abs(lam[:, :, None] - lam[:, None, :])
    gap[:, np.arange(n), np.arange(n)] = np.inf
    delta = gap.min(axis=2)
    rotation = np.linalg.norm(d_right - alpha[:, :, None] * right, axis=2)
    rotation /= np.linalg.norm(right, axis=2)
    slowness = np.maximum(np.abs(lam_rate) / delta**2, rotation / delta)
    if n == 1:
        slowness = np.zeros((n_t, 1))
    slow = np.exp(log_slow)
    out_right = np.swapaxes(right, 1, 2)
    out_left = left
    if gauge == "transport":
        out_right = out_right * slow[:, None, :]
        out_left = left / slow[:, :, None]
        slow = np.ones_like(slow)
    criteria = [("eigenvector gauge 1/|u^H v|", 1.0 / eig.alignment, 1.0 / GAUGE_MIN)]
    return ModalExpansion(
        contributions=total, fast_contributions=fast, slow=slow, amplitudes=c0,
        slowness=slowness, criteria=criteria, right=out_right, left=out_left, notes=[],
    )
