"""Compensator designs: time-varying LQR, frozen gain scheduling, GMS-scheduled."""

from controllers.design.lqr import (
    TVLQRSolution,
    continuous_tvlqr,
    discrete_tvlqr,
    discrete_tvlqr_stack,
)
from controllers.design.schedule import GainSchedule

__all__ = ["GainSchedule", "TVLQRSolution", "continuous_tvlqr", "discrete_tvlqr",
           "discrete_tvlqr_stack"]
