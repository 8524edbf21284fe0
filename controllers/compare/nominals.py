"""Each nominal of a run built once, wherever its flights go.

A scenario's nominal (an entry trajectory, a trimmed minor circle, the generic entry's 6-DoF
nominal) takes seconds; the episodes of one controller on it, a fraction of a second to a
few seconds. On one process the nominal is memoised and built once. On a pool or a cluster,
every worker that flies a scenario would build its nominal again (two workers on the same
circle, twice), so the driver first sends one :func:`build_nominals` job per distinct nominal,
several at once, and then ships each flight job the nominal it needs (:class:`Nominal`,
:func:`seed_nominals`): a worker takes it instead of building its own. The value is the
builder's result moved by pickling, so every number computed from it is the same bit for bit.

The scenarios of one nominal share its :func:`nominal_key`: the entry profile's name, the
generic entry's compression, or a minor circle's ``(r_bar, eps, vehicle)``, whatever the loop,
the disturbances or the fidelity.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from controllers.compare.designs import ENTRY_LATERAL, ENTRY_LATERAL_NOMINALS
from controllers.compare.scenarios import ENTRY_PROFILES, Scenario
from hypergym.memo import SeededMemo
from hypergym.trajectories.minor_circle import PROFILES

__all__ = ["Nominal", "build_nominals", "nominal_key", "seed_nominals"]

_MEMOS: dict[str, SeededMemo[Any]] = {"entry": ENTRY_PROFILES, "minor-circle": PROFILES,
                                      "entry-lateral": ENTRY_LATERAL_NOMINALS}


def nominal_key(scenario: Scenario) -> tuple[str, tuple[Hashable, ...]]:
    """Which memo holds the scenario's nominal, and its key there (module notes)."""
    if scenario.profile == ENTRY_LATERAL:
        return "entry-lateral", (float(scenario.compression),)
    if scenario.loop is not None:
        return "minor-circle", (float(scenario.r_bar), float(scenario.eps), None,
                                scenario.vehicle)
    return "entry", (scenario.profile,)


@dataclass(frozen=True)
class Nominal:
    """A nominal built by one process, to hand to others.

    Attributes
    ----------
    memo : str
        Which memo holds it (``"entry"``, ``"minor-circle"`` or ``"entry-lateral"``).
    key : tuple
        Its key there.
    value : object
        The nominal.
    steps : dict of str to int
        The episode steps of each scenario it was built for (by name), for ordering the
        flight jobs longest first.
    """

    memo: str
    key: tuple[Hashable, ...]
    value: Any
    steps: dict[str, int]


def build_nominals(scenarios: Sequence[Scenario]) -> Nominal:
    """The nominal of scenarios that share one, built (or taken from this process's memo).

    Parameters
    ----------
    scenarios : sequence of Scenario
        At least one; all with the same :func:`nominal_key`.

    Returns
    -------
    Nominal
        With each scenario's episode steps (its environment's ``n_steps``).

    Raises
    ------
    ValueError
        If there are none, or their nominals differ.
    """
    if not scenarios:
        raise ValueError("build_nominals needs at least one scenario")
    memo, key = nominal_key(scenarios[0])
    for sc in scenarios[1:]:
        if nominal_key(sc) != (memo, key):
            raise ValueError(f"scenarios {scenarios[0].name!r} and {sc.name!r} do not share "
                             f"a nominal: {(memo, key)} against {nominal_key(sc)}")
    scenarios[0].nominal()  # built into its memo (the entry kind keeps it uncompressed)
    value = _MEMOS[memo](*key)
    steps = {}
    for sc in scenarios:
        env = sc.make_env()
        try:
            steps[sc.name] = int(env.unwrapped.n_steps)
        finally:
            env.close()
    return Nominal(memo, key, value, steps)


def seed_nominals(nominals: Iterable[Nominal]) -> None:
    """Give this process's memos the nominals (a memo that holds one already keeps its own)."""
    for nom in nominals:
        if nom.memo not in _MEMOS:
            raise ValueError(f"unknown nominal memo {nom.memo!r}; known: {sorted(_MEMOS)}")
        _MEMOS[nom.memo].seed(nom.key, nom.value)
