r"""The batched core of every hypergym environment: ``N`` copies of one spec over one plant.

:class:`LTVCore` holds, for ``N`` environments, what changes along an episode: the state
perturbations, the step index and the episode's end, the scale factors and their transitions,
the Dryden filter states, the measurement noise and each environment's random generator. The
scalar env (:class:`~hypergym.envs.ltv_env.LTVEnv`) is a core of one environment fed its
``np_random``; the native vector env (:class:`~hypergym.envs.ltv_vector.LTVVectorEnv`) is a
core of ``N`` fed one generator per sub-environment. Neither owns an equation.

Step
----
Step ``k`` runs from ``t_k`` to ``t_{k+1}`` with the inputs ``u`` and gusts ``w`` held:
``x_{k+1} = [Phi_k, Gamma_k] [x_k; u_k; w_k]`` with the exact zero-order hold of the plant's
step-midpoint matrices (:mod:`hypergym.models.discretize`), or the plant's nonlinear stepper
in the nonlinear-fidelity mode. The reward is ``-(x_{k+1}' Q x_{k+1} + u_k' R u_k) dt``; the
environment terminates when a state leaves its divergence limits (or is NaN).

Arithmetic kernels
------------------
Row ``i`` of every batched result depends on row ``i`` of the inputs only, through one fixed
sequence of floating-point operations whatever ``N``, so ``N`` environments reproduce ``N``
environments of one bit for bit. Two kernels do this:

* two-state plants (the re-entry pitch plant): the products are written out entry by entry
  (:mod:`hypergym.envs.kernels`), as plain operators that work alike on Python floats and on
  numpy columns; the scalar env runs them on floats, which is several times faster than numpy
  on one-element arrays. Gust filters use one BLAS product per row.
* larger plants: ``np.einsum``'s loops (never one BLAS call over the batch, whose ``gemm``
  rounds differently from ``gemv``).

The two kernels round differently from each other; each plant keeps its own, so that every
environment reproduces its reference rollouts (``tests/data``).

Randomness
----------
Every random quantity of environment ``i`` comes from its own generator, in one order: at a
reset the scale factors, the start of a task window, the initial state and the stationary gust
state; then, step by step, the gusts' driving noise and the sensor noise, each drawn in blocks
(:class:`~hypergym.envs.noise.NormalStreams`). So environment ``i`` of a vector env is, bit
for bit, a scalar env reset with the same seed and given the same actions.

Transitions
-----------
Environments at the nominal scale factors share the process-wide transitions of the plant
(:func:`nominal_transitions`); drawn or fixed scale factors get their own
:class:`~hypergym.models.discretize.LazyTransitions`, discretised chunk by chunk as the episode
reaches them (a vector env keeps only each sub-environment's current chunk).
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hypergym.envs.gusts import BatchedGusts, dryden_tables
from hypergym.envs.kernels import (
    diagonal_quadratic,
    einsum_order_holds,
    pair_advance,
    pair_cost,
    quadratic_rows,
    step_rows,
)
from hypergym.envs.noise import NormalStreams
from hypergym.envs.randomization import draw_scales
from hypergym.envs.spec import EnvSpec, ResetOptions
from hypergym.models.discretize import CHUNK, LazyTransitions, transition_rows
from hypergym.models.plant import LTVPlant

__all__ = ["PAIR_CHUNK", "LTVCore", "nominal_transitions", "transitions"]

FloatArray = NDArray[np.float64]


@lru_cache(maxsize=64)
def nominal_transitions(plant: LTVPlant, with_gusts: bool) -> LazyTransitions:
    """The plant's transitions at the nominal scale factors, shared in the process."""
    return transitions(plant, plant.nominal_scales, with_gusts)


PAIR_CHUNK = 512
"""Steps per chunk of a two-state plant's own transitions in a scalar env: its closed-form ZOH
costs little per step and much per call."""


