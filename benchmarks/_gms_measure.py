"""The measurement of :mod:`gms_accuracy_speed`: times, errors, equal-accuracy comparisons.

:func:`measure` times one solver setting on one case (median wall-clock time in s over the
repeats, :func:`_timing.time_call`) and takes its error; :func:`run_case` runs a case's
line-up and tolerance sweeps and picks, per peer, the cheapest setting at GMS's accuracy
(:func:`equal_accuracy`); :func:`batch_study` times the batched path per profile;
:func:`profile_gms` is the cProfile of GMS calls (ms per call); :func:`captured_stderr`
collects what the C++ solvers print; :func:`machine_info` records where the benchmark ran and
:func:`summarise` checks the goals across cases.
"""

from __future__ import annotations

import contextlib
import cProfile
import dataclasses
import functools
import math
import os
import platform
import pstats
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

import numpy as np
from _gms_cases import Case, FloatArray, bessel_case, bessel_exact, relative_error
from _gms_solvers import (
    EARLY_STOP,
    PEER_FAMILIES,
    VARIANTS,
    Spec,
    gms_spec,
    grid_study_specs,
    headline_specs,
    ivp_spec,
    pyoscode_spec,
    riccati_spec,
    run_gms,
    sweep_specs,
    variant_specs,
)
from _timing import time_call
from tqdm import tqdm

from controllers.gms import propagate_batch

__all__ = ["BATCH_SIZES", "Measurement", "batch_profiles", "batch_study", "captured_stderr",
           "cheapest_within", "equal_accuracy", "m_row", "machine_info", "measure", "planned_runs",
           "profile_gms", "run_batch", "run_case", "summarise", "warm_up"]

BATCH_SIZES = (1, 10, 100, 1000)


@dataclass(frozen=True)
class Measurement:
    """Time and error of one solver setting on one case."""

    family: str
    setting: str
    params: dict[str, float]
    time_s: float
    time_min_s: float
    runs: int
    error: float
    failure: str | None = None
    stderr: tuple[str, ...] = ()

    @property
    def label(self) -> str:
        return f"{self.family} {self.setting}"

    def as_dict(self) -> dict[str, Any]:
        return {"family": self.family, "setting": self.setting, "label": self.label,
                "params": self.params, "time_s": _num(self.time_s),
                "time_min_s": _num(self.time_min_s), "runs": self.runs,
                "error": _num(self.error), "failure": self.failure,
                "stderr_lines": len(self.stderr), "stderr_sample": list(self.stderr[:2])}


def _num(value: float) -> float | None:
    """JSON-safe float (``None`` for NaN or inf)."""
    return float(value) if math.isfinite(value) else None


def measure(case: Case, spec: Spec, repeats: int,
            drain: Callable[[], str] | None = None) -> Measurement:
    """Median time over up to ``repeats`` runs, and the error of the first run.

    A solver that raises is recorded with ``error = inf`` and the exception as ``failure``.
    ``drain`` returns what was written to the (captured) stderr since its last call; its
    distinct lines are kept (pyoscode prints step-count warnings there).
    """
    try:
        timing = time_call(lambda: spec.run(case), repeats)
    except Exception as exc:  # a peer failing is a result, not a crash
        out = Measurement(spec.family, spec.setting, spec.params, math.nan, math.nan, 0,
                          math.inf, f"{type(exc).__name__}: {exc}")
    else:
        err = relative_error(timing.result, case.yref)
        out = Measurement(spec.family, spec.setting, spec.params, timing.median,
                          min(timing.runs), len(timing.runs), err,
                          None if math.isfinite(err) else "non-finite output")
    if drain is not None:
        lines = tuple(dict.fromkeys(ln for ln in drain().splitlines() if ln.strip()))
        out = dataclasses.replace(out, stderr=lines)
    return out


