r"""GMS-total against the fastest oscillatory solvers: accuracy and speed (issue 3, item 7).

Everything runs in one process, on one machine, timed with :func:`time.perf_counter`.

Solvers
    * ``GMS``: :func:`controllers.gms.solve_second_order` (``.total``, ``slow="full"``) on a grid
      that contains the evaluation points (its output lives on its grid only). Timed: building
      the grid and the coefficient arrays, and the call.
    * ``GMS-lean``, ``GMS-2``: :func:`controllers.gms.propagate` (the lean path, only the total)
      with ``order=1`` (the same solution as ``GMS``, to rounding) and ``order=2`` (the
      second-order correction), on the same grid and samples as ``GMS``; each gets its own
      equal-accuracy comparison. Timed: building the grid and coefficients, and the call.
    * ``DOP853``, ``LSODA``: :func:`scipy.integrate.solve_ivp` on the first-order system,
      ``t_eval`` at the evaluation points, ``atol = 1e-3 rtol * A * [1, w(x0)]`` with
      ``A = hypot(y0, y0'/w(x0))`` the initial amplitude and ``w = sqrt(omega0)``.
    * ``riccati`` (Agocs & Barnett, adaptive Riccati defect correction): ``solversetup`` +
      ``solve`` with ``epsh = eps / 10``, ``hard_stop=True`` and dense output at the evaluation
      points. The independent variable is rescaled to ``s = (x - x0)/(x1 - x0)`` for it (its
      stepsize heuristics and the ``1e-8`` end test are absolute; unscaled, the Shuttle run
      returns garbage of size 1e65).
    * ``riccati*``: the same, with its dense-output interpolation matrix
      (``riccati.chebutils.interp``, a monomial Vandermonde solve in the *absolute* ``x`` of a
      Chebyshev step's 33 nodes) replaced, inside the timed call only, by a barycentric
      Lagrange matrix. Stock riccati 2.0.0's dense output in Chebyshev (non-oscillatory) steps
      is limited to ~1e-5 whatever ``eps`` by that ill-conditioning; its step values are not.
    * ``pyoscode``: ``pyoscode.solve`` on ``w = sqrt(omega0)``, ``g = omega1/2`` sampled on a
      uniform grid of ``grid * (M - 1) + 1`` points (``even_grid=True``), ``t_eval`` at the
      evaluation points. Timed: building the arrays and the solve.

Cases
    * ``bessel-N``: ``omega1 = 0``, ``omega0 = c exp(lambda x)``, ``x in [0, 2]``,
      ``lambda = 1``, ``c`` such that ``z = (2 sqrt(c)/lambda) exp(lambda x/2)`` advances by
      ``2 pi N`` (N cycles), sine-like start ``y(0) = 0``, ``y'(0) = sqrt(omega0(0))``. Exact
      ``y = A J0(z) + B Y0(z)`` (scipy.special). ``M = 2001`` uniform evaluation points; GMS's
      grid is those points (``grid x1``) or a ``k``-fold refinement of them.
    * ``shuttle``: :func:`hypergym.models.reentry_pitch` of :func:`shuttle_entry`, alpha's
      equation in ``xi`` (sine-like start), ~100 cycles. Peers see the coefficients as cubic
      splines of the samples (built inside each timed call); GMS uses the samples themselves on
      the (non-uniform) sample grid; ``GMS grid xk`` uses the splines resampled on a ``k``-fold
      refinement of it (spline build included in its time). The evaluation points are 2001 of
      the samples, evenly spread by index (every other one). Reference: ``solve_ivp`` DOP853 at
      ``rtol = 1e-13`` on the same splines (its distance to the ``rtol = 1e-12`` solution is
      recorded as the reference's uncertainty).

    * ``airy``: ``y'' + x y = 0`` on ``[4, 100]`` (105 cycles; the turning point at 0 is
      outside, slowness ``x^-1.5 <= 1/8``), sine-like start, exact ``A Ai(-x) + B Bi(-x)``.
    * ``minor-circle-sp``: the short-period mode of the r_bar = 0.5, eps = 1e-3 minor circle
      (:func:`minor_circle_case`, about 18 cycles), as a sampled case on 4001 samples.

Batched path
    On every Bessel case, :func:`controllers.gms.propagate_batch` on ``M = 1, 10, 100, 1000``
    profiles (``c`` scaled by ``1 +- 10 %``), building the ``(M, N)`` stack inside the timing;
    per-profile time = time / M, compared with the best single peer at the accuracy of the
    variant of the same order. Every profile's error is checked against its exact solution.

Error metric
    ``max |y - y_ref| / max |y_ref|`` over the ``M`` evaluation points, the same points for every
    solver.

Equal accuracy
    For each peer family the tolerance is swept (``solve_ivp``: ``rtol = 1e-3 ... 1e-12``, stopped
    at the first, i.e. loosest and cheapest, ``rtol`` whose error reaches GMS's; ``riccati``:
    ``eps = 1e-2 ... 1e-12``; ``pyoscode``: ``rtol = 1e-2 ... 1e-10`` on grids of 1, 10 and 100 x
    M points) and the cheapest setting with ``error <= error(GMS)`` is taken; the best peer is the
    cheapest of those.

Run ``python benchmarks/gms_accuracy_speed.py [--quick] [--cases NAME,...] [--out
benchmarks/results]``; it writes ``gms_accuracy_speed.json`` and ``.png`` (``--quick``: Bessel
10 and 100 cycles, 2 repeats, files with a ``_quick`` suffix; ``--cases bessel-1000,airy``:
those cases only, files with a ``_subset`` suffix).

The code is in four sibling modules, whose names this script re-exports: the cases
(``_gms_cases.py``), the solvers (``_gms_solvers.py``), the measurement (``_gms_measure.py``)
and the tables, figure and files (``_gms_report.py``); this script runs them
(:func:`run_benchmark`, :func:`main`).
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from _gms_cases import (
    AIRY_SPAN,
    BESSEL_CYCLES,
    BESSEL_LAMBDA,
    BESSEL_SPAN,
    CASE_NAMES,
    POINTS,
    QUICK_CYCLES,
    REFERENCE_RTOL,
    AiryCoefficients,
    ArrayLikeFloat,
    BesselCoefficients,
    Case,
    Coefficients,
    FloatArray,
    GridBuilder,
    IntArray,
    SplineCoefficients,
    airy_case,
    bessel_case,
    bessel_exact,
    build_cases,
    minor_circle_case,
    reference_solution,
    refine_grid,
    relative_error,
    sampled_case,
    shuttle_case,
)
from _gms_measure import (
    BATCH_SIZES,
    Measurement,
    batch_profiles,
    batch_study,
    captured_stderr,
    cheapest_within,
    equal_accuracy,
    m_row,
    machine_info,
    measure,
    planned_runs,
    profile_gms,
    run_batch,
    run_case,
    summarise,
    warm_up,
)
from _gms_report import format_report, plot_results, variant_report, write_results
from _gms_solvers import (
    _RICCATI_EVOLVE,  # noqa: F401 (the tests check the patch here)
    EARLY_STOP,
    IVP_RTOLS,
    PEER_FAMILIES,
    PYOSCODE_GRIDS,
    PYOSCODE_RTOLS,
    RICCATI_EPS,
    VARIANTS,
    Spec,
    barycentric_matrix,
    gms_spec,
    grid_study_specs,
    headline_specs,
    ivp_spec,
    pyoscode_spec,
    riccati_spec,
    run_gms,
    run_ivp,
    run_lean,
    run_pyoscode,
    run_riccati,
    stable_riccati_dense_output,
    sweep_specs,
    variant_specs,
)
from tqdm import tqdm

__all__ = [
    "AIRY_SPAN",
    "BATCH_SIZES",
    "BESSEL_CYCLES",
    "BESSEL_LAMBDA",
    "BESSEL_SPAN",
    "CASE_NAMES",
    "EARLY_STOP",
    "IVP_RTOLS",
    "PEER_FAMILIES",
    "POINTS",
    "PYOSCODE_GRIDS",
    "PYOSCODE_RTOLS",
    "QUICK_CYCLES",
    "REFERENCE_RTOL",
    "RICCATI_EPS",
    "VARIANTS",
    "AiryCoefficients",
    "ArrayLikeFloat",
    "BesselCoefficients",
    "Case",
    "Coefficients",
    "FloatArray",
    "GridBuilder",
    "IntArray",
    "Measurement",
    "Spec",
    "SplineCoefficients",
    "airy_case",
    "barycentric_matrix",
    "batch_profiles",
    "batch_study",
    "bessel_case",
    "bessel_exact",
    "build_cases",
    "captured_stderr",
    "cheapest_within",
    "equal_accuracy",
    "format_report",
    "gms_spec",
    "grid_study_specs",
    "headline_specs",
    "ivp_spec",
    "m_row",
    "machine_info",
    "main",
    "measure",
    "minor_circle_case",
    "planned_runs",
    "plot_results",
    "profile_gms",
    "pyoscode_spec",
    "reference_solution",
    "refine_grid",
    "relative_error",
    "riccati_spec",
    "run_batch",
    "run_benchmark",
    "run_case",
    "run_gms",
    "run_ivp",
    "run_lean",
    "run_pyoscode",
    "run_riccati",
    "sampled_case",
    "shuttle_case",
    "stable_riccati_dense_output",
    "summarise",
    "sweep_specs",
    "variant_report",
    "variant_specs",
    "warm_up",
    "write_results",
]


def run_benchmark(quick: bool = False, points: int = POINTS,
                  case_names: Sequence[str] | None = None) -> dict[str, Any]:
    """Build the cases, warm up, measure everything; returns the JSON-ready results.

    ``case_names`` (default: every case, or Bessel 10 and 100 cycles with ``quick``) selects a
    subset of :data:`CASE_NAMES`; the profiles are taken of the selected cases only.
    """
    repeats, sweep_repeats = (2, 2) if quick else (7, 3)
    started = time.perf_counter()
    if case_names is None:
        case_names = [f"bessel-{n:g}" for n in QUICK_CYCLES] if quick else list(CASE_NAMES)
    cases = build_cases(case_names, points)
    warm_up()
    machine = machine_info()
    load, ncpu = machine["loadavg_start"], machine["cpu_count"] or 1
    machine["busy_at_start"] = bool(load and load[0] > 0.5 * ncpu)
    if machine["busy_at_start"]:
        tqdm.write(f"warning: load average {load[0]:.2f} on {ncpu} CPUs; other processes will "
                   "inflate the timings (multi-threaded BLAS calls in riccati suffer most)")
    results_cases = []
    with captured_stderr() as (terminal, drain), \
            tqdm(total=planned_runs(cases, quick), unit="run", desc="(case, solver)",
                 file=terminal) as bar:
        for case in cases:
            results_cases.append(run_case(case, repeats, sweep_repeats, quick, bar, drain,
                                          variants=variant_specs()))
            if case.info.get("kind") == "bessel":
                results_cases[-1]["batch"] = batch_study(case, results_cases[-1]["variants"],
                                                         repeats)
            if hasattr(os, "getloadavg"):  # contention shows up in the timings: record it
                results_cases[-1]["loadavg_after"] = list(os.getloadavg())
    profile = {} if quick else {c.name: profile_gms(c) for c in cases
                                if c.name in ("bessel-10000", "shuttle")}
    big = next((c for c in cases if c.name == "bessel-10000"), None)
    if not quick and big is not None:  # where the lean, second-order and batched paths go
        stack = batch_profiles(big, 1000)[0]
        profile["bessel-10000 GMS-lean"] = profile_gms(big, 200, run=lambda c: run_lean(c, 1))
        profile["bessel-10000 GMS-2"] = profile_gms(big, 200, run=lambda c: run_lean(c, 2))
        profile["bessel-10000 batch M=1000"] = profile_gms(
            big, 3, run=lambda c: run_batch(c, stack, 1))
    machine["loadavg_end"] = list(os.getloadavg()) if hasattr(os, "getloadavg") else None
    return {
        "benchmark": "gms_accuracy_speed",
        "machine": machine,
        "settings": {
            "quick": quick, "cases": list(case_names), "points": points, "repeats": repeats,
            "sweep_repeats": sweep_repeats,
            "timing": ("time.perf_counter, median; runs drop to 3 if the first run takes "
                       "> 0.5 s and to 1 if > 3 s; one untimed warm-up of every solver"),
            "error_metric": "max |y - y_ref| / max |y_ref| over the evaluation points",
            "ivp_atol": "1e-3 * rtol * hypot(y0, y0'/w(x0)) * [1, w(x0)], w = sqrt(omega0)",
            "riccati": "x rescaled to [0, 1]; epsh = eps/10; hard_stop=True; "
                       "riccati* = dense output by barycentric interpolation",
            "pyoscode": "w, g on grid*(M-1)+1 uniform points, even_grid=True",
            "sweeps": {"solve_ivp_rtol": list(IVP_RTOLS), "riccati_eps": list(RICCATI_EPS),
                       "pyoscode_rtol": list(PYOSCODE_RTOLS),
                       "pyoscode_grid": list(PYOSCODE_GRIDS),
                       "early_stop": "solve_ivp sweeps stop at the first rtol reaching GMS's "
                                     "error"},
            "wall_time_s": None,
        },
        "cases": results_cases,
        "summary": summarise(results_cases),
        "gms_profile_top5": profile,
        "_wall_start": started,
    }


def main(argv: Sequence[str] | None = None) -> int:
    """Command-line entry point."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true",
                        help="Bessel 10 and 100 cycles only, 2 repeats (smoke run)")
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "results",
                        help="output directory (default benchmarks/results)")
    parser.add_argument("--cases", type=lambda s: [n.strip() for n in s.split(",") if n.strip()],
                        default=None, metavar="NAME[,NAME...]",
                        help=f"run only these cases (of {', '.join(CASE_NAMES)}); files get "
                             "a _subset suffix")
    args = parser.parse_args(argv)
    try:
        results = run_benchmark(quick=args.quick, case_names=args.cases)
    except ValueError as exc:  # an unknown case name
        parser.error(str(exc))
    json_path, png_path = write_results(results, args.out, args.quick,
                                        subset=args.cases is not None)
    print(format_report(results))
    if results["gms_profile_top5"]:
        print("\nGMS hotspots (cProfile, own time per call):")
        for name, rows in results["gms_profile_top5"].items():
            print(f"  {name}:")
            for r in rows:
                print(f"    {r['tottime_ms_per_call']:7.3f} ms  x{r['ncalls']:<3} {r['function']}")
    print(f"\nwrote {json_path} and {png_path} "
          f"({results['settings']['wall_time_s']:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
