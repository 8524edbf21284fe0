"""Dryden gusts along a profile for a batch of environments at different points of it.

:class:`hypergym.turbulence.DrydenGenerator` shares one flight condition among its
realisations. The sub-environments of a vector env drift apart in time after autoresets, so
the gusts here hold one discretisation per *update interval* of the profile and let every
environment use the one of its own time:

* The flight condition ``(V, h)`` is updated every :data:`UPDATE_INTERVAL` (10 s) of flight:
  interval ``j`` (steps ``[j m, (j + 1) m)`` with ``m = round(10 s / dt)``) uses the nominal
  airspeed and altitude at its midpoint. Over 10 s the Shuttle's speed changes by a few per cent
  at most, and the intensity table of MIL-F-8785C is a chart reading; finer updates would buy
  nothing.
* Each interval's forming filters come from :func:`hypergym.turbulence.forming_state_space`
  (the generator's realisation, driven by unit-intensity noise after scaling its input by
  ``sqrt(pi)``) and are discretised exactly with :func:`hypergym.turbulence.van_loan`, group by
  independent group; the state is drawn from the stationary distribution of the first interval
  at reset and is kept across interval changes, exactly as
  :meth:`DrydenGenerator.set_flight_condition` does. Fed the generator's noise, the output
  equals the generator's (``tests/test_envs_core.py``).

Only the longitudinal channels ``u, w, q`` are simulated (4 of the 8 filter states): this is a
pitch-plane model, and the lateral channels ``v, p, r`` would act on sideslip and roll, which it
does not have.

Note that above 65,000 ft MIL-F-8785C gives zero intensity for "light" and "moderate"
turbulence (its probability-of-exceedance chart, :data:`hypergym.turbulence.POE_SIGMA_FPS`);
the Shuttle entry flies above 76,000 ft, so only "severe" (about 1.6-1.9 m/s rms) is non-zero
on it.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray
from scipy import linalg

from hypergym import turbulence
from hypergym.envs.noise import NormalStream
from hypergym.trajectories import EntryProfile

__all__ = ["CHANNELS", "UPDATE_INTERVAL", "BatchedGusts", "GustTables", "discretise_groups",
           "gust_tables", "reached_states"]

FloatArray = NDArray[np.float64]

UPDATE_INTERVAL = 10.0
"""Interval between updates of the turbulence flight condition (s)."""
CHANNELS = ("u", "w", "q")
"""Channels returned by :meth:`BatchedGusts.value`: u, w (m/s), q (rad/s)."""
_OUT = [turbulence.CHANNELS.index(c) for c in CHANNELS]
_NO_INDEX = np.empty(0, dtype=np.intp)


@dataclass(frozen=True, eq=False)
class GustTables:
    """Per-interval discretisations of the longitudinal Dryden filters along an episode grid.

    Only the filter states that drive ``u``, ``w`` and ``q`` are kept (the ``u`` filter and the
    ``w`` filter with its rotary ``q`` lag: 4 of the 8 states, 2 of the 4 noise channels).

    Attributes
    ----------
    steps_per_interval : int
        Control steps per condition update.
    groups : tuple of ndarray
        Indices, into the 8 states of :func:`hypergym.turbulence.forming_state_space`, of the
        independent groups kept (one noise channel each), concatenated in the state order here.
    Ad_T, F_T : ndarray, shape (n_intervals, 4, 4)
        Transposed transition matrix and noise factor of each interval.
    C_T : ndarray, shape (n_intervals, 4, 3)
        Transposed output matrix to ``u, w, q``.
    P0_T : ndarray, shape (4, 4)
        Transposed factor of the stationary covariance of the first interval.
    """

    steps_per_interval: int
    groups: tuple[NDArray[np.intp], ...]
    Ad_T: FloatArray
    F_T: FloatArray
    C_T: FloatArray
    P0_T: FloatArray

    @property
    def n_states(self) -> int:
        """Filter states kept."""
        return int(self.Ad_T.shape[1])


def _factor(Q: FloatArray) -> FloatArray:
    """Return ``F`` with ``F F^T = Q`` (Cholesky, or an eigen-factor if semi-definite)."""
    Q = 0.5 * (Q + Q.T)
    try:
        return np.asarray(np.linalg.cholesky(Q), dtype=float)
    except np.linalg.LinAlgError:
        lam, U = np.linalg.eigh(Q)
        return np.asarray(U * np.sqrt(np.clip(lam, 0.0, None)), dtype=float)


def reached_states(A: FloatArray, b: FloatArray) -> NDArray[np.bool_]:
    """Mask of the states of ``x' = A x + b n`` that the noise ``n`` reaches (a graph closure)."""
    reach = b != 0
    while True:
        grown = reach | ((np.abs(A) @ reach) != 0)
        if np.array_equal(grown, reach):
            return reach
        reach = grown