def transitions(plant: LTVPlant, scales: tuple[float, ...], with_gusts: bool,
                cache: bool = True) -> LazyTransitions:
    """The plant's transitions for scale factors ``scales`` (the gust columns if asked)."""

    def model(k: NDArray[np.intp]) -> tuple[Any, Any, Any]:
        return plant.system(k, scales, with_gusts)

    return LazyTransitions(model, plant.grid, cache=cache,
                           steps_per_chunk=PAIR_CHUNK if len(plant.states) == 2 else CHUNK)


_ROW_WORDS: dict[int, type[np.unsignedinteger[Any]]] = {2: np.uint16, 4: np.uint32,
                                                         8: np.uint64}
"""Unsigned integer types as wide as a row of 2, 4 or 8 numpy bools (one byte each)."""
_ALL_TRUE = {n: sum(1 << (8 * i) for i in range(n)) for n in _ROW_WORDS}
"""A row of ``n`` true bools (each byte 1) read as one such word (any byte order)."""


def _diagonal_form(W: FloatArray) -> Any:
    """:func:`diagonal_quadratic` of a diagonal ``W`` of order 2 or more, for a batch.

    None for a full or 1x1 ``W``, for a negative (or -0.0) weight, whose zero products would
    carry a sign einsum's +0.0 accumulators drop, or where this numpy's einsum adds in another
    order.
    """
    W = np.asarray(W, dtype=np.float64)
    d = np.diagonal(W)
    if W.shape[0] < 2 or np.count_nonzero(W - np.diag(d)) or np.signbit(d).any():
        return None
    return diagonal_quadratic(d) if einsum_order_holds() else None


