"""Smoke tests of benchmarks/gms_accuracy_speed.py on tiny cases (the benchmark is not run).

The end-to-end ``--quick`` run is marked ``slow`` (excluded by default).
"""

import importlib
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

BENCH_DIR = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture(scope="module")
def bench():
    sys.path.insert(0, str(BENCH_DIR))
    try:
        yield importlib.import_module("gms_accuracy_speed")
    finally:
        sys.path.remove(str(BENCH_DIR))


@pytest.fixture(scope="module")
def timing():
    sys.path.insert(0, str(BENCH_DIR))
    try:
        yield importlib.import_module("_timing")
    finally:
        sys.path.remove(str(BENCH_DIR))


@pytest.fixture(scope="module")
def tiny(bench):
    return bench.bessel_case(3.0, points=101)


@pytest.fixture(scope="module")
def tiny_sampled(bench):
    case = bench.bessel_case(3.0, points=101)
    c, lam = case.info["c"], case.info["lambda"]
    x = np.linspace(0.0, 2.0, 401)
    return bench.sampled_case("sampled-bessel", x, np.zeros_like(x), c * np.exp(lam * x),
                              case.y0, case.dy0, points=101), case


def test_time_call_repeats_and_result(timing):
    calls = []
    t = timing.time_call(lambda: calls.append(1) or len(calls), repeats=4)
    assert len(t.runs) == 4 and len(calls) == 4
    assert t.result == 1  # the first run's result
    assert min(t.runs) <= t.median <= max(t.runs)
    t = timing.time_call(lambda: None, repeats=5, slow=-1.0)  # "slow": at most 3 runs
    assert len(t.runs) == 3
    t = timing.time_call(lambda: None, repeats=5, very_slow=-1.0)  # "very slow": 1 run
    assert len(t.runs) == 1
    with pytest.raises(ValueError):
        timing.time_call(lambda: None, repeats=0)


def test_bessel_reference_is_the_solution(bench, tiny):
    assert tiny.cycles == 3.0
    assert tiny.yref[0] == pytest.approx(0.0, abs=1e-14)
    rhs = tiny.coefficients().rhs
    sol = solve_ivp(rhs, (tiny.x0, tiny.x1), [tiny.y0, tiny.dy0], method="DOP853", rtol=1e-12,
                    atol=1e-14, t_eval=tiny.xeval)
    assert bench.relative_error(sol.y[0], tiny.yref) < 1e-9
    # the phase z advances by 2 pi cycles
    assert (tiny.info["z1"] - tiny.info["z0"]) == pytest.approx(2.0 * math.pi * 3.0)


def test_relative_error(bench):
    ref = np.array([1.0, -2.0, 0.5])
    assert bench.relative_error(ref + np.array([0.0, 0.2, 0.0]), ref) == pytest.approx(0.1)
    assert bench.relative_error(np.array([np.nan, 0.0, 0.0]), ref) == math.inf
    assert bench.relative_error(np.zeros(2), ref) == math.inf


def test_every_headline_solver_runs_on_a_tiny_case(bench, tiny):
    for spec in bench.headline_specs():
        m = bench.measure(tiny, spec, repeats=1)
        assert m.failure is None, (spec.label, m.failure)
        assert m.runs == 1 and m.time_s > 0.0
        if spec.family == "GMS":
            # first-order GMS: error ~ 1/(8 z0) = 1e-2 at 3 cycles, not better than 1e-4
            assert 1e-4 < m.error < 3e-2
        else:
            assert m.error < 1e-3, (spec.label, m.error)


