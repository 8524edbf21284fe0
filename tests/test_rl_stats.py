"""Statistics of the RL evaluation protocol, checked against hand values and independent code.

Monte-Carlo tolerances: a q-quantile estimated from B bootstrap replicates has standard error
sqrt(q (1 - q) / B) / f(x_q), f the density of the replicates at the quantile; for a
near-normal bootstrap distribution of spread se, f(x_q) = phi(z_q) / se. Two independent
estimates differ by sqrt(2) times that. Tests allow 4 of those standard errors (a false failure
has probability ~6e-5; the seeds are fixed, so the outcome is reproducible).
"""

from __future__ import annotations

import doctest
import math
import os

import matplotlib.figure
import numpy as np
import pytest
import scipy.stats

import controllers.rl.stats
import controllers.rl.table
from controllers.rl import (
    CurveBand,
    TableRow,
    aggregate_cost_ratio,
    iqm,
    learning_curve_band,
    markdown_table,
    plot_learning_curves,
    stratified_bootstrap_ci,
    stratified_resample_indices,
)


def quantile_mc_se(q: float, n_resamples: int, spread: float) -> float:
    """Standard error of a bootstrap q-quantile of a near-normal distribution (module notes)."""
    z = scipy.stats.norm.ppf(q)
    return math.sqrt(q * (1 - q) / n_resamples) / scipy.stats.norm.pdf(z) * spread


# ---------------------------------------------------------------------------- iqm

def test_iqm_of_1_to_100_is_mean_of_26_to_75():
    assert iqm(np.arange(1, 101)) == 50.5 == np.mean(np.arange(26, 76))


def test_iqm_trims_floor_quarter_each_side_when_n_not_multiple_of_4():
    # n = 10: floor(2.5) = 2 dropped each side, the middle 6 (3..8) averaged with equal weight;
    # an IQM weighting the boundary observations by 0.5 would give (0.5*3 + 4+5+6+7 + 0.5*8)/5.
    x = [1, 2, 3, 4, 5, 6, 7, 8, 9, 100]
    assert iqm(x) == pytest.approx(5.5, abs=1e-15)
    assert iqm([1, 2, 1000]) == pytest.approx(1003 / 3)  # n < 4: nothing trimmed
    rng = np.random.default_rng(0)
    for n in (5, 6, 7, 9, 13, 101):
        x = rng.lognormal(size=n)
        assert iqm(x) == pytest.approx(scipy.stats.trim_mean(x, 0.25), rel=1e-14)


def test_iqm_flattens_runs_by_tasks_and_reduces_axes_together():
    rng = np.random.default_rng(1)
    x = rng.normal(size=(7, 5, 3))
    assert iqm(x[0]) == pytest.approx(scipy.stats.trim_mean(x[0].ravel(), 0.25))
    batch = iqm(x, axis=(-2, -1))
    assert batch.shape == (7,)
    np.testing.assert_allclose(batch, [scipy.stats.trim_mean(m.ravel(), 0.25) for m in x])
    np.testing.assert_allclose(iqm(x, axis=0), scipy.stats.trim_mean(x, 0.25, axis=0))


def test_iqm_trims_inf_and_refuses_nan_and_empty():
    assert iqm([1.0, 2.0, 3.0, np.inf]) == 2.5
    with pytest.raises(ValueError, match=r"NaN at index \(2,\)"):
        iqm([1.0, 2.0, np.nan, 4.0])
    with pytest.raises(ValueError, match=r"empty \(shape \(0,\)\)"):
        iqm([])


# ---------------------------------------------------------------------------- bootstrap

