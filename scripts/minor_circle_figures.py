"""Reproduce the SBIR report's minor-circle findings (R 5.3-5.5): figures and summary.

    python scripts/minor_circle_figures.py [--out reports/minor_circle] [--quick]

Runs :func:`controllers.minor_circle_study.run_study` on r_bar = 1.0, 0.5, 0.1 and
eps = 1e-4, 1e-3 (``--quick``: eps = 1e-3 only, a 4000-airsecond window, coarse profiles) and
writes the PNG figures, ``summary.json`` and ``summary.md`` into ``--out``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from tqdm import tqdm

matplotlib.use("Agg")

from controllers.minor_circle_study import (
    EPSILONS,
    RADII,
    plot_study,
    run_study,
    summary,
    summary_markdown,
)


def _json(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value)}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="reports/minor_circle", help="output folder")
    parser.add_argument("--quick", action="store_true", help="eps = 1e-3 only, short window")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    study = run_study(RADII, (1e-3,) if args.quick else EPSILONS, quick=args.quick,
                      progress=lambda tasks: tqdm(tasks, desc="minor circles"))
    files = plot_study(study, out)
    summ = summary(study)
    summ["wall_time_s"] = time.perf_counter() - start
    summ["command"] = "python scripts/minor_circle_figures.py" + (
        f" --out {args.out}" if args.out != "reports/minor_circle" else "") + (
        " --quick" if args.quick else "")
    (out / "summary.json").write_text(json.dumps(summ, indent=2, default=_json))
    table = summary_markdown(summ)
    (out / "summary.md").write_text(f"# Minor-circle reproduction\n\n`{summ['command']}` "
                                    f"({summ['wall_time_s']:.0f} s)\n\n" + table)
    print(table)
    print("wrote", ", ".join(str(f) for f in [*files, out / "summary.json", out / "summary.md"]))


if __name__ == "__main__":
    main()
