r"""Continuous state-feedback gains compensated for the zero-order hold of a sampled loop.

A gain ``K`` designed in continuous time for :math:`\dot x = A x + B u` is flown by the envs
as ``u_k = -K x_k`` held over each control step ``h``. One step of that loop is

.. math::

    x_{k+1} = (\Phi - \Gamma K)\,x_k, \qquad \Phi = e^{A h}, \qquad
    \Gamma = \int_0^h e^{A s}\,ds\; B,

which differs from the designed :math:`e^{(A - BK) h}` by
:math:`-\tfrac{h^2}{2} B K (A - BK) + O(h^3)`: the hold acts like a delay of half a step. Over
a fixed time the sampled closed loop's modes (eigenvalues and, with several inputs, the
eigenvectors, which is what the modal specification measures) are off by :math:`O(h)`.
The half-step compensation

.. math::

    K_h = K \left(I + \tfrac{h}{2} (A - B K)\right)

makes :math:`\Phi - \Gamma K_h = e^{(A - BK) h} + O(h^3)` (expand both to second order:
:math:`(A - BK)^2 = A^2 - ABK - BKA + BKBK`), so the sampled loop follows the continuous
design to :math:`O(h^2)` over a fixed time.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from controllers.gms.clock import FloatArray

__all__ = ["hold_compensation"]


def hold_compensation(A: ArrayLike, B: ArrayLike, K: ArrayLike, dt: float) -> FloatArray:
    """Gains ``K (I + dt/2 (A - B K))`` for a loop sampled with a zero-order hold of ``dt``.

    Parameters
    ----------
    A : array_like, shape (..., k, k)
        State matrices (1/s).
    B : array_like, shape (..., k, m)
        Input matrices of the inputs the gains drive (state units per input unit per s).
    K : array_like, shape (..., m, k)
        Continuous-time gains, ``u = -K x`` (input units per state unit).
    dt : float
        Control step of the hold (s), positive and finite.

    Returns
    -------
    ndarray, shape (..., m, k)
        Compensated gains (input units per state unit).

    Raises
    ------
    ValueError
        For a ``dt`` that is not a positive finite number, or shapes that do not agree.
    """
    if isinstance(dt, bool) or not isinstance(dt, int | float | np.integer | np.floating) \
            or not np.isfinite(dt) or not dt > 0:
        raise ValueError(f"dt={dt!r} must be a positive finite number (s)")
    AA = np.asarray(A, dtype=float)
    BB = np.asarray(B, dtype=float)
    KK = np.asarray(K, dtype=float)
    k = AA.shape[-1]
    if AA.ndim < 2 or AA.shape[-2] != k or BB.shape[-2] != k or KK.shape[-1] != k \
            or KK.shape[-2] != BB.shape[-1] or AA.shape[:-2] != BB.shape[:-2] \
            or AA.shape[:-2] != KK.shape[:-2]:
        raise ValueError(f"shapes A {AA.shape}, B {BB.shape}, K {KK.shape} do not agree: "
                         "(..., k, k), (..., k, m), (..., m, k)")
    Acl = AA - BB @ KK
    return np.asarray(KK @ (np.eye(k) + 0.5 * float(dt) * Acl), dtype=float)
