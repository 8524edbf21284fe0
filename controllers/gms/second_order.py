r"""First-order GMS solution of a slowly varying second-order linear equation.

Solves, approximately and without ODE integration,

.. math::

    y'' + \omega_1(x)\, y' + \omega_0(x)\, y = f(x), \qquad y(x_0) = y_0, \ y'(x_0) = y_0'

(the unified angle-of-attack equation of theory.md section 1; ``x`` is e.g. ``xi``, the
number of reference lengths flown). Everything is a handful of vectorised numpy passes over
the grid, O(N).

What ``slow="full"`` computes. The theory's first-order solution is slow x fast,
:math:`Y = A e^{\int k}` with :math:`A = (2k+\omega_1)^{-1/2}\exp(\tfrac12\int
\omega_1'/(2k+\omega_1))`. Since :math:`2k+\omega_1 = 2i\sqrt q`,

.. math::

    Y \propto q^{-1/4} e^{-\frac12\int\omega_1}
        \exp\Big(i\int \big(\sqrt q - \tfrac{\omega_1'}{4\sqrt q}\big)\Big),

and :math:`\sqrt q - \omega_1'/(4\sqrt q)` is the first-order expansion of
:math:`\sqrt{\Omega}`, :math:`\Omega = q - \omega_1'/2`. The solver uses the
Liouville-Green (LG) function of the Liouville form itself,

.. math::

    Y = \Omega^{-1/4} e^{-\frac12\int\omega_1} e^{\,i\int\sqrt\Omega},

which equals the theory's slow x fast to first order: the phases differ by
:math:`\int\omega_1'^2/(32 q^{3/2})` and the amplitudes by the factor
:math:`1 + \omega_1'/(8q)`, both second order in the papers' scaling
(:math:`\omega_1 = \Omega_1(\epsilon x)/\epsilon`, :math:`\omega_0 = \Omega_0/\epsilon^2`)
and at most of the size of the first-order error itself when :math:`\omega_1 = O(1)`
(``tests/test_gms_second_order.py`` measures 3e-5 against an LG error of 9e-4). It is the
function Olver's theorem bounds exactly (:mod:`controllers.gms.bounds`). ``slow="second"`` is
the LG function of the next-order invariant :math:`P_2` (:mod:`controllers.gms.reference`).
``slow="modulus"`` is the papers' form :math:`D^{-1/4} \times` fast, i.e. the LG function of
:math:`q`, whose phase misses the :math:`\omega_1'` term. The literal ``A`` is
:func:`controllers.gms.clock.gms_slow_factor`.

The real fundamental pair is :math:`\operatorname{Re}Y, \operatorname{Im}Y` (or
:math:`Y_\pm = |P|^{-1/4} e^{-\frac12\int\omega_1 \pm \int\sqrt{|P|}}` where the reference
invariant ``P`` is negative); its derivative is analytic, :math:`Y' = (k_P + A'/A)Y`, so the
initial conditions are met exactly at ``x[0]``.

Turning points. Everything is computed from ``x[0]`` up to the first sign change (or zero) of
``q``, ``Omega`` or ``P``; from the first grid point past it ``fast``, ``total``, ``error_bound``
and ``error_control`` are NaN (no connection formulas). Before it, ``valid`` ends where the
slowness :math:`|P'|/|P|^{3/2}` (the dimensionless form of the papers' :math:`P'/P \ll 1`
with :math:`P^{-1/4} = O(1)`) exceeds ``rho_max``, where the error control ``F`` exceeds
``f_max``, or where the grid stops resolving ``P``; there values are still returned but are
masked: ``valid`` is False and ``error_bound`` is NaN. ``clock`` and ``frozen`` are local or
exact and are given everywhere.

Grid-resolution error. Phase and envelope integrals by cumulative Simpson
(:math:`O(h^4)`), coefficient derivatives by second-order differences (:math:`O(h^2)`),
the error control by trapezoid (:math:`O(h^2)`), the Duhamel integrals by a Filon-type rule
(:math:`O(h^2)` in the slow amplitude and phase curvature). The grid must resolve the
coefficients and the forcing, not the oscillation of the solution.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from controllers.gms.bounds import bound_growth, error_control, slowness, validity
from controllers.gms.clock import (
    ComplexArray,
    FloatArray,
    clock,
    cumulative_integral,
    cumulative_trapezoid_integral,
    derivative,
    discriminant,
    second_derivative,
)
from controllers.gms.forced import (
    cumulative_exp_integral,
    particular_solution,
    resonance_measure,
)
from controllers.gms.initial_conditions import cosine_like, sine_like
from controllers.gms.inputs import Coefficient, _grid, _positive, _sample, _scalar
from controllers.gms.reference import SLOW_MODES as _SLOW_MODES
from controllers.gms.reference import SlowMode, reference_invariant
from controllers.gms.turning_points import first_sign_change, locate_sign_changes

__all__ = ["Coefficient", "GMSSolution", "cosine_like", "sine_like", "solve_second_order"]

_EPS = float(np.finfo(float).eps)


@dataclass(frozen=True)
class GMSSolution:
    r"""First-order GMS solution on a grid (arrays are read-only).

    Attributes
    ----------
    x : ndarray
        The grid (units [x]).
    clock : ndarray of complex
        :math:`k = -\omega_1/2 + i\sqrt{q}` (1/[x]); real (larger root) where ``q < 0``.
    fast : ndarray
        Fast-scale solution :math:`e^{\int k_r}[C_1 \sin\int k_i + C_2 \cos\int k_i]` (``sinh``,
        ``cosh`` of :math:`\int\sqrt{-q}` where ``q < 0``), fitted to ``y0, dy0``, plus its own
        forced response; NaN past the first turning point.
    total : ndarray
        Slow x fast (see the module docstring for ``slow``), plus the forced response; NaN past
        the first turning point.
    frozen : ndarray
        Exact solution with the coefficients frozen at ``x[0]`` (forcing kept as given).
    error_bound : ndarray
        Bound on ``|y_exact - total|`` where ``valid``; NaN elsewhere.
    valid : ndarray of bool
        Where the first-order solution and its bound are claimed
        (:func:`controllers.gms.bounds.validity`).
    turning_points : ndarray
        Sign changes of ``q`` or ``Omega`` on the grid (units [x]).
    warnings : tuple of str
        Human-readable diagnostics.
    resonant : bool
        Whether the forcing was detected as resonant with the clock.
    slow : str
        ``"full"``, ``"modulus"`` or ``"second"``.
    error_control : ndarray
        Olver's error-control function ``F`` from ``x[0]`` (dimensionless); NaN past the first
        turning point.
    particular : ndarray
        The forced part of ``total`` (zero without forcing).
    liouville : ndarray
        :math:`\Omega = q - \omega_1'/2` (1/[x]^2).
    """

    x: FloatArray
    clock: ComplexArray
    fast: FloatArray
    total: FloatArray
    frozen: FloatArray
    error_bound: FloatArray
    valid: np.ndarray
    turning_points: FloatArray
    warnings: tuple[str, ...]
    resonant: bool
    slow: str
    error_control: FloatArray
    particular: FloatArray
    liouville: FloatArray

    def __post_init__(self) -> None:
        for value in vars(self).values():
            if isinstance(value, np.ndarray):
                value.flags.writeable = False


def _frozen(x: FloatArray, w1: float, w0: float, y0: float, dy0: float,
            f: FloatArray | None) -> FloatArray:
    """Exact solution of ``y'' + w1 y' + w0 y = f`` with constant ``w1, w0``."""
    s = x - x[0]
    alpha = -0.5 * w1
    q0 = w0 - 0.25 * w1**2
    b = dy0 - alpha * y0
    if q0 > 0.0:
        beta = np.sqrt(q0)
        y = np.exp(alpha * s) * (y0 * np.cos(beta * s) + b * np.sin(beta * s) / beta)
        sigma_rate: complex = 1j * beta
    elif q0 < 0.0:
        kappa = np.sqrt(-q0)
        y = 0.5 * ((y0 + b / kappa) * np.exp((alpha + kappa) * s)
                   + (y0 - b / kappa) * np.exp((alpha - kappa) * s))
        sigma_rate = complex(kappa)
    else:
        y = np.exp(alpha * s) * (y0 + b * s)
        sigma_rate = 0j
    if f is None:
        return np.asarray(y)
    if sigma_rate == 0j:  # critically damped: kernel (x - t) exp(alpha (x - t))
        i0 = cumulative_exp_integral(x, f, -alpha * s)
        i1 = cumulative_exp_integral(x, s * f, -alpha * s)
        return np.asarray(y + (np.exp(alpha * s) * (s * i0 - i1)).real)
    ones = np.ones_like(x)
    yp = particular_solution(x, f, ones, alpha * s, sigma_rate * s, sigma_rate * ones)
    return np.asarray(y + yp)


