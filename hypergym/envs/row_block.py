"""A block of consecutive rows of a native vector env, seen as a vector env of its own.

Several controllers can fly one scenario through one vector env, each on its own block of rows
(:func:`controllers.compare.batch.fly_group`): one step of the env then advances every
controller's episodes, and the env's per-step cost is paid once instead of once per
controller. A controller is built on its :class:`RowBlock`, which shows it what a vector env of
that many sub-environments would: the configuration, the step grid, the current episodes' scale
factors and their discrete models, row ``i`` of the block being row ``start + i`` of the env.
The block only reads; the env is reset and stepped by its owner.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.vector import VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from hypergym.envs.validate import is_int, row_index

__all__ = ["RowBlock"]


class RowBlock(VectorEnv[NDArray[np.float32], NDArray[np.float32], NDArray[Any]]):
    """Rows ``start .. start + num_envs - 1`` of a native vector env (module notes).

    Parameters
    ----------
    venv : hypergym.envs.ltv_vector.LTVVectorEnv
        The vector env (possibly wrapped; its ``unwrapped`` is used).
    start : int
        Its first row.
    num_envs : int
        Rows of the block.

    Raises
    ------
    ValueError
        If the block does not lie inside the env's rows.
    """

    def __init__(self, venv: Any, start: int, num_envs: int) -> None:
        base = venv.unwrapped
        total = int(base.num_envs)
        if not is_int(start) or not is_int(num_envs) or num_envs < 1 or not (
                0 <= start and start + num_envs <= total):
            raise ValueError(f"rows start={start!r}, num_envs={num_envs!r} must lie inside the "
                             f"vector env's {total} rows")
        self.parent = base
        self.start = int(start)
        self.num_envs = int(num_envs)
        self.config = base.config
        self.metadata = base.metadata
        self.render_mode = None
        self.single_observation_space = base.single_observation_space
        self.single_action_space = base.single_action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)

    @property
    def rows(self) -> slice:
        """The block's rows in the env."""
        return slice(self.start, self.start + self.num_envs)

    @property
    def n_steps(self) -> int:
        """Control steps of the episode grid."""
        return int(self.parent.n_steps)

    @property
    def scales(self) -> NDArray[np.float64]:
        """Scale factors of the block's current episodes, ``(num_envs, n_scales)`` (a view)."""
        return np.asarray(self.parent.scales[self.rows])

    def transitions(self, index: int = 0) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Discrete model of the block's row ``index``: the env's row ``start + index``.

        Raises
        ------
        ValueError
            For an index outside ``0 .. num_envs - 1``.
        """
        result: tuple[NDArray[np.float64], NDArray[np.float64]] = self.parent.transitions(
            self.start + row_index("index", index, self.num_envs))
        return result

    def reset(self, *, seed: Any = None, options: Any = None) -> Any:
        """Refused: the block is a view; reset the env that owns it."""
        raise RuntimeError("a RowBlock is a view of a vector env's rows: reset that env")

    def step(self, actions: Any) -> Any:
        """Refused: the block is a view; step the env that owns it."""
        raise RuntimeError("a RowBlock is a view of a vector env's rows: step that env")
