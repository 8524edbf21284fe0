"""The comparison report: Markdown tables and matplotlib figures from ``results.json``."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

__all__ = ["write_report"]


def _fmt(stat: dict[str, float] | None, digits: int = 3) -> str:
    if not stat or stat.get("mean") is None or not math.isfinite(stat["mean"]):
        return "-"
    return f"{stat['mean']:.{digits}f} ({stat['p95']:.{digits}f})"


def _count(v: int | None, n: int) -> str:
    return "-" if v is None else f"{v}/{n}"


def _table(results: dict[str, Any], names: list[str]) -> list[str]:
    lines = ["| scenario | controller | cost / LQR mean (p95) | peak abs d_alpha deg mean (p95) | "
             "ISE deg^2 s mean (p95) | saturation s mean | divergences | spec violations |",
             "|---|---|---|---|---|---|---|---|"]
    for sc in names:
        d = results["scenarios"][sc]
        for ctrl, a in d["controllers"].items():
            n = a["episodes"]
            lines.append(
                f"| {sc} | {ctrl} | {_fmt(a.get('cost_ratio_to_lqr'))} | "
                f"{_fmt(a['peak_alpha_deg'])} | {_fmt(a['ise_deg2s'], 4)} | "
                f"{a['saturation_s']['mean']:.2f} | {a['divergences']}/{n} | "
                f"{_count(a['spec_violations'], n)} |")
    return lines


def _sweep_table(results: dict[str, Any], names: list[str]) -> list[str]:
    ctrls: list[str] = []
    for sc in names:
        for c in results["scenarios"][sc]["controllers"]:
            if c not in ctrls:
                ctrls.append(c)
    head = "| compression | " + " | ".join(f"{c}: cost/LQR, spec dev, viol." for c in ctrls)
    lines = [head + " |", "|---|" + "---|" * len(ctrls)]
    for sc in names:
        d = results["scenarios"][sc]
        cells = []
        for c in ctrls:
            a = d["controllers"].get(c)
            if a is None:
                cells.append("-")
                continue
            cr = a.get("cost_ratio_to_lqr") or {}
            dev = a["spec_deviation"]
            cells.append(f"{cr.get('mean', float('nan')):.3f}, {dev['mean']:.2f}, "
                         f"{_count(a['spec_violations'], a['episodes'])}")
        lines.append(f"| x{d['compression']:g} | " + " | ".join(cells) + " |")
    return lines


def _plots(results: dict[str, Any], main: list[str], sweep: list[str], out: Path) -> list[str]:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    import numpy as np

    files = []
    fig, ax = plt.subplots(figsize=(10, 4.5))
    ctrls = [c for c in results["scenarios"][main[0]]["controllers"] if c != "open-loop"]
    width = 0.8 / max(len(main), 1)
    for i, sc in enumerate(main):
        d = results["scenarios"][sc]["controllers"]
        vals = [d[c]["cost_ratio_to_lqr"]["mean"] if c in d else np.nan for c in ctrls]
        ax.bar(np.arange(len(ctrls)) + i * width, vals, width, label=sc)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xticks(np.arange(len(ctrls)) + width * (len(main) - 1) / 2, ctrls)
    ax.set_ylabel("cost / time-varying LQR (mean)")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    fig.savefig(out / "cost_ratio.png", dpi=100)
    plt.close(fig)
    files.append("cost_ratio.png")

    if sweep:
        fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
        comp = [results["scenarios"][s]["compression"] for s in sweep]
        names = list(results["scenarios"][sweep[0]]["controllers"])
        for c in names:
            cr = [results["scenarios"][s]["controllers"].get(c, {}).get(
                "cost_ratio_to_lqr", {}).get("mean", np.nan) for s in sweep]
            dev = [results["scenarios"][s]["controllers"].get(c, {}).get(
                "spec_deviation", {}).get("mean", np.nan) for s in sweep]
            ax[0].plot(comp, cr, "o-", label=c)
            ax[1].plot(comp, dev, "o-", label=c)
        ax[1].axhline(math.log(1.25), color="k", ls="--", lw=0.8, label="spec band")
        for a, lab in zip(ax, ("cost / LQR", "envelope deviation |ln(achieved/spec)|"),
                          strict=True):
            a.set_xscale("log")
            a.set_yscale("log")
            a.set_xlabel("time compression (eps grows in proportion)")
            a.set_ylabel(lab)
            a.grid(alpha=0.3)
        ax[1].legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(out / "eps_sweep.png", dpi=100)
        plt.close(fig)
        files.append("eps_sweep.png")
    return files


def write_report(results: dict[str, Any], out: str | Path, main: list[str],
                 sweep: list[str]) -> Path:
    """Write ``report.md`` (and its figures) for a results dictionary.

    Parameters
    ----------
    results : dict
        From :func:`~controllers.compare.runner.run_comparison`.
    out : str or Path
        Folder.
    main, sweep : list of str
        Scenario names of the main table and of the variation-speed sweep.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    meta = results["meta"]
    spec = meta["spec"]
    lines = [
        "# Controller comparison on hypergym/ReentryPitch-v0", "",
        f"{meta['episodes']} Monte Carlo episodes per scenario and controller (seeds "
        f"{meta['seeds'][0]}-{meta['seeds'][-1]}: the same initial states, parameter draws and "
        f"disturbances for every controller); wall time {meta['wall_time_s']:.0f} s.",
        f"Specification of the GMS and frozen designs: zeta = {spec['zeta']}, natural frequency "
        f"{spec['kappa']} x the open-loop short-period frequency, envelope decay zeta omega_n; "
        "a violation is an envelope outside +-25 % of the specified one (clean scenarios only).",
        "Cost ratios are per episode against the time-varying LQR on the same seed; the LQR "
        "knows each episode's parameters (an oracle lower bound on the linear model).", "",
        "## Summary", "", *_table(results, main), "",
    ]
    if sweep:
        lines += ["## Variation-speed sweep (clean Shuttle entry, time-compressed)", "",
                  "Each cell: mean cost / LQR, mean envelope deviation |ln(achieved/spec)| "
                  "(band ln 1.25 = 0.22), specification violations.", "",
                  *_sweep_table(results, sweep), ""]
    if results.get("skipped"):
        lines += ["## Skipped", ""] + [f"- {s}" for s in results["skipped"]] + [""]
    figs = _plots(results, main, sweep, out)
    lines += ["## Figures", ""] + [f"![{f}]({f})" for f in figs] + [""]
    path = out / "report.md"
    path.write_text("\n".join(lines))
    return path
