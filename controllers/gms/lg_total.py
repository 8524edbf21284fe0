r"""The Liouville-Green total of one invariant, fitted to the initial conditions at ``x[0]``.

The kernel of the lean GMS path (:mod:`controllers.gms.lean`): with the invariant
:math:`p` (:math:`q` at first order, :math:`P_2` at second), :math:`y \approx
a\,e^{-\frac12\int\omega_1} p^{-1/4} \cos(\int\sqrt{p} - \phi)` on the oscillatory rows,
and the two exponentials of :math:`\int\sqrt{|p|}` on a row that starts exponential, the
constants fitted to ``y0, dy0`` at ``x[0]``. One profile may come as 1-D arrays and floats,
whose fit is scalar arithmetic: the same IEEE operations as on the rows of a stack.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from controllers.gms.clock import cumulative_integral
from controllers.gms.grid_rules import GridRule

__all__ = ["Start", "lg_total", "stack_of_one"]

Array = NDArray[np.float64]

Start = Array | float
"""A value per profile at ``x[0]``: shape (M,), or a float for one profile."""


def _first(f: Array) -> Start:
    """``f[..., 0]``, as a float for one profile, (N,) or (1, N) (its arithmetic is scalar)."""
    if f.ndim == 1:
        return float(f[0])
    return float(f[0, 0]) if f.shape[0] == 1 else f[:, 0]


def _value(v: Start) -> Start:
    """A per-profile value as a float when there is one (a float, a 0-d or a (1,) array)."""
    if isinstance(v, float):
        return float(v)
    return float(v.reshape(-1)[0]) if v.size == 1 else v


def stack_of_one(*arrays: Array | float | None) -> list[Array | None]:
    """One profile's arrays, (N,) or scalars, as a stack of one: (1, N) or (1,).

    Parameters
    ----------
    *arrays : ndarray, float or None
        The profile's arrays and values (None passes through).

    Returns
    -------
    list of ndarray or None
        Each with a leading axis of length one.
    """
    return [None if a is None else np.asarray(a)[None] if np.ndim(a) else np.atleast_1d(a)
            for a in arrays]


def _column(v: Start) -> Start:
    """``v`` broadcast along the grid: ``v[:, None]`` (a float as it is)."""
    return v if isinstance(v, float) else v[:, None]


def lg_total(rule: GridRule | None, x: Array, p: Array, dp0: Start, w1: Array | None,
             y0: Start, dy0: Start, out: Array | None = None) -> Array:
    """LG total of the invariant ``p`` for rows with no sign change, fitted at ``x[0]``.

    With every row oscillatory (the usual case) the fit at ``x[0]`` is done on ``(M,)``
    arrays, or on floats for one profile: the same IEEE operations either way, so a row of a
    stack and the single call give the same bits.

    Parameters
    ----------
    rule : GridRule or None
        The cumulative rule of the grid ``x``; None for fewer than 3 points (trapezoid).
    x : ndarray, shape (n,)
        The grid ([x]).
    p : ndarray, shape (M, n) or (n,)
        The invariant on the grid ([x]^-2), with no sign change along a row.
    dp0 : ndarray, shape (M,), or float
        Its derivative at ``x[0]`` ([x]^-3).
    w1 : ndarray, shape like ``p``, or None
        The damping coefficient ([x]^-1); None when it vanishes identically (no envelope
        integral).
    y0, dy0 : ndarray, shape (M,), or float
        The initial value ([y]) and slope ([y]/[x]) at ``x[0]``.
    out : ndarray, shape like ``p``, optional
        Receives the result in the usual case (every row oscillatory).

    Returns
    -------
    ndarray, shape like ``p``
        The total ([y]).
    """
    def integral(f: Array, initial: Start = 0.0, buffer: Array | None = None) -> Array:
        if rule is not None:
            return rule.cumulative(f, initial, buffer)
        res = np.array([cumulative_integral(row, x) for row in f])  # fewer than 3 points
        res += _column(initial)
        return res

    if p.ndim == 1 and not p[0] > 0.0:  # one profile, exponential at x[0]: a stack of one
        p2, w2, o2 = stack_of_one(p, w1, out)
        d2, a2, b2 = stack_of_one(dp0, y0, dy0)
        assert p2 is not None and d2 is not None and a2 is not None and b2 is not None
        return lg_total(rule, x, p2, d2, w2, a2, b2, o2)[0]
    every = p.ndim == 1 or bool((p[:, 0] > 0.0).all())
    rate = np.sqrt(p if every else np.abs(p))  # p keeps its sign here
    root = np.sqrt(rate)  # |p|^(1/4) = 1/amplitude
    if every:  # the usual case: no masks
        a, b = _fit(_first(root), _first(rate), _first(p), _value(dp0),
                    None if w1 is None else _first(w1), _value(y0), _value(dy0))
        out = integral(rate, -np.arctan2(b, a), out)  # theta - phi
        np.cos(out, out=out)
        out *= _column(np.hypot(a, b))
        out /= root
        if w1 is not None:
            out *= _envelope(integral, w1)
        return out
    assert isinstance(dp0, np.ndarray) and isinstance(y0, np.ndarray)
    assert isinstance(dy0, np.ndarray)
    osc = p[:, 0] > 0.0
    a, b = _fit(root[osc, 0], rate[osc, 0], p[osc, 0], dp0[osc],
                None if w1 is None else w1[osc, 0], y0[osc], dy0[osc])
    start = np.zeros(p.shape[0])
    start[osc] = -np.arctan2(b, a)
    theta = integral(rate, start)  # theta - phi on the oscillatory rows, theta on the others
    env = None if w1 is None else _envelope(integral, w1)
    amp0, rate0 = 1.0 / root[:, 0], rate[:, 0]
    lam0 = -dp0 / (4.0 * p[:, 0])
    if w1 is not None:
        lam0 = lam0 - 0.5 * w1[:, 0]
    out = np.empty(p.shape)
    if osc.any():
        part = theta[osc]
        np.cos(part, out=part)
        part *= np.hypot(a, b)[:, None]
        part /= root[osc]
        if env is not None:
            part *= env[osc]
        out[osc] = part
    e = ~osc
    amp = 1.0 / root[e] if env is None else env[e] / root[e]
    c_plus = (dy0[e] - (lam0[e] - rate0[e]) * y0[e]) / (amp0[e] * 2.0 * rate0[e])
    c_minus = y0[e] / amp0[e] - c_plus
    out[e] = amp * (c_plus[:, None] * np.exp(theta[e]) + c_minus[:, None] * np.exp(-theta[e]))
    return out


def _envelope(integral: Callable[[Array], Array], w1: Array) -> Array:
    r""":math:`e^{-\frac12\int\omega_1}` on the grid (in the integral's buffer)."""
    env = integral(w1)
    env *= -0.5
    return np.exp(env, out=env)


def _fit(root0: Start, rate0: Start, p0: Start, dp0: Start, w1_0: Start | None, y0: Start,
         dy0: Start) -> tuple[Start, Start]:
    """``a, b`` of ``(a cos(theta) + b sin(theta)) / root`` through ``y0, dy0`` at ``x[0]``.

    The slope of the slow factor there is ``lam0 = -p'/(4 p) - omega1/2``.
    """
    amp0 = 1.0 / root0
    lam0 = -dp0 / (4.0 * p0)
    if w1_0 is not None:
        lam0 = lam0 - 0.5 * w1_0
    return y0 / amp0, (dy0 - lam0 * y0) / (rate0 * amp0)
