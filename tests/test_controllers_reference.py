"""The controllers reproduce the reference outputs of ``tests/data/controller_reference.npz``.

Recorded by ``tests/data/record_controller_reference.py`` before the controllers' refactor:
every designed controller's actions along each scenario's grid, short episodes of the
comparison, ``dominant_tf`` and ``solve_linear``. Bit for bit on the kind of machine that
recorded the file, to ``TOLERANCE`` on another (the recording scripts' docstrings say why).
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

DATA = Path(__file__).resolve().parent / "data"


def _load(name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, DATA / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


rollouts = _load("record_reference_rollouts")
record = _load("record_controller_reference")
REFERENCE = np.load(record.OUT)
EXACT = str(REFERENCE["machine"]) == rollouts.machine_key()


def _check(group: str, got: dict[str, np.ndarray]) -> None:
    keys = {k for k in REFERENCE.files if k.startswith(group + "|")}
    assert {f"{group}|{k}" for k in got} == keys  # nothing missing, nothing new
    for name, value in got.items():
        rollouts.assert_matches(value, REFERENCE[f"{group}|{name}"], f"{group}|{name}", EXACT)


@pytest.mark.parametrize("scenario", record.SCENARIOS, ids=[s.name for s in record.SCENARIOS])
def test_every_design_acts_as_recorded_along_the_grid(scenario):
    _check(f"actions|{scenario.name}", record.actions(scenario))


@pytest.mark.parametrize("scenario", record.EPISODES, ids=[s.name for s in record.EPISODES])
def test_the_comparison_episodes_are_flown_as_recorded(scenario):
    _check(f"episodes|{scenario.name}", record.episodes(scenario))


def test_dominant_tf_is_as_recorded():
    _check("dominant_tf", record.transfer())


def test_solve_linear_is_as_recorded():
    _check("solve_linear", record.gms_linear())


def test_the_pins_are_not_trivial():
    # every design acts (no all-zero rows but the open loop's), unclipped (|a| < 1)
    for key in REFERENCE.files:
        if key.startswith("actions|") and not key.endswith(("|times", "|open-loop")):
            a = REFERENCE[key]
            assert np.all(np.abs(a).max(axis=1) > 0) and np.all(np.abs(a) < 1), key
