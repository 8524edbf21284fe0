"""Reinforcement-learning protocol: the statistics of its evaluation.

IQM and stratified-bootstrap intervals, divergence handling, learning-curve bands, their figure
and the results table.
"""

from controllers.rl.curves import CurveBand, learning_curve_band, plot_learning_curves
from controllers.rl.stats import (
    BootstrapCI,
    CostRatioSummary,
    aggregate_cost_ratio,
    iqm,
    stratified_bootstrap_ci,
    stratified_resample_indices,
)
from controllers.rl.table import CONDITIONS, TableRow, markdown_table

__all__ = [
    "CONDITIONS",
    "BootstrapCI",
    "CostRatioSummary",
    "CurveBand",
    "TableRow",
    "aggregate_cost_ratio",
    "iqm",
    "learning_curve_band",
    "markdown_table",
    "plot_learning_curves",
    "stratified_bootstrap_ci",
    "stratified_resample_indices",
]