@contextlib.contextmanager
def captured_stderr() -> Iterator[tuple[IO[str], Callable[[], str]]]:
    """Send file descriptor 2 to a temporary file (C++ solvers write warnings there).

    Yields a text stream on the original stderr (for the progress bar) and a ``drain()``
    returning what was captured since its previous call.
    """
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "stderr.txt"
        sink = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_APPEND)
        terminal = os.fdopen(os.dup(saved), "w")
        os.dup2(sink, 2)
        reader = path.open("r", errors="replace")

        def drain() -> str:
            sys.stderr.flush()
            return reader.read()

        try:
            yield terminal, drain
        finally:
            sys.stderr.flush()
            os.dup2(saved, 2)
            for fd in (saved, sink):
                os.close(fd)
            terminal.close()
            reader.close()


def cheapest_within(measurements: Sequence[Measurement], target: float) -> Measurement | None:
    """The fastest measurement whose error is at most ``target`` (``None`` if there is none)."""
    ok = [m for m in measurements if math.isfinite(m.time_s) and m.error <= target]
    return min(ok, key=lambda m: m.time_s) if ok else None


def warm_up() -> None:
    """Run every solver once on a tiny case (imports, first-call setup); not timed."""
    case = bessel_case(2.0, points=101)
    for spec in [gms_spec(1), *variant_specs(), ivp_spec("DOP853", 1e-6),
                 ivp_spec("LSODA", 1e-6), riccati_spec(1e-6), riccati_spec(1e-6, stable=True),
                 pyoscode_spec(1e-4)]:
        spec.run(case)
    run_batch(case, np.full(3, case.info["c"]), 1)


def run_case(case: Case, repeats: int, sweep_repeats: int, quick: bool,
             bar: tqdm | None = None, drain: Callable[[], str] | None = None,
             variants: Sequence[Spec] = ()) -> dict[str, Any]:
    """All measurements for one case, as a JSON-ready dict.

    ``variants`` are further GMS paths (:func:`variant_specs`); each gets its own
    equal-accuracy comparison against the same sweeps, which then run on to the smallest of
    their errors (the solve_ivp sweeps stop at the first ``rtol`` reaching it).
    """
    cache: dict[str, Measurement] = {}

    def get(spec: Spec, reps: int) -> Measurement:
        if spec.label not in cache:
            if bar is not None:
                bar.set_postfix_str(f"{case.name}: {spec.label}")
            cache[spec.label] = measure(case, spec, reps, drain)
        if bar is not None:
            bar.update(1)
        return cache[spec.label]

    headline = [get(s, repeats) for s in headline_specs()]
    gms = headline[0]
    grid_study = [gms, *[get(s, repeats) for s in grid_study_specs(case, quick)]]
    extra = [get(s, repeats) for s in variants]
    target = gms.error
    stop_at = min([target, *[m.error for m in extra]])
    sweeps: dict[str, list[Measurement]] = {}
    for family in PEER_FAMILIES:
        specs = sweep_specs(family, quick)
        done: list[Measurement] = []
        for j, spec in enumerate(specs):
            done.append(get(spec, sweep_repeats))
            if family in EARLY_STOP and done[-1].error <= stop_at:
                if bar is not None:
                    bar.update(len(specs) - j - 1)
                break
        sweeps[family] = done
    row = m_row(gms)
    return {
        "name": case.name, "cycles": case.cycles, "points": int(case.xeval.size), **case.info,
        "gms": row(gms),
        "table": [row(m) for m in headline],
        "gms_grid_study": [row(m) for m in grid_study],
        "sweeps": {f: [row(m) for m in ms] for f, ms in sweeps.items()},
        "equal_accuracy": equal_accuracy(gms, sweeps, row),
        "variants": {m.family: {"measurement": m.as_dict(),
                                "equal_accuracy": equal_accuracy(m, sweeps, m_row(m))}
                     for m in extra},
    }


