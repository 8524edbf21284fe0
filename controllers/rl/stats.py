"""Aggregate scores of an RL evaluation: interquartile mean and stratified bootstrap intervals.

Follows Agarwal et al. (2021), *Deep reinforcement learning at the edge of the statistical
precipice* (NeurIPS), as implemented in their ``rliable`` library, without depending on it:

- scores are a matrix ``(n_runs, n_tasks)``: runs are independent training seeds, tasks are
  evaluation scenarios (or conditions) every run is scored on;
- the aggregate is the interquartile mean (:func:`iqm`) over all ``n_runs * n_tasks`` scores;
- its uncertainty is a percentile interval of the *stratified* bootstrap: runs are resampled
  with replacement independently within each task, so every resample keeps ``n_runs`` scores
  of every task (:func:`stratified_bootstrap_ci`). Runs are the resampled unit because the
  question is what another set of training seeds would give on the same tasks (rliable's
  default, ``task_bootstrap=False``).

:func:`aggregate_cost_ratio` turns per-(seed, episode) cost ratios to the time-varying LQR,
some of them from diverged episodes, into one score per seed and its interval (conventions in
its notes).
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import scipy.stats
from numpy.typing import ArrayLike, NDArray

__all__ = ["BootstrapCI", "CostRatioSummary", "aggregate_cost_ratio", "iqm",
           "stratified_bootstrap_ci", "stratified_resample_indices"]

FloatArray = NDArray[np.float64]
Statistic = Callable[..., Any]
"""A reducer with numpy's ``axis`` convention (``np.mean``, ``np.median``, :func:`iqm`)."""

_CHUNK_ELEMENTS = 1 << 21
"""Resampled scores held at once (16 MiB of float64); resamples are drawn in chunks of this."""


def iqm(scores: ArrayLike, axis: int | tuple[int, ...] | None = None) -> Any:
    """Interquartile mean: the mean of the middle half of the scores, rliable's definition.

    Exactly ``scipy.stats.trim_mean(x, proportiontocut=0.25)`` on the ``n`` scores ``x`` being
    reduced (rliable's ``aggregate_iqm`` calls it with ``axis=None`` on the runs x tasks
    matrix): the ``k = floor(n / 4)`` smallest and the ``k`` largest scores are dropped and the
    remaining ``n - 2k`` are averaged with equal weights. No observation is weighted
    fractionally, so the mean is over exactly 50 % of the scores only when ``n`` is a multiple
    of 4: ``n = 10`` averages the middle 6, ``n = 5`` the middle 3 and ``n < 4`` all of them
    (the plain mean).

    Parameters
    ----------
    scores : array_like
        Scores (any unit; the IQM has the same unit). NaN is refused (a sort would place it
        last and the trim could silently drop it); ``+inf`` ranks largest, so it is trimmed
        unless it is in the middle half.
    axis : int, tuple of int or None
        Axes reduced together; None (default) reduces the flattened array, as rliable does.

    Returns
    -------
    float or ndarray
        The IQM: a float when every axis is reduced, else an array over the kept axes.

    Raises
    ------
    ValueError
        If ``scores`` is empty or contains NaN.

    Examples
    --------
    >>> import numpy as np
    >>> float(iqm(np.arange(1, 101)))  # mean of 26, ..., 75
    50.5
    >>> float(iqm([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 1000.0]))  # mean of 3, 4, 5, 6
    4.5
    """
    x = np.asarray(scores, dtype=float)
    if x.size == 0:
        raise ValueError(f"scores is empty (shape {x.shape})")
    if np.isnan(x).any():
        raise ValueError("scores contains NaN at index "
                         f"{tuple(int(i) for i in np.argwhere(np.isnan(x))[0])}")
    if axis is None:
        return float(scipy.stats.trim_mean(x, 0.25, axis=None))
    axes = tuple(a % x.ndim for a in ((axis,) if isinstance(axis, int) else axis))
    kept = [a for a in range(x.ndim) if a not in axes]
    moved = np.transpose(x, kept + list(axes)).reshape(*(x.shape[a] for a in kept), -1)
    out = scipy.stats.trim_mean(moved, 0.25, axis=-1)
    return float(out) if np.ndim(out) == 0 else out


