"""``hypergym/MinorCircle*-v0``: hold a hypersonic vehicle on an accelerating minor circle."""

from __future__ import annotations

import math
from functools import lru_cache
from typing import TYPE_CHECKING, Any, cast

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from hypergym.envs.ltv_core import LazyTransitions, quadratic_rows, step_rows
from hypergym.envs.minor_circle_config import (
    MC_SCALE_KEYS,
    MinorCircleEnvConfig,
    make_config,
    parse_options,
)
from hypergym.envs.noise import NormalStream
from hypergym.envs.randomization import draw_scales

if TYPE_CHECKING:
    from hypergym.envs.gusts import BatchedGusts
    from hypergym.trajectories.minor_circle import MinorCircleProfile

__all__ = [
    "GUST_UPDATE_INTERVAL",
    "MinorCircleEnv",
    "MinorCircleLateralEnv",
    "MinorCircleLongitudinalEnv",
    "check_actions",
    "loop_gusts",
    "loop_model",
    "loop_transitions",
    "observe",
]

FloatArray = NDArray[np.float64]
_RAD2DEG = 180.0 / math.pi
_NOMINAL = (1.0,) * len(MC_SCALE_KEYS)
GUST_UPDATE_INTERVAL = 1.0
"""Interval between updates of the gusts' flight condition (s)."""


def check_actions(action: Any, n: int) -> FloatArray:
    """Return a single-env action of ``n`` values as float64, clipped to ``[-1, 1]``.

    Raises
    ------
    ValueError
        If the action does not hold exactly ``n`` numbers, or any is NaN or infinite.
    """
    try:
        a = np.asarray(action, dtype=np.float64).reshape(n)
    except (TypeError, ValueError):
        raise ValueError(f"action must hold exactly {n} number(s), got {action!r}") from None
    if not np.isfinite(a).all():
        raise ValueError(f"action {action!r} is not finite: NaN or inf is not a valid command")
    # ufuncs rather than np.clip: the same values, without np.clip's dispatch overhead
    return np.minimum(np.maximum(a, -1.0), 1.0)


@lru_cache(maxsize=8)
def _parts(profile: MinorCircleProfile) -> Any:
    from hypergym.models.minor_circle_parts import minor_circle_parts

    return minor_circle_parts(profile)