def m_row(ref: Measurement) -> Callable[[Measurement], dict[str, Any]]:
    """JSON row of a measurement with its time ratio to ``ref``."""
    def row(m: Measurement) -> dict[str, Any]:
        d = m.as_dict()
        d["ratio_to_gms"] = _num(m.time_s / ref.time_s)
        return d
    return row


def equal_accuracy(gms: Measurement, sweeps: dict[str, list[Measurement]],
                   row: Callable[[Measurement], dict[str, Any]]) -> dict[str, Any]:
    """The cheapest setting of each peer with error <= ``gms.error``, and the best of them."""
    target = gms.error
    per_family = {f: cheapest_within(sweeps[f], target) for f in PEER_FAMILIES}
    found = [m for m in per_family.values() if m is not None]
    best = min(found, key=lambda m: m.time_s) if found else None
    return {
        "target_error": _num(target),
        "gms_time_s": _num(gms.time_s),
        "per_family": {f: (row(m) if m else None) for f, m in per_family.items()},
        "best": row(best) if best else None,
        "best_ratio_to_gms": _num(best.time_s / gms.time_s) if best else None,
        "best_ratio_to_gms_min_times": (_num(best.time_min_s / gms.time_min_s) if best
                                        else None),
        "goal_10x_met": bool(best is None or best.time_s >= 10.0 * gms.time_s),
    }


def planned_runs(cases: Sequence[Case], quick: bool) -> int:
    """Progress-bar total: headline + variants + grid study + every sweep setting, per case."""
    per = len(headline_specs()) + len(VARIANTS) + sum(len(sweep_specs(f, quick))
                                                      for f in PEER_FAMILIES)
    return sum(per + len(grid_study_specs(c, quick)) for c in cases)


def profile_gms(case: Case, calls: int = 20, top: int = 5,
                run: Callable[[Case], object] = run_gms) -> list[dict[str, Any]]:
    """cProfile of ``calls`` GMS calls on ``case``: the ``top`` functions by own time.

    numpy's ufuncs (``cos``, ``sqrt``, products) are not profiled on their own: their time is
    the own time of the function that calls them.
    """
    run(case)
    prof = cProfile.Profile()
    prof.enable()
    for _ in range(calls):
        run(case)
    prof.disable()
    stats = pstats.Stats(prof).stats  # type: ignore[attr-defined]
    rows = []
    for (path, line, func), (_, ncalls, tottime, cumtime, _) in stats.items():
        rows.append({"function": f"{Path(path).name}:{line}({func})", "ncalls": ncalls // calls,
                     "tottime_ms_per_call": 1e3 * tottime / calls,
                     "cumtime_ms_per_call": 1e3 * cumtime / calls})
    rows.sort(key=lambda r: r["tottime_ms_per_call"], reverse=True)
    return rows[:top]


def batch_profiles(case: Case, m: int, seed: int = 0) -> tuple[FloatArray, FloatArray]:
    """``m`` Bessel profiles around ``case`` (``c`` scaled by 1 +- 10 %): ``(c, x)``."""
    scale = 1.0 + 0.1 * np.random.default_rng(seed).uniform(-1.0, 1.0, m)
    return case.info["c"] * scale, case.gms_grid(1)[0]


def run_batch(case: Case, c: FloatArray, order: int) -> FloatArray:
    """:func:`controllers.gms.propagate_batch` on the Bessel stack ``c`` (built inside)."""
    x = np.linspace(case.x0, case.x1, case.xeval.size)
    w0 = c[:, None] * np.exp(case.info["lambda"] * x)
    return np.asarray(propagate_batch(x, np.zeros(x.size), w0, 0.0, np.sqrt(c), order=order))


