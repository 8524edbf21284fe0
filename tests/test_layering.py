"""Data flows one way: vehicle + atmosphere -> flight -> trajectories -> models -> envs.

The rules are checked on the source (``ast``), so every ``import`` and ``from`` statement counts,
including those inside functions, whether or not it runs.
"""

from __future__ import annotations

import ast
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

RULES = [
    ("hypergym/flight", ("hypergym.trajectories", "hypergym.models", "hypergym.envs")),
    ("hypergym/trajectories", ("hypergym.models", "hypergym.envs")),
    ("hypergym", ("controllers",)),
    ("controllers", ("hypergym.envs.core", "hypergym.envs.spec", "hypergym.envs.ltv_env",
                     "hypergym.envs.ltv_vector")),
    ("controllers/gms", ("hypergym", "controllers.design", "controllers.compare",
                         "controllers.policies", "controllers.rl")),
    ("controllers/design", ("controllers.compare", "controllers.policies", "controllers.rl")),
]
"""(folder, module prefixes that no module below it may import)."""

FLIGHT_MAY_IMPORT = ("hypergym.atmosphere", "hypergym.vehicles", "hypergym.units",
                     "hypergym.flight")
"""The only hypergym modules that :mod:`hypergym.flight` may import."""

ENVS_PHYSICS = ("hypergym.models.pitch", "hypergym.models.minor_circle",
                "hypergym.models.minor_circle_parts", "hypergym.models.planar", "scipy.linalg",
                "scipy.integrate")
"""Physics that :mod:`hypergym.envs` must not import: the environments own no physics."""
ENVS_MAY_IMPORT_MODELS = ("hypergym.models.plant", "hypergym.models.discretize",
                          "hypergym.models.pitch_plant", "hypergym.models.minor_circle_plant",
                          "hypergym.models.entry_plant")
"""The only parts of :mod:`hypergym.models` that :mod:`hypergym.envs` may import: the plants
and their discretisation (not the package itself, which re-exports the models)."""


def imported_modules(path: Path) -> list[tuple[int, str]]:
    """``(line, module)`` of every import statement in ``path``.

    ``from a import b`` gives both ``a`` and ``a.b`` (``b`` may be a submodule); relative
    imports are resolved against the file's package.
    """
    package = path.relative_to(ROOT).with_suffix("").parts[:-1]
    out: list[tuple[int, str]] = []
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            out += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parent = package[:len(package) - node.level + 1]
                base = ".".join([*parent, base] if base else parent)
            out.append((node.lineno, base))
            out += [(node.lineno, f"{base}.{alias.name}") for alias in node.names]
    return out


def _within(name: str, prefixes: tuple[str, ...]) -> bool:
    return any(name == p or name.startswith(p + ".") for p in prefixes)


def _offences(folder: str, bad: Callable[[str], bool]) -> list[str]:
    """``file:line imports module`` of each import statement below ``folder`` that is bad."""
    found: dict[tuple[str, int], str] = {}
    for path in sorted((ROOT / folder).rglob("*.py")):
        for line, name in imported_modules(path):
            if bad(name):
                found.setdefault((str(path.relative_to(ROOT)), line), name)
    return [f"{file}:{line} imports {name}" for (file, line), name in sorted(found.items())]


@pytest.mark.parametrize(("folder", "forbidden"), RULES, ids=[r[0] for r in RULES])
def test_no_upward_imports(folder, forbidden):
    found = _offences(folder, lambda name: _within(name, forbidden))
    assert not found, (f"modules under {folder}/ must not import {', '.join(forbidden)}:\n"
                       + "\n".join(found))


def test_flight_imports_only_atmosphere_vehicles_units():
    found = _offences("hypergym/flight", lambda name: _within(name, ("hypergym",))
                      and name != "hypergym" and not _within(name, FLIGHT_MAY_IMPORT))
    assert not found, (f"hypergym/flight may import only {', '.join(FLIGHT_MAY_IMPORT)}:\n"
                       + "\n".join(found))


def test_envs_own_no_physics():
    def bad(name: str) -> bool:
        return _within(name, ENVS_PHYSICS) or (_within(name, ("hypergym.models",))
                                               and not _within(name, ENVS_MAY_IMPORT_MODELS))

    found = _offences("hypergym/envs", bad)
    assert not found, (f"modules under hypergym/envs/ must not import {', '.join(ENVS_PHYSICS)}"
                       f" and may import from hypergym.models only "
                       f"{', '.join(ENVS_MAY_IMPORT_MODELS)}:\n" + "\n".join(found))


def test_moved_names_stay_importable_from_the_old_packages():
    import hypergym.flight as flight
    import hypergym.models as models
    import hypergym.trajectories as trajectories
    import hypergym.trajectories.dynamics as dynamics

    assert trajectories.Planet is dynamics.Planet is flight.Planet
    assert trajectories.betts_earth is dynamics.betts_earth is flight.betts_earth
    for name in ("RigidBodyParams", "trim_minor_circle", "MinorCircleTrim", "DEFAULT_ALTITUDE",
                 "LOCAL_STATE_NAMES", "from_local", "to_local", "local_dynamics",
                 "rigid_body_rates"):
        assert getattr(models, name) is getattr(flight, name), name
    assert not (ROOT / "hypergym/models/rigid_body.py").exists()
    assert not (ROOT / "hypergym/models/trim.py").exists()
