"""The ``hypergym`` command.

Subcommands
-----------
trajectory
    Compute the Shuttle entry and a Betts optimum, print a summary table and write a figure.
compare
    (from ``controllers``, through the ``hypergym.commands`` entry points) the controller
    comparison.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from hypergym import __version__, units

if TYPE_CHECKING:
    from hypergym.trajectories import EntryProfile

__all__ = ["main"]


def _summary_rows(profiles: Sequence[EntryProfile]) -> list[list[object]]:
    rows: list[list[object]] = []
    for p in profiles:
        s = p.summary()
        rows.append([
            p.name,
            round(s["time_of_flight_s"], 2),
            round(s["peak_heat_rate_W_m2"] / units.BTU_PER_FT2_S, 2),
            round(s["peak_load_factor"], 3),
            round(s["final_altitude_m"] / units.FT),
            round(s["final_velocity_m_s"] / units.FT),
            round(s["final_mach"], 2),
            round(s["final_latitude_deg"], 4),
            round(s["xi_final"]),
        ])
    return rows


def _trajectory_stages(args: argparse.Namespace) -> list[tuple[str, Callable[[], EntryProfile]]]:
    from hypergym.trajectories import betts_max_crossrange, min_heat_load_entry, shuttle_entry

    nodes = {} if args.nodes is None else {"n_nodes": args.nodes}
    stages: list[tuple[str, Callable[[], EntryProfile]]] = [
        ("Shuttle entry (QEG guidance)", shuttle_entry)]
    if args.optimal == "min-heat":
        stages.append(("minimum heat load (CasADi/IPOPT)",
                       lambda: min_heat_load_entry(**nodes)))
    elif args.optimal != "none":
        limit = None if args.optimal == "max-crossrange" else args.heating_limit
        stages.append((f"Betts max crossrange, heating limit {limit} (CasADi/IPOPT)",
                       lambda: betts_max_crossrange(heating_limit=limit, **nodes)))
    return stages


def _cmd_trajectory(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from hypergym.reporting import format_table, plot_profiles

    if args.nodes is not None and args.nodes < 5:
        raise ValueError(f"--nodes {args.nodes} is too small: use at least 5")
    profiles: list[EntryProfile] = []
    timings: list[float] = []
    with tqdm(_trajectory_stages(args), desc="trajectories", unit="profile",
              disable=args.quiet) as bar:
        for label, make in bar:
            bar.set_postfix_str(label)
            t0 = time.perf_counter()
            profiles.append(make())
            timings.append(time.perf_counter() - t0)
    header = ["profile", "t_f (s)", "peak heat (Btu/ft2/s)", "peak load (g)", "h_f (ft)",
              "v_f (ft/s)", "Mach_f", "latitude_f (deg)", "xi_f"]
    print(format_table(header, _summary_rows(profiles)))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fig = plot_profiles(profiles, out / "trajectory.png")
    summary = {p.name: {**p.summary(), "compute_time_s": dt, **{
        k: v for k, v in p.meta.items() if isinstance(v, (int, float, str))}}
        for p, dt in zip(profiles, timings, strict=True)}
    (out / "trajectory.json").write_text(json.dumps(summary, indent=2, default=float))
    print(f"figure: {fig}\nsummary: {out / 'trajectory.json'}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser of the ``hypergym`` command."""
    parser = argparse.ArgumentParser(
        prog="hypergym",
        description="Flight dynamics, GMS analysis and control of hypersonic vehicles.",
    )
    parser.add_argument("--version", action="version", version=f"hypergym {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser(
        "trajectory",
        help="nominal re-entry trajectories: Shuttle entry and a Betts optimum",
        description="Compute the Shuttle entry (Mach-scheduled alpha, QEG bank modulation) "
                    "and one optimised trajectory; print a summary table and write "
                    "trajectory.png and trajectory.json into --out.",
    )
    p.add_argument("--optimal", choices=["max-crossrange", "max-crossrange-heat", "min-heat",
                                         "none"], default="max-crossrange",
                   help="which optimised trajectory to add (default: %(default)s)")
    p.add_argument("--heating-limit", type=float, default=70.0,
                   help="heating limit in Btu/ft^2/s for max-crossrange-heat "
                        "(default: %(default)s)")
    p.add_argument("--nodes", type=int, default=None,
                   help="collocation nodes (default: the optimiser's accurate default)")
    p.add_argument("--out", default="reports", help="output folder (default: %(default)s)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_trajectory)
    _load_plugins(sub)
    return parser


def _load_plugins(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the subcommands other packages register under the ``hypergym.commands`` group.

    ``hypergym`` does not import the analysis side; ``controllers`` adds ``compare`` this way.
    """
    from importlib.metadata import entry_points

    for ep in sorted(entry_points(group="hypergym.commands"), key=lambda e: e.name):
        ep.load()(sub)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``hypergym`` command; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    np.set_printoptions(precision=6)
    try:
        return int(args.func(args))
    except ValueError as exc:
        print(f"hypergym: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
