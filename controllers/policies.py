"""Controllers that act in the re-entry pitch environment, all behind :class:`Controller`.

* :class:`ScheduledFeedback`: a gain law ``K(t)`` of :mod:`controllers.design.pitch`
  (GMS-scheduled or frozen-scheduled), ``delta_e = -K(t) [d_alpha, d_q]``.
* :class:`TVLQR`: the finite-horizon time-varying LQR on the environment's own exact
  discrete model and weights (:func:`controllers.design.discrete_tvlqr`), the optimum of the
  environment's cost on its linear model, recomputed at every reset (so it knows the episode's
  randomised parameters: an oracle lower bound).
* :class:`ZeroControl`: the open loop.

Observations are the environment's (``d_alpha`` in deg, ``d_q`` in deg/s first); actions are
the normalised elevon command, clipped to ``[-1, 1]``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from controllers.design.lqr import TVLQRSolution, discrete_tvlqr
from controllers.design.pitch import GainSchedule

__all__ = ["TVLQR", "ScheduledFeedback", "ZeroControl", "state_from_obs"]

_DEG = math.pi / 180.0


def state_from_obs(obs: NDArray[Any]) -> NDArray[np.float64]:
    """``[d_alpha (rad), d_q (rad/s)]`` from an observation (deg, deg/s first)."""
    return np.asarray(obs[..., :2], dtype=np.float64) * _DEG


def _action(delta_e: float, delta_max: float) -> NDArray[np.float32]:
    return np.array([min(max(delta_e / delta_max, -1.0), 1.0)], dtype=np.float32)


class ScheduledFeedback:
    """State feedback with scheduled gains ``K(t)``.

    Parameters
    ----------
    schedule : GainSchedule
        Gain law along the nominal (time in s of the environment's profile).
    delta_max : float
        Elevon deflection of a unit action (rad).
    """

    def __init__(self, schedule: GainSchedule, delta_max: float, resolution: float = 0.01,
                 name: str | None = None) -> None:
        self.schedule = schedule
        self.delta_max = float(delta_max)
        self.name = name or schedule.name
        # the law sampled once on a fine grid and interpolated linearly: the gains vary on
        # the profile's time scale (tens of seconds even at 100x compression), so 10 ms
        # sampling changes them by less than 1e-6 relative
        t = schedule.model.t
        n = max(2, int(np.ceil((t[-1] - t[0]) / resolution)) + 1)
        self._t0, self._h = float(t[0]), float((t[-1] - t[0]) / (n - 1))
        self._K = np.asarray(schedule(np.linspace(t[0], t[-1], n)), dtype=np.float64)

    def reset(self, profile: Any = None, seed: int | None = None) -> None:
        """Nothing to reset: the law is static."""

    def gains(self, t: float) -> NDArray[np.float64]:
        """Gains ``[k_alpha, k_q]`` at time ``t`` (s), linearly interpolated."""
        s = min(max((t - self._t0) / self._h, 0.0), self._K.shape[0] - 1.000001)
        i = int(s)
        f = s - i
        return np.asarray((1.0 - f) * self._K[i] + f * self._K[i + 1])

    def act(self, obs: NDArray[Any], t: float) -> NDArray[np.float32]:
        """Normalised elevon command at observation ``obs`` and time ``t`` (s)."""
        K = self.gains(t)
        return _action(-(float(K[0]) * float(obs[0]) + float(K[1]) * float(obs[1])) * _DEG,
                       self.delta_max)


class TVLQR:
    """Finite-horizon time-varying LQR on an environment's discrete model.

    Parameters
    ----------
    env : gymnasium.Env
        A :class:`~hypergym.envs.reentry_pitch.ReentryPitchEnv` (possibly wrapped); its
        ``transitions()``, ``config.Q``, ``config.R``, ``config.dt`` and ``config.t0`` are used.
    """

    name = "tv-lqr"

    def __init__(self, env: Any) -> None:
        self.env = env.unwrapped
        self.solution: TVLQRSolution | None = None

    def reset(self, profile: Any = None, seed: int | None = None) -> None:
        """Recompute the gains for the environment's current episode (call after its reset)."""
        cfg = self.env.config
        Phi, Gamma = self.env.transitions()
        # the environment charges x_{k+1}, k = 0..N-1: terminal weight Q dt, and x_0 is fixed
        self.solution = discrete_tvlqr(Phi, Gamma[:, :, :1], cfg.Q, cfg.R, cfg.dt,
                                       Q_f=cfg.Q * cfg.dt, t0=cfg.t0)

    def act(self, obs: NDArray[Any], t: float) -> NDArray[np.float32]:
        """Normalised elevon command at observation ``obs`` and time ``t`` (s)."""
        if self.solution is None:
            raise RuntimeError("call reset() after the environment's reset before act()")
        K = self.solution.gain_at(t)[0]
        return _action(-(float(K[0]) * float(obs[0]) + float(K[1]) * float(obs[1])) * _DEG,
                       self.env.config.delta_e_max)


class ZeroControl:
    """The open loop: zero elevon."""

    name = "open-loop"

    def reset(self, profile: Any = None, seed: int | None = None) -> None:
        """Nothing to reset."""

    def act(self, obs: NDArray[Any], t: float) -> NDArray[np.float32]:
        """Zero elevon command."""
        return np.zeros(1, dtype=np.float32)
