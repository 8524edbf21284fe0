"""The one scalar environment of hypergym: an :class:`~hypergym.envs.spec.EnvSpec` over a plant.

:class:`LTVEnv` is a Gymnasium env over a batched core of one environment
(:class:`~hypergym.envs.core.LTVCore`) fed its ``np_random``. Each registered id subclasses it
with its parameter dataclass (``params_type``) and its documentation; the env itself owns no
physics.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar, cast

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from hypergym.envs.core import LTVCore
from hypergym.envs.kernels import (
    einsum_order_holds,
    float_inside,
    float_matvec,
    float_observer,
    float_quadratic,
    pair_advance,
    step_tuples,
)
from hypergym.envs.spec import EnvParams, EnvSpec
from hypergym.envs.validate import as_actions

__all__ = ["LTVEnv", "check_render_mode"]

FloatArray = NDArray[np.float64]
_NO_CHUNK = -(1 << 62)
"""First step of the chunk in hand before any is loaded (no step falls in its range)."""


def check_render_mode(render_mode: Any, modes: list[str]) -> str | None:
    """``render_mode`` if it is None or one of ``modes``, else ValueError naming it."""
    if render_mode is not None and render_mode not in modes:
        raise ValueError(f"render_mode must be None or one of {modes}, got {render_mode!r}")
    return render_mode


class LTVEnv(gym.Env[NDArray[np.float32], NDArray[np.float32]]):
    """A scalar environment over a plant and a spec (subclasses document each id).

    Parameters
    ----------
    render_mode : {None, "rgb_array", "human"}
        Rendering.
    **kwargs
        The make-kwargs, fields of ``params_type``.
    """

    params_type: ClassVar[type[EnvParams]] = EnvParams
    # Gymnasium defines ``metadata`` as a plain class-level dict; ``render_fps`` is 1 / dt
    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}  # noqa: RUF012

    def __init__(self, *, render_mode: str | None = None, **kwargs: Any) -> None:
        self.render_mode = check_render_mode(render_mode, self.metadata["render_modes"])
        self.params = self.params_type.from_kwargs(**kwargs)
        spec: EnvSpec = self.params.spec()
        self.config = spec
        self.metadata = {**self.metadata, "render_fps": 1.0 / spec.dt}
        self.observation_space = cast("gym.Space[NDArray[np.float32]]", spec.observation_space())
        self.action_space = cast("gym.Space[NDArray[np.float32]]", spec.action_space())
        self.core = LTVCore(spec, 1, per_env_chunks=False)
        self._fast = self.core.pair and self.core.stepper is None and spec.n_actions == 1
        # other linear plants step on Python floats too, where the floats can round as the
        # batched kernels do (hypergym.envs.kernels)
        self._floats = (not self._fast and self.core.stepper is None
                        and einsum_order_holds())
        self._m = spec.n_actions
        if self._floats:
            n = spec.n_states
            self._matvec = float_matvec(n, n + self._m + len(self.core.gust_cols))
            self._cost_x = float_quadratic(spec.Q)
            self._cost_u = float_quadratic(spec.R)
            self._inside = float_inside(spec.limits)
        self._measure = float_observer(spec.to_obs, spec.obs_high_states)
        self._t0, self._dt = spec.t0, spec.dt
        self._rows_obs = spec.schedule_rows
        self._elevon = spec.n_actions == 1 and spec.plant.inputs[0].name == "d_delta_e"
        if self._fast:
            assert self.core.q_pair is not None and self.core.r_pair is not None
            self._q_pair, self._r_pair = self.core.q_pair, self.core.r_pair
        self._u_max = spec.u_max.tolist()
        self._lim = spec.limits.tolist()
        self._obs_high = spec.obs_high_states.tolist()
        self._to_obs = spec.to_obs.tolist()
        self._noise = None if spec.sensor_noise is None else spec.sensor_noise.tolist()
        self._rows: list[Any] = []
        self._rows_j = -1
        self._rows_k0 = _NO_CHUNK
        self._rows_of: Any = None
        self._chunk_steps = 1
        self._k = 0
        self._k_end = spec.n_steps
        self._own_end = spec.signals_end
        self._x: Any = (0.0, 0.0)
        self._done: str | None = "call reset() before step()"
        self._history: list[tuple[float, FloatArray, FloatArray]] = []
        self._renderer: Any = None

    # ------------------------------------------------------------------------- properties
    @property
    def n_steps(self) -> int:
        """Control steps of the episode grid (to the end of the nominal)."""
        return self.config.n_steps

    @property
    def state(self) -> FloatArray:
        """True state perturbations (SI, the plant's order)."""
        if self._fast or self._floats:
            return np.array(self._x, dtype=np.float64)
        return self.core.x[0].copy()

    @property
    def time(self) -> float:
        """Current time along the profile (s)."""
        return self._t0 + self._k * self._dt

    @property
    def scales(self) -> tuple[float, ...]:
        """Scale factors of the current episode (order of the plant's ``scale_keys``)."""
        return tuple(float(s) for s in self.core.scales[0])

    def transitions(self) -> tuple[FloatArray, FloatArray]:
        """Discrete model of the current episode: ``Phi (n_steps, n, n)``, ``Gamma``.

        ``x_{k+1} = Phi_k x_k + Gamma_k [u; w]_k`` with ``u`` the inputs in action order (SI)
        and ``w`` the plant's gusts (if turbulence is on), for the current episode's scale
        factors (linear fidelity), over the whole grid.
        """
        return self.core.trans[0].table()

    # ------------------------------------------------------------------------------- API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Start an episode (see ``## Starting State``)."""
        super().reset(seed=seed)
        spec, core = self.config, self.core
        opts = spec.parse_options(options)
        core.rngs = [self.np_random]
        core.reset(core.all, [opts])
        self._k = int(core.k[0])
        self._k_end = int(core.k_end[0])
        self._own_end = bool(core.own_end[0])
        self._x = tuple(core.x[0].tolist())
        if core.trans[0] is not self._rows_of:  # the chunk in hand is of other transitions
            self._rows_of = core.trans[0]
            self._rows_j = -1
            self._rows_k0 = _NO_CHUNK
            self._chunk_steps = core.trans[0].steps_per_chunk
        self._done = None
        t = self.time
        if self.render_mode is not None:
            self._history = [(t, core.x[0].copy(), np.full(spec.n_actions, math.nan))]
        info = {"state": self.state, "t": t,
                "scales": dict(zip(spec.plant.scale_keys, self.scales, strict=True))}
        obs = self._observe()
        if self.render_mode == "human":
            self.render()
        return obs, info

    def step(self, action: NDArray[np.float32]
             ) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """Apply one command for ``dt`` (see the class docstring).

        Raises
        ------
        ValueError
            For an action that is not ``m`` real, finite numbers (named).
        RuntimeError
            Before the first :meth:`reset`, after a termination or truncation, and at the end
            of the profile.
        """
        k = self._k
        if self._done is None and k < self._k_end:
            if self._fast:
                return self._step_fast(k, action)
            if self._floats:
                return self._step_floats(k, action)
        elif self._done is not None:
            raise RuntimeError(self._done)
        if k >= self._k_end:
            raise RuntimeError(
                f"the episode has reached the end of the profile (t={self.time:.6g} s, {k} "
                f"steps of dt={self._dt} s); call reset(). If a TimeLimit let this step "
                f"through, pass max_episode_steps={k - int(self.core.k0[0])} to gym.make")
        u = self._inputs(action)
        ua = np.array(u)[None]
        x, cost_state, cost_control = self._step_batched(k, u, ua)
        terminated = bool(self.core.nl_outside[0])  # a free state of the 6-DoF mode
        for xi, li in zip(x, self._lim, strict=True):
            if not abs(xi) <= li:  # a NaN terminates as well
                terminated = True
                break
        k += 1
        self._k = k
        truncated = self._own_end and k >= self._k_end and not terminated
        if terminated or truncated:
            self._mark_done(terminated)
        t = self._t0 + k * self._dt
        controls = ua[0]
        info = {"cost_state": cost_state, "cost_control": cost_control, "state": np.array(x),
                "t": t, "controls": controls}
        if self._elevon:
            info["delta_e"] = u[0]
        if self.render_mode is not None:
            self._history.append((t, np.array(x), controls))
            if self.render_mode == "human":
                self.render()
        return self._observe(), -(cost_state + cost_control) * self._dt, terminated, truncated, info

    def render(self) -> NDArray[np.uint8] | None:
        """Render the episode so far (``rgb_array``: an ``(H, W, 3)`` uint8 frame)."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode="
                            "'rgb_array' or 'human' to gym.make")
            return None
        from hypergym.envs.render import episode_frame

        if self._renderer is None:
            from hypergym.envs.render import renderer_for

            self._renderer = renderer_for(self.config)
        if self.render_mode == "human" and not self._renderer.can_show():
            return None
        image = episode_frame(self._renderer, self.config, self._history, self._k)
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
    def _inputs(self, action: Any) -> list[float]:
        """The inputs (SI) of a normalised action, clipped to ``[-1, 1]`` first."""
        a = action if type(action) is np.ndarray else np.asarray(action)
        if a.dtype.kind not in "fiu" or a.size != self._m:
            a = as_actions(action, (self._m,))  # raises, naming what is wrong
        vals = a.ravel().tolist()
        u = []
        for v, umax in zip(vals, self._u_max, strict=True):
            if not math.isfinite(v):
                raise ValueError(f"action {action!r} is not finite: NaN or inf is not a valid "
                                 "command")
            u.append((-1.0 if v < -1.0 else (1.0 if v > 1.0 else v)) * umax)
        return u

    def _step_batched(self, k: int, u: list[float], ua: FloatArray
                      ) -> tuple[list[float], float, float]:
        core = self.core
        kk = core.k
        kk[0] = k
        w = core.gust_input(kk)
        if core.stepper is None:
            c = self._chunk_steps
            j = k // c
            if j != self._rows_j:
                self._chunk = core.trans[0].chunk(j)
                self._rows_j = j
            i = k % c
            x = core.apply(self._chunk[i:i + 1], ua, w)
        else:
            x = core.advance(kk, ua, w)
        core.advance_gusts(kk)
        core.x = x
        kk[0] = k + 1
        cost_state, cost_control = core.costs(x, ua)
        return x[0].tolist(), float(cost_state[0]), float(cost_control[0])

    def _step_fast(self, k: int, action: Any
                   ) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """:meth:`step` of a two-state plant with one input, on Python floats.

        The kernels of the batched core (:mod:`hypergym.envs.kernels`: ``pair_advance``,
        ``pair_cost``) and :meth:`_row` written out on floats, in their order of operations:
        the same numbers (the reference and vector-equals-scalar tests hold them equal), and
        about 5 % faster than calling them, on the env's hottest path.
        """
        if type(action) is np.ndarray and action.dtype.kind == "f" and action.size == 1:
            cmd = action.item()
        else:
            a = np.asarray(action)
            if a.dtype.kind not in "fiu" or a.size != 1:
                a = as_actions(action, (1,))  # raises, naming what is wrong
            cmd = float(a.item())
        if not -math.inf < cmd < math.inf:
            raise ValueError(f"action {action!r} is not finite: NaN or inf is not a valid "
                             "command")
        u = (-1.0 if cmd < -1.0 else (1.0 if cmd > 1.0 else cmd)) * self._u_max[0]
        i = k - self._rows_k0
        if not 0 <= i < self._chunk_steps:
            self._load_rows(k)
            i = k - self._rows_k0
        x0, x1 = self._x
        core = self.core
        if core.gusts is None:  # pair_advance with one input, unrolled
            a0, a1, a2, b0, b1, b2 = self._rows[i]
            y0 = a0 * x0 + a1 * x1 + a2 * u
            y1 = b0 * x0 + b1 * x1 + b2 * u
        else:
            r = self._rows[i]
            w = len(r) // 2
            kk = core.k
            kk[0] = k
            v = [u, *(core.gusts.value(kk)[0, core.gust_cols] / core.divisors[k]).tolist()]
            core.advance_gusts(kk)
            y0, y1 = pair_advance(r[:w], r[w:], x0, x1, v)
        self._x = (y0, y1)
        k += 1
        self._k = k  # (the core's step index is only read through the gusts, set above)
        q = self._q_pair  # pair_cost, written out
        cost_state = q[0] * y0 * y0 + q[1] * y0 * y1 + q[2] * y1 * y1
        cost_control = self._r_pair * u * u
        lim = self._lim
        terminated = not (abs(y0) <= lim[0] and abs(y1) <= lim[1])
        truncated = self._own_end and k >= self._k_end and not terminated
        if terminated or truncated:
            self._mark_done(terminated)
        t = self._t0 + k * self._dt
        state = np.array((y0, y1))
        controls = np.array((u,))
        info = {"cost_state": cost_state, "cost_control": cost_control, "state": state,
                "t": t, "controls": controls, "delta_e": u}
        if self.render_mode is not None:
            self._history.append((t, state.copy(), controls))
            if self.render_mode == "human":
                self.render()
        return (self._observe_pair(), -(cost_state + cost_control) * self._dt, terminated,
                truncated, info)

    def _step_floats(self, k: int, action: Any
                     ) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """:meth:`step` of a linear plant of any size, on Python floats.

        The rows of the transitions as tuples and :func:`~hypergym.envs.kernels.float_matvec`,
        which rounds as the vector env's einsum kernel does, several times faster than numpy
        on one-row arrays.
        """
        u = self._inputs(action)
        core = self.core
        row = self._row(k)
        z = [*self._x, *u]
        if core.gusts is not None:
            kk = core.k
            kk[0] = k
            z += (core.gusts.value(kk)[0, core.gust_cols] / core.divisors[k]).tolist()
            core.advance_gusts(kk)
        y = self._x = self._matvec(row, z)
        k += 1
        self._k = k
        cost_state, cost_control = self._cost_x(y), self._cost_u(u)
        terminated = not self._inside(y)
        truncated = self._own_end and k >= self._k_end and not terminated
        if terminated or truncated:
            self._mark_done(terminated)
        t = self._t0 + k * self._dt
        state = np.array(y)
        controls = np.array(u)
        info = {"cost_state": cost_state, "cost_control": cost_control, "state": state,
                "t": t, "controls": controls}
        if self._elevon:
            info["delta_e"] = u[0]
        if self.render_mode is not None:
            self._history.append((t, state.copy(), controls))
            if self.render_mode == "human":
                self.render()
        return self._observe(), -(cost_state + cost_control) * self._dt, terminated, truncated, info

    def _row(self, k: int) -> tuple[float, ...]:
        """``[Phi_k, Gamma_k]`` as one flat tuple of floats (row order), from the chunk held."""
        i = k - self._rows_k0
        if not 0 <= i < self._chunk_steps:
            self._load_rows(k)
            i = k - self._rows_k0
        return self._rows[i]

    def _load_rows(self, k: int) -> None:
        """Hold the chunk of the transitions that step ``k`` is in, as :func:`step_tuples`."""
        c = self._chunk_steps
        j = k // c
        self._rows = step_tuples(self.core.trans[0].chunk(j))
        self._rows_k0 = j * c

    def _mark_done(self, terminated: bool) -> None:
        if terminated:
            self._done = (f"the episode has terminated (a state left its divergence limits at "
                          f"t={self.time:.6g} s); call reset()")
        else:
            self._done = (f"the episode has been truncated at its end (t={self.time:.6g} s); "
                          f"call reset()")

    def _observe_pair(self) -> NDArray[np.float32]:
        """:meth:`_observe` unrolled for two states (half its time, on the hot path)."""
        x0, x1 = self._x
        noise = self._noise
        if noise is not None:
            core = self.core
            z = core.sensor.next(core.rngs)[0]  # type: ignore[union-attr]
            x0, x1 = x0 + noise[0] * float(z[0]), x1 + noise[1] * float(z[1])
        la, lq = self._obs_high
        a, q = x0 * self._to_obs[0], x1 * self._to_obs[1]
        obs = self._rows_obs[self._k].copy()
        # clip to the bounds (a NaN, only possible in a diverged nonlinear run, maps to +la)
        a = a if a <= la else la
        q = q if q <= lq else lq
        obs[0] = a if a >= -la else -la
        obs[1] = q if q >= -lq else -lq
        return obs

    def _observe(self) -> NDArray[np.float32]:
        """The observation on Python floats: the same operations as the core's ``observe``."""
        if self._fast:
            return self._observe_pair()
        core = self.core
        x = self._x if self._floats else core.x[0].tolist()
        if self._noise is not None and core.sensor is not None:
            z = core.sensor.next(core.rngs)[0].tolist()
            x = [xi + si * zi for xi, si, zi in zip(x, self._noise, z, strict=True)]
        obs = self._rows_obs[self._k].copy()
        obs[:len(x)] = self._measure(x)
        return obs
