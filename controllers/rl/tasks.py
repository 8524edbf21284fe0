"""The reinforcement-learning tasks: what a policy trains on, and what it is judged on.

Training and evaluation differ on purpose:

* **Training** is on *task windows*: episodes of a few hundred steps starting at a time drawn
  uniformly along the profile, from the usual initial dispersion, truncated (not terminated)
  at their end so that the learner bootstraps through it. A full re-entry is 11,100 steps, so
  a training budget of a million steps holds fewer than a hundred whole upsets, nearly all of
  them spent regulating a state that has already decayed; windows give the learner thousands
  of upsets, spread over the whole schedule.
* **Evaluation** is on the full profile, exactly as ``hypergym compare`` flies it (the same
  scenarios, the same seeds), as cost over the TV-LQR optimum's cost on the same episode.

A :class:`Family` is one of the three families of the benchmark (re-entry pitch,
minor-circle longitudinal, minor-circle lateral): its env id, its training make-kwargs (one
per training environment, cycled), its curriculum, and its evaluation scenarios.

Normalisation is fixed, not running: :class:`Normalizer` is built from the training envs'
specifications, so that it does not follow the training distribution and so that a zero state
is a zero observation (:mod:`controllers.rl.zero_offset` needs this):

* the state rows are divided by the initial dispersion's half-widths (in observation units);
* the progress and scheduling rows are mapped affinely from their range along the training
  profiles to ``[-1, 1]``;
* the reward is divided by ``dt b' Q b`` (``b`` the dispersion half-widths), the per-step cost
  of a state at the edge of the dispersion, so that a reward per step is of order one at the
  start of a window and falls towards zero as the state is regulated.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from controllers.compare.scenarios import MC_CIRCLES, Scenario, is_disturbed, scenarios

__all__ = ["ES_FAMILY", "FAMILIES", "HOLDOUT_FAMILIES", "RESIDUAL_FAMILIES", "THRUST_FAMILY",
           "Family", "Normalizer", "family"]

FloatArray = NDArray[np.float64]

WINDOW_STEPS = 300
"""Steps of a training window (30 s of re-entry at dt = 0.1 s, 15 s of minor circle)."""


@dataclass(frozen=True)
class Normalizer:
    """A fixed affine map of observations and a fixed scale of rewards.

    Attributes
    ----------
    offset, scale : tuple of float
        ``z = (obs - offset) / scale`` row by row (observation units); ``offset`` is zero on
        the state rows.
    reward_scale : float
        ``r_train = r / reward_scale`` (the env's reward units).
    n_states : int
        Leading observation rows that are states.
    """

    offset: tuple[float, ...]
    scale: tuple[float, ...]
    reward_scale: float
    n_states: int

    def __post_init__(self) -> None:
        if len(self.offset) != len(self.scale):
            raise ValueError(f"offset and scale differ in length: {len(self.offset)} and "
                             f"{len(self.scale)}")
        if not all(np.isfinite(self.scale)) or min(self.scale) <= 0.0:
            raise ValueError(f"every scale must be finite and > 0, got {self.scale}")
        if any(self.offset[: self.n_states]):
            raise ValueError("the state rows must have zero offset (a zero state must be a "
                             f"zero observation), got {self.offset[: self.n_states]}")
        if not (np.isfinite(self.reward_scale) and self.reward_scale > 0):
            raise ValueError(f"reward_scale must be finite and > 0, got {self.reward_scale}")

    @classmethod
    def from_specs(cls, specs: Sequence[Any]) -> Normalizer:
        """The normaliser of environments with specifications ``specs`` (one family).

        Parameters
        ----------
        specs : sequence of EnvSpec
            The training environments' specifications (``env.unwrapped.config``); they must
            share the observation layout, dispersion, weights and step.
        """
        first = specs[0]
        n = first.n_states
        b = np.asarray(first.initial_bounds, dtype=np.float64)
        for s in specs[1:]:
            if (s.obs_names != first.obs_names or not np.array_equal(s.initial_bounds, b)
                    or not np.array_equal(s.Q, first.Q) or s.dt != first.dt):
                raise ValueError("the training environments differ in their observation "
                                 "layout, dispersion, weights or step")
        rows = np.concatenate([np.asarray(s.schedule_rows, dtype=np.float64)[:, n:]
                               for s in specs])
        lo, hi = rows.min(axis=0), rows.max(axis=0)
        half = np.where(hi > lo, 0.5 * (hi - lo), 1.0)  # a constant row is only shifted
        state_scale = b * np.asarray(first.to_obs, dtype=np.float64)
        return cls(offset=(0.0,) * n + tuple((0.5 * (lo + hi)).tolist()),
                   scale=tuple(state_scale.tolist()) + tuple(half.tolist()),
                   reward_scale=float(first.dt * b @ first.Q @ b), n_states=n)

    def observation(self, obs: NDArray[Any]) -> NDArray[np.float32]:
        """Normalised observations (float32), one row or a batch."""
        z = (np.asarray(obs, dtype=np.float64) - np.asarray(self.offset)) / np.asarray(
            self.scale)
        return z.astype(np.float32)

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dictionary (:meth:`from_json` reads it back)."""
        return {"offset": list(self.offset), "scale": list(self.scale),
                "reward_scale": self.reward_scale, "n_states": self.n_states}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> Normalizer:
        """The normaliser of :meth:`to_json`'s dictionary (validated)."""
        try:
            return cls(offset=tuple(float(v) for v in data["offset"]),
                       scale=tuple(float(v) for v in data["scale"]),
                       reward_scale=float(data["reward_scale"]),
                       n_states=int(data["n_states"]))
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"not a normaliser: {json.dumps(data)[:200]} ({exc})") from None


