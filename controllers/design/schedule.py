"""The one gain-schedule result type of the designs: ``u = -K(t) x`` for m inputs, n states.

Every design of :mod:`controllers.design` (re-entry pitch, m = 1 and n = 2; minor-circle loops,
m = 1 or 2 and n = 4; GMS- or frozen-scheduled) returns a :class:`GainSchedule`, and one
controller, :class:`controllers.policies.ScheduledFeedback`, flies any of them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import CubicSpline, interp1d

from controllers.gms.clock import FloatArray

__all__ = [
    "FROZEN_INTERPOLATIONS",
    "INTERPOLATIONS",
    "GainSchedule",
    "Interpolation",
    "check_interpolation",
]

Interpolation = Literal["spline", "linear", "nearest", "cubic"]
INTERPOLATIONS: tuple[str, ...] = ("spline", "linear", "nearest", "cubic")
FROZEN_INTERPOLATIONS: tuple[str, ...] = ("linear", "nearest", "cubic")
"""The rules between frozen design points (``"spline"`` is for a fine design grid)."""


def check_interpolation(interpolation: str, n_points: int,
                        allowed: tuple[str, ...] = INTERPOLATIONS) -> None:
    """Refuse an unknown interpolation, or too few points for a cubic one.

    Parameters
    ----------
    interpolation : str
        The requested rule.
    n_points : int
        Number of design points it interpolates.
    allowed : tuple of str
        The rules the design offers.

    Raises
    ------
    ValueError
        Naming the bad value.
    """
    if interpolation not in allowed:
        raise ValueError(f"interpolation={interpolation!r}: use one of {allowed}")
    if interpolation == "cubic" and 1 < n_points < 4:  # scipy's interp1d: 4 points at least
        raise ValueError(f"cubic interpolation needs n_points >= 4, got {n_points}")


@dataclass(frozen=True, eq=False)
class GainSchedule:
    r"""A state-feedback gain law ``u = -K(t) x`` along a nominal profile.

    Parameters
    ----------
    name : str
        Design name for reports (``"gms-order1"``, ``"frozen-8-linear"``, ...).
    t : ndarray, shape (n_t,)
        Times (s) of :attr:`K`: the design grid, or the frozen design points.
    K : ndarray, shape (n_t, m, n)
        Gains there, in SI: input unit (rad, N) per state unit (rad, rad/s, m/s).
    interpolation : {"spline", "linear", "nearest", "cubic"}
        Between the times of :attr:`t`: a cubic spline through a fine design grid
        (``"spline"``), or ``scipy.interpolate.interp1d`` of that kind between frozen points.
        Gains are held at the end values outside ``t``. Unused when :attr:`law` is given.
    warnings : tuple of str
        Where the design is not valid.
    assumptions : tuple of str
        What the design assumes.
    info : dict
        Design data for reports (specification, order, frozen points, validity, ...).
    model : object, optional
        The plant the gains were designed on (a :class:`hypergym.models.pitch.PitchModel`, a
        minor-circle LTV model).
    design : object, optional
        Design data a specification check needs
        (:func:`controllers.design.spec_deviation.spec_deviation`).
    law : callable, optional
        The design's closed-form law ``law(t) -> (..., m, n)``, when it has one (the GMS pitch
        design); :attr:`K` then holds its samples on :attr:`t`.
    span : (float, float), optional
        Interval (s) of the profile the schedule covers; default ``(t[0], t[-1])``.
    """

    name: str
    t: FloatArray
    K: FloatArray
    interpolation: Interpolation = "spline"
    warnings: tuple[str, ...] = ()
    assumptions: tuple[str, ...] = ()
    info: dict[str, Any] = field(default_factory=dict)
    model: Any = field(default=None, repr=False)
    design: Any = field(default=None, repr=False)
    law: Callable[[ArrayLike], FloatArray] | None = field(default=None, repr=False)
    span: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        if self.t.ndim != 1 or self.t.size < 1 or not np.all(np.isfinite(self.t)):
            raise ValueError(f"t must be a 1-D array of finite times, got {self.t!r}")
        if self.t.size > 1 and not np.all(np.diff(self.t) > 0):
            raise ValueError(f"t must be strictly increasing, got {self.t!r}")
        if self.K.ndim != 3 or self.K.shape[0] != self.t.shape[0]:
            raise ValueError(f"K must have shape (n_t, m, n) with n_t = {self.t.shape[0]}, "
                             f"got {self.K.shape}")
        if not np.all(np.isfinite(self.K)):
            i = int(np.argwhere(~np.isfinite(self.K))[0][0])
            raise ValueError(f"K is not finite at t = {float(self.t[i])!r} s (row {i})")
        check_interpolation(self.interpolation, self.t.size)

    @property
    def shape(self) -> tuple[int, int]:
        """``(m, n)``: inputs and states."""
        return int(self.K.shape[1]), int(self.K.shape[2])

    @property
    def interval(self) -> tuple[float, float]:
        """Interval (s) of the profile the schedule covers (:attr:`span`)."""
        if self.span is not None:
            return self.span
        return float(self.t[0]), float(self.t[-1])

    @cached_property
    def _interpolant(self) -> Any:
        if self.t.size == 1:
            return None
        if self.interpolation == "spline":
            return CubicSpline(self.t, self.K, axis=0)
        return interp1d(self.t, self.K, axis=0, kind=self.interpolation, bounds_error=False,
                        fill_value=(self.K[0], self.K[-1]), assume_sorted=True)

    def __call__(self, t: ArrayLike) -> FloatArray:
        """Gains ``K(t)`` of shape ``t.shape + (m, n)`` at times ``t`` (s), held outside."""
        tt = np.asarray(t, dtype=float)
        if self.law is not None:
            return np.asarray(self.law(tt), dtype=float)
        if self._interpolant is None:
            return np.broadcast_to(self.K[0], (*tt.shape, *self.K.shape[1:])).copy()
        if self.interpolation == "spline":  # a spline extrapolates: hold it at the ends
            tt = np.clip(tt, self.t[0], self.t[-1])
        return np.asarray(self._interpolant(tt), dtype=float)
