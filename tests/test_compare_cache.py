"""Crash safety of the comparison: atomic files, corrupt cache entries re-flown and named,
an unusable --output refused before any episode, design notes once per scenario."""

import json
import os
import warnings

import pytest

import controllers.compare.batch as flights
import controllers.files as files
from controllers.compare import Scenario, run_comparison, write_report
from controllers.compare.runner import CorruptEpisodeWarning, check_output
from hypergym.cli import main as hypergym_main

SC = [Scenario("mc-lat-fast", "minor-circle", loop="lat", r_bar=0.5, eps=1e-2)]  # 112 steps
CTRLS = ("tv-lqr", "gms")
EPISODES = 2


def _dump(results):
    # as JSON text: the NaN of an unmeasured spec is not equal to itself
    return json.dumps(results["scenarios"], sort_keys=True)


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    out = tmp_path_factory.mktemp("clean")
    return out, run_comparison(SC, out, episodes=EPISODES, controllers=CTRLS, progress=False)


@pytest.mark.parametrize(("content", "reason"), [
    (None, "not valid JSON"),  # truncated as a crash mid-write would leave it
    (b"", "not valid JSON"),
    (b"{}", "missing ['cost'"),
    (b"[1, 2]", "a JSON list, not an object"),
    (b"\xff\xfe\x00garbage", "not UTF-8 text"),
    (b'{"cost": "high", "ise_deg2s": 1, "peak_error_deg": 1, "effort_deg2s": 1, '
     b'"saturation_s": 0, "diverged": false, "spec_deviation": null, '
     b'"spec_violation": null}', "cost = 'high' is not a number"),
    (b'{"cost": 1, "ise_deg2s": 1, "peak_error_deg": 1, "effort_deg2s": 1, '
     b'"saturation_s": 0, "diverged": false, "spec_deviation": 0.1, '
     b'"spec_violation": false, "spec_leakage": 0.1, "spec_interference": "yes"}',
     "spec_interference = 'yes' is neither"),
])
def test_a_corrupt_episode_is_named_and_flown_again(clean, tmp_path, content, reason):
    src, expected = clean
    out = tmp_path / "cmp"
    for f in src.rglob("*.json"):  # a copy of the clean run's cache
        dst = out / f.relative_to(src)
        dst.parent.mkdir(parents=True, exist_ok=True)
        dst.write_bytes(f.read_bytes())
    entry = out / "episodes" / "mc-lat-fast" / "gms" / "1.json"
    good = entry.read_bytes()
    entry.write_bytes(good[: len(good) // 2] if content is None else content)
    flown = []
    real = flights.fly_group

    def counted(env, ctrls, seeds):
        flown.extend((ctrl.name, list(seeds)) for ctrl in ctrls)
        return real(env, ctrls, seeds)

    mp = pytest.MonkeyPatch()
    mp.setattr(flights, "fly_group", counted)
    try:
        with pytest.warns(CorruptEpisodeWarning, match=str(entry)) as rec:
            again = run_comparison(SC, out, episodes=EPISODES, controllers=CTRLS,
                                   progress=False)
    finally:
        mp.undo()
    assert reason in str(rec[0].message)
    assert flown == [("gms", [0, 1])]  # only the batch of the corrupt episode
    assert _dump(again) == _dump(expected)
    assert json.loads(entry.read_text()) == json.loads(good)  # rewritten whole
    (note,) = again["meta"]["recovered"]
    assert note.startswith(f"{entry}: ") and reason in note
    assert "recovered" not in expected["meta"]


def test_a_crash_while_writing_leaves_old_files_whole_and_the_run_resumes(clean, tmp_path):
    _, expected = clean
    out = tmp_path / "cmp"
    calls = {"n": 0}
    real_replace = os.replace

    def crash_on_third(a, b):
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt("killed mid-write")
        return real_replace(a, b)

    mp = pytest.MonkeyPatch()
    mp.setattr(files.os, "replace", crash_on_third)
    try:
        with pytest.raises(KeyboardInterrupt):
            run_comparison(SC, out, episodes=EPISODES, controllers=CTRLS, progress=False)
    finally:
        mp.undo()
    written = sorted(out.rglob("*"))
    assert not [p for p in written if p.name.startswith(".")]  # no temporary left
    episodes = [p for p in written if p.suffix == ".json"]
    assert len(episodes) == 2 and all(json.loads(p.read_text())["cost"] > 0 for p in episodes)
    again = run_comparison(SC, out, episodes=EPISODES, controllers=CTRLS, progress=False)
    assert _dump(again) == _dump(expected)


def test_an_unusable_output_is_refused_before_any_episode(tmp_path, monkeypatch, capsys):
    def fail(*args, **kwargs):
        raise AssertionError("an episode was flown")

    monkeypatch.setattr(flights, "fly_episode", fail)
    monkeypatch.setattr(flights, "fly_batch", fail)
    monkeypatch.setattr(flights, "fly_group", fail)
    a_file = tmp_path / "results.txt"
    a_file.write_text("not a folder")
    with pytest.raises(ValueError, match=r"output '.*results.txt' is a file, not a folder"):
        run_comparison(SC, a_file, episodes=1, controllers=CTRLS, progress=False)
    with pytest.raises(ValueError, match="cannot be a folder"):
        check_output(a_file / "sub")
    assert hypergym_main(["compare", "--output", str(a_file), "--only", "mc-lat-r0.5",
                          "--quiet"]) == 2
    assert "is a file, not a folder" in capsys.readouterr().err
    with pytest.raises(ValueError, match="is not writable"):  # no folder can be made in /proc
        check_output("/proc/hypergym-output")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only folder")
def test_a_read_only_output_is_refused(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    try:
        with pytest.raises(ValueError, match=r"output '.*locked' is not writable"):
            run_comparison(SC, locked, episodes=1, controllers=CTRLS, progress=False)
    finally:
        locked.chmod(0o755)


def test_design_notes_appear_once_for_a_scenario_in_main_and_sweep(clean, tmp_path):
    _, results = clean
    path = write_report(results, tmp_path, ["mc-lat-fast"], ["mc-lat-fast"])
    lines = path.read_text().splitlines()
    notes = [x for x in lines if x.startswith("- mc-lat-fast / gms (")]
    assert notes and len(notes) == len(set(notes))


@pytest.mark.parametrize("older", [("half_time_s", "overshoot"), ("hq_share", "hq_damping_share"),
                                   ("spec_leakage", "spec_interference")])
def test_an_episode_cached_before_the_response_criteria_is_flown_again_silently(clean,
                                                                                 tmp_path,
                                                                                 older):
    """Written before the response criteria, the handling-qualities band or the leakage."""
    src, expected = clean
    out = tmp_path / "cmp"
    for f in src.rglob("*.json"):
        dst = out / f.relative_to(src)
        dst.parent.mkdir(parents=True, exist_ok=True)
        old = json.loads(f.read_text())
        if "episodes" in f.parts and "tv-lqr" in f.parts:  # the older schema
            for key in older:
                old.pop(key)
        dst.write_text(json.dumps(old))
    with warnings.catch_warnings():
        warnings.simplefilter("error", CorruptEpisodeWarning)
        again = run_comparison(SC, out, episodes=EPISODES, controllers=CTRLS, progress=False)
    assert _dump(again) == _dump(expected)
    assert "recovered" not in again["meta"]
    assert set(older) <= set(json.loads((out / "episodes/mc-lat-fast/tv-lqr/0.json")
                                        .read_text()))
