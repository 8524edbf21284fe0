"""The controllers of the comparison: a table from name to factory.

``hypergym compare --controllers``, :func:`~controllers.compare.builtin.build_controllers`
and the report all read :data:`REGISTRY`; a controller the table does not hold does not exist
for them.

How to add a controller
-----------------------
1. Write its factory: ``factory(ctx) -> Controller``, where ``ctx`` is a :class:`BuildContext`
   (the scenario, its environment, the policy folder and the nominal's models, built once per
   scenario). The factory designs on the scenario's nominal only, never on an episode's draws.
2. The controller follows :class:`controllers.protocol.Controller`: ``reset(seed=)``,
   ``act(obs, t)`` returning the environment's normalised action, and a ``name`` equal to the
   registry key (the episode cache and the report key on it).
3. A learned controller's factory loads its files and raises ``FileNotFoundError`` or
   :class:`~controllers.files.CorruptFileError` when they are missing or damaged: the
   comparison then skips it, naming the reason, and flies the others. Give it
   ``learned=True`` and a ``fingerprint`` attribute (a hash of its files), so that a
   republished policy is flown again instead of being read from the cache.
4. Add the entry, ``Entry(description, reentry=..., minor_circle=...)``, to
   :data:`REGISTRY` with :func:`register`: either factory may be None where the controller
   has no design for that family (the comparison then refuses the pair by name). A
   scheduled design (GMS or frozen-point gains) says ``scheduled=True``, and the report
   ranks it with the others.
5. Add it to the README's controller table (the report writes the descriptions itself), and a
   test in ``tests/test_compare.py`` that builds it on one scenario of each family it serves.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

from controllers.protocol import Controller

__all__ = ["REGISTRY", "BuildContext", "Entry", "Factory", "register", "scheduled_designs"]

Factory = Callable[["BuildContext"], Controller]
"""A controller factory: the build context in, the controller out."""


@dataclass(frozen=True, eq=False)
class BuildContext:
    """What a factory builds on: one scenario, its environment and the policy folder.

    Attributes
    ----------
    scenario : Scenario
        The scenario (:class:`controllers.compare.scenarios.Scenario`).
    env : gymnasium.Env
        Its environment (the factories read the action limits and time grid from it).
    policy_dir : Path
        Where the learned policies are (``<algo>_<family>/`` folders).
    """

    scenario: Any
    env: Any
    policy_dir: Path

    @cached_property
    def pitch_model(self) -> Any:
        """The re-entry scenario's pitch model (:func:`hypergym.models.reentry_pitch`)."""
        from hypergym.models import reentry_pitch

        return reentry_pitch(self.scenario.nominal())

    @property
    def family(self) -> str:
        """The scenario's RL family, as in ``policies/<algo>_<family>/``.

        ``"reentry_pitch"``, ``"minor_circle_long"``, ``"minor_circle_long_thrust"`` (thrust
        and elevon), ``"minor_circle_lat"``, ``"minor_circle_lat_es"`` (the eigenstructure
        designs' scenarios), or ``"reentry_lateral"`` (the generic entry's lateral loop).
        """
        fam = self.env_family
        if self.scenario.method != "eigenstructure":
            return fam
        cone = fam.endswith("_cone")
        return fam.removesuffix("_cone") + "_es" + ("_cone" if cone else "")

    @property
    def env_family(self) -> str:
        """The RL family of the scenario's env alone, whatever its designs.

        :attr:`family` without the design method's ``"_es"``: the eigenstructure scenarios fly
        the env of the loop-at-a-time ones, so a policy that does not build on a design (PPO,
        SAC, TD3) is the same policy on both; a residual policy corrects one design and keeps
        :attr:`family`.
        """
        loop = self.scenario.loop
        if self.scenario.profile == "generic-entry":
            return "reentry_lateral"
        if loop is None:
            return "reentry_pitch"
        return f"minor_circle_{loop}" + ("_thrust" if self.scenario.thrust else "") + (
            "_cone" if self.scenario.vehicle == "winged-cone" else "")


@dataclass(frozen=True)
class Entry:
    """One controller of the comparison.

    Attributes
    ----------
    description : str
        One line for the report and the README (what it is, where it lives).
    reentry, minor_circle : callable or None
        Factories for the re-entry and the minor-circle scenarios (None: not designed there).
    learned : bool
        Whether it is loaded from policy files (skipped, with the reason, when they are
        missing or corrupt).
    scheduled : bool
        Whether it is a scheduled design (GMS or frozen-point gains): the report ranks these
        against each other, criterion by criterion (:func:`scheduled_designs`).
    """

    description: str
    reentry: Factory | None = None
    minor_circle: Factory | None = None
    learned: bool = False
    scheduled: bool = False

    def factory(self, ctx: BuildContext) -> Factory | None:
        """The factory for ``ctx``'s family, or None."""
        return self.reentry if ctx.scenario.loop is None else self.minor_circle


REGISTRY: dict[str, Entry] = {}
"""Every controller of the comparison, by name, in the order the comparison flies them."""


def register(name: str, entry: Entry) -> None:
    """Add ``entry`` under ``name`` (a new name: an existing one is refused, by name)."""
    if not isinstance(name, str) or not name:
        raise ValueError(f"a controller name must be a non-empty string, got {name!r}")
    if name in REGISTRY:
        raise ValueError(f"controller {name!r} is already registered")
    if not isinstance(entry, Entry):
        raise TypeError(f"entry must be an Entry, got {type(entry).__name__}")
    REGISTRY[name] = entry


def scheduled_designs() -> tuple[str, ...]:
    """The registered scheduled designs (``Entry.scheduled``), in the registry's order."""
    return tuple(name for name, entry in REGISTRY.items() if entry.scheduled)
