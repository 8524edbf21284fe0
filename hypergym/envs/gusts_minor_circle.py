"""Dryden gusts, all six channels, along a minor-circle episode for a batch of environments.

The scheme is that of :mod:`hypergym.envs.gusts`, with the flight condition of a
:class:`~hypergym.trajectories.MinorCircleProfile`:

* Interval ``j`` of ``m = round(update_interval / dt)`` control steps (default
  :data:`~hypergym.envs.gusts.UPDATE_INTERVAL`, 10 s) uses the nominal airspeed at its midpoint,
  ``V = v_c s(t)`` (the profile's exact speed program,
  :meth:`~hypergym.trajectories.MinorCircleProfile.s_of_t`, equal to ``profile.speed`` on the
  grid), clipped to the end of the profile, and the profile's constant altitude (33 km by
  default). The wingspan of the rotary filters is ``profile.vehicle.reference_span``.
* Each interval's forming filters (:func:`hypergym.turbulence.forming_state_space`, the input
  scaled by ``sqrt(pi)`` for unit-intensity noise) are discretised exactly with
  :func:`hypergym.turbulence.van_loan`, independent group by independent group; the state is
  drawn from the stationary distribution at reset and kept across interval changes, as
  :meth:`~hypergym.turbulence.DrydenGenerator.set_flight_condition` does. Fed the generator's
  noise, the output equals the generator's (tests).

All eight filter states are kept, in the generator's order (groups ``u``; ``v, r``; ``w, q``;
``p``), and :meth:`~hypergym.envs.gusts.BatchedGusts.value` returns all six channels
``[u, v, w, p, q, r]`` (m/s, rad/s, :data:`CHANNELS`): the tables built here are
:class:`~hypergym.envs.gusts.GustTables` for the existing
:class:`~hypergym.envs.gusts.BatchedGusts`, which is generic in the number of states and
channels (``reset(index, rng, noise)``, ``value(k)`` of shape ``(N, 6)``, ``step(k, rng, noise)``).
Feed them to :class:`~hypergym.models.minor_circle_parts.LTVParts`' ``E`` as they are: its sign
convention (the air-relative perturbation) is the Dryden field with all six signs flipped, which
has the same distribution.

Speed changes. In the frozen-field Dryden model every filter state is a spatial quantity (the
translational states are time-scale invariant and the rotary ones are spatial gradients seen
through a lag of fixed length ``4b / pi``, ``3b / pi``), so the stationary covariance of the
eight states does not depend on ``V`` (checked to 1e-15 in the tests): at constant altitude the
process stays exactly stationary across the updates and only its correlation time ``L / V``
jumps. The minor-circle program accelerates fast: at ``eps = 1e-3`` the speed grows by a factor
7 in 56 s, 41 % per 10 s interval (3.5 % per interval at ``eps = 1e-4``), so within an interval
the bandwidth is off by up to about +-20 % there; pass a shorter ``update_interval`` (1 s: 3.5 %)
for fast programs.

Intensity. MIL-F-8785C gives zero intensity for "light" and "moderate" turbulence above
65,000 ft (its probability-of-exceedance chart, :data:`hypergym.turbulence.POE_SIGMA_FPS`); at
33 km (108,000 ft, above the chart's top, where its 80,000 ft value is held) only "severe" is
non-zero: ``sigma_u = sigma_v = sigma_w = 5.1 ft/s = 1.55 m/s``, with ``L_u = 2 L_v = 2 L_w =
1750 ft``; for the generic vehicle (``b = 25 m``) the rotary rms values are ``p`` 0.027,
``q`` 0.019, ``r`` 0.023 rad/s. "light" and "moderate" tables are valid and give zero gusts.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from hypergym import turbulence
from hypergym.envs.gusts import (
    UPDATE_INTERVAL,
    GustTables,
    discretise_groups,
    reached_states,
)
from hypergym.trajectories.minor_circle import MinorCircleProfile

__all__ = ["CHANNELS", "minor_circle_gust_tables", "noise_groups"]

FloatArray = NDArray[np.float64]

CHANNELS = turbulence.CHANNELS
"""Channels of :meth:`BatchedGusts.value` for these tables: u, v, w (m/s), p, q, r (rad/s)."""


def noise_groups(A: FloatArray, B: FloatArray) -> tuple[NDArray[np.intp], ...]:
    """States reached by each noise channel of ``x' = A x + B n`` (one group per channel).

    Raises
    ------
    RuntimeError
        If two channels reach a common state (the groups would not be independent) or a
        state is reached by none.
    """
    out = [np.flatnonzero(reached_states(A, B[:, j])) for j in range(B.shape[1])]
    kept = np.concatenate(out)
    if len(kept) != A.shape[0] or len(np.unique(kept)) != len(kept):
        raise RuntimeError("the Dryden noise channels do not drive disjoint groups covering "
                           "every filter state")
    return tuple(out)


@lru_cache(maxsize=16)
def minor_circle_gust_tables(profile: MinorCircleProfile, t: tuple[float, float, int],
                             severity: str = "severe", span: float | None = None,
                             update_interval: float = UPDATE_INTERVAL) -> GustTables:
    """Per-interval Dryden discretisations of all six channels along a minor circle (cached).

    Parameters
    ----------
    profile : MinorCircleProfile
        Nominal: speed program and constant altitude.
    t : tuple
        ``(t0, dt, n_steps)``: episode start (s), control step (s), number of steps.
    severity : {"light", "moderate", "severe"}
        Turbulence severity (only "severe" is non-zero above 65,000 ft; module notes).
    span : float, optional
        Wingspan (m) of the rotary filters; default ``profile.vehicle.reference_span``.
    update_interval : float
        Time between flight-condition updates (s).

    Returns
    -------
    GustTables
        For :class:`~hypergym.envs.gusts.BatchedGusts`: 8 states, ``C_T`` of shape
        ``(n_intervals, 8, 6)`` to ``[u, v, w, p, q, r]``.

    Raises
    ------
    ValueError
        For a non-positive ``dt``, ``n_steps`` or ``update_interval``, or an unknown severity.
    """
    t0, dt, n_steps = t
    if not (dt > 0 and n_steps >= 1 and update_interval > 0):
        raise ValueError(f"need dt > 0, n_steps >= 1 and update_interval > 0 (got {dt}, "
                         f"{n_steps}, {update_interval})")
    b = float(profile.vehicle.reference_span if span is None else span)
    h = float(profile.altitude)
    sigma = turbulence.intensities(h, severity)  # type: ignore[arg-type]
    lengths = turbulence.scale_lengths(h)
    m = max(1, round(update_interval / dt))
    n_int = -(-int(n_steps) // m)
    mids = np.minimum(t0 + dt * (np.arange(n_int) * m + 0.5 * m), profile.t[-1])
    V = profile.circular_speed * profile.s_of_t(mids)
    unit = turbulence.forming_state_space(float(V[0]), b, (1.0, 1.0, 1.0), lengths)
    groups = noise_groups(np.asarray(unit.A, dtype=float), np.asarray(unit.B, dtype=float))
    kept = np.concatenate(groups)
    n = kept.size
    Ad_T, F_T = np.zeros((n_int, n, n)), np.zeros((n_int, n, n))
    C_T, P0 = np.empty((n_int, n, len(CHANNELS))), np.zeros((n, n))
    for j in range(n_int):
        sys = turbulence.forming_state_space(float(V[j]), b, sigma, lengths)
        A = np.asarray(sys.A, dtype=float)
        B = np.asarray(sys.B, dtype=float) * np.sqrt(np.pi)  # unit-intensity noise
        C_T[j] = np.asarray(sys.C, dtype=float)[:, kept].T
        discretise_groups(A, B, groups, dt, Ad_T[j], F_T[j], P0 if j == 0 else None)
    return GustTables(steps_per_interval=m, groups=groups, Ad_T=Ad_T, F_T=F_T, C_T=C_T,
                      P0_T=P0.T.copy())
