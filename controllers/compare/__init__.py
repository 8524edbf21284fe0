"""The controller comparison behind ``hypergym compare``."""

from controllers.compare.metrics import EpisodeRecord, aggregate, episode_metrics
from controllers.compare.report import write_report
from controllers.compare.runner import fly_episode, run_comparison
from controllers.compare.scenarios import CONTROLLERS, DEFAULT_SPEC, Scenario, scenarios

__all__ = [
    "CONTROLLERS",
    "DEFAULT_SPEC",
    "EpisodeRecord",
    "Scenario",
    "aggregate",
    "episode_metrics",
    "fly_episode",
    "run_comparison",
    "scenarios",
    "write_report",
]
