r"""Lees' stagnation pressure coefficient behind a normal shock (modified Newtonian law).

``C_p,max(M)`` (-) and its analytic Mach derivative, for the modified Newtonian pressure law
``C_p = C_p,max sin^2 delta`` of :mod:`hypergym.vehicles.panel` (which re-exports both).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["lees_cp_max", "lees_cp_max_derivative"]

FloatArray = NDArray[np.float64]


def lees_cp_max(mach: ArrayLike, gamma: float = 1.4) -> FloatArray:
    r"""Stagnation pressure coefficient behind a normal shock (Lees' modified Newtonian).

    .. math::

        C_{p,max} = \frac{2}{\gamma M^2}\left[
            \left(\frac{(\gamma+1)^2 M^2}{4\gamma M^2 - 2(\gamma-1)}\right)^{\gamma/(\gamma-1)}
            \frac{1 - \gamma + 2\gamma M^2}{\gamma + 1} - 1\right]

    (Rayleigh pitot formula; Anderson, *Hypersonic and High-Temperature Gas Dynamics*,
    eq. 3.15). It tends to 1.839 as ``M -> infinity`` for ``gamma = 1.4``.

    Parameters
    ----------
    mach : array_like
        Freestream Mach number, at least 1.
    gamma : float
        Ratio of specific heats (-).

    Returns
    -------
    ndarray
        ``C_p,max`` (-).
    """
    m = np.asarray(mach, dtype=float)
    if np.any(~np.isfinite(m)) or np.any(m < 1.0):
        raise ValueError(f"Lees' stagnation coefficient needs Mach >= 1, got {m.min()!r}")
    g = gamma
    m2 = m * m
    p02 = ((g + 1) ** 2 * m2 / (4 * g * m2 - 2 * (g - 1))) ** (g / (g - 1)) \
        * (1 - g + 2 * g * m2) / (g + 1)
    return np.asarray(2.0 / (g * m2) * (p02 - 1.0))


def lees_cp_max_derivative(mach: ArrayLike, gamma: float = 1.4) -> FloatArray:
    """Derivative of :func:`lees_cp_max` with respect to Mach (analytic), (-)."""
    m = np.asarray(mach, dtype=float)
    g = gamma
    m2 = m * m
    a = (g + 1) ** 2 * m2 / (4 * g * m2 - 2 * (g - 1))
    da = (g + 1) ** 2 * (-2 * (g - 1)) * 2 * m / (4 * g * m2 - 2 * (g - 1)) ** 2
    e = g / (g - 1)
    b = (1 - g + 2 * g * m2) / (g + 1)
    db = 4 * g * m / (g + 1)
    p02 = a**e * b
    dp02 = e * a ** (e - 1) * da * b + a**e * db
    return np.asarray(2.0 / g * (dp02 / m2 - 2.0 * (p02 - 1.0) / m**3))