def _turning_point_warnings(x: FloatArray, q: FloatArray, om: FloatArray,
                            n_domain: int) -> tuple[FloatArray, list[str]]:
    notes: list[str] = []
    at_q, at_om = locate_sign_changes(x, q), locate_sign_changes(x, om)
    named: tuple[tuple[str, FloatArray], ...] = (
        ("q = omega0 - omega1^2/4 and Omega = q - omega1'/2", at_q),
    )
    if not np.array_equal(at_q, at_om):
        named = (("q = omega0 - omega1^2/4", at_q), ("Omega = q - omega1'/2", at_om))
    for name, where in named:
        if where.size:
            more = f" ({where.size - 1} more after it)" if where.size > 1 else ""
            verb = "change" if " and " in name else "changes"
            notes.append(f"turning point at x={where[0]:.6g} ({name} {verb} sign){more}; "
                         "solution not valid beyond")
    if n_domain < x.size:
        start = f"x={x[n_domain]:.6g}" if n_domain > 0 else "x[0] (a turning point)"
        notes.append(f"fast, total and error_bound are NaN from {start} on")
    return np.unique(np.concatenate((at_q, at_om))), notes


def solve_second_order(
    x: ArrayLike,
    omega1: Coefficient,
    omega0: Coefficient,
    y0: float,
    dy0: float,
    forcing: Coefficient | None = None,
    slow: SlowMode = "full",
    *,
    f_max: float = 1.0,
    rho_max: float = 1.0,
    cell_max: float = 0.25,
    resonance_tol: float = 0.1,
) -> GMSSolution:
    r"""First-order GMS solution of :math:`y'' + \omega_1 y' + \omega_0 y = f` on a grid.

    Parameters
    ----------
    x : array_like
        Strictly increasing 1-D grid, at least 3 points (units [x], e.g. reference lengths).
    omega1 : array_like or callable
        Damping coefficient (1/[x]) sampled on ``x``, or a vectorised callable of ``x``.
    omega0 : array_like or callable
        Stiffness coefficient (1/[x]^2), as ``omega1``.
    y0, dy0 : float
        ``y(x[0])`` (units [y]) and ``y'(x[0])`` ([y]/[x]); see :func:`sine_like`,
        :func:`cosine_like`.
    forcing : array_like or callable, optional
        Right-hand side ``f`` ([y]/[x]^2). The forced response is added to ``fast``, ``total``
        and ``frozen``, each by variation of parameters on its own fundamental pair.
    slow : {"full", "modulus", "second"}
        Slow factor: the full first-order form (default), the papers' :math:`D^{-1/4}`, or the
        second-order correction (:mod:`controllers.gms.reference`; bound and validity included).
    f_max, rho_max, cell_max : float, optional
        Validity thresholds (:func:`controllers.gms.bounds.validity`): error control
        :math:`F \le 1` (the bound is then below :math:`e - 1` times the envelope), slowness
        :math:`|P'|/|P|^{3/2} \le 1`, relative change of ``P`` per cell :math:`\le 0.25`.
    resonance_tol : float, optional
        Forcing is flagged resonant where
        :func:`controllers.gms.forced.resonance_measure` (about :math:`|n'-k|/|k|`) drops below
        this.

    Returns
    -------
    GMSSolution
        See :class:`GMSSolution`. The error bound is Olver's (``controllers.gms.bounds``),
        rigorous for the exact coefficients, plus an a-posteriori estimate of the grid error
        (Simpson minus trapezoid for the phase and envelope integrals, first- minus
        second-order one-sided derivative for the initial fit) and of rounding
        (:math:`8\epsilon` per unit of phase and log-envelope). With forcing it also bounds the
        error of the Duhamel integral (not its quadrature error).

    Raises
    ------
    ValueError
        For a grid that is not 1-D, shorter than 3 or not strictly increasing; coefficients of
        the wrong shape; NaN or inf anywhere; an unknown ``slow``; nonpositive thresholds.
    """
    xg = _grid(x)
    w1 = _sample("omega1", omega1, xg)
    w0 = _sample("omega0", omega0, xg)
    f = None if forcing is None else _sample("forcing", forcing, xg)
    y0 = _scalar("y0", y0)
    dy0 = _scalar("dy0", dy0)
    if slow not in _SLOW_MODES:
        raise ValueError(f"slow must be one of {_SLOW_MODES}, got {slow!r}")
    f_max, rho_max = _positive("f_max", f_max), _positive("rho_max", rho_max)
    cell_max, resonance_tol = _positive("cell_max", cell_max), _positive("resonance_tol",
                                                                         resonance_tol)
    n_all = xg.size
    q = discriminant(w1, w0)
    dw1 = derivative(w1, xg)
    om = q - 0.5 * dw1
    k = clock(w1, w0)
    ref = reference_invariant(slow, w1, q, om, lambda f: derivative(f, xg),
                              lambda f: second_derivative(f, xg))
    p, g = ref.p, ref.g
    n_p, n = first_sign_change(p), min(first_sign_change(q), first_sign_change(om))
    turning, notes = _turning_point_warnings(xg, q, om, min(n, n_p))
    if n_p < n:  # only "second": P2 = Omega + a''/a, |a''/a| > |Omega| (not slowly varying)
        notes.insert(0, f"P2 changes sign at x={xg[n_p]:.6g}: no second-order correction there")
    n = min(n, n_p)
    nan = np.full(n_all, np.nan)
    fast, total, bound, control = nan.copy(), nan.copy(), nan.copy(), nan.copy()
    particular = np.zeros(n_all)
    if f is not None:
        particular[n:] = np.nan
    valid = np.zeros(n_all, dtype=bool)

    if n > 0:
        xs, w1s, fs = xg[:n], w1[:n], None if f is None else f[:n]
        log_env = -0.5 * cumulative_integral(w1s, xs)  # = int k_r
        log_env_err = 0.5 * np.abs(cumulative_trapezoid_integral(w1s, xs) + 2.0 * log_env)

        # Fast scale: exp(int k_r) [C1 sin(int k_i) + C2 cos(int k_i)] (sinh/cosh if q < 0).
        rate_q = np.sqrt(np.abs(q[:n]))
        theta_q = cumulative_integral(rate_q, xs)
        c1 = (dy0 + 0.5 * w1s[0] * y0) / rate_q[0]
        if q[0] > 0.0:
            fast[:n] = np.exp(log_env) * (c1 * np.sin(theta_q) + y0 * np.cos(theta_q))
            sig_q: complex = 1j
        else:
            fast[:n] = 0.5 * ((y0 + c1) * np.exp(log_env + theta_q)
                              + (y0 - c1) * np.exp(log_env - theta_q))
            sig_q = 1.0 + 0j
        if fs is not None:
            fast[:n] += particular_solution(xs, fs, np.ones(n), log_env, sig_q * theta_q,
                                            sig_q * rate_q)

        # Slow x fast: LG pair of the reference invariant P (Omega or q).
        ps, dp, d2p = p[:n], ref.dp, ref.d2p
        amp = np.abs(ps) ** -0.25
        rate = np.sqrt(np.abs(ps))
        theta = cumulative_integral(rate, xs)
        theta_err = np.abs(cumulative_trapezoid_integral(rate, xs) - theta)
        oscillatory = bool(ps[0] > 0.0)
        sigma: complex = 1j if oscillatory else 1.0 + 0j
        phase, dphase = sigma * theta, sigma * rate
        dlog_amp0 = -dp[0] / (4.0 * ps[0])
        lam0 = dlog_amp0 - 0.5 * w1s[0]
        c_plus = (dy0 - (lam0 - dphase[0]) * y0) / (amp[0] * 2.0 * dphase[0])
        c_minus = y0 / amp[0] - c_plus
        y_plus = amp * np.exp(log_env + phase)
        y_minus = amp * np.exp(log_env - phase)
        total[:n] = (c_plus * y_plus + c_minus * y_minus).real
        if fs is not None:
            particular[:n] = particular_solution(xs, fs, amp, log_env, phase, dphase)
            total[:n] += particular[:n]

        # Error bound: Olver term + grid and rounding estimates (see controllers.gms.bounds).
        F = error_control(xs, ps, dp[:n], d2p[:n], None if g is None else g[:n])
        control[:n] = F
        growth = bound_growth(F, oscillatory)
        dp_edge1 = derivative(p, xg, edge_order=1)[0]
        fit_err = abs(dp_edge1 - dp[0]) / (4.0 * abs(ps[0]) * rate[0])
        rounding = 8.0 * _EPS * (1.0 + theta + np.abs(log_env))
        grid = theta_err + log_env_err + fit_err + rounding
        envelope = amp * np.exp(log_env + phase.real)
        m = abs(c_plus) + abs(c_minus)
        bound_n = m * envelope * (growth + (1.0 + growth) * grid)
        if fs is not None:
            weight = np.abs(fs) * amp * np.exp(-log_env - phase.real)
            bound_n += growth * envelope * cumulative_trapezoid_integral(weight, xs)
        rho = slowness(ps, dp[:n])
        check = validity(xg, n, ps, rho, F, rho_max=rho_max, f_max=f_max, cell_max=cell_max)
        valid = check.mask
        if check.reason:
            notes.append(check.reason)
        bound[:n] = np.where(valid[:n], bound_n, np.nan)

    resonant = False
    if f is not None:
        df = derivative(f, xg)
        r = resonance_measure(xg, f, df, derivative(df, xg), w1, w0, k)
        hits = np.flatnonzero(r < resonance_tol)
        if hits.size:
            resonant = True
            j = int(hits[np.argmin(r[hits])])
            notes.append(
                f"resonant forcing: its exponent rate n' is within {r[j]:.3g} |k| of the clock "
                f"at x={xg[j]:.6g} (tolerance {resonance_tol:g}); the response grows secularly "
                "there (P eq. 26 assumes no resonance; the bound still holds but is pessimistic)"
            )
    frozen = _frozen(xg, float(w1[0]), float(w0[0]), y0, dy0, f)
    return GMSSolution(
        x=xg, clock=k, fast=fast, total=total, frozen=frozen, error_bound=bound, valid=valid,
        turning_points=turning, warnings=tuple(notes), resonant=resonant, slow=slow,
        error_control=control, particular=particular, liouville=om,
    )
