r"""The re-entry pitch plant: the LTV pitch model on an episode grid, with gusts and scales.

Model
-----
The state ``x = [d_alpha (rad), d_q (rad/s)]`` obeys the LTV pitch model of
:func:`hypergym.models.reentry_pitch` with elevon input ``u = d_delta_e`` (rad) and gust input
``w = [u_g / V, alpha_g, q_g]`` (-, rad, rad/s):

.. math::

    \dot x = A(t) x + B(t) u + E(t) w, \qquad
    A = \begin{bmatrix} -Z & 1 \\ M_\alpha & M_q \end{bmatrix}, \quad
    B = \begin{bmatrix} 0 \\ M_\delta \end{bmatrix}, \quad
    E = \begin{bmatrix} -2 a_L / V & -Z & 0 \\ 0 & M_\alpha^{aero} & M_{q_g} \end{bmatrix}.

Gust input (derivation). A gust changes the air-relative motion, not the body's: the
aerodynamic angle of attack is ``alpha + alpha_g`` (``alpha_g = w_g / V``), the aerodynamic
pitch rate ``q + q_g`` and the airspeed ``V (1 + u_g / V)``, while the kinematics (``d_alpha' =
d_q - turning of the velocity``) and the gravity-gradient torque (which acts on the attitude)
see the body's ``alpha``. In the model's derivation (:mod:`hypergym.models.pitch`) the lift
term ``-Z d_alpha`` is aerodynamic, so ``alpha_g`` adds ``-Z alpha_g`` to ``d_alpha'``. In
``d_q'`` every part of ``M_alpha`` but the gravity gradient is aerodynamic:
``M_alpha^aero = (delta sigma V^2 / L^2)(C_m_alpha - delta C_m_alpha_dot C_L_alpha)``, where the
second term is ``C_m_alpha_dot`` acting on the lift part of ``alpha_dot``; a constant
``alpha_g`` therefore acts exactly as an angle-of-attack offset in every aerodynamic term,
``E[:, 1] = A[:, 0] - [0, M_alpha^gg]`` (checked in the tests). The pitch-rate gust enters
through ``C_m_q`` only: ``M_qg = (delta sigma V / L) C_m_q``. The airspeed gust scales the
dynamic pressure by ``1 + 2 u_g / V``: the nominal lift's turning rate ``a_L / V`` gives
``-2 a_L / V``; the nominal (trimmed) aerodynamic moment it would scale only supplies the slow
nominal pitch acceleration and is at most 1.1e-3 of the ``alpha_g`` moment term along the
Shuttle entry, so it is dropped. Also dropped is ``C_m_alpha_dot`` acting on ``d alpha_g / dt``: the
Dryden ``w`` has no finite-variance derivative (its filter has relative degree one); the
point-vehicle Dryden model applies ``alpha_g`` and ``q_g`` as quasi-steady inputs.

Parameter dependence. Each coefficient is split, once, into parameter-free parts by evaluating
the model with derivatives zeroed (it is affine in each of them), and the scale factors of
:mod:`hypergym.envs.randomization` are applied to the parts by their exact dependence on
density ``rho``, ``C_L_alpha``, the three ``C_m`` derivatives and ``I_y``: every aerodynamic
term carries ``delta ~ rho``, the moment terms also ``sigma ~ 1/I_y``, the ``C_m_alpha_dot``
part of ``M_alpha`` carries ``delta^2 C_L_alpha``, and the gravity-gradient part of
``M_alpha`` carries ``nu ~ 1/I_y`` only. The nominal trajectory is held.

Plant protocol
--------------
:class:`PitchPlant` implements :class:`~hypergym.models.plant.LTVPlant`: states
``[d_alpha (rad), d_q (rad/s)]``, input ``d_delta_e`` (rad), gusts ``[u_g / V, alpha_g, q_g]``
made from the Dryden channels ``u, w, q`` by dividing the first two by the nominal airspeed at
each step boundary; scheduling variables Mach and dynamic pressure (kPa). The coefficients are
evaluated, once per grid, at the step midpoints ``t_k + dt / 2``.
"""

from __future__ import annotations

from functools import cached_property, lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hypergym.models.discretize import EpisodeGrid
from hypergym.models.pitch import reentry_pitch
from hypergym.models.planar_stepper import PlanarStepper, planar_stepper
from hypergym.models.plant import Signal
from hypergym.trajectories import EntryProfile

__all__ = ["PART_NAMES", "PITCH_SCALE_KEYS", "PitchPlant", "continuous_coefficients",
           "pitch_plant"]

FloatArray = NDArray[np.float64]

PART_NAMES = ("Z", "M_alpha_static", "M_alpha_dot", "M_alpha_gg", "M_q_q", "M_q_alpha_dot",
              "M_delta", "lift_turn")