@pytest.mark.parametrize("statistic", [np.mean, iqm])
def test_one_task_percentile_interval_matches_scipy_bootstrap(statistic):
    x = np.random.default_rng(2).normal(3.0, 2.0, size=40)
    B = 20000
    ours = stratified_bootstrap_ci(x[:, None], statistic, n_resamples=B, seed=3)
    ref = scipy.stats.bootstrap((x,), lambda s, axis: statistic(s, axis=axis), n_resamples=B,
                                method="percentile", confidence_level=0.95, rng=4)
    se = ref.standard_error
    tol = 4 * math.sqrt(2) * quantile_mc_se(0.025, B, se)  # ~0.11 se
    assert ours.point == pytest.approx(statistic(x))
    assert ours.low == pytest.approx(ref.confidence_interval.low, abs=tol)
    assert ours.high == pytest.approx(ref.confidence_interval.high, abs=tol)
    assert (ours.n_runs, ours.n_tasks, ours.n_resamples) == (40, 1, B)
    assert ours.method == "stratified bootstrap, percentile"


def test_interval_is_the_quantiles_of_the_statistic_on_the_resample_indices():
    x = np.random.default_rng(5).normal(size=(6, 4))
    ci = stratified_bootstrap_ci(x, iqm, n_resamples=500, seed=11)
    idx = stratified_resample_indices(6, 4, 500, np.random.default_rng(11))
    reps = [scipy.stats.trim_mean(x[i, np.arange(4)].ravel(), 0.25) for i in idx]
    assert (ci.low, ci.high) == pytest.approx(tuple(np.quantile(reps, [0.025, 0.975])))
    basic = stratified_bootstrap_ci(x, iqm, n_resamples=500, seed=11, method="basic")
    assert (basic.low, basic.high) == pytest.approx((2 * ci.point - ci.high,
                                                     2 * ci.point - ci.low))


def test_resamples_keep_each_task_and_its_run_count():
    n_runs, n_tasks, B = 8, 2, 4000
    rng = np.random.default_rng(6)
    scores = np.column_stack([rng.uniform(0, 1, n_runs), 1e6 + rng.uniform(0, 1, n_runs)])
    idx = stratified_resample_indices(n_runs, n_tasks, B, np.random.default_rng(7))
    assert idx.shape == (B, n_runs, n_tasks)
    assert idx.min() == 0 and idx.max() == n_runs - 1
    res = scores[idx, np.arange(n_tasks)]
    for t in range(n_tasks):  # column t holds only task t's scores
        assert np.isin(res[:, :, t], scores[:, t]).all()
    # every resample has exactly n_runs scores of each scale (an unstratified bootstrap of the
    # flattened matrix would draw Binomial(16, 1/2) large ones)
    assert ((res > 1e5).sum(axis=(1, 2)) == n_runs).all()
    # tasks are resampled independently and each run index is uniform
    assert abs(np.corrcoef(idx[:, :, 0].ravel(), idx[:, :, 1].ravel())[0, 1]) < 4 / math.sqrt(
        B * n_runs)
    freq = np.bincount(idx.ravel(), minlength=n_runs) / idx.size
    np.testing.assert_allclose(freq, 1 / n_runs, atol=4 * math.sqrt(1 / n_runs / idx.size))


def test_stratified_interval_of_the_mean_has_the_within_task_width():
    # Two tasks of very different scales: resampling within tasks leaves only the within-task
    # spread, var = sum_t s_t^2 / (n T^2) (plug-in s_t, divisor n); pooling tasks would add
    # the between-task variance (1e6^2 here).
    n, B = 25, 20000
    rng = np.random.default_rng(8)
    scores = np.column_stack([rng.normal(0, 1, n), rng.normal(1e6, 5, n)])
    ci = stratified_bootstrap_ci(scores, np.mean, n_resamples=B, seed=9)
    se = math.sqrt(np.var(scores, axis=0).sum() / (n * 4))
    tol = 4 * quantile_mc_se(0.025, B, se) + 0.05 * se  # plus the CLT error at n = 25
    assert ci.point == pytest.approx(scores.mean())
    assert ci.high - ci.point == pytest.approx(1.959964 * se, abs=tol)
    assert ci.point - ci.low == pytest.approx(1.959964 * se, abs=tol)


