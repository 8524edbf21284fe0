r"""Dominant (GMS) transfer functions of slowly varying linear systems (R section 9).

The system is the scalar input-output equation of R 9.6, coefficients *outside* the
derivatives,

.. math::

    \sum_{i=0}^{n} a_i(t)\, y^{(i)} = \sum_{j=0}^{m} b_j(t)\, u^{(j)}, \qquad m \le n,

with python-control's descending-power convention: ``den = [a_n, ..., a_0]``,
``num = [b_m, ..., b_0]`` (the gain ``K`` of R 9.6 is folded into ``num``). Write
:math:`P(p, t) = \sum_i a_i(t) p^i` and :math:`B(p, t) = \sum_j b_j(t) p^j`.

Zadeh's system function. The steady response to :math:`u = e^{pt}` is
:math:`y = H(p, t)\, e^{pt}`. Since :math:`d^i/dt^i (H e^{pt}) = e^{pt} (p + d/dt)^i H` and
:math:`\sum_i a_i \binom{i}{k} p^{i-k} = \tfrac{1}{k!} \partial_p^k P`, ``H`` satisfies
*exactly*

.. math::

    \sum_{k=0}^{n} \frac{1}{k!}\, \frac{\partial^k P}{\partial p^k}(p, t)\,
    \frac{\partial^k H}{\partial t^k}(p, t) = B(p, t).

Slow variation (:math:`a_i = a_i(\epsilon t)`) makes every :math:`\partial_t` one order
:math:`\epsilon` smaller. With :math:`H = G_0 + G^{(1)} + O(\epsilon^2)`:

.. math::

    G_0 = \frac{B}{P}, \qquad
    G_1 = G_0 - \frac{P_p}{P}\, \frac{\partial G_0}{\partial t}
        = \frac{B P^2 - P_p\,(B_t P - B P_t)}{P^3},

(``G_0`` is R 9.7, ``G_1`` theory.md section 5; subscripts are partial derivatives).
``G_0`` is the frozen transfer function: in the clock's Laplace variable ``s`` of R 9.4
(:math:`\tau_1 = \int k\,dt`, :math:`d/dt = k\, d/d\tau_1`, so :math:`p = k s`) it is
:math:`K \sum b_j (k s)^j / \sum a_i (k s)^i` (R 9.7). Substituting :math:`G_1` into the exact
relation leaves :math:`P_p \partial_t G^{(1)} + \tfrac12 P_{pp} \partial_t^2 G_0 + \dots =
O(\epsilon^2)`, against :math:`O(\epsilon)` for :math:`G_0` (checked in the tests). In the LTI
limit :math:`B_t = P_t = 0`, so :math:`G_1 = G_0 = B/P`: the ordinary transfer function is
recovered exactly (and :meth:`GMSTransferFunction.at` then returns ``control.tf(num, den)``).
The poles of the rational :math:`G_1` are the frozen poles, each triple: a truncated expansion
of pole positions that move with ``t``.

Cascades (R 9.10). If ``u -> first -> second``, the composite system function is
:math:`\sum_k \tfrac{1}{k!}\, \partial_p^k H_2\, \partial_t^k H_1` (the response of block 2 to
:math:`e^{pt} g(t)` is :math:`e^{pt}\sum_k \partial_p^k H_2\, g^{(k)}/k!`), so to first order

.. math::

    H_{2 \circ 1} = G_{2,1}\, G_{1,1}
        + \frac{\partial G_{2,0}}{\partial p}\, \frac{\partial G_{1,0}}{\partial t}
        + O(\epsilon^2)

(:func:`series_frequency_response`). The cross term is not symmetric, so
:math:`H_{2\circ 1} - H_{1\circ 2} = \partial_p G_2 \partial_t G_1 - \partial_p G_1
\partial_t G_2 \ne 0` although the frozen products are equal: time-varying transfer functions
do not commute.

Grid representation. Coefficients are sampled on a strictly increasing grid ``t`` (arrays of
shape ``(n_coef, N)`` or callables of ``t``), their time derivatives are second-order
differences (:func:`controllers.gms.clock.derivative`; exactly zero for a constant row), and
between nodes values and derivatives come from the cubic Hermite interpolant of both (error
:math:`O(h^3)` in values, :math:`O(h^2)` in derivatives; exact at nodes and for constant
rows). Time responses are in :mod:`controllers.gms.transfer_response`; the representation,
:class:`GMSTransferFunction`, in :mod:`controllers.gms.transfer_function`, and the
coefficients' checks in :mod:`controllers.gms.transfer_inputs`.
"""

