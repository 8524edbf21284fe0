"""Residual reinforcement learning: a learned correction on top of the GMS-scheduled design.

The command flown is ``clip(a_gms(obs, t) + a_res(obs), -1, 1)``: ``a_gms`` the
GMS-scheduled state feedback of the comparison (``"gms"`` of
:func:`controllers.compare.scenarios.build_controllers`, designed on the episode's nominal)
and ``a_res`` a zero-offset PPO policy (:mod:`controllers.rl.zero_offset`). Both are zero at
zero error, so the sum is too. The learner starts from the design (SB3 initialises PPO's action
head near zero), so it starts stable where the design is, and it only has to learn what the
design leaves to the optimum.

* :class:`ResidualWrapper`: a training environment whose action is the correction.
* :class:`ResidualActor`: the correction's actor plus the design, as a
  :class:`~controllers.protocol.Controller` of the comparison; it is bound to a scenario
  (:meth:`ResidualActor.bind`), because the design is.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from controllers.compare.scenarios import ENTRY_LATERAL, Scenario, build_controllers
from controllers.protocol import Controller, unit_command
from controllers.rl.tasks import Family

__all__ = ["BASE", "ResidualActor", "ResidualWrapper", "base_controller", "residual_train_env",
           "train_scenario"]

BASE = "gms"
"""The design the residual corrects (a controller name of the comparison)."""


def base_controller(scenario: Scenario, env: Any) -> Controller:
    """The design :data:`BASE` on ``scenario``'s nominal, acting in ``env``."""
    built, skipped = build_controllers(scenario, env, names=(BASE,))
    if not built:
        raise RuntimeError(f"the base design {BASE!r} cannot be built: {skipped}")
    return built[0]


def train_scenario(fam: Family, kw: dict[str, Any]) -> Scenario:
    """The scenario whose nominal a training environment of ``fam`` made with ``kw`` flies.

    Re-entry training flies the environment's default profile, the Shuttle entry, and entry
    lateral training the generic entry; minor-circle training flies the circle ``r_bar`` of
    its make-kwargs at ``eps`` (default 1e-3), with thrust when they turn it on, and with the
    family's design method (:attr:`~controllers.rl.tasks.Family.method`).
    """
    if fam.env_id == "hypergym/ReentryPitch-v0":
        if "profile" in kw:
            raise ValueError("a residual family must fly the default (Shuttle) profile")
        return Scenario("train-shuttle", "shuttle")
    if fam.env_id == "hypergym/ReentryLateral-v0":
        if "profile" in kw:
            raise ValueError("a residual family must fly the default (generic entry) nominal")
        return Scenario("train-entry-lat", ENTRY_LATERAL, loop="lat")
    loop = "long" if fam.env_id.startswith("hypergym/MinorCircleLongitudinal") else "lat"
    thrust = {"thrust": True} if kw.get("thrust") else {}
    return Scenario(f"train-mc-{loop}", "minor-circle", loop=loop,
                    r_bar=float(kw.get("r_bar", 0.5)), eps=float(kw.get("eps", 1e-3)),
                    env_kwargs=thrust, method=fam.method)


class ResidualWrapper(gym.Wrapper):
    """An environment whose action is a correction to a design's command.

    Parameters
    ----------
    env : gymnasium.Env
        A hypergym environment.
    base : Controller
        The design; ``base.act(obs, t)`` is evaluated on the observation the learner sees and
        the time of the step (s, ``info["t"]``).
    """

    def __init__(self, env: gym.Env, base: Controller) -> None:
        super().__init__(env)
        self.base = base
        self._obs: NDArray[Any] | None = None
        self._t = 0.0

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        """Reset the environment and the design; keeps the observation and time."""
        obs, info = self.env.reset(**kwargs)
        self.base.reset()
        self._obs, self._t = obs, float(info["t"])
        return obs, info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """Fly ``clip(design + action, -1, 1)``; ``action`` is the correction (normalised)."""
        if self._obs is None:
            raise RuntimeError("call reset() before step()")
        total = unit_command(self.base.act(self._obs, self._t) + np.asarray(action, np.float32))
        obs, r, terminated, truncated, info = self.env.step(total)
        self._obs, self._t = obs, float(info["t"])
        return obs, float(r), terminated, truncated, info


def residual_train_env(fam: Family, i: int, tasks: Sequence[dict[str, Any]] | None = None
                       ) -> gym.Env:
    """Training environment ``i`` of ``fam`` with the design of its nominal as the base.

    ``tasks`` replaces the family's make-kwargs (a curriculum stage's), cycled as they are.
    """
    pool = fam.train_kwargs if tasks is None else tuple(tasks)
    env = fam.make_train_env(i, tasks=pool)
    return ResidualWrapper(env, base_controller(train_scenario(fam, pool[i % len(pool)]), env))


class ResidualActor:
    """A learned correction plus the design it corrects (module notes).

    Parameters
    ----------
    residual : NumpyActor
        The correction's deterministic actor.
    base : Controller, optional
        The design; None until :meth:`bind` gives the scenario.
    name : str
        Its name in comparisons.
    """

    def __init__(self, residual: Any, base: Controller | None = None,
                 name: str = "ppo-residual") -> None:
        self.residual = residual
        self.base = base
        self.name = name
        self.fingerprint: str | None = getattr(residual, "fingerprint", None)

    @property
    def rowwise(self) -> bool:
        """Whether any batch acts row by row: the design's say (the correction's does)."""
        return bool(getattr(self.base, "rowwise", False))

    def bind(self, scenario: Scenario, env: Any) -> ResidualActor:
        """The same correction on the design of ``scenario``'s nominal, in ``env``."""
        return ResidualActor(self.residual, base_controller(scenario, env), self.name)

    def reset(self, profile: Any = None, seed: int | None = None) -> None:
        """Reset the design (the correction is memoryless)."""
        if self.base is None:
            raise RuntimeError("bind() the residual actor to a scenario before flying it")
        self.base.reset(profile, seed)

    def act(self, obs: NDArray[Any], t: Any) -> NDArray[np.float32]:
        """Normalised command: the design's plus the correction's, clipped to [-1, 1].

        One observation or a batch, as the design and the correction take them.
        """
        if self.base is None:
            raise RuntimeError("bind() the residual actor to a scenario before flying it")
        return unit_command(self.base.act(obs, t) + self.residual.act(obs, t))

    def actions(self, obs: NDArray[Any]) -> NDArray[np.float32]:
        """The correction's actions on a batch of raw observations (the offset metric).

        At zero state, where the offset metric evaluates it, the design's command is zero
        (linear state feedback), so this is the whole command there.
        """
        return np.asarray(self.residual.actions(obs))
