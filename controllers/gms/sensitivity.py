r"""Asymptotic parameter sensitivity of the first-order GMS solution (R section 7).

For a parameter :math:`p` of the coefficients of

.. math::

    y'' + \omega_1(x; p)\, y' + \omega_0(x; p)\, y = 0, \qquad y(x_0) = y_0,\ y'(x_0) = y_0',

the *asymptotic sensitivity* is the first variation of the GMS solution,
:math:`\partial y_{GMS}/\partial p` (R eq. 7.6), not of the exact solution: it is obtained in
closed form from the structure of :func:`controllers.gms.second_order.solve_second_order`,
with no ODE integration, by the same O(N) quadratures.

Derivation. The solver's fundamental pair is :math:`Y_\pm = A_\pm F_\pm` with the GMS *fast*
part and *slow* factor

.. math::

    F_\pm = \exp\int_{x_0}^{x} k_\pm, \quad k_\pm = -\tfrac12\omega_1 \pm \sigma\sqrt{|q|},
    \qquad
    A_\pm = |P|^{-1/4} \exp\Big(\pm\sigma\int_{x_0}^{x}\big(\sqrt{|P|} - \sqrt{|q|}\big)\Big),

:math:`q = \omega_0 - \omega_1^2/4`, :math:`\sigma = i` (oscillatory) or 1, and ``P`` the
reference invariant: :math:`\Omega = q - \omega_1'/2` for ``slow="full"`` (then
:math:`Y_+ = \Omega^{-1/4} e^{-\frac12\int\omega_1} e^{i\int\sqrt\Omega}`, and the phase of
:math:`A` is the first-order slow phase :math:`-\tfrac14\int\omega_1'/\sqrt q` of
theory.md section 2), or ``q`` for ``slow="modulus"`` (:math:`A = |q|^{-1/4}`). Writing
:math:`\dot{(\ )} = \partial/\partial p` at fixed ``x``, the fractional (logarithmic)
sensitivities of the complex fundamental solution :math:`Y = Y_+` are (R eq. 7.10)

.. math::

    S = \frac{\dot Y}{Y} = S_f + S_s, \qquad
    S_f = \frac{\dot F}{F} = \int_{x_0}^{x} \dot k
        = -\tfrac12\int_{x_0}^{x}\dot\omega_1
          + \sigma \int_{x_0}^{x} \frac{\operatorname{sgn}(q)\,\dot q}{2\sqrt{|q|}},

.. math::

    S_s = \frac{\dot A}{A} = -\frac{\dot P}{4P}
        + \sigma\int_{x_0}^{x}\Big(\frac{\dot P}{2\sqrt{|P|}}
        - \frac{\dot q}{2\sqrt{|q|}}\Big)\operatorname{sgn}(q),

with :math:`\dot q = \dot\omega_0 - \tfrac12\omega_1\dot\omega_1` and
:math:`\dot\Omega = \dot q - \tfrac12\dot\omega_1'`. :math:`\operatorname{Re} S_f` is the
drift of the log-envelope (decay), :math:`\operatorname{Im} S_f` the drift of the phase: both
grow secularly with the distance flown; :math:`S_s` is the change of the amplitude factor plus
a small (second-order) phase correction.

Initial conditions. With :math:`\hat Y_\pm = Y_\pm/Y_\pm(x_0)` and the log-derivatives
:math:`\lambda_\pm = Y_\pm'/Y_\pm` at :math:`x_0` (:math:`\lambda = k + A'/A`,
:math:`A'/A = -P'/(4P) \pm \sigma(\sqrt{|P|}-\sqrt{|q|})`), the fitted solution is

.. math::

    y = u_+ \hat Y_+ + u_- \hat Y_-, \quad
    u_+ = \frac{y_0' - \lambda_- y_0}{\lambda_+ - \lambda_-}, \quad
    u_- = \frac{\lambda_+ y_0 - y_0'}{\lambda_+ - \lambda_-},

so that

.. math::

    \dot y = \sum_\pm \Big[u_\pm\big(S_\pm(x) - S_\pm(x_0)\big) + \dot u_\pm\Big]\hat Y_\pm,
    \quad
    \dot u_\pm = \frac{\mp y_0\dot\lambda_\mp - u_\pm(\dot\lambda_+ - \dot\lambda_-)}
                      {\lambda_+ - \lambda_-}
    + \frac{\partial u_\pm}{\partial y_0}\dot y_0
    + \frac{\partial u_\pm}{\partial y_0'}\dot y_0'.

Everything is linear in :math:`(\dot\omega_1, \dot\omega_0)`, so splitting
:math:`\dot\lambda = \dot k(x_0) + (A'/A)\dot{}\,(x_0)` and :math:`S = S_f + S_s` splits
:math:`\dot y` exactly into a *fast* contribution (from :math:`\dot k`), a *slow* one (from
:math:`\dot A`, including its part of the initial fit) and, when the initial conditions move
with ``p`` (as the sine- and cosine-like ones do, :func:`initial_condition_derivatives`), an
*initial* one. By default :math:`y_0, y_0'` are held fixed, so :math:`\dot y(x_0) =
\dot y'(x_0) = 0`.

Discretisation. The integrals use the solver's cumulative Simpson rule, the coefficient
derivatives its difference formulas. Both are linear, so the result is the exact derivative
of the solver's discrete output (``tests/test_gms_sensitivity.py`` checks it against central
differences of :func:`~controllers.gms.second_order.solve_second_order`), and its error
against the true sensitivity is that of the first-order GMS solution differentiated in ``p``.

Coefficient derivatives. :func:`gms_sensitivity` takes :math:`\partial\omega_{1,0}/\partial p`
as arrays on the grid; for the re-entry pitch equation
:func:`hypergym.models.pitch.pitch_coefficient_derivatives` gives them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from controllers.gms.clock import (
    ComplexArray,
    FloatArray,
    cumulative_integral,
    derivative,
    discriminant,
    second_derivative,
)
from controllers.gms.inputs import Coefficient, _grid, _sample, _scalar
from controllers.gms.second_order import GMSSolution, SlowMode, solve_second_order
from controllers.gms.turning_points import first_sign_change

__all__ = [
    "GMSSensitivity",
    "gms_sensitivity",
    "initial_condition_derivatives",
]


@dataclass(frozen=True)
class GMSSensitivity:
    r"""First variation of a first-order GMS solution with respect to a parameter.

    Arrays are read-only and NaN past the first turning point (as in the solution).
    ``[p]`` is the parameter's unit (dimensionless for the relative variations of
    :func:`hypergym.models.pitch.pitch_coefficient_derivatives`).

    Attributes
    ----------
    x : ndarray
        The grid (units [x]).
    dy : ndarray
        :math:`\partial y_{GMS}/\partial p` ([y]/[p]); ``dy = fast + slow + initial``.
    fast : ndarray
        Contribution of the fast part :math:`e^{\int k}` (the clock's variation), [y]/[p].
    slow : ndarray
        Contribution of the slow factor ``A`` (amplitude and slow phase), [y]/[p].
    initial : ndarray
        Contribution of the variation of ``y0, dy0`` (zero when they are held fixed).
    S_f, S_s : ndarray of complex
        Fractional sensitivities :math:`\dot F/F`, :math:`\dot A/A` of the fundamental
        solution :math:`Y_+ = A_+ F_+` (1/[p]): complex where the motion is oscillatory, the
        real part the sensitivity of the log-modulus, the imaginary part that of the phase
        (rad/[p]); real (the growing solution) where it is not. ``S_f`` is zero at ``x[0]``.
    envelope : ndarray
        :math:`|u_+\hat Y_+| + |u_-\hat Y_-|`, a bound on ``|solution.total|`` ([y]), for
        normalising ``dy``.
    valid : ndarray of bool
        Where the GMS solution is claimed (``solution.valid``).
    solution : GMSSolution
        The GMS solution that was differentiated.
    """

    x: FloatArray
    dy: FloatArray
    fast: FloatArray
    slow: FloatArray
    initial: FloatArray
    S_f: ComplexArray
    S_s: ComplexArray
    envelope: FloatArray
    valid: np.ndarray
    solution: GMSSolution

    def __post_init__(self) -> None:
        for value in vars(self).values():
            if isinstance(value, np.ndarray):
                value.flags.writeable = False

    @property
    def S(self) -> ComplexArray:
        """Total fractional sensitivity ``S_f + S_s`` of the fundamental solution (1/[p])."""
        return np.asarray(self.S_f + self.S_s)


def _coefficient_variations(
    x: FloatArray, w1: FloatArray, w0: FloatArray, d1: FloatArray, d0: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """``q, Omega`` and their ``p``-derivatives (the solver's discrete forms)."""
    q = discriminant(w1, w0)
    om = q - 0.5 * derivative(w1, x)
    dq = d0 - 0.5 * w1 * d1
    dom = dq - 0.5 * derivative(d1, x)
    return q, om, dq, dom


def gms_sensitivity(
    x: ArrayLike,
    omega1: Coefficient,
    omega0: Coefficient,
    d_omega1: Coefficient,
    d_omega0: Coefficient,
    y0: float,
    dy0: float,
    slow: SlowMode = "full",
    *,
    d_y0: float = 0.0,
    d_dy0: float = 0.0,
) -> GMSSensitivity:
    r"""Asymptotic sensitivity :math:`\partial y_{GMS}/\partial p` of the homogeneous solution.

    Parameters
    ----------
    x : array_like
        Strictly increasing 1-D grid, at least 3 points (units [x]).
    omega1, omega0 : array_like or callable
        Coefficients at the nominal parameter (1/[x], 1/[x]^2), as in
        :func:`~controllers.gms.second_order.solve_second_order`.
    d_omega1, d_omega0 : array_like or callable
        Their partial derivatives with respect to ``p`` on ``x`` (1/([x][p]), 1/([x]^2[p])).
    y0, dy0 : float
        Initial conditions ``y(x[0])`` ([y]) and ``y'(x[0])`` ([y]/[x]).
    slow : {"full", "modulus"}
        Slow factor of the differentiated solution (see ``solve_second_order``).
    d_y0, d_dy0 : float, optional
        :math:`\partial y_0/\partial p`, :math:`\partial y_0'/\partial p`; default 0 (initial
        conditions held fixed). :func:`initial_condition_derivatives` gives those of the sine-
        and cosine-like conditions.

    Returns
    -------
    GMSSensitivity
        See the module docstring for the formulas. O(N), no ODE integration.

    Raises
    ------
    ValueError
        For the input errors ``solve_second_order`` rejects, and for ``d_omega*`` of the wrong
        shape or not finite.
    """
    xg = _grid(x)
    w1, w0 = _sample("omega1", omega1, xg), _sample("omega0", omega0, xg)
    d1, d0 = _sample("d_omega1", d_omega1, xg), _sample("d_omega0", d_omega0, xg)
    y0, dy0 = _scalar("y0", y0), _scalar("dy0", dy0)
    d_y0, d_dy0 = _scalar("d_y0", d_y0), _scalar("d_dy0", d_dy0)
    sol = solve_second_order(xg, w1, w0, y0, dy0, slow=slow)  # validates slow

    q, om, dq, dom = _coefficient_variations(xg, w1, w0, d1, d0)
    if slow == "full":
        p, dp = om, dom
        p_x = derivative(q, xg) - 0.5 * second_derivative(w1, xg)  # P' as the solver has it
        dp_x = derivative(dq, xg) - 0.5 * second_derivative(d1, xg)
    else:
        p, dp = q, dq
        p_x, dp_x = derivative(q, xg), derivative(dq, xg)
    n = min(first_sign_change(q), first_sign_change(om))
    nan = np.full(xg.size, np.nan)
    cnan = nan.astype(complex)
    out = {"dy": nan.copy(), "fast": nan.copy(), "slow": nan.copy(), "initial": nan.copy(),
           "envelope": nan.copy(), "S_f": cnan.copy(), "S_s": cnan.copy()}
    if n > 0:
        xs = xg[:n]
        sigma: complex = 1j if p[0] > 0.0 else 1.0 + 0j
        sgn = np.sign(q[:n])  # P has the sign of q on [0, n)
        rate_q, rate_p = np.sqrt(np.abs(q[:n])), np.sqrt(np.abs(p[:n]))
        d_rate_q = sgn * dq[:n] / (2.0 * rate_q)
        d_rate_p = sgn * dp[:n] / (2.0 * rate_p)
        log_env = -0.5 * cumulative_integral(w1[:n], xs)
        theta_p = cumulative_integral(rate_p, xs)
        d_log_env = -0.5 * cumulative_integral(d1[:n], xs)
        d_theta_q = cumulative_integral(d_rate_q, xs)
        d_theta_slow = cumulative_integral(d_rate_p, xs) - d_theta_q
        d_log_amp = -0.25 * dp[:n] / p[:n]

        # log-derivatives at x0 of Y_+- = A F, and their variations (fast / slow parts)
        lam_f = -0.5 * w1[0] + sigma * np.array([1.0, -1.0]) * rate_q[0]
        lam_a = -0.25 * p_x[0] / p[0] + sigma * np.array([1.0, -1.0]) * (rate_p[0] - rate_q[0])
        dlam_f = -0.5 * d1[0] + sigma * np.array([1.0, -1.0]) * d_rate_q[0]
        dlam_a = (-0.25 * (dp_x[0] / p[0] - p_x[0] * dp[0] / p[0] ** 2)
                  + sigma * np.array([1.0, -1.0]) * (d_rate_p[0] - d_rate_q[0]))
        lam = lam_f + lam_a
        gap = lam[0] - lam[1]
        u = np.array([dy0 - lam[1] * y0, lam[0] * y0 - dy0]) / gap

        def du(dlam: ComplexArray) -> ComplexArray:
            """Variation of ``u_+-`` caused by a variation ``dlam`` of ``lambda_+-``."""
            dgap = dlam[0] - dlam[1]
            return np.array([-dlam[1] * y0 - u[0] * dgap, dlam[0] * y0 - u[1] * dgap]) / gap

        du_ic = np.array([d_dy0 - lam[1] * d_y0, lam[0] * d_y0 - d_dy0]) / gap
        du_f, du_s = du(dlam_f), du(dlam_a)
        fast, slow_part, initial, envelope = (np.zeros(n) for _ in range(4))
        for j, sign in enumerate((1.0, -1.0)):
            y_hat = (np.abs(p[:n] / p[0]) ** -0.25) * np.exp(log_env + sign * sigma * theta_p)
            s_f = d_log_env + sign * sigma * d_theta_q
            s_s = d_log_amp + sign * sigma * d_theta_slow
            fast = fast + ((u[j] * s_f + du_f[j]) * y_hat).real
            slow_part = slow_part + ((u[j] * (s_s - s_s[0]) + du_s[j]) * y_hat).real
            initial = initial + (du_ic[j] * y_hat).real
            envelope = envelope + np.abs(u[j] * y_hat)
            if j == 0:
                out["S_f"][:n], out["S_s"][:n] = s_f, s_s
        out["fast"][:n], out["slow"][:n], out["initial"][:n] = fast, slow_part, initial
        out["dy"][:n] = fast + slow_part + initial
        out["envelope"][:n] = envelope
    return GMSSensitivity(x=xg, valid=sol.valid, solution=sol, **out)


def initial_condition_derivatives(
    x: ArrayLike,
    omega1: Coefficient,
    omega0: Coefficient,
    d_omega1: Coefficient,
    d_omega0: Coefficient,
    kind: Literal["sine", "cosine"],
) -> tuple[float, float]:
    r"""``(d_y0, d_dy0)`` of the sine- or cosine-like initial conditions.

    Parameters
    ----------
    x, omega1, omega0, d_omega1, d_omega0
        As in :func:`gms_sensitivity`.
    kind : {"sine", "cosine"}
        Sine-like :math:`(0, \sqrt{|q(x_0)|})` or cosine-like :math:`(1, -\omega_1(x_0)/2)`
        (:func:`~controllers.gms.initial_conditions.sine_like`, ``cosine_like``).

    Returns
    -------
    tuple of float
        :math:`(\partial y_0/\partial p, \partial y_0'/\partial p)`: ``(0, sgn(q) q_p / (2
        sqrt|q|))`` at ``x[0]`` or ``(0, -d_omega1[0] / 2)`` ([y]/[p], [y]/([x][p])).
    """
    xg = _grid(x)
    w1, w0 = _sample("omega1", omega1, xg), _sample("omega0", omega0, xg)
    d1, d0 = _sample("d_omega1", d_omega1, xg), _sample("d_omega0", d_omega0, xg)
    if kind == "sine":
        q0 = float(discriminant(w1[:1], w0[:1])[0])
        dq0 = float(d0[0] - 0.5 * w1[0] * d1[0])
        return 0.0, float(np.sign(q0) * dq0 / (2.0 * np.sqrt(abs(q0))))
    if kind == "cosine":
        return 0.0, float(-0.5 * d1[0])
    raise ValueError(f"kind must be 'sine' or 'cosine', got {kind!r}")
