"""Quick version of the minor-circle reproduction: r_bar = 0.1, eps = 1e-3, a short window.

Tolerances come from the full run (``python scripts/minor_circle_figures.py``): on r_bar = 0.1
at eps = 1e-3 the cosine-like Dutch roll has a GMS-total error of 2.0 % of the response's max
(1.2 % for the short period; 2.1-2.2 % on the larger circles), 0.20 % at eps = 1e-4, i.e. first
order in eps as the first-order GMS should be; the error peaks in the first period (the
neglected O(eps) coupling of the conjugate clocks), so a short window sees all of it. Zero
crossings of GMS-fast agree to 0.006 of a local period (GMS-total 0.004).
"""

import numpy as np
import pytest

from controllers.minor_circle_study import (
    build_circle,
    clock_solution,
    mode_response,
    spurious_damping,
    turning_points,
)

EPS = 1e-3
WINDOW = 3000.0  # airseconds: s = 0.2 to 0.5, about 7 Dutch-roll cycles


@pytest.fixture(scope="module")
def circle():
    """s = 0.2 to 0.7 (5000 airseconds, 39 s): contains the phugoid turning point."""
    return build_circle(0.1, EPS, n_points=26, t_star_end=5000.0)


@pytest.fixture(scope="module")
def dutch_roll(circle):
    return mode_response(circle, "dutch roll", window=WINDOW)


def test_gms_total_against_numerical(dutch_roll):
    m = dutch_roll.metrics
    assert m["t_star_end"] == pytest.approx(WINDOW) and m["cut_by"] == "window"
    # measured 2.0 % (full run and this window): 1.5 times that for the margin
    assert m["err_total"] < 0.03
    assert m["err_total_envelope"] < 0.035
    assert m["err_total"] < m["err_fast"] / 2
    assert m["other_amplitude"] < 1e-10  # the start excites the Dutch roll only


def test_zero_crossings_match(dutch_roll):
    m = dutch_roll.metrics
    n_num, n_fast, n_total = m["crossings"]
    assert n_num >= 12 and n_num == n_fast == n_total
    assert m["zc_offset_fast"] < 0.02 and m["zc_offset_total"] < 0.01  # local periods


def test_error_is_first_order_in_eps(dutch_roll):
    slow = build_circle(0.1, EPS / 10, n_points=9, t_star_end=WINDOW)
    ratio = dutch_roll.metrics["err_total"] / mode_response(
        slow, "dutch roll", window=WINDOW).metrics["err_total"]
    assert 5.0 < ratio < 20.0  # 10 for an O(eps) error


def test_turning_point_report_is_well_formed(circle):
    rows = turning_points(circle, n=501)
    kinds = {"coalescence", "oscillatory->real", "real->oscillatory"}
    for r in rows:
        assert set(r) == {"block", "kind", "modes", "t_star", "s", "t_s"}
        assert r["block"] in ("long", "lat") and r["kind"] in kinds
        assert r["modes"] and all(isinstance(x, str) for x in r["modes"])
        assert 0.0 < r["t_star"] < circle.t_star_end
        assert r["s"] == pytest.approx(0.2 + circle.profile.a1 * EPS * r["t_star"], rel=1e-12)
        assert r["t_s"] == pytest.approx(np.log(r["s"] / 0.2) / circle.profile.rate, rel=1e-12)
    phugoid = [r for r in rows if r["modes"] == ["phugoid"]]
    assert len(phugoid) == 1 and phugoid[0]["kind"] == "oscillatory->real"
    assert 0.58 < phugoid[0]["s"] < 0.65  # 0.616 in the full run
    # nothing is computed past it
    sol = clock_solution(circle, "long", n=501)
    cols = [j for j, name in enumerate(sol.labels) if name == "phugoid"]
    past = sol.t >= phugoid[0]["t_star"]
    assert np.all(np.isnan(sol.contributions[past][:, cols]))
    assert not sol.mode_valid("phugoid")[past].any()


def test_coarse_rk4_damps_spuriously(circle):
    runs = spurious_damping(circle, steps_per_period=(40.0, 4.0), window=WINDOW)["runs"]
    assert runs[0]["ratio"] == pytest.approx(1.0, abs=1e-3)
    assert runs[1]["ratio"] < 0.6
    assert runs[1]["ratio"] == pytest.approx(runs[1]["predicted"], rel=0.1)
