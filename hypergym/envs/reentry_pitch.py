"""``hypergym/ReentryPitch-v0``: elevon control of the pitch perturbations along an entry."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, cast

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from hypergym.envs.config import (
    DEFAULT_DT,
    DEFAULT_INITIAL_BOUNDS,
    DEFAULT_LIMITS,
    DEFAULT_Q,
    DEFAULT_R,
    PITCH_JETS_OFF_QBAR,
    PitchEnvConfig,
    make_config,
    parse_options,
)
from hypergym.envs.core import (
    advance,
    coefficient_parts,
    continuous_matrices,
    transition_rows,
    transition_table,
)
from hypergym.envs.noise import NormalStream
from hypergym.envs.nonlinear import planar_stepper
from hypergym.envs.randomization import NOMINAL_SCALES, SCALE_KEYS, draw_scales
from hypergym.trajectories import EntryProfile

if TYPE_CHECKING:
    from hypergym.envs.gusts import BatchedGusts

__all__ = ["DEFAULT_Q", "DEFAULT_R", "ReentryPitchEnv", "check_action"]

_RAD2DEG = 180.0 / math.pi
_CHUNK = 512


def check_action(action: Any) -> float:
    """Return the normalised elevon command of a single-env action as a float.

    Raises
    ------
    ValueError
        If the action does not hold exactly one value, or that value is NaN or infinite.
    """
    try:
        a = float(np.asarray(action, dtype=np.float64).item())
    except (TypeError, ValueError):
        raise ValueError(f"action must hold exactly one number, got {action!r}") from None
    if not math.isfinite(a):
        raise ValueError(f"action {action!r} is not finite: NaN or inf is not a valid elevon "
                         "command")
    return a


class ReentryPitchEnv(gym.Env[NDArray[np.float32], NDArray[np.float32]]):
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

    advanced by the exact zero-order hold of :mod:`hypergym.envs.core` over each control step
    ``dt`` (no integration error in the oscillation, whatever ``dt``), or, with
    ``fidelity="nonlinear"``, the nonlinear planar equations integrated by RK4
    (:mod:`hypergym.envs.nonlinear`), a model-mismatch test for controllers.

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
    (:data:`DEFAULT_Q`, :data:`DEFAULT_R`; Bryson's rule, see :mod:`hypergym.envs.config`).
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
    * ``render_mode`` (None, "rgb_array", "human").

    Unknown keyword arguments raise :class:`TypeError` naming them.

    ## Version History

    * v0: Initial version.
    """

    # Gymnasium defines ``metadata`` as a plain class-level dict; ``render_fps`` is 1 / dt
    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}  # noqa: RUF012

    def __init__(
        self,
        *,
        profile: EntryProfile | None = None,
        dt: float = DEFAULT_DT,
        start_dynamic_pressure: float = PITCH_JETS_OFF_QBAR,
        turbulence: str | None = None,
        randomize: bool | dict[str, Any] = False,
        sensor_noise: float | tuple[float, float] | None = None,
        fidelity: str = "linear",
        initial_bounds: tuple[float, float] = DEFAULT_INITIAL_BOUNDS,
        Q: Any = None,
        R: Any = None,
        limits: tuple[float, float] = DEFAULT_LIMITS,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of "
                             f"{self.metadata['render_modes']}, got {render_mode!r}")
        cfg = make_config(profile=profile, dt=dt, start_dynamic_pressure=start_dynamic_pressure,
                          turbulence=turbulence, randomize=randomize, sensor_noise=sensor_noise,
                          fidelity=fidelity, initial_bounds=initial_bounds, Q=Q, R=R,
                          limits=limits)
        self.config: PitchEnvConfig = cfg
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": 1.0 / cfg.dt}
        self.observation_space = cast("gym.Space[NDArray[np.float32]]", cfg.observation_space())
        self.action_space = cast("gym.Space[NDArray[np.float32]]", cfg.action_space())
        self.parts = coefficient_parts(cfg.profile, cfg.dt, cfg.t0)
        grid = (cfg.t0, cfg.dt, cfg.n_steps)
        self._gusts: BatchedGusts | None = None
        if cfg.turbulence is not None:  # python-control is imported only when needed
            from hypergym.envs.gusts import BatchedGusts, gust_tables

            self._gusts = BatchedGusts(
                gust_tables(cfg.profile, grid, cfg.turbulence, cfg.profile.vehicle.span), 1)
        self._stepper = planar_stepper(cfg.profile, grid) if cfg.fidelity == "nonlinear" else None
        obs_rows = np.zeros((cfg.n_steps + 1, 5), dtype=np.float32)
        obs_rows[:, 2:] = cfg.schedule
        self._obs_rows = obs_rows
        self._lim = (float(cfg.obs_high[0]), float(cfg.obs_high[1]))
        self._q = (float(cfg.Q[0, 0]), float(2.0 * cfg.Q[0, 1]), float(cfg.Q[1, 1]))
        self._r = float(cfg.R[0, 0])
        self.scales: tuple[float, ...] = NOMINAL_SCALES
        self._rows: list[list[float]] = []
        self._rows_start = 0
        self._k = 0
        self._x = (0.0, 0.0)
        self._planar: NDArray[np.float64] | None = None
        self._sensor = NormalStream((2,))
        self._needs_reset = True
        self._history: list[tuple[float, float, float, float]] = []
        self._renderer: Any = None

    # ------------------------------------------------------------------------- properties
    @property
    def n_steps(self) -> int:
        """Control steps from the episode start to the end of the profile."""
        return self.config.n_steps

    @property
    def state(self) -> NDArray[np.float64]:
        """True state ``[d_alpha (rad), d_q (rad/s)]``."""
        return np.array(self._x)

    @property
    def time(self) -> float:
        """Current time along the profile (s)."""
        return self.config.t0 + self._k * self.config.dt

    def transitions(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Discrete model of the current episode: ``Phi (n, 2, 2)``, ``Gamma (n, 2, 4)``.

        ``x_{k+1} = Phi_k x_k + Gamma_k [delta_e, u_g / V, alpha_g, q_g]_k`` (linear
        fidelity; the scale factors of the current episode).
        """
        tab = transition_table(self.parts, self.scales).T
        return tab[:, :4].reshape(-1, 2, 2).copy(), tab[:, 4:].reshape(-1, 2, 4).copy()

    # ------------------------------------------------------------------------------- API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Start an episode (see ``## Starting State``)."""
        super().reset(seed=seed)
        cfg = self.config
        fixed, x0 = parse_options(cfg, options)
        self.scales = draw_scales(cfg.draws, self.np_random, fixed)
        if x0 is None:
            b = cfg.initial_bounds
            x0 = (float(self.np_random.uniform(-b[0], b[0])),
                  float(self.np_random.uniform(-b[1], b[1])))
        self._x = x0
        self._k = 0
        self._needs_reset = False
        if self._stepper is None:
            self._rows, self._rows_start = [], 0
        else:
            self._planar = self._stepper.initial(np.array([x0[0]]), np.array([x0[1]]))
        if self._gusts is not None:
            self._gusts.noise.clear()
            self._gusts.reset(slice(None), self.np_random)
        self._sensor.clear()
        if self.render_mode is not None:
            self._history = [(cfg.t0, x0[0] * _RAD2DEG, x0[1] * _RAD2DEG, math.nan)]
        obs = self._observe(0)
        info = {"state": np.array(x0), "t": cfg.t0, "scales": dict(zip(SCALE_KEYS, self.scales,
                                                                       strict=True))}
        if self.render_mode == "human":
            self.render()
        return obs, info

    def step(
        self, action: NDArray[np.float32]
    ) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """Apply one elevon command for ``dt`` (see the class docstring)."""
        k = self._k
        if k >= self.config.n_steps or self._needs_reset:
            if self._needs_reset:
                raise RuntimeError("call reset() before step()")
            raise RuntimeError(
                f"the episode has reached the end of the profile (t={self.time:.6g} s, {k} "
                f"steps of dt={self.config.dt} s); call reset(). If a TimeLimit let this step "
                f"through, pass max_episode_steps={k} to gym.make")
        a = check_action(action)
        a = -1.0 if a < -1.0 else (1.0 if a > 1.0 else a)
        u = a * self.config.delta_e_max
        w = self._gust_input(k)
        if self._stepper is None:
            j = k - self._rows_start
            if j >= len(self._rows):
                self._load_rows(k)
                j = 0
            x0, x1 = advance(self._rows[j], self._x[0], self._x[1], u, w)
        else:
            x0, x1 = self._step_nonlinear(k, u, w)
        if self._gusts is not None:
            self._gusts.step(k, self.np_random)
        self._k = k + 1
        self._x = (x0, x1)
        qa, qb, qc = self._q
        cost_state = qa * x0 * x0 + qb * x0 * x1 + qc * x1 * x1
        cost_control = self._r * u * u
        reward = -(cost_state + cost_control) * self.config.dt
        lim = self.config.limits
        terminated = not (abs(x0) <= lim[0] and abs(x1) <= lim[1])
        obs = self._observe(k + 1)
        t = self.config.t0 + (k + 1) * self.config.dt
        if self.render_mode is not None:
            self._history.append((t, x0 * _RAD2DEG, x1 * _RAD2DEG, u * _RAD2DEG))
            if self.render_mode == "human":
                self.render()
        info = {"cost_state": cost_state, "cost_control": cost_control,
                "state": np.array((x0, x1)), "t": t, "delta_e": u}
        return obs, reward, terminated, False, info

    def render(self) -> NDArray[np.uint8] | None:
        """Render the episode so far (``rgb_array``: an ``(H, W, 3)`` uint8 frame)."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode="
                            "'rgb_array' or 'human' to gym.make")
            return None
        from hypergym.envs.render import PitchRenderer

        cfg = self.config
        if self._renderer is None:
            self._renderer = PitchRenderer(
                (cfg.t0, cfg.t0 + cfg.n_steps * cfg.dt), (self._lim[0], self._lim[1]),
                cfg.delta_e_max * _RAD2DEG)
        if self.render_mode == "human" and not self._renderer.can_show():
            return None
        hist = np.array(self._history if self._history else [(cfg.t0, 0.0, 0.0, math.nan)])
        k = min(self._k, cfg.n_steps)
        mach, qbar = cfg.schedule[k, 1], cfg.schedule[k, 2]
        title = f"t = {hist[-1, 0]:.1f} s   Mach {mach:.1f}   q = {qbar:.2f} kPa"
        image: NDArray[np.uint8] = self._renderer.frame(hist[:, 0], hist[:, 1:3], hist[1:, 3],
                                                        title)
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
    def _gust_input(self, k: int) -> tuple[float, float, float] | None:
        if self._gusts is None:
            return None
        g = self._gusts.value(k)[0]
        v = float(self.parts.velocity[k])
        return float(g[0]) / v, float(g[1]) / v, float(g[2])

    def _load_rows(self, k: int) -> None:
        # transitions in chunks of _CHUNK steps: sliced from the cached table when the scale
        # factors are fixed, computed for the chunk when they are drawn afresh every reset
        stop = min(k + _CHUNK, self.config.n_steps)
        self._rows = transition_rows(self.parts, self.scales, k, stop,
                                     cached=not self.config.draws)
        self._rows_start = k

    def _step_nonlinear(self, k: int, u: float,
                        w: tuple[float, float, float] | None) -> tuple[float, float]:
        assert self._stepper is not None and self._planar is not None
        rates = None
        if w is not None:
            Z, _, _, _, m_aero, m_qg, lift_turn = continuous_matrices(
                self.parts.parts[:, k], NOMINAL_SCALES)
            rates = (lift_turn * w[0] - Z * w[1], m_aero * w[1] + m_qg * w[2])
        self._planar = self._stepper.step(self._planar, k, u, rates)
        da, dq = self._stepper.perturbation(self._planar, k + 1)
        return float(da[0]), float(dq[0])

    def _observe(self, k: int) -> NDArray[np.float32]:
        x0, x1 = self._x
        noise = self.config.sensor_noise
        if noise is not None:
            n = self._sensor.next(self.np_random)
            x0, x1 = x0 + noise[0] * float(n[0]), x1 + noise[1] * float(n[1])
        la, lq = self._lim
        a, q = x0 * _RAD2DEG, x1 * _RAD2DEG
        obs = self._obs_rows[k].copy()
        # clip to the bounds (a NaN, only possible in a diverged nonlinear run, maps to +la)
        a = a if a <= la else la
        q = q if q <= lq else lq
        obs[0] = a if a >= -la else -la
        obs[1] = q if q >= -lq else -lq
        return obs
