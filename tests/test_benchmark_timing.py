"""benchmarks/_timing.py: results written atomically, the old file kept on a failed write."""

import importlib
import json
import os
import sys
from pathlib import Path

import pytest

BENCH_DIR = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture(scope="module")
def _timing():
    sys.path.insert(0, str(BENCH_DIR))
    try:
        yield importlib.import_module("_timing")
    finally:
        sys.path.remove(str(BENCH_DIR))


def test_results_are_written_whole_and_returned(_timing, tmp_path, capsys):
    path = tmp_path / "deep" / "bench.json"
    got = _timing.write_results(path, {"ratio": 1.5, "runs": [1, 2]})
    assert got == {"ratio": 1.5, "runs": [1, 2]}
    assert json.loads(path.read_text()) == got
    assert f"written {path}" in capsys.readouterr().out
    assert [p.name for p in path.parent.iterdir()] == ["bench.json"]  # no temporary left


def test_a_write_that_fails_midway_leaves_the_previous_results(_timing, tmp_path,
                                                                 monkeypatch):
    path = tmp_path / "bench.json"
    _timing.write_results(path, {"ratio": 1.0})

    def crash(src, dst):
        raise OSError("killed before the rename")

    monkeypatch.setattr(os, "replace", crash)
    with pytest.raises(OSError, match="killed before the rename"):
        _timing.write_results(path, {"ratio": 2.0})
    assert json.loads(path.read_text()) == {"ratio": 1.0}
    assert [p.name for p in tmp_path.iterdir()] == ["bench.json"]
