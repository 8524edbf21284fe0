"""The comparison on a local Dask cluster of 2 workers gives the serial run's results.

Results, ``results.json`` (apart from the wall time) and every episode file are compared
byte for byte. The cluster's workers run with one BLAS thread and the serial run with this
process's threads, so the test also pins that no computation's rounding depends on the thread
count (the minor-circle nominal's Newton solve did, before it was pinned to one thread).
"""

import json

import pytest

from controllers.compare import Scenario, run_comparison
from controllers.compare.scenarios import MC_DISTURBED, scenarios
from hypergym.cli import main as hypergym_main

SC = [Scenario("shuttle-x100", "shuttle", compression=100.0),  # 111 steps
      Scenario("mc-long-fast", "minor-circle", loop="long", r_bar=0.5, eps=1e-2),  # 112
      Scenario("mc-lat-fast-disturbed", "minor-circle", env_kwargs=MC_DISTURBED, loop="lat",
               r_bar=0.5, eps=1e-2)]
CTRLS = ("tv-lqr", "gms", "frozen-8", "ppo", "open-loop")


def _without_wall_time(results):
    meta = {k: v for k, v in results["meta"].items() if k != "wall_time_s"}
    # as JSON text: the NaN of an unmeasured spec is not equal to itself
    return json.dumps({**results, "meta": meta}, sort_keys=True)


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    return out, run_comparison(SC, out, episodes=3, controllers=CTRLS, progress=False)


def test_a_local_cluster_of_two_workers_gives_the_serial_results(serial, tmp_path):
    """Units of 2 seeds (so a pair is split over workers, and a unit of 1 seed flies a
    vector env of one), learned policies included."""
    out, expected = serial
    got = run_comparison(SC, tmp_path, episodes=3, controllers=CTRLS, progress=False,
                         executor="dask", workers=2, chunk=2)
    assert _without_wall_time(got) == _without_wall_time(expected)
    on_disk = json.loads((tmp_path / "results.json").read_text())
    assert _without_wall_time(on_disk) == _without_wall_time(
        json.loads((out / "results.json").read_text()))
    files = sorted(p.relative_to(out) for p in (out / "episodes").rglob("*.json"))
    assert len(files) == len(SC) * len(CTRLS) * 3
    assert files == sorted(p.relative_to(tmp_path) for p in
                           (tmp_path / "episodes").rglob("*.json"))
    for f in files:
        assert (tmp_path / f).read_bytes() == (out / f).read_bytes(), f


def test_the_cli_on_a_process_pool_gives_the_serial_results(tmp_path, capsys):
    """``hypergym compare --executor processes --workers 2`` on a scenario of the demo."""
    (sc,) = [s for s in scenarios(full=False)[1] if s.name == "mc-long-r0.5-eps0.01"]
    expected = run_comparison([sc], tmp_path / "serial", episodes=2,
                              controllers=("tv-lqr", "gms"), progress=False)
    assert hypergym_main(["compare", "--output", str(tmp_path / "pool"), "--only", sc.name,
                          "--controllers", "tv-lqr,gms", "--episodes", "2", "--quiet",
                          "--executor", "processes", "--workers", "2"]) == 0
    assert "## Variation-speed sweep" in capsys.readouterr().out  # a sweep point alone
    got = json.loads((tmp_path / "pool" / "results.json").read_text())
    assert _without_wall_time(got) == _without_wall_time(expected)


def test_bad_executor_options_are_refused_before_any_episode(tmp_path, capsys):
    assert hypergym_main(["compare", "--output", str(tmp_path), "--only", "mc-lat-r0.5",
                          "--quiet", "--executor", "serial", "--address", "tcp://x:1"]) == 2
    assert "needs executor='dask'" in capsys.readouterr().err
    assert hypergym_main(["compare", "--output", str(tmp_path), "--only", "mc-lat-r0.5",
                          "--quiet", "--chunk", "0"]) == 2
    assert "chunk=0 must be a positive integer" in capsys.readouterr().err
    assert not (tmp_path / "episodes").exists()