def test_coverage_of_the_mean_is_nominal_up_to_the_known_small_sample_deficit():
    # The percentile interval of a mean of n normal scores per task behaves like a normal
    # interval with the plug-in (divisor n) spread, so its coverage is about
    # P(|T_df| < 1.96 sqrt((n - 1) / n)), df by Welch-Satterthwaite (0.939 here, not 0.95).
    # Over R independent repetitions the observed coverage has binomial spread
    # sqrt(p (1 - p) / R); allow 3 of them plus 0.01 for the normal approximation. An unstratified
    # bootstrap would cover ~100 % (its interval spans the between-task spread).
    n, R, B = 30, 800, 1000
    sds, means = np.array([1.0, 3.0]), np.array([0.0, 1000.0])
    rng = np.random.default_rng(10)
    hits = 0
    for r in range(R):
        scores = rng.normal(means, sds, size=(n, 2))
        ci = stratified_bootstrap_ci(scores, np.mean, n_resamples=B, seed=r)
        hits += ci.low <= means.mean() <= ci.high
    df = (sds**2).sum() ** 2 / ((sds**4).sum() / (n - 1))
    expected = 2 * scipy.stats.t.cdf(1.959964 * math.sqrt((n - 1) / n), df) - 1
    assert expected == pytest.approx(0.939, abs=0.002)
    tol = 3 * math.sqrt(expected * (1 - expected) / R) + 0.01
    assert hits / R == pytest.approx(expected, abs=tol)


def test_deterministic_for_a_seed():
    x = np.random.default_rng(12).lognormal(size=(9, 3))
    a = stratified_bootstrap_ci(x, seed=42)
    assert a == stratified_bootstrap_ci(x, seed=42)
    assert a == stratified_bootstrap_ci(x, seed=np.random.default_rng(42))
    assert a.low != stratified_bootstrap_ci(x, seed=43).low
    looped = stratified_bootstrap_ci(x, lambda m: scipy.stats.trim_mean(m, 0.25, axis=None),
                                     seed=42, vectorized=False)
    assert (looped.low, looped.high) == pytest.approx((a.low, a.high))


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"scores": np.empty((0, 3))}, r"scores is empty \(shape \(0, 3\)\)"),
    ({"scores": np.array([[1.0, 2.0], [3.0, np.nan]])}, r"NaN at \(run, task\) = \(1, 1\)"),
    ({"scores": np.arange(5.0)}, r"2-D \(n_runs, n_tasks\), got shape \(5,\)"),
    ({"scores": np.ones((1, 4))}, r"at least 2 runs, got n_runs = 1"),
    ({"confidence": 1.5}, r"confidence must be in \(0, 1\), got 1.5"),
    ({"confidence": 0.0}, r"confidence must be in \(0, 1\), got 0.0"),
    ({"confidence": "95%"}, r"confidence must be a number in \(0, 1\), got '95%'"),
    ({"n_resamples": 2000.0}, r"n_resamples must be an integer >= 1, got 2000.0"),
    ({"n_resamples": 0}, r"n_resamples must be an integer >= 1, got 0"),
    ({"n_resamples": True}, r"n_resamples must be an integer >= 1, got True"),
    ({"method": "bca"}, r"method must be 'percentile' or 'basic', got 'bca'"),
])
def test_bad_input_is_refused_by_name(kwargs, message):
    args = {"scores": np.arange(12.0).reshape(4, 3), **kwargs}
    with pytest.raises(ValueError, match=message):
        stratified_bootstrap_ci(**args)


# ---------------------------------------------------------------------------- divergences

