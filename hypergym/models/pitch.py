r"""The linear time-varying pitch model along a re-entry profile (theory section 1).

Derivation
----------
Perturb the planar equations of :mod:`hypergym.models.planar` about the trimmed nominal
(``alpha = alpha_0 + a``, ``q = q_0 + dq``) holding the trajectory's speed, radius and
flight-path angle at their nominal values, except for the lift's turning of the velocity
(the reduction of P II / R 2.2). With ``delta = rho S L / (2m)``, ``sigma = m L^2 / I_y``,
``nu = (I_x - I_z) / I_y`` and ``theta_0 = gamma + alpha_0`` the time-domain model is

.. math::

    \dot a &= dq - Z a, \qquad Z = \frac{\delta V}{L} C_{L\alpha} \\
    \dot{dq} &= M_\alpha a + M_q\, dq + M_\delta \delta_e, \\
    M_\alpha &= \frac{\delta\sigma V^2}{L^2}\left(C_{m\alpha} - \delta C_{m\dot\alpha} C_{L\alpha}
               \right) - \frac{3 g}{r}\nu\cos 2\theta_0, \quad
    M_q = \frac{\delta\sigma V}{L}(C_{m\dot\alpha} + C_{mq}), \quad
    M_\delta = \frac{\delta\sigma V^2}{L^2} C_{m\delta_e},

i.e. ``x' = A(t) x + B(t) u`` with ``x = [a, dq]``. Eliminating ``dq`` and changing to the
distance variable (``L dxi/dt = V``, so ``d/dt = (V/L) d/dxi`` and
``a_tt = (V/L)^2 (a'' + (V'/V) a')``) gives the unified equation

.. math::

    a'' + \omega_1 a' + \omega_0 a = f + b\,\delta_e,

    \omega_1 = \frac{V'}{V} + \delta\left[C_{L\alpha} - \sigma(C_{m\dot\alpha} + C_{mq})\right],
    \qquad
    \omega_0 = \left(\frac{L}{V}\right)^2 (\dot Z - M_\alpha - M_q Z),
    \qquad b = \delta\sigma C_{m\delta_e},

which expands to

.. math::

    \omega_0 = -\delta\sigma C_{m\alpha} + (\delta C_{L\alpha})' + \delta\frac{V'}{V}C_{L\alpha}
               - \delta^2 \sigma C_{L\alpha} C_{mq}
               + \frac{3L}{r}\frac{g L}{V^2}\nu\cos 2\theta_0 .

``f`` is the forcing the nominal would feel without its trim moment (the papers' forcing:
the turning of the trajectory and the gravity gradient drive ``alpha``):
``f = -(L/V)^2 T`` with ``T`` the trim angular acceleration of
:class:`~hypergym.models.planar.PlanarTrim`.

What differs from the restatement in theory section 1
-----------------------------------------------------
* ``omega_1`` agrees exactly.
* ``omega_0``: the restatement's ``delta' C_La`` is here ``(delta C_La)'``, which adds
  ``delta C_La'`` when the nominal alpha (hence the lift slope) changes along the profile.
  The restatement's drag terms ``-delta (g L / V^2) C_Da cos(gamma)`` and
  ``-delta^2 (C_La C_D0 + C_L0 C_Da)`` do not appear: they come from perturbing the speed,
  which this reduction holds at its nominal. :meth:`PitchModel.omega0_restated` evaluates
  the restated form so that the two can be compared along a profile (they differ by far less
  than ``omega_0`` itself on :func:`~hypergym.trajectories.shuttle_entry`; see the tests).
* The ``delta^2 sigma C_madot C_La`` terms cancel between ``M_alpha`` and ``M_q Z``.
* ``f``: the trim moment is part of the nominal here; the restated ``f`` is the untrimmed
  forcing, evaluated from the nominal's pitch-rate history instead of term by term.
* With a banked nominal, the gravity component in the plane of symmetry carries
  ``cos(sigma)`` (:mod:`hypergym.models.planar`); it does not enter ``A``, only ``f``.

The full five-state perturbation model, the Jacobian of the planar equations, is
:func:`hypergym.models.pitch_check.planar_jacobian`; it tells how good this reduction is.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline

from hypergym.models.planar import PlanarTrim
from hypergym.trajectories import EntryProfile
from hypergym.vehicles import Vehicle, replace_fields

__all__ = ["PITCH_PARAMETERS", "PitchModel", "pitch_coefficient_derivatives", "reentry_pitch"]

PITCH_PARAMETERS = ("C_L_alpha", "C_D", "C_m_alpha", "C_m_q", "C_m_alpha_dot")
"""Parameters of :func:`pitch_coefficient_derivatives`."""

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class PitchModel:
    """Angle-of-attack dynamics along a re-entry profile, on the profile's grid.

    Arrays are sampled at the profile's samples; ``xi`` (-) and ``t`` (s) are both
    increasing. Per-``xi`` coefficients (``omega_1`` in 1/xi, ``omega_0`` in 1/xi^2, ``f`` in
    rad/xi^2, ``b`` in 1/xi^2) belong to the unified equation; ``Z``, ``M_alpha``, ``M_q``,
    ``M_delta`` (1/s, 1/s^2, 1/s, 1/s^2) to the time-domain state space.

    Attributes
    ----------
    profile : EntryProfile
        The nominal (with the vehicle whose derivatives were used).
    xi, t : ndarray
        Grid.
    omega1, omega0, f, b : ndarray
        Unified-equation coefficients.
    delta : ndarray
        ``rho S L / (2 m)`` (-).
    sigma, nu : float
        ``m L^2 / I_y`` and ``(I_x - I_z) / I_y`` (-).
    Z, M_alpha, M_q, M_delta : ndarray
        Time-domain coefficients.
    compression : float
        Time-compression factor applied by :meth:`time_compressed` (1 for the real flight).
    """

    profile: EntryProfile
    xi: FloatArray
    t: FloatArray
    omega1: FloatArray
    omega0: FloatArray
    f: FloatArray
    b: FloatArray
    delta: FloatArray
    sigma: float
    nu: float
    Z: FloatArray
    M_alpha: FloatArray
    M_q: FloatArray
    M_delta: FloatArray
    compression: float = 1.0

    @property
    def vehicle(self) -> Vehicle:
        """The vehicle of the model."""
        return self.profile.vehicle

    @cached_property
    def _splines(self) -> dict[str, CubicSpline]:
        names = ("Z", "M_alpha", "M_q", "M_delta")
        return {n: CubicSpline(self.t, getattr(self, n)) for n in names}

    def coefficient(self, name: str, t: ArrayLike, nu: int = 0) -> FloatArray:
        """A time-domain coefficient, or its ``nu``-th time derivative, between grid points.

        Parameters
        ----------
        name : {"Z", "M_alpha", "M_q", "M_delta"}
            The coefficient (1/s, 1/s^2, 1/s, 1/s^2), as in :meth:`A` and :meth:`B`.
        t : array_like
            Times (s).
        nu : int
            Order of the derivative (the cubic spline's, through the model's grid).

        Returns
        -------
        ndarray
            The coefficient (its units per second^nu) at ``t``.
        """
        if name not in self._splines:
            raise ValueError(f"name must be one of {tuple(self._splines)}, got {name!r}")
        return np.asarray(self._splines[name](np.asarray(t, dtype=float), nu))

    def A(self, t: ArrayLike) -> FloatArray:
        """State matrix ``A(t)`` (``(2, 2)`` or ``(n, 2, 2)``) for ``x = [d_alpha, d_q]``."""
        tt = np.asarray(t, dtype=float)
        s = self._splines
        out = np.zeros((*tt.shape, 2, 2))
        out[..., 0, 0] = -s["Z"](tt)
        out[..., 0, 1] = 1.0
        out[..., 1, 0] = s["M_alpha"](tt)
        out[..., 1, 1] = s["M_q"](tt)
        return out

    def B(self, t: ArrayLike) -> FloatArray:
        """Input matrix ``B(t)`` (``(2, 1)`` or ``(n, 2, 1)``) for ``u = [d_delta_e]`` (rad)."""
        tt = np.asarray(t, dtype=float)
        out = np.zeros((*tt.shape, 2, 1))
        out[..., 1, 0] = self._splines["M_delta"](tt)
        return out

    def time_compressed(self, factor: float) -> PitchModel:
        """The same coefficient histories flown ``factor`` times faster.

        ``t -> t_0 + (t - t_0) / factor``: the coefficients vary ``factor`` times faster (the
        slowness parameter eps grows by ``factor``) while their values are unchanged. The
        distance-domain coefficients (``omega1``, ``omega0``, ``f``, ``b``) describe the
        uncompressed flight only and are NaN in the result, so they cannot be used by mistake.

        Parameters
        ----------
        factor : float
            Compression factor, positive (1 returns an equal model).
        """
        if not (np.isfinite(factor) and factor > 0):
            raise ValueError(f"time-compression factor {factor!r} must be positive")
        if factor == 1.0:
            return self
        nan = np.full_like(self.xi, np.nan)
        t = self.t[0] + (self.t - self.t[0]) / factor
        return dataclasses.replace(self, t=t, omega1=nan, omega0=nan, f=nan, b=nan,
                                   compression=self.compression * factor)

    def omega0_restated(self) -> FloatArray:
        """``omega_0`` as restated in theory section 1 (for comparison; 1/xi^2)."""
        p, veh = self.profile, self.vehicle
        L = veh.reference_length
        a0, V = p.alpha, p.velocity
        cla, cda = veh.C_L_alpha(a0, p.mach), veh.C_D_alpha(a0, p.mach)
        cl0, cd0 = veh.C_L(a0, p.mach), veh.C_D(a0, p.mach)
        d = self.delta
        glv = p.gravity * L / V**2
        dprime = np.gradient(d, self.xi)
        vpv = _vprime_over_v(p)
        return (-d * (self.sigma * veh.C_m_alpha.value + glv * cda * np.cos(p.flight_path_angle))
                + dprime * cla + d * vpv * cla
                - d**2 * (cla * (self.sigma * veh.C_m_q.value + cd0) + cl0 * cda)
                + 3 * L / p.radius * glv * self.nu * np.cos(2 * (p.flight_path_angle + a0)))


def _vprime_over_v(p: EntryProfile) -> FloatArray:
    """``(dV/dxi) / V`` (1/xi) from the point-mass equations."""
    vdot = -p.drag_acceleration - p.gravity * np.sin(p.flight_path_angle)
    return p.vehicle.reference_length * vdot / p.velocity**2


def reentry_pitch(profile: EntryProfile, vehicle: Vehicle | None = None,
                  **derivatives: float) -> PitchModel:
    """Build the LTV pitch model along ``profile``.

    Parameters
    ----------
    profile : EntryProfile
        Nominal trajectory (its ``alpha`` is the trim angle of attack).
    vehicle : Vehicle, optional
        Vehicle whose pitch derivatives to use; default the profile's own. Its mass, area
        and lift and drag fits should be the ones that flew the profile.
    **derivatives : float
        Overrides of ``C_m_alpha``, ``C_m_q``, ``C_m_alpha_dot``, ``C_m_delta_e`` (1/rad).

    Returns
    -------
    PitchModel
    """
    c = profile.time_compression
    if c != 1.0:
        # build on the real flight, then compress: the distance-domain coefficients of a
        # compressed profile do not exist (see EntryProfile.time_compressed)
        return reentry_pitch(profile.time_compressed(1.0 / c), vehicle,
                             **derivatives).time_compressed(c)
    veh = vehicle or profile.vehicle
    if derivatives:
        veh = replace_fields(veh, **derivatives)
    p = profile if veh is profile.vehicle else _with_vehicle(profile, veh)
    L, S, m = veh.reference_length, veh.reference_area, veh.mass
    V, a0, gam = p.velocity, p.alpha, p.flight_path_angle
    rho, g, r = p.density, p.gravity, p.radius
    trim = PlanarTrim(p)
    alpha_dot = trim.alpha0(p.t, 1)

    delta = rho * S * L / (2 * m)
    sigma, nu = veh.sigma, veh.nu
    cla = veh.C_L_alpha(a0, p.mach)
    eps = 1e-5
    cla_a = (veh.C_L_alpha(a0 + eps, p.mach) - veh.C_L_alpha(a0 - eps, p.mach)) / (2 * eps)
    cma, cmq = veh.C_m_alpha.value, veh.C_m_q.value
    cmad, cmde = veh.C_m_alpha_dot.value, veh.C_m_delta_e.value

    Z = delta * V * cla / L
    M_alpha = (delta * sigma * V**2 / L**2 * (cma - delta * cmad * cla)
               - 3 * g / r * nu * np.cos(2 * (gam + a0)))
    M_q = delta * sigma * V / L * (cmad + cmq)
    M_delta = delta * sigma * V**2 / L**2 * cmde
    # dZ/dt from the chain rule: rho' h_dot, V_dot and C_La' alpha_0_dot
    rho_dot = np.asarray(p.atmosphere.density_gradient(p.altitude)) * V * np.sin(gam)
    v_dot = -p.drag_acceleration - g * np.sin(gam)
    Z_dot = S / (2 * m) * (rho_dot * V * cla + rho * v_dot * cla + rho * V * cla_a * alpha_dot)

    scale = (L / V) ** 2
    omega1 = _vprime_over_v(p) + delta * (cla - sigma * (cmad + cmq))
    omega0 = scale * (Z_dot - M_alpha - M_q * Z)
    q0 = trim.q0_spline(p.t)
    q0dot = trim.q0_spline(p.t, 1)
    trim_acc = (q0dot - delta * sigma * V / L * (cmad * alpha_dot + cmq * q0)
                + 1.5 * g / r * nu * np.sin(2 * (gam + a0)))
    return PitchModel(
        profile=p, xi=p.xi, t=p.t, omega1=omega1, omega0=omega0, f=-scale * trim_acc,
        b=delta * sigma * cmde, delta=delta, sigma=sigma, nu=nu, Z=Z, M_alpha=M_alpha,
        M_q=M_q, M_delta=M_delta,
    )


def _with_vehicle(profile: EntryProfile, vehicle: Vehicle) -> EntryProfile:
    return dataclasses.replace(profile, vehicle=vehicle)


def pitch_coefficient_derivatives(
    model: PitchModel | EntryProfile, parameter: str,
) -> tuple[FloatArray, FloatArray]:
    r"""Derivatives of the pitch coefficients for a relative change of an aerodynamic parameter.

    Parameters
    ----------
    model : PitchModel or EntryProfile
        The pitch model (a profile is turned into one by
        :func:`reentry_pitch` with its own vehicle).
    parameter : str
        One of :data:`PITCH_PARAMETERS`: ``C_L_alpha`` (the lift-curve slope, wherever it
        appears), ``C_D`` (the whole drag fit, through :math:`V'/V`), ``C_m_alpha``,
        ``C_m_q``, ``C_m_alpha_dot``.

    Returns
    -------
    d_omega1, d_omega0 : ndarray
        :math:`\partial\omega_1/\partial\epsilon` (1/xi) and
        :math:`\partial\omega_0/\partial\epsilon` (1/xi^2) for :math:`p \to p(1+\epsilon)` on
        the model's ``xi`` grid, the nominal trajectory held fixed (Notes). Both coefficients
        are linear in each parameter, so these are also the exact differences per unit
        :math:`\epsilon`.

    Raises
    ------
    ValueError
        For an unknown parameter.

    Notes
    -----
    The derivatives are those of :math:`\omega_1 = V'/V + \delta[C_{L\alpha} - \sigma(C_{m\dot
    \alpha} + C_{mq})]` and :math:`\omega_0 = -\delta\sigma C_{m\alpha} + (\delta C_{L\alpha})'
    + \delta (V'/V) C_{L\alpha} - \delta^2\sigma C_{L\alpha}C_{mq} + G` (``G`` the
    gravity-gradient term), with :math:`V'/V = L\dot V/V^2 = -\delta C_D - L g\sin\gamma/V^2`:

    * ``C_m_alpha``: :math:`\partial_\epsilon\omega_1 = 0`,
      :math:`\partial_\epsilon\omega_0 = -\delta\sigma C_{m\alpha}`;
    * ``C_m_q``: :math:`-\delta\sigma C_{mq}` and :math:`-\delta^2\sigma C_{L\alpha} C_{mq}`;
    * ``C_m_alpha_dot``: :math:`-\delta\sigma C_{m\dot\alpha}` and 0 (its two
      :math:`\delta^2` terms in :math:`\omega_0` cancel);
    * ``C_L_alpha``: :math:`\delta C_{L\alpha}` and
      :math:`\omega_0 + \delta\sigma C_{m\alpha} - G`;
    * ``C_D`` (the whole drag fit): :math:`-\delta C_D` and :math:`-\delta^2 C_{L\alpha} C_D`

    (:math:`\omega_0` is linear in :math:`C_{L\alpha}` apart from the :math:`C_{m\alpha}` and
    gravity-gradient terms, which the ``C_L_alpha`` item uses; it avoids differencing
    :math:`\delta C_{L\alpha}` on the grid.) These are the inputs
    :func:`controllers.gms.gms_sensitivity` takes.
    """
    if parameter not in PITCH_PARAMETERS:
        raise ValueError(f"parameter must be one of {PITCH_PARAMETERS}, got {parameter!r}")
    pm = model if isinstance(model, PitchModel) else reentry_pitch(model)
    prof, veh = pm.profile, pm.vehicle
    d, s = pm.delta, pm.sigma
    zero = np.zeros_like(pm.xi)
    cla = np.asarray(veh.C_L_alpha(prof.alpha, prof.mach), dtype=float) + zero
    if parameter == "C_m_alpha":
        return zero, -d * s * veh.C_m_alpha.value
    if parameter == "C_m_q":
        cmq = veh.C_m_q.value
        return -d * s * cmq, -(d**2) * s * cla * cmq
    if parameter == "C_m_alpha_dot":
        return -d * s * veh.C_m_alpha_dot.value, zero.copy()
    if parameter == "C_D":
        cd = np.asarray(veh.C_D(prof.alpha, prof.mach), dtype=float) + zero
        return -d * cd, -(d**2) * cla * cd
    L, V = veh.reference_length, prof.velocity
    gravity_gradient = (3.0 * L / prof.radius * prof.gravity * L / V**2 * pm.nu
                        * np.cos(2.0 * (prof.flight_path_angle + prof.alpha)))
    return d * cla, pm.omega0 + d * s * veh.C_m_alpha.value - gravity_gradient
