r"""The batched LTV physics core shared by the scalar and the vector re-entry pitch envs.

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

Discretisation
--------------
Step ``k`` runs from ``t_k = t_0 + k dt`` to ``t_{k+1}`` with ``u`` and ``w`` held. ``A``, ``B``
and ``E`` are frozen at the step midpoint and the step is the exact zero-order hold of the
frozen system (:mod:`hypergym.envs.discretize`): ``x_{k+1} = Phi_k x_k + Gamma_k [u, w]``. It is
exact for any ``dt`` except for the time variation of the coefficients over a step, an
``O(dt^2)`` global error; the coefficients vary over hundreds of seconds, and against
``solve_ivp`` of the LTV ODE with the same held input the error over 300 s of the Shuttle
entry is 9e-7 of the amplitude at ``dt = 0.1 s`` and 9e-5 at ``dt = 1 s``
(``tests/test_envs_core.py``). Unlike a fixed-step explicit integrator it adds no spurious
damping or growth of the short-period oscillation at any ``dt``.

Tables and caching. For one scale vector the transitions of all steps are one batched,
elementwise evaluation (about 1-2 ms for 11,000 steps) kept in an LRU cache keyed on
``(profile, dt, t_0, scales)``. A vector env whose sub-environments have different scale
factors evaluates the ``N`` transitions of the current step on the fly instead (a per-env table
would be 11,000 x 12 doubles per env, 1.1 GB at ``N = 1024``); the evaluation is elementwise, so
it gives bit for bit the transitions a table would.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hypergym.envs.discretize import zoh_entries
from hypergym.models import reentry_pitch
from hypergym.trajectories import EntryProfile

__all__ = [
    "N_COEFFICIENTS",
    "PART_NAMES",
    "BatchedLTV",
    "CoefficientParts",
    "advance",
    "coefficient_parts",
    "continuous_matrices",
    "transition_coefficients",
    "transition_rows",
    "transition_table",
]

FloatArray = NDArray[np.float64]

PART_NAMES = ("Z", "M_alpha_static", "M_alpha_dot", "M_alpha_gg", "M_q_q", "M_q_alpha_dot",
              "M_delta", "lift_turn")
"""Parameter-free parts of the coefficients, rows of :attr:`CoefficientParts.parts`."""
N_COEFFICIENTS = 12
"""Entries of one transition: ``Phi`` (row-major 2x2) then ``Gamma`` (row-major 2x4)."""


@dataclass(frozen=True, eq=False)
class CoefficientParts:
    """Parameter-free coefficient parts at the step midpoints of an episode grid.

    Attributes
    ----------
    profile : EntryProfile
        The nominal.
    dt : float
        Control step (s).
    t0 : float
        Episode start (s).
    n_steps : int
        Steps from ``t0`` to the end of the profile.
    t : ndarray, shape (n_steps + 1,)
        Step boundaries ``t0 + k dt`` (s).
    parts : ndarray, shape (8, n_steps)
        Rows :data:`PART_NAMES` at the midpoints ``t_k + dt/2``: ``Z`` (1/s); the
        ``C_m_alpha``, ``C_m_alpha_dot`` and gravity-gradient parts of ``M_alpha`` (1/s^2);
        the ``C_m_q`` and ``C_m_alpha_dot`` parts of ``M_q`` (1/s); ``M_delta`` (1/s^2);
        ``-2 a_L / V`` (1/s).
    velocity : ndarray, shape (n_steps + 1,)
        Nominal airspeed at the boundaries (m/s).
    """

    profile: EntryProfile
    dt: float
    t0: float
    n_steps: int
    t: FloatArray
    parts: FloatArray
    velocity: FloatArray


@lru_cache(maxsize=16)
def coefficient_parts(profile: EntryProfile, dt: float, t0: float) -> CoefficientParts:
    """Split the LTV coefficients along ``profile`` into parameter-free parts (cached).

    Parameters
    ----------
    profile : EntryProfile
        Nominal trajectory.
    dt : float
        Control step (s), ``> 0``.
    t0 : float
        Episode start (s), inside the profile.

    Returns
    -------
    CoefficientParts
    """
    n_steps = int(np.floor((profile.t[-1] - t0) / dt + 1e-9))
    if n_steps < 1:
        raise ValueError(f"no full control step of dt={dt} s fits between t0={t0} s and the "
                         f"end of the profile at {profile.t[-1]} s")
    t = np.asarray(t0 + dt * np.arange(n_steps + 1), dtype=np.float64)
    tm = t[:-1] + 0.5 * dt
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
    return CoefficientParts(profile=profile, dt=float(dt), t0=float(t0), n_steps=n_steps, t=t,
                            parts=np.ascontiguousarray(parts),
                            velocity=profile.interpolate("velocity", t=t))


def continuous_matrices(parts: Any, scales: Any) -> tuple[Any, ...]:
    """Scaled continuous-time coefficients from parts (elementwise, any broadcastable shapes).

    Parameters
    ----------
    parts : sequence of 8 arrays or floats
        Rows :data:`PART_NAMES`.
    scales : sequence of 6 arrays or floats
        Scale factors in the order of :data:`~hypergym.envs.randomization.SCALE_NAMES`.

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


