"""The output of :mod:`gms_accuracy_speed`: the printed tables, the figure and the files.

:func:`format_report` gives the tables of the results (times in ms, errors relative, ratios to
GMS's time), :func:`variant_report` those of the lean, second-order and batched paths;
:func:`plot_results` draws time (s) against error per case and time against cycles on the
Bessel cases; :func:`write_results` writes ``gms_accuracy_speed.json`` and ``.png``.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any

import numpy as np
from _gms_solvers import PEER_FAMILIES

__all__ = ["format_report", "plot_results", "variant_report", "write_results"]


def _fmt_t(t: float | None) -> str:
    return "      n/a" if t is None else f"{1e3 * t:9.2f}"


def _fmt_e(e: float | None) -> str:
    return "     fail" if e is None else f"{e:9.2e}"


def _fmt_r(r: float | None) -> str:
    return "    n/a" if r is None else f"{r:7.1f}"


def format_report(results: dict[str, Any]) -> str:
    """The printed tables: per-case times and errors, then the equal-accuracy comparison."""
    lines = ["Error = max|y - y_ref| / max|y_ref| over the evaluation points; "
             "time = median wall clock (ms); ratio = time / GMS time.", ""]
    head = f"{'case':<12} {'solver':<32} {'time[ms]':>9} {'runs':>4} {'error':>9} {'t/tGMS':>7}"
    lines += [head, "-" * len(head)]
    for c in results["cases"]:
        seen = set()
        for r in c["table"] + c["gms_grid_study"]:
            if r["label"] in seen:
                continue
            seen.add(r["label"])
            lines.append(f"{c['name']:<12} {r['label']:<32} {_fmt_t(r['time_s'])} "
                         f"{r['runs']:>4} {_fmt_e(r['error'])} {_fmt_r(r['ratio_to_gms'])}")
        lines.append("")
    lines.append("Equal accuracy: for each peer the cheapest swept setting with error <= GMS's "
                 "error")
    head = (f"{'case':<12} {'GMS err':>9} {'GMS ms':>7}  {'peer':<9} {'setting':<20} "
            f"{'time[ms]':>9} {'error':>9} {'t/tGMS':>7}")
    lines += [head, "-" * len(head)]
    for c in results["cases"]:
        eq = c["equal_accuracy"]
        lead = f"{c['name']:<12} {_fmt_e(eq['target_error'])} {1e3 * eq['gms_time_s']:7.2f}  "
        for f in PEER_FAMILIES:
            m = eq["per_family"][f]
            if m is None:
                lines.append(f"{lead}{f:<9} {'(none reached it)':<20}")
            else:
                lines.append(f"{lead}{f:<9} {m['setting']:<20} {_fmt_t(m['time_s'])} "
                             f"{_fmt_e(m['error'])} {_fmt_r(m['ratio_to_gms'])}")
        best = eq["best"]
        verdict = "met" if eq["goal_10x_met"] else "NOT met"
        lines.append(f"{lead}{'=> best':<9} {best['label'] if best else '-':<30} "
                     f"ratio {_fmt_r(eq['best_ratio_to_gms'])} (min times: "
                     f"{_fmt_r(eq['best_ratio_to_gms_min_times']).strip()})  "
                     f"10x goal {verdict}")
        lines.append("")
    return "\n".join(lines + variant_report(results))


def variant_report(results: dict[str, Any]) -> list[str]:
    """Tables of the lean and second-order paths and of the batched path."""
    lines = ["Lean (order 1) and second-order (order 2) paths: each against the cheapest peer "
             "setting with error <= its own", ""]
    head = (f"{'case':<16} {'path':<9} {'error':>9} {'time[ms]':>9}  {'best peer':<30} "
            f"{'time[ms]':>9} {'ratio':>7}  10x")
    lines += [head, "-" * len(head)]
    for c in results["cases"]:
        for fam, v in c.get("variants", {}).items():
            m, eq = v["measurement"], v["equal_accuracy"]
            best = eq["best"]
            lines.append(f"{c['name']:<16} {fam:<9} {_fmt_e(m['error'])} {_fmt_t(m['time_s'])}  "
                         f"{(best['label'] if best else '(none reached it)'):<30} "
                         f"{_fmt_t(best['time_s'] if best else None)} "
                         f"{_fmt_r(eq['best_ratio_to_gms'])}  "
                         f"{'met' if eq['goal_10x_met'] else 'NOT met'}")
    gains = results["summary"].get("second_order_gain", {})
    if gains:
        lines += ["", "Second-order gain (error order 1 / error order 2): " + ", ".join(
            f"{k} {v:.3g}" for k, v in gains.items() if v is not None)]
    rows = [(c["name"], r) for c in results["cases"] for r in c.get("batch", [])]
    if rows:
        lines += ["", "Batched path (propagate_batch): per-profile time at M profiles; ratio = "
                  "best single peer at that order's accuracy / per-profile time", ""]
        head = (f"{'case':<16} {'path':<9} {'M':>5} {'per prof[ms]':>12} {'err max':>9}  "
                f"{'ratio':>7}")
        lines += [head, "-" * len(head)]
        for name, r in rows:
            lines.append(f"{name:<16} {r['family']:<9} {r['M']:>5} "
                         f"{1e3 * r['per_profile_s']:12.4f} {_fmt_e(r['error_max'])}  "
                         f"{_fmt_r(r['ratio_best_peer_to_per_profile'])}")
    return lines


_COLORS = {"GMS": "k", "DOP853": "tab:blue", "LSODA": "tab:orange", "riccati": "tab:green",
           "riccati*": "tab:olive", "pyoscode": "tab:red"}


def plot_results(results: dict[str, Any], path: Path) -> None:
    """Time vs error per case, and time vs cycles (Bessel) per solver, log-log."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cases = results["cases"]
    ncols = 3
    nrows = math.ceil((len(cases) + 1) / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(5.2 * ncols, 4.3 * nrows), squeeze=False)
    flat = list(axes.ravel())
    markers = "os^vDP<>Xph*"
    cap = 10.0  # errors above this (failed runs) are drawn at the cap

    def shown(e: float) -> float:
        return min(e, cap)

    for ax, c in zip(flat, cases, strict=False):
        for fam, ms in c["sweeps"].items():
            pts = [(shown(m["error"]), m["time_s"]) for m in ms if m["error"] and m["time_s"]]
            if pts:
                e, t = zip(*pts, strict=True)
                ax.scatter(e, t, s=10, color=_COLORS[fam], alpha=0.35)
        for j, r in enumerate(c["table"]):
            if r["error"] and r["time_s"]:
                ax.scatter(shown(r["error"]), r["time_s"], s=60 if r["family"] == "GMS" else 36,
                           marker="*" if r["family"] == "GMS" else markers[j % len(markers)],
                           color=_COLORS[r["family"]], label=r["label"], zorder=3)
        for fam, v in c.get("variants", {}).items():
            m = v["measurement"]
            if m["error"] and m["time_s"]:
                ax.scatter(shown(m["error"]), m["time_s"], s=70, zorder=4, color="k",
                           marker="P" if fam == "GMS-lean" else "X", label=f"{fam} (propagate)")
        for r in c["gms_grid_study"][1:]:
            if r["error"] and r["time_s"]:
                ax.scatter(r["error"], r["time_s"], s=25, marker="*", color="0.5", zorder=3,
                           label="GMS refined grid")
        eq = c["equal_accuracy"]
        if eq["target_error"]:
            ax.axvline(eq["target_error"], color="k", ls=":", lw=0.8)
        if eq["best"]:
            ax.scatter(eq["best"]["error"], eq["best"]["time_s"], s=140, facecolors="none",
                       edgecolors="k", zorder=4, label="best peer at GMS accuracy")
        ax.set(xscale="log", yscale="log", xlabel=f"relative max error (capped at {cap:g})",
               ylabel="time [s]",
               title=f"{c['name']} ({c['cycles']:.0f} cycles)")
        ax.grid(True, which="major", alpha=0.3)
    ax = flat[len(cases)]
    bessel = [c for c in cases if c.get("kind") == "bessel"]
    if bessel:
        cyc = [c["cycles"] for c in bessel]
        labels = [r["label"] for r in bessel[0]["table"]]
        for j, lab in enumerate(labels):
            rows = [next(r for r in c["table"] if r["label"] == lab) for c in bessel]
            times = [r["time_s"] if r["time_s"] else np.nan for r in rows]
            ax.plot(cyc, times, marker=markers[j % len(markers)], color=_COLORS[rows[0]["family"]],
                    lw=2.5 if rows[0]["family"] == "GMS" else 1.0, label=lab)
        best = [c["equal_accuracy"]["best"]["time_s"] if c["equal_accuracy"]["best"] else np.nan
                for c in bessel]
        ax.plot(cyc, best, "k--", marker="o", mfc="none", label="best peer at GMS accuracy")
        ax.set(xscale="log", yscale="log", xlabel="cycles (Bessel case)", ylabel="time [s]",
               title="time vs number of cycles")
        ax.grid(True, which="major", alpha=0.3)
    for extra in flat[len(cases) + 1:]:
        extra.axis("off")
    handles, names = flat[0].get_legend_handles_labels()
    uniq = dict(zip(names, handles, strict=True))
    fig.legend(uniq.values(), uniq.keys(), loc="lower center", ncol=5, fontsize=8,
               frameon=False)
    fig.suptitle("GMS-total vs solve_ivp, riccati, pyoscode: time vs error "
                 f"({results['settings']['points']} evaluation points)")
    fig.tight_layout(rect=(0, 0.08, 1, 0.97))
    fig.savefig(path, dpi=130)
    plt.close(fig)


def write_results(results: dict[str, Any], out: Path, quick: bool,
                  subset: bool = False) -> tuple[Path, Path]:
    """Write the JSON and the PNG into ``out``; returns their paths.

    The files are ``gms_accuracy_speed`` with a ``_quick`` suffix for a quick run and
    ``_subset`` for a chosen subset of cases (neither overwrites the full run's files).
    """
    out.mkdir(parents=True, exist_ok=True)
    stem = "gms_accuracy_speed" + ("_quick" if quick else "") + ("_subset" if subset else "")
    started = results.pop("_wall_start", None)
    if started is not None:
        results["settings"]["wall_time_s"] = time.perf_counter() - started
    json_path, png_path = out / f"{stem}.json", out / f"{stem}.png"
    json_path.write_text(json.dumps(results, indent=1, allow_nan=False) + "\n")
    plot_results(results, png_path)
    return json_path, png_path
