"""Reinforcement learning on the hypergym environments with stable-baselines3.

* :class:`NativeVecEnv`: an SB3 ``VecEnv`` over the native vector env (bit for bit a
  ``DummyVecEnv`` of scalar envs, faster); :func:`make_vec_env` makes one.
* The benchmark protocol: task families (:func:`family`, training windows, fixed
  normalisation), zero-offset policies, :func:`train_run`, full-episode :func:`evaluate`
  against the TV-LQR, and the resumable sweep (:mod:`controllers.rl.protocol`).
* The statistics of the evaluation protocol: IQM and stratified-bootstrap intervals,
  divergence handling, learning-curve bands, their figure and the results table.
"""

from controllers.rl.actor import NumpyActor
from controllers.rl.curves import CurveBand, learning_curve_band, plot_learning_curves
from controllers.rl.evaluate import EVAL_SEEDS, Evaluation, evaluate
from controllers.rl.stats import (
    BootstrapCI,
    CostRatioSummary,
    aggregate_cost_ratio,
    iqm,
    stratified_bootstrap_ci,
    stratified_resample_indices,
)
from controllers.rl.table import CONDITIONS, TableRow, markdown_table
from controllers.rl.tasks import FAMILIES, Family, Normalizer, family
from controllers.rl.train import train_run, training_env
from controllers.rl.vec_env import NativeVecEnv, make_vec_env
from controllers.rl.zero_offset import (
    ZeroOffsetPPOPolicy,
    ZeroOffsetSACPolicy,
    ZeroOffsetTD3Policy,
)

__all__ = [
    "CONDITIONS",
    "EVAL_SEEDS",
    "FAMILIES",
    "BootstrapCI",
    "CostRatioSummary",
    "CurveBand",
    "Evaluation",
    "Family",
    "NativeVecEnv",
    "Normalizer",
    "NumpyActor",
    "TableRow",
    "ZeroOffsetPPOPolicy",
    "ZeroOffsetSACPolicy",
    "ZeroOffsetTD3Policy",
    "aggregate_cost_ratio",
    "evaluate",
    "family",
    "iqm",
    "learning_curve_band",
    "make_vec_env",
    "markdown_table",
    "plot_learning_curves",
    "stratified_bootstrap_ci",
    "stratified_resample_indices",
    "train_run",
    "training_env",
]
