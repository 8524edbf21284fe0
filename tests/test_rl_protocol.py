"""The RL protocol: the plan, a run trained and evaluated end to end, resumed, and reported."""

from __future__ import annotations

import json

import numpy as np
import pytest

from controllers.rl.protocol import SEEDS, load_actor, plan, report, run_one
from controllers.rl.tasks import FAMILIES


def test_plan_puts_two_seeds_of_everything_first():
    runs = plan()
    assert SEEDS == {"ppo": 5, "sac": 2, "td3": 2, "ppo-residual": 3}
    assert len(runs) == len(FAMILIES) * (5 + 2 + 2 + 3)
    assert len(set(runs)) == len(runs)
    first = runs[: len(FAMILIES) * 4 * 2]
    assert all(s < 2 for _, _, s in first)
    assert sorted({s for f, a, s in runs if a == "ppo"}) == [0, 1, 2, 3, 4]


def test_only_the_residual_trains_on_a_residual_family():
    runs = plan(["minor_circle_lat_es", "minor_circle_lat"])
    assert sorted(r for r in runs if r[0] == "minor_circle_lat_es") == [
        ("minor_circle_lat_es", "ppo-residual", s) for s in range(3)]
    assert len([r for r in runs if r[0] == "minor_circle_lat"]) == 5 + 2 + 2 + 3


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("rl")
    status = [run_one(out, "minor_circle_lat", "ppo", s, timesteps=2000, seeds=(0, 1))
              for s in (0, 1)]
    return out, status


def test_a_run_is_trained_evaluated_and_resumed(sweep):
    out, status = sweep
    assert all("trained 3072 steps" in s for s in status)  # one rollout of 6 x 512 steps
    folder = out / "minor_circle_lat" / "ppo" / "seed0"
    meta = json.loads((folder / "run.json").read_text())
    assert meta["timesteps"] == 3072 and meta["seed"] == 0 and meta["curve"]
    ev = json.loads((folder / "eval.json").read_text())
    assert np.array(ev["clean"]["cost"]).shape == (3, 2)  # three circles, two seeds
    assert ev["zero_state_action"]["max_abs"] < 1e-9  # the zero-offset policy
    again = run_one(out, "minor_circle_lat", "ppo", 0, timesteps=2000, seeds=(0, 1))
    assert again.endswith("trained before, evaluated before")


def test_a_corrupt_evaluation_is_named_and_redone(sweep, capsys):
    out, _ = sweep
    folder = out / "minor_circle_lat" / "ppo" / "seed1"
    good = json.loads((folder / "eval.json").read_text())
    (folder / "eval.json").write_text('{"clean": {"cost": [[1.0, ')  # a crash mid-write
    status = run_one(out, "minor_circle_lat", "ppo", 1, timesteps=2000, seeds=(0, 1))
    assert "trained before" in status and "evaluated in" in status
    assert "eval.json is corrupt" in capsys.readouterr().out
    assert json.loads((folder / "eval.json").read_text())["clean"] == good["clean"]


@pytest.mark.parametrize("damage", ["truncated", "missing"])
def test_a_damaged_policy_is_named(sweep, tmp_path, damage):
    from controllers.files import CorruptFileError

    out, _ = sweep
    src = out / "minor_circle_lat" / "ppo" / "seed0"
    bad = tmp_path / "seed0"
    bad.mkdir()
    (bad / "run.json").write_bytes((src / "run.json").read_bytes())
    if damage == "truncated":
        (bad / "policy.zip").write_bytes((src / "policy.zip").read_bytes()[:200])
        with pytest.raises(CorruptFileError, match="policy.zip"):
            load_actor(bad)
    else:  # SB3 alone would name "policy.zip.zip"
        with pytest.raises(FileNotFoundError, match=r"seed0/policy\.zip is missing"):
            load_actor(bad)


def test_report_has_every_condition(sweep):
    out, _ = sweep
    text = report(out, n_resamples=200)
    assert "| minor_circle_lat | ppo | clean |" in text
    assert "| minor_circle_lat | ppo | disturbed |" in text
    assert (out / "curves-minor_circle_lat.png").stat().st_size > 10_000


