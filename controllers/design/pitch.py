r"""Pitch-loop state feedback along a re-entry: frozen gain scheduling and GMS scheduling.

Both designs use one structure, ``delta_e = -k_alpha(t) d_alpha - k_q(t) d_q`` (rad), on the
plant of :func:`hypergym.models.reentry_pitch`,

.. math::

    \dot a = dq - Z a, \qquad \dot{dq} = M_\alpha a + M_q\,dq + M_\delta\,\delta_e .

With the loop closed, ``m_alpha = M_alpha - M_delta k_alpha`` and ``m_q = M_q - M_delta k_q``,
eliminating ``dq = a' + Z a`` gives the closed-loop angle-of-attack equation

.. math::

    \ddot a + \underbrace{(Z - m_q)}_{\omega_1}\dot a
            + \underbrace{(\dot Z - m_\alpha - m_q Z)}_{\omega_0} a = 0 ,

whose GMS (Liouville-Green) envelope is ``Omega^{-1/4} exp(-1/2 int omega_1)`` with
``Omega = omega_0 - omega_1^2/4 - omega_1'/2`` (theory section 2).

Specification (:class:`PitchSpec`): damping ratio ``zeta``, natural frequency
``omega_n(t) = max(omega_min, kappa * omega_open(t))`` scheduled with the open-loop
short-period frequency ``omega_open = sqrt(max(-M_alpha - Z M_q, 0))``, and the envelope decay
rate ``sigma = zeta omega_n`` (the envelope must follow ``exp(-int sigma dt)``).

* **Frozen gain scheduling** (R 9.2, the baseline): at ``N`` frozen times, place the poles of
  the frozen ``A(t_i) - B(t_i) K`` at ``s^2 + 2 zeta omega_n s + omega_n^2`` (LTI pole
  placement), then interpolate the gains between the points (``"linear"``, ``"nearest"`` or
  ``"cubic"``), as python-control's ``create_statefbk_iosystem(..., gainsched=...)`` does.
  It ignores ``Z'`` and the envelope's slow factor, so its achieved envelope departs from the
  specification as the variation speeds up.
* **GMS scheduling** (R 9.2 steps 4-8). Zeroth order: place the clocks of the LTV equation
  above, ``omega_1 = 2 zeta omega_n``, ``omega_0 = omega_n^2`` (this already carries
  ``Z'``, which the frozen plant lacks). First order: the envelope then decays at
  ``sigma + Omega'/(4 Omega)``, so redesign with

  .. math::

      \omega_1 = 2\sigma - \frac{\Omega_d'}{2\Omega_d}, \qquad
      \omega_0 = \Omega_d + \frac{\omega_1^2}{4} + \frac{\omega_1'}{2},
      \qquad \Omega_d = \omega_n^2 (1 - \zeta^2),

  which makes ``Omega = Omega_d`` and the envelope decay at exactly ``sigma`` to first order.
  The gains follow analytically from the plant's coefficient functions and their time
  derivatives (splines of the model): ``k_q = (omega_1 - Z + M_q) / M_delta``,
  ``k_alpha = (M_alpha - Z' + omega_0 + m_q Z) / M_delta``. They are functions of the slow
  variable, not a table.

:func:`predicted_envelope` is the GMS closed-loop analysis of any such gain law;
:func:`simulate_pitch_loop` the plain simulation loop (exact ZOH, held input, optional
saturation) against which it is checked.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import CubicSpline

from controllers.design.schedule import FROZEN_INTERPOLATIONS, GainSchedule, check_interpolation
from controllers.gms.clock import FloatArray, cumulative_trapezoid_integral, liouville_invariant
from hypergym.models import PitchModel
from hypergym.models.discretize import zoh

__all__ = [
    "PitchSpec",
    "frozen_schedule",
    "gms_schedule",
    "predicted_envelope",
    "simulate_pitch_loop",
]



@dataclass(frozen=True)
class PitchSpec:
    """Closed-loop specification of the pitch loop.

    Parameters
    ----------
    zeta : float
        Damping ratio (-), in (0, 1).
    kappa : float
        Natural frequency as a multiple of the open-loop short-period frequency (-).
    omega_min : float
        Lowest natural frequency (rad/s).
    """

    zeta: float = 0.7
    kappa: float = 1.5
    omega_min: float = 0.05

    def __post_init__(self) -> None:
        if not 0.0 < self.zeta < 1.0:
            raise ValueError(f"zeta={self.zeta!r} must lie in (0, 1)")
        if not self.kappa > 0:
            raise ValueError(f"kappa={self.kappa!r} must be positive")
        if not self.omega_min > 0:
            raise ValueError(f"omega_min={self.omega_min!r} rad/s must be positive")

    def omega_n(self, model: PitchModel, t: ArrayLike) -> FloatArray:
        """Specified natural frequency (rad/s) at times ``t`` (s)."""
        c = model.coefficient
        tt = np.asarray(t, dtype=float)
        open_sq = np.maximum(-c("M_alpha", tt) - c("Z", tt) * c("M_q", tt), 0.0)
        return np.maximum(self.omega_min, self.kappa * np.sqrt(open_sq))

    def sigma(self, model: PitchModel, t: ArrayLike) -> FloatArray:
        """Specified envelope decay rate ``zeta omega_n`` (1/s)."""
        return self.zeta * self.omega_n(model, t)


def _place(model: PitchModel, t: FloatArray, omega1: FloatArray, omega0: FloatArray,
           z_dot: FloatArray) -> FloatArray:
    """Gains giving the closed-loop coefficients ``omega1, omega0`` (``z_dot`` = Z')."""
    Z, Ma, Mq, Md = (model.coefficient(n, t) for n in ("Z", "M_alpha", "M_q", "M_delta"))
    k_q = (omega1 - Z + Mq) / Md
    m_q = Mq - Md * k_q
    k_a = (Ma - z_dot + omega0 + m_q * Z) / Md
    return np.stack([k_a, k_q], axis=-1)


def frozen_schedule(model: PitchModel, spec: PitchSpec | None = None, n_points: int = 8,
                    interpolation: Literal["linear", "nearest", "cubic"] = "linear",
                    t_range: tuple[float, float] | None = None) -> GainSchedule:
    """Frozen-point pole placement at ``n_points`` times, gains interpolated between them.

    Parameters
    ----------
    model : PitchModel
        Plant.
    spec : PitchSpec, optional
        Specification (default :class:`PitchSpec`).
    n_points : int
        Number of frozen design points, uniformly spaced in time over ``t_range``.
    interpolation : {"linear", "nearest", "cubic"}
        Interpolation of the gains between the points (held constant outside).
    t_range : (float, float), optional
        Interval (s) of the design points; default the whole model.

    Returns
    -------
    GainSchedule
        ``K`` of shape ``(n_points, 1, 2)``, ``info`` with ``points``, ``point_gains``
        (``(n_points, 2)``), ``spec`` and ``interpolation``.
    """
    spec = spec or PitchSpec()
    if int(n_points) != n_points or n_points < 1:
        raise ValueError(f"n_points={n_points!r} must be a positive integer")
    check_interpolation(interpolation, int(n_points), FROZEN_INTERPOLATIONS)
    t0, t1 = t_range or (float(model.t[0]), float(model.t[-1]))
    pts = np.linspace(t0, t1, int(n_points)) if n_points > 1 else np.array([(t0 + t1) / 2])
    wn = spec.omega_n(model, pts)
    K = _place(model, pts, 2 * spec.zeta * wn, wn**2, np.zeros_like(pts))  # frozen: no Z'
    return GainSchedule(f"frozen-{n_points}-{interpolation}", pts, K[:, None, :],
                        interpolation, info={"points": pts, "point_gains": K, "spec": spec,
                                             "interpolation": interpolation},
                        model=model, span=(float(model.t[0]), float(model.t[-1])))


def gms_schedule(model: PitchModel, spec: PitchSpec | None = None,
                 order: Literal[0, 1] = 1, r_max: float = 0.25) -> GainSchedule:
    """GMS-scheduled gains (zeroth- or first-order design, see the module docstring).

    Parameters
    ----------
    model : PitchModel
        Plant.
    spec : PitchSpec, optional
        Specification.
    order : {0, 1}
        0: clocks placed on the LTV equation; 1: also the slow factor, so the envelope
        decays at ``sigma``.
    r_max : float
        Validity limit of the first-order correction. The correction is first order only
        while it is small against the zeroth-order terms: ``r = max(|Omega_d'/(2 Omega_d)| /
        (2 sigma), |c'/2| / Omega_d)`` with ``c = -Omega_d'/(2 Omega_d)``. Where ``r``
        exceeds ``r_max`` (fast variation: a kink of the nominal, a strongly compressed
        profile) the correction is tapered linearly to zero at ``2 r_max`` and the design
        falls back to order 0 there; ``info["first_order_fraction"]`` and the schedule's
        ``warnings`` say where.
    """
    spec = spec or PitchSpec()
    if order not in (0, 1):
        raise ValueError(f"order={order!r} must be 0 or 1")
    if not r_max > 0:
        raise ValueError(f"r_max={r_max!r} must be positive")
    # the desired Omega_d and its log-derivative, analytic in the coefficient splines
    tg = model.t
    wn_grid = spec.omega_n(model, tg)
    om_d = CubicSpline(tg, wn_grid**2 * (1 - spec.zeta**2))
    sig = CubicSpline(tg, spec.zeta * wn_grid)

    def correction(t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """First-order terms ``c``, ``c'`` and their weight (0 where not valid)."""
        log_d = om_d(t, 1) / om_d(t)
        corr = -0.5 * log_d
        d_corr = -0.5 * (om_d(t, 2) / om_d(t) - log_d**2)
        r = np.maximum(np.abs(corr) / (2 * sig(t)), np.abs(d_corr / 2) / om_d(t))
        weight = np.clip(2.0 - r / r_max, 0.0, 1.0)
        return corr, d_corr, weight

    def gains(t: ArrayLike) -> FloatArray:
        tt = np.asarray(t, dtype=float)
        if order == 0:
            return _place(model, tt, 2 * sig(tt), om_d(tt) / (1 - spec.zeta**2),
                          model.coefficient("Z", tt, 1))[..., None, :]
        corr, d_corr, weight = correction(tt)
        w1 = 2 * sig(tt) + weight * corr
        w0 = om_d(tt) + w1**2 / 4 + weight * (sig(tt, 1) + d_corr / 2)
        return _place(model, tt, w1, w0, model.coefficient("Z", tt, 1))[..., None, :]

    info: dict[str, Any] = {"spec": spec, "order": order, "r_max": r_max}
    warnings: tuple[str, ...] = ()
    if order == 1:
        _, _, weight = correction(tg)
        full = weight >= 1.0
        frac = float(np.sum(np.diff(tg)[full[:-1]]) / (tg[-1] - tg[0]))
        info["first_order_fraction"] = frac
        if frac < 1.0:
            bad = tg[~full]
            warnings = (
                f"first-order correction not valid (r > {r_max}) on {100 * (1 - frac):.1f} % "
                f"of the profile, between t = {bad.min():.4g} s and {bad.max():.4g} s: "
                "tapered to the zeroth-order design there",)
    return GainSchedule(f"gms-order{order}", tg, gains(tg), "spline", warnings, info=info,
                        model=model, law=gains)


def predicted_envelope(schedule: GainSchedule, t: ArrayLike) -> FloatArray:
    """GMS closed-loop envelope ``(Omega/Omega_0)^{-1/4} exp(-1/2 int omega_1)`` on ``t``.

    Parameters
    ----------
    schedule : GainSchedule
        Gain law and plant.
    t : array_like
        Increasing times (s); the envelope is 1 at ``t[0]``. NaN from the first point where
        ``Omega <= 0`` (not oscillatory: no envelope is claimed).
    """
    tt = np.asarray(t, dtype=float)
    c = schedule.model.coefficient
    K = schedule(tt)
    m_q = c("M_q", tt) - c("M_delta", tt) * K[..., 0, 1]
    m_a = c("M_alpha", tt) - c("M_delta", tt) * K[..., 0, 0]
    w1 = c("Z", tt) - m_q
    w0 = c("Z", tt, 1) - m_a - m_q * c("Z", tt)
    Om = liouville_invariant(tt, w1, w0)
    env = (Om / Om[0]) ** -0.25 * np.exp(-0.5 * cumulative_trapezoid_integral(w1, tt))
    bad = np.nonzero(~(Om > 0))[0]
    if bad.size:
        env[bad[0]:] = np.nan
    return np.asarray(env)


def simulate_pitch_loop(model: PitchModel, gains: Callable[[ArrayLike], FloatArray] | None,
                        x0: ArrayLike, dt: float, t_end: float | None = None,
                        delta_max: float | None = None) -> tuple[FloatArray, FloatArray,
                                                                 FloatArray]:
    """Plain closed-loop simulation: exact ZOH steps with ``delta_e = -K(t_k) x_k`` held.

    Parameters
    ----------
    model : PitchModel
        Plant (``A(t), B(t)`` at each step's midpoint).
    gains : callable or None
        ``K(t) -> (..., 1, 2)`` or ``(..., 2)`` (a :class:`GainSchedule`); None for the open
        loop.
    x0 : array_like
        Initial ``[d_alpha (rad), d_q (rad/s)]`` at ``model.t[0]``.
    dt : float
        Step (s).
    t_end : float, optional
        End time (s); default the end of the model.
    delta_max : float, optional
        Elevon saturation (rad).

    Returns
    -------
    t, x, u : ndarray
        Times ``(N+1,)``, states ``(N+1, 2)`` and inputs ``(N,)``.
    """
    t0 = float(model.t[0])
    t1 = float(model.t[-1] if t_end is None else t_end)
    n = int(np.floor((t1 - t0) / dt + 1e-9))
    ts = t0 + dt * np.arange(n + 1)
    mid = ts[:-1] + dt / 2
    Phi, Gam = zoh(model.A(mid), model.B(mid), dt)
    Gam = Gam[:, :, 0]
    K = np.asarray(gains(ts[:-1])).reshape(n, 2) if gains is not None else np.zeros((n, 2))
    x: FloatArray = np.zeros((n + 1, 2))
    u: FloatArray = np.zeros(n)
    x[0] = np.asarray(x0, dtype=float)
    for k in range(n):
        uk = -float(K[k] @ x[k])
        if delta_max is not None:
            uk = float(np.clip(uk, -delta_max, delta_max))
        u[k] = uk
        x[k + 1] = Phi[k] @ x[k] + Gam[k] * uk
    return np.asarray(ts, dtype=float), x, u
