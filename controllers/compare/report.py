"""The comparison report: Markdown tables and matplotlib figures from ``results.json``.

One report covers every scenario: a summary table (scenario x controller: cost relative to
the time-varying LQR, 95th-percentile peak error, divergences, specification compliance), the
same cost ratios and violations as controller x scenario matrices, one table per
variation-speed sweep (the Shuttle entry compressed in time; each minor circle and loop over
``eps``), a heat map of the cost ratios and the sweep curves.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from controllers.compare.metrics import HALF
from controllers.compare.registry import scheduled_designs
from controllers.compare.scenarios import ENTRY_LATERAL
from controllers.figures import pyplot, save_figure
from controllers.files import atomic_write_bytes

__all__ = ["sweep_groups", "write_report"]

_ERROR = {None: "d_alpha", "long": "d_alpha", "lat": "d_beta"}


def _fmt(stat: dict[str, float] | None, digits: int = 3) -> str:
    if not stat or stat.get("mean") is None or not math.isfinite(stat["mean"]):
        return "-"
    return f"{stat['mean']:.{digits}g} ({stat['p95']:.{digits}g})"


def _count(v: int | None, n: int) -> str:
    return "-" if v is None else f"{v}/{n}"


def _controllers(results: dict[str, Any], names: list[str]) -> list[str]:
    out: list[str] = []
    for sc in names:
        for c in results["scenarios"][sc]["controllers"]:
            if c not in out:
                out.append(c)
    return out


def _controller_table(results: dict[str, Any], names: list[str]) -> list[str]:
    """What each flown controller is, from the registry."""
    from controllers.compare.registry import REGISTRY

    lines = ["| controller | what it is |", "|---|---|"]
    for c in _controllers(results, names):
        entry = REGISTRY.get(c)
        lines.append(f"| `{c}` | {entry.description if entry else '(not registered)'} |")
    return lines


def _table(results: dict[str, Any], names: list[str]) -> list[str]:
    lines = ["| scenario | controller | cost / LQR mean (p95) | peak error deg mean (p95) | "
             "divergences | spec violations | ISE deg^2 s mean (p95) | saturation s mean |",
             "|---|---|---|---|---|---|---|---|"]
    for sc in names:
        d = results["scenarios"][sc]
        err = _ERROR[d.get("loop")]
        for ctrl, a in d["controllers"].items():
            n = a["episodes"]
            lines.append(
                f"| {sc} | {ctrl} | {_fmt(a.get('cost_ratio_to_lqr'), 4)} | "
                f"{_fmt(a['peak_error_deg'])} {err} | {a['divergences']}/{n} | "
                f"{_count(a['spec_violations'], n)} | {_fmt(a['ise_deg2s'], 3)} | "
                f"{a['saturation_s']['mean']:.2f} |")
    return lines


def _criteria_table(results: dict[str, Any], names: list[str]) -> list[str]:
    """Designer-neutral criteria per scenario and controller (``metrics.response_criteria``)."""
    lines = ["| scenario | controller | time to halve the upset s, mean (p95) | not halved | "
             "first overshoot / first peak, mean (p95) | in the HQ band, mean (worst) | "
             "in its damping limits, mean (worst) |", "|---|---|---|---|---|---|---|"]
    for sc in names:
        for ctrl, a in results["scenarios"][sc]["controllers"].items():
            if "half_time_s" not in a:
                continue
            lines.append(f"| {sc} | {ctrl} | {_fmt(a['half_time_s'], 3)} | "
                         f"{a['not_halved']}/{a['episodes']} | {_fmt(a['overshoot'], 3)} | "
                         f"{_share(a.get('hq_share'))} | {_share(a.get('hq_damping_share'))} |")
    return lines


def _share(s: dict[str, float] | None) -> str:
    """A share of the episode, mean and worst episode, in per cent."""
    if not s:
        return "-"
    # rounded first, so that a mean equal to the worst in all but its last bit prints as it
    mean, worst = (round(100 * s[k], 6) for k in ("mean", "min"))
    return f"{mean:.1f} % ({worst:.1f} %)"


def _favours(results: dict[str, Any], names: list[str]) -> list[str]:
    """Which scheduled design each criterion ranks first, scenario by scenario.

    Each criterion is a sort key, lower first; a design without a value (no LQR run, no
    specification on a disturbed run) is left out of that criterion.
    """
    def mean(a: dict[str, Any], key: str) -> float | None:
        v = (a.get(key) or {}).get("mean")
        return None if v is None or math.isnan(v) else float(v)

    def halving(a: dict[str, Any]) -> tuple[int, float] | None:
        t = mean(a, "half_time_s")  # fewer episodes not halved first, then the faster
        return None if t is None else (a["not_halved"], t)

    criteria: list[tuple[str, Any]] = [
        ("cost / LQR", lambda a: mean(a, "cost_ratio_to_lqr")),
        ("envelope specification (violations)", lambda a: a["spec_violations"]),
        ("time to halve the upset", halving),
        ("first overshoot", lambda a: mean(a, "overshoot")),
        ("HQ band share", lambda a: None if not a.get("hq_share") else -a["hq_share"]["mean"]),
    ]
    lines = ["| scenario | " + " | ".join(c for c, _ in criteria) + " |",
             "|---|" + "---|" * len(criteria)]
    designs = scheduled_designs()
    for sc in names:
        ctrls = results["scenarios"][sc]["controllers"]
        flown = {c: a for c, a in ctrls.items() if c in designs and "half_time_s" in a}
        if not flown:
            continue
        cells = []
        for _, key in criteria:
            ranked = {c: v for c, a in flown.items() if (v := key(a)) is not None}
            best = min(ranked.values()) if ranked else None
            cells.append(", ".join(c for c, v in ranked.items() if v == best) or "-")
        lines.append(f"| {sc} | " + " | ".join(cells) + " |")
    return lines


def _mismatch_table(results: dict[str, Any], names: list[str]) -> list[str]:
    """Each model-mismatch scenario against its LTV twin, controller by controller."""
    lines = ["| scenario (twin) | controller | cost / LQR: LTV -> nonlinear | mean cost: "
             "nonlinear / LTV | spec violations: LTV -> nonlinear | divergences: LTV -> "
             "nonlinear |", "|---|---|---|---|---|---|"]
    for sc in names:
        d = results["scenarios"][sc]
        twin = results["scenarios"].get(d.get("twin") or "")
        if twin is None:
            continue
        for ctrl, a in d["controllers"].items():
            b = twin["controllers"].get(ctrl)
            if b is None:
                continue
            n = a["episodes"]
            change = a["cost"]["mean"] / b["cost"]["mean"] if b["cost"]["mean"] else math.nan
            lines.append(
                f"| {sc} ({d['twin']}) | {ctrl} | {_ratio_cell(b)} -> {_ratio_cell(a)} | "
                f"{change:.4g} | {_count(b['spec_violations'], n)} -> "
                f"{_count(a['spec_violations'], n)} | {b['divergences']}/{n} -> "
                f"{a['divergences']}/{n} |")
    return lines


def _matrix(results: dict[str, Any], names: list[str], cell: Any) -> list[str]:
    ctrls = _controllers(results, names)
    lines = ["| controller | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for c in ctrls:
        row = []
        for sc in names:
            a = results["scenarios"][sc]["controllers"].get(c)
            row.append("-" if a is None else cell(a))
        lines.append(f"| {c} | " + " | ".join(row) + " |")
    return lines


def _ratio_cell(a: dict[str, Any]) -> str:
    cr = a.get("cost_ratio_to_lqr") or {}
    v = cr.get("mean", float("nan"))
    return "-" if not math.isfinite(v) else f"{v:.4g}"


def _viol_cell(a: dict[str, Any]) -> str:
    cell = _count(a["spec_violations"], a["episodes"])
    k = a.get("spec_interference")
    return cell + (f" ({k} interference)" if k else "")


def sweep_groups(results: dict[str, Any], sweep: list[str]
                 ) -> list[tuple[str, str, list[str]]]:
    """The sweeps in ``sweep``: ``(title, variable, scenario names)`` per family.

    Re-entry scenarios (the pitch loop, and the generic entry's lateral loop) sweep the time
    compression; minor circles sweep ``eps`` per loop and circle.
    """
    groups: dict[tuple[Any, Any, Any], list[str]] = {}
    for sc in sweep:
        d = results["scenarios"][sc]
        if d.get("loop") is None:
            key: tuple[Any, Any, Any] = ("reentry", d["profile"], None)
        elif d["profile"] == ENTRY_LATERAL:
            key = ("entry-lat", d["profile"], None)
        else:
            key = ("mc", d["loop"] + ("-thrust" if d.get("thrust") else "") + (
                "-es" if d.get("method") == "eigenstructure" else "") + (
                "-cone" if d.get("vehicle") == "winged-cone" else ""), d["r_bar"])
        groups.setdefault(key, []).append(sc)
    out = []
    for key, names in groups.items():
        if key[0] == "reentry":
            out.append((f"{key[1]} entry, time-compressed (clean)", "compression", names))
        elif key[0] == "entry-lat":
            names = sorted(names, key=lambda s: results["scenarios"][s]["compression"])
            out.append(("generic entry, lateral loop, time-compressed (clean)", "compression",
                        names))
        else:
            base = key[1].removesuffix("-cone")
            loop = {"long": "longitudinal, elevon", "lat": "lateral",
                    "long-thrust": "longitudinal, thrust and elevon",
                    "lat-es": "lateral, eigenstructure designs"}[base] + (
                ", winged cone" if key[1].endswith("-cone") else "")
            names = sorted(names, key=lambda s: results["scenarios"][s]["eps"])
            out.append((f"minor circle r_bar = {key[2]:g}, {loop} (clean)", "eps", names))
    return out


def _sweep_value(d: dict[str, Any], var: str) -> float:
    return float(d["compression"] if var == "compression" else d["eps"])


def _sweep_table(results: dict[str, Any], names: list[str], var: str) -> list[str]:
    ctrls = _controllers(results, names)
    head = f"| {var} | " + " | ".join(f"{c}: cost/LQR, spec dev, viol." for c in ctrls)
    lines = [head + " |", "|---|" + "---|" * len(ctrls)]
    for sc in names:
        d = results["scenarios"][sc]
        cells = []
        for c in ctrls:
            a = d["controllers"].get(c)
            if a is None:
                cells.append("-")
                continue
            cr = (a.get("cost_ratio_to_lqr") or {}).get("mean", float("nan"))
            dev = a["spec_deviation"]["mean"]
            cells.append(f"{cr:.4g}, {dev:.2f}, {_count(a['spec_violations'], a['episodes'])}"
                         + (f", {a['divergences']} div." if a["divergences"] else ""))
        prefix = "x" if var == "compression" else ""
        lines.append(f"| {prefix}{_sweep_value(d, var):g} | " + " | ".join(cells) + " |")
    return lines


def _plots(results: dict[str, Any], main: list[str], sweep: list[str], out: Path) -> list[str]:
    import numpy as np

    plt = pyplot()
    files = []
    ctrls = [c for c in _controllers(results, main) if c != "open-loop"]
    if main and ctrls:  # (a run of sweep scenarios only has no main table)
        vals = np.array([[(results["scenarios"][s]["controllers"].get(c, {}).get(
            "cost_ratio_to_lqr") or {}).get("mean", np.nan) for s in main] for c in ctrls])
        fig, ax = plt.subplots(figsize=(max(8.0, 0.7 * len(main) + 3), 0.5 * len(ctrls) + 2.5))
        with np.errstate(invalid="ignore", divide="ignore"):
            im = ax.imshow(np.log10(vals), cmap="viridis", aspect="auto")
        for i in range(len(ctrls)):
            for j in range(len(main)):
                if np.isfinite(vals[i, j]):
                    ax.text(j, i, f"{vals[i, j]:.3g}", ha="center", va="center", fontsize=7,
                            color="w" if vals[i, j] > 3 else "k")
        ax.set_xticks(range(len(main)), main, rotation=60, ha="right", fontsize=8)
        ax.set_yticks(range(len(ctrls)), ctrls, fontsize=8)
        fig.colorbar(im, ax=ax, label="log10(cost / time-varying LQR), mean")
        ax.set_title("cost relative to the time-varying LQR")
        save_figure(fig, out / "cost_ratio.png", dpi=100)
        files.append("cost_ratio.png")

    groups = sweep_groups(results, sweep)
    if groups:
        fig, axes = plt.subplots(len(groups), 2, figsize=(11, 3.0 * len(groups)),
                                 squeeze=False)
        for row, (title, var, names) in zip(axes, groups, strict=True):
            x = [_sweep_value(results["scenarios"][s], var) for s in names]
            for c in _controllers(results, names):
                if c == "open-loop":
                    continue
                a = [results["scenarios"][s]["controllers"].get(c, {}) for s in names]
                cr = [(v.get("cost_ratio_to_lqr") or {}).get("mean", np.nan) for v in a]
                dev = [(v.get("spec_deviation") or {}).get("mean", np.nan) for v in a]
                row[0].plot(x, cr, "o-", label=c)
                row[1].plot(x, dev, "o-", label=c)
            row[1].axhline(math.log(1.25), color="k", ls="--", lw=0.8, label="spec band")
            for ax_, lab in zip(row, ("cost / LQR", "spec deviation |ln(achieved/spec)|"),
                                strict=True):
                ax_.set_xscale("log")
                ys = [y for line in ax_.get_lines() for y in np.asarray(line.get_ydata())]
                if any(np.isfinite(y) and y > 0 for y in ys):  # (no LQR run: no ratios)
                    ax_.set_yscale("log")
                ax_.set_xlabel(var)
                ax_.set_ylabel(lab)
                ax_.set_title(title, fontsize=9)
                ax_.grid(alpha=0.3)
            row[1].legend(fontsize=6)
        save_figure(fig, out / "eps_sweep.png", dpi=90)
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
        Scenario names of the main tables and of the variation-speed sweeps.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    meta = results["meta"]
    spec = meta["spec"]
    clean = [s for s in main if not results["scenarios"][s]["disturbed"]]
    lines = [
        "# Controller comparison: re-entry pitch, minor-circle loops, generic entry lateral",
        "",
        f"{meta['episodes']} Monte Carlo episodes per scenario and controller (seeds "
        f"{meta['seeds'][0]}-{meta['seeds'][-1]}: the same initial states, parameter draws and "
        f"disturbances for every controller); wall time {meta['wall_time_s']:.0f} s.",
        f"Specifications of the GMS and frozen designs: re-entry zeta = {spec['zeta']}, natural "
        f"frequency {spec['kappa']} x the open-loop short-period frequency, envelope decay "
        "zeta omega_n; minor circle (`MC_SPEC`) the fast pair (short period, Dutch roll) the "
        "same, and the slow pair as the loop's design sets it (see "
        "`controllers.design.minor_circle`). A violation is an envelope outside +-25 % of the "
        "specified one (clean scenarios only).",
        "Cost ratios are per episode against the time-varying LQR on the same seed; the LQR "
        "knows each episode's parameters (an oracle lower bound on the linear model, "
        "optimal only without disturbances). The peak error is d_alpha for re-entry and the "
        "longitudinal loop, d_beta for the lateral loop. `-disturbed`: severe Dryden "
        "turbulence, randomised parameters and sensor noise.", "",
        "## Controllers", "", *_controller_table(results, main + sweep), "",
        "## Summary", "", *_table(results, main), "",
        "## Cost relative to LQR (mean)", "", *_matrix(results, main, _ratio_cell), "",
    ]
    if clean:
        lines += ["## Specification violations (clean scenarios)", "",
                  *_matrix(results, clean, _viol_cell), "",
                  "\"(k interference)\": k of the violations are within what the other modal "
                  "pair's first-order forcing can cause on its own "
                  "(`controllers.design.spec_deviation`, `SpecDeviation.interference`): there "
                  "the check cannot tell the pair's own decay, and those violations are not "
                  "the design's.", ""]
    lines += ["## Designer-neutral criteria", "",
              "Beside the envelope specification, which the GMS design is built to meet: the "
              "time after which the state (in the env's observation units: deg, deg/s, m/s) "
              f"stays within {HALF:g} of its initial size, and the error angle's "
              "first overshoot past zero over its first peak; and the share of the episode in "
              "which the frozen-time closed loop (the controller linearised where it acted) "
              "meets handling-qualities limits borrowed from MIL-F-8785C, Level 1, "
              "Category B: short-period damping 0.30-2.0 and CAP 0.085-3.6, phugoid damping "
              ">= 0.04, Dutch roll damping >= 0.08, zeta omega >= 0.15 and omega >= 0.4 "
              "rad/s, roll mode <= 1.4 s, spiral doubling >= 20 s "
              "(`controllers.compare.handling`). None of these is a design target of "
              "any controller here.", "", *_criteria_table(results, main), "",
              "Which scheduled design each criterion ranks first (ties listed together; a "
              "design that does not halve the upset in an episode ranks behind those that "
              "do):", "", *_favours(results, main), ""]
    mismatch = [s for s in main if results["scenarios"][s].get("twin")
                and results["scenarios"][s]["twin"] in results["scenarios"]]
    if mismatch:
        lines += ["## Model mismatch: designed on the LTV model, flown on the nonlinear one", "",
                  "`-nonlinear`: the re-entry pitch loop on the planar equations; `-6dof`: the "
                  "loop on the quaternion 6-DoF rigid body, every other local state free (the "
                  "LTV loops hold them at the nominal, the altitude among them). Every "
                  "controller, the TV-LQR too, is designed on the LTV model; the same seeds "
                  "as the twin.", "", *_mismatch_table(results, mismatch), ""]
    for title, var, names in sweep_groups(results, sweep):
        lines += [f"## Variation-speed sweep: {title}", "",
                  "Each cell: mean cost / LQR, mean specification deviation "
                  "|ln(achieved/spec)| (band ln 1.25 = 0.22), violations (and divergences).",
                  "", *_sweep_table(results, names, var), ""]
    # a scenario that is a main one and a sweep point is noted once
    noted = [(sc, results["scenarios"][sc].get("design_notes") or {})
             for sc in dict.fromkeys(main + sweep)]
    noted = [(sc, n) for sc, n in noted if n]
    if noted:
        lines += ["## Design notes (warnings and stated assumptions of the scheduled designs)",
                  ""]
        for sc, notes in noted:
            for ctrl, d in notes.items():
                if ctrl in ("gms", "frozen-8") or d.get("warnings"):
                    for kind in ("warnings", "assumptions"):
                        lines += [f"- {sc} / {ctrl} ({kind[:-1]}): {x}" for x in d.get(kind, [])]
        lines.append("")
    if results.get("skipped"):
        lines += ["## Skipped", ""] + [f"- {s}" for s in results["skipped"]] + [""]
    figs = _plots(results, main, sweep, out)
    lines += ["## Figures", ""] + [f"![{f}]({f})" for f in figs] + [""]
    return atomic_write_bytes(out / "report.md", "\n".join(lines).encode())
