"""Wind-axis lift, drag and side-force coefficients from body-axis force coefficients.

Body axes as in :mod:`hypergym.vehicles.panel` (``C_X, C_Y, C_Z``: force / (q S));
angles in rad. :mod:`hypergym.vehicles.panel` re-exports the function.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["wind_axis_coefficients"]

FloatArray = NDArray[np.float64]


def wind_axis_coefficients(coefficients: ArrayLike, alpha: ArrayLike,
                           beta: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Lift, drag and side-force coefficients from body-axis ``C_X, C_Y, C_Z``.

    Parameters
    ----------
    coefficients : array_like, shape (..., >=3)
        ``C_X, C_Y, C_Z`` first.
    alpha, beta : array_like
        Angle of attack and sideslip (rad).

    Returns
    -------
    C_L, C_D, C_Q : ndarray
        Lift (normal to V in the plane of symmetry, up positive), drag (against V) and
        side force (wind axes, to the right).
    """
    c = np.asarray(coefficients, dtype=float)
    a, b = np.asarray(alpha, dtype=float), np.asarray(beta, dtype=float)
    cx, cy, cz = c[..., 0], c[..., 1], c[..., 2]
    ca, sa, cb, sb = np.cos(a), np.sin(a), np.cos(b), np.sin(b)
    lift = cx * sa - cz * ca
    drag = -(cx * ca * cb + cy * sb + cz * sa * cb)
    side = -cx * ca * sb + cy * cb - cz * sa * sb
    return np.asarray(lift), np.asarray(drag), np.asarray(side)