@dataclass(frozen=True)
class BootstrapCI:
    """A point estimate and its bootstrap confidence interval.

    Attributes
    ----------
    point : float
        The statistic on the observed scores (unit of the scores).
    low, high : float
        Bounds of the interval (unit of the scores).
    n_runs, n_tasks : int
        Shape of the score matrix.
    n_resamples : int
        Bootstrap resamples.
    confidence : float
        Nominal coverage of the interval, in (0, 1).
    method : str
        How the interval was obtained, e.g. ``"stratified bootstrap, percentile"``.
    statistic : str
        Name of the statistic, e.g. ``"iqm"``.
    """

    point: float
    low: float
    high: float
    n_runs: int
    n_tasks: int
    n_resamples: int
    confidence: float
    method: str
    statistic: str


def _check_confidence(confidence: float) -> float:
    if isinstance(confidence, bool) or not isinstance(confidence, (int, float, np.floating)):
        raise ValueError(f"confidence must be a number in (0, 1), got {confidence!r}")
    if not 0.0 < float(confidence) < 1.0:
        raise ValueError(f"confidence must be in (0, 1), got {confidence!r}")
    return float(confidence)


def _check_count(value: int, name: str, minimum: int = 1) -> int:
    if isinstance(value, bool):
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    try:
        n = operator.index(value)
    except TypeError:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}") from None
    if n < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return n


def _check_scores(scores: ArrayLike, name: str = "scores") -> FloatArray:
    x = np.asarray(scores, dtype=float)
    if x.ndim != 2:
        raise ValueError(f"{name} must be 2-D (n_runs, n_tasks), got shape {x.shape}; "
                         "use x[:, None] for a single task")
    if x.size == 0:
        raise ValueError(f"{name} is empty (shape {x.shape})")
    for label, bad in (("NaN", np.isnan(x)), ("-inf", np.isneginf(x))):
        if bad.any():
            i, j = np.argwhere(bad)[0]
            raise ValueError(f"{name} contains {label} at (run, task) = ({i}, {j})")
    return x


def _quantile(values: ArrayLike, q: float, axis: int = 0) -> Any:
    """Linear-interpolation quantile (numpy's default, Hyndman-Fan type 7) safe with ``+inf``.

    ``np.quantile`` returns NaN when it interpolates next to an infinite value; here an
    interpolation towards ``+inf`` gives ``+inf`` and one that lands exactly on a finite order
    statistic gives that value.
    """
    s = np.sort(np.asarray(values, dtype=float), axis=axis)
    n = s.shape[axis]
    h = (n - 1) * q
    lo = math.floor(h)
    frac = h - lo
    a = np.take(s, lo, axis=axis)
    b = np.take(s, min(lo + 1, n - 1), axis=axis)
    with np.errstate(invalid="ignore"):
        return np.where((frac == 0) | (a == b), a, a + frac * (b - a))


def stratified_resample_indices(n_runs: int, n_tasks: int, n_resamples: int,
                                rng: np.random.Generator) -> NDArray[np.intp]:
    """Run indices of stratified bootstrap resamples.

    Returns
    -------
    ndarray of int, shape (n_resamples, n_runs, n_tasks)
        ``idx[b, :, t]`` are ``n_runs`` run indices drawn uniformly with replacement for task
        ``t`` of resample ``b``, independently across tasks and resamples; resample ``b`` of
        ``scores`` is ``scores[idx[b], np.arange(n_tasks)]``.
    """
    return rng.integers(0, n_runs, size=(n_resamples, n_runs, n_tasks)).astype(np.intp)


