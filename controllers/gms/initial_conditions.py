r"""Initial conditions of the papers' sine-like and cosine-like solutions (P eqs. 27, 28).

The comparisons of theory.md section 2 start the second-order equation
:math:`y'' + \omega_1 y' + \omega_0 y = 0` sine-like, :math:`y(x_0) = 0`,
:math:`y'(x_0) = k_i(x_0)`, or cosine-like, :math:`y(x_0) = 1`, :math:`y'(x_0) = k_r(x_0)`,
with the clock :math:`k = -\omega_1/2 + i\sqrt{q}`, :math:`q = \omega_0 - \omega_1^2/4`, at the
first grid point (:func:`controllers.gms.clock.clock`); where :math:`q(x_0) < 0`, :math:`k_i`
is replaced by :math:`\sqrt{-q(x_0)}`. ``y0`` is a unit amplitude, ``dy0`` in 1/[x]; the pair
is the ``y0, dy0`` of :func:`controllers.gms.second_order.solve_second_order`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from controllers.gms.clock import discriminant
from controllers.gms.inputs import Coefficient, _grid, _sample

__all__ = ["cosine_like", "sine_like"]


def _initial_clock(x: ArrayLike, omega1: Coefficient, omega0: Coefficient) -> tuple[float, float]:
    xg = _grid(x)
    w1 = _sample("omega1", omega1, xg)
    w0 = _sample("omega0", omega0, xg)
    q0 = float(discriminant(w1[:1], w0[:1])[0])
    return -0.5 * float(w1[0]), float(np.sqrt(abs(q0)))


def sine_like(x: ArrayLike, omega1: Coefficient, omega0: Coefficient) -> tuple[float, float]:
    r"""Initial conditions of the papers' sine-like solution (P eq. 27).

    Parameters
    ----------
    x, omega1, omega0
        As in :func:`solve_second_order`.

    Returns
    -------
    tuple of float
        ``(y0, dy0) = (0, k_i(x0))``; where the clock is real (``q < 0``) ``k_i`` is replaced by
        half the root separation :math:`\sqrt{-q(x_0)}`, so the fast solution is
        :math:`e^{\int k_r}\sinh\int\sqrt{-q}`.
    """
    _, ki = _initial_clock(x, omega1, omega0)
    return 0.0, ki


def cosine_like(x: ArrayLike, omega1: Coefficient, omega0: Coefficient) -> tuple[float, float]:
    r"""Initial conditions of the papers' cosine-like solution (P eq. 28).

    Parameters
    ----------
    x, omega1, omega0
        As in :func:`solve_second_order`.

    Returns
    -------
    tuple of float
        ``(y0, dy0) = (1, k_r(x0))`` with :math:`k_r = -\omega_1/2`.
    """
    kr, _ = _initial_clock(x, omega1, omega0)
    return 1.0, kr