@dataclass(frozen=True)
class Family:
    """One family of the RL benchmark.

    Attributes
    ----------
    name : str
        ``reentry_pitch``, ``minor_circle_long``, ``minor_circle_lat``, ``reentry_lateral``
        or ``minor_circle_long_thrust``.
    env_id : str
        Registered environment.
    train_kwargs : tuple of dict
        Make-kwargs of the training environments, cycled over the parallel envs; each holds
        a task window. Clean and disturbed halves: the policy is trained on both.
    eval_clean, eval_disturbed : tuple of str
        Names of the comparison scenarios the policy is evaluated on (full episodes).
    method : str or None
        The placement of the designs a residual policy corrects (:attr:`controllers.compare.
        scenarios.Scenario.method`; None: the loop's default).
    """

    name: str
    env_id: str
    train_kwargs: tuple[dict[str, Any], ...]
    eval_clean: tuple[str, ...]
    eval_disturbed: tuple[str, ...]
    method: str | None = None

    def scenarios(self, condition: str) -> list[Scenario]:
        """The evaluation scenarios of ``condition`` (``"clean"`` or ``"disturbed"``)."""
        if condition not in ("clean", "disturbed"):
            raise ValueError(f"condition must be 'clean' or 'disturbed', got {condition!r}")
        names = self.eval_clean if condition == "clean" else self.eval_disturbed
        main, sweep = scenarios(full=True)
        by_name = {s.name: s for s in main + sweep}
        return [by_name[n] for n in names]

    def make_train_env(self, i: int, *, render_mode: str | None = None,
                       tasks: Sequence[dict[str, Any]] | None = None) -> Any:
        """Training environment ``i`` (its make-kwargs cycled), without a time limit.

        ``tasks`` replaces :attr:`train_kwargs` (a curriculum stage's).
        """
        import gymnasium as gym

        import hypergym  # noqa: F401  (registers the environments)

        pool = self.train_kwargs if tasks is None else tuple(tasks)
        kw = dict(pool[i % len(pool)])
        return gym.make(self.env_id, max_episode_steps=None, render_mode=render_mode, **kw)

    def curriculum(self) -> tuple[tuple[float, tuple[dict[str, Any], ...]], ...]:
        """The staged curriculum: ``(end, make-kwargs)`` pairs, ``end`` a budget fraction.

        Clean windows first, then every training task (clean and disturbed). On the minor
        circle, the first stage flies the largest circle alone (r_bar = 1, the great circle, the
        least banked), the second every circle clean, the third every task. The normaliser is
        the family's, from every task, throughout. The last stage's make-kwargs are
        :attr:`train_kwargs`.
        """
        clean = tuple(k for k in self.train_kwargs if not is_disturbed(k))
        stages: list[tuple[float, tuple[dict[str, Any], ...]]] = []
        radii = sorted({k["r_bar"] for k in clean if "r_bar" in k}, reverse=True)
        if len(radii) > 1:
            stages.append((0.2, tuple(k for k in clean if k["r_bar"] == radii[0])))
        stages.append((0.5, clean))
        stages.append((1.0, self.train_kwargs))
        return tuple(stages)

    def normalizer(self) -> Normalizer:
        """The fixed normaliser of this family's training environments."""
        envs = [self.make_train_env(i) for i in range(len(self.train_kwargs))]
        try:
            return Normalizer.from_specs([e.unwrapped.config
                                          for e in envs])
        finally:
            for e in envs:
                e.close()


def _window(horizon_s: float, dt: float) -> tuple[float, float, float]:
    duration = WINDOW_STEPS * dt
    return (0.0, max(0.0, horizon_s - duration), duration)


def _reentry() -> Family:
    from controllers.compare.scenarios import DISTURBED

    window = _window(_horizon("hypergym/ReentryPitch-v0"), 0.1)
    clean = {"window": window}
    disturbed = {**DISTURBED, "window": window}
    return Family("reentry_pitch", "hypergym/ReentryPitch-v0", (clean, disturbed),
                  eval_clean=("shuttle",), eval_disturbed=("shuttle-disturbed",))


