"""Learning curves over training seeds: a median with a bootstrap band, and their figure.

Each training seed is evaluated at its own checkpoints (env steps), giving a curve of the cost
ratio to the time-varying LQR. :func:`learning_curve_band` puts the curves on one grid of env
steps and summarises them per grid point; :func:`plot_learning_curves` draws one line and band
per algorithm.
"""

from __future__ import annotations

import io
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from controllers.files import atomic_write_bytes
from controllers.rl.stats import _CHUNK_ELEMENTS, _check_confidence, _check_count, _quantile

__all__ = ["CurveBand", "learning_curve_band", "plot_learning_curves"]

FloatArray = NDArray[np.float64]
Curves = Sequence[ArrayLike] | NDArray[Any]
"""One 1-D array per seed (a list, or the rows of a 2-D array)."""


@dataclass(frozen=True, eq=False)
class CurveBand:
    """Median over seeds of a learning curve and its pointwise bootstrap interval.

    Attributes
    ----------
    steps : ndarray, shape (n_grid,)
        Common grid of env steps.
    median : ndarray, shape (n_grid,)
        Median over seeds at each grid point (unit of the values, e.g. cost/TV-LQR).
    low, high : ndarray, shape (n_grid,)
        Pointwise percentile interval of the median, from resampling seeds.
    n_seeds, n_resamples : int
        Training seeds and bootstrap resamples.
    confidence : float
        Nominal pointwise coverage, in (0, 1).
    log_values : bool
        Whether interpolation, median and interval were computed on ``log10`` of the values.
    """

    steps: FloatArray
    median: FloatArray
    low: FloatArray
    high: FloatArray
    n_seeds: int
    n_resamples: int
    confidence: float
    log_values: bool


def _curves(steps: Curves, values: Curves, log_values: bool,
            cap: float | None) -> tuple[list[FloatArray], list[FloatArray]]:
    vals = [np.asarray(v, dtype=float) for v in values]
    if len(vals) < 2:
        raise ValueError(f"a band over seeds needs at least 2 curves, got {len(vals)}")
    if len(steps) == 0:
        raise ValueError("steps is empty")
    if np.ndim(steps[0]) == 0:
        steps_list = [np.asarray(steps, dtype=float)] * len(vals)
    else:
        steps_list = [np.asarray(s, dtype=float) for s in steps]
    if len(steps_list) != len(vals):
        raise ValueError(f"{len(steps_list)} step arrays for {len(vals)} value arrays")
    for k, (s, v) in enumerate(zip(steps_list, vals, strict=True)):
        if s.ndim != 1 or v.shape != s.shape or s.size < 2:
            raise ValueError(f"curve {k}: steps {s.shape} and values {v.shape} must be 1-D of "
                             "the same length >= 2")
        if not (np.isfinite(s).all() and (np.diff(s) > 0).all()):
            raise ValueError(f"curve {k}: steps must be finite and strictly increasing")
        if np.isnan(v).any():
            raise ValueError(f"curve {k}: values contain NaN at index "
                             f"{int(np.argmax(np.isnan(v)))}")
        if cap is not None:
            vals[k] = v = np.minimum(v, cap)
        if not np.isfinite(v).all():
            raise ValueError(f"curve {k}: values contain inf at index "
                             f"{int(np.argmax(~np.isfinite(v)))}; pass cap= to bound them")
        if log_values and (v <= 0).any():
            raise ValueError(f"curve {k}: log_values needs positive values, got "
                             f"{v[v <= 0][0]!r}")
    return steps_list, vals


