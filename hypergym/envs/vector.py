"""Native vector env of ``hypergym/ReentryPitch-v0``: ``N`` environments in batched numpy.

Same physics core (:class:`hypergym.envs.core.BatchedLTV`, or the batched planar RK4), same
configuration and validation (:mod:`hypergym.envs.config`) as
:class:`~hypergym.envs.reentry_pitch.ReentryPitchEnv`; no Python loop over environments in a
step, except over the few that reset.

Seeding. ``reset(seed=s)`` gives sub-environment ``i`` its own generator seeded ``s + i`` (a
list of seeds gives each its own), as :class:`gymnasium.vector.SyncVectorEnv` seeds its copies,
and draws every reset quantity of ``i`` (scale factors, initial state) from it in the scalar
env's order. Per-step randomness (sensor noise, turbulence) is drawn for all environments at
once from the vector env's ``np_random``. So without sensor noise and turbulence, and with or
without randomisation, sub-environment ``i`` reproduces bit for bit a scalar env reset with
seed ``s + i`` and given the same actions, over any number of episodes (tested); with per-step
noise it is statistically, not sample-wise, the same. ``reset(seed=None)`` derives the
sub-environment seeds from ``np_random``.

Autoreset. ``metadata["autoreset_mode"]`` is ``NEXT_STEP`` (Gymnasium 1.x default): the step
after a sub-environment terminates or truncates resets it, ignores its action and returns its
first observation with zero reward and both flags false. Truncation happens after
``max_episode_steps`` steps (default, and at most, the steps to the end of the profile).
Options given to :meth:`reset` apply to that reset only; autoresets use the make-kwargs.

Scale factors that differ between sub-environments (``randomize``) are discretised on the fly
each step (:mod:`hypergym.envs.core`); shared ones use the cached table.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from hypergym.envs.config import (
    DEFAULT_DT,
    DEFAULT_INITIAL_BOUNDS,
    DEFAULT_LIMITS,
    PITCH_JETS_OFF_QBAR,
    PitchEnvConfig,
    make_config,
    parse_options,
)
from hypergym.envs.core import BatchedLTV, coefficient_parts, continuous_matrices
from hypergym.envs.noise import NormalStream
from hypergym.envs.nonlinear import planar_stepper
from hypergym.envs.randomization import NOMINAL_SCALES, draw_scales
from hypergym.trajectories import EntryProfile

if TYPE_CHECKING:
    from hypergym.envs.gusts import BatchedGusts

__all__ = ["ReentryPitchVectorEnv"]

FloatArray = NDArray[np.float64]
_RAD2DEG = 180.0 / math.pi


class ReentryPitchVectorEnv(VectorEnv[NDArray[np.float32], NDArray[np.float32], NDArray[Any]]):
    """``num_envs`` copies of :class:`~hypergym.envs.reentry_pitch.ReentryPitchEnv`.

    Parameters
    ----------
    num_envs : int
        Number of sub-environments.
    max_episode_steps : int, optional
        Truncation length (steps); default and upper bound: the steps to the end of the
        profile.
    render_mode : {None, "rgb_array"}
        ``"rgb_array"`` renders one frame per sub-environment (its current episode).
    **kwargs
        The make-kwargs of the scalar env (``profile``, ``dt``, ``start_dynamic_pressure``,
        ``turbulence``, ``randomize``, ``sensor_noise``, ``fidelity``, ``initial_bounds``,
        ``Q``, ``R``, ``limits``).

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

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10,  # noqa: RUF012
                "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int = 1,
        *,
        max_episode_steps: int | None = None,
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
        if isinstance(num_envs, bool) or int(num_envs) != num_envs or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of "
                             f"{self.metadata['render_modes']}, got {render_mode!r}")
        cfg = make_config(profile=profile, dt=dt, start_dynamic_pressure=start_dynamic_pressure,
                          turbulence=turbulence, randomize=randomize, sensor_noise=sensor_noise,
                          fidelity=fidelity, initial_bounds=initial_bounds, Q=Q, R=R,
                          limits=limits)
        if max_episode_steps is None:
            max_episode_steps = cfg.n_steps
        if int(max_episode_steps) != max_episode_steps or not 1 <= max_episode_steps <= cfg.n_steps:
            raise ValueError(
                f"max_episode_steps={max_episode_steps!r} must be an integer in [1, "
                f"{cfg.n_steps}] (the steps of dt={cfg.dt} s to the end of the profile)")
        self.config: PitchEnvConfig = cfg
        self.num_envs = n = int(num_envs)
        self.max_episode_steps = int(max_episode_steps)
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": 1.0 / cfg.dt}
        self.single_observation_space = cfg.observation_space()
        self.single_action_space = cfg.action_space()
        self.observation_space = batch_space(self.single_observation_space, n)
        self.action_space = batch_space(self.single_action_space, n)
        self.parts = coefficient_parts(cfg.profile, cfg.dt, cfg.t0)
        self.core = BatchedLTV(self.parts, n)
        grid = (cfg.t0, cfg.dt, cfg.n_steps)
        self._gusts: BatchedGusts | None = None
        if cfg.turbulence is not None:  # python-control is imported only when needed
            from hypergym.envs.gusts import BatchedGusts, gust_tables

            self._gusts = BatchedGusts(
                gust_tables(cfg.profile, grid, cfg.turbulence, cfg.profile.vehicle.span), n)
        self._stepper = planar_stepper(cfg.profile, grid) if cfg.fidelity == "nonlinear" else None
        obs_rows = np.zeros((cfg.n_steps + 1, 5), dtype=np.float32)
        obs_rows[:, 2:] = cfg.schedule
        self._obs_rows = obs_rows
        self._lim = (float(cfg.obs_high[0]), float(cfg.obs_high[1]))
        self._x0 = np.zeros(n)
        self._x1 = np.zeros(n)
        self._k = np.zeros(n, dtype=np.intp)
        self._planar: FloatArray | None = None
        self._prev_done = np.zeros(n, dtype=bool)
        self._sensor = NormalStream((2, n))
        self._rngs: list[np.random.Generator] = []
        self._mask = np.ones(n, dtype=bool)
        self._history: list[tuple[FloatArray, ...]] = []
        self._starts = np.zeros(n, dtype=np.intp)
        self._renderer: Any = None

    # ------------------------------------------------------------------------------- API
    def reset(
        self, *, seed: int | Sequence[int] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Reset every sub-environment (see the module docstring for the seeding scheme)."""
        n = self.num_envs
        if seed is None or isinstance(seed, (int, np.integer)):
            super().reset(seed=None if seed is None else int(seed))
            if seed is None:
                seeds = [int(s) for s in self.np_random.integers(0, 2**63 - 1, size=n)]
            else:
                seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = [int(s) for s in seed]
            if len(seeds) != n:
                raise ValueError(f"expected {n} seeds, got {len(seeds)}")
            super().reset(seed=seeds[0])
        self._rngs = [seeding.np_random(s)[0] for s in seeds]
        per_env = self._split_options(options)
        self._sensor.clear()
        if self._gusts is not None:
            self._gusts.noise.clear()
        self._prev_done[:] = False
        self._reset_envs(np.arange(n, dtype=np.intp), per_env)
        if self.render_mode is not None:
            self._history = []
            self._starts[:] = 0
            self._record(np.full(n, math.nan))
        obs = self._observe()
        info = {"state": np.stack([self._x0, self._x1], axis=1), "t": self._time(),
                "_state": self._mask, "_t": self._mask}
        return obs, info

    def step(
        self, actions: NDArray[np.float32]
    ) -> tuple[NDArray[np.float32], FloatArray, NDArray[np.bool_], NDArray[np.bool_],
               dict[str, Any]]:
        """Step every sub-environment (NEXT_STEP autoreset)."""
        if not self._rngs:
            raise RuntimeError("call reset() before step()")
        cfg = self.config
        a = np.asarray(actions, dtype=np.float64).reshape(-1)
        if a.shape != (self.num_envs,):
            raise ValueError(f"actions must have shape ({self.num_envs}, 1), got "
                             f"{np.shape(actions)}")
        if not np.isfinite(a).all():
            bad = np.flatnonzero(~np.isfinite(a))
            raise ValueError(f"actions of sub-environments {bad.tolist()} are not finite: "
                             f"{a[bad].tolist()}")
        u = np.clip(a, -1.0, 1.0) * cfg.delta_e_max
        done = self._prev_done
        any_done = bool(done.any())
        k = self._k
        if any_done:
            idx = np.flatnonzero(done)
            k = np.where(done, 0, k)
            if self._planar is not None and self._stepper is not None:
                # the step of a done env is discarded: fly it from the nominal start meanwhile
                self._planar[:, idx] = self._stepper.initial(np.zeros(idx.size),
                                                             np.zeros(idx.size))
        w = self._gust_input(k)
        if self._stepper is None:
            x0, x1 = self.core.step(self._x0, self._x1, k, u, w)
        else:
            x0, x1 = self._step_nonlinear(k, u, w)
        if self._gusts is not None:
            self._gusts.step(k, self.np_random)
        k = k + 1
        self._x0, self._x1, self._k = x0, x1, k
        q = cfg.Q
        cost_state = q[0, 0] * x0 * x0 + (2.0 * q[0, 1]) * x0 * x1 + q[1, 1] * x1 * x1
        cost_control = cfg.R[0, 0] * u * u
        reward = -(cost_state + cost_control) * cfg.dt
        terminated = ~((np.abs(x0) <= cfg.limits[0]) & (np.abs(x1) <= cfg.limits[1]))
        truncated = k >= self.max_episode_steps
        if any_done:
            self._reset_envs(idx, [{}] * idx.size)
            x0, x1 = self._x0, self._x1
            for arr in (reward, cost_state, cost_control, u):
                arr[idx] = 0.0
            terminated[idx] = False
            truncated[idx] = False
        self._prev_done = terminated | truncated
        if self.render_mode is not None:
            if any_done:
                self._starts[idx] = len(self._history)
            self._record(np.where(done, math.nan, u) if any_done else u)
        obs = self._observe()
        m = self._mask
        info = {"cost_state": cost_state, "cost_control": cost_control,
                "state": np.stack([x0, x1], axis=1), "t": self._time(), "delta_e": u,
                "_cost_state": m, "_cost_control": m, "_state": m, "_t": m, "_delta_e": m}
        return obs, reward, terminated, truncated, info

    def render(self) -> tuple[NDArray[np.uint8], ...] | None:
        """One ``(H, W, 3)`` uint8 frame per sub-environment (``rgb_array``)."""
        if self.render_mode is None:
            from gymnasium import logger

            logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        from hypergym.envs.render import PitchRenderer

        cfg = self.config
        if self._renderer is None:
            self._renderer = PitchRenderer((cfg.t0, cfg.t0 + cfg.n_steps * cfg.dt), self._lim,
                                           cfg.delta_e_max * _RAD2DEG)
        hist = [np.stack(col) for col in zip(*self._history, strict=True)]
        frames = []
        for i in range(self.num_envs):
            s = self._starts[i]
            t, xa, xq, uu = (h[s:, i] for h in hist)
            title = f"env {i}   t = {t[-1]:.1f} s"
            frames.append(self._renderer.frame(t, np.stack([xa, xq], 1), uu[1:], title))
        return tuple(frames)

    def close_extras(self, **kwargs: Any) -> None:
        """Release the renderer."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # -------------------------------------------------------------------------- internals
    def _time(self) -> FloatArray:
        return np.asarray(self.config.t0 + self._k * self.config.dt, dtype=np.float64)

    def _split_options(self, options: dict[str, Any] | None) -> list[dict[str, Any]]:
        """Per-env option dicts: a value is shared, or one per env along the first axis."""
        n = self.num_envs
        if options is None:
            return [{}] * n
        if not isinstance(options, dict):
            raise ValueError(f"options must be a dict, got {type(options).__name__}")
        per_env: list[dict[str, Any]] = [{} for _ in range(n)]
        for key, value in options.items():
            arr = np.asarray(value, dtype=object)
            per = arr.shape[:1] == (n,) and arr.ndim == (2 if key == "initial_state" else 1)
            for i in range(n):
                per_env[i][key] = arr[i] if per else value
        return per_env

    def _reset_envs(self, idx: NDArray[np.intp], options: list[dict[str, Any]]) -> None:
        """Reset sub-environments ``idx`` with per-env ``options`` (draws from their rngs)."""
        cfg = self.config
        b = cfg.initial_bounds
        scales = np.empty((6, idx.size))
        x0 = np.empty((2, idx.size))
        for j, i in enumerate(idx):
            fixed, xi = parse_options(cfg, options[j])
            rng = self._rngs[i]
            scales[:, j] = draw_scales(cfg.draws, rng, fixed)
            if xi is None:
                xi = (float(rng.uniform(-b[0], b[0])), float(rng.uniform(-b[1], b[1])))
            x0[:, j] = xi
        self.core.set_scales(idx, scales)
        self._x0[idx], self._x1[idx] = x0[0], x0[1]
        self._k[idx] = 0
        if self._stepper is not None:
            if self._planar is None:
                self._planar = self._stepper.initial(np.zeros(self.num_envs),
                                                     np.zeros(self.num_envs))
            self._planar[:, idx] = self._stepper.initial(x0[0], x0[1])
        if self._gusts is not None:
            self._gusts.reset(idx, self.np_random)

    def _gust_input(self, k: NDArray[np.intp]) -> tuple[FloatArray, ...] | None:
        if self._gusts is None:
            return None
        g = self._gusts.value(k)
        v = self.parts.velocity[k]
        return g[:, 0] / v, g[:, 1] / v, g[:, 2]

    def _step_nonlinear(self, k: NDArray[np.intp], u: FloatArray,
                        w: tuple[FloatArray, ...] | None) -> tuple[FloatArray, FloatArray]:
        assert self._stepper is not None and self._planar is not None
        rates = None
        if w is not None:
            Z, _, _, _, m_aero, m_qg, lift_turn = continuous_matrices(
                self.parts.parts[:, k], NOMINAL_SCALES)
            rates = (lift_turn * w[0] - Z * w[1], m_aero * w[1] + m_qg * w[2])
        self._planar = self._stepper.step(self._planar, k, u, rates)
        return self._stepper.perturbation(self._planar, k + 1)

    def _observe(self) -> NDArray[np.float32]:
        x0, x1 = self._x0, self._x1
        noise = self.config.sensor_noise
        if noise is not None:
            z = self._sensor.next(self.np_random)
            x0, x1 = x0 + noise[0] * z[0], x1 + noise[1] * z[1]
        la, lq = self._lim
        obs = self._obs_rows[self._k]
        a, q = x0 * _RAD2DEG, x1 * _RAD2DEG
        if self._stepper is not None:  # a diverged nonlinear flight may give NaN: map to +lim
            a, q = np.nan_to_num(a, nan=la), np.nan_to_num(q, nan=lq)
        np.clip(a, -la, la, out=obs[:, 0])
        np.clip(q, -lq, lq, out=obs[:, 1])
        return obs

    def _record(self, u: FloatArray) -> None:
        self._history.append((self._time(), self._x0 * _RAD2DEG, self._x1 * _RAD2DEG,
                              u * _RAD2DEG))
