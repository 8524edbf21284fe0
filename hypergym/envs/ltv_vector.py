"""The one native vector environment of hypergym: ``N`` copies of an env in batched numpy.

:class:`LTVVectorEnv` steps the batched core (:class:`~hypergym.envs.core.LTVCore`) of ``N``
sub-environments of one spec; no Python loop over the sub-environments in a step, except over
the few that reset or enter a new chunk of their transitions.

Seeding. ``reset(seed=s)`` gives sub-environment ``i`` its own generator seeded ``s + i`` (a
list of seeds gives each its own), as :class:`gymnasium.vector.SyncVectorEnv` seeds its copies;
``reset(seed=None)`` derives the seeds from the vector env's ``np_random``. Every random
quantity of sub-environment ``i`` comes from its own generator in the scalar env's order
(:mod:`hypergym.envs.core`), so sub-environment ``i`` reproduces bit for bit a scalar env reset
with seed ``s + i`` and driven by the same actions, over any number of episodes, with
turbulence, sensor noise, randomisation and task windows on; and the vector env equals
``SyncVectorEnv`` of the scalar env (tested).

Autoreset. ``metadata["autoreset_mode"]`` is ``NEXT_STEP`` (Gymnasium 1.x default): the step
after a sub-environment terminates or truncates resets it, ignores its action and returns its
first observation with zero reward, costs and controls and both flags false. Truncation is at
the episode's end where the env signals it (the minor-circle programs, task windows), and after
``max_episode_steps`` steps since the reset if it is set (as ``gym.make(id,
max_episode_steps=...)`` does with a ``TimeLimit``; the re-entry env's registered limit is its
default). Options given to :meth:`~LTVVectorEnv.reset` apply to that reset only; autoresets use
the make-kwargs. :meth:`~LTVVectorEnv.reset_subenvs` resets chosen sub-environments at once
instead, leaving the others as they are: a same-step autoreset (stable-baselines3's ``VecEnv``,
:mod:`controllers.rl.vec_env`) calls it on those that have just ended.

Actions. One rule for every env: an array of shape ``(num_envs, m)``, or ``(num_envs,)`` when
``m = 1``, of real, finite numbers; anything else raises :class:`ValueError` naming the shape.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, ClassVar

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from hypergym.envs.core import LTVCore
from hypergym.envs.ltv_env import check_render_mode
from hypergym.envs.spec import EnvParams, EnvSpec
from hypergym.envs.validate import as_actions, is_int, options_dict, parse_seeds, row_index
from hypergym.envs.vector_step import BatchStep
from hypergym.models.discretize import CHUNK

__all__ = ["LTVVectorEnv", "parse_seeds"]

FloatArray = NDArray[np.float64]


class LTVVectorEnv(VectorEnv[NDArray[np.float32], NDArray[np.float32], NDArray[Any]]):
    """``num_envs`` copies of a scalar :class:`~hypergym.envs.ltv_env.LTVEnv` (module notes).

    Parameters
    ----------
    num_envs : int
        Number of sub-environments.
    max_episode_steps : int, optional
        Truncation after this many steps since a reset, at most the steps of the grid.
    render_mode : {None, "rgb_array"}
        ``"rgb_array"`` renders one frame per sub-environment (its current episode).
    **kwargs
        The make-kwargs of the scalar env (fields of ``params_type``).
    """

    params_type: ClassVar[type[EnvParams]] = EnvParams
    default_max_episode_steps: ClassVar[bool] = False
    """Whether ``max_episode_steps`` defaults to the grid's steps (the registered limit)."""
    metadata = {"render_modes": ["rgb_array"], "render_fps": 10,  # noqa: RUF012
                "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, *, max_episode_steps: int | None = None,
                 render_mode: str | None = None, **kwargs: Any) -> None:
        if not is_int(num_envs) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        self.render_mode = check_render_mode(render_mode, self.metadata["render_modes"])
        self.params = self.params_type.from_kwargs(**kwargs)
        spec: EnvSpec = self.params.spec()
        if max_episode_steps is None and self.default_max_episode_steps:
            max_episode_steps = spec.n_steps
        if max_episode_steps is not None and (
                not is_int(max_episode_steps) or not 1 <= max_episode_steps <= spec.n_steps):
            raise ValueError(
                f"max_episode_steps={max_episode_steps!r} must be None or an integer in [1, "
                f"{spec.n_steps}] (the steps of dt={spec.dt} s to the end of the profile)")
        self.config = spec
        self.num_envs = N = int(num_envs)
        self.max_episode_steps = None if max_episode_steps is None else int(max_episode_steps)
        self.metadata = {**self.metadata, "render_fps": 1.0 / spec.dt}
        self.single_observation_space = spec.observation_space()
        self.single_action_space = spec.action_space()
        self.observation_space = batch_space(self.single_observation_space, N)
        self.action_space = batch_space(self.single_action_space, N)
        self.core = LTVCore(spec, N, per_env_chunks=True)
        self._no_options = spec.parse_options(None)  # autoresets use the make-kwargs
        self._prev_done = np.zeros(N, dtype=bool)
        self._any_done = False
        self._none_done = np.zeros(N, dtype=bool)
        self._fast = BatchStep(self.core, self.max_episode_steps)
        self._mask = np.ones(N, dtype=bool)
        self._elevon = spec.n_actions == 1 and spec.plant.inputs[0].name == "d_delta_e"
        self._history: list[tuple[FloatArray, FloatArray, FloatArray]] = []
        self._starts = np.zeros(N, dtype=np.intp)
        self._renderer: Any = None

    # ------------------------------------------------------------------------- properties
    @property
    def n_steps(self) -> int:
        """Control steps of the episode grid."""
        return self.config.n_steps

    def transitions(self, index: int = 0) -> tuple[FloatArray, FloatArray]:
        """Discrete model of sub-environment ``index``'s current episode: ``Phi``, ``Gamma``.

        What :meth:`hypergym.envs.ltv_env.LTVEnv.transitions` gives for the scalar env with that
        sub-environment's seed (its scale factors; the gust columns if turbulence is on).

        Raises
        ------
        ValueError
            For an index outside ``0 .. num_envs - 1``.
        """
        index = row_index("index", index, self.num_envs)
        if not self.core.rngs:
            raise RuntimeError("call reset() before transitions()")
        return self.core.episode_transitions(index).table()

    @property
    def scales(self) -> FloatArray:
        """Scale factors of each sub-environment's current episode, ``(num_envs, n_scales)``."""
        return self.core.scales

    # ------------------------------------------------------------------------------- API
    def reset(self, *, seed: int | Sequence[int] | None = None,
              options: dict[str, Any] | None = None
              ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Reset every sub-environment (see the module docstring for the seeding scheme).

        ``options`` are those of the scalar env; a value is shared by every sub-environment,
        or given one per sub-environment along the first axis (``initial_state`` of shape
        ``(num_envs, n)``, a scale factor or ``start`` of shape ``(num_envs,)``).
        """
        N = self.num_envs
        seeds = parse_seeds(seed, N)
        per_env = [self.config.parse_options(o) for o in self._split_options(options)]
        super().reset(seed=None if seeds is None else seeds[0])
        if seeds is None:
            seeds = [int(s) for s in self.np_random.integers(0, 2**63 - 1, size=N)]
        core = self.core
        core.rngs = [seeding.np_random(s)[0] for s in seeds]
        self._prev_done[:] = False
        self._any_done = False
        core.reset(core.all, per_env)
        if self.render_mode is not None:
            self._history = []
            self._starts[:] = 0
            self._record(np.full((N, self.config.n_actions), math.nan))
        obs = core.observe()
        mask = self._mask
        scales: dict[str, Any] = {}
        for j, key in enumerate(self.config.plant.scale_keys):
            scales[key] = core.scales[:, j].copy()
            scales[f"_{key}"] = mask
        info = {"state": core.x.copy(), "t": self._time(), "scales": scales,
                "_state": mask, "_t": mask, "_scales": mask}
        return obs, info

    def reset_subenvs(self, indices: Sequence[int] | NDArray[np.integer[Any]], *,
                      seeds: Sequence[int | None] | None = None,
                      options: Sequence[dict[str, Any] | None] | None = None
                      ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Reset sub-environments ``indices`` now; the others are left as they are.

        Sub-environment ``i`` resets as a scalar env does: ``reset(seed=s)`` for a seed ``s``
        (a new generator seeded ``s``), ``reset()`` for None (its generator goes on; a new one
        from OS entropy if it has none yet). Its next :meth:`step` is a normal step, not the
        NEXT_STEP autoreset.

        Parameters
        ----------
        indices : sequence of int
            Distinct sub-environments, in ``[0, num_envs)``.
        seeds : sequence of int or None, optional
            One per index (default all None).
        options : sequence of dict or None, optional
            The scalar env's reset options, one per index (default None: the make-kwargs).

        Returns
        -------
        obs : ndarray of float32, shape (len(indices), n_obs)
            Their first observations, in the order of ``indices``.
        info : dict
            ``state`` (SI, ``(len(indices), n)``), ``t`` (s) and ``scales`` (a dict of arrays)
            of those sub-environments, in the same order (no ``_key`` masks).

        Raises
        ------
        ValueError
            For a bad or repeated index, a seed that is not None or a non-negative integer, a
            wrong number of seeds or options, or a bad option (named).
        RuntimeError
            Before the first reset, unless ``indices`` are every sub-environment.
        """
        N, core = self.num_envs, self.core
        idx = np.asarray(indices)
        if (idx.ndim != 1 or (idx.size and idx.dtype.kind not in "iu")
                or not ((idx >= 0) & (idx < N)).all() or np.unique(idx).size != idx.size):
            raise ValueError(f"indices must be distinct integers in [0, {N}), got {indices!r}")
        idx = idx.astype(np.intp)
        n = idx.size
        seed_list = [None] * n if seeds is None else list(seeds)
        opt_list = [None] * n if options is None else list(options)
        if len(seed_list) != n or len(opt_list) != n:
            raise ValueError(f"give one seed and one options dict per index ({n}), got "
                             f"{len(seed_list)} seeds and {len(opt_list)} options")
        for s in seed_list:
            if s is not None and not (is_int(s) and s >= 0):
                raise ValueError(f"a seed must be None or a non-negative integer, got {s!r}")
        per_env = [self.config.parse_options(o) for o in opt_list]
        first = not core.rngs
        if first and n != N:
            raise RuntimeError("call reset() (or reset_subenvs of every sub-environment) first")
        rngs: list[Any] = [None] * N if first else list(core.rngs)
        for i, s in zip(idx.tolist(), seed_list, strict=True):
            if s is not None or first:
                rngs[i] = seeding.np_random(None if s is None else int(s))[0]
        core.rngs = rngs
        self._prev_done[idx] = False
        self._any_done = bool(self._prev_done.any())
        core.reset(idx, per_env)
        if self.render_mode is not None:
            if first or n == N:
                self._history = []
                self._starts[:] = 0
                self._record(np.full((N, self.config.n_actions), math.nan))
            elif n:  # the last record now shows their reset, from which their frames start
                t, x, u = self._history[-1]
                t[idx], x[idx], u[idx] = self._time()[idx], core.x[idx], math.nan
                self._starts[idx] = len(self._history) - 1
        scales = {key: core.scales[idx, j] for j, key in enumerate(self.config.plant.scale_keys)}
        info = {"state": core.x[idx], "t": self._time()[idx], "scales": scales}
        return core.observe(idx), info

    def step(self, actions: NDArray[np.float32]
             ) -> tuple[NDArray[np.float32], FloatArray, NDArray[np.bool_], NDArray[np.bool_],
                        dict[str, Any]]:
        """Step every sub-environment (NEXT_STEP autoreset; see the scalar env's docstring).

        Raises
        ------
        ValueError
            If ``actions`` is not of shape ``(num_envs, m)`` (or ``(num_envs,)`` for ``m =
            1``) of real numbers, or holds NaN or inf (the message names the sub-environments).
        RuntimeError
            Before the first :meth:`reset`.
        """
        core = self.core
        if not core.rngs:
            raise RuntimeError("call reset() before step()")
        spec = self.config
        N, m = self.num_envs, spec.n_actions
        # the checks of the action in a few attribute reads for the usual float array
        if type(actions) is np.ndarray and actions.shape == (N, m) and actions.dtype.kind == "f":
            a: NDArray[np.floating[Any]] = actions  # cast to float64 by the clipping below
        else:
            shape = np.shape(actions)
            if shape != (N, m) and not (m == 1 and shape == (N,)):
                raise ValueError(f"actions must have shape ({N}, {m})"
                                 f"{f' or ({N},)' if m == 1 else ''}, got {shape}")
            a = as_actions(actions, (N, m), "actions")
        # a finite sum (one pass) says every entry is; only a non-finite one is looked into
        if not math.isfinite(np.add.reduce(a, axis=None)) and not np.isfinite(a).all():
            bad = np.flatnonzero(~np.isfinite(a).all(axis=1))
            raise ValueError(f"actions of sub-environments {bad.tolist()} are not finite: "
                             f"{a[bad].tolist()}; NaN or inf is not a valid command")
        # ufuncs rather than np.clip: the same values as the scalar env
        u = np.maximum(a, -1.0, dtype=np.float64)
        np.minimum(u, 1.0, out=u)
        u *= spec.u_max
        any_done = self._any_done
        done = self._prev_done
        idx = np.flatnonzero(done) if any_done else None
        k = core.k
        if idx is not None:  # their step is discarded: run it on a row they already hold
            if core.stepper is None:
                sj = core.slot_j[idx]
                k = k.copy()
                k[idx] = np.where(sj >= 0, sj * CHUNK, core.k0[idx])
            else:
                k = np.where(done, 0, k)
                assert core.nl_state is not None
                core.nl_state[idx] = core.stepper.initial(np.zeros((idx.size, core.n)))
        fast = self._fast
        x = fast.advance(k, u, idx, done if any_done else None)
        k = k + 1
        cost_state, cost_control = fast.costs(x, u)
        reward = fast.reward(cost_state, cost_control, spec.dt)
        terminated, any_term = fast.outside(x)
        truncated, any_trunc = fast.truncations(k, terminated)
        core.x, core.k = x, k
        if idx is not None:
            core.reset(idx, [self._no_options] * idx.size)
            for arr in (reward, cost_state, cost_control, u):
                arr[idx] = 0.0
            terminated[idx] = False
            truncated[idx] = False
            any_term = bool(terminated.any())
            any_trunc = bool(truncated.any())
        if any_term or any_trunc:
            self._prev_done, self._any_done = terminated | truncated, True
        else:  # an array only ever cleared: no copy of the flags needed
            self._prev_done, self._any_done = self._none_done, False
        if self.render_mode is not None:
            if idx is not None:
                self._starts[idx] = len(self._history)
            self._record(np.where(done[:, None], math.nan, u) if any_done else u)
        obs = fast.observe(any_term, terminated)
        mask = self._mask
        info = {"cost_state": cost_state, "cost_control": cost_control,
                "state": fast.state(), "t": fast.time(), "controls": u,
                "_cost_state": mask, "_cost_control": mask, "_state": mask, "_t": mask,
                "_controls": mask}
        if self._elevon:
            info["delta_e"], info["_delta_e"] = u[:, 0], mask
        return obs, reward, terminated, truncated, info

    def render(self) -> tuple[NDArray[np.uint8], ...] | None:
        """One ``(H, W, 3)`` uint8 frame per sub-environment (``rgb_array``)."""
        if self.render_mode is None:
            from gymnasium import logger

            logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        from hypergym.envs.render import episode_frame, renderer_for

        if self._renderer is None:
            self._renderer = renderer_for(self.config)
        frames = []
        for i in range(self.num_envs):
            hist = [(float(t[i]), x[i], u[i]) for t, x, u in self._history[self._starts[i]:]]
            frames.append(episode_frame(self._renderer, self.config, hist, int(self.core.k[i]),
                                        f"env {i}   "))
        return tuple(frames)

    def close_extras(self, **kwargs: Any) -> None:
        """Release the renderer."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # -------------------------------------------------------------------------- internals
    def _time(self) -> FloatArray:
        return np.asarray(self.config.t0 + self.core.k * self.config.dt, dtype=np.float64)

    def _split_options(self, options: dict[str, Any] | None) -> list[dict[str, Any] | None]:
        """Per-env option dicts: a value is shared, or one per env along the first axis."""
        N = self.num_envs
        opts = options_dict(options)
        if not opts:
            return [None] * N
        per_env: list[dict[str, Any] | None] = [{} for _ in range(N)]
        for key, value in opts.items():
            arr = np.asarray(value, dtype=object)
            per = arr.shape[:1] == (N,) and arr.ndim == (2 if key == "initial_state" else 1)
            for i in range(N):
                per_env[i][key] = arr[i] if per else value  # type: ignore[index]
        return per_env

    def _record(self, u: FloatArray) -> None:
        self._history.append((self._time(), self.core.x.copy(), u.copy()))
