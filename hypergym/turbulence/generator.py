"""Dryden turbulence at a flight condition and its batched, exact-in-distribution sampler.

:class:`DrydenTurbulence` holds the flight condition (airspeed in m/s, altitude and wingspan
in m), the severity and the time step (s); :class:`DrydenGenerator` samples its forming
filters with the exact discrete equivalent of the continuous system, so its outputs
``[u, v, w, p, q, r]`` (m/s, rad/s; :data:`CHANNELS`) have the continuous model's variance
and correlations for any time step.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import control
import numpy as np
from numpy.typing import NDArray

from hypergym.turbulence._validation import _positive
from hypergym.turbulence.altitude import Severity, _altitude, _severity, intensities, scale_lengths
from hypergym.turbulence.discretise import discretise_group
from hypergym.turbulence.filters import (
    _GROUPS,
    N_STATES,
    _realization,
    forming_filters,
    forming_state_space,
)

__all__ = ["CHANNELS", "DrydenGenerator", "DrydenTurbulence"]

FloatArray = NDArray[np.float64]

CHANNELS = ("u", "v", "w", "p", "q", "r")
"""Output channels of :class:`DrydenGenerator`: u, v, w (m/s), p, q, r (rad/s)."""


# ----------------------------------------------------------------------------- parameters
@dataclass(frozen=True)
class DrydenTurbulence:
    """Parameters of a Dryden turbulence field at one flight condition.

    Parameters
    ----------
    V : float
        True airspeed (m/s), ``> 0``.
    h : float
        Altitude above ground (m), ``>= 0``.
    b : float
        Wingspan (m), ``> 0``; sets the rotary filters.
    severity : {"light", "moderate", "severe"}
        Turbulence severity (see :func:`intensities`).
    dt : float
        Sampling interval of the generator (s), ``> 0``.

    Raises
    ------
    ValueError
        If a value is out of range (the message names it).
    """

    V: float
    h: float
    b: float
    severity: Severity = "moderate"
    dt: float = 0.01

    def __post_init__(self) -> None:
        object.__setattr__(self, "V", _positive("airspeed V", self.V, "m/s"))
        object.__setattr__(self, "h", _altitude(self.h))
        object.__setattr__(self, "b", _positive("wingspan b", self.b, "m"))
        object.__setattr__(self, "dt", _positive("time step dt", self.dt, "s"))
        _severity(self.severity)

    @property
    def scale_lengths(self) -> tuple[float, float, float]:
        """``(L_u, L_v, L_w)`` at ``h`` (m)."""
        return scale_lengths(self.h)

    @property
    def intensities(self) -> tuple[float, float, float]:
        """``(sigma_u, sigma_v, sigma_w)`` at ``h`` (m/s)."""
        return intensities(self.h, self.severity)

    @property
    def filters(self) -> dict[str, control.TransferFunction]:
        """Forming filters ``H_u ... H_r`` at this condition (:func:`forming_filters`)."""
        return forming_filters(self.V, self.b, self.intensities, self.scale_lengths)

    @property
    def state_space(self) -> control.StateSpace:
        """All six filters as one system (:func:`forming_state_space`)."""
        return forming_state_space(self.V, self.b, self.intensities, self.scale_lengths)

    def with_condition(self, V: float, h: float) -> DrydenTurbulence:
        """Return a copy at another airspeed ``V`` (m/s) and altitude ``h`` (m)."""
        return dataclasses.replace(self, V=V, h=h)


# ------------------------------------------------------------------------------ generator
class DrydenGenerator:
    """Batched, exact-in-distribution sampler of Dryden turbulence.

    Simulates ``n_envs`` independent realisations of the forming filters of ``params``,
    sampled every ``params.dt`` with the exact discrete equivalent of the continuous system
    (:func:`van_loan`, one Cholesky factor per independent noise group). The state is drawn
    from the stationary distribution at :meth:`reset`, so every sample, the first included,
    has the continuous model's variance and correlations for any ``dt``. All randomness comes
    from the given :class:`numpy.random.Generator`: one seed gives bit-identical output.

    Parameters
    ----------
    params : DrydenTurbulence
        Flight condition, severity and time step.
    n_envs : int
        Number of independent realisations, ``>= 1``.
    rng : numpy.random.Generator
        Source of all random draws.

    Notes
    -----
    :meth:`set_flight_condition` changes ``V`` and ``h`` and rebuilds the discretisation while
    keeping the state. The translational filter states are kept in time-scale invariant
    coordinates (their stationary covariance does not depend on ``V / L``), so ``u, v, w``
    change only through ``sigma`` and stay stationary across the change; the rotary states are
    kept as unit-intensity rates and relax to the new statistics within their lag
    ``3b / (pi V)`` or ``4b / (pi V)``. One flight condition is shared by all ``n_envs``.
    """

    def __init__(self, params: DrydenTurbulence, n_envs: int, rng: np.random.Generator) -> None:
        if not isinstance(params, DrydenTurbulence):
            raise TypeError(f"params must be a DrydenTurbulence, got {type(params).__name__}")
        if isinstance(n_envs, bool) or int(n_envs) != n_envs or n_envs < 1:
            raise ValueError(f"n_envs must be a positive integer, got {n_envs!r}")
        self._n_envs = int(n_envs)
        self._rng = self._check_rng(rng)
        self._build(params)
        self._x = np.zeros((self._n_envs, N_STATES))
        self.reset()

    @staticmethod
    def _check_rng(rng: np.random.Generator) -> np.random.Generator:
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        return rng

    def _build(self, params: DrydenTurbulence) -> None:
        A, B, C = _realization(params.V, params.b, params.intensities, params.scale_lengths)
        B = B * np.sqrt(np.pi)  # unit-intensity noise in, intensity-pi noise into the filters
        A_d = np.zeros_like(A)
        F = np.zeros_like(A)
        P_factor = np.zeros_like(A)
        for g in _GROUPS:
            A_d[g, g], F[g, g], P_factor[g, g] = discretise_group(A[g, g], B[g], params.dt)
        self._params = params
        self._Ad_T = A_d.T.copy()
        self._F_T = F.T.copy()
        self._P_T = P_factor.T.copy()
        self._C_T = C.T.copy()

    @property
    def params(self) -> DrydenTurbulence:
        """Current parameters (flight condition, severity, time step)."""
        return self._params

    @property
    def n_envs(self) -> int:
        """Number of independent realisations."""
        return self._n_envs

    @property
    def state(self) -> FloatArray:
        """Copy of the filter state, shape ``(n_envs, 8)`` (unit-intensity coordinates)."""
        return self._x.copy()

    @property
    def value(self) -> FloatArray:
        """Current turbulence ``[u, v, w, p, q, r]``, shape ``(n_envs, 6)`` (m/s, rad/s)."""
        return self._x @ self._C_T

    def reset(
        self, rng: np.random.Generator | None = None, mask: NDArray[np.bool_] | None = None
    ) -> FloatArray:
        """Draw the state from the stationary distribution.

        Parameters
        ----------
        rng : numpy.random.Generator, optional
            New source of random draws; the current one is kept if omitted.
        mask : ndarray of bool, shape (n_envs,), optional
            Realisations to redraw (all if omitted); the others are untouched.

        Returns
        -------
        ndarray, shape (n_envs, 6)
            Turbulence ``[u, v, w, p, q, r]`` after the reset (m/s, rad/s).
        """
        if rng is not None:
            self._rng = self._check_rng(rng)
        if mask is None:
            self._x = self._rng.standard_normal((self._n_envs, N_STATES)) @ self._P_T
        else:
            sel = np.asarray(mask, dtype=bool)
            if sel.shape != (self._n_envs,):
                raise ValueError(f"mask must have shape ({self._n_envs},), got {sel.shape}")
            z = self._rng.standard_normal((int(sel.sum()), N_STATES))
            self._x[sel] = z @ self._P_T
        return self.value

    def step(self) -> FloatArray:
        """Advance every realisation by ``params.dt``.

        Returns
        -------
        ndarray, shape (n_envs, 6)
            Turbulence ``[u, v, w, p, q, r]`` at the new time (m/s, rad/s).
        """
        z = self._rng.standard_normal((self._n_envs, N_STATES))
        self._x = self._x @ self._Ad_T + z @ self._F_T
        return self.value

    def simulate(self, n_steps: int) -> FloatArray:
        """Advance ``n_steps`` steps and return every output.

        Parameters
        ----------
        n_steps : int
            Number of steps, ``>= 0``.

        Returns
        -------
        ndarray, shape (n_steps, n_envs, 6)
            Outputs of successive :meth:`step` calls (m/s, rad/s).
        """
        if int(n_steps) != n_steps or n_steps < 0:
            raise ValueError(f"n_steps must be a non-negative integer, got {n_steps!r}")
        out = np.empty((int(n_steps), self._n_envs, 6))
        for k in range(int(n_steps)):
            out[k] = self.step()
        return out

    def set_flight_condition(self, V: float, h: float) -> None:
        """Move to airspeed ``V`` (m/s) and altitude ``h`` (m), keeping the filter state.

        Recomputes the scale lengths, intensities and the exact discretisation. Raises
        :class:`ValueError` for a non-positive ``V`` or a negative ``h``.
        """
        self._build(self._params.with_condition(V, h))
