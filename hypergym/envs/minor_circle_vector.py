"""Native vector envs of ``hypergym/MinorCircle*-v0``: ``N`` minor-circle envs in batched numpy.

Same configuration and validation (:mod:`hypergym.envs.minor_circle_config`), same transitions
(:func:`~hypergym.envs.minor_circle.loop_transitions`), gusts
(:func:`~hypergym.envs.minor_circle.loop_gusts`), observations
(:func:`~hypergym.envs.minor_circle.observe`) and batched physics core
(:func:`hypergym.envs.ltv_core.step_rows`, :func:`~hypergym.envs.ltv_core.quadratic_rows`) as
the scalar :class:`~hypergym.envs.minor_circle.MinorCircleEnv`, which steps the same core with
``N = 1``; no Python loop over the sub-environments in a step, except over the few that reset or
enter a new chunk of their transitions.

Seeding. ``reset(seed=s)`` gives sub-environment ``i`` its own generator seeded ``s + i`` (a
list of seeds gives each its own), as :class:`gymnasium.vector.SyncVectorEnv` seeds its copies;
``reset(seed=None)`` derives the seeds from the vector env's ``np_random``. Every random
quantity of sub-environment ``i`` comes from its own generator in the scalar env's order: at a
reset the scale factors, the initial state and the stationary gust state, then, step by step,
the gusts' driving noise and the sensor noise, each drawn in the scalar env's blocks
(:class:`~hypergym.envs.noise.NormalStreams`). So sub-environment ``i`` reproduces bit for bit
a scalar env reset with seed ``s + i`` and driven by the same actions, over any number of
episodes, with turbulence, sensor noise and randomisation on (tested). (The re-entry vector
env, :class:`~hypergym.envs.vector.ReentryPitchVectorEnv`, draws its per-step noise for all
sub-environments from one generator, and is equal to its scalar env only statistically when
that noise is on.)

Autoreset. ``metadata["autoreset_mode"]`` is ``NEXT_STEP`` (Gymnasium 1.x default): the step
after a sub-environment terminates or truncates resets it, ignores its action and returns its
first observation with zero reward, costs and controls and both flags false. Truncation is at
the end of the speed program, as in the scalar env, or after ``max_episode_steps`` steps if it
is given (as ``gym.make(id, max_episode_steps=...)`` does with a ``TimeLimit``). Options given
to :meth:`~MinorCircleVectorEnv.reset` apply to that reset only; autoresets use the make-kwargs.

Transitions. Sub-environments with the nominal scale factors share the process-wide cached
transitions; with ``randomize`` (or scale options) each has its own, discretised chunk by chunk
as it reaches them (:class:`~hypergym.envs.ltv_core.LazyTransitions` without cache) and copied
into a per-sub-environment buffer of the current chunk, ``N * CHUNK * n * (n + m)`` floats.
Each randomised sub-environment so pays one chunk (64 steps) of matrix exponentials every 64
steps: randomisation costs much more per step than the nominal model.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from hypergym.envs.ltv_core import CHUNK, LazyTransitions, quadratic_rows, step_rows
from hypergym.envs.minor_circle import loop_gusts, loop_transitions, observe
from hypergym.envs.minor_circle_config import (
    MC_SCALE_KEYS,
    MinorCircleEnvConfig,
    make_config,
    parse_options,
)
from hypergym.envs.noise import NormalStreams
from hypergym.envs.randomization import draw_scales

if TYPE_CHECKING:
    from hypergym.trajectories.minor_circle import MinorCircleProfile

__all__ = ["MinorCircleLateralVectorEnv", "MinorCircleLongitudinalVectorEnv",
           "MinorCircleVectorEnv"]

FloatArray = NDArray[np.float64]


class MinorCircleVectorEnv(VectorEnv[NDArray[np.float32], NDArray[np.float32], NDArray[Any]]):
    """``num_envs`` copies of :class:`~hypergym.envs.minor_circle.MinorCircleEnv`.

    Parameters
    ----------
    num_envs : int
        Number of sub-environments.
    loop : {"coupled", "long", "lat"}
        The loop, as for the scalar env.
    max_episode_steps : int, optional
        Truncation length (steps), at most ``n_steps``; default: the end of the speed program.
    render_mode : None
        Rendering is not supported by the vector env (render a scalar env instead).
    r_bar, eps, altitude, profile, dt, thrust, turbulence, randomize, sensor_noise, \
