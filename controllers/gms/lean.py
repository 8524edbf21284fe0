r"""The lean GMS path: only the slow x fast total, in a few passes over the grid.

:func:`propagate` returns what :func:`controllers.gms.solve_second_order` returns as ``total``
for the homogeneous equation :math:`y'' + \omega_1 y' + \omega_0 y = 0` (``slow="full"`` for
``order=1``, ``slow="second"`` for ``order=2``), and nothing else: no fast or frozen solution,
no error bound, validity mask, turning-point locations or warnings. It is the same
mathematics, evaluated more cheaply:

* the phase and envelope integrals by the same fixed piecewise-quadratic cumulative rule, with
  its weights built once per grid (:class:`controllers.gms.grid_rules.GridRule`) and applied
  as products and one ``cumsum`` instead of scipy's general unequal-interval path;
* the coefficient derivatives by the same differences, built once, and only where they are
  used (first order needs :math:`\Omega` on the grid but :math:`\Omega'` at ``x[0]`` only);
  where a coefficient comes with exact derivatives (an object with a ``derivative(nu)``
  method, e.g. :class:`scipy.interpolate.CubicSpline`) those are used instead;
* the real combination :math:`a\,e^{-\frac12\int\omega_1} R\cos(\theta - \phi)` (one cosine)
  instead of two complex exponentials, with :math:`-\phi` as the running sum's start; the
  envelope integral is skipped when :math:`\omega_1 \equiv 0`;
* the input checks in as few passes as give the same verdicts: a grid equal to one whose rules
  are kept was valid, a float64 grid with finite ends and positive steps is valid, a float64
  coefficient with a finite sum has no NaN or infinite entry; anything else goes through the
  entry-by-entry checks of :func:`controllers.gms.solve_second_order`, which name the entry;
* for one profile, the fit at ``x[0]`` in scalar arithmetic (the same IEEE operations as on the
  rows of a stack, so :func:`controllers.gms.propagate_batch` gives the same bits).

Equality with the full path. With sampled coefficients (arrays or plain callables) every
operation is one of the full path's, up to the grouping of a product and the cosine form, so the
results agree to rounding: a few units of :math:`\epsilon` per operation, times the phase
:math:`|\theta|` in radians for the trigonometric part. With exact derivatives the results
differ from the full path by the full path's own :math:`O(h^2)` difference error in the slow
factor, and are the more accurate of the two.

Past the first sign change of :math:`q` or :math:`\Omega` (and of :math:`P_2` for
``order=2``, :mod:`controllers.gms.reference`) the total is NaN, as in the full path.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from controllers.gms.clock import FloatArray, second_derivative
from controllers.gms.grid_rules import GridRule, is_grid
from controllers.gms.inputs import Coefficient, _grid, _sample, _scalar
from controllers.gms.lg_total import Start, lg_total, stack_of_one
from controllers.gms.reference import (
    LiouvilleDerivatives,
    liouville_derivatives,
    second_order_shift,
)

__all__ = ["Differentiable", "propagate"]

_ORDERS = (1, 2)
Array = NDArray[np.float64]


@runtime_checkable
class Differentiable(Protocol):
    """A coefficient with exact derivatives (scipy's splines and ``PPoly`` qualify)."""

    def __call__(self, x: FloatArray) -> ArrayLike:
        """Values at ``x``."""
        ...

    def derivative(self, nu: int = 1) -> Callable[[FloatArray], ArrayLike]:
        """The ``nu``-th derivative as a callable of ``x``."""
        ...


def check_order(order: object) -> int:
    """``order`` as an int after checking it is 1 or 2 (numpy integers accepted)."""
    if isinstance(order, bool) or not isinstance(order, int | np.integer) or order not in _ORDERS:
        raise ValueError(f"order must be 1 or 2, got {order!r}")
    return int(order)


def checked_grid(x: ArrayLike) -> Array:
    """``x`` as a float grid after :func:`controllers.gms.inputs._grid`'s checks.

    A float64 1-D array of at least 3 points whose first and last values are finite and whose
    differences are all positive is a valid grid (the differences are NaN or not positive
    wherever a value is NaN or infinite), and is returned as it is, without a copy; anything
    else goes through ``_grid``, which converts it or raises its error by name.
    """
    if (isinstance(x, np.ndarray) and x.dtype == np.float64 and x.ndim == 1 and x.size >= 3
            and is_grid(x, x[1:] - x[:-1])):
        return x
    return _grid(x)


def grid_rule(x: ArrayLike) -> tuple[Array, GridRule]:
    """``x`` checked as a grid (:func:`checked_grid`), and its rules (:meth:`GridRule.on`).

    A float64 array equal to a grid whose rules are kept is valid without further checks.
    """
    if isinstance(x, np.ndarray) and x.dtype == np.float64 and x.ndim == 1:
        rule = GridRule.cached(x)
        if rule is not None:
            return x, rule
    xg = checked_grid(x)
    return xg, GridRule.on(xg)


def _coefficient(name: str, value: Coefficient, x: Array) -> Array:
    """:func:`controllers.gms.inputs._sample`, without its copy for a valid float64 array.

    A float64 array of ``x``'s shape whose sum is finite has no NaN or infinite entry (either
    would make the sum NaN or infinite) and is returned as it is; anything else (a callable,
    another dtype or shape, or a sum that is not finite, also when it merely overflows) goes
    through ``_sample``, which samples, converts and checks entry by entry.
    """
    if (isinstance(value, np.ndarray) and value.dtype == np.float64 and value.shape == x.shape
            and math.isfinite(np.add.reduce(value))):
        return value
    return _sample(name, value, x)


def _zeros(value: object, x: Array) -> bool:
    """Whether ``value`` is a float64 array of zeros of ``x``'s shape (a valid, flat omega1)."""
    return (isinstance(value, np.ndarray) and value.dtype == np.float64
            and value.shape == x.shape and not np.count_nonzero(value))


def _derivatives(name: str, value: Coefficient, x: FloatArray, count: int) -> list[Array] | None:
    """Exact derivatives 1..count of a :class:`Differentiable` coefficient on ``x``, else None."""
    derivative = getattr(value, "derivative", None)
    if not (callable(value) and callable(derivative)):
        return None
    return [_sample(f"{name} derivative {k}", derivative(k), x) for k in range(1, count + 1)]


def _exact_liouville(rule: GridRule, w1: Array, w0: Array, d_w1: list[Array] | None,
                     d_w0: list[Array] | None) -> LiouvilleDerivatives:
    r""":math:`\Omega', \Omega''` from the coefficients' derivatives (differences where missing)."""
    x = rule.x
    if d_w1 is None:
        s1 = second_derivative(w1, x)
        d_w1 = [rule.derivative(w1), s1, rule.derivative(s1)]
    if d_w0 is None:
        d_w0 = [rule.derivative(w0), second_derivative(w0, x)]
    a1, a2, a3 = d_w1
    b1, b2 = d_w0
    return LiouvilleDerivatives(b1 - 0.5 * w1 * a1 - 0.5 * a2,
                                b2 - 0.5 * (a1**2 + w1 * a2) - 0.5 * a3)


def _first_change(p: Array) -> NDArray[np.intp] | None:
    """Per row, :func:`controllers.gms.turning_points.first_sign_change` of ``p`` (M, N).

    None when no row changes sign (the usual case: one reduction; NaN fails it and takes the
    long way, in which NaN counts as no sign change). One profile, shape (N,), is a stack of
    one.
    """
    if p.min() > 0.0:
        return None
    p = p.reshape(-1, p.shape[-1])
    if (p[:, 0] > 0.0).all():
        bad = p <= 0.0
    else:
        bad = p * np.sign(p[:, :1]) <= 0.0
    idx = bad.argmax(axis=1)
    hit = bad[np.arange(p.shape[0]), idx]
    return np.asarray(np.where(hit, idx, p.shape[1]), dtype=np.intp)


def _earliest(*changes: NDArray[np.intp] | None) -> NDArray[np.intp] | None:
    """Row by row, the first of several :func:`_first_change` results (None: no change)."""
    found = [n for n in changes if n is not None]
    if not found:
        return None
    return functools.reduce(np.minimum, found)


def lean_rows(rule: GridRule, w1: Array, w0: Array, y0: Start, dy0: Start, order: int,
              d_w1: list[Array] | None = None, d_w0: list[Array] | None = None, *,
              flat: bool | None = None, out: Array | None = None) -> Array:
    """The lean total for a stack of profiles on one grid (the kernel of the public functions).

    Parameters
    ----------
    rule : GridRule
        The grid's rules (``N`` points).
    w1, w0 : ndarray, shape (M, N) or (N,)
        Validated coefficients (one profile may come as 1-D arrays, then the result is 1-D).
    y0, dy0 : ndarray, shape (M,), or float
        Initial conditions (floats for one profile as 1-D arrays).
    order : {1, 2}
        First order (``slow="full"``) or with the second-order correction (``slow="second"``).
    d_w1, d_w0 : list of ndarray, optional
        Exact derivatives of ``w1`` (first to third) and ``w0`` (first and second), same shape.
    flat : bool, optional
        Whether ``w1`` is zero everywhere, if the caller knows (checked here otherwise). A zero
        row gives the same bits on the damped path (its damping terms are exact zeros and
        ones), so ``False`` for a stack with some zero rows is right too.
    out : ndarray, shape of ``w0``, optional
        A float64 buffer that may receive the result (then returned); the caller uses the
        returned array either way.

    Returns
    -------
    ndarray, shape (M, N) or (N,)
        The totals, NaN from each row's first sign change of ``q``, ``Omega`` (or ``P_2``) on.
    """
    x = rule.x
    if flat is None:
        flat = not np.count_nonzero(w1)
    if flat:
        q = w0  # (w0 - 0.25 * 0 is w0 exactly)
    else:
        q = np.square(w1)
        q *= -0.25
        q += w0
    exact = d_w1 is not None or d_w0 is not None
    if d_w1 is not None:
        om = q - 0.5 * d_w1[0]
    elif flat:
        om = q
    else:
        om = rule.derivative(w1)
        om *= -0.5
        om += q
    d_om: LiouvilleDerivatives | None = None
    if exact:
        d_om = _exact_liouville(rule, w1, w0, d_w1, d_w0)
    dp0: Start
    if order == 1:
        p = om
        if d_om is not None:
            dp0 = d_om.d1[..., 0]
        else:  # Omega'(x0) = q'(x0) - omega1''(x0)/2, from the first four points only
            dp0 = rule.start_slope(q)
            if not flat:
                dp0 = dp0 - 0.5 * second_derivative(w1[..., :4], x[:4])[..., 0]
        n = _first_change(q) if flat else _earliest(_first_change(q), _first_change(om))
    else:
        if d_om is None:
            d_om = liouville_derivatives(w1, q, rule.derivative,
                                         lambda f: second_derivative(f, x))
        g = second_order_shift(om, d_om)
        with np.errstate(invalid="ignore"):
            p = om + g
        dp0 = d_om.d1[..., 0] + rule.start_slope(g)
        n = _earliest(_first_change(q), _first_change(om),
                      _first_change(np.where(np.isfinite(p), p, 0.0)))
    w1_used = None if flat else w1
    if n is None:
        return lg_total(rule, x, p, dp0, w1_used, y0, dy0, out)
    if p.ndim == 1:  # one profile with a turning point: as a stack of one
        p2, w2 = stack_of_one(p, w1_used)
        d2, a2, b2 = stack_of_one(dp0, y0, dy0)
        assert p2 is not None and d2 is not None and a2 is not None and b2 is not None
        return _cut(rule, p2, d2, w2, a2, b2, n)[0]
    assert isinstance(dp0, np.ndarray) and isinstance(y0, np.ndarray)
    assert isinstance(dy0, np.ndarray)
    return _cut(rule, p, dp0, w1_used, y0, dy0, n)


def _cut(rule: GridRule, p: Array, dp0: Array, w1_used: Array | None, y0: Array, dy0: Array,
         n: NDArray[np.intp]) -> Array:
    """The totals of a stack whose rows ``~(n == N)`` have a sign change at ``n``: NaN on."""
    x = rule.x
    out = np.full(p.shape, np.nan)
    whole = n == x.size
    if whole.any():
        out[whole] = lg_total(rule, x, p[whole], dp0[whole],
                              None if w1_used is None else w1_used[whole], y0[whole], dy0[whole])
    for i in np.flatnonzero(~whole & (n > 0)):  # a turning point: integrate up to it only
        k = int(n[i])
        sub = GridRule.on(x[:k]) if k >= 3 else None
        out[i, :k] = lg_total(sub, x[:k], p[i:i + 1, :k], dp0[i:i + 1],
                              None if w1_used is None else w1_used[i:i + 1, :k],
                              y0[i:i + 1], dy0[i:i + 1])[0]
    return out


def propagate(
    x: ArrayLike,
    omega1: Coefficient,
    omega0: Coefficient,
    y0: float,
    dy0: float,
    *,
    order: int = 1,
) -> FloatArray:
    r"""GMS total of :math:`y'' + \omega_1 y' + \omega_0 y = 0` on a grid, nothing else.

    Parameters
    ----------
    x : array_like
        Strictly increasing 1-D grid, at least 3 points (units [x]).
    omega1, omega0 : array_like, callable or Differentiable
        Damping (1/[x]) and stiffness (1/[x]^2): samples on ``x``, a vectorised callable, or
        an object with a ``derivative(nu)`` method (e.g. :class:`scipy.interpolate.CubicSpline`),
        whose exact derivatives then replace the grid differences in the slow factor.
    y0, dy0 : float
        ``y(x[0])`` ([y]) and ``y'(x[0])`` ([y]/[x]).
    order : {1, 2}, optional
        1: the first-order solution (``solve_second_order(..., slow="full").total``); 2: with the
        second-order correction (``slow="second"``; :mod:`controllers.gms.reference`).

    Returns
    -------
    ndarray
        ``y`` on ``x`` ([y]); NaN from the first turning point on. Equal to the full path's
        ``total`` to rounding for sampled coefficients (module docstring).

    Raises
    ------
    ValueError
        For a grid that is not 1-D, shorter than 3 or not increasing; coefficients of the wrong
        shape, complex, NaN or inf; non-finite initial conditions; an ``order`` other than 1, 2.
    """
    order_ = check_order(order)
    xg, rule = grid_rule(x)
    flat = _zeros(omega1, xg)  # valid as it is, and no damping terms
    w1 = np.asarray(omega1, dtype=float) if flat else _coefficient("omega1", omega1, xg)
    w0 = _coefficient("omega0", omega0, xg)
    d_w1 = _derivatives("omega1", omega1, xg, 3 if order_ == 2 else 2)
    d_w0 = _derivatives("omega0", omega0, xg, 2 if order_ == 2 else 1)
    if d_w1 is not None and len(d_w1) < 3:  # first order uses Omega' only: no third derivative
        d_w1.append(np.zeros_like(xg))
    if d_w0 is not None and len(d_w0) < 2:
        d_w0.append(np.zeros_like(xg))
    return lean_rows(rule, w1, w0, _scalar("y0", y0), _scalar("dy0", dy0), order_, d_w1, d_w0,
                     flat=flat or None)

