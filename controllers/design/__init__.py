"""Compensator designs: time-varying LQR, frozen gain scheduling, GMS-scheduled."""

from controllers.design.lqr import TVLQRSolution, continuous_tvlqr, discrete_tvlqr

__all__ = ["TVLQRSolution", "continuous_tvlqr", "discrete_tvlqr"]
