"""Reinforcement learning on the hypergym environments with stable-baselines3.

* :class:`NativeVecEnv`: an SB3 ``VecEnv`` over the native vector env (bit for bit a
  ``DummyVecEnv`` of scalar envs, faster); :func:`make_vec_env` makes one.
* The statistics of the evaluation protocol: IQM and stratified-bootstrap intervals,
  divergence handling, learning-curve bands, their figure and the results table.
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
from controllers.rl.vec_env import NativeVecEnv, make_vec_env

__all__ = [
    "CONDITIONS",
    "BootstrapCI",
    "CostRatioSummary",
    "CurveBand",
    "NativeVecEnv",
    "TableRow",
    "aggregate_cost_ratio",
    "iqm",
    "learning_curve_band",
    "make_vec_env",
    "markdown_table",
    "plot_learning_curves",
    "stratified_bootstrap_ci",
    "stratified_resample_indices",
]
