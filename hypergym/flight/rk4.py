"""The classical fixed-step Runge-Kutta step, once for every fixed-step integration.

Used by the re-entry env's nonlinear-fidelity mode (:mod:`hypergym.models.planar_stepper`), the
minor-circle linearisation check (:mod:`hypergym.models.minor_circle`) and the spurious-damping
study (:mod:`controllers.minor_circle_study.damping`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["rk4_step"]


def rk4_step(f: Callable[[Any, NDArray[np.float64]], NDArray[np.float64]], t: Any,
             x: NDArray[np.float64], h: float) -> NDArray[np.float64]:
    """One classical RK4 step of ``x' = f(t, x)`` from ``(t, x)`` over ``h``.

    Parameters
    ----------
    f : callable
        Right-hand side ``f(t, x)``, in the units of ``x`` per unit of ``t``.
    t : float or ndarray
        Time at the start of the step (s); an array for batched states.
    x : ndarray
        State at ``t``.
    h : float
        Step (s).

    Returns
    -------
    ndarray
        The state at ``t + h``; local error :math:`O(h^5)`.
    """
    k1 = f(t, x)
    k2 = f(t + 0.5 * h, x + (0.5 * h) * k1)
    k3 = f(t + 0.5 * h, x + (0.5 * h) * k2)
    k4 = f(t + h, x + h * k3)
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
