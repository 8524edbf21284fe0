"""Regenerate the shuttle-entry paper's figures 1-6 and accuracy table.

    python scripts/shuttle_figures.py [--out reports/shuttle_gms]

Runs :func:`controllers.reproduction.shuttle_gms_study` on ``shuttle_entry()`` and on Betts'
heating-constrained maximum-crossrange optimum; writes the figures, ``accuracy.json`` and
``accuracy.md`` into ``--out``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from tqdm import tqdm

from controllers.reproduction import shuttle_gms_study
from controllers.reproduction_figures import plot_shuttle_study
from hypergym.models import reentry_pitch
from hypergym.reporting import format_table
from hypergym.trajectories import betts_max_crossrange, shuttle_entry


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="reports/shuttle_gms", help="output folder")
    args = parser.parse_args()
    out = Path(args.out)
    profiles = {"shuttle": shuttle_entry, "betts70": lambda: betts_max_crossrange(70.0)}
    rows, meta = [], {}
    for tag, make in tqdm(profiles.items(), desc="profiles"):
        study = shuttle_gms_study(reentry_pitch(make()))
        plot_shuttle_study(study, out, tag)
        rows += study.table()
        meta[tag] = {**study.meta, "cycles": study.cycles}
    (out / "accuracy.json").write_text(json.dumps({"rows": rows, "meta": meta}, indent=2,
                                                  default=float))
    header = ["profile", "case", "GMS-total", "GMS-fast", "frozen", "bound/error",
              "profile claimed"]
    table = format_table(header, [[r["profile"], r["case"], f"{r['gms_total']:.2e}",
                                   f"{r['gms_fast']:.2e}", f"{r['frozen']:.2e}",
                                   f"{r['bound_over_error_min']:.2f}-"
                                   f"{r['bound_over_error_max']:.2f}",
                                   f"{r['profile_fraction_claimed']:.2f}"] for r in rows])
    (out / "accuracy.md").write_text(table + "\n")
    print(table)
    for tag, m in meta.items():
        print(f"{tag}: {m['cycles']:.1f} cycles from xi={m['start_xi']:.0f} "
              f"(h={m['start_altitude_m'] / 1e3:.1f} km, t={m['start_time_s']:.0f} s)")


if __name__ == "__main__":
    main()