def _groups(A: FloatArray, B: FloatArray, C: FloatArray) -> tuple[NDArray[np.intp], ...]:
    """States driven by each noise channel that reaches ``u``, ``w`` or ``q``."""
    out = []
    for j in range(B.shape[1]):
        reach = reached_states(A, B[:, j])
        if np.any(C[_OUT][:, reach] != 0):
            out.append(np.flatnonzero(reach))
    kept = np.concatenate(out)
    if np.any(C[_OUT][:, np.setdiff1d(np.arange(A.shape[0]), kept)] != 0):
        raise RuntimeError("the longitudinal gust outputs depend on an unexpected filter state")
    return tuple(out)


def discretise_groups(A: FloatArray, B: FloatArray, groups: tuple[NDArray[np.intp], ...],
                      dt: float, Ad_T: FloatArray, F_T: FloatArray,
                      P0: FloatArray | None = None) -> None:
    """Discretise the forming filters ``x' = A x + B n`` group by independent group, in place.

    Group ``g``'s block of ``Ad_T`` and ``F_T`` (the kept states in group order) receives the
    transposed Van Loan transition and noise factor over ``dt``; with ``P0`` also the
    transposed factor of its stationary covariance.
    """
    i0 = 0
    for g in groups:
        sl = slice(i0, i0 + g.size)
        A_g, B_g = A[np.ix_(g, g)], B[g]
        Ad, Qd = turbulence.van_loan(A_g, B_g, dt)
        Ad_T[sl, sl], F_T[sl, sl] = Ad.T, _factor(Qd).T
        if P0 is not None:
            P0[sl, sl] = _factor(linalg.solve_continuous_lyapunov(A_g, -B_g @ B_g.T))
        i0 += g.size


