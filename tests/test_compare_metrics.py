"""controllers.compare.metrics.response_criteria against exact answers."""

import math

import numpy as np
import pytest

from controllers.compare.metrics import EpisodeRecord, response_criteria


def _record(t, x):
    x = np.asarray(x, dtype=float).reshape(len(t), -1)
    return EpisodeRecord(t, x, np.zeros(len(t) - 1), np.zeros(len(t) - 1), 0.0, False,
                         float(t[1] - t[0]))


def test_half_time_of_an_exponential_is_tau_ln2():
    dt, tau = 1e-3, 2.0
    t = np.arange(0.0, 10.0 + dt / 2, dt)
    c = response_criteria(_record(t, np.exp(-t / tau)), np.ones(1))
    assert c["half_time_s"] == pytest.approx(tau * math.log(2.0), abs=dt)  # grid resolution
    assert c["overshoot"] == 0.0  # no zero crossing


def test_first_overshoot_of_a_damped_cosine_is_exact():
    # e = exp(-s t) cos(w t): first peak 1 at t = 0; after the first zero the extremum is at
    # tan(w t) = -s/w, i.e. w t* = pi - atan(s/w), of size exp(-s t*) |cos(w t*)|
    dt, s, w = 1e-4, 0.3, 2.0
    t = np.arange(0.0, 3 * math.pi / w, dt)  # up to the second zero crossing and beyond
    e = np.exp(-s * t) * np.cos(w * t)
    ts = (math.pi - math.atan(s / w)) / w
    exact = math.exp(-s * ts) * abs(math.cos(w * ts))
    c = response_criteria(_record(t, np.stack([e, np.zeros_like(e)], axis=1)), np.ones(2))
    assert c["overshoot"] == pytest.approx(exact, abs=1e-6)  # dt^2 w^2 near the extremum


def test_undefined_criteria_are_none():
    t = np.linspace(0.0, 1.0, 11)
    rest = response_criteria(_record(t, np.zeros(11)), np.ones(1))
    assert rest == {"half_time_s": None, "overshoot": None}
    growing = response_criteria(_record(t, np.exp(t)), np.ones(1))
    assert growing["half_time_s"] is None and growing["overshoot"] == 0.0


def test_the_upset_is_measured_in_observation_units():
    # a state whose second entry decays slowly dominates once scaled up
    t = np.linspace(0.0, 10.0, 10_001)
    x = np.stack([np.exp(-5.0 * t), 0.01 * np.exp(-0.5 * t)], axis=1)
    fast = response_criteria(_record(t, x), np.array([1.0, 1.0]))["half_time_s"]
    slow = response_criteria(_record(t, x), np.array([1.0, 1e4]))["half_time_s"]
    assert fast == pytest.approx(math.log(2.0) / 5.0, abs=2e-3)
    assert slow == pytest.approx(math.log(2.0) / 0.5, abs=2e-3)


def test_the_report_ranks_fewer_unhalved_episodes_before_faster_ones():
    from controllers.compare.report import _favours

    def agg(cost, viol, half, not_halved, over, hq):
        return {"cost_ratio_to_lqr": {"mean": cost}, "spec_violations": viol,
                "half_time_s": {"mean": half}, "not_halved": not_halved,
                "overshoot": {"mean": over},
                "hq_share": None if hq is None else {"mean": hq, "min": hq}}

    results = {"scenarios": {"s": {"controllers": {
        "gms": agg(1.01, 0, 5.0, 0, 0.2, 0.6),
        "frozen-8": agg(1.02, None, 1.0, 2, 0.1, 0.9),  # faster where it halves, not always
        "frozen-4-nearest": agg(1.03, 1, 6.0, 0, 0.3, None),  # a loop the band does not cover
        "ppo": agg(1.00, 0, 0.1, 0, 0.0, 1.0),  # not a scheduled design: not ranked
    }}}}
    row = _favours(results, ["s"])[-1]
    assert row == "| s | gms | gms | gms | frozen-8 | frozen-8 |"  # the larger share first


def test_a_share_is_never_printed_above_its_mean():
    """Five episodes at 0.955 sum to a mean one bit below it; the report prints both alike."""
    from controllers.compare.report import _share

    shares = [0.955] * 5
    mean = float(np.mean(shares))
    assert _share({"mean": mean, "min": min(shares)}) == "95.5 % (95.5 %)"
    assert _share(None) == "-"


def test_the_interference_of_a_violation_is_recorded_and_counted():
    from controllers.compare.metrics import (
        SpecOutcome,
        aggregate,
        episode_metrics,
        episode_problem,
    )
    from controllers.compare.report import _viol_cell

    t = np.linspace(0.0, 1.0, 11)
    rec = _record(t, np.zeros((t.size, 2)))
    found = {0: SpecOutcome(0.5, 0.6, True), 1: SpecOutcome(0.5, 0.1, False),
             2: SpecOutcome(0.1, 0.6, None)}
    per = {s: episode_metrics(rec, lambda r, s=s: found[s]) for s in found}
    assert [per[s]["spec_interference"] for s in found] == [True, False, None]
    assert [per[s]["spec_leakage"] for s in found] == [0.6, 0.1, 0.6]
    assert all(episode_problem(m) is None for m in per.values())
    agg = aggregate(per, None)
    assert agg["spec_violations"] == 2 and agg["spec_interference"] == 1
    assert _viol_cell(agg) == "2/3 (1 interference)"
    assert _viol_cell({**agg, "spec_interference": 0}) == "2/3"
    no_check = aggregate({0: episode_metrics(rec)}, None)
    assert no_check["spec_violations"] is None and no_check["spec_interference"] is None