def batch_study(case: Case, variant_rows: dict[str, Any], repeats: int,
                sizes: Sequence[int] = BATCH_SIZES) -> list[dict[str, Any]]:
    """Per-profile cost of the batched path at each ``M``, against the best single peer.

    The peer time is that case's best peer at the accuracy of the single-profile variant of
    the same order (``variant_rows``); the batch's own error is checked on every profile
    against its exact Bessel solution.
    """
    rows = []
    for family, order in VARIANTS.items():
        best = variant_rows[family]["equal_accuracy"]["best"]
        for m in sizes:
            c, x = batch_profiles(case, m)
            timing = time_call(functools.partial(run_batch, case, c, order), repeats)
            errors = [relative_error(y, bessel_exact(x, ci, case.info["lambda"], 0.0,
                                                     math.sqrt(ci)))
                      for y, ci in zip(timing.result, c, strict=True)]
            per = timing.median / m
            rows.append({
                "family": family, "order": order, "M": m, "time_s": timing.median,
                "per_profile_s": per, "runs": len(timing.runs), "error_max": max(errors),
                "best_peer": best["label"] if best else None,
                "best_peer_time_s": best["time_s"] if best else None,
                "ratio_best_peer_to_per_profile": (best["time_s"] / per) if best else None,
            })
    return rows


def machine_info() -> dict[str, Any]:
    """Where and with what the benchmark ran."""
    versions = {}
    for mod in ("numpy", "scipy", "riccati", "pyoscode"):
        try:
            from importlib.metadata import version

            versions[mod] = version(mod)
        except Exception:  # pragma: no cover - metadata missing
            versions[mod] = "unknown"
    threads = {k: os.environ[k] for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                                          "MKL_NUM_THREADS") if k in os.environ}
    affinity = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None
    return {
        "cpu_count": os.cpu_count(), "usable_cpus": affinity,
        "platform": platform.platform(), "machine": platform.machine(),
        "processor": platform.processor(), "python": sys.version.split()[0],
        "versions": versions, "thread_env": threads,
        "loadavg_start": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
        "date_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }


def summarise(cases: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Goal checks across cases."""
    bessel = [c for c in cases if c.get("kind") == "bessel"]
    out: dict[str, Any] = {
        "goal_10x_at_equal_accuracy": {c["name"]: c["equal_accuracy"]["goal_10x_met"]
                                       for c in cases},
        "best_ratio_at_equal_accuracy": {c["name"]: c["equal_accuracy"]["best_ratio_to_gms"]
                                         for c in cases},
    }
    if bessel:
        times = [c["gms"]["time_s"] for c in bessel]
        errors = [c["gms"]["error"] for c in bessel]
        cycles = [c["cycles"] for c in bessel]
        out["gms_vs_cycles"] = {"cycles": cycles, "time_s": times, "error": errors,
                                "time_max_over_min": max(times) / min(times)}
        if len(bessel) > 1:
            out["gms_error_slope_vs_cycles"] = float(np.polyfit(np.log(cycles), np.log(errors),
                                                                1)[0])
        out["best_peer_at_gms_accuracy_vs_cycles"] = {
            c["name"]: (c["equal_accuracy"]["best"] or {}).get("label") for c in bessel}
    out["variants"] = {c["name"]: {f: {"error": v["measurement"]["error"],
                                       "time_s": v["measurement"]["time_s"],
                                       "best_ratio": v["equal_accuracy"]["best_ratio_to_gms"],
                                       "goal_10x_met": v["equal_accuracy"]["goal_10x_met"]}
                                   for f, v in c.get("variants", {}).items()} for c in cases}
    out["second_order_gain"] = {}
    for c in cases:
        errs = [c.get("variants", {}).get(f, {}).get("measurement", {}).get("error")
                for f in VARIANTS]
        if len(errs) == 2:  # None: a failed (non-finite) run
            out["second_order_gain"][c["name"]] = (_num(errs[0] / errs[1]) if None not in errs
                                                   else None)
    out["batch_goal_100x_at_M1000"] = {
        f"{c['name']} {r['family']}": bool((r["ratio_best_peer_to_per_profile"] or math.inf)
                                           >= 100.0)
        for c in cases for r in c.get("batch", []) if r["M"] == 1000}
    return out