from __future__ import annotations

import control
import numpy as np
from numpy.typing import ArrayLike

from controllers.gms.clock import ComplexArray
from controllers.gms.transfer_function import GMSTransferFunction
from controllers.gms.transfer_inputs import CoefficientSpec, _constant, _order

__all__ = ["GMSTransferFunction", "dominant_tf", "series_frequency_response"]


def dominant_tf(num: CoefficientSpec, den: CoefficientSpec, t: ArrayLike | None = None,
                order: int = 0) -> control.TransferFunction | GMSTransferFunction:
    r"""Dominant (GMS) transfer function of :math:`\sum a_i(t) y^{(i)} = \sum b_j(t) u^{(j)}`.

    .. math::

        G_0(p, t) = \frac{\sum_j b_j(t) p^j}{\sum_i a_i(t) p^i}, \qquad
        G_1 = G_0 - \frac{\partial_p P}{P}\, \frac{\partial G_0}{\partial t}.

    Parameters
    ----------
    num, den : array_like or callable
        Descending-power coefficients, python-control's convention. Without ``t``: 1-D
        constants. With ``t``: ``(n_coef, N)`` samples, callables of ``t``, or per-coefficient
        sequences (:data:`CoefficientSpec`); 1-D constants are held constant.
    t : array_like, optional
        Strictly increasing grid (at least 3 points).
    order : {0, 1}
        Order of the slow-variation expansion.

    Returns
    -------
    control.TransferFunction or GMSTransferFunction
        Without ``t``, ``control.tf(num, den)`` for both orders (the correction vanishes
        identically). With ``t``, a :class:`GMSTransferFunction`.

    Raises
    ------
    ValueError
        On non-finite or non-real coefficients, a zero leading denominator coefficient, shapes
        that do not match ``t``, a bad grid, an improper time-varying system or a bad order.

    Examples
    --------
    >>> import numpy as np
    >>> from controllers.gms import dominant_tf
    >>> g = dominant_tf([1.0], [1.0, 0.4, 4.0], order=1)
    >>> g.den[0][0]
    array([1. , 0.4, 4. ])
    >>> t = np.linspace(0.0, 100.0, 201)
    >>> G = dominant_tf([1.0], [1.0, 0.4, lambda s: 4.0 + 0.01 * s], t, order=1)
    >>> G.poles(50.0).size, round(G.slowness, 5)
    (6, 0.00063)
    >>> corr = G.frequency_response(1.0, 50.0) - G.with_order(0).frequency_response(1.0, 50.0)
    >>> round(float(abs(corr)), 5)
    0.00047
    """
    use = _order(order)
    if t is None:
        n, d = _constant("num", num), _constant("den", den)
        if d[0] == 0.0:
            raise ValueError(
                f"den[0] = {float(d[0])!r}: the leading denominator coefficient must be nonzero"
            )
        return control.tf(n, d)
    return GMSTransferFunction(num, den, t, use)


def series_frequency_response(first: GMSTransferFunction, second: GMSTransferFunction,
                              omega: ArrayLike, t_k: ArrayLike, order: int = 1) -> ComplexArray:
    r"""System function of the cascade ``u -> first -> second`` by Zadeh's product rule.

    .. math::

        H_{2\circ 1}(p, t) = \sum_k \frac{1}{k!} \frac{\partial^k H_2}{\partial p^k}
            \frac{\partial^k H_1}{\partial t^k}
        = G_{2,1} G_{1,1} + \frac{\partial G_{2,0}}{\partial p}
            \frac{\partial G_{1,0}}{\partial t} + O(\epsilon^2)

    at :math:`p = j\omega` (order 0: the frozen product :math:`G_{2,0} G_{1,0}`). The result
    depends on the order of the blocks through the cross term.

    Parameters
    ----------
    first, second : GMSTransferFunction
        The blocks, ``first`` driven by ``u`` (their own ``order`` is ignored).
    omega : array_like
        Angular frequencies.
    t_k : float or 1-D array_like
        Times inside both grids.
    order : {0, 1}
        Expansion order.

    Returns
    -------
    ndarray of complex
        Shape as :meth:`GMSTransferFunction.frequency_response`.
    """
    use = _order(order)
    w = np.asarray(omega, dtype=float)
    g1, g2 = first.with_order(use), second.with_order(use)
    out = g2.frequency_response(w, t_k) * g1.frequency_response(w, t_k)
    if use == 1:
        out = out + second.partial_p(1j * w, t_k) * first.partial_t(1j * w, t_k)
    return out