class LTVCore:
    """``N`` environments of one spec: state, transitions, disturbances, costs, termination.

    Parameters
    ----------
    spec : EnvSpec
        The environment specification (and its plant).
    n_envs : int
        Number of environments.
    per_env_chunks : bool
        Keep each environment's current chunk of transitions in a buffer (vector envs), rather
        than the whole table of its episode (scalar envs).
    """

    def __init__(self, spec: EnvSpec, n_envs: int, *, per_env_chunks: bool) -> None:
        self.spec = spec
        plant = spec.plant
        N, n, m = int(n_envs), spec.n_states, spec.n_actions
        self.n_envs, self.n, self.m = N, n, m
        self.pair = n == 2
        self.per_env_chunks = bool(per_env_chunks)
        self.gusts: BatchedGusts | None = None
        self.gust_cols = np.empty(0, dtype=np.intp)
        n_w = 0
        if spec.turbulence is not None:
            tables = dryden_tables(plant, spec.turbulence, spec.gust_update_interval)
            self.gusts = BatchedGusts(tables, N, rowwise=not self.pair)
            self.gust_cols = np.array([tables.channels.index(c) for c in plant.gust_channels])
            n_w = len(self.gust_cols)
        self.with_gusts = self.gusts is not None
        self.divisors = plant.gust_divisors
        self.stepper = plant.nonlinear_stepper() if spec.fidelity == "nonlinear" else None
        self.nl_state: FloatArray | None = None  # the stepper's states, one row per env
        # the rows whose free states (outside the loop) left their limits at the last step
        self.nl_outside = np.zeros(N, dtype=bool)
        self.nominal = nominal_transitions(plant, self.with_gusts)
        # the transitions of each environment's episode: a scalar env reads them; a vector env
        # discretises the chunks of its sub-environments in batches (_own_chunks) instead
        self.trans: list[LazyTransitions] = [] if per_env_chunks else [self.nominal]
        self.scales = np.ones((N, len(plant.scale_keys)))
        self.is_nominal = np.ones(N, dtype=bool)
        self.x = np.zeros((N, n))
        self.k = np.zeros(N, dtype=np.intp)
        self.k0 = np.zeros(N, dtype=np.intp)
        self.k_end = np.full(N, spec.n_steps, dtype=np.intp)
        self.own_end = np.full(N, spec.signals_end)
        self.rngs: list[np.random.Generator] = []
        self.sensor = NormalStreams(N, (n,)) if spec.sensor_noise is not None else None
        self.gust_noise = (NormalStreams(N, (self.gusts.n_states,))
                           if self.gusts is not None else None)
        self.all = np.arange(N, dtype=np.intp)
        if self.per_env_chunks:
            self.slots = np.zeros((N, CHUNK, n, n + m + n_w))
            self.slot_j = np.full(N, -1, dtype=np.intp)
        self.z = np.zeros((N, n + m + n_w))
        self._entries: FloatArray | None = None
        self.generation = 0
        """Resets so far (of any environments): what a step keeps between resets is stale
        once it changes (:mod:`hypergym.envs.vector_step`)."""
        q = spec.Q
        self.q_pair = (float(q[0, 0]), float(2.0 * q[0, 1]), float(q[1, 1])) if self.pair else None
        self.r_pair = float(spec.R[0, 0]) if self.pair and m == 1 else None
        # diagonal quadratic costs by diagonal_quadratic: einsum's products in einsum's order
        # of addition (so the same bits, where einsum_order_holds), in two passes over the
        # batch and a few column additions; a full matrix stays with einsum
        self._cost_q = _diagonal_form(spec.Q) if not self.pair else None
        self._cost_r = _diagonal_form(spec.R) if self.r_pair is None else None
        self._high = spec.obs_high[:n].astype(np.float64)
        self._low = -self._high
        # whether a state inside the divergence limits is always observed inside the bounds
        # (|x| <= l implies |x s| <= |l s| <= high, rounding being monotone): then, without
        # sensor noise, only the rows that have just left the limits can need clipping
        self.inside_observed_inside = spec.sensor_noise is None and bool(np.all(
            self._high >= np.abs(spec.limits * spec.to_obs)))

    def episode_transitions(self, i: int) -> LazyTransitions:
        """The transitions of environment ``i``'s current episode (its scale factors)."""
        if self.is_nominal[i]:
            return self.nominal
        return transitions(self.spec.plant, tuple(self.scales[i].tolist()), self.with_gusts)

    # ---------------------------------------------------------------------------- resets
    def reset(self, idx: NDArray[np.intp], options: Sequence[ResetOptions]) -> None:
        """Reset environments ``idx``, drawing from their generators in the documented order.

        Parameters
        ----------
        idx : ndarray of int
            The environments.
        options : sequence of ResetOptions
            One per environment of ``idx`` (validated).
        """
        self.generation += 1
        spec = self.spec
        plant = spec.plant
        b = spec.initial_bounds
        dt, n_steps, window = spec.dt, spec.n_steps, spec.window
        nominal = plant.nominal_scales
        draws, keys = spec.draws, plant.scale_keys
        z0 = np.empty((idx.size, self.gusts.n_states)) if self.gusts is not None else None
        k0 = np.zeros(idx.size, dtype=np.intp)
        k_end = np.full(idx.size, n_steps, dtype=np.intp)
        draws01 = np.empty((idx.size, self.n))
        given: list[tuple[int, FloatArray]] = []
        for j, i in enumerate(idx):
            opt = options[j]
            rng = self.rngs[i]
            scales = draw_scales(draws, rng, opt.scales, keys=keys) if (
                draws or opt.scales) else nominal
            if scales != tuple(self.scales[i].tolist()):
                self.scales[i] = scales
                self.is_nominal[i] = scales == nominal
                if not self.per_env_chunks:
                    self.trans[i] = self.episode_transitions(int(i))
            start = opt.start
            if start is None and window is not None:
                start = float(rng.uniform(window.start_min, window.start_max))
            if start is not None:
                k0[j] = min(round(start / dt), n_steps - 1)
            if window is not None:
                k_end[j] = min(int(k0[j]) + max(1, round(window.duration / dt)), n_steps)
            if opt.initial_state is None:
                rng.random(out=draws01[j])  # = rng.random(n), drawn in place
            else:
                given.append((j, opt.initial_state))
            if z0 is not None:
                z0[j] = rng.standard_normal(z0.shape[1])
        # = rng.uniform(-b, b) row by row, bit for bit (low + range * next_double)
        x0 = -b + (b - (-b)) * draws01
        for j, state in given:
            x0[j] = state
        self.k0[idx] = k0
        self.k[idx] = k0
        self.k_end[idx] = k_end
        # an episode that is not the whole grid (a start or a window) ends itself
        self.own_end[idx] = spec.signals_end | (k0 != 0) | (k_end != n_steps)
        self.x[idx] = x0
        if self.per_env_chunks:
            self.slot_j[idx] = -1
        if self.stepper is not None:
            self.nl_outside[idx] = False
            if self.nl_state is None:
                self.nl_state = self.stepper.initial(np.zeros((self.n_envs, self.n)))
            self.nl_state[idx] = self.stepper.initial(self.x[idx], self.k0[idx])
        if self.gusts is not None and self.gust_noise is not None and z0 is not None:
            self.gusts.reset(idx, z0)
            self.gust_noise.clear(idx)
        if self.sensor is not None:
            self.sensor.clear(idx)

    # -------------------------------------------------------------------------- stepping
    def _own_chunks(self, k: NDArray[np.intp]) -> NDArray[np.intp]:
        """The environments with their own scale factors, their current chunks loaded.

        The chunks of every such environment that has just entered a new one are discretised
        in one batch (one call of the plant and of :func:`~hypergym.models.discretize.zoh`,
        each row with its environment's scale factors; both are row by row, so the values are
        those of the environment's own :class:`~hypergym.models.discretize.LazyTransitions`).
        """
        own = np.flatnonzero(~self.is_nominal)
        if own.size == 0:
            return own
        j = k[own] // CHUNK
        new = j != self.slot_j[own]
        if new.any():
            envs, js = own[new], j[new]
            # environments with the same scale factors entering the same chunk (the same
            # seeds flown by several controllers) share one discretisation of it
            _, first, which = np.unique(np.column_stack([self.scales[envs], js]), axis=0,
                                        return_index=True, return_inverse=True)
            reps, rjs = envs[first], js[first]
            starts = rjs * CHUNK
            lens = np.minimum(starts + CHUNK, self.spec.n_steps) - starts
            steps = np.concatenate([np.arange(s, s + n) for s, n in zip(starts, lens,
                                                                          strict=True)])
            scales = np.repeat(self.scales[reps], lens, axis=0)
            rows = transition_rows(*self.spec.plant.system(steps, tuple(scales.T),
                                                            self.with_gusts), self.spec.dt)
            ends = np.cumsum(lens)
            for e, r in zip(envs, np.ravel(which), strict=True):
                self.slots[e, :lens[r]] = rows[ends[r] - lens[r]:ends[r]]
            self.slot_j[envs] = js
        return own

    def load_chunks(self, k: NDArray[np.intp]) -> FloatArray:
        """``[Phi_k, Gamma_k]`` of every environment at its step ``k``, ``(N, n, n + m)``.

        Environments at the nominal scale factors read the shared table; the others read the
        chunk of their own transitions held in their buffer (loaded when they enter it).
        """
        # np.take: the same rows as fancy indexing, several times faster
        M = np.take(self.nominal.array(), k, axis=0)
        own = self._own_chunks(k)
        if own.size:
            M[own] = self.slots[own, k[own] % CHUNK]
        return M

    def entries(self) -> FloatArray:
        """The nominal transitions entry-major, ``(n (n + m), n_steps)`` (built once)."""
        T = self._entries
        if T is None:
            M = self.nominal.array()
            T = self._entries = np.ascontiguousarray(M.reshape(M.shape[0], -1).T)
        return T

    def load_entries(self, k: NDArray[np.intp]) -> FloatArray:
        """The same transitions entry-major, ``(n (n + m), N)``: contiguous rows per entry."""
        R = np.take(self.entries(), k, axis=1)
        own = self._own_chunks(k)
        if own.size:
            R[:, own] = self.slots[own, k[own] % CHUNK].reshape(own.size, -1).T
        return R

    def gust_input(self, k: NDArray[np.intp]) -> FloatArray | None:
        """The plant's gust inputs ``(N, n_w)`` at steps ``k`` (None without turbulence)."""
        if self.gusts is None:
            return None
        return self.gusts.value(k)[:, self.gust_cols] / np.take(self.divisors, k, axis=0)

    def advance_gusts(self, k: NDArray[np.intp], done: NDArray[np.bool_] | None = None) -> None:
        """Step the gust filters; environments ``done`` (discarded steps) draw no noise."""
        if self.gusts is None or self.gust_noise is None:
            return
        if done is not None:
            active = np.flatnonzero(~done)
            w = np.zeros((self.n_envs, self.gusts.n_states))
            w[active] = self.gust_noise.next(self.rngs, active)
        else:
            w = self.gust_noise.next(self.rngs)
        self.gusts.step(k, w)

    def advance(self, k: NDArray[np.intp], u: FloatArray, w: FloatArray | None,
                blank: NDArray[np.intp] | None = None) -> FloatArray:
        """The states after one step from steps ``k`` with inputs ``u (N, m)`` and gusts ``w``.

        ``blank`` environments (discarded steps) step with zero state, input and gust.
        """
        if self.stepper is not None:
            return self._advance_nonlinear(k, u, w)
        if self.pair:
            R = self.load_entries(k)
            c = R.shape[0] // 2
            return self._pair(list(R[:c]), list(R[c:]), u, w, blank)
        return self.apply(self.load_chunks(k), u, w, blank)

    def apply(self, M: FloatArray, u: FloatArray, w: FloatArray | None,
              blank: NDArray[np.intp] | None = None) -> FloatArray:
        """``[Phi_k, Gamma_k] [x; u; w]`` of every environment with its own ``M (N, n, n+m)``.

        The plant's kernel (module notes); ``blank`` rows step from zero state and inputs.
        """
        if self.pair:
            c = M.shape[2]
            return self._pair([M[:, 0, j] for j in range(c)], [M[:, 1, j] for j in range(c)],
                              u, w, blank)
        z = self.z
        n, m = self.n, self.m
        z[:, :n] = self.x
        z[:, n:n + m] = u
        if w is not None:
            z[:, n + m:] = w
        if blank is not None and blank.size:
            z[blank] = 0.0
        return step_rows(M, z)

    def _pair(self, r0: list[Any], r1: list[Any], u: FloatArray, w: FloatArray | None,
              blank: NDArray[np.intp] | None) -> FloatArray:
        """:func:`pair_advance` of every environment (``r0, r1``: rows of entries)."""
        v = [u[:, j] for j in range(self.m)]
        if w is not None:
            v += [w[:, j] for j in range(w.shape[1])]
        x0, x1 = self.x[:, 0], self.x[:, 1]
        if blank is not None and blank.size:
            x0, x1 = x0.copy(), x1.copy()
            x0[blank] = 0.0
            x1[blank] = 0.0
            v = [c.copy() for c in v]
            for c in v:
                c[blank] = 0.0
        y0, y1 = pair_advance(r0, r1, x0, x1, v)
        # (N, 2) with each state contiguous: the columns are what the next step reads
        return np.stack([y0, y1]).T

    def _advance_nonlinear(self, k: NDArray[np.intp], u: FloatArray,
                           w: FloatArray | None) -> FloatArray:
        assert self.stepper is not None and self.nl_state is not None
        self.nl_state = self.stepper.step(self.nl_state, k, u, w)
        if self.spec.free_limits is not None:  # a 6-DoF stepper: its free states are checked
            x, self.nl_outside = self.stepper.perturbation_and_outside(  # type: ignore[attr-defined]
                self.nl_state, k + 1, self.spec.free_limits)
            return np.asarray(x)
        return np.asarray(self.stepper.perturbation(self.nl_state, k + 1))

    def costs(self, x: FloatArray, u: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``x' Q x`` and ``u' R u`` of every environment (SI weights)."""
        if self.q_pair is not None:
            cost_state = pair_cost(x[:, 0], x[:, 1], self.q_pair)
        elif self._cost_q is not None:
            cost_state = self._cost_q(x)
        else:
            cost_state = quadratic_rows(x, self.spec.Q)
        if self.r_pair is not None:
            return cost_state, self.r_pair * u[:, 0] * u[:, 0]
        if self._cost_r is not None:
            return cost_state, self._cost_r(u)
        return cost_state, quadratic_rows(u, self.spec.R)

    def outside(self, x: FloatArray) -> NDArray[np.bool_]:
        """Whether each state is beyond its divergence limits (a NaN state is).

        In a 6-DoF nonlinear mode, also whether a free state left its limits (``free_limits``
        of the spec) at the last step.
        """
        if self.nl_outside.any():
            return np.asarray(self._outside(x) | self.nl_outside)
        return self._outside(x)

    def _outside(self, x: FloatArray) -> NDArray[np.bool_]:
        inside = np.abs(x) <= self.spec.limits
        if self.n in _ROW_WORDS and inside.flags.c_contiguous:
            # a row of n bools read as one word: all true or not
            return np.asarray(inside.view(_ROW_WORDS[self.n])[:, 0] != _ALL_TRUE[self.n])
        ok = inside[:, 0]
        for j in range(1, self.n):  # column by column: faster than .all(axis=1) for small n
            ok = ok & inside[:, j]
        return np.asarray(~ok)

    def observe(self, idx: NDArray[np.intp] | None = None,
                beyond: NDArray[np.intp] | None = None) -> NDArray[np.float32]:
        """Observations of environments ``idx`` (default all), ``(len(idx), n_obs)``.

        Measured states, progress and scheduling. Only environments ``idx`` draw sensor
        noise, so observing a few (those just reset) leaves the others' noise streams alone.
        ``beyond`` (with ``idx`` None, and only where :attr:`inside_observed_inside`) names
        the environments whose state may be outside the divergence limits; only those are
        clipped, which gives the same observations, since the others need no clipping.
        """
        spec = self.spec
        x, k = (self.x, self.k) if idx is None else (self.x[idx], self.k[idx])
        if self.sensor is not None and spec.sensor_noise is not None:
            x = x + spec.sensor_noise * self.sensor.next(self.rngs, idx)
        obs = np.take(spec.schedule_rows, k, axis=0)
        # in float64, then rounded once to float32 on storing; the bounds are float32 numbers,
        # so clipping before the rounding gives what clipping after it would. A NaN (a
        # diverged nonlinear flight) is observed at the upper bound.
        v = x * spec.to_obs
        rows = beyond if idx is None and self.inside_observed_inside else None
        if rows is None:
            np.fmin(v, self._high, out=v)
            np.maximum(v, self._low, out=v)
        elif rows.size:  # only the rows beyond the limits can need clipping
            v[rows] = np.maximum(np.fmin(v[rows], self._high), self._low)
        obs[:, :self.n] = v
        return obs

    def truncations(self, k: NDArray[np.intp], terminated: NDArray[np.bool_],
                    max_steps: int | None) -> NDArray[np.bool_]:
        """Truncation flags after a step to ``k``.

        An episode is truncated at its own end (if the env signals it) or after ``max_steps``
        steps since its reset (a time limit).
        """
        own = self.own_end
        if own.any():
            truncated = own & (k >= self.k_end) & ~terminated
        else:  # every episode runs over the whole grid and the env does not signal its end
            truncated = np.zeros(k.shape, dtype=bool)
        if max_steps is not None:
            truncated |= (k - self.k0) >= max_steps
        return np.asarray(truncated)
