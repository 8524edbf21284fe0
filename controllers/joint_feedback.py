"""State-feedback controllers acting together on their blocks of one vector env's rows.

The gain schedules (:class:`~controllers.policies.ScheduledFeedback`) and the vector TV-LQR
(:class:`~controllers.policies.TVLQR`) of one comparison fly side by side, each on its own
block of rows. Those whose gains have one shape and whose commands are scaled alike are
grouped (:func:`feedback_groups`) and act in one call on all their rows (:class:`JointFeedback`,
:func:`act_jointly`). Row by row, that call gives what each controller's own ``act`` gives, bit
for bit: the gains are the values it looks up, and
:func:`~controllers.policies.feedback_actions` is row by row (elementwise operations and a
stacked ``matmul``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from controllers import jit
from controllers.policies import _DEG, TVLQR, ScheduledFeedback, StepTimes, feedback_actions

__all__ = ["JointFeedback", "act_jointly", "feedback_groups"]

TABLE_BYTES = 256 * 2**20
"""Largest table of every row's gains at every step that :class:`JointFeedback` keeps (bytes);
beyond it the gains are looked up controller by controller at each call."""


def _same_key(a: tuple[Any, ...], b: tuple[Any, ...]) -> bool:
    return all(np.array_equal(x, y) if isinstance(x, np.ndarray) else x == y
               for x, y in zip(a, b, strict=True))


def feedback_groups(controllers: list[Any], env: Any) -> list[list[int]]:
    """Controllers that can act on their rows of ``env`` in one :func:`act_jointly` call.

    State-feedback controllers (:class:`~controllers.policies.ScheduledFeedback`, and
    :class:`~controllers.policies.TVLQR` on a vector env) whose gains have one shape and whose
    commands are scaled alike are grouped, in order; any other controller is a group of its own.

    Parameters
    ----------
    controllers : list of Controller
        Built on blocks of ``env``'s rows, with its step times.
    env : gymnasium.vector.VectorEnv
        Their env (its step times).

    Returns
    -------
    list of list of int
        Indices into ``controllers``.
    """
    groups: list[list[int]] = []
    keys: list[tuple[Any, ...]] = []
    times = StepTimes(env).times
    for i, c in enumerate(controllers):
        steps = getattr(c, "_steps", None)
        linear = (isinstance(c, ScheduledFeedback) or (isinstance(c, TVLQR) and c._vector)) and \
            steps is not None and np.array_equal(steps.times, times)
        if linear:
            key = c.feedback_key
            for g, k in zip(groups, keys, strict=True):
                if k and _same_key(k, key):
                    g.append(i)
                    break
            else:
                groups.append([i])
                keys.append(key)
        else:
            groups.append([i])
            keys.append(())
    return groups


def _bounds(rows: Sequence[slice]) -> list[tuple[int, int]]:
    ends = np.cumsum([r.stop - r.start for r in rows]).tolist()
    return list(zip([0, *ends[:-1]], ends, strict=True))


class JointFeedback:
    """Several state-feedback controllers of one :func:`feedback_groups` group, as one.

    Controller ``i`` acts on rows ``rows[i]`` of the batch; :meth:`act` stacks their actions
    in that order. At the environment's step times (every row's time a step's, bit for bit)
    the gains come from one table of every row at every step, built at the first such call
    from the controllers' own ``step_table()``: one look-up per call instead of one per
    controller. At other times, or if the table would
    exceed :data:`TABLE_BYTES`, each controller looks its gains up itself.

    Parameters
    ----------
    controllers : sequence of Controller
        State-feedback controllers of one group (reset before the first :meth:`act`; a reset
        after it needs a new instance, as the table holds the episode's gains).
    rows : sequence of slice
        Each controller's rows of the batch (:attr:`take` is all of them, in order: a slice
        when they are one run of rows).
    tabulate : bool
        Keep the table of every row's gains at every step (default); False looks them up
        controller by controller at each call (for a few calls).

    Raises
    ------
    ValueError
        If ``controllers`` is empty or ``rows`` does not have one slice per controller.
    """

    def __init__(self, controllers: Sequence[Any], rows: Sequence[slice],
                 tabulate: bool = True) -> None:
        if not controllers or len(rows) != len(controllers):
            raise ValueError(f"{len(controllers)} controller(s) need as many row slices, got "
                             f"{len(rows)}")
        self.controllers = list(controllers)
        self.rows = list(rows)
        self.index = np.concatenate([np.arange(r.start, r.stop) for r in self.rows])
        n = len(self.index)
        contiguous = bool(np.array_equal(self.index, np.arange(self.index[0],
                                                                self.index[0] + n)))
        self.take: slice | NDArray[np.intp] = \
            slice(int(self.index[0]), int(self.index[0]) + n) if contiguous else self.index
        self._bounds = _bounds(self.rows)
        self._steps = self.controllers[0]._steps  # the same step grid (feedback_groups)
        self._key = self.controllers[0].feedback_key
        self._all = np.arange(n)
        self._table: NDArray[np.float64] | None = None
        self._tried = not tabulate
        # a pitch law (feedback_actions' scalar sum) whose step times are non-negative (their
        # bits then increase with them): controllers.jit.table_pitch_actions
        self._pitch = (jit.ENABLED and tabulate and self._key[0] == (1, 2)
                       and bool(self._steps.times[0] >= 0.0) and _contiguous_1d(self._steps._bits))
        self._delta_max = float(self._key[2][0]) if self._pitch else 0.0

    def _gains_table(self) -> NDArray[np.float64] | None:
        """Every row's gains at every step, ``(n_steps + 1, rows, m, n)``, or None if too big."""
        if not self._tried:
            self._tried = True
            m, n = self._key[0]
            size = len(self._steps.times) * len(self.index) * m * n * 8
            if size <= TABLE_BYTES:
                table = np.empty((len(self._steps.times), len(self.index), m, n))
                for c, (a, b) in zip(self.controllers, self._bounds, strict=True):
                    table[:, a:b] = c.step_table()
                self._table = table
        return self._table

    def gains(self, t: NDArray[np.float64]) -> NDArray[np.float64]:
        """The gains ``(rows, m, n)`` of every row at its time ``t (rows,)`` (s)."""
        k = self._steps.steps(t)
        table = None if k is None else self._gains_table()
        if table is not None:
            return np.asarray(table[k, self._all])
        return np.concatenate([c.batch_gains(t[a:b], None if k is None else k[a:b])
                               for c, (a, b) in zip(self.controllers, self._bounds,
                                                    strict=True)])

    def act(self, obs: NDArray[Any], t: NDArray[np.float64]) -> NDArray[np.float32]:
        """The actions of the rows, ``(rows, m)``, from the whole batch's ``obs`` and ``t``."""
        take = self.take
        if self._pitch:  # the table's gains and the pitch law in one compiled call
            table = self._gains_table()
            ts = t[take]
            if table is not None and type(ts) is np.ndarray and ts.dtype == np.float64:
                o = obs[take]
                out = np.empty((len(o), 1), dtype=np.float32)
                if jit.table_pitch_actions(table, self._steps._bits, ts.view(np.int64), o,
                                           self._delta_max, _DEG, out):
                    return out
        return feedback_actions(self.gains(t[take]), obs[take], *self._key[1:])


def _contiguous_1d(a: NDArray[Any]) -> bool:
    """Whether ``a`` is a contiguous 1-D array."""
    return a.ndim == 1 and bool(a.flags.c_contiguous)


def act_jointly(controllers: list[Any], obs: NDArray[Any], t: NDArray[np.float64],
                rows: list[slice]) -> NDArray[np.float32]:
    """The actions of several state-feedback controllers (one of :func:`feedback_groups`).

    Controller ``i`` acts on ``obs[rows[i]]`` at times ``t[rows[i]]``; the result stacks their
    actions in that order, each row what the controller's own ``act`` gives, bit for bit. One
    call of a :class:`JointFeedback` without its table; keep one for repeated calls.
    """
    return JointFeedback(controllers, rows, tabulate=False).act(obs, t)