def test_out_of_distribution_evaluation_and_table(sweep):
    from controllers.rl.protocol import report_ood, run_ood

    out, _ = sweep
    for s in (0, 1):
        assert "OOD evaluated in" in run_ood(out, "minor_circle_lat", "ppo", s, seeds=(0,))
    assert run_ood(out, "minor_circle_lat", "ppo", 0, seeds=(0,)).endswith("evaluated before")
    text = report_ood(out, n_resamples=200)
    assert "| minor_circle_lat | ppo | mc-lat-r0.5-eps0.003 |" in text
    assert "| minor_circle_lat | ppo | mc-lat-r0.5-eps0.01 |" in text


def test_a_sweep_on_a_local_cluster_reproduces_the_run_and_reports_a_failure(sweep, tmp_path):
    """Seed 1 trained on a Dask worker (2 workers; the other job fails) has the learning curve
    and full-episode costs of the same run trained in this process: same seed, same numbers."""
    from controllers.rl.sweep import jobs_for, run_sweep

    out, _ = sweep
    lines: list[str] = []
    status = run_sweep(jobs_for(tmp_path, [("minor_circle_lat", "ppo", 1),
                                           ("no_such_family", "ppo", 0)],
                                timesteps=2000, eval_seeds=(0, 1)),
                       executor="dask", workers=2, progress=False, on_status=lines.append)
    assert sorted(status) == sorted(lines) and len(status) == 2
    (ok,) = [s for s in status if "FAILED" not in s]
    assert ok.startswith("minor_circle_lat ppo seed 1: trained 3072 steps")
    (failed,) = [s for s in status if "FAILED" in s]
    assert failed.startswith("no_such_family ppo seed 0: FAILED (ValueError: unknown family")
    here, there = out / "minor_circle_lat/ppo/seed1", tmp_path / "minor_circle_lat/ppo/seed1"
    run_here = json.loads((here / "run.json").read_text())
    run_there = json.loads((there / "run.json").read_text())
    assert run_there["curve"] == run_here["curve"]
    eval_here = json.loads((here / "eval.json").read_text())
    eval_there = json.loads((there / "eval.json").read_text())
    assert eval_there["clean"] == eval_here["clean"]
    assert eval_there["disturbed"] == eval_here["disturbed"]


def test_a_sweep_resumes_with_nothing_left_to_do(sweep):
    from controllers.rl.sweep import jobs_for, run_sweep

    out, _ = sweep
    again = run_sweep(jobs_for(out, [("minor_circle_lat", "ppo", s) for s in (0, 1)],
                               timesteps=2000, eval_seeds=(0, 1)),
                      executor="serial", progress=False, on_status=lambda s: None)
    assert again == [f"minor_circle_lat ppo seed {s}: trained before, evaluated before"
                     for s in (0, 1)]


def test_the_protocol_script_keeps_its_tables_when_a_run_failed(tmp_path, monkeypatch):
    """A failed run stops the script before it rewrites the tables, which would drop its rows."""
    import importlib.util
    from pathlib import Path

    import controllers.rl.sweep as sweep_module

    path = Path(__file__).resolve().parents[1] / "benchmarks" / "rl_protocol.py"
    spec = importlib.util.spec_from_file_location("rl_protocol_script", path)
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    monkeypatch.setattr(sweep_module, "run_sweep", lambda jobs, **kw: [
        "reentry_pitch ppo seed 0: OOD evaluated in 3 s",
        "reentry_pitch ppo seed 1: FAILED (FileNotFoundError: policy.zip is missing)"])
    (tmp_path / "results-ood.md").write_text("the earlier table\n")
    with pytest.raises(SystemExit, match="1 of 2 runs failed"):
        script.main(["--out", str(tmp_path), "--families", "reentry_pitch", "--algos", "ppo",
                     "--ood"])
    assert (tmp_path / "results-ood.md").read_text() == "the earlier table\n"
    assert not (tmp_path / "results.md").exists()