"""Parameter-free parts of the coefficients, rows of :attr:`PitchPlant.parts`."""
PITCH_SCALE_KEYS = ("density_scale", "C_L_alpha_scale", "C_m_alpha_scale", "C_m_q_scale",
                    "C_m_delta_e_scale", "Iyy_scale")
"""Scale factors of the pitch plant, in the order of a scale vector."""


def continuous_coefficients(parts: Any, scales: Any) -> tuple[Any, ...]:
    """Scaled continuous-time coefficients from parts (elementwise, any broadcastable shapes).

    Parameters
    ----------
    parts : sequence of 8 arrays or floats
        Rows :data:`PART_NAMES`.
    scales : sequence of 6 arrays or floats
        Scale factors in the order of :data:`PITCH_SCALE_KEYS`.

    Returns
    -------
    tuple
        ``(Z, M_alpha, M_q, M_delta, M_alpha_aero, M_qg, lift_turn)``: ``A = [[-Z, 1],
        [M_alpha, M_q]]``, ``B = [0, M_delta]``, ``E = [[lift_turn, -Z, 0], [0, M_alpha_aero,
        M_qg]]``.
    """
    z, m_static, m_adot, m_gg, mq_q, mq_adot, m_delta, lift_turn = parts
    k_rho, k_la, k_ma, k_mq, k_md, k_iyy = scales
    inv_i = 1.0 / k_iyy
    rho_i = k_rho * inv_i
    Z = (k_rho * k_la) * z
    m_aero = (rho_i * k_ma) * m_static + (rho_i * k_rho * k_la) * m_adot
    m_qg = (rho_i * k_mq) * mq_q
    return (Z, m_aero + inv_i * m_gg, m_qg + rho_i * mq_adot, (rho_i * k_md) * m_delta, m_aero,
            m_qg, k_rho * lift_turn)


