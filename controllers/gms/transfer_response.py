r"""GMS time response of a slowly varying input-output system (frozen-pole modal solution).

Realisation. With :math:`\alpha_i = a_i/a_n`, :math:`\beta_j = b_j/a_n` the equation
:math:`\sum_i a_i y^{(i)} = \sum_j b_j u^{(j)}` is realised in phase-variable form

.. math::

    x_1 = y - h_0 u, \quad x_{k+1} = x_k' - h_k u, \qquad
    x' = A(t) x + b(t) u, \quad y = x_1 + h_0 u,

:math:`A` the companion matrix of :math:`P` (ones on the superdiagonal, last row
:math:`-\alpha_0, \dots, -\alpha_{n-1}`), :math:`b = (h_1, \dots, h_n)`. Matching the
coefficient of :math:`u^{(r)}` gives :math:`\sum_{i \ge r} \alpha_i \sum_{d \ge 0}
\binom{r+d}{r} h_{i-r-d}^{(d)} = \beta_r`; every derivative of ``h`` is one order of
:math:`\epsilon`, so

.. math::

    h_k = \beta_{n-k} - \sum_{l<k} \alpha_{n-k+l}\, h_l
          - \underbrace{(n-k+1) \sum_{l<k} \alpha_{n-k+1+l}\, h_l'}_{\text{order 1 only}}
          + O(\epsilon^2), \qquad h_0 = \beta_n.

At order 0 these are the Markov parameters of the frozen transfer function (the LTI
realisation, exact for constant coefficients); at order 1 ``h'`` is the analytic derivative
of the order-0 recursion. Without input derivatives (``m = 0``) the realisation is exact at
both orders: :math:`h_0 = \dots = h_{n-1} = 0`, :math:`h_n = \beta_0`, :math:`x = (y, y',
\dots, y^{(n-1)})`.

Modal GMS solution. The right eigenvectors of the companion matrix are the Vandermonde
columns :math:`v_j = (1, \lambda_j, \dots, \lambda_j^{n-1})` (the clocks :math:`\lambda_j`,
frozen poles, tracked continuously), :math:`V = [v_j]`, :math:`W = V^{-1}` (rows: left
eigenvectors with :math:`w_j^T v_j = 1`). With :math:`x = V z`,

.. math::

    z' = (\Lambda - C) z + W b\, u, \qquad C = W V', \qquad
    v_j' = (0, 1, 2\lambda_j, \dots)\, \lambda_j', \quad
    \lambda_j' = -P_t(\lambda_j)/P_p(\lambda_j),

and :math:`y = \sum_j z_j + h_0 u` (the first component of every :math:`v_j` is 1).

- Order 0 drops :math:`C`: :math:`z_j' = \lambda_j z_j + (W b)_j u`, the frozen-pole modal
  solution with the clock as exponent.
- Order 1 keeps the diagonal in the exponent, :math:`\mu_j = \lambda_j - w_j^T v_j'` (the
  slow factor :math:`c_j' = -(w_j^T v_j') c_j` of the multivariable GMS approach, theory.md
  section 3; it accumulates over :math:`t \sim 1/\epsilon`), and the off-diagonal coupling by
  one regular perturbation step:
  :math:`z^{(0)\prime}_j = \mu_j z^{(0)}_j + (W b)_j u`,
  :math:`z^{(1)\prime}_j = \mu_j z^{(1)}_j - \sum_{k \ne j} C_{jk} z^{(0)}_k`. The neglected
  term :math:`C z^{(1)}` is :math:`O(\epsilon^2)`. For :math:`u = e^{pt}` the steady response
  is then :math:`G_1(p, t) e^{pt}` to :math:`O(\epsilon^2)`.

Each scalar equation :math:`z' = \mu z + f` is stepped exactly for :math:`\mu` constant and
``f`` linear on a cell, with :math:`\mu` at the cell midpoint:
:math:`z_{k+1} = e^{\mu h} z_k + h[f_{k+1} E_1(\mu h) - (f_{k+1} - f_k) E_2(\mu h)]`,
:math:`E_1 = \int_0^1 e^{\sigma z} d\sigma`, :math:`E_2 = \int_0^1 \sigma e^{\sigma z}
d\sigma`. For constant coefficients this is the exact response to the piecewise-linear
interpolant of ``u``, which is what ``control.forced_response`` computes; for varying
coefficients the error is :math:`O(h^2)` in :math:`\mu'` and in the curvature of ``f``
(so the samples must resolve the input and the clocks' oscillation). The initial state is
zero, ``x(t_0) = 0``: :math:`y(t_0) = h_0 u(t_0)`, :math:`y'(t_0) = (h_0 u)'(t_0) + h_1
u(t_0)`, and so on (rest, :math:`y = \dots = y^{(n-1)} = 0`, for ``m = 0``). Distinct
frozen poles are required (the Vandermonde matrix is inverted).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from controllers.gms.clock import ComplexArray, FloatArray
from controllers.gms.forced import _phi_functions
from controllers.gms.tracking import initial_order, track_branches

__all__ = [
    "Coefficients",
    "frozen_poles",
    "modal_forced_response",
    "phase_variable_inputs",
    "pole_rates",
    "poly_derivative_rows",
    "poly_values",
    "track_poles",
]

_MAX_CONDITION = 1e12


class Coefficients(NamedTuple):
    """Coefficient samples (descending powers) and their time derivatives, ``(n_coef, M)``."""

    num: FloatArray
    num_rate: FloatArray
    den: FloatArray
    den_rate: FloatArray


def poly_values(coefs: np.ndarray, s: np.ndarray) -> ComplexArray:
    """Evaluate polynomials with per-time coefficients at points ``s``.

    Parameters
    ----------
    coefs : ndarray
        Descending-power coefficients, shape ``(r, M)``.
    s : ndarray
        Points, shape ``(K,)`` (the same for every time) or ``(M, K)`` (per time).

    Returns
    -------
    ndarray of complex
        Shape ``(M, K)``, by Horner's rule.
    """
    pts = np.asarray(s, dtype=complex)
    shape = (coefs.shape[1], pts.shape[-1])
    out = np.zeros(shape, dtype=complex)
    for row in coefs:
        out = out * pts + row[:, None]
    return out


def poly_derivative_rows(coefs: np.ndarray) -> np.ndarray:
    r"""Coefficients of :math:`\partial_p` of each polynomial (descending, ``(r - 1, M)``)."""
    r = coefs.shape[0]
    if r == 1:
        return np.zeros_like(coefs)
    powers = np.arange(r - 1, 0, -1, dtype=float)
    return np.asarray(coefs[:-1] * powers[:, None])


def frozen_poles(den: np.ndarray) -> ComplexArray:
    r"""Roots of :math:`P(\cdot, t)` at every time, shape ``(M, n)`` (unordered).

    Eigenvalues of the companion matrices of the monic polynomials, batched.
    """
    n = den.shape[0] - 1
    m = den.shape[1]
    if n == 0:
        return np.zeros((m, 0), dtype=complex)
    comp = np.zeros((m, n, n))
    idx = np.arange(n - 1)
    comp[:, idx, idx + 1] = 1.0
    comp[:, n - 1, :] = -(den[::-1][:n] / den[0]).T
    return np.asarray(np.linalg.eigvals(comp), dtype=complex)


def pole_rates(lam: np.ndarray, den: np.ndarray, den_rate: np.ndarray) -> ComplexArray:
    r"""Clock rates :math:`\lambda_j' = -P_t(\lambda_j)/P_p(\lambda_j)`.

    Parameters
    ----------
    lam : ndarray
        Roots, shape ``(M, n)``.
    den, den_rate : ndarray
        Denominator coefficients and their time derivatives, ``(n + 1, M)``.

    Returns
    -------
    ndarray of complex
        Shape ``(M, n)``; infinite where two poles coincide.
    """
    if lam.shape[1] == 0:
        return np.zeros_like(lam)
    pt = poly_values(den_rate, lam)
    pp = poly_values(poly_derivative_rows(den), lam)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.asarray(np.where(pt == 0.0, 0.0, -pt / pp))


def track_poles(times: FloatArray, den: np.ndarray, den_rate: np.ndarray,
                prediction: ComplexArray | None = None) -> ComplexArray:
    r"""Frozen poles followed continuously along ``times``, shape ``(n, M)``.

    Without ``prediction``: at ``times[0]`` sorted by real then imaginary part, then step by
    step assigned to the prediction :math:`\lambda_j + \lambda_j' \Delta t` (the rate from
    the previous two steps after the first) by minimal total distance. With ``prediction``
    (``(n, M)``, e.g. clocks tracked on a coarser grid and interpolated) every time is assigned
    to it independently.
    """
    roots = frozen_poles(den)
    m, n = roots.shape
    if n == 0 or m == 0:
        return roots.T.copy()
    if prediction is not None:
        perm = track_branches(roots, reference=np.asarray(prediction).T)
    else:
        first = roots[:1, initial_order(roots[0], "real")]
        rate = pole_rates(first, den[:, :1], den_rate[:, :1])[0]
        perm = track_branches(roots, times, predictor="linear", order="real",
                              first_rate=np.where(np.isfinite(rate), rate, 0.0))
    return np.take_along_axis(roots, perm, axis=1).T.copy()


def phase_variable_inputs(coef: Coefficients, order: int) -> np.ndarray:
    r"""The gains :math:`h_0, \dots, h_n` of the phase-variable realisation, ``(n + 1, M)``.

    See the module docstring; ``order=1`` adds the :math:`h'` terms.
    """
    a, ad = coef.den, coef.den_rate
    n = a.shape[0] - 1
    lead, lead_t = a[0], ad[0]
    alpha = a[::-1] / lead
    alpha_t = (ad[::-1] * lead - a[::-1] * lead_t) / lead**2
    beta = np.zeros_like(alpha)
    beta_t = np.zeros_like(alpha)
    mb = coef.num.shape[0]
    beta[:mb] = coef.num[::-1] / lead
    beta_t[:mb] = (coef.num_rate[::-1] * lead - coef.num[::-1] * lead_t) / lead**2
    h = np.zeros_like(alpha)
    hd = np.zeros_like(alpha)
    h[0], hd[0] = beta[n], beta_t[n]
    for k in range(1, n + 1):
        h[k] = beta[n - k] - sum(alpha[n - k + ll] * h[ll] for ll in range(k))
        hd[k] = beta_t[n - k] - sum(
            alpha_t[n - k + ll] * h[ll] + alpha[n - k + ll] * hd[ll] for ll in range(k)
        )
    if order == 0:
        return h
    h1 = np.zeros_like(alpha)
    h1[0] = beta[n]
    for k in range(1, n + 1):
        h1[k] = (
            beta[n - k]
            - sum(alpha[n - k + ll] * h1[ll] for ll in range(k))
            - (n - k + 1) * sum(alpha[n - k + 1 + ll] * hd[ll] for ll in range(k))
        )
    return h1


def _integrate(times: FloatArray, mu: ComplexArray, f: ComplexArray) -> ComplexArray:
    """Solve ``z' = mu z + f`` from ``z = 0`` column by column (see the module docstring)."""
    h = np.diff(times)[:, None]
    dphi = (h * 0.5 * (mu[:-1] + mu[1:])).astype(complex)
    e1, e2 = _phi_functions(dphi.ravel())
    e1, e2 = e1.reshape(dphi.shape), e2.reshape(dphi.shape)
    decay = np.exp(dphi)
    gain = h * (f[1:] * e1 - (f[1:] - f[:-1]) * e2)
    z = np.zeros(f.shape, dtype=complex)
    for j in range(f.shape[1]):
        dj, gj = decay[:, j].tolist(), gain[:, j].tolist()
        col = [0j] * f.shape[0]
        acc = 0j
        for k in range(len(dj)):
            acc = dj[k] * acc + gj[k]
            col[k + 1] = acc
        z[:, j] = col
    return z


