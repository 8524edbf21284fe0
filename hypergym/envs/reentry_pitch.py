"""``hypergym/ReentryPitch-v0``: elevon control of the pitch perturbations along an entry.

The env is a specification over the re-entry pitch plant
(:class:`~hypergym.models.pitch_plant.PitchPlant`): :class:`ReentryPitchParams` holds the
make-kwargs and their defaults, once, and builds the :class:`~hypergym.envs.spec.EnvSpec`
that the scalar :class:`ReentryPitchEnv` and the native :class:`ReentryPitchVectorEnv` share.

Cost weights. :data:`DEFAULT_Q` and :data:`DEFAULT_R` follow Bryson's rule, each weight the
inverse square of the largest acceptable excursion: 1 deg of angle of attack (about the
tolerance to which an entry angle-of-attack schedule is flown), 1 deg/s of pitch rate, and
5 deg of elevon, a sixth of the +-30 deg authority, so that a quadratic-optimal design leaves
most of the range for trim and saturation margin. With them ``x'Qx`` is the squared state in
degrees and ``u'Ru`` the squared elevon in units of 5 deg. The time-varying LQR of the
controllers uses the same weights, so its cost and the environment's return are comparable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np

from hypergym import units
from hypergym.envs.ltv_env import LTVEnv
from hypergym.envs.ltv_vector import LTVVectorEnv
from hypergym.envs.randomization import default_ranges, parse_randomize
from hypergym.envs.spec import EnvParams, EnvSpec, ceil_bound, positive_dt
from hypergym.envs.validate import choice, real
from hypergym.models.discretize import EpisodeGrid
from hypergym.models.pitch_plant import pitch_plant
from hypergym.trajectories import EntryProfile

__all__ = [
    "DEFAULT_DT",
    "DEFAULT_INITIAL_BOUNDS",
    "DEFAULT_LIMITS",
    "DEFAULT_Q",
    "DEFAULT_R",
    "GUST_UPDATE_INTERVAL",
    "MACH_HIGH",
    "OBS_NAMES",
    "PITCH_JETS_OFF_QBAR",
    "QBAR_HIGH_KPA",
    "ReentryPitchEnv",
    "ReentryPitchParams",
    "ReentryPitchVectorEnv",
    "default_profile",
]

DEG = math.pi / 180.0
_RAD2DEG = 180.0 / math.pi
DEFAULT_DT = 0.1
"""Default control step (s)."""
DEFAULT_Q = np.diag([1.0 / DEG**2, 1.0 / DEG**2])
"""Default state weight for ``x = [d_alpha (rad), d_q (rad/s)]``: ``diag(1/(1 deg)^2,
1/(1 deg/s)^2)`` (1/rad^2, s^2/rad^2)."""
DEFAULT_R = np.array([[1.0 / (5.0 * DEG) ** 2]])
"""Default control weight for ``u = d_delta_e`` (rad): ``1/(5 deg)^2`` (1/rad^2)."""
DEFAULT_LIMITS = (20.0 * DEG, 20.0 * DEG)
"""Divergence limits on ``|d_alpha|`` (rad) and ``|d_q|`` (rad/s): 20 deg, 20 deg/s."""
DEFAULT_INITIAL_BOUNDS = (1.0 * DEG, 0.5 * DEG)
"""Half-widths of the uniform initial ``d_alpha`` (rad) and ``d_q`` (rad/s): 1 deg, 0.5 deg/s."""
PITCH_JETS_OFF_QBAR = 20.0 * units.LBF / units.FT**2
"""Default episode start, dynamic pressure (Pa): 20 lbf/ft^2 (957.6 Pa), where the Shuttle's
entry autopilot switches its pitch jets off and pitch is held by the elevons alone."""
MACH_HIGH = 30.0
"""Upper observation bound of the Mach number (raised to a profile's maximum if higher)."""
QBAR_HIGH_KPA = 20.0
"""Upper observation bound of the dynamic pressure (kPa; raised likewise)."""
OBS_NAMES = ("d_alpha_deg", "d_q_deg_s", "progress", "mach", "dynamic_pressure_kPa")
"""Observation components, in order."""
GUST_UPDATE_INTERVAL = 10.0
"""Interval between updates of the gusts' flight condition (s)."""


@cache
def default_profile() -> EntryProfile:
    """The default nominal, :func:`hypergym.trajectories.shuttle_entry` (computed once)."""
    from hypergym.trajectories import shuttle_entry

    return shuttle_entry()


def _start_time(profile: EntryProfile, qbar: float) -> float:
    q = profile.dynamic_pressure
    if qbar <= q[0]:
        return float(profile.t[0])
    above = np.nonzero(q >= qbar)[0]
    if above.size == 0:
        raise ValueError(f"start_dynamic_pressure={qbar!r} Pa is never reached on the profile "
                         f"(peak {q.max():.6g} Pa)")
    i = int(above[0])
    f = (qbar - q[i - 1]) / (q[i] - q[i - 1])
    return float(profile.t[i - 1] + f * (profile.t[i] - profile.t[i - 1]))


@dataclass(frozen=True)
class ReentryPitchParams(EnvParams):
    """The make-kwargs of ``hypergym/ReentryPitch-v0`` and their defaults.

    See the env's ``## Arguments``; :meth:`spec` validates them.
    """

    family = "ReentryPitch-v0"

    dt: float = DEFAULT_DT
    initial_bounds: Any = DEFAULT_INITIAL_BOUNDS
    limits: Any = DEFAULT_LIMITS
    profile: EntryProfile | None = None
    start_dynamic_pressure: float = PITCH_JETS_OFF_QBAR
    fidelity: str = "linear"

    def spec(self) -> EnvSpec:
        """The validated :class:`~hypergym.envs.spec.EnvSpec`.

        Raises
        ------
        ValueError
            For any out-of-range or malformed value (the message names it).
        """
        p = default_profile() if self.profile is None else self.profile
        if not isinstance(p, EntryProfile):
            raise ValueError(f"profile must be an EntryProfile, got {type(p).__name__}")
        dt = positive_dt(self.dt)
        qbar0 = real("start_dynamic_pressure", self.start_dynamic_pressure, low=0.0,
                     strict=False, unit="Pa")
        grid = EpisodeGrid.span(_start_time(p, qbar0), float(p.t[-1]), dt)
        fidelity = choice("fidelity", self.fidelity, ("linear", "nonlinear"))
        ranges = default_ranges(p.vehicle)
        draws = parse_randomize(self.randomize, ranges)
        if draws and fidelity == "nonlinear":
            raise ValueError("randomize is not available with fidelity='nonlinear'")
        common = self.common(n=2, m=1, horizon=grid.n_steps * dt, limits=DEFAULT_LIMITS,
                             initial_bounds=DEFAULT_INITIAL_BOUNDS, Q=DEFAULT_Q, R=DEFAULT_R,
                             unit="rad, rad/s")
        lim = common["limits"]
        plant = pitch_plant(p, grid)
        mach, qbar = plant.schedule[:, 0], plant.schedule[:, 1]
        high = np.array([lim[0] / DEG, lim[1] / DEG, 1.0, ceil_bound(MACH_HIGH, mach),
                         ceil_bound(QBAR_HIGH_KPA, qbar)], dtype=np.float32)
        low = np.array([-high[0], -high[1], 0.0, 0.0, 0.0], dtype=np.float32)
        return EnvSpec(
            name="ReentryPitch-v0", plant=plant, obs_names=OBS_NAMES,
            to_obs=np.array([_RAD2DEG, _RAD2DEG]), obs_low=low, obs_high=high,
            u_max=np.array([float(p.vehicle.delta_e_max)]), scale_ranges=ranges, draws=draws,
            gust_update_interval=GUST_UPDATE_INTERVAL, fidelity=fidelity, signals_end=False,
            **common)


class ReentryPitchEnv(LTVEnv):
    r"""Hold the angle of attack of a re-entry vehicle on its nominal with the elevons.

    ## Description

    A re-entry vehicle flies a nominal entry (by default the Space Shuttle Orbiter along
    :func:`hypergym.trajectories.shuttle_entry`, from the point where its pitch jets are
    switched off, 20 lbf/ft^2 of dynamic pressure at about Mach 26.5 and 76 km, to Mach 2.5).
    Along it the short-period dynamics change by orders of magnitude: the pitch stiffness
    ``M_alpha`` grows from about 0.07 to 1 /s^2 as the dynamic pressure rises, with little
    aerodynamic damping. The agent commands the elevon deflection (from trim) to hold the
    perturbations ``d_alpha`` and ``d_q`` from the nominal small, against an initial upset,
    Dryden turbulence, sensor noise and, optionally, randomised aerodynamics and inertia.

    The dynamics are the LTV pitch model :func:`hypergym.models.reentry_pitch`,

    .. math::

        \dot{d\alpha} = d_q - Z\, d\alpha, \qquad
        \dot{d_q} = M_\alpha d\alpha + M_q d_q + M_\delta \delta_e + \text{gust terms},

    advanced by the exact zero-order hold of :mod:`hypergym.models.discretize` over each control
    step ``dt`` (no integration error in the oscillation, whatever ``dt``), or, with
    ``fidelity="nonlinear"``, the nonlinear planar equations integrated by RK4
    (:mod:`hypergym.models.planar_stepper`), a model-mismatch test for controllers.

    ## Action Space

    ``Box(-1, 1, (1,), float32)``: the elevon deflection from trim as a fraction of the
    deflection limit ``vehicle.delta_e_max`` (30 deg for the Shuttle), ``delta_e = a *
    delta_e_max``. Values outside ``[-1, 1]`` are clipped to it; a NaN or infinite action
    raises :class:`ValueError`.

    ## Observation Space

    ``Box(low, high, (5,), float32)``:

    | Num | Observation                                    | Min  | Max | Unit  |
    |-----|------------------------------------------------|------|-----|-------|
    | 0   | angle-of-attack perturbation ``d_alpha``       | -20  | 20  | deg   |
    | 1   | pitch-rate perturbation ``d_q``                | -20  | 20  | deg/s |
    | 2   | progress along the episode ``k / n_steps``     | 0    | 1   | -     |
    | 3   | Mach number of the nominal                     | 0    | 30  | -     |
    | 4   | dynamic pressure of the nominal                | 0    | 20  | kPa   |

    Rows 0-1 are the measured state (the true state plus sensor noise, if any) and are
    clipped to the divergence limits (``limits``; the state at termination is beyond them and
    is in ``info["state"]``). Rows 3-4 are the scheduling variables at the current time; their
    upper bounds rise to a profile's maximum (rounded up) if it exceeds 30 or 20 kPa.

    ## Rewards

    Minus the quadratic cost of the step, with ``x = [d_alpha, d_q]`` (rad, rad/s) the true
    state after the step and ``u = delta_e`` (rad) the deflection applied during it:

    .. math::

        r_k = -\left(x_{k+1}^T Q\, x_{k+1} + u_k^T R\, u_k\right) dt,

    with, by default, ``Q = diag(1/(1 deg)^2, 1/(1 deg/s)^2)`` and ``R = 1/(5 deg)^2``
    (:data:`DEFAULT_Q`, :data:`DEFAULT_R`; Bryson's rule, see the module notes).
    ``info["cost_state"] = x'Qx`` and ``info["cost_control"] = u'Ru`` are the unscaled terms.

    ## Starting State

    The episode starts at the first time the nominal's dynamic pressure reaches
    ``start_dynamic_pressure`` (default 20 lbf/ft^2 = 957.6 Pa, ``t = 220.8 s`` on the
    Shuttle entry), with ``d_alpha ~ U(-1, 1) deg`` and ``d_q ~ U(-0.5, 0.5) deg/s``
    (``initial_bounds``), unless ``reset(options={"initial_state": (d_alpha, d_q)})`` sets it
    (rad, rad/s). Earlier, above 76 km, the elevons have almost no authority (``M_delta`` is
    below 1e-3 /s^2 at 100 km): a pitch-rate upset of 0.5 deg/s there drifts past 20 deg
    whatever the policy does.

    With ``randomize`` the scale factors of :mod:`hypergym.envs.randomization` (density,
    ``C_L_alpha``, ``C_m_alpha``, ``C_m_q``, ``C_m_delta_e``, ``I_y``) are drawn at every reset
    from ``np_random``; ``reset(options={"C_m_q_scale": 2.0, ...})`` sets them for one
    episode. An unknown option key or an out-of-range value raises :class:`ValueError`.

    ## Episode End

    1. Termination: ``|d_alpha| > 20 deg`` or ``|d_q| > 20 deg/s`` (true state; ``limits``).
    2. Truncation: the end of the profile, through ``max_episode_steps`` of the registration
       (11,100 steps at the default ``dt`` and start). The environment itself never steps past
       the end of the profile: a step after the last one raises :class:`RuntimeError`. If
       ``dt``, ``profile`` or ``start_dynamic_pressure`` are changed, pass the matching
       ``max_episode_steps`` (``env.unwrapped.n_steps``) to ``gym.make``, or the registered
       limit would let the episode run into that error (the error message says which value).
       An episode started later (``window``, or the ``start`` option) is truncated by the
       environment itself at its end. A step after a termination raises :class:`RuntimeError`
       as well.

    ## Arguments

    >>> import gymnasium as gym
    >>> import hypergym
    >>> env = gym.make("hypergym/ReentryPitch-v0")
    >>> env
    <TimeLimit<OrderEnforcing<PassiveEnvChecker<ReentryPitchEnv<hypergym/ReentryPitch-v0>>>>>
    >>> env.unwrapped.n_steps
    11100

    * ``profile`` (EntryProfile): the nominal; default ``shuttle_entry()`` (computed once).
    * ``dt`` (float): control step (s), default 0.1.
    * ``start_dynamic_pressure`` (float): episode start (Pa), default 957.6; 0 starts at the
      profile's beginning.
    * ``turbulence`` (None, "light", "moderate", "severe"): Dryden gusts
      (:mod:`hypergym.envs.gusts`); MIL-F-8785C gives zero intensity for light and moderate
      turbulence above 65,000 ft, so only "severe" is non-zero on the Shuttle entry.
    * ``randomize`` (bool or dict): ``True`` draws every scale factor over its documented
      range, a dict ``{"C_m_q_scale": (0.5, 2.0), ...}`` draws the given ones.
    * ``sensor_noise`` (None, float or pair): standard deviations of white measurement noise on
      ``d_alpha`` (rad) and ``d_q`` (rad/s), drawn every step.
    * ``fidelity`` ("linear" or "nonlinear"): the LTV model or the nonlinear planar equations
      (no randomisation in the nonlinear mode).
    * ``initial_bounds`` (pair): half-widths of the uniform initial state (rad, rad/s).
    * ``Q`` (2x2), ``R`` (1x1): cost weights (or their diagonals), default as above.
    * ``limits`` (pair): divergence limits (rad, rad/s), default 20 deg and 20 deg/s.
    * ``window`` (None or ``(start_min, start_max, duration)``, s): a task window. Each
      episode starts at a time drawn uniformly in ``[start_min, start_max]`` after the default
      start, from the usual initial dispersion, and is truncated (not terminated) after
      ``duration`` s or at the end of the profile; ``reset(options={"start": s})`` fixes the
      start (s after the default start) with or without a window. The progress row of the
      observation stays the progress along the whole profile. Default None: the whole profile.
    * ``render_mode`` (None, "rgb_array", "human").

    Unknown keyword arguments raise :class:`TypeError` naming them; a bad value raises
    :class:`ValueError` naming it. The make-kwargs and their defaults are the fields of
    :class:`ReentryPitchParams`.

    ## Training and Evaluation Tasks

    The benchmark (``controllers.rl``, ``benchmarks/rl_protocol.py``) trains on task windows
    and evaluates on the whole profile. Training: ``window=(0, 1080, 30)``, 300-step episodes
    starting anywhere along the entry, clean and disturbed, so that a budget of a few hundred
    thousand steps holds thousands of upsets over the whole schedule (a full episode is 11,100
    steps, nearly all of them spent holding an already regulated state). Evaluation: the full
    profile with no window, exactly as ``hypergym compare`` flies it, scored as cost over the
    TV-LQR optimum's cost on the same seed. The clean cost is dominated by any action
    commanded at zero error, which the benchmark's policies remove by construction.

    ## Version History

    * v0: Initial version.
    """

    params_type = ReentryPitchParams
    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}  # noqa: RUF012


class ReentryPitchVectorEnv(LTVVectorEnv):
    """Native vector env of ``hypergym/ReentryPitch-v0``: ``num_envs`` re-entry pitch envs.

    Every make-kwarg and convention is that of the scalar env; seeding, autoreset and the
    action rule are those of :class:`~hypergym.envs.ltv_vector.LTVVectorEnv`.
    ``max_episode_steps`` defaults to the steps to the end of the profile (the registered
    limit).

    Examples
    --------
    >>> import gymnasium as gym
    >>> import hypergym
    >>> envs = gym.make_vec("hypergym/ReentryPitch-v0", num_envs=4,
    ...                     vectorization_mode="vector_entry_point")
    >>> obs, info = envs.reset(seed=0)
    >>> obs.shape
    (4, 5)
    """

    params_type = ReentryPitchParams
    default_max_episode_steps = True