def test_aggregate_cost_ratio_conventions_by_hand():
    nan = np.nan
    ratio = np.array([[1.1, 1.3, 1.2, nan, 9.0],
                      [2.0, 2.2, nan, nan, nan],
                      [1.0, 1.4, 1.2, 1.6, 1.8],
                      [nan, nan, nan, nan, nan]])
    diverged = np.isnan(ratio)
    s = aggregate_cost_ratio(ratio, diverged, n_resamples=200)
    # completed: medians of the completed episodes; seed 3 completed none
    assert s.per_seed == pytest.approx((1.25, 2.1, 1.4, math.inf))
    assert s.ci.point == pytest.approx((1.4 + 2.1) / 2)  # IQM of 4 = mean of the middle 2
    assert (s.n_seeds, s.n_episodes, s.divergences) == (4, 20, 9)
    assert s.divergences_per_seed == (1, 3, 0, 5)
    assert s.convention == "completed" and "completed" in s.description
    # a resample with 2 or more copies of seed 3 has an infinite IQM; that happens with
    # probability 1 - (3/4)^4 - 4 (1/4) (3/4)^3 = 0.26 > 2.5 %, so the upper bound is infinite
    assert s.ci.low < s.ci.point < s.ci.high == math.inf
    w = aggregate_cost_ratio(ratio, diverged, convention="worst", n_resamples=200)
    # worst: diverged = +inf in each median; seed 1 has 3 of 5 diverged
    assert w.per_seed == pytest.approx((1.3, math.inf, 1.4, math.inf))
    assert w.ci.point == math.inf  # half the seeds without a median


def test_aggregate_cost_ratio_refuses_bad_completed_entries():
    ratio = np.ones((3, 4))
    diverged = np.zeros((3, 4), dtype=bool)
    ratio[2, 1] = np.inf
    with pytest.raises(ValueError, match=r"cost_ratio\[2, 1\] = inf"):
        aggregate_cost_ratio(ratio, diverged)
    diverged[2, 1] = True
    assert aggregate_cost_ratio(ratio, diverged).divergences == 1
    with pytest.raises(ValueError, match="diverged has shape"):
        aggregate_cost_ratio(ratio, diverged[:, :2])
    with pytest.raises(ValueError, match="convention must be"):
        aggregate_cost_ratio(ratio, diverged, convention="mean")  # type: ignore[arg-type]


# ---------------------------------------------------------------------------- curves

def _log_linear(steps):
    return 10.0 ** (3.0 - 3.0 * np.asarray(steps) / 1e5)  # 1000 at 0, 1 at 1e5


def test_learning_curve_band_median_of_curves_on_different_grids():
    rng = np.random.default_rng(13)
    offsets = [-0.2, -0.1, 0.0, 0.1, 0.3]  # log10 factors; the median seed is the true curve
    steps, values = [], []
    for off in offsets:
        s = np.concatenate([[0.0], np.sort(rng.uniform(0, 1e5, rng.integers(5, 30))), [1e5]])
        steps.append(s)
        values.append(10.0**off * _log_linear(s))
    band = learning_curve_band(steps, values, n_grid=41, n_resamples=500)
    assert isinstance(band, CurveBand) and band.n_seeds == 5 and band.log_values
    np.testing.assert_allclose(band.steps, np.linspace(0, 1e5, 41))
    # log10 is linear in steps for every curve, so the log-space interpolation is exact
    np.testing.assert_allclose(band.median, _log_linear(band.steps), rtol=1e-12)
    assert (band.low <= band.median).all() and (band.median <= band.high).all()
    # the resampled medians stay among the seeds' values: within [-0.2, 0.3] in log10
    assert (band.low >= 10**-0.2 * band.median * (1 - 1e-12)).all()
    assert (band.high <= 10**0.3 * band.median * (1 + 1e-12)).all()
    assert (band.high > band.low).all()


def test_learning_curve_band_shared_grid_linear_values_and_identical_curves():
    steps = np.array([0.0, 1.0, 2.0, 4.0])
    values = np.array([[4.0, 3.0, 2.0, 1.0], [6.0, 5.0, 4.0, 3.0], [5.0, 4.0, 3.0, 2.0]])
    band = learning_curve_band(steps, values, grid=[0.0, 3.0], log_values=False)
    np.testing.assert_allclose(band.median, [5.0, 2.5])  # at step 3: 1.5, 3.5 and 2.5
    same = learning_curve_band(steps, [values[0]] * 4, grid=[1.0, 3.0])
    np.testing.assert_allclose(same.low, same.high)
    np.testing.assert_allclose(same.median, [3.0, 10 ** ((np.log10(2) + np.log10(1)) / 2)])


