r"""Nonlinear motion in the plane of symmetry with the pitch degree of freedom.

State ``x = [V, gamma, r, alpha, q]`` (m/s, rad, m, rad, rad/s), input ``delta_e`` (rad):

.. math::

    \dot V &= -\frac{\bar q S C_D(\alpha)}{m} - g \sin\gamma \\
    \dot\gamma &= \frac{\bar q S C_L(\alpha)\cos\sigma}{m V}
                  - \left(\frac{g}{V} - \frac{V}{r}\right)\cos\gamma \\
    \dot r &= V \sin\gamma \\
    \dot\alpha &= q - \frac{\bar q S C_L(\alpha)}{m V} + \frac{g}{V}\cos\gamma\cos\sigma \\
    \dot q &= \frac{\bar q S L}{I_y} C_m
              - \frac{3 g}{2 r}\,\nu \sin 2(\gamma + \alpha)

with ``q_bar = rho(r - R) V^2 / 2``, ``g = mu / r^2`` and

.. math::

    C_m = C_{m,trim}(t) + C_{m\alpha}(\alpha - \alpha_0(t))
          + C_{m\dot\alpha}\frac{\dot\alpha L}{V} + C_{mq}\frac{q L}{V}
          + C_{m\delta_e}\delta_e .

``q`` is the inertial pitch rate and ``alpha`` the angle between the body axis and the velocity,
so ``alpha' = q - (rotation rate of the velocity)``; the velocity turns at
``L/(mV) - (g/V) cos(gamma) cos(sigma)`` in the plane of symmetry, while ``gamma`` (measured from
the local horizontal) also sees the horizontal turn ``V cos(gamma) / r``. The bank ``sigma(t)``
of the nominal enters only as the vertical share of lift and of the gravity component in the
plane of symmetry (exact for ``sigma = 0``, the papers' planar case; the out-of-plane motion is
not modelled). The gravity-gradient torque uses the pitch attitude ``gamma + alpha``.

The trim moment ``C_m,trim(t)`` is the one that makes the nominal (``alpha_0(t)``, ``q_0(t)``)
an exact solution, so perturbations are measured about a trimmed flight:
:class:`PlanarTrim` computes it from an :class:`~hypergym.trajectories.EntryProfile`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicSpline

from hypergym.trajectories import EntryProfile

__all__ = ["PlanarTrim", "planar_pitch_rates", "planar_trim"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class PlanarTrim:
    """Nominal histories the planar pitch equations need, as splines of time (s).

    Parameters
    ----------
    profile : EntryProfile
        The nominal trajectory.
    """

    profile: EntryProfile

    def __post_init__(self) -> None:
        if self.profile.time_compression != 1.0:
            raise ValueError(
                f"the planar equations of motion need a real flight; this profile is "
                f"time-compressed by {self.profile.time_compression:g}")

    @cached_property
    def _alpha(self) -> CubicSpline:
        return CubicSpline(self.profile.t, self.profile.alpha)

    @cached_property
    def _bank(self) -> CubicSpline:
        return CubicSpline(self.profile.t, self.profile.bank)

    def alpha0(self, t: Any, nu: int = 0) -> Any:
        """Nominal angle of attack (rad) or its ``nu``-th time derivative."""
        return self._alpha(t, nu)

    def bank(self, t: Any) -> Any:
        """Nominal bank angle (rad)."""
        return self._bank(t)

    @cached_property
    def q0_spline(self) -> CubicSpline:
        """Nominal inertial pitch rate ``q_0(t)`` (rad/s) as a spline."""
        p = self.profile
        lift_turn = p.lift_acceleration / p.velocity
        grav_turn = p.gravity / p.velocity * np.cos(p.flight_path_angle) * np.cos(p.bank)
        return CubicSpline(p.t, self._alpha(p.t, 1) + lift_turn - grav_turn)

    @cached_property
    def cm_trim_spline(self) -> CubicSpline:
        """Trim moment coefficient ``C_m,trim(t)`` (-) that keeps the nominal a solution."""
        p = self.profile
        veh = p.vehicle
        L, V = veh.reference_length, p.velocity
        q0 = self.q0_spline(p.t)
        q0dot = self.q0_spline(p.t, 1)
        alphadot = self._alpha(p.t, 1)
        gg = 1.5 * p.gravity / p.radius * veh.nu * np.sin(2 * (p.flight_path_angle + p.alpha))
        moment_scale = p.dynamic_pressure * veh.reference_area * L / veh.Iyy
        damping = (veh.C_m_alpha_dot.value * alphadot + veh.C_m_q.value * q0) * L / V
        return CubicSpline(p.t, (q0dot + gg) / moment_scale - damping)

    def states0(self, t: Any) -> FloatArray:
        """Nominal planar state ``[V, gamma, r, alpha, q]`` at times ``t`` (s).

        A scalar ``t`` gives shape ``(5,)``, an array of ``n`` times ``(5, n)``.
        """
        p = self.profile
        return np.array([
            p.interpolate("velocity", t=t), p.interpolate("flight_path_angle", t=t),
            p.planet.radius + p.interpolate("altitude", t=t), self.alpha0(t),
            self.q0_spline(t),
        ], dtype=float)


def planar_trim(profile: EntryProfile) -> PlanarTrim:
    """Return the trim histories of ``profile`` for :func:`planar_pitch_rates`."""
    return PlanarTrim(profile)


def planar_pitch_rates(t: Any, x: Any, delta_e: Any, trim: PlanarTrim) -> FloatArray:
    """Time derivative of the planar state ``[V, gamma, r, alpha, q]`` (SI units, rad).

    Parameters
    ----------
    t : float
        Time (s) along the nominal (selects ``sigma``, ``alpha_0`` and ``C_m,trim``).
    x : array_like
        State; a 2-D array ``(5, n)`` evaluates ``n`` states at once.
    delta_e : float or array
        Elevon deflection from trim (rad).
    trim : PlanarTrim
        Nominal histories, vehicle, atmosphere and planet.
    """
    p = trim.profile
    veh, atm, planet = p.vehicle, p.atmosphere, p.planet
    V, gam, r, alpha, q = (np.asarray(x[i], dtype=float) for i in range(5))
    h = r - planet.radius
    rho = atm.density(h)
    mach = V / atm.speed_of_sound(h)
    g = planet.mu / r**2
    L = veh.reference_length
    qS = 0.5 * rho * V**2 * veh.reference_area
    lift = qS * veh.C_L(alpha, mach) / veh.mass
    drag = qS * veh.C_D(alpha, mach) / veh.mass
    sigma = trim.bank(t)
    cg = np.cos(gam)
    alpha_dot = q - lift / V + g / V * cg * np.cos(sigma)
    cm = (trim.cm_trim_spline(t) + veh.C_m_alpha.value * (alpha - trim.alpha0(t))
          + (veh.C_m_alpha_dot.value * alpha_dot + veh.C_m_q.value * q) * L / V
          + veh.C_m_delta_e.value * delta_e)
    q_dot = qS * L / veh.Iyy * cm - 1.5 * g / r * veh.nu * np.sin(2 * (gam + alpha))
    return np.array([
        -drag - g * np.sin(gam),
        lift * np.cos(sigma) / V - (g / V - V / r) * cg,
        V * np.sin(gam),
        alpha_dot,
        q_dot,
    ])
