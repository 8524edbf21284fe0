r"""``hypergym/ReentryLateral-v0`` and ``hypergym/Reentry-v0``: the generic vehicle's entry.

The lateral-directional loop, and the coupled longitudinal and lateral loops, along the generic
vehicle's entry. The environments are the minor-circle loops' machinery
(:mod:`hypergym.envs.minor_circle`: the same parts of the 6-DoF linearisation, scale factors,
Dryden channels, weights and limits) on an entry (:class:`~hypergym.models.entry_plant.EntryPlant`
about :func:`~hypergym.models.entry_plant.generic_entry_nominal`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from hypergym.envs.ltv_env import LTVEnv
from hypergym.envs.ltv_vector import LTVVectorEnv
from hypergym.envs.minor_circle import LOOP_WEIGHTS, free_limits, rigid_body_fidelity
from hypergym.envs.randomization import MC_SCALE_RANGES, parse_randomize
from hypergym.envs.spec import EnvParams, EnvSpec, ceil_bound, positive_dt
from hypergym.envs.validate import choice
from hypergym.models.discretize import EpisodeGrid
from hypergym.models.entry_plant import EntryNominal, entry_plant, generic_entry_nominal

__all__ = ["DEFAULT_DT", "ReentryEnv", "ReentryLateralEnv", "ReentryLateralParams",
           "ReentryLateralVectorEnv", "ReentryVectorEnv"]

DEG = math.pi / 180.0
DEFAULT_DT = 0.1
"""Default control step (s): 43 steps per period of the fastest Dutch roll (1.46 rad/s)."""


@dataclass(frozen=True)
class ReentryLateralParams(EnvParams):
    """The make-kwargs of ``hypergym/ReentryLateral-v0`` and ``Reentry-v0``, with defaults.

    See :class:`ReentryLateralEnv`, ``## Arguments``; :meth:`spec` validates them. ``loop``
    is set by the class: ``"lat"``, or ``"coupled"`` for :class:`ReentryEnv`.
    """

    family = "ReentryLateral-v0"

    dt: float = DEFAULT_DT
    profile: EntryNominal | None = None
    loop: str = "lat"
    fidelity: str = "linear"

    def spec(self) -> EnvSpec:
        """The validated :class:`~hypergym.envs.spec.EnvSpec`.

        Raises
        ------
        ValueError
            For any out-of-range or malformed value (the message names it).
        """
        if self.profile is None:
            nominal = generic_entry_nominal()
        elif isinstance(self.profile, EntryNominal):
            nominal = self.profile
        else:
            raise ValueError(f"profile must be an EntryNominal, got {type(self.profile).__name__}")
        loop = choice("loop", self.loop, ("lat", "coupled"))
        draws = parse_randomize(self.randomize, MC_SCALE_RANGES)
        fidelity = rigid_body_fidelity(self.fidelity, draws, self.turbulence)
        if fidelity == "nonlinear" and nominal.time_compression != 1.0:
            raise ValueError(f"fidelity='nonlinear' needs a real flight; this nominal is "
                             f"time-compressed by {nominal.time_compression:g}")
        lw = LOOP_WEIGHTS[loop]
        dt = positive_dt(self.dt)
        grid = EpisodeGrid.span(float(nominal.t[0]), float(nominal.t[-1]), dt)
        plant = entry_plant(nominal, loop, grid)
        lims = nominal.vehicle.limits
        surf_max = {1: lims.delta_e, 2: lims.delta_a, 3: lims.delta_r}
        u_max = np.array([float(np.max(np.abs(surf_max[i]))) for i in plant.input_columns])
        n, m = len(lw["angle"]), len(u_max)
        common = self.common(n=n, m=m, horizon=grid.n_steps * dt, limits=lw["limits"],
                             initial_bounds=lw["init"],
                             Q=np.diag(1.0 / np.asarray(lw["q_scale"]) ** 2),
                             R=np.diag(1.0 / np.full(m, 5 * DEG) ** 2))
        lim = common["limits"]
        to_obs = np.array([1.0 / DEG if a else 1.0 for a in lw["angle"]])
        sched = plant.schedule
        high = np.concatenate([lim * to_obs, [1.0, ceil_bound(10.0, sched[:, 0]), 180.0,
                                              ceil_bound(10.0, sched[:, 2])]])
        low = np.concatenate([-lim * to_obs, [0.0, 0.0, -180.0, 0.0]])
        names = (*(s.name for s in plant.states), "progress", "mach", "bank_deg",
                 "dynamic_pressure_kPa")
        return EnvSpec(
            name="ReentryLateral-v0" if loop == "lat" else "Reentry-v0", plant=plant,
            obs_names=names, to_obs=to_obs,
            obs_low=low.astype(np.float32), obs_high=high.astype(np.float32), u_max=u_max,
            scale_ranges=dict(MC_SCALE_RANGES), draws=draws, gust_update_interval=1.0,
            fidelity=fidelity, signals_end=True, free_limits=free_limits(fidelity), **common)


class ReentryLateralEnv(LTVEnv):
    r"""Hold the generic vehicle's sideslip, roll and yaw on its nominal along an entry.

    ## Description

    The generic delta-wing vehicle (:func:`hypergym.vehicles.generic_hypersonic_vehicle`)
    flies its own entry (:func:`hypergym.trajectories.generic_entry`: 400,000 ft and 7 km/s
    to Mach 5, quasi-equilibrium glide with bank reversals at 5,000 and 3,000 m/s), lifted to
    the 6-DoF model (:func:`hypergym.models.entry_6dof.entry_nominal`). Along it the Dutch
    roll runs from 0.27 to 1.46 rad/s with a damping ratio of at most 0.044, and the
    roll/spiral pair turns between real roots and a slow oscillation seven times
    (``scripts/generic_entry_lateral.py``). The agent commands aileron and rudder from the
    nominal's to hold the lateral perturbations small against an initial upset, Dryden
    turbulence, sensor noise and, optionally, randomised aerodynamics and inertia. The
    dynamics are the lateral block of the 6-DoF linearisation about the nominal
    (:class:`~hypergym.models.entry_plant.EntryPlant`), ``x' = A(t) x + B(t) u + E(t) w``,
    advanced by the exact zero-order hold; the bank history, reversals included, is part of
    ``A(t)``. The native vector env :class:`ReentryLateralVectorEnv` reproduces ``N`` such envs
    bit for bit.

    ## Action Space

    ``Box(-1, 1, (2,), float32)``: aileron and rudder changes from the nominal as fractions of
    15 and 20 deg (right aileron trailing edge down, rudder trailing edge left positive, as in
    the panel model). Values outside ``[-1, 1]`` are clipped; a NaN or infinite action raises
    :class:`ValueError`.

    ## Observation Space

    ``Box(low, high, (8,), float32)``: ``d_beta`` (deg), ``dp``, ``dr`` (inertial body rates,
    deg/s), ``d_phi`` (roll Euler angle from north-east-down, deg), measured (true state plus
    sensor noise, clipped to the limits); then the progress ``k / n_steps``, the Mach number,
    the nominal bank (deg) and the dynamic pressure (kPa) at the current time.

    ## Rewards

    ``r_k = -(x_{k+1}^T Q x_{k+1} + u_k^T R u_k) dt`` (SI), with the minor-circle lateral
    loop's Bryson weights (1 deg, 2 deg/s, 1 deg/s, 2 deg; 5 deg of each surface).

    ## Starting State

    The nominal starts where the dynamic pressure reaches 10 lb/ft^2 (t = 157 s, Mach 24.9):
    before it the surfaces cannot fly the bank history and an orbiter rolls with its reaction
    jets, which are not modelled (:data:`hypergym.models.entry_6dof.Q_MIN`). Each state is uniform
    within ``initial_bounds`` (1 deg, 1 deg/s, 0.5 deg/s, 1 deg), unless
    ``reset(options={"initial_state": x0})`` sets it (SI). ``randomize`` draws the scale
    factors of :data:`~hypergym.models.minor_circle_plant.MC_SCALE_KEYS` at every reset.

    ## Episode End

    Termination: a true state beyond ``limits`` (20 deg, 40 deg/s, 20 deg/s, 45 deg).
    Truncation: the end of the entry at Mach 5 (14,374 steps of 0.1 s), signalled by the
    environment itself; a step after either raises :class:`RuntimeError`.

    ## Arguments

    ``dt`` (s, default 0.1), ``profile`` (an :class:`~hypergym.models.entry_6dof.EntryNominal`,
    default the generic entry's), and, as for every hypergym env, ``turbulence``,
    ``randomize``, ``sensor_noise``, ``initial_bounds``, ``limits``, ``Q``, ``R``, ``window``,
    ``fidelity`` and ``render_mode`` (see :class:`~hypergym.envs.minor_circle.MinorCircleEnv`;
    ``fidelity="nonlinear"`` flies the 6-DoF about the entry nominal). Unknown
    keyword arguments raise :class:`TypeError`, bad values :class:`ValueError`, naming them.

    >>> import gymnasium as gym
    >>> import hypergym
    >>> env = gym.make("hypergym/ReentryLateral-v0")
    >>> env.action_space.shape, env.observation_space.shape, env.unwrapped.n_steps
    ((2,), (8,), 14374)

    ## Version History

    * v0: Initial version.
    """

    params_type = ReentryLateralParams
    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}  # noqa: RUF012

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(loop="lat", **kwargs)


class ReentryEnv(ReentryLateralEnv):
    """``hypergym/Reentry-v0``: the coupled longitudinal and lateral loops of the entry.

    States ``[du (m/s), d_alpha, dq, d_theta, d_beta, dp, dr, d_phi]`` with their coupling
    (the bank couples the pitch and yaw kinematics), actions elevon, aileron and rudder
    (fractions of 30, 15 and 20 deg), the minor-circle coupled loop's weights and limits.
    Every other argument and convention is that of :class:`ReentryLateralEnv`.

    >>> import gymnasium as gym
    >>> import hypergym
    >>> env = gym.make("hypergym/Reentry-v0")
    >>> env.action_space.shape, env.observation_space.shape
    ((3,), (12,))
    """

    def __init__(self, **kwargs: Any) -> None:
        # past ReentryLateralEnv's __init__, which fixes the lateral loop
        LTVEnv.__init__(self, loop="coupled", **kwargs)


class ReentryLateralVectorEnv(LTVVectorEnv):
    """Native vector env of ``hypergym/ReentryLateral-v0``: ``num_envs`` :class:`ReentryLateralEnv`.

    Every make-kwarg and convention is that of the scalar env; seeding, autoreset and the
    action rule are those of :class:`~hypergym.envs.ltv_vector.LTVVectorEnv`.
    """

    params_type = ReentryLateralParams
    metadata = {"render_modes": ["rgb_array"], "render_fps": 10,  # noqa: RUF012
                "autoreset_mode": LTVVectorEnv.metadata["autoreset_mode"]}

    def __init__(self, num_envs: int = 1, **kwargs: Any) -> None:
        super().__init__(num_envs, loop="lat", **kwargs)


class ReentryVectorEnv(LTVVectorEnv):
    """Native vector env of ``hypergym/Reentry-v0``: ``num_envs`` :class:`ReentryEnv`."""

    params_type = ReentryLateralParams
    metadata = ReentryLateralVectorEnv.metadata

    def __init__(self, num_envs: int = 1, **kwargs: Any) -> None:
        super().__init__(num_envs, loop="coupled", **kwargs)
