"""The hypergym command: every subcommand has --help, the trajectory job writes its outputs."""

import json

import pytest

from hypergym.cli import build_parser, main


def _subcommands():
    parser = build_parser()
    action = next(a for a in parser._actions if a.dest == "command")
    return sorted(action.choices)


@pytest.mark.parametrize("cmd", _subcommands())
def test_help_on_every_subcommand(cmd, capsys):
    with pytest.raises(SystemExit) as exc:
        main([cmd, "--help"])
    assert exc.value.code == 0
    assert "usage: hypergym" in capsys.readouterr().out


def test_trajectory_job_writes_table_figure_and_json(tmp_path, capsys):
    assert main(["trajectory", "--optimal", "none", "--out", str(tmp_path), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "Shuttle entry" in out and "peak heat" in out
    assert (tmp_path / "trajectory.png").stat().st_size > 10_000
    data = json.loads((tmp_path / "trajectory.json").read_text())
    (entry,) = data.values()
    assert entry["final_mach"] == pytest.approx(2.5)


def test_unknown_option_is_an_error(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["trajectory", "--optimal", "fastest"])
    assert exc.value.code == 2
    assert "invalid choice" in capsys.readouterr().err