class PitchPlant:
    """The LTV pitch model along an entry profile, on an episode grid (module notes).

    Parameters
    ----------
    profile : EntryProfile
        The nominal.
    grid : EpisodeGrid
        The episode grid, within the profile.
    """

    states: tuple[Signal, ...] = (Signal("d_alpha", "rad"), Signal("d_q", "rad/s"))
    inputs: tuple[Signal, ...] = (Signal("d_delta_e", "rad"),)
    gusts: tuple[Signal, ...] = (Signal("u_g/V", "-"), Signal("alpha_g", "rad"),
                                 Signal("q_g", "rad/s"))
    schedule_names: tuple[Signal, ...] = (Signal("mach", "-"),
                                          Signal("dynamic_pressure", "kPa"))
    scale_keys: tuple[str, ...] = PITCH_SCALE_KEYS
    nominal_scales: tuple[float, ...] = (1.0,) * len(PITCH_SCALE_KEYS)
    gust_channels: tuple[str, ...] = ("u", "w", "q")
    dryden_channels: tuple[str, ...] = ("u", "w", "q")

    def __init__(self, profile: EntryProfile, grid: EpisodeGrid) -> None:
        self.profile = profile
        self.grid = grid
        self.span = float(profile.vehicle.span)

    @cached_property
    def parts(self) -> FloatArray:
        """Rows :data:`PART_NAMES` at the step midpoints, ``(8, n_steps)``.

        ``Z`` (1/s); the ``C_m_alpha``, ``C_m_alpha_dot`` and gravity-gradient parts of
        ``M_alpha`` (1/s^2); the ``C_m_q`` and ``C_m_alpha_dot`` parts of ``M_q`` (1/s);
        ``M_delta`` (1/s^2); ``-2 a_L / V`` (1/s).
        """
        profile, dt = self.profile, self.grid.dt
        tm = self.grid.boundaries[:-1] + 0.5 * dt
        full = reentry_pitch(profile)
        no_dot = reentry_pitch(profile, C_m_alpha_dot=0.0)
        no_static = reentry_pitch(profile, C_m_alpha=0.0)
        gravity_only = reentry_pitch(profile, C_m_alpha=0.0, C_m_alpha_dot=0.0)
        A = full.A(tm)
        gg = gravity_only.A(tm)[:, 1, 0]
        A_nd = no_dot.A(tm)
        m_q_q = A_nd[:, 1, 1]
        v_mid = profile.interpolate("velocity", t=tm)
        parts = np.stack([
            -A[:, 0, 0],
            A_nd[:, 1, 0] - gg,
            no_static.A(tm)[:, 1, 0] - gg,
            gg,
            m_q_q,
            A[:, 1, 1] - m_q_q,
            full.B(tm)[:, 1, 0],
            -2.0 * profile.interpolate("lift_acceleration", t=tm) / v_mid,
        ])
        return np.ascontiguousarray(parts)

    @cached_property
    def velocity(self) -> FloatArray:
        """Nominal airspeed at the step boundaries (m/s)."""
        return np.asarray(self.profile.interpolate("velocity", t=self.grid.boundaries))

    @cached_property
    def gust_divisors(self) -> FloatArray:
        """``[V, V, 1]`` at the step boundaries: ``w = [u_g / V, w_g / V, q_g]``."""
        v = self.velocity
        return np.stack([v, v, np.ones_like(v)], axis=1)

    @cached_property
    def schedule(self) -> FloatArray:
        """Mach number and dynamic pressure (kPa) at the step boundaries."""
        t = self.grid.boundaries
        return np.stack([self.profile.interpolate("mach", t=t),
                         self.profile.interpolate("dynamic_pressure", t=t) / 1e3], axis=1)

    def coefficients(self, k: NDArray[np.intp], scales: Any) -> tuple[Any, ...]:
        """:func:`continuous_coefficients` at the midpoints of steps ``k``."""
        return continuous_coefficients(self.parts[:, k], scales)

    def system(self, k: NDArray[np.intp], scales: Any, with_gusts: bool
               ) -> tuple[FloatArray, FloatArray, FloatArray | None]:
        """``A (len(k), 2, 2)``, ``B (len(k), 2, 1)`` and ``E (len(k), 2, 3)`` or None."""
        Z, m_alpha, m_q, m_delta, m_aero, m_qg, lift_turn = self.coefficients(k, scales)
        zero, one = np.zeros_like(Z), np.ones_like(Z)
        A = np.stack([np.stack([-Z, one], -1), np.stack([m_alpha, m_q], -1)], -2)
        B = np.stack([zero, m_delta], -1)[..., None]
        E = None
        if with_gusts:
            E = np.stack([np.stack([lift_turn, -Z, zero], -1),
                          np.stack([zero, m_aero, m_qg], -1)], -2)
        return A, B, E

    def gust_rates(self, k: Any, w: Any) -> tuple[Any, Any]:
        """``E w`` at the nominal parameters, ``(d alpha' , d q')`` (rad/s, rad/s^2).

        For the nonlinear-fidelity mode, which adds the gusts as these rates.
        """
        Z, _, _, _, m_aero, m_qg, lift_turn = self.coefficients(k, self.nominal_scales)
        return lift_turn * w[0] - Z * w[1], m_aero * w[1] + m_qg * w[2]

    def flight_condition(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Nominal airspeed (m/s) and altitude (m) at times ``t`` (s), held after its end."""
        tt = np.minimum(t, self.profile.t[-1])  # an interval may run past the nominal's end
        return (np.asarray(self.profile.interpolate("velocity", t=tt)),
                np.asarray(self.profile.interpolate("altitude", t=tt)))

    def nonlinear_stepper(self) -> PitchNonlinear:
        """The RK4 stepper of the planar equations on the grid (:mod:`~.planar_stepper`)."""
        g = self.grid
        return PitchNonlinear(self, planar_stepper(self.profile, (g.t0, g.dt, g.n_steps)))


class PitchNonlinear:
    """The planar stepper as a plant's nonlinear stepper (:class:`~.plant.NonlinearStepper`).

    Its states are the planar ``[V, gamma, r, alpha, q]``, one row per env; the gusts enter
    as the rates :meth:`PitchPlant.gust_rates`.

    Parameters
    ----------
    plant : PitchPlant
        The plant (for the gust rates).
    stepper : PlanarStepper
        Its planar stepper.
    """

    def __init__(self, plant: PitchPlant, stepper: PlanarStepper) -> None:
        self.plant = plant
        self.stepper = stepper

    def initial(self, x0: FloatArray, k: Any = 0) -> FloatArray:
        """Planar states ``(N, 5)`` perturbed by ``x0 = [d_alpha, d_q] (N, 2)`` at ``k``."""
        return self.stepper.initial(x0[:, 0], x0[:, 1], k).T

    def step(self, S: FloatArray, k: Any, u: FloatArray, w: FloatArray | None) -> FloatArray:
        """One control step of states ``S (N, 5)`` from ``k`` under elevons ``u (N, 1)``."""
        rates = None if w is None else self.plant.gust_rates(k, (w[:, 0], w[:, 1], w[:, 2]))
        return self.stepper.step(S.T, k, u[:, 0], rates).T

    def perturbation(self, S: FloatArray, k: Any) -> FloatArray:
        """``[d_alpha, d_q] (N, 2)`` of states ``S (N, 5)`` at boundaries ``k``."""
        da, dq = self.stepper.perturbation(S.T, k)
        return np.stack([da, dq], axis=1)


@lru_cache(maxsize=16)
def pitch_plant(profile: EntryProfile, grid: EpisodeGrid) -> PitchPlant:
    """The :class:`PitchPlant` of ``profile`` on ``grid`` (built once per process)."""
    return PitchPlant(profile, grid)
