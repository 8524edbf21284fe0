r"""The scalar expansion: first-order GMS of :math:`\sum_{i=0}^{n} w_i(t)\, y^{(i)} = 0`.

What :func:`controllers.gms.higher_order.solve_linear` computes for a scalar n-th order
equation (theory.md, *Higher order and vector systems*; R 2.3), as :mod:`controllers.gms.vector`
does for a vector system; the derivation is in :mod:`controllers.gms.higher_order`. The
coefficients are in *descending* powers, ``w = [w_n, ..., w_0]`` of shape (n+1, N). The clocks
:math:`k_j(t)` are the roots of :math:`P(k; t) = \sum_i w_i(t) k^i` (eigenvalues of the
companion matrix, on continuous branches by :func:`controllers.gms.tracking.track_branches`);
the slow factors

.. math::

    A_j = P'(k_j)^{-1/2} \exp\Big(\tfrac12 \int_{t_0}^{t}
          \frac{(\partial_t P')(k_j)}{P'(k_j)}\, dt\Big)

take the coefficient derivatives by second-order differences. The constants :math:`c_j` are
fitted to :math:`y^{(m)}(t_0)`, :math:`m < n`, with the first-order derivatives of the
fundamental set, those of the fast solution with :math:`y_j^{(m)} = k_j^m y_j`. Units: the
clocks are in 1/[t] for ``t`` in [t].
"""

from __future__ import annotations

from math import comb

import numpy as np
from numpy.typing import NDArray

from controllers.gms.clock import ComplexArray, FloatArray, derivative
from controllers.gms.modal import hold_after
from controllers.gms.tracking import track_branches
from controllers.gms.vector import ModalExpansion, cumulative_complex_integral

__all__: list[str] = []


def _horner(c: NDArray[np.generic], k: ComplexArray) -> ComplexArray:
    """Evaluate the descending-coefficient polynomials ``c`` (m+1, N) at ``k`` (N, n)."""
    out = np.zeros(k.shape, dtype=complex)
    for row in c:
        out = out * k + row[:, None]
    return out


def _derivative_coefficients(c: FloatArray) -> FloatArray:
    n = c.shape[0] - 1
    if n == 0:
        return np.zeros((1, c.shape[1]))
    return c[:-1] * np.arange(n, 0, -1)[:, None]


def _polynomial_clocks(w: FloatArray) -> ComplexArray:
    n, n_t = w.shape[0] - 1, w.shape[1]
    comp = np.zeros((n_t, n, n))
    comp[:, 0, :] = -(w[1:] / w[0]).T
    comp[:, np.arange(1, n), np.arange(n - 1)] = 1.0
    raw = np.asarray(np.linalg.eigvals(comp), dtype=complex)
    return np.asarray(np.take_along_axis(raw, track_branches(raw), axis=1))


def _fit_basis(k0: ComplexArray, dlog_amp0: ComplexArray | None,
               rate0: ComplexArray | None) -> ComplexArray:
    """Rows m = 0..n-1 of y_j^(m)/y_j at t[0]: first order, or k^m if no slow terms given."""
    n = k0.size
    basis = np.zeros((n, n), dtype=complex)
    for m in range(n):
        basis[m] = k0**m
        if dlog_amp0 is not None and rate0 is not None:
            if m >= 1:
                basis[m] += m * k0 ** (m - 1) * dlog_amp0
            if m >= 2:
                basis[m] += comb(m, 2) * k0 ** (m - 2) * rate0
    return basis


def _scalar_expansion(t: FloatArray, w: FloatArray, k: ComplexArray, y0: FloatArray,
                      domain: NDArray[np.intp]) -> ModalExpansion:
    n = w.shape[0] - 1
    dw = np.array([derivative(row, t) for row in w])
    d1 = _derivative_coefficients(w)
    p1 = _horner(d1, k)
    p2 = _horner(_derivative_coefficients(d1), k)
    pt = _horner(dw, k)
    p1t = _horner(_derivative_coefficients(dw), k)
    log_p1 = np.log(np.abs(p1)) + 1j * np.unwrap(np.angle(p1), axis=0)
    integrand = hold_after(p1t / p1, domain)
    log_amp = -0.5 * log_p1 + 0.5 * cumulative_complex_integral(integrand, t)
    phase = cumulative_complex_integral(hold_after(k, domain), t)
    rate = -pt / p1  # k_j'
    dlog_amp = 0.5 * p2 * pt / p1**2  # A_j'/A_j

    basis = _fit_basis(k[0], dlog_amp[0], rate[0])
    c = np.linalg.solve(basis * np.exp(log_amp[0]), y0.astype(complex))
    c_fast = np.linalg.solve(_fit_basis(k[0], None, None), y0.astype(complex))
    notes: list[str] = []
    cond = float(np.linalg.cond(basis))
    if cond > 1e10:
        notes.append(f"initial fit ill-conditioned (cond {cond:.2g}): clocks nearly coincide "
                     "at t[0]")
    gap = np.abs(k[:, :, None] - k[:, None, :])
    gap[:, np.arange(n), np.arange(n)] = np.inf
    slowness = np.abs(rate) / gap.min(axis=2) ** 2
    return ModalExpansion(
        contributions=c * np.exp(log_amp + phase),
        fast_contributions=np.asarray(c_fast * np.exp(phase), dtype=complex),
        slow=np.exp(log_amp), amplitudes=c, slowness=slowness, criteria=[], right=None,
        left=None, notes=notes,
    )