def learning_curve_band(steps: Curves, values: Curves, *,
                        grid: ArrayLike | None = None, n_grid: int = 100,
                        log_values: bool = True, cap: float | None = None,
                        n_resamples: int = 2000, confidence: float = 0.95,
                        seed: int | np.random.Generator | None = 0) -> CurveBand:
    """Median learning curve over seeds with a pointwise bootstrap interval.

    Each seed's curve is interpolated linearly in env steps onto a common grid, in
    ``log10(value)`` by default: cost ratios span 1 to ~1e3 and improve roughly geometrically,
    so between two checkpoints the geometric interpolation does not let the larger value
    dominate. Then at every grid point the median over seeds is taken and the seeds are
    resampled with replacement (the same resampled seeds at every grid point, so a resample is
    a set of whole curves); the band is the percentile interval of the resampled medians. With
    ``log_values`` the median, bounds and interval are computed on ``log10`` and mapped back
    (for an even number of seeds the median is then the geometric mean of the middle two).

    Parameters
    ----------
    steps : array_like or sequence of array_like
        Env steps of the evaluations: one 1-D increasing array per seed, or one shared by all.
    values : sequence of array_like
        One 1-D array per seed, e.g. cost/TV-LQR at each of its evaluations.
    grid : array_like, optional
        Env steps to evaluate on; must lie inside every seed's range (no extrapolation).
        Default: ``n_grid`` evenly spaced points over the range all seeds cover.
    n_grid : int
        Grid points when ``grid`` is not given.
    log_values : bool
        Interpolate and summarise ``log10(values)`` (values must be positive).
    cap : float, optional
        Values above it (``inf`` of a diverged evaluation included) are set to it; without it
        non-finite values are refused. State the cap next to the figure.
    n_resamples, confidence, seed
        As in :func:`controllers.rl.stats.stratified_bootstrap_ci`.

    Returns
    -------
    CurveBand

    Raises
    ------
    ValueError
        For fewer than 2 curves, mismatched or non-increasing steps, NaN or (without ``cap``)
        infinite values, non-positive values with ``log_values``, seeds whose step ranges do not
        overlap, a grid outside them, or bad bootstrap settings.
    """
    steps_list, vals = _curves(steps, values, log_values, cap)
    n_resamples = _check_count(n_resamples, "n_resamples")
    confidence = _check_confidence(confidence)
    lo_step = max(float(s[0]) for s in steps_list)
    hi_step = min(float(s[-1]) for s in steps_list)
    if grid is None:
        if not lo_step < hi_step:
            raise ValueError(f"the seeds' step ranges do not overlap (latest start {lo_step:g}, "
                             f"earliest end {hi_step:g})")
        g = np.linspace(lo_step, hi_step, _check_count(n_grid, "n_grid", 2))
    else:
        g = np.array(grid, dtype=float)  # a copy: it is made read-only below
        if g.ndim != 1 or g.size == 0 or not (np.diff(g) > 0).all():
            raise ValueError(f"grid must be 1-D and strictly increasing, got shape {g.shape}")
        if g[0] < lo_step or g[-1] > hi_step:
            raise ValueError(f"grid [{g[0]:g}, {g[-1]:g}] leaves the range every seed covers "
                             f"[{lo_step:g}, {hi_step:g}]")
    tf = np.log10 if log_values else np.asarray
    Y = np.stack([np.interp(g, s, tf(v)) for s, v in zip(steps_list, vals, strict=True)])
    n_seeds = Y.shape[0]
    rng = np.random.default_rng(seed)
    meds = np.empty((n_resamples, g.size))
    chunk = max(1, _CHUNK_ELEMENTS // Y.size)
    for start in range(0, n_resamples, chunk):
        stop = min(start + chunk, n_resamples)
        idx = rng.integers(0, n_seeds, size=(stop - start, n_seeds))
        meds[start:stop] = np.median(Y[idx], axis=1)
    alpha = 1.0 - confidence
    out = [np.median(Y, axis=0), _quantile(meds, alpha / 2), _quantile(meds, 1 - alpha / 2)]
    if log_values:
        out = [10.0**a for a in out]
    for a in (g, *out):
        a.setflags(write=False)
    return CurveBand(steps=g, median=out[0], low=out[1], high=out[2], n_seeds=n_seeds,
                     n_resamples=n_resamples, confidence=confidence, log_values=log_values)


def plot_learning_curves(curves: Mapping[str, CurveBand], path: str | os.PathLike[str], *,
                         title: str | None = None, ylabel: str = "cost / TV-LQR",
                         dpi: int = 120) -> Path:
    """Write a PNG of one median line and shaded band per algorithm.

    The y axis (``ylabel``, dimensionless) is logarithmic with a dashed line at 1, the
    TV-LQR optimum; the x axis is env steps. The figure is drawn with matplotlib's Agg canvas
    (no pyplot state) and written atomically: to a temporary file in the destination folder,
    flushed to disk, then moved over ``path`` with ``os.replace``, so a reader never sees a
    partial file and a failure leaves the previous file and no temporary behind.

    Parameters
    ----------
    curves : mapping of str to CurveBand
        Algorithm name -> its band (:func:`learning_curve_band`), plotted in this order.
    path : str or path-like
        Destination PNG; its folder must exist.
    title : str, optional
        Figure title.
    ylabel : str
        Label of the y axis.
    dpi : int
        Resolution (dots per inch).

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    ValueError
        If ``curves`` is empty or a band has a non-positive value (the axis is logarithmic).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    if not curves:
        raise ValueError("curves is empty: nothing to plot")
    for name, band in curves.items():
        if not (np.min(band.low) > 0 and np.min(band.median) > 0):
            raise ValueError(f"curve {name!r} has non-positive values; the y axis is log")
    out = Path(path)
    fig = Figure(figsize=(7.0, 4.5))
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    for name, band in curves.items():
        (line,) = ax.plot(band.steps, band.median, lw=1.8,
                          label=f"{name} (median of {band.n_seeds} seeds)")
        ax.fill_between(band.steps, band.low, band.high, color=line.get_color(), alpha=0.25,
                        lw=0)
    ax.axhline(1.0, color="k", ls="--", lw=1.0, label="TV-LQR (optimum)")
    ax.set_yscale("log")
    ax.set_xlabel("environment steps")
    ax.set_ylabel(ylabel)
    confs = sorted({b.confidence for b in curves.values()})
    ax.set_title(title if title is not None else
                 "shaded: pointwise " + "/".join(f"{100 * c:g} %" for c in confs)
                 + " bootstrap CI of the median over seeds")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    if not out.parent.is_dir():
        raise FileNotFoundError(f"the folder of {out} does not exist")
    atomic_write_bytes(out, buf.getvalue())
    return out
