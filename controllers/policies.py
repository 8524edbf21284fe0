"""Controllers that act in the hypergym envs, behind :class:`~controllers.protocol.Controller`.

* :class:`ScheduledFeedback`: a :class:`~controllers.design.schedule.GainSchedule` of any
  design (re-entry pitch or minor circle, GMS- or frozen-scheduled), ``u = -K(t) x``.
* :class:`TVLQR`: the finite-horizon time-varying LQR on the environment's own exact
  discrete model and weights (:func:`controllers.design.discrete_tvlqr`), the optimum of the
  environment's cost on its linear model, recomputed at every reset (so it knows the episode's
  randomised parameters: an oracle lower bound).
* :class:`ZeroControl`: the open loop.

Observations are the environment's (the state perturbations first: ``d_alpha`` in deg,
``d_q`` in deg/s for re-entry; angles in deg, rates in deg/s and speed in m/s for the minor
circle, :func:`env_io` says which); actions are the normalised commands, clipped to
``[-1, 1]``.

Every ``act`` takes one observation ``(n_obs,)`` at a time ``t`` or a batch ``(N, n_obs)`` at
times ``(N,)``; each row of a batch is what the single call gives, bit for bit
(``tests/test_policies.py``): the same elementwise operations, and for a matrix law numpy's
stacked ``matmul``, which computes each item as the single product does.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from controllers import jit
from controllers.design.lqr import TVLQRSolution, discrete_tvlqr_stack
from controllers.design.schedule import GainSchedule
from controllers.protocol import unit_command

__all__ = ["TVLQR", "ScheduledFeedback", "StepTimes", "ZeroControl", "env_io",
           "feedback_actions", "state_from_obs"]

_DEG = math.pi / 180.0


def state_from_obs(obs: NDArray[Any]) -> NDArray[np.float64]:
    """``[d_alpha (rad), d_q (rad/s)]`` from an observation (deg, deg/s first)."""
    return np.asarray(obs[..., :2], dtype=np.float64) * _DEG


def env_io(env: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """How an environment's observations and actions map to SI states and inputs.

    Returns
    -------
    obs_to_state : ndarray, shape (n,)
        ``x = obs[:n] * obs_to_state`` (SI).
    u_max : ndarray, shape (m,)
        ``u = action * u_max`` (SI: rad, N).
    """
    spec = env.unwrapped.config
    return 1.0 / np.asarray(spec.to_obs, dtype=float), np.asarray(spec.u_max, dtype=float)


class _SampledLaw:
    """A gain law ``K(t)`` sampled once on a uniform grid and interpolated linearly."""

    def __init__(self, law: Any, t: NDArray[np.float64], resolution: float) -> None:
        n = max(2, int(np.ceil((t[-1] - t[0]) / resolution)) + 1)
        self._t0, self._h = float(t[0]), float((t[-1] - t[0]) / (n - 1))
        self.K = np.asarray(law(np.linspace(t[0], t[-1], n)), dtype=np.float64)

    def __call__(self, t: Any) -> NDArray[np.float64]:
        if np.ndim(t) == 0:
            s = min(max((t - self._t0) / self._h, 0.0), self.K.shape[0] - 1.000001)
            i = int(s)
            f = s - i
            return np.asarray((1.0 - f) * self.K[i] + f * self.K[i + 1])
        tt = np.asarray(t, dtype=np.float64)
        s_ = np.minimum(np.maximum((tt - self._t0) / self._h, 0.0), self.K.shape[0] - 1.000001)
        i_ = s_.astype(np.intp)  # s >= 0: truncation is int()
        f_ = (s_ - i_).reshape(-1, *([1] * (self.K.ndim - 1)))
        return np.asarray((1.0 - f_) * self.K[i_] + f_ * self.K[i_ + 1])


class StepTimes:
    """The times ``t0 + k dt`` of an environment's steps, to find the steps of a batch's times.

    A batch of observations comes at the times the environment gives, which are these floats
    (:class:`~hypergym.envs.ltv_vector.LTVVectorEnv` computes them alike); a law tabulated at
    them once gives, at such a time, what evaluating it there gives. Only times equal to a
    step's in every bit are found, so any other time is evaluated as it is.
    """

    def __init__(self, env: Any) -> None:
        spec = env.unwrapped.config
        self.times = spec.t0 + np.arange(spec.n_steps + 1) * spec.dt
        self._bits = self.times.view(np.int64)

    def steps(self, t: Any) -> NDArray[np.intp] | None:
        """The steps ``k`` whose times are ``t (N,)`` bit for bit, or None."""
        if type(t) is not np.ndarray or t.dtype != np.float64 or t.ndim != 1:
            return None
        k = self.times.searchsorted(t)
        if np.count_nonzero(self._bits.take(k, mode="clip") != t.view(np.int64)):
            return None
        return k


def _action(delta_e: float, delta_max: float) -> NDArray[np.float32]:
    return np.array([min(max(delta_e / delta_max, -1.0), 1.0)], dtype=np.float32)


def _pitch_actions(K: NDArray[np.float64], obs: NDArray[Any], delta_max: float
                   ) -> NDArray[np.float32]:
    """:func:`_action` of ``-(k_alpha d_alpha + k_q d_q)`` for every row of a batch.

    In place, the float32 observations cast to float64 by the product and the float64
    command rounded to float32 once on storing: the operations of the single call.
    """
    if jit.ENABLED:  # the same operations, compiled (controllers.jit)
        out = np.empty((len(K), 1), dtype=np.float32)
        jit.pitch_actions(K, np.asarray(obs), float(delta_max), _DEG, out)
        return out
    p = np.multiply(K, np.asarray(obs)[:, :2], dtype=np.float64)
    delta_e = p[:, 0] + p[:, 1]
    np.negative(delta_e, out=delta_e)
    delta_e *= _DEG
    delta_e /= delta_max
    np.maximum(delta_e, -1.0, out=delta_e)
    out = np.empty((len(delta_e), 1), dtype=np.float32)
    np.minimum(delta_e, 1.0, out=out[:, 0])
    return out


def _matrix_actions(K: NDArray[np.float64], x: NDArray[np.float64]) -> NDArray[np.float64]:
    """``K_i x_i`` of every row (stacked matmul: each row as ``K_i @ x_i`` rounds)."""
    return np.asarray(np.matmul(K, x[..., None])[..., 0])


def feedback_actions(K: NDArray[np.float64], obs: NDArray[Any], to_state: NDArray[np.float64],
              u_max: NDArray[np.float64], cols: NDArray[np.intp], in_order: bool = False
              ) -> NDArray[np.float32]:
    """Normalised, clipped ``u = -K x`` on the action columns ``cols`` (others zero).

    One observation ``(n_obs,)`` with ``K`` of shape ``(m, n)``, or a batch ``(N, n_obs)`` with
    ``(N, m, n)``. A re-entry pitch law (``(1, 2)``: d_alpha, d_q in deg and deg/s) is computed
    as the scalar sum ``-(k_alpha d_alpha + k_q d_q)`` in rad. ``in_order``: ``cols`` are
    every action in order.
    """
    if np.ndim(obs) == 2:
        if K.shape[1:] == (1, 2):
            return _pitch_actions(K[:, 0], obs, float(u_max[0]))
        if in_order:
            # in place, the rounding to float32 on storing (as in _pitch_actions)
            x = np.multiply(np.asarray(obs)[:, :K.shape[2]], to_state, dtype=np.float64)
            v = _matrix_actions(K, x)
            np.negative(v, out=v)
            v /= u_max
            np.maximum(v, -1.0, out=v)
            out = np.empty(v.shape, dtype=np.float32)
            np.minimum(v, 1.0, out=out)
            return out
        x = np.asarray(obs[:, :K.shape[2]], dtype=np.float64) * to_state
        rows = np.zeros((len(x), len(u_max)))
        rows[:, cols] = -_matrix_actions(K, x) / u_max[cols]
        return unit_command(rows)
    if K.shape == (1, 2):
        return _action(-(float(K[0, 0]) * float(obs[0]) + float(K[0, 1]) * float(obs[1])) * _DEG,
                       float(u_max[0]))
    x = np.asarray(obs[:K.shape[1]], dtype=np.float64) * to_state
    a = np.zeros(len(u_max))
    a[cols] = -(K @ x) / u_max[cols]
    return unit_command(a)


class ScheduledFeedback:
    """State feedback ``u = -K(t) x`` with a designed gain schedule.

    Parameters
    ----------
    schedule : GainSchedule
        Gain law along the nominal (time in s of the environment's profile), ``K(t)`` of shape
        ``(m, n)`` in SI, sampled over its :attr:`~GainSchedule.interval`.
    env : gymnasium.Env or gymnasium.vector.VectorEnv
        The environment it acts in (for the observation and action scaling, :func:`env_io`,
        and its step times, at which a batch's gains are tabulated).
    columns : sequence of int, optional
        Action index of each of the ``m`` design inputs (the others are held at zero, e.g.
        the thrust of a design that uses the elevon only); default the first ``m``.
    resolution : float
        Sampling of the law (s); it is interpolated linearly in between.
    name : str, optional
        Name in reports; default the schedule's.
    """

    rowwise = True
    """Any batch acts row by row: the gains depend on the time only
    (:class:`~controllers.protocol.Controller`)."""

    def __init__(self, schedule: GainSchedule, env: Any, columns: Any = None,
                 resolution: float = 0.01, name: str | None = None) -> None:
        self.schedule = schedule
        self.name = name or schedule.name
        grid = np.asarray(schedule.interval, dtype=float)
        # the law sampled once on a fine grid and interpolated linearly: the gains vary on
        # the profile's time scale (tens of seconds even at 100x compression), so 10 ms
        # sampling changes them by less than 1e-6 relative
        self._law = _SampledLaw(schedule, grid, resolution)
        self._to_state, self._u_max = env_io(env)
        m = self._law.K.shape[1]
        self._cols = np.arange(m) if columns is None else np.asarray(columns, dtype=np.intp)
        if m != len(self._cols):
            raise ValueError(f"the schedule has {m} inputs but columns "
                             f"{self._cols.tolist()} name {len(self._cols)}")
        if np.any((self._cols < 0) | (self._cols >= len(self._u_max))):
            raise ValueError(f"columns {self._cols.tolist()} must lie in "
                             f"0..{len(self._u_max) - 1} (the environment's actions)")
        self._in_order = bool(np.array_equal(self._cols, np.arange(len(self._u_max))))
        self._steps = StepTimes(env)
        self._on_steps: NDArray[np.float64] | None = None  # the law at every step's time

    def reset(self, profile: Any = None, seed: int | None = None) -> None:
        """Nothing to reset: the law is static."""

    def gains(self, t: Any) -> NDArray[np.float64]:
        """Gains ``K(t)`` at time ``t`` (s), linearly interpolated (``(N, m, n)`` for ``(N,)``)."""
        return self._law(t)

    def act(self, obs: NDArray[Any], t: Any) -> NDArray[np.float32]:
        """Normalised command at observation ``obs`` and time ``t`` (s), or a batch.

        A batch at the environment's step times takes the gains tabulated there (the same
        values: :class:`StepTimes`).
        """
        if np.ndim(obs) != 2:
            return feedback_actions(self.gains(t), obs, self._to_state, self._u_max, self._cols)
        return feedback_actions(self.batch_gains(t, self._steps.steps(t)), obs,
                         *self.feedback_key[1:])

    @property
    def feedback_key(self) -> tuple[Any, ...]:
        """How a batch's gains become actions: :func:`feedback_actions`'s scaling arguments.

        With the gains' shape ``(m, n)``, its first item, for
        :func:`controllers.joint_feedback.feedback_groups`.
        """
        return self._law.K.shape[1:], self._to_state, self._u_max, self._cols, self._in_order

    def batch_gains(self, t: NDArray[np.float64], k: NDArray[np.intp] | None
                    ) -> NDArray[np.float64]:
        """Gains ``(N, m, n)`` at times ``t (N,)``, whose steps ``k`` (or None) are given."""
        if k is None:
            return self.gains(t)
        return self._tabulated().take(k, axis=0)

    def _tabulated(self) -> NDArray[np.float64]:
        if self._on_steps is None:
            self._on_steps = self.gains(self._steps.times)
        return self._on_steps

    def step_table(self) -> NDArray[np.float64]:
        """The gains at every step's time, ``(n_steps + 1, 1, m, n)`` (one for every row)."""
        return self._tabulated()[:, None]


class TVLQR:
    """Finite-horizon time-varying LQR on an environment's discrete model.

    Parameters
    ----------
    env : gymnasium.Env or gymnasium.vector.VectorEnv
        A re-entry pitch or minor-circle environment (possibly wrapped), or its native vector
        env; its ``transitions()``, ``config.Q``, ``config.R``, ``config.dt`` and its start
        time are used. With a vector env, :meth:`reset` solves every sub-environment's episode
        and :meth:`act` takes the batch of all sub-environments, row ``i`` acting with
        sub-environment ``i``'s gains.
    """

    name = "tv-lqr"

    def __init__(self, env: Any) -> None:
        self.env = env.unwrapped
        self.solution: TVLQRSolution | None = None
        self.solutions: list[TVLQRSolution] = []
        self._gains: NDArray[np.float64] | None = None
        self._to_state, self._u_max = env_io(env)
        self._vector = isinstance(self.env, gym.vector.VectorEnv)
        self._cols = np.arange(len(self._u_max))
        self._steps = StepTimes(env)
        self._rows = np.empty(0, dtype=np.intp)
        self._on_steps: NDArray[np.intp] | None = None  # the step index at every step's time

    def _solve(self, models: list[tuple[NDArray[np.float64], NDArray[np.float64]]]
               ) -> list[TVLQRSolution]:
        """The solutions of models ``(Phi, Gamma)``, in one backward pass."""
        cfg = self.env.config
        m = len(self._u_max)
        Phi = np.stack([F for F, _ in models])
        Gamma = np.stack([G[:, :, :m] for _, G in models])
        # the environment charges x_{k+1}, k = 0..N-1: terminal weight Q dt, and x_0 is fixed
        return discrete_tvlqr_stack(Phi, Gamma, cfg.Q, cfg.R, cfg.dt, Q_f=cfg.Q * cfg.dt,
                                    t0=float(cfg.t0))

    def reset(self, profile: Any = None, seed: int | None = None) -> None:
        """Recompute the gains for the environment's current episode(s) (after its reset)."""
        if not self._vector:
            (self.solution,) = self._solve([self.env.transitions()])
            return
        # sub-environments with the same scale factors have the same model: solved once, and
        # the distinct models together (each solution is the single call's, bit for bit)
        first: dict[tuple[float, ...], int] = {}
        keys = [tuple(row) for row in self.env.scales.tolist()]
        for i, key in enumerate(keys):
            first.setdefault(key, i)
        solved = dict(zip(first, self._solve([self.env.transitions(i) for i in first.values()]),
                          strict=True))
        self.solutions = [solved[key] for key in keys]
        self.solution = self.solutions[0]
        self._gains = np.stack([s.K for s in self.solutions])
        self._rows = np.arange(len(self._gains))
        self._on_steps = None

    def act(self, obs: NDArray[Any], t: Any) -> NDArray[np.float32]:
        """Normalised command at observation ``obs`` and time ``t`` (s), or a batch.

        A batch shares this episode's solution (rows of one episode, or of episodes with the
        same parameters); with a vector env, the batch is its sub-environments, each with its
        own solution.
        """
        if self.solution is None:
            raise RuntimeError("call reset() after the environment's reset before act()")
        if self._gains is None:
            K = self.solution.gain_at(t)
        else:
            if np.ndim(obs) != 2 or len(obs) != len(self._gains):
                raise ValueError(f"a TV-LQR on a vector env of {len(self._gains)} acts on its "
                                 f"whole batch, got observations of shape {np.shape(obs)}")
            K = self.batch_gains(t, self._steps.steps(t))
        return feedback_actions(K, obs, *self.feedback_key[1:])

    @property
    def feedback_key(self) -> tuple[Any, ...]:
        """How a batch's gains become actions: :func:`feedback_actions`'s scaling arguments.

        With the gains' shape ``(m, n)``, its first item, for
        :func:`controllers.joint_feedback.feedback_groups`.
        """
        return (len(self._u_max), len(self._to_state)), self._to_state, self._u_max, \
            self._cols, True

    def batch_gains(self, t: NDArray[np.float64], k: NDArray[np.intp] | None
                    ) -> NDArray[np.float64]:
        """Gains ``(N, m, n)`` of the vector env's rows at times ``t (N,)`` (steps ``k``)."""
        if self.solution is None or self._gains is None:
            raise RuntimeError("call reset() after the vector env's reset before act()")
        # every sub-environment's solution has the same time grid: one index per row,
        # tabulated at the environment's step times (the same values: StepTimes)
        if k is None:
            index = self.solution.step_index(t)
        else:
            if self._on_steps is None:
                self._on_steps = self.solution.step_index(self._steps.times)
            index = self._on_steps.take(k)
        return np.asarray(self._gains[self._rows, index])

    def step_table(self) -> NDArray[np.float64]:
        """Every row's gains at every step's time, ``(n_steps + 1, rows, m, n)``."""
        if self.solution is None or self._gains is None:
            raise RuntimeError("call reset() after the vector env's reset before act()")
        if self._on_steps is None:
            self._on_steps = self.solution.step_index(self._steps.times)
        return np.asarray(self._gains[:, self._on_steps].swapaxes(0, 1))


class ZeroControl:
    """The open loop: zero command on every input.

    Parameters
    ----------
    n_actions : int
        Size of the environment's action.
    """

    name = "open-loop"
    rowwise = True
    """Any batch acts row by row (:class:`~controllers.protocol.Controller`)."""

    def __init__(self, n_actions: int = 1) -> None:
        self.n_actions = int(n_actions)

    def reset(self, profile: Any = None, seed: int | None = None) -> None:
        """Nothing to reset."""

    def act(self, obs: NDArray[Any], t: Any) -> NDArray[np.float32]:
        """Zero command (``(N, m)`` for a batch)."""
        if np.ndim(obs) == 2:
            return np.zeros((len(obs), self.n_actions), dtype=np.float32)
        return np.zeros(self.n_actions, dtype=np.float32)
