r"""Olver-type error bounds and the validity criterion of the first-order GMS solution.

Derivation (Olver, *Asymptotics and Special Functions*, ch. 6, Theorems 2.1 and 11.1, redone
for an initial-value normalisation). Write the exact equation in Liouville form
:math:`z'' + \Omega z = 0`, :math:`y = E z`, :math:`E = \exp(-\tfrac12\int_{x_0}^x\omega_1)`,
and approximate it with the Liouville-Green (LG) functions of a *reference* invariant ``P``
(``P = Omega`` for ``slow="full"``, ``P = q`` for ``slow="modulus"``):

.. math::

    w_\pm = a\, e^{\pm\varphi}, \quad a = |P|^{-1/4}, \quad
    \varphi = \sigma \int_{x_0}^{x} |P|^{1/2}, \quad \sigma = i \ (P>0),\ 1 \ (P<0).

They solve :math:`w'' + (P - a''/a) w = 0` exactly, with Wronskian :math:`-2\sigma`. The error
:math:`e = z - z_{LG}` of the LG combination with the same value and slope at :math:`x_0`
solves :math:`e'' + (P - a''/a) e = h z`, :math:`h = P - \Omega - a''/a`, :math:`e(x_0) =
e'(x_0) = 0`, so :math:`e(x) = \int_{x_0}^x K(x,t) h(t) z(t) dt` with
:math:`K = a(x)a(t)\sin(\theta(x)-\theta(t))` (oscillatory) or
:math:`a(x)a(t)\sinh(\xi(x)-\xi(t))` (exponential). With
:math:`|z_{LG}| \le M a\,e^{\operatorname{Re}\varphi}`, :math:`M = |c_+| + |c_-|`, Gronwall's
inequality gives, with the error-control function

.. math::

    F(x) = \int_{x_0}^{x} \left| a a'' - a^2 (P - \Omega) \right| dt, \qquad
    a a'' = \tfrac{5}{16}|P|^{-5/2}P'^2 - \tfrac14 \operatorname{sgn}(P) |P|^{-3/2} P'',

.. math::

    |y - y_{GMS}| \le M\, |P|^{-1/4} E\, e^{\operatorname{Re}\varphi}\, G(F), \qquad
    G(F) = e^{F} - 1 \ (P > 0), \quad e^{F/2} - 1 \ (P < 0).

For ``P = Omega`` the integrand is :math:`|\Omega^{-1/4} (\Omega^{-1/4})''|` (theory.md
section 2); for ``P = q`` Olver's extra term :math:`g|P|^{-1/2}`, :math:`g = \omega_1'/2`,
enters. F is the total variation of Olver's :math:`F` from :math:`x_0`, and the bound is
rigorous for exact coefficients wherever ``P`` keeps its sign on :math:`[x_0, x]`.

For a forcing the same argument applied to the Green's function (an LG solution started at
``t`` with value 0 and slope 1) bounds the error of the Duhamel integral by
:math:`G(F(x))\, a E e^{\operatorname{Re}\varphi}(x) \int_{x_0}^x |f| a\,
e^{-\operatorname{Re}\varphi}/E\, dt`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controllers.gms.clock import FloatArray, cumulative_trapezoid_integral

__all__ = [
    "Validity",
    "bound_growth",
    "error_control",
    "error_control_density",
    "liouville_green_defect",
    "slowness",
    "validity",
]


def liouville_green_defect(p: FloatArray, dp: FloatArray, d2p: FloatArray) -> FloatArray:
    r"""Signed :math:`a a''`, :math:`a = |P|^{-1/4}`: what the LG functions of ``P`` leave out.

    The LG functions :math:`a e^{\pm\varphi}` solve :math:`w'' + (P - a''/a) w = 0`, and
    :math:`a''/a = a a'' |P|^{1/2}`; Olver's error control integrates :math:`|a a''|`.

    Parameters
    ----------
    p, dp, d2p : ndarray
        Reference invariant ``P`` (1/[x]^2) and its first and second derivatives; ``P`` must not
        vanish.

    Returns
    -------
    ndarray
        :math:`a a'' = \tfrac{5}{16}|P|^{-5/2}P'^2 - \tfrac14 \operatorname{sgn}(P)|P|^{-3/2}P''`
        (1/[x]).
    """
    ap = np.abs(p)
    return np.asarray((5.0 / 16.0) * ap**-2.5 * dp**2 - 0.25 * np.sign(p) * ap**-1.5 * d2p)


def error_control_density(
    p: FloatArray, dp: FloatArray, d2p: FloatArray, g: FloatArray | None = None
) -> FloatArray:
    """Integrand :math:`|a a'' - g a^2|` of the error-control function, :math:`a = |P|^{-1/4}`.

    Parameters
    ----------
    p, dp, d2p : ndarray
        Reference invariant ``P`` (1/[x]^2) and its first and second derivatives; ``P`` must not
        vanish.
    g : ndarray, optional
        ``P - Omega`` (1/[x]^2), zero when ``P`` is the Liouville invariant itself.

    Returns
    -------
    ndarray
        Nonnegative density (1/[x]).
    """
    aa2 = liouville_green_defect(p, dp, d2p)
    if g is not None:
        aa2 = aa2 - g / np.sqrt(np.abs(p))
    return np.asarray(np.abs(aa2))


def error_control(
    x: FloatArray, p: FloatArray, dp: FloatArray, d2p: FloatArray, g: FloatArray | None = None
) -> FloatArray:
    r"""Error-control function :math:`F(x) = \int_{x_0}^x |a a'' - g a^2|\,dt` (dimensionless).

    Parameters
    ----------
    x : ndarray
        Grid (units [x]).
    p, dp, d2p, g : ndarray
        As in :func:`error_control_density`.

    Returns
    -------
    ndarray
        Nondecreasing ``F``, zero at ``x[0]``, by the trapezoid rule (error :math:`O(h^2)`;
        monotone because the integrand is nonnegative).
    """
    return cumulative_trapezoid_integral(error_control_density(p, dp, d2p, g), x)


def slowness(p: FloatArray, dp: FloatArray) -> FloatArray:
    r"""Local slowness :math:`\rho = |P'|/|P|^{3/2}`: relative change of ``P`` per radian of phase.

    Parameters
    ----------
    p, dp : ndarray
        Reference invariant and its derivative.

    Returns
    -------
    ndarray
        :math:`\rho` (dimensionless). Near a simple turning point :math:`\rho \sim
        |x - x_t|^{-3/2}`; for the Airy equation :math:`\rho = 1` one unit from the turning
        point, where :math:`\zeta = \tfrac23|x|^{3/2} = 2/3`.
    """
    return np.asarray(np.abs(dp) / np.abs(p) ** 1.5)


def bound_growth(F: FloatArray, oscillatory: bool) -> FloatArray:
    """Olver's growth factor :math:`G(F) = e^F - 1` (oscillatory) or :math:`e^{F/2} - 1`.

    Parameters
    ----------
    F : ndarray
        Error-control function.
    oscillatory : bool
        Whether the reference invariant is positive.

    Returns
    -------
    ndarray
        ``G(F)``, accurate also for small ``F`` (``expm1``); ``inf`` where it overflows
        (``F`` above about 709, as near a turning point: no error control, an infinite
        bound), without a warning.
    """
    with np.errstate(over="ignore"):
        return np.asarray(np.expm1(F if oscillatory else 0.5 * F))


@dataclass(frozen=True)
class Validity:
    """Where the first-order solution is claimed, and why it stops.

    Attributes
    ----------
    mask : ndarray of bool
        True on the leading run of grid points satisfying every criterion.
    reason : str
        Empty if valid to the end of its domain, else which criterion failed first and where.
    """

    mask: np.ndarray
    reason: str


def validity(
    x: FloatArray,
    n_domain: int,
    p: FloatArray,
    rho: FloatArray,
    F: FloatArray,
    *,
    rho_max: float,
    f_max: float,
    cell_max: float,
) -> Validity:
    r"""Validity mask: the leading run of points that are slow, resolved and well controlled.

    A grid point ``x_j`` is valid when every point of ``[x_0, x_j]`` is before the first turning
    point (``j < n_domain``) and has

    1. :math:`\rho = |P'|/|P|^{3/2} \le` ``rho_max`` (``P`` changes by less than ``rho_max``
       of itself per radian of phase: away from turning points);
    2. a relative change of ``P`` across the grid cell of at most ``cell_max`` (the grid
       resolves the slow coefficients, so the quadratures behind the bound are accurate);
    3. :math:`F \le` ``f_max`` (the LG error control is small, so the bound is meaningful).

    The mask is a prefix: the bound accumulates from :math:`x_0`, so a point past a failure is
    not claimed either.

    Parameters
    ----------
    x : ndarray
        Grid.
    n_domain : int
        Number of leading points before the first turning point.
    p, rho, F : ndarray
        Reference invariant, slowness and error control on the first ``n_domain`` points.
    rho_max, f_max, cell_max : float
        Thresholds of criteria 1-3.

    Returns
    -------
    Validity
        The mask over the whole grid and the reason it ends.
    """
    ok = np.zeros(x.size, dtype=bool)
    if n_domain == 0:
        return Validity(ok, "")
    cell = np.zeros(n_domain)
    if n_domain > 1:
        cell[1:] = np.abs(np.diff(p)) / np.minimum(np.abs(p[:-1]), np.abs(p[1:]))
    tests = (
        (rho <= rho_max, "variation too fast: slowness |P'|/|P|^1.5 = {:.3g} > {:.3g}", rho,
         rho_max),
        (cell <= cell_max, "grid too coarse: P changes by {:.3g} > {:.3g} across a cell", cell,
         cell_max),
        (F <= f_max, "variation too fast: error control F = {:.3g} > {:.3g}", F, f_max),
    )
    first = n_domain
    reason = ""
    for good, text, value, limit in tests:
        bad = np.flatnonzero(~good)
        if bad.size and bad[0] < first:
            first = int(bad[0])
            reason = (text.format(value[first], limit) + f" at x={x[first]:.6g}; "
                      "solution not claimed (bound not given) from there on")
    ok[:first] = True
    return Validity(ok, reason)
