r"""The per-step path of the native vector env, with its per-spec arrays prepared once.

A step of a vector env of a few tens of sub-environments costs in numpy call overhead, not in
arithmetic: each call on arrays of ``N`` rows costs about a microsecond whatever ``N``. So
:class:`BatchStep` computes what :class:`~hypergym.envs.core.LTVCore`'s methods compute, with
the same floating-point operations on every element (so the same bits), in fewer calls:

* A two-state plant's step ``y_i = sum_j r_ij z_j`` (:func:`~hypergym.envs.kernels.
  pair_advance`) forms all its products in one multiplication of the entries laid out
  ``(2, c, N)`` by the inputs ``z`` laid out ``(c, N)``, then adds them up column by column in
  the kernel's order; its costs ``q0 x0 x0 + q1 x0 x1 + q2 x1 x1`` and ``r u u`` likewise form
  their four products in two multiplications of gathered rows.
* What only changes at a reset is kept as Python numbers: the steps every sub-environment can
  still take before one of them can truncate, or leave its chunk of own transitions, or its
  interval of the gust filters (each sub-environment advances one step per step). While such a
  margin lasts, the per-step test it stands for is skipped (its result is known: no
  truncation, the chunks and the interval in hand); at its end the core's own method runs.
  :attr:`LTVCore.generation` says when a reset has made them stale.
* Where no state has left its divergence limits (one count), the flags are fresh zeros and the
  observation is written straight into its float32 row: without sensor noise the bounds then
  need no clipping (:attr:`LTVCore.inside_observed_inside`), and a float64 product stored into
  float32 is rounded once, as the assignment of the float64 array rounds it.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from hypergym.envs import jit
from hypergym.envs.core import LTVCore
from hypergym.models.discretize import CHUNK

__all__ = ["BatchStep"]

FloatArray = NDArray[np.float64]

_FAR = 1 << 62
"""A margin that never runs out."""


class BatchStep:
    """One step of every sub-environment of a vector env's core (module notes).

    Parameters
    ----------
    core : LTVCore
        The vector env's core (``per_env_chunks=True``).
    max_episode_steps : int or None
        The vector env's time limit.
    """

    def __init__(self, core: LTVCore, max_episode_steps: int | None) -> None:
        spec = core.spec
        self.core = core
        self.max_steps = max_episode_steps
        N, n, m = core.n_envs, core.n, core.m
        self.times = spec.t0 + np.arange(spec.n_steps + 1) * spec.dt
        """``t0 + k dt`` of every step ``k``: the vector env's times, elementwise alike."""
        self.limits = spec.limits
        self.lim_rows = spec.limits[:, None]
        self.to_obs = spec.to_obs
        self.no_clip = core.inside_observed_inside
        self.words = core.n in (2, 4, 8)
        n_w = core.gust_cols.size
        self.gust_all_cols = bool(np.array_equal(core.gust_cols, np.arange(n_w))) if (
            core.gusts is not None and n_w == len(core.gusts.tables.channels)) else False
        self.pair = core.pair and core.stepper is None
        if self.pair:
            c = n + m + n_w
            self.c = c
            # [x0, x1, u..., w...] of every sub-environment; its first two rows are the state
            # (the core's x is their transpose, so a step writes its state there in place)
            self.z = np.zeros((c, N))
            self.x_view = self.z[:2].T
            self.T3: FloatArray | None = None
            self.pair_cost = core.r_pair is not None and core.q_pair is not None
            if self.pair_cost:
                assert core.q_pair is not None and core.r_pair is not None
                q0, q1, q2 = core.q_pair
                # G[i, j] = (W_ij z_i) z_j over [x0, x1, u]: (q0 x0) x0, (q1 x0) x1, (q2 x1) x1
                # and (r u) u among them, in two multiplications (the others are unused)
                self.weights = np.array([[q0, q1, 0.0], [0.0, q2, 0.0], [0.0, 0.0, core.r_pair]]
                                        )[:, :, None]
        # the compiled step (hypergym.envs.jit), for a two-state plant with one input
        self.jit = jit.ENABLED and self.pair and self.pair_cost and m == 1
        self.fresh = False
        """Whether the last :meth:`advance` was compiled: its costs, flags, observation and
        time are in hand (:attr:`done_step`)."""
        self.done_step: tuple[Any, ...] = ()
        if self.jit:
            spec_noise = spec.sensor_noise if core.sensor is not None else None
            self.noisy = spec_noise is not None
            # writable copies: a read-only array would be another type (another compilation)
            self.s = (np.array(np.broadcast_to(np.asarray(spec_noise, float), (n,)))
                      if spec_noise is not None else np.zeros(n))
            self.no_noise = np.zeros((1, n))
            self.no_gusts = np.zeros((N, 0))
            assert core.q_pair is not None and core.r_pair is not None
            self.q = (*core.q_pair, core.r_pair)
            self.limits_c = np.array(spec.limits, dtype=np.float64)
            self.to_obs_c = np.array(spec.to_obs, dtype=np.float64)
            self.M: FloatArray | None = None  # the nominal transitions, at the first step
            self.slots = core.slots
            self.div = np.array(core.divisors, dtype=np.float64)
            self.cols = (np.ascontiguousarray(core.gust_cols, dtype=np.intp) if core.gusts
                         is not None else np.zeros(0, dtype=np.intp))
        self.gen = -1
        self.own = np.empty(0, dtype=np.intp)
        self.until_end = 0
        self.chunk_left = 0
        self.interval_left = 0
        self.interval = 0

    # ------------------------------------------------------------------------ margins
    def _refresh(self) -> None:
        """Recompute what only changes at a reset (after one, or at the first step)."""
        core = self.core
        self.gen = core.generation
        self.own = np.flatnonzero(~core.is_nominal)
        self.chunk_left = 0 if self.own.size else _FAR
        self.interval_left = 0
        # the steps left before one of the sub-environments can truncate (core.truncations)
        end = np.full(core.n_envs, _FAR, dtype=np.int64)
        if core.own_end.any():
            end = np.where(core.own_end, core.k_end, end)
        if self.max_steps is not None:
            end = np.minimum(end, core.k0 + self.max_steps)
        self.until_end = int((end - core.k).min())

    def _chunks(self, k: NDArray[np.intp]) -> NDArray[np.intp]:
        """:meth:`LTVCore._own_chunks`, skipped while every own chunk in hand lasts."""
        if self.chunk_left > 0:
            return self.own
        own = self.core._own_chunks(k)
        self.chunk_left = int((CHUNK - k[own] % CHUNK).min()) if own.size else _FAR
        return own

    def _interval(self, k: NDArray[np.intp]) -> int | None:
        """The gust interval shared by every sub-environment at ``k``, or None."""
        if self.interval_left > 0:
            return self.interval
        assert self.core.gusts is not None
        tab = self.core.gusts.tables
        spi, last = tab.steps_per_interval, tab.Ad_T.shape[0] - 1
        j = np.minimum(k // spi, last)
        j0 = int(j[0])
        if not bool(np.all(j == j0)):
            return None
        self.interval = j0
        # the last interval lasts to the end of the grid; the others to their last step
        self.interval_left = _FAR if j0 == last else int(((j0 + 1) * spi - k).min())
        return j0

    # -------------------------------------------------------------------------- stepping
    def advance(self, k: NDArray[np.intp], u: FloatArray, blank: NDArray[np.intp] | None,
                done: NDArray[np.bool_] | None) -> FloatArray:
        """The states ``(N, n)`` after one step from ``k`` (``blank``: discarded rows).

        Draws the gusts' driving noise of the rows not ``done``, as
        :meth:`LTVCore.advance_gusts` does.
        """
        core = self.core
        if self.gen != core.generation:
            self._refresh()
        self.fresh = False
        if self.jit and blank is None:
            return self._compiled(k, u)
        if blank is not None:  # rows moved to steps of their choice: no margin holds
            self.chunk_left = self.interval_left = 0
        w = None
        gusts = core.gusts
        j0 = None
        if gusts is not None:
            j0 = self._interval(k)
            g = gusts.value_at(j0, k)
            if not self.gust_all_cols:
                g = g[:, core.gust_cols]
            w = g / core.divisors.take(k, axis=0)
        if core.stepper is not None:
            x = core.advance(k, u, w, blank)
        elif self.pair:
            x = self._pair(k, u, w, blank)
        else:
            M = core.nominal.array().take(k, axis=0)
            own = self._chunks(k)
            if own.size:
                M[own] = core.slots[own, k[own] % CHUNK]
            x = core.apply(M, u, w, blank)
        if gusts is not None and core.gust_noise is not None:
            if done is not None:
                active = np.flatnonzero(~done)
                noise = np.zeros((core.n_envs, gusts.n_states))
                noise[active] = core.gust_noise.next(core.rngs, active)
            else:
                noise = core.gust_noise.next(core.rngs)
            gusts.step_at(j0, k, noise)
        self.chunk_left -= 1
        self.interval_left -= 1
        return x

    def _compiled(self, k: NDArray[np.intp], u: FloatArray) -> FloatArray:
        """:meth:`advance` without discarded rows, in one compiled call (:mod:`~hypergym.envs.jit`).

        The gusts' products and every draw stay numpy's, in the numpy path's order: the gusts
        at ``k``, their driving noise and filter step, then (at the observation) the sensor
        noise, which nothing in between draws from the same generators.
        """
        core = self.core
        N = core.n_envs
        gusts = core.gusts
        g = self.no_gusts
        if gusts is not None:
            j0 = self._interval(k)
            g = gusts.value_at(j0, k)
            if core.gust_noise is not None:
                gusts.step_at(j0, k, core.gust_noise.next(core.rngs))
        z = self.z
        if core.x is not self.x_view:  # a state of the core's own (before the first step)
            z[:2] = core.x.T
        self._chunks(k)  # the own chunks loaded into the slots
        noise = self.no_noise
        if self.noisy:
            assert core.sensor is not None
            noise = core.sensor.next(core.rngs)
        spec = core.spec
        obs = np.empty((N, spec.schedule_rows.shape[1]), dtype=np.float32)
        cs, cc, rw, t = np.empty(N), np.empty(N), np.empty(N), np.empty(N)
        state = np.empty((N, 2))
        q0, q1, q2, r = self.q
        if self.M is None:
            self.M = np.ascontiguousarray(core.nominal.array())
        inside = jit.pair_step(self.M, self.slots, core.is_nominal, k, CHUNK, z, u, g, self.cols,
                               self.div, q0, q1, q2, r, spec.dt, self.limits_c, self.to_obs_c,
                               self.noisy, noise, self.s, core._high, core._low,
                               spec.schedule_rows, self.times, obs, cs, cc, rw, state, t)
        self.fresh = True
        self.done_step = (cs, cc, rw, bool(inside), obs, state, t)
        self.chunk_left -= 1
        self.interval_left -= 1
        return self.x_view

    def _pair(self, k: NDArray[np.intp], u: FloatArray, w: FloatArray | None,
              blank: NDArray[np.intp] | None) -> FloatArray:
        """:meth:`LTVCore._pair`: all products in one multiplication, the state into ``z``."""
        core = self.core
        T3 = self.T3
        if T3 is None:
            T = core.entries()
            T3 = self.T3 = T.reshape(2, self.c, T.shape[1])
        z = self.z
        m = core.m
        if core.x is not self.x_view:  # a state of the core's own (before the first step)
            z[:2] = core.x.T
        z[2:2 + m] = u.T
        if w is not None:
            z[2 + m:] = w.T
        if blank is not None and blank.size:
            z[:, blank] = 0.0
        own = self._chunks(k)
        if own.size == core.n_envs:  # every one on its own transitions (randomised)
            R = np.multiply(core.slots[own, k % CHUNK].transpose(1, 2, 0), z)
        else:
            R = T3.take(k, axis=2)  # (2, c, N)
            if own.size:
                R.reshape(2 * self.c, -1)[:, own] = core.slots[own, k[own] % CHUNK].reshape(
                    own.size, -1).T
            np.multiply(R, z, out=R)
        # r_0 x0 + r_1 x1, then + r_j v_j for each input and gust, as pair_advance adds; the
        # products are formed, so the state rows of z take the new state
        y = z[:2]
        np.add(R[:, 0], R[:, 1], out=y)
        for j in range(2, self.c):
            y += R[:, j]
        return self.x_view

    def costs(self, x: FloatArray, u: FloatArray) -> tuple[FloatArray, FloatArray]:
        """:meth:`LTVCore.costs` of the states just computed by :meth:`advance`."""
        if self.fresh:
            return self.done_step[0], self.done_step[1]
        if not (self.pair and self.pair_cost):
            return self.core.costs(x, u)
        z = self.z[:3]  # [x0, x1, u] after the step: x is its transpose
        G = np.multiply(self.weights, z[:, None])
        G *= z[None]
        cost_state = G[0, 0] + G[0, 1]
        cost_state += G[1, 1]
        return cost_state, G[2, 2]

    def outside(self, x: FloatArray) -> tuple[NDArray[np.bool_], bool]:
        """:meth:`LTVCore.outside` and whether any is: zeros after one count if none is."""
        if self.fresh:
            if self.done_step[3]:
                return np.zeros(x.shape[0], dtype=bool), False
            return self.core.outside(x), True
        inside = np.abs(x) <= self.limits
        if np.count_nonzero(inside) == inside.size and not self.core.nl_outside.any():
            return np.zeros(x.shape[0], dtype=bool), False
        return self.core.outside(x), True

    def truncations(self, k: NDArray[np.intp], terminated: NDArray[np.bool_]
                    ) -> tuple[NDArray[np.bool_], bool]:
        """:meth:`LTVCore.truncations` after the step to ``k``, and whether any is."""
        self.until_end -= 1
        if self.until_end > 0:
            return np.zeros(k.shape, dtype=bool), False
        truncated = self.core.truncations(k, terminated, self.max_steps)
        return truncated, bool(truncated.any())

    def observe(self, any_outside: bool, terminated: NDArray[np.bool_]) -> NDArray[np.float32]:
        """:meth:`LTVCore.observe` of every sub-environment after the step."""
        core = self.core
        spec = core.spec
        if self.fresh:  # the compiled step's, valid unless a row without noise needs clipping
            if self.noisy or not (any_outside or not self.no_clip):
                return self.done_step[4]
            return core.observe(beyond=np.flatnonzero(terminated))
        if core.sensor is not None and spec.sensor_noise is not None:
            # x + s * noise, scaled, clipped in float64 and rounded once on storing: the
            # operations of LTVCore.observe, in place (a sum or product in either order)
            v = core.sensor.next(core.rngs) * spec.sensor_noise
            v += core.x
            v *= self.to_obs
            np.fmin(v, core._high, out=v)
            obs = spec.schedule_rows.take(core.k, axis=0)
            np.maximum(v, core._low, out=obs[:, :core.n])
            return obs
        if any_outside or not self.no_clip:
            return core.observe(beyond=np.flatnonzero(terminated))
        obs = spec.schedule_rows.take(core.k, axis=0)
        # inside the limits, nothing to clip: the float64 products rounded once on storing
        np.multiply(core.x, self.to_obs, out=obs[:, :core.n])
        return obs

    def reward(self, cost_state: FloatArray, cost_control: FloatArray, dt: float
               ) -> FloatArray:
        """``-(cost_state + cost_control) dt``."""
        if self.fresh:
            return self.done_step[2]
        reward = cost_state + cost_control
        np.negative(reward, out=reward)
        reward *= dt
        return reward

    def state(self) -> FloatArray:
        """A copy of the core's states after the step."""
        if self.fresh:
            return self.done_step[5]
        return self.core.x.copy()

    def time(self) -> FloatArray:
        """``t0 + k dt`` of every sub-environment (s)."""
        if self.fresh:
            return self.done_step[6]
        return np.asarray(self.times.take(self.core.k), dtype=np.float64)