def transition_coefficients(parts: Any, scales: Any, dt: float) -> tuple[Any, ...]:
    """The 12 entries of ``[Phi | Gamma]`` of the exact ZOH step (elementwise).

    ``Gamma`` columns are ``[delta_e, u_g / V, alpha_g, q_g]``; the result is ordered
    ``Phi00, Phi01, Phi10, Phi11, Gamma00..03, Gamma10..13``.
    """
    Z, m_alpha, m_q, m_delta, m_aero, m_qg, lift_turn = continuous_matrices(parts, scales)
    p00, p01, p10, p11, s00, s01, s10, s11 = zoh_entries(-Z, 1.0, m_alpha, m_q, dt)
    # Gamma = Psi G with G = [[0, lift_turn, -Z, 0], [M_delta, 0, M_aero, M_qg]]
    return (p00, p01, p10, p11,
            s01 * m_delta, s00 * lift_turn, s01 * m_aero - s00 * Z, s01 * m_qg,
            s11 * m_delta, s10 * lift_turn, s11 * m_aero - s10 * Z, s11 * m_qg)


def _table(parts: CoefficientParts, scales: tuple[float, ...], start: int, stop: int) -> FloatArray:
    coeffs = transition_coefficients(parts.parts[:, start:stop], scales, parts.dt)
    table = np.empty((N_COEFFICIENTS, stop - start))
    for i, c in enumerate(coeffs):
        table[i] = c
    return table


@lru_cache(maxsize=64)
def transition_table(parts: CoefficientParts, scales: tuple[float, ...]) -> FloatArray:
    """Transitions of every step for one scale vector, shape ``(12, n_steps)`` (cached)."""
    return _table(parts, scales, 0, parts.n_steps)


def transition_rows(parts: CoefficientParts, scales: tuple[float, ...], start: int, stop: int,
                    cached: bool = True) -> list[list[float]]:
    """Transitions of steps ``start:stop`` as lists of 12 Python floats.

    With ``cached`` they are sliced from :func:`transition_table`, otherwise computed for these
    steps only (for one-off scale vectors; the values are the same bit for bit).
    """
    tab = transition_table(parts, scales)[:, start:stop] if cached else _table(
        parts, scales, start, stop)
    rows: list[list[float]] = np.ascontiguousarray(tab.T).tolist()
    return rows


def advance(c: Any, x0: Any, x1: Any, u: Any, w: Any = None) -> tuple[Any, Any]:
    """One ZOH step ``x <- Phi x + Gamma [u, w]`` (floats or arrays alike).

    Parameters
    ----------
    c : sequence of 12
        Transition entries (:func:`transition_coefficients`).
    x0, x1 : float or ndarray
        ``d_alpha`` (rad), ``d_q`` (rad/s).
    u : float or ndarray
        Elevon deflection (rad).
    w : sequence of 3, optional
        Gust input ``[u_g / V, alpha_g, q_g]``; ``None`` for no gusts.
    """
    y0 = c[0] * x0 + c[1] * x1 + c[4] * u
    y1 = c[2] * x0 + c[3] * x1 + c[8] * u
    if w is not None:
        y0 = y0 + c[5] * w[0] + c[6] * w[1] + c[7] * w[2]
        y1 = y1 + c[9] * w[0] + c[10] * w[1] + c[11] * w[2]
    return y0, y1


class BatchedLTV:
    """``N`` copies of the LTV pitch model, each with its own step index and scale factors.

    Parameters
    ----------
    parts : CoefficientParts
        Coefficient parts of the episode grid.
    n_envs : int
        Number of copies.
    """

    def __init__(self, parts: CoefficientParts, n_envs: int) -> None:
        self.parts = parts
        self.n_envs = int(n_envs)
        self.scales = np.ones((6, self.n_envs))
        self._table: FloatArray | None = transition_table(parts, (1.0,) * 6)

    def set_scales(self, index: NDArray[np.intp], scales: FloatArray) -> None:
        """Set the scale factors of copies ``index`` to the columns of ``scales`` (6, n)."""
        self.scales[:, index] = scales
        first = self.scales[:, :1]
        if np.all(self.scales == first):
            self._table = transition_table(self.parts, tuple(float(s) for s in first[:, 0]))
        else:
            self._table = None

    @property
    def shared(self) -> bool:
        """Whether all copies share one scale vector (and so one cached table)."""
        return self._table is not None

    def coefficients(self, k: NDArray[np.intp]) -> Any:
        """Transition entries ``(12, N)`` of each copy at its step index ``k``."""
        if self._table is not None:
            return self._table[:, k]
        return transition_coefficients(self.parts.parts[:, k], self.scales, self.parts.dt)

    def step(self, x0: FloatArray, x1: FloatArray, k: NDArray[np.intp], u: FloatArray,
             w: Any = None) -> tuple[FloatArray, FloatArray]:
        """Advance every copy by one control step (see :func:`advance`)."""
        return advance(self.coefficients(k), x0, x1, u, w)