def stratified_bootstrap_ci(scores: ArrayLike, statistic: Statistic = iqm,
                            n_resamples: int = 2000, confidence: float = 0.95,
                            seed: int | np.random.Generator | None = 0,
                            method: Literal["percentile", "basic"] = "percentile",
                            vectorized: bool = True) -> BootstrapCI:
    """Confidence interval of an aggregate statistic by the stratified bootstrap over runs.

    Each resample draws, for every task independently, ``n_runs`` runs with replacement from
    that task's column (:func:`stratified_resample_indices`); the statistic of the resample
    matrix is one bootstrap replicate. The *percentile* interval (rliable's default, used in
    the paper for the IQM) is the ``(1 - confidence) / 2`` and ``(1 + confidence) / 2``
    quantiles of the replicates (linear interpolation, as ``np.percentile``); the *basic*
    interval reflects them about the point estimate, ``(2 p - q_hi, 2 p - q_lo)``.

    Parameters
    ----------
    scores : array_like, shape (n_runs, n_tasks)
        One score per training run and evaluation task (any unit). NaN and ``-inf`` are refused;
        ``+inf`` is allowed (e.g. the cost ratio of a failed run) and ranks largest.
    statistic : callable
        Aggregate of a score matrix. With ``vectorized`` (default) it is called as
        ``statistic(x, axis=(-2, -1))`` on ``x`` of shape ``(..., n_runs, n_tasks)`` and must
        reduce the two trailing axes: :func:`iqm`, ``np.mean`` and ``np.median`` do. Otherwise
        it is called as ``statistic(matrix)`` once per resample.
    n_resamples : int
        Bootstrap resamples (rliable uses 2000 to 50000); the Monte-Carlo error of a bound
        shrinks as ``1 / sqrt(n_resamples)``.
    confidence : float
        Nominal coverage, in (0, 1).
    seed : int, numpy Generator or None
        Seed of ``np.random.default_rng``; the same seed and scores give the same interval.
        None draws fresh entropy.
    method : {"percentile", "basic"}
        Interval construction.
    vectorized : bool
        Whether ``statistic`` takes the ``axis`` argument (see ``statistic``).

    Returns
    -------
    BootstrapCI
        Point estimate, bounds and the settings that produced them.

    Raises
    ------
    ValueError
        For scores not a non-empty 2-D array without NaN, fewer than 2 runs, ``n_resamples`` not
        a positive integer, ``confidence`` outside (0, 1) or an unknown ``method``.
    """
    x = _check_scores(scores)
    n_runs, n_tasks = x.shape
    if n_runs < 2:
        raise ValueError(f"a bootstrap over runs needs at least 2 runs, got n_runs = {n_runs}")
    n_resamples = _check_count(n_resamples, "n_resamples")
    confidence = _check_confidence(confidence)
    if method not in ("percentile", "basic"):
        raise ValueError(f"method must be 'percentile' or 'basic', got {method!r}")
    rng = np.random.default_rng(seed)

    def stat(m: FloatArray) -> Any:
        if vectorized:
            return np.asarray(statistic(m, axis=(-2, -1)), dtype=float)
        return np.array([statistic(r) for r in m.reshape(-1, n_runs, n_tasks)], dtype=float)

    point = float(stat(x[None])[0])
    reps = np.empty(n_resamples)
    chunk = max(1, _CHUNK_ELEMENTS // x.size)
    tasks = np.arange(n_tasks)
    for start in range(0, n_resamples, chunk):
        stop = min(start + chunk, n_resamples)
        idx = stratified_resample_indices(n_runs, n_tasks, stop - start, rng)
        reps[start:stop] = stat(x[idx, tasks])
    if np.isnan(reps).any():
        raise ValueError(f"the statistic {statistic!r} gave NaN on a resample")
    alpha = 1.0 - confidence
    q_lo, q_hi = float(_quantile(reps, alpha / 2)), float(_quantile(reps, 1.0 - alpha / 2))
    low, high = (q_lo, q_hi) if method == "percentile" else (2 * point - q_hi, 2 * point - q_lo)
    return BootstrapCI(point=point, low=low, high=high, n_runs=n_runs, n_tasks=n_tasks,
                       n_resamples=n_resamples, confidence=confidence,
                       method=f"stratified bootstrap, {method}",
                       statistic=getattr(statistic, "__name__", repr(statistic)))


@dataclass(frozen=True)
class CostRatioSummary:
    """Cost ratios to the time-varying LQR of one algorithm and condition, over seeds.

    Attributes
    ----------
    ci : BootstrapCI
        IQM over seeds of the per-seed scores and its interval (dimensionless, 1 = TV-LQR).
    per_seed : tuple of float
        Score of each training seed (``+inf`` for a seed without a defined median).
    n_seeds : int
        Training seeds.
    n_episodes : int
        Evaluation episodes over all seeds, diverged ones included.
    divergences : int
        Diverged episodes over all seeds.
    divergences_per_seed : tuple of int
        Diverged episodes of each seed.
    convention : str
        ``"completed"`` or ``"worst"`` (see :func:`aggregate_cost_ratio`).
    description : str
        One sentence stating the convention, for a table caption.
    """

    ci: BootstrapCI
    per_seed: tuple[float, ...]
    n_seeds: int
    n_episodes: int
    divergences: int
    divergences_per_seed: tuple[int, ...]
    convention: str
    description: str


_DESCRIPTIONS = {
    "completed": "per seed, the median cost/TV-LQR over the episodes it completed (+inf if "
                 "none), diverged episodes counted separately",
    "worst": "per seed, the median cost/TV-LQR over all its episodes, a diverged one ranking "
             "worst (+inf once half diverge)",
}
_IQM_OVER_SEEDS = "; IQM over seeds, {pct:g} % stratified-bootstrap percentile interval over seeds"


def aggregate_cost_ratio(cost_ratio: ArrayLike, diverged: ArrayLike, *,
                         convention: Literal["completed", "worst"] = "completed",
                         n_resamples: int = 2000, confidence: float = 0.95,
                         seed: int | np.random.Generator | None = 0) -> CostRatioSummary:
    """IQM over training seeds of the cost ratio to TV-LQR, with divergences counted apart.

    Parameters
    ----------
    cost_ratio : array_like, shape (n_seeds, n_episodes)
        Episode cost over the TV-LQR cost of the same episode (dimensionless). Entries of
        diverged episodes are ignored (they may be NaN or inf); the others must be finite and
        positive.
    diverged : array_like of bool, shape (n_seeds, n_episodes)
        Whether the episode terminated on a divergence limit.
    convention : {"completed", "worst"}
        How a seed's score treats its diverged episodes (notes).
    n_resamples, confidence, seed
        As in :func:`stratified_bootstrap_ci`.

    Returns
    -------
    CostRatioSummary

    Raises
    ------
    ValueError
        On mismatched shapes, a non-finite or non-positive ratio of a completed episode, an
        unknown convention, fewer than 2 seeds, or the bootstrap's own checks.

    Notes
    -----
    A diverged episode has no meaningful cost ratio (its cost stops accruing at termination,
    or is infinite), so it cannot be averaged in. Two conventions, both computing one score
    per training seed and then the IQM over seeds (one task, so the bootstrap resamples
    seeds, the independent unit; a seed's score already carries its episode-to-episode
    variation, so resampling seeds alone is the valid two-stage bootstrap):

    - ``"completed"`` (default): a seed's score is the median ratio over the episodes it
      completed, and the divergences are reported separately (``divergences``). A seed that
      completed nothing scores ``+inf``. This reads as "how well it controls when it does not
      diverge", and is optimistic when divergences cluster on hard episodes; report it with the
      divergence count.
    - ``"worst"``: a diverged episode counts as ``+inf``, worse than any completed one, and the
      seed's score is the median over all its episodes. Nothing is dropped, so it has no
      survivorship bias, and it stays finite while fewer than half a seed's episodes diverge.
      Use it as the sensitivity check of ``"completed"``.

    The per-seed reduction is the median rather than the mean because the ratios are heavy
    tailed (1 at the optimum, up to ~1e3 near divergence): one near-diverged episode would set
    a seed's mean, and the mean cannot rank a diverged episode without making it infinite. The
    IQM over seeds then discards the best and worst quarter of the seeds.
    """
    r = np.asarray(cost_ratio, dtype=float)
    d = np.asarray(diverged)
    if r.ndim != 2 or r.size == 0:
        raise ValueError(f"cost_ratio must be a non-empty 2-D array (n_seeds, n_episodes), "
                         f"got shape {r.shape}")
    if d.shape != r.shape:
        raise ValueError(f"diverged has shape {d.shape}, cost_ratio has shape {r.shape}")
    if d.dtype != np.bool_ and not np.isin(d, (0, 1)).all():
        raise ValueError(f"diverged must be boolean, got values {np.unique(d)[:5]}")
    d = d.astype(bool)
    if convention not in _DESCRIPTIONS:
        raise ValueError(f"convention must be 'completed' or 'worst', got {convention!r}")
    bad = ~d & ~(np.isfinite(r) & (r > 0))
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise ValueError(f"cost_ratio[{i}, {j}] = {float(r[i, j])!r} of a completed episode "
                         "is not a finite positive ratio")
    if convention == "worst":
        per_seed = np.median(np.where(d, np.inf, r), axis=1)
    else:  # the median of the completed ones; a seed that completed none scores +inf
        per_seed, some = np.full(r.shape[0], np.inf), ~d.all(axis=1)
        per_seed[some] = np.nanmedian(np.where(d, np.nan, r)[some], axis=1)
    ci = stratified_bootstrap_ci(per_seed[:, None], iqm, n_resamples=n_resamples,
                                 confidence=confidence, seed=seed)
    counts = d.sum(axis=1)
    return CostRatioSummary(
        ci=ci, per_seed=tuple(float(v) for v in per_seed), n_seeds=r.shape[0],
        n_episodes=r.size, divergences=int(counts.sum()),
        divergences_per_seed=tuple(int(c) for c in counts), convention=convention,
        description=(_DESCRIPTIONS[convention] + _IQM_OVER_SEEDS).format(pct=100 * confidence))
