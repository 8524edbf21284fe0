r"""Reference invariants: the one choice that separates first- and second-order GMS solutions.

Every slow x fast solution of this package is the Liouville-Green (LG) pair of a *reference
invariant* ``P`` (:mod:`controllers.gms.bounds`),

.. math::

    y_\pm = |P|^{-1/4} e^{-\frac12\int\omega_1} e^{\pm\sigma\int|P|^{1/2}},

which solves :math:`z'' + (P - a''/a) z = 0` exactly, :math:`a = |P|^{-1/4}`, while the true
Liouville form is :math:`z'' + \Omega z = 0`. Three choices (``slow``):

``"modulus"``
    :math:`P = q = \omega_0 - \omega_1^2/4`, the papers' :math:`D^{-1/4}` slow factor.
``"full"``
    :math:`P = \Omega = q - \omega_1'/2`, the full first-order GMS form. The neglected term is
    :math:`a''/a`, of relative size :math:`\epsilon^2`; the error is :math:`O(\epsilon)` over
    :math:`O(1/\epsilon)` radians.
``"second"``
    The next term of the expansion,

    .. math::

        P_2 = \Omega + \frac{a_1''}{a_1}, \qquad a_1 = |\Omega|^{-1/4}, \qquad
        \frac{a_1''}{a_1} = |\Omega|^{1/2}\, a_1 a_1''
        \quad(a_1 a_1'' \text{ from } :func:`controllers.gms.bounds.liouville_green_defect`).

    Its LG pair solves :math:`z'' + (P_2 - a_2''/a_2) z = 0`, :math:`a_2 = |P_2|^{-1/4}`, so
    the neglected term is :math:`a_2''/a_2 - a_1''/a_1 = O(\epsilon^4)` relative to
    :math:`\Omega`. This is the amplitude-phase (Milne) equation :math:`\theta'^2 = \Omega +
    a''/a`, :math:`a = \theta'^{-1/2}`, iterated once from :math:`a_1`: the third-order
    phase-integral approximation of Fröman and Fröman. For :math:`\Omega = c e^{\lambda x}` it
    gives the phase :math:`t - 1/(8t)` of Hankel's expansion of :math:`J_0, Y_0` (``t`` the
    Bessel argument), where the first order gives ``t``. Over :math:`O(1/\epsilon)` radians the
    phase error is :math:`O(\epsilon^3)` and the amplitude error :math:`O(\epsilon^4)`, against
    :math:`O(\epsilon)` at first order; matching the initial slope with a first-order accurate
    :math:`P_2'(x_0)` keeps that.

    Olver's argument carries over unchanged: it holds for *any* reference ``P`` that keeps its
    sign, with :math:`g = P - \Omega` in the error control
    (:func:`controllers.gms.bounds.error_control`), here :math:`g = a_1''/a_1`. The
    error-control density :math:`|a_2 a_2'' - g a_2^2|` is then :math:`O(\epsilon^4)` per
    radian. It needs :math:`P_2', P_2''`, i.e. up to the fourth
    derivative of :math:`\Omega`; they are second-order differences of ``g`` on the grid, so
    the bound carries an :math:`O(h^2)` grid error in ``F`` that the rigorous statement does not
    cover (as the first-order bound's differences of the coefficients).

Derivatives of the coefficients are second-order differences on the grid (``d1``, ``d2``) or,
where the caller has them, exact (:class:`LiouvilleDerivatives`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from controllers.gms.bounds import liouville_green_defect

__all__ = [
    "SLOW_MODES",
    "LiouvilleDerivatives",
    "ReferenceInvariant",
    "SlowMode",
    "liouville_derivatives",
    "reference_invariant",
]

SlowMode = Literal["full", "modulus", "second"]
SLOW_MODES = ("full", "modulus", "second")

Array = NDArray[np.float64]
Difference = Callable[[Array], Array]
"""A grid difference operator: samples ``(..., N)`` to their derivative along the last axis."""


@dataclass(frozen=True)
class LiouvilleDerivatives:
    r"""First and second derivatives of :math:`\Omega = q - \omega_1'/2` on the grid.

    Attributes
    ----------
    d1, d2 : ndarray
        :math:`\Omega'` (1/[x]^3) and :math:`\Omega''` (1/[x]^4).
    """

    d1: Array
    d2: Array


@dataclass(frozen=True)
class ReferenceInvariant:
    r"""A reference invariant ``P`` with its derivatives and :math:`g = P - \Omega`.

    Attributes
    ----------
    p, dp, d2p : ndarray
        ``P`` (1/[x]^2) and its first two derivatives.
    g : ndarray or None
        ``P - Omega`` (``None`` when ``P`` is ``Omega`` itself).
    """

    p: Array
    dp: Array
    d2p: Array
    g: Array | None


def liouville_derivatives(w1: Array, q: Array, d1: Difference,
                          d2: Difference) -> LiouvilleDerivatives:
    r""":math:`\Omega'` and :math:`\Omega''` by differences, without differencing a difference.

    Parameters
    ----------
    w1, q : ndarray
        :math:`\omega_1` (1/[x]) and :math:`q` (1/[x]^2) on the grid.
    d1, d2 : callable
        First and second difference operators of the grid.

    Returns
    -------
    LiouvilleDerivatives
        :math:`\Omega' = q' - \omega_1''/2`, :math:`\Omega'' = q'' - (\omega_1'')'/2`.
    """
    d2w1 = d2(w1)
    return LiouvilleDerivatives(d1(q) - 0.5 * d2w1, d2(q) - 0.5 * d1(d2w1))


def second_order_shift(om: Array, d_om: LiouvilleDerivatives) -> Array:
    r"""The second-order term :math:`g = a_1''/a_1 = |\Omega|^{1/2} a_1 a_1''` (1/[x]^2).

    Parameters
    ----------
    om : ndarray
        :math:`\Omega` (nonzero).
    d_om : LiouvilleDerivatives
        Its derivatives.

    Returns
    -------
    ndarray
        ``g`` with :math:`P_2 = \Omega + g`.
    """
    with np.errstate(divide="ignore", invalid="ignore"):  # Omega = 0 past a turning point
        return np.asarray(liouville_green_defect(om, d_om.d1, d_om.d2) * np.sqrt(np.abs(om)))


def reference_invariant(slow: SlowMode, w1: Array, q: Array, om: Array, d1: Difference,
                        d2: Difference,
                        d_om: LiouvilleDerivatives | None = None) -> ReferenceInvariant:
    r"""The reference invariant of ``slow`` (module docstring) and its derivatives on the grid.

    Parameters
    ----------
    slow : {"full", "modulus", "second"}
        Which invariant.
    w1, q, om : ndarray
        :math:`\omega_1`, :math:`q` and :math:`\Omega` on the grid.
    d1, d2 : callable
        First and second difference operators of the grid.
    d_om : LiouvilleDerivatives, optional
        Exact derivatives of :math:`\Omega` (``"full"`` and ``"second"``); differences if
        omitted.

    Returns
    -------
    ReferenceInvariant
        ``P``, ``P'``, ``P''`` and ``g``.
    """
    if slow == "modulus":
        return ReferenceInvariant(q, d1(q), d2(q), q - om)
    if d_om is None:
        d_om = liouville_derivatives(w1, q, d1, d2)
    if slow == "full":
        return ReferenceInvariant(om, d_om.d1, d_om.d2, None)
    g = second_order_shift(om, d_om)
    with np.errstate(invalid="ignore"):
        return ReferenceInvariant(om + g, d_om.d1 + d1(g), d_om.d2 + d2(g), g)