initial_bounds, Q, R, limits
        The make-kwargs of the scalar env (see its ``## Arguments``).

    Attributes
    ----------
    scales : ndarray, shape (num_envs, 5)
        Scale factors of each sub-environment's current episode, in the order of
        :data:`~hypergym.envs.minor_circle_config.MC_SCALE_KEYS`.

    Examples
    --------
    >>> import gymnasium as gym
    >>> import hypergym
    >>> envs = gym.make_vec("hypergym/MinorCircleLateral-v0", num_envs=4, eps=1e-2,
    ...                     vectorization_mode="vector_entry_point")
    >>> obs, info = envs.reset(seed=0)
    >>> obs.shape, envs.action_space.shape, info["state"].shape
    ((4, 8), (4, 2), (4, 4))
    """

    metadata = {"render_modes": [], "render_fps": 20,  # noqa: RUF012
                "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, *, loop: str = "coupled",
                 max_episode_steps: int | None = None, r_bar: float = 0.5, eps: float = 1e-3,
                 altitude: float | None = None, profile: MinorCircleProfile | None = None,
                 dt: float = 0.05, thrust: bool = False, turbulence: str | None = None,
                 randomize: bool | dict[str, Any] = False, sensor_noise: Any = None,
                 initial_bounds: Any = None, Q: Any = None, R: Any = None,
                 limits: Any = None, render_mode: str | None = None) -> None:
        if isinstance(num_envs, bool) or int(num_envs) != num_envs or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        if render_mode is not None:
            raise ValueError(f"render_mode must be None (the vector env does not render), got "
                             f"{render_mode!r}")
        cfg = make_config(loop, r_bar=r_bar, eps=eps, altitude=altitude, profile=profile,
                          dt=dt, thrust=thrust, turbulence=turbulence, randomize=randomize,
                          sensor_noise=sensor_noise, initial_bounds=initial_bounds, Q=Q, R=R,
                          limits=limits)
        if max_episode_steps is not None and (
                isinstance(max_episode_steps, bool) or int(max_episode_steps) != max_episode_steps
                or not 1 <= max_episode_steps <= cfg.n_steps):
            raise ValueError(
                f"max_episode_steps={max_episode_steps!r} must be None or an integer in [1, "
                f"{cfg.n_steps}] (the steps of dt={cfg.dt} s to the end of the speed program)")
        self.config: MinorCircleEnvConfig = cfg
        self.num_envs = N = int(num_envs)
        self.max_episode_steps = None if max_episode_steps is None else int(max_episode_steps)
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": 1.0 / cfg.dt}
        self.single_observation_space = cfg.observation_space()
        self.single_action_space = cfg.action_space()
        self.observation_space = batch_space(self.single_observation_space, N)
        self.action_space = batch_space(self.single_action_space, N)
        n, m = cfg.loop.n, len(cfg.inputs)
        self._n, self._m = n, m
        self._gusts = loop_gusts(cfg, N)
        self._with_gusts = self._gusts is not None
        self._gust_cols = np.asarray(cfg.loop.gusts)
        n_w = len(cfg.loop.gusts) if self._with_gusts else 0
        nominal = loop_transitions(cfg, with_gusts=self._with_gusts)
        self._trans: list[LazyTransitions] = [nominal] * N
        self.scales = np.ones((N, len(MC_SCALE_KEYS)))
        # each sub-environment's current chunk of [Phi, Gamma] and its index (-1: none)
        self._slots = np.zeros((N, CHUNK, n, n + m + n_w))
        self._slot_j = np.full(N, -1, dtype=np.intp)
        self._z = np.zeros((N, n + m + n_w))
        self._x = np.zeros((N, n))
        self._k = np.zeros(N, dtype=np.intp)
        self._prev_done = np.zeros(N, dtype=bool)
        self._rngs: list[np.random.Generator] = []
        self._sensor = NormalStreams(N, (n,)) if cfg.sensor_noise is not None else None
        self._gust_noise = (NormalStreams(N, (self._gusts.tables.n_states,))
                            if self._gusts is not None else None)
        self._all = np.arange(N, dtype=np.intp)
        self._mask = np.ones(N, dtype=bool)

    # ------------------------------------------------------------------------- properties
    @property
    def n_steps(self) -> int:
        """Control steps from the start to the end of the speed program."""
        return self.config.n_steps

    # ------------------------------------------------------------------------------- API
    def reset(
        self, *, seed: int | Sequence[int] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Reset every sub-environment (see the module docstring for the seeding scheme).

        ``options`` are those of the scalar env; a value is shared by every sub-environment,
        or given one per sub-environment along the first axis (``initial_state`` of shape
        ``(num_envs, n)``, a scale factor of shape ``(num_envs,)``).
        """
        N = self.num_envs
        if seed is None or isinstance(seed, (int, np.integer)):
            super().reset(seed=None if seed is None else int(seed))
            if seed is None:
                seeds = [int(s) for s in self.np_random.integers(0, 2**63 - 1, size=N)]
            else:
                seeds = [int(seed) + i for i in range(N)]
        else:
            seeds = [int(s) for s in seed]
            if len(seeds) != N:
                raise ValueError(f"expected {N} seeds, got {len(seeds)}")
            super().reset(seed=seeds[0])
        per_env = self._split_options(options)
        self._rngs = [seeding.np_random(s)[0] for s in seeds]
        self._prev_done[:] = False
        self._reset_envs(self._all, per_env)
        obs = self._observe()
        mask = self._mask
        scales: dict[str, Any] = {}
        for j, key in enumerate(MC_SCALE_KEYS):
            scales[key] = self.scales[:, j].copy()
            scales[f"_{key}"] = mask
        info = {"state": self._x.copy(), "t": self._time(), "scales": scales,
                "_state": mask, "_t": mask, "_scales": mask}
        return obs, info

    def step(
        self, actions: NDArray[np.float32]
    ) -> tuple[NDArray[np.float32], FloatArray, NDArray[np.bool_], NDArray[np.bool_],
               dict[str, Any]]:
        """Step every sub-environment (NEXT_STEP autoreset; see the scalar env's docstring).

        Raises
        ------
        ValueError
            If ``actions`` is not of shape ``(num_envs, m)`` or holds NaN or inf (the message
            names the sub-environments).
        RuntimeError
            Before the first :meth:`reset`.
        """
        if not self._rngs:
            raise RuntimeError("call reset() before step()")
        cfg = self.config
        N, n, m = self.num_envs, self._n, self._m
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (N, m) and not (m == 1 and a.shape == (N,)):
            raise ValueError(f"actions must have shape ({N}, {m}), got {np.shape(actions)}")
        a = a.reshape(N, m)
        finite = np.isfinite(a).all(axis=1)
        if not finite.all():
            bad = np.flatnonzero(~finite)
            raise ValueError(f"actions of sub-environments {bad.tolist()} are not finite: "
                             f"{a[bad].tolist()}; NaN or inf is not a valid command")
        # ufuncs rather than np.clip, as check_actions: the same values
        u = np.minimum(np.maximum(a, -1.0), 1.0) * cfg.u_max
        done = self._prev_done
        any_done = bool(done.any())
        k = self._k
        idx = np.flatnonzero(done)
        if any_done:  # their step is discarded: run it on a row of their current chunk
            k = np.where(done, self._slot_j * CHUNK, k)
        self._load_chunks(k)
        z = self._z
        z[:, :n] = self._x
        z[:, n:n + m] = u
        if self._gusts is not None and self._gust_noise is not None:
            z[:, n + m:] = self._gusts.value(k)[:, self._gust_cols]
            if any_done:  # a done sub-environment draws no driving noise (it is reset)
                active = np.flatnonzero(~done)
                w = np.zeros((N, self._gusts.tables.n_states))
                w[active] = self._gust_noise.next(self._rngs, active)
            else:
                w = self._gust_noise.next(self._rngs)
            self._gusts.step(k, self._rngs[0], noise=w)
        if any_done:
            z[idx] = 0.0
        x = step_rows(self._slots[self._all, k % CHUNK], z)
        k = k + 1
        cost_state = quadratic_rows(x, cfg.Q)
        cost_control = quadratic_rows(u, cfg.R)
        reward = -(cost_state + cost_control) * cfg.dt
        # a NaN state terminates as well
        terminated: NDArray[np.bool_] = np.asarray(~(np.abs(x) <= cfg.limits).all(axis=1))
        truncated: NDArray[np.bool_]
        if self.max_episode_steps is None:
            truncated = (k == cfg.n_steps) & ~terminated
        else:
            truncated = k >= self.max_episode_steps
        self._x, self._k = x, k
        if any_done:
            self._reset_envs(idx, [{}] * idx.size)
            for arr in (reward, cost_state, cost_control, u):
                arr[idx] = 0.0
            terminated[idx] = False
            truncated[idx] = False
        self._prev_done = terminated | truncated
        obs = self._observe()
        mask = self._mask
        info = {"cost_state": cost_state, "cost_control": cost_control,
                "state": self._x.copy(), "t": self._time(), "controls": u,
                "_cost_state": mask, "_cost_control": mask, "_state": mask, "_t": mask,
                "_controls": mask}
        return obs, reward, terminated, truncated, info

    # -------------------------------------------------------------------------- internals
    def _time(self) -> FloatArray:
        return np.asarray(float(self.config.profile.t[0]) + self._k * self.config.dt,
                          dtype=np.float64)

    def _split_options(self, options: dict[str, Any] | None) -> list[dict[str, Any]]:
        """Per-env option dicts: a value is shared, or one per env along the first axis."""
        N = self.num_envs
        if options is None:
            return [{}] * N
        if not isinstance(options, dict):
            raise ValueError(f"options must be a dict, got {type(options).__name__}")
        per_env: list[dict[str, Any]] = [{} for _ in range(N)]
        for key, value in options.items():
            arr = np.asarray(value, dtype=object)
            per = arr.shape[:1] == (N,) and arr.ndim == (2 if key == "initial_state" else 1)
            for i in range(N):
                per_env[i][key] = arr[i] if per else value
        return per_env

    def _reset_envs(self, idx: NDArray[np.intp], options: list[dict[str, Any]]) -> None:
        """Reset sub-environments ``idx``, drawing from their generators in the scalar order."""
        cfg = self.config
        b = cfg.initial_bounds
        gusts = self._gusts
        z0 = np.empty((idx.size, gusts.tables.n_states)) if gusts is not None else None
        parsed = [parse_options(cfg, opt) for opt in options]  # validate them all first
        for j, i in enumerate(idx):
            fixed, xi = parsed[j]
            rng = self._rngs[i]
            scales = draw_scales(cfg.draws, rng, fixed, keys=MC_SCALE_KEYS)
            if scales != tuple(self.scales[i]):
                # without cache: each chunk is computed once, when the env enters it, and kept
                # in the env's buffer only
                self._trans[i] = loop_transitions(cfg, scales, with_gusts=self._with_gusts,
                                                  cache=False)
                self.scales[i] = scales
            self._x[i] = rng.uniform(-b, b) if xi is None else xi
            if z0 is not None:
                z0[j] = rng.standard_normal((1, z0.shape[1]))[0]
        self._k[idx] = 0
        self._slot_j[idx] = -1
        if gusts is not None and self._gust_noise is not None and z0 is not None:
            gusts.reset(idx, self._rngs[0], noise=z0)
            self._gust_noise.clear(idx)
        if self._sensor is not None:
            self._sensor.clear(idx)

    def _load_chunks(self, k: NDArray[np.intp]) -> None:
        """Copy into the buffer the chunk of step ``k`` of every env that has just entered it."""
        j = k // CHUNK
        for i in np.flatnonzero(j != self._slot_j):
            c = self._trans[i].chunk(int(j[i]))
            self._slots[i, :c.shape[0]] = c
            self._slot_j[i] = j[i]

    def _observe(self) -> NDArray[np.float32]:
        noise = None if self._sensor is None else self._sensor.next(self._rngs)
        return observe(self.config, self._x, self._k, noise)


class MinorCircleLongitudinalVectorEnv(MinorCircleVectorEnv):
    """Native vector env of ``hypergym/MinorCircleLongitudinal-v0`` (``loop="long"``).

    Every argument and convention is that of :class:`MinorCircleVectorEnv`.
    """

    def __init__(self, num_envs: int = 1, **kwargs: Any) -> None:
        super().__init__(num_envs, loop="long", **kwargs)


class MinorCircleLateralVectorEnv(MinorCircleVectorEnv):
    """Native vector env of ``hypergym/MinorCircleLateral-v0`` (``loop="lat"``).

    Every argument and convention is that of :class:`MinorCircleVectorEnv`.
    """

    def __init__(self, num_envs: int = 1, **kwargs: Any) -> None:
        super().__init__(num_envs, loop="lat", **kwargs)
