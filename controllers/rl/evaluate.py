"""Evaluation of a policy on full episodes, as cost over the TV-LQR optimum's, seed by seed.

Each episode is flown exactly as ``hypergym compare`` flies it
(:func:`controllers.compare.runner.fly_episode` on the scenario's environment, the full
profile, the comparison's seeds), and so is the TV-LQR on the same seed, which sees the same
initial state, parameter draws and disturbances. The TV-LQR costs are cached per scenario and
seed (:func:`tvlqr_costs`): every policy of a sweep is divided by the same numbers.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from controllers.compare.runner import fly_episode
from controllers.compare.scenarios import Scenario
from controllers.files import CorruptFileError, atomic_write_json, read_json
from controllers.policies import TVLQR
from controllers.protocol import Controller, bound

__all__ = ["EVAL_SEEDS", "Evaluation", "evaluate", "tvlqr_costs", "zero_state_actions"]

FloatArray = NDArray[np.float64]

EVAL_SEEDS: tuple[int, ...] = tuple(range(20))
"""The evaluation seeds: the comparison's first 20 (``hypergym compare`` flies 0, 1, ...)."""


@dataclass(frozen=True)
class Evaluation:
    """Full-episode results of one controller on scenarios x seeds.

    Attributes
    ----------
    scenarios : tuple of str
        Scenario names (rows).
    seeds : tuple of int
        Episode seeds (columns).
    cost, tvlqr : ndarray, shape (n_scenarios, n_seeds)
        Episode costs (the negative return, dimensionless) of the controller and of the
        TV-LQR on the same episodes.
    diverged : ndarray of bool, shape (n_scenarios, n_seeds)
        Whether the controller's episode terminated (a state left its limits).
    """

    scenarios: tuple[str, ...]
    seeds: tuple[int, ...]
    cost: FloatArray
    tvlqr: FloatArray
    diverged: NDArray[np.bool_]

    @property
    def ratio(self) -> FloatArray:
        """Cost over the TV-LQR's cost, per episode (inf for a diverged one)."""
        return np.where(self.diverged, np.inf, self.cost / self.tvlqr)

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dictionary."""
        return {"scenarios": list(self.scenarios), "seeds": list(self.seeds),
                "cost": self.cost.tolist(), "tvlqr": self.tvlqr.tolist(),
                "diverged": self.diverged.tolist()}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> Evaluation:
        """The evaluation of :meth:`to_json`'s dictionary."""
        return cls(tuple(data["scenarios"]), tuple(int(s) for s in data["seeds"]),
                   np.asarray(data["cost"], dtype=np.float64),
                   np.asarray(data["tvlqr"], dtype=np.float64),
                   np.asarray(data["diverged"], dtype=bool))


def tvlqr_costs(scenario: Scenario, seeds: Sequence[int], cache: Path | None = None
                ) -> FloatArray:
    """The TV-LQR's episode costs on ``scenario`` for ``seeds`` (cached in ``cache``)."""
    path = None if cache is None else cache / f"tvlqr-{scenario.name}.json"
    known: dict[str, float] = {}
    if path is not None and path.exists():
        try:
            known = read_json(path)
        except CorruptFileError:
            known = {}  # a damaged cache is recomputed
    missing = [s for s in seeds if str(s) not in known]
    if missing:
        env = scenario.make_env()
        ctrl = TVLQR(env)
        for s in missing:
            known[str(s)] = fly_episode(env, ctrl, int(s)).cost
        env.close()
        if path is not None:
            atomic_write_json(path, known)
    return np.array([known[str(s)] for s in seeds], dtype=np.float64)


def evaluate(controller: Controller, scenarios: Sequence[Scenario],
             seeds: Sequence[int] = EVAL_SEEDS, cache: Path | None = None) -> Evaluation:
    """Fly ``controller`` on every scenario and seed; divide by the TV-LQR's costs.

    A controller with a ``bind(scenario, env)`` method (one built on the scenario's nominal,
    :class:`~controllers.rl.residual.ResidualActor`) is bound to each scenario first.
    """
    cost = np.empty((len(scenarios), len(seeds)))
    diverged = np.zeros((len(scenarios), len(seeds)), dtype=bool)
    ref = np.empty_like(cost)
    for i, sc in enumerate(scenarios):
        env = sc.make_env()
        flown = bound(controller, sc, env)
        for j, s in enumerate(seeds):
            rec = fly_episode(env, flown, int(s))
            cost[i, j], diverged[i, j] = rec.cost, rec.terminated
        env.close()
        ref[i] = tvlqr_costs(sc, seeds, cache)
    return Evaluation(tuple(sc.name for sc in scenarios), tuple(int(s) for s in seeds), cost,
                      ref, diverged)


def zero_state_actions(controller: Any, scenario: Scenario, n_points: int = 50
                       ) -> tuple[FloatArray, NDArray[np.float32]]:
    """The action at zero error along the profile: the offset metric.

    Parameters
    ----------
    controller : NumpyActor
        A learned actor (its ``actions`` acts on a batch of raw observations).
    scenario : Scenario
        Gives the profile (its env's observation rows with the states zero).
    n_points : int
        Points along the profile.

    Returns
    -------
    t : ndarray, shape (n_points,)
        Times (s).
    actions : ndarray, shape (n_points, m)
        Normalised actions at zero state (zero for a zero-offset policy).
    """
    env = scenario.make_env()
    spec = env.unwrapped.config
    env.close()
    k = np.linspace(0, spec.n_steps, n_points).round().astype(int)
    rows = np.asarray(spec.schedule_rows)[k]
    return spec.t0 + k * spec.dt, controller.actions(rows)