def modal_forced_response(times: FloatArray, u: np.ndarray, coef: Coefficients,
                          order: int, prediction: ComplexArray | None = None) -> np.ndarray:
    r"""GMS (modal) response from rest of :math:`\sum a_i y^{(i)} = \sum b_j u^{(j)}`.

    Parameters
    ----------
    times : ndarray
        Strictly increasing times, ``(M,)``.
    u : ndarray
        Input on ``times`` (real or complex), linear in between.
    coef : Coefficients
        Coefficients and their rates on ``times`` (``(n_coef, M)`` each).
    order : {0, 1}
        0: frozen-pole modal solution; 1: with the slow factor and the modal coupling.
    prediction : ndarray, optional
        Approximate clocks on ``times`` (``(n, M)``) that label the frozen poles (see
        :func:`track_poles`).

    Returns
    -------
    ndarray
        The output on ``times``; real for real ``u``.

    Raises
    ------
    ValueError
        If the frozen poles nearly coincide somewhere (Vandermonde condition number above
        1e12), where the modal decomposition fails.
    """
    a = coef.den
    n = a.shape[0] - 1
    h = phase_variable_inputs(coef, order)
    uc = u.astype(complex)
    if n == 0:
        y = h[0] * uc
    else:
        lam = track_poles(times, a, coef.den_rate, prediction).T  # (M, n)
        powers = np.arange(n)
        V = lam[:, None, :] ** powers[None, :, None]
        cond = np.linalg.cond(V)
        worst = int(np.argmax(cond))
        if not np.isfinite(cond[worst]) or cond[worst] > _MAX_CONDITION:
            raise ValueError(
                f"frozen poles nearly coincide at t = {float(times[worst])!r} (Vandermonde "
                f"condition number {float(cond[worst]):.3g}): the modal GMS response needs "
                "distinct poles"
            )
        W = np.linalg.inv(V)
        gains = np.einsum("mij,jm->mi", W, h[1:])
        force = gains * uc[:, None]
        if order == 0:
            y = _integrate(times, lam, force).sum(axis=1) + h[0] * uc
        else:
            rate = pole_rates(lam, a, coef.den_rate)
            dpow = np.where(powers > 0, powers, 0)[None, :, None]
            Vd = dpow * lam[:, None, :] ** np.maximum(powers - 1, 0)[None, :, None]
            Vd = Vd * rate[:, None, :]
            Cm = W @ Vd
            diag = np.einsum("mjj->mj", Cm)
            mu = lam - diag
            z0 = _integrate(times, mu, force)
            couple = -(np.einsum("mjk,mk->mj", Cm, z0) - diag * z0)
            z1 = _integrate(times, mu, couple)
            y = (z0 + z1).sum(axis=1) + h[0] * uc
    if np.iscomplexobj(u):
        return np.asarray(y)
    return np.asarray(y.real)
