"""Crash-safe files: atomic writes, and corrupt files named."""

from __future__ import annotations

import json

import pytest

from controllers.files import CorruptFileError, atomic_write_bytes, atomic_write_json, read_json


def test_atomic_write_replaces_and_leaves_no_temporary(tmp_path):
    p = tmp_path / "sub" / "a.json"
    atomic_write_json(p, {"x": 1})
    atomic_write_json(p, {"x": 2})
    assert read_json(p, ("x",)) == {"x": 2}
    assert sorted(q.name for q in p.parent.iterdir()) == ["a.json"]


def test_a_failed_write_keeps_the_old_file(tmp_path):
    p = tmp_path / "a.json"
    atomic_write_json(p, {"x": 1})
    with pytest.raises(TypeError):
        atomic_write_bytes(p, "not bytes")  # type: ignore[arg-type]
    assert json.loads(p.read_text()) == {"x": 1}
    assert [q.name for q in tmp_path.iterdir()] == ["a.json"]


@pytest.mark.parametrize("durable", [True, False])
def test_only_a_durable_write_syncs_and_both_replace_atomically(tmp_path, monkeypatch, durable):
    import os

    synced = []
    real = os.fsync
    monkeypatch.setattr(os, "fsync", lambda fd: (synced.append(fd), real(fd)))
    p = tmp_path / "a.json"
    atomic_write_json(p, {"x": 1}, durable=durable)
    atomic_write_json(p, {"x": 2}, durable=durable)
    assert read_json(p, ("x",)) == {"x": 2}
    assert [q.name for q in tmp_path.iterdir()] == ["a.json"]
    assert len(synced) == (2 if durable else 0)


@pytest.mark.parametrize(("text", "reason"), [('{"cost": 1.0, "tv', "not valid JSON"),
                                              ("", "not valid JSON"), ("[1, 2]", "list"),
                                              ("{}", "missing")])
def test_corrupt_files_are_named(tmp_path, text, reason):
    p = tmp_path / "run.json"
    p.write_text(text)
    with pytest.raises(CorruptFileError, match=reason) as info:
        read_json(p, ("cost",))
    assert info.value.path == p
    assert str(p) in str(info.value)