def loop_model(config: MinorCircleEnvConfig, scales: tuple[float, ...] = _NOMINAL,
               t: FloatArray | None = None) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The loop's continuous model at times ``t`` (default: the step midpoints).

    Parameters
    ----------
    config : MinorCircleEnvConfig
        The environment's configuration.
    scales : tuple of float
        Scale factors in the order of :data:`~hypergym.envs.minor_circle_config.MC_SCALE_KEYS`.
    t : ndarray, optional
        Times (s).

    Returns
    -------
    A : ndarray, shape (len(t), n, n)
        State matrices (1/s).
    B : ndarray, shape (len(t), n, m_u)
        Input matrices of the action's inputs, in action order (SI).
    E : ndarray, shape (len(t), n, 6)
        Gust matrices of ``[u_g, v_g, w_g (m/s), p_g, q_g, r_g (rad/s)]``.
    """
    if t is None:
        t = config.profile.t[0] + config.dt * (np.arange(config.n_steps) + 0.5)
    factors = {key.removesuffix("_scale"): v for key, v in zip(MC_SCALE_KEYS, scales,
                                                                strict=True)}
    A, B, E = _parts(config.profile).system(t, "full", **factors)
    rows = np.asarray(config.loop.rows)
    return (A[:, rows][:, :, rows], B[:, rows][:, :, list(config.inputs)], E[:, rows])


def _transitions(config: MinorCircleEnvConfig, scales: tuple[float, ...], with_gusts: bool,
                 cache: bool = True) -> LazyTransitions:
    gusts = list(config.loop.gusts)

    def model(t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray | None]:
        A, B, E = loop_model(config, scales, t)
        return A, B, (E[:, :, gusts] if with_gusts else None)

    return LazyTransitions(model, float(config.profile.t[0]), config.dt, config.n_steps,
                           cache=cache)


@lru_cache(maxsize=32)
def _nominal_transitions(config: MinorCircleEnvConfig, with_gusts: bool) -> LazyTransitions:
    # shared by every environment of this configuration in the process
    return _transitions(config, _NOMINAL, with_gusts)


def loop_transitions(config: MinorCircleEnvConfig, scales: tuple[float, ...] = _NOMINAL, *,
                     with_gusts: bool, cache: bool = True) -> LazyTransitions:
    """The loop's discrete transitions for scale factors ``scales``, discretised lazily.

    Parameters
    ----------
    config : MinorCircleEnvConfig
        The environment's configuration.
    scales : tuple of float
        Scale factors in the order of :data:`~hypergym.envs.minor_circle_config.MC_SCALE_KEYS`.
    with_gusts : bool
        Append the loop's gust columns to ``Gamma`` (turbulence on).
    cache : bool
        Keep the computed chunks (:class:`~hypergym.envs.ltv_core.LazyTransitions`); ignored
        for the nominal scales, whose transitions are cached and shared by every environment
        of the configuration in the process.
    """
    if scales == _NOMINAL:
        return _nominal_transitions(config, with_gusts)
    return _transitions(config, scales, with_gusts, cache)


def loop_gusts(config: MinorCircleEnvConfig, n_envs: int) -> BatchedGusts | None:
    """Dryden gusts of ``n_envs`` environments of ``config`` (None without turbulence).

    The flight condition is updated every :data:`GUST_UPDATE_INTERVAL`; the products are
    row by row (``rowwise``), so that one environment's gusts do not depend on ``n_envs``.
    """
    if config.turbulence is None:
        return None
    from hypergym.envs.gusts import BatchedGusts
    from hypergym.envs.gusts_minor_circle import minor_circle_gust_tables

    # the speed grows sevenfold along the program: the flight condition of the gusts is
    # updated every second (3.5 % of speed at eps = 1e-3)
    tables = minor_circle_gust_tables(
        config.profile, (float(config.profile.t[0]), config.dt, config.n_steps),
        config.turbulence, update_interval=GUST_UPDATE_INTERVAL)
    return BatchedGusts(tables, n_envs, rowwise=True)


def observe(config: MinorCircleEnvConfig, x: FloatArray, k: int | NDArray[np.intp],
            noise: FloatArray | None = None) -> NDArray[np.float32]:
    """Observations of states ``x`` at steps ``k`` (see ``## Observation Space``).

    Parameters
    ----------
    config : MinorCircleEnvConfig
        The environment's configuration.
    x : ndarray, shape (n,) or (N, n)
        True state perturbations (SI).
    k : int or ndarray of int, shape (N,)
        Steps (0 at the start of the program).
    noise : ndarray, shape of ``x``, optional
        Standard-normal draws, scaled by ``config.sensor_noise`` (SI) and added to ``x``.

    Returns
    -------
    ndarray of float32, shape (n + 4,) or (N, n + 4)
        The measured states (deg, deg/s, m/s), clipped to the observation bounds, and the
        scheduling variables of step ``k``.
    """
    if noise is not None and config.sensor_noise is not None:
        x = x + config.sensor_noise * noise
    rows = config.schedule_rows
    obs = rows[k] if isinstance(k, np.ndarray) else rows[k].copy()
    high = config.obs_high_states
    obs[..., :config.loop.n] = np.minimum(np.maximum(x * config.to_obs, -high), high)
    return obs


class MinorCircleEnv(gym.Env[NDArray[np.float32], NDArray[np.float32]]):
    r"""Hold a hypersonic vehicle on its nominal along an accelerating minor circle.

    ## Description

    The generic hypersonic vehicle of :func:`hypergym.vehicles.generic_hypersonic_vehicle`
    flies a circle of normalised radius ``r_bar`` at constant altitude (33 km by default)
    while the speed ratio ``s = V / v_c`` rises from 0.2 to 1.4 on the program
    ``s = a_0 + a_1 eps t*`` of :func:`hypergym.trajectories.minor_circle_profile`. Along it
    the short-period and Dutch-roll frequencies grow about sevenfold and the phugoid and
    roll/spiral modes pass through turning points, where a complex pair becomes two real
    roots (:mod:`controllers.gms.turning_points` finds them). The agent commands the control
    surfaces (and, optionally, the thrust) from their trim to hold the perturbations from the
    nominal small, against an initial upset, Dryden turbulence, sensor noise and, optionally,
    randomised aerodynamics and inertia.

    The dynamics are the loop's block of the LTV model of
    :mod:`hypergym.models.minor_circle` (the 6-DoF model linearised about the trimmed
    nominal), ``x' = A(t) x + B(t) u + E(t) w``, advanced by the exact zero-order hold of
    :mod:`hypergym.envs.ltv_core` over each control step ``dt``, stepped by its batched core
    (:func:`~hypergym.envs.ltv_core.step_rows`) with one environment; the native vector env
    :class:`~hypergym.envs.minor_circle_vector.MinorCircleVectorEnv`
    (``gym.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")``) steps ``N`` of
    them with the same core and reproduces ``N`` such envs bit for bit.

    Three loops are registered:

    * ``hypergym/MinorCircleLongitudinal-v0`` (:class:`MinorCircleLongitudinalEnv`):
      ``x = [du (m/s), d_alpha, dq, d_theta]``, elevon (and thrust with ``thrust=True``);
    * ``hypergym/MinorCircleLateral-v0`` (:class:`MinorCircleLateralEnv`):
      ``x = [d_beta, dp, dr, d_phi]``, aileron and rudder;
    * ``hypergym/MinorCircle-v0`` (this class with ``loop="coupled"``): the eight states with
      their coupling (on banked circles the attitude kinematics couple the loops strongly,
      see :meth:`hypergym.models.minor_circle.MinorCircleLTV.coupling`), elevon, aileron,
      rudder (and thrust).

    ## Action Space

    ``Box(-1, 1, (m,), float32)``: each input's change from trim as a fraction of its limit,
    in the order (thrust,) elevon, aileron, rudder: 30 deg of elevon, 15 deg of aileron,
    20 deg of rudder and 1 weight of thrust
    (:data:`~hypergym.envs.minor_circle_config.THRUST_PER_ACTION`). Values outside
    ``[-1, 1]`` are clipped to it; a NaN or infinite action raises :class:`ValueError`.

    ## Observation Space

    ``Box(low, high, (n + 4,), float32)``: the ``n`` measured state perturbations (angles in
    deg, rates in deg/s, speed in m/s; the true state plus sensor noise, clipped to the
    divergence limits), then four scheduling variables of the nominal at the current time:

    | Num   | Observation                                | Min  | Max | Unit |
    |-------|--------------------------------------------|------|-----|------|
    | n     | progress along the episode ``k / n_steps`` | 0    | 1   | -    |
    | n + 1 | speed ratio ``s``                          | 0    | 2   | -    |
    | n + 2 | nominal bank angle                         | -180 | 180 | deg  |
    | n + 3 | dynamic pressure                           | 0    | 100 | kPa  |

    The bank angle identifies the circle (0 on the great circle; 4 deg at the start on
    ``r_bar = 0.5`` and 22 deg on ``r_bar = 0.1``, both passing 90 deg late in the program), so
    one policy can be trained across circles.

    ## Rewards

    Minus the quadratic cost of the step, with ``x`` (SI) the true state after the step and
    ``u`` (rad, N) the inputs applied during it:

    .. math::

        r_k = -\left(x_{k+1}^T Q\, x_{k+1} + u_k^T R\, u_k\right) dt,

    with Bryson weights by default (:mod:`hypergym.envs.minor_circle_config`).
    ``info["cost_state"]`` and ``info["cost_control"]`` are the unscaled terms.

    ## Starting State

    The start of the speed program (``s = 0.2``), with each state uniform within
    ``initial_bounds`` (default 2 m/s, 1 deg, 0.5 deg/s, 0.5 deg longitudinally; 1 deg,
    1 deg/s, 0.5 deg/s, 1 deg laterally), unless ``reset(options={"initial_state": x0})``
    sets it (SI). With ``randomize`` the scale factors
    :data:`~hypergym.envs.minor_circle_config.MC_SCALE_KEYS` (density, aerodynamic force and
    moment coefficients, inertia, control effectiveness) are drawn log-uniformly at every
    reset from ``np_random``; ``reset(options={"moment_scale": 0.9, ...})`` sets them for one
    episode. The nominal is held (it is not re-trimmed for the drawn parameters), as in the
    re-entry environment. An unknown option key or an out-of-range value raises
    :class:`ValueError`.

    ## Episode End

    1. Termination: a state beyond its divergence limit (true state; ``limits``, by default
       200 m/s, 20 deg, 20 deg/s, 30 deg longitudinally and 20 deg, 40 deg/s, 20 deg/s,
       45 deg laterally).
    2. Truncation: the end of the speed program (``s = 1.4``), signalled by the environment
       itself (``truncated=True``): the nominal, and so the model, ends there, and its length
       depends on ``eps`` and ``dt`` (``env.unwrapped.n_steps``), so the registrations carry
       no ``max_episode_steps``. A step after it raises :class:`RuntimeError`.

    ## Arguments

    >>> import gymnasium as gym
    >>> import hypergym
    >>> env = gym.make("hypergym/MinorCircleLateral-v0", r_bar=0.5, eps=1e-3)
    >>> env.unwrapped.n_steps
    1127
    >>> env.action_space.shape, env.observation_space.shape
    ((2,), (8,))

    * ``r_bar`` (float): normalised circle radius in (0, 1], default 0.5; 1 is the great
      circle. Any value with a trim along the whole program works.
    * ``eps`` (float): speed of the speed program, default 1e-3 (56 s at 33 km); 1e-4 is the
      source's program (564 s), 1e-2 lasts 5.6 s.
    * ``altitude`` (float or None): flight altitude (m), default that of
      :func:`~hypergym.trajectories.minor_circle_profile` (33 km).
    * ``profile`` (MinorCircleProfile): a prebuilt nominal (overrides the three above).
    * ``dt`` (float): control step (s), default 0.05.
    * ``thrust`` (bool): add the thrust to the actions (longitudinal and coupled loops).
    * ``turbulence`` (None, "light", "moderate", "severe"): Dryden gusts
      (:mod:`hypergym.envs.gusts_minor_circle`); MIL-F-8785C gives zero intensity for light
      and moderate turbulence above 65,000 ft, so at 33 km only "severe" is non-zero.
    * ``randomize`` (bool or dict): ``True`` draws every scale factor over its documented
      range, a dict ``{"moment_scale": (0.9, 1.1), ...}`` draws the given ones.
    * ``sensor_noise`` (None, float or n floats): standard deviations of white measurement
      noise on the states (SI), drawn every step.
    * ``initial_bounds``, ``limits`` (n floats): see above (SI).
    * ``Q`` (n x n), ``R`` (m x m): cost weights (or their diagonals).
    * ``render_mode`` (None, "rgb_array", "human").

    Unknown keyword arguments raise :class:`TypeError` naming them.

    ## Version History

    * v0: Initial version.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 20}  # noqa: RUF012

    def __init__(self, *, loop: str = "coupled", r_bar: float = 0.5, eps: float = 1e-3,
                 altitude: float | None = None, profile: MinorCircleProfile | None = None,
                 dt: float = 0.05, thrust: bool = False, turbulence: str | None = None,
                 randomize: bool | dict[str, Any] = False, sensor_noise: Any = None,
                 initial_bounds: Any = None, Q: Any = None, R: Any = None,
                 limits: Any = None, render_mode: str | None = None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of "
                             f"{self.metadata['render_modes']}, got {render_mode!r}")
        cfg = make_config(loop, r_bar=r_bar, eps=eps, altitude=altitude, profile=profile,
                          dt=dt, thrust=thrust, turbulence=turbulence, randomize=randomize,
                          sensor_noise=sensor_noise, initial_bounds=initial_bounds, Q=Q, R=R,
                          limits=limits)
        self.config: MinorCircleEnvConfig = cfg
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": 1.0 / cfg.dt}
        self.observation_space = cast("gym.Space[NDArray[np.float32]]", cfg.observation_space())
        self.action_space = cast("gym.Space[NDArray[np.float32]]", cfg.action_space())
        self._gusts = loop_gusts(cfg, 1)
        self._with_gusts = self._gusts is not None
        self.scales: tuple[float, ...] = _NOMINAL
        self._trans = loop_transitions(cfg, with_gusts=self._with_gusts)
        n, m = cfg.loop.n, len(cfg.inputs)
        # z = [x; u; w], the state, held inputs and gusts of a step: x' = [Phi, Gamma] z
        self._z = np.zeros(n + m + (len(cfg.loop.gusts) if self._with_gusts else 0))
        self._gust_cols = np.asarray(cfg.loop.gusts)
        self._x = np.zeros(n)
        self._k = 0
        self._needs_reset = True
        self._sensor = NormalStream((n,))
        self._history: list[tuple[float, FloatArray, FloatArray]] = []
        self._renderer: Any = None
        self._surface0 = len(cfg.inputs) - len(cfg.loop.surfaces)  # first surface (rendered)

    # ------------------------------------------------------------------------- properties
    @property
    def n_steps(self) -> int:
        """Control steps from the start to the end of the speed program."""
        return self.config.n_steps

    @property
    def state(self) -> FloatArray:
        """True state perturbations (SI, the loop's order)."""
        return self._x.copy()

    @property
    def time(self) -> float:
        """Current time along the profile (s)."""
        return float(self.config.profile.t[0]) + self._k * self.config.dt

    def transitions(self) -> tuple[FloatArray, FloatArray]:
        """Discrete model of the current episode: ``Phi (n_steps, n, n)``, ``Gamma``.

        ``x_{k+1} = Phi_k x_k + Gamma_k [u; w]_k`` with ``u`` the inputs in action order (SI:
        N, rad) and ``w`` the loop's gusts (if turbulence is on), for the current episode's
        scale factors.
        """
        tab = self._trans.table()
        return tab.Phi, tab.Gamma

    # ------------------------------------------------------------------------------- API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Start an episode (see ``## Starting State``)."""
        super().reset(seed=seed)
        cfg = self.config
        fixed, x0 = parse_options(cfg, options)
        scales = draw_scales(cfg.draws, self.np_random, fixed, keys=MC_SCALE_KEYS)
        if scales != self.scales:
            self._trans = loop_transitions(cfg, scales, with_gusts=self._with_gusts)
            self.scales = scales
        if x0 is None:
            b = cfg.initial_bounds
            x0 = self.np_random.uniform(-b, b)
        self._x = np.array(x0, dtype=np.float64)
        self._k = 0
        self._needs_reset = False
        if self._gusts is not None:
            self._gusts.noise.clear()
            self._gusts.reset(slice(None), self.np_random)
        self._sensor.clear()
        if self.render_mode is not None:
            self._history = [(float(cfg.profile.t[0]), self._x.copy(),
                              np.full(len(cfg.inputs), np.nan))]
        info = {"state": self._x.copy(), "t": float(cfg.profile.t[0]),
                "scales": dict(zip(MC_SCALE_KEYS, self.scales, strict=True))}
        obs = self._observe(0)
        if self.render_mode == "human":
            self.render()
        return obs, info

    def step(self, action: NDArray[np.float32]
             ) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """Apply one command for ``dt`` (see the class docstring)."""
        k = self._k
        cfg = self.config
        if self._needs_reset:
            raise RuntimeError("call reset() before step()")
        if k >= cfg.n_steps:
            raise RuntimeError(f"the episode has reached the end of the speed program "
                               f"(t={self.time:.6g} s, {k} steps of dt={cfg.dt} s); call reset()")
        u = check_actions(action, len(cfg.inputs)) * cfg.u_max
        z = self._z
        n, m = cfg.loop.n, len(cfg.inputs)
        z[:n] = self._x
        z[n:n + m] = u
        if self._gusts is not None:
            z[n + m:] = self._gusts.value(k)[0, self._gust_cols]
            self._gusts.step(k, self.np_random)
        # the batched core with N = 1: bit-identical to the native vector env's sub-envs
        x = self._x = step_rows(self._trans.row(k)[None], z[None])[0]
        self._k = k + 1
        cost_state = float(quadratic_rows(x[None], cfg.Q)[0])
        cost_control = float(quadratic_rows(u[None], cfg.R)[0])
        reward = -(cost_state + cost_control) * cfg.dt
        terminated = not bool((np.abs(x) <= cfg.limits).all())  # False for NaN as well
        truncated = (k + 1 == cfg.n_steps) and not terminated
        t = float(cfg.profile.t[0]) + (k + 1) * cfg.dt
        if self.render_mode is not None:
            self._history.append((t, x.copy(), u.copy()))
            if self.render_mode == "human":
                self.render()
        info = {"cost_state": cost_state, "cost_control": cost_control, "state": x.copy(),
                "t": t, "controls": u}
        return self._observe(k + 1), reward, terminated, truncated, info

    def render(self) -> NDArray[np.uint8] | None:
        """Render the episode so far (``rgb_array``: an ``(H, W, 3)`` uint8 frame)."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode="
                            "'rgb_array' or 'human' to gym.make")
            return None
        from hypergym.envs.render import PitchRenderer

        cfg = self.config
        t0 = float(cfg.profile.t[0])
        if self._renderer is None:
            # the two leading angle-or-rate states of the loop (alpha, q or beta, p) and the
            # first surface
            j = [i for i, a in enumerate(cfg.loop.angle) if a][:2]
            self._render_rows = j
            self._renderer = PitchRenderer(
                (t0, t0 + cfg.n_steps * cfg.dt),
                (float(cfg.obs_high[j[0]]), float(cfg.obs_high[j[1]])),
                float(cfg.u_max[self._surface0] * _RAD2DEG))
        if self.render_mode == "human" and not self._renderer.can_show():
            return None
        j = self._render_rows
        t = np.array([h[0] for h in self._history]) if self._history else np.array([t0])
        xs = (np.array([h[1][j] for h in self._history]) * cfg.to_obs[j] if self._history
              else np.zeros((1, 2)))
        us = np.array([h[2][self._surface0] for h in self._history[1:]]) * _RAD2DEG
        k = min(self._k, cfg.n_steps)
        s, bank = cfg.schedule[k, 1], cfg.schedule[k, 2]
        title = (f"{cfg.loop.name}: t = {t[-1]:.1f} s   s = {s:.2f}   bank {bank:.0f} deg   "
                 f"{cfg.loop.states[j[0]]}, {cfg.loop.states[j[1]]}")
        image: NDArray[np.uint8] = self._renderer.frame(t, xs, us, title)
        if self.render_mode == "human":
            self._renderer.show(image, self.metadata["render_fps"])
            return None
        return image

    def close(self) -> None:
        """Release the renderer."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # -------------------------------------------------------------------------- internals
    def _observe(self, k: int) -> NDArray[np.float32]:
        noise = None if self.config.sensor_noise is None else self._sensor.next(self.np_random)
        return observe(self.config, self._x, k, noise)


class MinorCircleLongitudinalEnv(MinorCircleEnv):
    """``hypergym/MinorCircleLongitudinal-v0``: the longitudinal loop of :class:`MinorCircleEnv`.

    States ``[du (m/s), d_alpha, dq, d_theta]`` (the short period and the phugoid); actions
    ``[elevon]``, or ``[thrust, elevon]`` with ``thrust=True``. Every other argument and
    convention is that of :class:`MinorCircleEnv`.

    >>> import gymnasium as gym
    >>> import hypergym
    >>> env = gym.make("hypergym/MinorCircleLongitudinal-v0", thrust=True)
    >>> env.action_space.shape, env.observation_space.shape
    ((2,), (8,))
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(loop="long", **kwargs)


class MinorCircleLateralEnv(MinorCircleEnv):
    """``hypergym/MinorCircleLateral-v0``: the lateral loop of :class:`MinorCircleEnv`.

    States ``[d_beta, dp, dr, d_phi]`` (the Dutch roll, roll subsidence and spiral, which pass
    through a turning point early in the program); actions ``[aileron, rudder]``. Every other
    argument and convention is that of :class:`MinorCircleEnv`.
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(loop="lat", **kwargs)