@lru_cache(maxsize=16)
def gust_tables(profile: EntryProfile, t: tuple[float, float, int], severity: str,
                span: float) -> GustTables:
    """Build the per-interval Dryden discretisations (cached).

    Each independent group of filter states is discretised on its own with
    :func:`hypergym.turbulence.van_loan`, as :class:`~hypergym.turbulence.DrydenGenerator`
    does, so the matrices are the generator's (``tests/test_envs_core.py``).

    Parameters
    ----------
    profile : EntryProfile
        Nominal (airspeed and altitude).
    t : tuple
        ``(t0, dt, n_steps)``: episode start (s), control step (s), number of steps.
    severity : {"light", "moderate", "severe"}
        Turbulence severity.
    span : float
        Wingspan (m) of the rotary filters.
    """
    t0, dt, n_steps = t
    m = max(1, round(UPDATE_INTERVAL / dt))
    n_int = -(-n_steps // m)
    mids = np.minimum(t0 + dt * (np.arange(n_int) * m + 0.5 * m), profile.t[-1])
    V = profile.interpolate("velocity", t=mids)
    h = profile.interpolate("altitude", t=mids)
    groups: tuple[NDArray[np.intp], ...] = ()
    Ad_T = F_T = C_T = P0 = np.empty(0)
    for j in range(n_int):
        sys = turbulence.forming_state_space(
            float(V[j]), span, turbulence.intensities(float(h[j]), severity),  # type: ignore[arg-type]
            turbulence.scale_lengths(float(h[j])))
        A = np.asarray(sys.A, dtype=float)
        B = np.asarray(sys.B, dtype=float) * np.sqrt(np.pi)  # unit-intensity noise
        C = np.asarray(sys.C, dtype=float)
        if j == 0:  # the structure, from a unit-intensity realisation (sigma may be zero)
            unit = turbulence.forming_state_space(float(V[j]), span, (1.0, 1.0, 1.0),
                                                  turbulence.scale_lengths(float(h[j])))
            groups = _groups(np.asarray(unit.A), np.asarray(unit.B), np.asarray(unit.C))
            n = sum(g.size for g in groups)
            Ad_T, F_T = np.zeros((n_int, n, n)), np.zeros((n_int, n, n))
            C_T, P0 = np.empty((n_int, n, len(CHANNELS))), np.zeros((n, n))
        kept = np.concatenate(groups)
        C_T[j] = C[_OUT][:, kept].T
        discretise_groups(A, B, groups, dt, Ad_T[j], F_T[j], P0 if j == 0 else None)
    return GustTables(steps_per_interval=m, groups=groups, Ad_T=Ad_T, F_T=F_T, C_T=C_T,
                      P0_T=P0.T.copy())


class BatchedGusts:
    """Dryden gusts of ``n_envs`` environments, each at its own step of the episode grid.

    Parameters
    ----------
    tables : GustTables
        Discretisations along the grid (:func:`gust_tables`).
    n_envs : int
        Number of environments.
    rowwise : bool
        Compute every environment's products on its own, in an order that depends neither on
        ``n_envs`` nor on whether the environments share an update interval (``np.einsum``'s
        loops instead of BLAS, whose ``gemv`` for one row and ``gemm`` for many round
        differently): a batch of ``N`` then reproduces ``N`` batches of one bit for bit, at
        some cost in speed for large ``N``. Default False (BLAS).
    """

    def __init__(self, tables: GustTables, n_envs: int, *, rowwise: bool = False) -> None:
        self.tables = tables
        self.n_envs = int(n_envs)
        self.rowwise = bool(rowwise)
        self._x = np.zeros((self.n_envs, tables.n_states))
        self.noise = NormalStream((self.n_envs, tables.n_states))

    def reset(self, index: NDArray[np.intp] | slice, rng: np.random.Generator,
              noise: FloatArray | None = None) -> None:
        """Draw the filter states of environments ``index`` from the stationary distribution.

        ``noise`` (standard normal, ``(len(index), n_states)``) replaces the draw from ``rng``.
        """
        n = len(range(self.n_envs)[index]) if isinstance(index, slice) else len(index)
        z = rng.standard_normal((n, self.tables.n_states)) if noise is None else noise
        P0_T = self.tables.P0_T
        self._x[index] = np.einsum("ni,ij->nj", z, P0_T) if self.rowwise else z @ P0_T

    def _intervals(self, k: int | NDArray[np.intp]) -> tuple[int | None, NDArray[np.intp]]:
        last = self.tables.Ad_T.shape[0] - 1
        if isinstance(k, int):
            return min(k // self.tables.steps_per_interval, last), _NO_INDEX
        j = np.minimum(k // self.tables.steps_per_interval, last)
        j0 = int(j[0])
        return (j0 if bool(np.all(j == j0)) else None), j

    def value(self, k: int | NDArray[np.intp]) -> FloatArray:
        """Current gusts ``(N, 3)``: u, w (m/s), q (rad/s) of environments at steps ``k``.

        ``k`` is one step index per environment, or an ``int`` shared by all.
        """
        j0, j = self._intervals(k)
        if j0 is not None:
            C = self.tables.C_T[j0]
            return np.einsum("ni,ij->nj", self._x, C) if self.rowwise else self._x @ C
        return np.einsum("ni,nij->nj", self._x, self.tables.C_T[j])

    def step(self, k: int | NDArray[np.intp], rng: np.random.Generator,
             noise: FloatArray | None = None) -> None:
        """Advance every environment by one control step from its step ``k``.

        The driving noise comes from ``rng`` through :attr:`noise` (drawn in blocks; clear it
        when the environment is reset); ``noise`` (standard normal, ``(n_envs, n_states)``)
        replaces it.
        """
        z = self.noise.next(rng) if noise is None else noise
        j0, j = self._intervals(k)
        tab = self.tables
        if j0 is None:
            self._x = (np.einsum("ni,nij->nj", self._x, tab.Ad_T[j])
                       + np.einsum("ni,nij->nj", z, tab.F_T[j]))
        elif self.rowwise:
            self._x = (np.einsum("ni,ij->nj", self._x, tab.Ad_T[j0])
                       + np.einsum("ni,ij->nj", z, tab.F_T[j0]))
        else:
            self._x = self._x @ tab.Ad_T[j0] + z @ tab.F_T[j0]