def test_learning_curve_band_refuses_extrapolation_and_uncapped_inf():
    s = [np.array([0.0, 10.0]), np.array([5.0, 20.0])]
    v = [np.array([3.0, 2.0]), np.array([3.0, np.inf])]
    with pytest.raises(ValueError, match=r"values contain inf at index 1; pass cap="):
        learning_curve_band(s, v)
    band = learning_curve_band(s, v, cap=1000.0, n_grid=3)
    np.testing.assert_allclose(band.steps, [5.0, 7.5, 10.0])
    with pytest.raises(ValueError, match=r"grid \[0, 10\] leaves the range"):
        learning_curve_band(s, v, cap=1000.0, grid=[0.0, 10.0])
    with pytest.raises(ValueError, match="do not overlap"):
        learning_curve_band([[0.0, 1.0], [2.0, 3.0]], [[1.0, 1.0], [1.0, 1.0]])
    with pytest.raises(ValueError, match="positive values"):
        learning_curve_band([0.0, 1.0], [[1.0, 0.0], [1.0, 1.0]])


# ---------------------------------------------------------------------------- figure

def _bands():
    steps = np.linspace(0, 1e5, 12)
    rng = np.random.default_rng(14)
    out = {}
    for name, scale in (("PPO", 1.0), ("SAC", 0.5)):
        vals = [10 ** (scale * rng.uniform(0.8, 1.2)) * _log_linear(steps) for _ in range(4)]
        out[name] = learning_curve_band(steps, vals, n_grid=30, n_resamples=200)
    return out


def test_plot_written_atomically_as_a_png(tmp_path):
    path = plot_learning_curves(_bands(), tmp_path / "curves.png")
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
    img = matplotlib.image.imread(path)
    assert img.shape[0] > 300 and img.shape[1] > 500
    assert os.listdir(tmp_path) == ["curves.png"]


def test_failed_plot_keeps_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    path = tmp_path / "curves.png"
    path.write_bytes(b"old")

    def broken(self, *args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", broken)
    with pytest.raises(RuntimeError, match="disk full"):
        plot_learning_curves(_bands(), path)
    assert path.read_bytes() == b"old"
    assert os.listdir(tmp_path) == ["curves.png"]
    with pytest.raises(ValueError, match="curves is empty"):
        plot_learning_curves({}, path)


# ---------------------------------------------------------------------------- table

def test_markdown_table_rows_inf_and_escaping():
    rows = [TableRow("reentry|pitch", "PPO", "clean", 1.00312, 1.001, 1.0061, 10, 200, 0),
            TableRow("minor-circle", "SAC", "disturbed", 3.2, 2.5, math.inf, 10, 200, 7)]
    lines = markdown_table(rows).splitlines()
    assert len(lines) == 4
    assert lines[2] == "| reentry\\|pitch | PPO | clean | 1.003 | 1.001 | 1.006 | 10 | 200 | 0 |"
    assert lines[3] == "| minor-circle | SAC | disturbed | 3.2 | 2.5 | ∞ | 10 | 200 | 7 |"
    with pytest.raises(ValueError, match="condition must be one of"):
        TableRow("f", "a", "noisy", 1.0, 1.0, 1.0, 1, 1, 0)
    with pytest.raises(ValueError, match=r"divergences = 5 outside \[0, n_episodes = 4\]"):
        TableRow("f", "a", "clean", 1.0, 1.0, 1.0, 1, 4, 5)


def test_table_row_from_summary():
    ratio = np.array([[1.0, 1.2], [1.1, 1.3], [1.4, 1.5]])
    s = aggregate_cost_ratio(ratio, np.zeros((3, 2), dtype=bool), n_resamples=100)
    row = TableRow.from_summary("reentry-pitch", "PPO", "clean", s)
    assert (row.iqm, row.n_seeds, row.n_episodes, row.divergences) == (s.ci.point, 3, 6, 0)


@pytest.mark.parametrize("module", [controllers.rl.stats, controllers.rl.table])
def test_docstring_examples(module):
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0