def _minor_circle(loop: str, holdout: float | None = None, thrust: bool = False,
                  method: str | None = None) -> Family:
    from controllers.compare.scenarios import MC_DISTURBED

    env_id = {"long": "hypergym/MinorCircleLongitudinal-v0",
              "lat": "hypergym/MinorCircleLateral-v0"}[loop]
    kws: list[dict[str, Any]] = []
    for r in MC_CIRCLES:
        if r == holdout:
            continue
        # the windows start anywhere along the circle's program at eps = 1e-3
        horizon = _horizon(env_id, r_bar=r)
        window = _window(horizon, 0.05)
        extra = {"thrust": True} if thrust else {}
        kws.append({"r_bar": r, "window": window, **extra})
        kws.append({"r_bar": r, "window": window, **MC_DISTURBED, **extra})
    es = method == "eigenstructure"
    tag = f"mc-{loop}" + ("-thrust" if thrust else "") + ("-es" if es else "")
    judged = MC_CIRCLES if holdout is None else (holdout,)
    suffix = ("" if holdout is None else "_holdout") + ("_thrust" if thrust else "") + (
        "_es" if es else "")
    disturbed = tuple(f"{tag}-r{r:g}-disturbed" for r in judged)
    if es:  # the comparison flies the eigenstructure designs disturbed on r_bar = 0.5 only
        disturbed = (f"{tag}-r0.5-disturbed",)
    return Family(f"minor_circle_{loop}" + suffix, env_id,
                  tuple(kws), eval_clean=tuple(f"{tag}-r{r:g}" for r in judged),
                  eval_disturbed=disturbed, method=method)


def _entry_lateral() -> Family:
    from controllers.compare.scenarios import MC_DISTURBED

    env_id = "hypergym/ReentryLateral-v0"
    window = _window(_horizon(env_id), 0.1)
    return Family("reentry_lateral", env_id,
                  ({"window": window}, {**MC_DISTURBED, "window": window}),
                  eval_clean=("entry-lat",), eval_disturbed=("entry-lat-disturbed",))


def _horizon(env_id: str, **kwargs: Any) -> float:
    """Length of the episode grid of ``env_id`` made with ``kwargs`` (s)."""
    import gymnasium as gym

    import hypergym  # noqa: F401

    env = gym.make(env_id, max_episode_steps=None, **kwargs)
    spec = env.unwrapped.config  # type: ignore[attr-defined]
    env.close()
    return float(spec.n_steps * spec.dt)


THRUST_FAMILY = "minor_circle_long_thrust"
"""The longitudinal circles with thrust and elevon (``thrust=True``), evaluated on the
``mc-long-thrust-*`` scenarios."""
FAMILIES: tuple[str, ...] = ("reentry_pitch", "minor_circle_long", "minor_circle_lat",
                             "reentry_lateral", THRUST_FAMILY)
"""The families of the benchmark (``reentry_lateral``: the generic vehicle's entry, lateral
loop, 30 s windows anywhere along it, clean and disturbed; :data:`THRUST_FAMILY`)."""
HOLDOUT_FAMILIES: tuple[str, ...] = ("minor_circle_long_holdout", "minor_circle_lat_holdout")
"""The held-out-circle splits: trained on r_bar = 1.0 and 0.1 only (the training normaliser
too), evaluated on r_bar = 0.5 alone, a circle never flown in training."""
ES_FAMILY = "minor_circle_lat_es"
"""The lateral circles with the eigenstructure designs (aileron and rudder placed together),
evaluated on the ``mc-lat-es-*`` scenarios: the env and training tasks of
``minor_circle_lat``, the designs of ``method="eigenstructure"``."""
RESIDUAL_FAMILIES: tuple[str, ...] = (ES_FAMILY,)
"""Families that differ from another only by the design a residual policy corrects: only the
residual trains on them (a plain policy would be the other family's, whose env it is)."""


def family(name: str) -> Family:
    """The :class:`Family` called ``name``.

    One of :data:`FAMILIES`, :data:`HOLDOUT_FAMILIES` or :data:`RESIDUAL_FAMILIES`.
    """
    if name == "reentry_pitch":
        return _reentry()
    if name == "minor_circle_long":
        return _minor_circle("long")
    if name == "minor_circle_lat":
        return _minor_circle("lat")
    if name == "reentry_lateral":
        return _entry_lateral()
    if name == THRUST_FAMILY:
        return _minor_circle("long", thrust=True)
    if name in HOLDOUT_FAMILIES:
        return _minor_circle(name.split("_")[2], holdout=0.5)
    if name == ES_FAMILY:
        return _minor_circle("lat", method="eigenstructure")
    raise ValueError(f"unknown family {name!r}; known: "
                     f"{list(FAMILIES + HOLDOUT_FAMILIES + RESIDUAL_FAMILIES)}")