def test_sampled_case_grids_and_reference(bench, tiny_sampled):
    case, exact = tiny_sampled
    assert case.xeval.size == 101 and case.xeval[0] == 0.0 and case.xeval[-1] == 2.0
    assert case.cycles == pytest.approx(3.0, rel=1e-3)
    # the spline reference on the samples matches the exact Bessel solution
    exact_y = bench.bessel_exact(case.xeval, exact.info["c"], 1.0, case.y0, case.dy0)
    assert bench.relative_error(case.yref, exact_y) < 1e-6
    assert case.info["reference_uncertainty"] < 1e-9
    for k in (1, 3):
        x, w1, w0, idx = case.gms_grid(k)
        assert x.size == 400 * k + 1 and w1.shape == w0.shape == x.shape
        np.testing.assert_allclose(x[idx], case.xeval, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(bench.refine_grid(np.array([0.0, 1.0, 3.0]), 2),
                                  [0.0, 0.5, 1.0, 2.0, 3.0])
    specs = [bench.gms_spec(1), bench.gms_spec(2), bench.ivp_spec("LSODA", 1e-8),
             bench.riccati_spec(1e-8), bench.riccati_spec(1e-8, stable=True),
             bench.pyoscode_spec(1e-6)]
    for spec in specs:
        m = bench.measure(case, spec, repeats=1)
        assert m.failure is None and m.error < 3e-2, (spec.label, m.error)


def test_barycentric_matrix_and_patch(bench):
    nodes = 1e4 + 50.0 * (1.0 + np.cos(np.pi * np.arange(33) / 32))  # absolute, like riccati's
    t = np.linspace(nodes.min(), nodes.max(), 57)
    u = (nodes - 1e4) / 100.0
    v = (t - 1e4) / 100.0
    mat = bench.barycentric_matrix(nodes, t)
    np.testing.assert_allclose(mat @ (u**10 - u**3), v**10 - v**3, atol=1e-12)
    np.testing.assert_allclose(mat.sum(axis=1), 1.0, atol=1e-13)
    original = bench._RICCATI_EVOLVE.interp
    with bench.stable_riccati_dense_output():
        assert bench._RICCATI_EVOLVE.interp is bench.barycentric_matrix
    assert bench._RICCATI_EVOLVE.interp is original


def test_run_case_report_plot_and_json(bench, tiny, tmp_path):
    res = bench.run_case(tiny, repeats=1, sweep_repeats=1, quick=True)
    eq = res["equal_accuracy"]
    assert eq["target_error"] == res["gms"]["error"]
    found = [m for m in eq["per_family"].values() if m is not None]
    assert found, "some peer reaches first-order GMS accuracy on a 3-cycle case"
    for m in found:
        assert m["error"] <= eq["target_error"]
    assert eq["best"]["time_s"] == min(m["time_s"] for m in found)
    assert eq["best_ratio_to_gms"] == pytest.approx(eq["best"]["time_s"] / eq["gms_time_s"])
    # solve_ivp sweeps stop at the first rtol reaching the target
    for fam in ("DOP853", "LSODA"):
        errs = [m["error"] for m in res["sweeps"][fam]]
        assert all(e > eq["target_error"] for e in errs[:-1])
    results = {"machine": bench.machine_info(), "settings": {"points": 101},
               "cases": [res], "summary": bench.summarise([res]), "gms_profile_top5": {}}
    text = bench.format_report(results)
    assert "bessel-3" in text and "Equal accuracy" in text
    json_path, png_path = bench.write_results(results, tmp_path, quick=True)
    loaded = json.loads(json_path.read_text())
    assert loaded["cases"][0]["name"] == "bessel-3"
    assert png_path.stat().st_size > 10_000


def test_profile_gms(bench, tiny):
    rows = bench.profile_gms(tiny, calls=2, top=3)
    assert len(rows) == 3
    assert rows[0]["tottime_ms_per_call"] >= rows[-1]["tottime_ms_per_call"]


def test_captured_stderr(bench):
    import os

    with bench.captured_stderr() as (terminal, drain):
        os.write(2, b"from C\n")  # what pyoscode's std::cerr does
        assert drain() == "from C\n"
        os.write(2, b"again\n")
        assert drain() == "again\n"
        assert not terminal.closed


@pytest.mark.slow
def test_quick_run_end_to_end(bench, tmp_path, capsys):
    assert bench.main(["--quick", "--out", str(tmp_path)]) == 0
    data = json.loads((tmp_path / "gms_accuracy_speed_quick.json").read_text())
    assert [c["name"] for c in data["cases"]] == ["bessel-10", "bessel-100"]
    assert (tmp_path / "gms_accuracy_speed_quick.png").exists()
    assert "Equal accuracy" in capsys.readouterr().out


def test_airy_case_reference_is_the_solution(bench):
    case = bench.airy_case(points=101)
    # zeta = (2/3) x^1.5 advances by 2 pi cycles between x = 4 and 100
    assert case.cycles == pytest.approx((2.0 / 3.0) * (1000.0 - 8.0) / (2.0 * math.pi))
    sol = solve_ivp(case.coefficients().rhs, (case.x0, case.x1), [case.y0, case.dy0],
                    method="DOP853", rtol=1e-12, atol=1e-14, t_eval=case.xeval)
    assert bench.relative_error(sol.y[0], case.yref) < 1e-8


def test_minor_circle_mode_case(bench):
    case = bench.minor_circle_case(points=101, samples=401)
    _, w1, w0, _ = case.gms_grid(1)
    assert np.all(w0 - w1**2 / 4.0 > 0.0)  # the short period oscillates all along
    assert 10.0 < case.cycles < 30.0
    m = bench.measure(case, bench.variant_specs()[0], repeats=1)
    assert m.failure is None and m.error < 3e-2


def test_variants_and_batch_on_a_tiny_case(bench, tiny):
    res = bench.run_case(tiny, repeats=1, sweep_repeats=1, quick=True,
                         variants=bench.variant_specs())
    lean, second = (res["variants"][f] for f in ("GMS-lean", "GMS-2"))
    # the lean path is the full path's total to rounding; the second order is far better
    # (first order ~1/(8 t0) = 1e-2 at t0 = 11, second (1/16)/t0^3 = 5e-5)
    assert lean["measurement"]["error"] == pytest.approx(res["gms"]["error"], rel=1e-9)
    assert second["measurement"]["error"] < lean["measurement"]["error"] / 100.0
    for v in (lean, second):
        eq = v["equal_accuracy"]
        assert eq["target_error"] == v["measurement"]["error"]
        if eq["best"] is not None:
            assert eq["best"]["error"] <= eq["target_error"]
    # the solve_ivp sweeps now run on to the second-order error
    for fam in ("DOP853", "LSODA"):
        errs = [m["error"] for m in res["sweeps"][fam]]
        assert all(e > second["measurement"]["error"] for e in errs[:-1])
    rows = bench.batch_study(tiny, res["variants"], repeats=1, sizes=(1, 3))
    assert [(r["family"], r["M"]) for r in rows] == [("GMS-lean", 1), ("GMS-lean", 3),
                                                    ("GMS-2", 1), ("GMS-2", 3)]
    for r in rows:
        assert r["per_profile_s"] > 0.0
        single = (lean if r["order"] == 1 else second)["measurement"]["error"]
        # c within 10 % of the case's, t0 ~ sqrt(c): first-order errors (~1/t0) within 5 %,
        # second-order ones (~1/t0^3) within 15 %
        assert r["error_max"] == pytest.approx(single, rel=0.2)
    res["batch"] = rows
    results = {"machine": bench.machine_info(), "settings": {"points": 101},
               "cases": [res], "summary": bench.summarise([res]), "gms_profile_top5": {}}
    text = bench.format_report(results)
    assert "Batched path" in text and "GMS-2" in text and "Second-order gain" in text
    assert results["summary"]["second_order_gain"]["bessel-3"] > 100.0


def test_cases_are_built_by_name_and_unknown_names_refused(bench, tmp_path, capsys):
    built = bench.build_cases(["bessel-100", "airy"], points=101)
    assert [c.name for c in built] == ["bessel-100", "airy"]
    assert set(bench.CASE_NAMES) >= {"bessel-10", "bessel-10000", "shuttle", "minor-circle-sp"}
    with pytest.raises(ValueError, match=r"unknown case\(s\) \['bessel-7'\]"):
        bench.build_cases(["bessel-10", "bessel-7"])
    with pytest.raises(SystemExit):  # the command line says so too, before running anything
        bench.main(["--cases", "bessel-7", "--out", str(tmp_path)])
    assert "unknown case" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())
