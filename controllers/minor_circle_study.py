r"""Reproduction of the SBIR report's minor-circle findings (R 5.3-5.5, figs. 28-72).

The generic vehicle accelerates from ``s = 0.2`` to ``1.4`` on the circles ``r_bar = 1.0,
0.5, 0.1`` with ``s = a_0 + a_1 eps t*`` (:func:`hypergym.trajectories.minor_circle_profile`,
default ``a_1 = 0.1``: ``eps = 1e-4`` is the report's "2 g over about 500 s", ``eps = 1e-3``
ten times faster). Everything here is in airseconds ``t* = (2V/L) t``: the decoupled
longitudinal ``(u, alpha, q, theta)`` and lateral ``(beta, p, r, phi)`` blocks of
:meth:`~hypergym.models.MinorCircleLTV.in_airseconds`, cubic-splined over the profile grid, are
*the* LTV model ``x' = A(t*) x``; the numerical and the GMS solutions use the same spline.

Nominal. The quasi-steady trims (``nominal="quasi_steady"``) are the default: they are the
report's family (Drummond's steady models, coefficients functions of ``s`` only), so
``A(t*) = A(s(eps t*))`` has exactly the slowly varying form GMS assumes, the clocks against
``s`` are the same for both ``eps`` and changing ``eps`` changes only the slowness. The dynamic
nominal (which the 6-DoF model follows) makes ``A`` depend on ``eps`` as well, through the
thrust that the program's acceleration needs; :func:`turning_points` can be run on it to show
how much that moves the turning points.

Comparisons (:func:`mode_response`): an initial perturbation along the real (cosine-like) or
imaginary (sine-like) part of the Dutch-roll or short-period eigenvector at ``t* = 0``,
normalised to a unit ``beta`` or ``alpha``; the numerical solution (``solve_ivp`` DOP853,
``rtol = 1e-10``) against GMS-total and GMS-fast of the *vector* route
(:func:`controllers.gms.solve_linear` with ``A``; the mode's two clocks, whose amplitudes
``w_j^T x_0`` are the only nonzero ones). The window is ``[0, min(window, end of the
program, end of the mode's validity)]``. The scalar route on ``w_i`` is not used: started on
the Dutch-roll clock, the numerical solution of ``sum w_i y^(i) = 0`` picks up a
non-oscillatory part from the slow clocks (roll, spiral, phugoid) as large as the oscillation
at ``eps = 1e-3`` (about 12 % of it at ``1e-4``), and the first-order solution does not claim
those clocks (their slowness exceeds the solver's criterion from ``t* = 0``).

Units: states ``u`` (m/s), angles (rad), body rates (rad/s); time ``t*`` in airseconds,
clocks ``k`` in 1/airsecond (rad/airsecond for ``Im k``); real time ``t`` in s.

Also: accumulated phase ``int |Im k| dt*`` and decay ``-int Re k dt*`` of each mode over the
program (:func:`phase_decay`), turning points (:func:`turning_points`), and the spurious
damping of fixed-step RK4 (:func:`spurious_damping`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any, Literal, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp, trapezoid
from scipy.interpolate import CubicSpline

from controllers.gms import GMSLinearSolution, solve_linear
from hypergym.models import MinorCircleLTV, minor_circle_ltv
from hypergym.trajectories import MinorCircleProfile, minor_circle_profile

__all__ = [
    "DEFINITIONS",
    "EPSILONS",
    "MODES",
    "RADII",
    "WINDOW",
    "CircleModel",
    "MinorCircleStudy",
    "ModeResponse",
    "build_circle",
    "clock_solution",
    "mode_response",
    "phase_decay",
    "plot_study",
    "progress_identity",
    "rk4_fixed_step",
    "run_study",
    "spurious_damping",
    "summary",
    "summary_markdown",
    "turning_points",
    "zero_crossing_offsets",
    "zero_crossings",
]

FloatArray = NDArray[np.float64]
Block = Literal["long", "lat"]
T = TypeVar("T")

RADII: tuple[float, ...] = (1.0, 0.5, 0.1)
"""Normalised circle radii of R 5.3."""
EPSILONS: tuple[float, ...] = (1e-4, 1e-3)
"""Program slowness (with the default ``a_1 = 0.1``: 564 s and 56 s)."""
WINDOW = 12_000.0
"""Response window (airseconds): the whole ``eps = 1e-3`` program."""
MODES: dict[str, tuple[Block, int, str]] = {"dutch roll": ("lat", 0, "beta"),
                                            "short period": ("long", 1, "alpha")}
"""Mode -> (block, index of the output state in the block, its name)."""
DEFINITIONS: tuple[str, ...] = (
    "Model: decoupled 4x4 longitudinal (u, alpha, q, theta) and lateral (beta, p, r, phi) "
    "blocks per airsecond about the quasi-steady trims (s-dependent only), cubic-splined over "
    "the profile grid; numerical and GMS use the same A(t*).",
    "GMS: vector route, controllers.gms.solve_linear with A (reference eigenvector gauge); "
    "GMS-total = c_j(t) v_j(t) exp(int k_j) of the mode's two clocks; GMS-fast keeps "
    "c_j(t0), so its amplitude carries the gauge's growth of v_j and only its zero crossings "
    "are meaningful.",
    "Start: x0 = Re v (cosine-like) or Im v (sine-like), v the mode's eigenvector at t* = 0 "
    "scaled to unit beta / alpha; errors are max |GMS - DOP853| of beta / alpha over the max "
    "of the numerical one in the window [0, min(window, program end, mode validity)].",
    "Phase = int |Im k| dt*, decay = -int Re k dt* (nepers, the fast factor's log amplitude "
    "ratio), log-decrement per cycle = 2 pi decay / phase.",
    "Spurious damping: fixed-step RK4 at h = T0 / (steps per period) against DOP853; ratio of "
    "the modal amplitudes |w^T x| at the window's end.",
)
"""What the numbers of :func:`summary` mean (written into the reports)."""
_SYSTEM: dict[str, Literal["longitudinal", "lateral"]] = {"long": "longitudinal",
                                                          "lat": "lateral"}
_SLICE = {"long": slice(0, 4), "lat": slice(4, 8)}


@dataclass(frozen=True, eq=False)
class CircleModel:
    """The LTV blocks of one circle and program, per airsecond.

    Parameters
    ----------
    profile : MinorCircleProfile
        The trimmed nominal.
    ltv : MinorCircleLTV
        Its linearisation.
    """

    profile: MinorCircleProfile
    ltv: MinorCircleLTV

    @property
    def r_bar(self) -> float:
        """Normalised circle radius (-)."""
        return self.profile.r_bar

    @property
    def eps(self) -> float:
        """Program slowness (-)."""
        return self.profile.eps

    @property
    def t_star_end(self) -> float:
        """End of the program grid (airseconds)."""
        return float(self.profile.t_star[-1])

    @cached_property
    def _splines(self) -> dict[str, CubicSpline]:
        A = self.ltv.in_airseconds()[0]
        n = A.shape[0]
        return {b: CubicSpline(self.profile.t_star, A[:, sl, sl].reshape(n, 16), axis=0)
                for b, sl in _SLICE.items()}

    def matrices(self, block: Block, t_star: ArrayLike) -> FloatArray:
        """Block ``A(t*)`` (per airsecond) at ``t_star``, shape (N, 4, 4)."""
        return np.asarray(self._splines[block](np.asarray(t_star, dtype=float))).reshape(-1, 4, 4)

    def rhs(self, block: Block) -> Callable[[float, FloatArray], FloatArray]:
        """``f(t*, x) = A(t*) x`` for the integrators."""
        spline = self._splines[block]
        return lambda t, x: np.asarray(spline(t)).reshape(4, 4) @ x

    def s(self, t_star: Any) -> Any:
        """Speed ratio at ``t_star`` (airseconds)."""
        p = self.profile
        return p.a0 + p.a1 * p.eps * np.asarray(t_star, dtype=float)

    def seconds(self, t_star: Any) -> Any:
        """Real time (s) at ``t_star``: ``ln(s / a_0) / rate``."""
        return np.log(self.s(t_star) / self.profile.a0) / self.profile.rate


def build_circle(r_bar: float, eps: float, *, nominal: Literal["dynamic", "quasi_steady"] =
                 "quasi_steady", n_points: int = 121,
                 t_star_end: float | None = None) -> CircleModel:
    """Trim and linearise one circle (see the module notes for the nominal).

    Parameters
    ----------
    r_bar, eps : float
        Circle radius and program slowness (default ``a_1``).
    nominal : {"quasi_steady", "dynamic"}
        Trims of :func:`~hypergym.trajectories.minor_circle_profile`.
    n_points : int
        Profile grid points (uniform in airseconds); ``A`` is splined over them.
    t_star_end : float, optional
        Stop the program early (airseconds).

    Returns
    -------
    CircleModel
    """
    p = minor_circle_profile(r_bar, eps, n_points=n_points, t_star_end=t_star_end,
                             nominal=nominal)
    return CircleModel(p, minor_circle_ltv(p))


def clock_solution(model: CircleModel, block: Block, n: int = 2001) -> GMSLinearSolution:
    """GMS of a block over the whole program on an ``n``-point coefficient grid.

    Used for its clocks, labels and turning points (``x0`` is a dummy of ones; the grid
    resolves ``A(t*)``, not the oscillation).
    """
    t = np.linspace(0.0, model.t_star_end, n)
    return solve_linear(t, A=model.matrices(block, t), x0=np.ones(4), system=_SYSTEM[block])


def turning_points(model: CircleModel, n: int = 2001,
                   solutions: dict[str, GMSLinearSolution] | None = None) -> list[dict[str, Any]]:
    """Every turning point :func:`~controllers.gms.solve_linear` finds, both blocks.

    Parameters
    ----------
    model : CircleModel
        The circle.
    n : int
        Coefficient grid of :func:`clock_solution`.
    solutions : dict, optional
        Precomputed :func:`clock_solution` per block.

    Returns
    -------
    list of dict
        ``block`` ("long"/"lat"), ``kind``, ``modes``, ``t_star`` (airseconds), ``s`` (-),
        ``t_s`` (real seconds from the start of the program), by time within each block.
    """
    rows: list[dict[str, Any]] = []
    for block in ("long", "lat"):
        given = (solutions or {}).get(block)
        sol = given if given is not None else clock_solution(model, block, n)
        for tp in sol.turning_points:
            rows.append({"block": block, "kind": tp.kind, "modes": list(tp.modes),
                         "t_star": float(tp.time), "s": float(model.s(tp.time)),
                         "t_s": float(model.seconds(tp.time))})
    return rows


def _mode_clock(sol: GMSLinearSolution, mode: str) -> int:
    cols = [j for j, name in enumerate(sol.labels) if name == mode]
    if not cols:
        raise ValueError(f"no {mode!r} clock; labels are {sol.labels}")
    return max(cols, key=lambda j: float(sol.clocks[0, j].imag))


def phase_decay(model: CircleModel, mode: str, t_end: float | None = None,
                sol: GMSLinearSolution | None = None) -> dict[str, float]:
    """Accumulated phase and decay of a mode from its clock, ``t* = 0`` to ``t_end``.

    Parameters
    ----------
    model : CircleModel
        The circle.
    mode : str
        ``"dutch roll"`` or ``"short period"``.
    t_end : float, optional
        End (airseconds); default the program's end or the clock's first turning point.
    sol : GMSLinearSolution, optional
        A :func:`clock_solution` of the mode's block (computed if not given).

    Returns
    -------
    dict
        ``phase_rad`` = ``int |Im k| dt*``, ``cycles``, ``decay_nepers`` = ``-int Re k dt*``
        (the fast factor's amplitude ratio is ``exp(-decay)``), ``log_decrement`` = mean
        ``2 pi decay / phase`` per cycle, ``t_star_end``, ``s_end``, ``t_s_end``, and the
        clock's ``frequency``/``damping`` (rad and 1/airsecond) at both ends.
    """
    sol = sol if sol is not None else clock_solution(model, MODES[mode][0])
    j = _mode_clock(sol, mode)
    stop = min([tp.index for tp in sol.turning_points if j in tp.clocks] + [sol.t.size])
    end = sol.t[stop - 1] if t_end is None else min(float(t_end), float(sol.t[stop - 1]))
    t = np.append(sol.t[sol.t < end], end)
    k = np.interp(t, sol.t, sol.clocks[:, j].real) + 1j * np.interp(t, sol.t,
                                                                       sol.clocks[:, j].imag)
    phase = float(trapezoid(np.abs(k.imag), t))
    decay = float(-trapezoid(k.real, t))
    return {"t_star_end": float(end), "s_end": float(model.s(end)),
            "t_s_end": float(model.seconds(end)), "phase_rad": phase,
            "cycles": phase / (2 * np.pi), "decay_nepers": decay,
            "log_decrement": 2 * np.pi * decay / phase,
            "frequency_start": float(abs(k[0].imag)), "frequency_end": float(abs(k[-1].imag)),
            "damping_start": float(-k[0].real), "damping_end": float(-k[-1].real)}


def zero_crossings(t: FloatArray, y: FloatArray) -> FloatArray:
    """Zero crossings of ``y(t)`` (roots of its cubic spline), away from the ends."""
    roots = CubicSpline(t, y).roots(extrapolate=False)
    roots = np.asarray(roots[np.isfinite(roots)], dtype=float)
    margin = 1e-9 * (t[-1] - t[0])
    return np.unique(roots[(roots > t[0] + margin) & (roots < t[-1] - margin)])


def zero_crossing_offsets(ref: FloatArray, approx: FloatArray,
                          period: Callable[[FloatArray], FloatArray]) -> FloatArray:
    """Offset of the nearest ``approx`` crossing from each ``ref`` crossing, in local periods.

    ``period(t)`` gives the local period (same units as the crossings). A missing crossing
    counts as the distance to the nearest one found.
    """
    if ref.size == 0 or approx.size == 0:
        return np.full(ref.size, np.inf)
    near = np.abs(approx[None, :] - ref[:, None]).min(axis=1)
    return np.asarray(near / period(ref))


@dataclass(frozen=True, eq=False)
class ModeResponse:
    """One mode response: numerical against GMS (vector route), see :func:`mode_response`.

    Attributes
    ----------
    mode, ic : str
        Mode and initial condition (``"cosine"`` or ``"sine"``).
    r_bar, eps : float
        Circle and program.
    t_star : ndarray, shape (N,)
        Samples (airseconds) over the window.
    numerical, total, fast : ndarray, shape (N, 4)
        Block states: DOP853, GMS-total and GMS-fast of the mode.
    envelope : ndarray, shape (N,)
        GMS-total amplitude of the output state (``2 |c_j v_j,out exp(int k_j)|``).
    period : ndarray, shape (N,)
        Local period ``2 pi / |Im k_j|`` (airseconds).
    output : int
        Index of the compared state (``beta`` or ``alpha``).
    metrics : dict
        Numbers of the comparison (see :func:`mode_response`).
    warnings : tuple of str
        From the GMS solver.
    """

    mode: str
    ic: str
    r_bar: float
    eps: float
    t_star: FloatArray
    numerical: FloatArray
    total: FloatArray
    fast: FloatArray
    envelope: FloatArray
    period: FloatArray
    output: int
    metrics: dict[str, Any] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()


def mode_response(model: CircleModel, mode: str, *, ic: Literal["cosine", "sine"] = "cosine",
                  window: float = WINDOW, points_per_period: float = 40.0,
                  rtol: float = 1e-10) -> ModeResponse:
    """Numerical, GMS-total and GMS-fast responses of one mode (module notes).

    Parameters
    ----------
    model : CircleModel
        The circle.
    mode : {"dutch roll", "short period"}
        The mode excited: ``x0 = Re v`` (cosine) or ``Im v`` (sine), ``v`` its eigenvector at
        ``t* = 0`` scaled to a unit output state (``beta`` or ``alpha``, rad).
    ic : {"cosine", "sine"}
        Initial condition.
    window : float
        Longest window (airseconds); cut at the program's end and where the mode stops
        being valid (turning point, slowness, eigenvector gauge).
    points_per_period : float
        Samples per shortest period in the window (the GMS grid and the output).
    rtol : float
        DOP853 tolerance; ``atol`` is ``1e-3 rtol |v_i|`` per state.

    Returns
    -------
    ModeResponse
        ``metrics``: ``err_total``, ``err_fast`` (``max |approx - numerical|`` of the output
        over ``max |numerical|``), ``err_total_envelope`` (``max |error| / envelope``),
        ``err_total_states`` (the same as ``err_total`` for each state, on its own max),
        ``zc_offset_fast``, ``zc_offset_total`` (largest zero-crossing offset in local
        periods), ``crossings`` (numerical, fast, total), ``other_amplitude`` (largest
        ``|c_j|`` of the other clocks over the mode's), the window (``t_star_end``, ``s_end``,
        ``t_s_end``, ``cut_by``), ``envelope_end`` (over the start) and ``nfev``.
    """
    block, out, _ = MODES[mode]
    t_end = min(float(window), model.t_star_end)
    coarse = np.linspace(0.0, t_end, 201)
    w_max = float(np.abs(np.linalg.eigvals(model.matrices(block, coarse)).imag).max())
    n = int(np.ceil(t_end * w_max * points_per_period / (2 * np.pi))) + 1
    t = np.linspace(0.0, t_end, max(n, 11))
    A = model.matrices(block, t)
    lam0, V0 = np.linalg.eig(A[0])
    j0 = int(np.argmax(lam0.imag))
    v = V0[:, j0] / V0[out, j0]
    x0 = np.asarray(v.real if ic == "cosine" else v.imag, dtype=float)
    sol = solve_linear(t, A=A, x0=x0, system=_SYSTEM[block])
    j = _mode_clock(sol, mode)
    n_ok = int(sol.mode_valid(mode).sum())
    if n_ok < 11:
        raise ValueError(f"{mode} on r_bar={model.r_bar} is not valid from t*=0: {sol.warnings}")
    cut_by = "window" if t_end >= float(window) else "program end"
    if n_ok < t.size:
        cut_by = "validity"
    t = t[:n_ok]
    num = solve_ivp(model.rhs(block), (0.0, float(t[-1])), x0, method="DOP853", rtol=rtol,
                    atol=1e-3 * rtol * np.abs(v), t_eval=t)
    if num.status != 0:
        raise RuntimeError(f"reference integration failed: {num.message}")
    X = np.asarray(num.y.T)
    total = np.asarray(sol.mode(mode)[:n_ok])
    fast = np.asarray(sol.mode(mode, fast=True)[:n_ok])
    envelope = 2 * np.abs(sol.contributions[:n_ok, j, out])
    omega = np.abs(sol.clocks[:n_ok, j].imag)
    period = 2 * np.pi / omega
    y = X[:, out]
    scale = float(np.abs(y).max())
    err = np.abs(total[:, out] - y)

    def local_period(x: FloatArray) -> FloatArray:
        return np.asarray(np.interp(x, t, period))

    zc = [zero_crossings(t, a) for a in (y, fast[:, out], total[:, out])]
    others = [i for i, name in enumerate(sol.labels) if name != mode]
    amps = np.abs(sol.amplitudes)
    metrics: dict[str, Any] = {
        "err_total": float(err.max() / scale),
        "err_fast": float(np.abs(fast[:, out] - y).max() / scale),
        "err_total_envelope": float(np.max(err / envelope)),
        "err_total_states": [float(np.abs(total[:, i] - X[:, i]).max()
                                   / np.abs(X[:, i]).max()) for i in range(4)],
        "zc_offset_fast": float(np.max(zero_crossing_offsets(zc[0], zc[1], local_period),
                                       initial=0.0)),
        "zc_offset_total": float(np.max(zero_crossing_offsets(zc[0], zc[2], local_period),
                                        initial=0.0)),
        "crossings": [int(z.size) for z in zc],
        "other_amplitude": float(amps[others].max() / amps[j]) if others else 0.0,
        "t_star_end": float(t[-1]), "s_end": float(model.s(t[-1])),
        "t_s_end": float(model.seconds(t[-1])), "cut_by": cut_by,
        "envelope_end": float(envelope[-1] / envelope[0]), "nfev": int(num.nfev),
        "points": int(t.size),
    }
    return ModeResponse(mode, ic, model.r_bar, model.eps, t, X, total, fast, envelope, period,
                        out, metrics, sol.warnings)


def rk4_fixed_step(f: Callable[[float, FloatArray], FloatArray], x0: FloatArray, h: float,
                   n_steps: int) -> FloatArray:
    """Classical RK4 with a fixed step ``h``: states at ``0, h, ..., n_steps h``, (n+1, m)."""
    x = np.asarray(x0, dtype=float)
    out = np.empty((n_steps + 1, x.size))
    out[0] = x
    t = 0.0
    for i in range(n_steps):
        k1 = f(t, x)
        k2 = f(t + h / 2, x + h / 2 * k1)
        k3 = f(t + h / 2, x + h / 2 * k2)
        k4 = f(t + h, x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += h
        out[i + 1] = x
    return out


def _modal_amplitude(A: FloatArray, X: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``|w^T x|`` on the eigenvalue of largest ``Im`` and that eigenvalue, per sample."""
    lam, V = np.linalg.eig(A)
    j = np.argmax(lam.imag, axis=1)
    W = np.linalg.inv(V)
    w = W[np.arange(len(A)), j, :]
    return np.abs(np.einsum("ir,ir->i", w, X)), lam[np.arange(len(A)), j]


def spurious_damping(model: CircleModel, mode: str = "dutch roll", *,
                     steps_per_period: Iterable[float] = (40.0, 8.0, 4.0),
                     window: float = WINDOW) -> dict[str, Any]:
    """Fixed-step RK4 against the exact (DOP853) response of one mode (R fig. 39).

    The step is ``h = T_0 / steps_per_period`` (``T_0``: the mode's period at ``t* = 0``).
    The envelope is the modal amplitude ``|w_j^T x|`` (left eigenvector of the mode), so
    ``ratio = |w^T x_RK4| / |w^T x_exact|`` at the window's end is the spurious damping.
    ``predicted`` is the frozen-clock amplification error ``prod |R(k h)| / |exp(k h)|``
    with ``R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24``; ``phase_lag_cycles`` the phase the
    RK4 solution has lost, from ``arg R(k h) - Im(k h)``.

    Returns
    -------
    dict
        ``mode``, ``r_bar``, ``eps``, ``period0``, and ``runs``: per step ``h``,
        ``omega_h`` (``|Im k_0| h``), ``t_star``, ``exact``, ``rk4`` (output state),
        ``ratio``, ``predicted``, ``phase_lag_cycles``.
    """
    block, out, _ = MODES[mode]
    t_end = min(float(window), model.t_star_end)
    lam0, V0 = np.linalg.eig(model.matrices(block, np.zeros(1))[0])
    j0 = int(np.argmax(lam0.imag))
    x0 = np.asarray((V0[:, j0] / V0[out, j0]).real, dtype=float)
    period0 = 2 * np.pi / float(lam0[j0].imag)
    f = model.rhs(block)
    runs = []
    for spp in steps_per_period:
        h = period0 / float(spp)
        n = int(t_end // h)
        t = h * np.arange(n + 1)
        coarse = rk4_fixed_step(f, x0, h, n)
        exact = solve_ivp(f, (0.0, float(t[-1])), x0, method="DOP853", rtol=1e-10,
                          atol=1e-13, t_eval=t).y.T
        A = model.matrices(block, t)
        a_rk, k = _modal_amplitude(A, coarse)
        a_ex, _ = _modal_amplitude(A, exact)
        z = k[:-1] * h
        R = 1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24
        runs.append({"steps_per_period": float(spp), "h": float(h),
                     "omega_h": float(lam0[j0].imag * h), "t_star": t,
                     "exact": exact[:, out], "rk4": coarse[:, out],
                     "ratio": float(a_rk[-1] / a_ex[-1]),
                     "predicted": float(np.exp(np.sum(np.log(np.abs(R)) - z.real))),
                     "phase_lag_cycles": float(np.sum(z.imag - np.angle(R))) / (2 * np.pi)})
    return {"mode": mode, "r_bar": model.r_bar, "eps": model.eps, "period0": period0,
            "t_star_end": float(t_end), "runs": runs}


def progress_identity(items: Iterable[T]) -> Iterable[T]:
    """Default progress wrapper: the items unchanged."""
    return items


@dataclass(eq=False)
class MinorCircleStudy:
    """Everything :func:`run_study` computed, keyed by ``(r_bar, eps, ...)``.

    Attributes
    ----------
    settings : dict
        Window, grids, initial conditions, nominal.
    models : dict
        ``(r_bar, eps) -> CircleModel``.
    clocks : dict
        ``(r_bar, eps, block) -> GMSLinearSolution`` (:func:`clock_solution`).
    responses : dict
        ``(r_bar, eps, mode, ic) -> ModeResponse``.
    turning : dict
        ``(r_bar, eps) -> turning points`` of the quasi-steady nominal.
    program, window : dict
        ``(r_bar, eps, mode) -> phase_decay`` over the program and over ``[0, WINDOW]``.
    dynamic_turning : dict
        ``(r_bar, eps) -> turning points`` of the dynamic nominal.
    before_start : dict
        ``r_bar -> turning points`` of the quasi-steady trims for ``s`` in [0.18, 0.22].
    spurious : dict
        :func:`spurious_damping` on ``r_bar = 0.1`` (or the last circle).
    """

    settings: dict[str, Any]
    models: dict[tuple[float, float], CircleModel] = field(default_factory=dict)
    clocks: dict[tuple[float, float, str], GMSLinearSolution] = field(default_factory=dict)
    responses: dict[tuple[float, float, str, str], ModeResponse] = field(default_factory=dict)
    turning: dict[tuple[float, float], list[dict[str, Any]]] = field(default_factory=dict)
    program: dict[tuple[float, float, str], dict[str, float]] = field(default_factory=dict)
    window: dict[tuple[float, float, str], dict[str, float]] = field(default_factory=dict)
    dynamic_turning: dict[tuple[float, float], list[dict[str, Any]]] = field(
        default_factory=dict)
    before_start: dict[float, list[dict[str, Any]]] = field(default_factory=dict)
    spurious: dict[str, Any] = field(default_factory=dict)


def run_study(radii: Iterable[float] = RADII, epsilons: Iterable[float] = EPSILONS, *,
              quick: bool = False,
              progress: Callable[[list[Any]], Iterable[Any]] = progress_identity
              ) -> MinorCircleStudy:
    """Run every computation of the reproduction (module notes).

    Parameters
    ----------
    radii, epsilons : iterable of float
        Circles and program slownesses.
    quick : bool
        Window 4000 airseconds, 41-point profiles, cosine-like cases only, no dynamic nominal.
    progress : callable
        Wraps the list of tasks (e.g. ``tqdm``).

    Returns
    -------
    MinorCircleStudy
    """
    radii, epsilons = tuple(radii), tuple(epsilons)
    cfg: dict[str, Any] = {
        "nominal": "quasi_steady", "window_airseconds": 4000.0 if quick else WINDOW,
        "n_points": 41 if quick else 121, "clock_grid": 2001, "points_per_period": 40.0,
        "ics": ["cosine"] if quick else ["cosine", "sine"], "dynamic_nominal": not quick,
        "rtol": 1e-10, "radii": list(radii), "epsilons": list(epsilons), "quick": quick}
    study = MinorCircleStudy(cfg)
    tasks: list[tuple[Any, ...]] = [("circle", rb, e) for rb in radii for e in epsilons]
    tasks += [("before start", rb) for rb in radii]
    if cfg["dynamic_nominal"]:
        tasks += [("dynamic", rb, e) for rb in radii for e in epsilons]
    tasks.append(("spurious damping",))
    for task in progress(tasks):
        if task[0] == "circle":
            rb, e = task[1], task[2]
            m = build_circle(rb, e, n_points=cfg["n_points"])
            study.models[rb, e] = m
            sols = {b: clock_solution(m, b, cfg["clock_grid"]) for b in ("long", "lat")}
            for b, sol in sols.items():
                study.clocks[rb, e, b] = sol
            study.turning[rb, e] = turning_points(m, solutions=sols)
            for mode, (b, _, _) in MODES.items():
                study.program[rb, e, mode] = phase_decay(m, mode, sol=sols[b])
                study.window[rb, e, mode] = phase_decay(m, mode, cfg["window_airseconds"],
                                                        sol=sols[b])
                for ic in cfg["ics"]:
                    study.responses[rb, e, mode, ic] = mode_response(
                        m, mode, ic=ic, window=cfg["window_airseconds"],
                        points_per_period=cfg["points_per_period"], rtol=cfg["rtol"])
        elif task[0] == "before start":
            p = minor_circle_profile(task[1], 1e-4, a0=0.18, s_end=0.22, n_points=41,
                                     nominal="quasi_steady")
            study.before_start[task[1]] = turning_points(CircleModel(p, minor_circle_ltv(p)))
        elif task[0] == "dynamic":
            m = build_circle(task[1], task[2], nominal="dynamic", n_points=61)
            study.dynamic_turning[task[1], task[2]] = turning_points(m, cfg["clock_grid"])
        else:
            key = max(study.models, key=lambda k: (-k[0], k[1]))  # tightest circle, fastest
            study.spurious = spurious_damping(study.models[key],
                                              window=cfg["window_airseconds"])
    return study


def summary(study: MinorCircleStudy) -> dict[str, Any]:
    """JSON-ready numbers of a study (no arrays)."""
    cases = []
    for (rb, e), m in study.models.items():
        resp = {f"{mode}/{ic}": r.metrics for (rb2, e2, mode, ic), r in study.responses.items()
                if (rb2, e2) == (rb, e)}
        cases.append({"r_bar": rb, "eps": e, "a1": m.profile.a1,
                      "duration_s": m.profile.duration, "t_star_end": m.t_star_end,
                      "responses": resp, "turning_points": study.turning[rb, e],
                      "turning_points_dynamic_nominal": study.dynamic_turning.get((rb, e)),
                      "phase_decay_program": {md: study.program[rb, e, md] for md in MODES},
                      "phase_decay_window": {md: study.window[rb, e, md] for md in MODES}})
    sp = {k: v for k, v in study.spurious.items() if k != "runs"}
    sp["runs"] = [{k: v for k, v in r.items() if not isinstance(v, np.ndarray)}
                  for r in study.spurious.get("runs", [])]
    trend = {}
    for e in study.settings["epsilons"]:
        for mode in MODES:
            rows = sorted(((rb, study.program[rb, e2, mode], study.window[rb, e2, mode])
                           for (rb, e2, md) in study.program if e2 == e and md == mode),
                          reverse=True)
            trend[f"{mode}/eps={e:g}"] = {
                "r_bar": [r[0] for r in rows],
                "window_phase_rad": [r[2]["phase_rad"] for r in rows],
                "window_decay_nepers": [r[2]["decay_nepers"] for r in rows],
                "program_phase_rad": [r[1]["phase_rad"] for r in rows],
                "program_decay_nepers": [r[1]["decay_nepers"] for r in rows],
                "smaller_circle_faster_phase_window": bool(np.all(np.diff(
                    [r[2]["phase_rad"] for r in rows]) > 0)),
                "smaller_circle_faster_decay_window": bool(np.all(np.diff(
                    [r[2]["decay_nepers"] for r in rows]) > 0))}
    return {"settings": study.settings, "definitions": list(DEFINITIONS), "cases": cases,
            "radius_trend": trend,
            "turning_points_before_start": {str(k): v for k, v in study.before_start.items()},
            "spurious_damping": sp}


def summary_markdown(summ: dict[str, Any]) -> str:
    """Markdown tables of :func:`summary`."""
    from hypergym.reporting import format_table

    acc, phase, tps = [], [], []
    for c in summ["cases"]:
        rb, e = c["r_bar"], c["eps"]
        for key, mt in c["responses"].items():
            acc.append([rb, f"{e:g}", key, f"{mt['t_star_end']:.0f} ({mt['cut_by']})",
                        f"{mt['err_total']:.2%}", f"{mt['err_fast']:.2%}",
                        f"{mt['err_total_envelope']:.2%}", f"{mt['zc_offset_fast']:.4f}",
                        f"{mt['zc_offset_total']:.4f}", "/".join(map(str, mt["crossings"]))])
        for mode in MODES:
            pr, wi = c["phase_decay_program"][mode], c["phase_decay_window"][mode]
            phase.append([rb, f"{e:g}", mode, f"{wi['phase_rad']:.1f}",
                          f"{wi['decay_nepers']:.2f}", f"{wi['log_decrement']:.4f}",
                          f"{pr['t_star_end']:.0f} (s={pr['s_end']:.2f})",
                          f"{pr['phase_rad']:.0f}", f"{pr['decay_nepers']:.1f}",
                          f"{pr['log_decrement']:.4f}"])
        for nominal, rows in (("quasi-steady", c["turning_points"]),
                              ("dynamic", c["turning_points_dynamic_nominal"] or [])):
            for tp in rows:
                tps.append([rb, f"{e:g}", nominal, "/".join(tp["modes"]), tp["kind"],
                            f"{tp['t_star']:.0f}", f"{tp['s']:.3f}", f"{tp['t_s']:.1f}"])
    parts = ["## GMS (vector route) against DOP853\n",
             format_table(["r_bar", "eps", "mode/IC", "window t* (cut by)", "GMS-total err",
                           "GMS-fast err", "total err/envelope", "zc offset fast (periods)",
                           "zc offset total", "crossings num/fast/total"], acc),
             "\nErrors: max |GMS - numerical| of beta (Dutch roll) or alpha (short period) "
             "over max |numerical| in the window; 'err/envelope' divides by the local "
             "GMS amplitude instead.\n",
             "## Phase and decay (clock integrals)\n",
             format_table(["r_bar", "eps", "mode", "window phase (rad)",
                           "window decay (Np)", "window log-dec/cycle",
                           "program to t* (s)", "program phase (rad)", "program decay (Np)",
                           "program log-dec/cycle"], phase),
             "\n## Turning points (solve_linear on the 4x4 blocks)\n",
             format_table(["r_bar", "eps", "nominal", "modes", "kind", "t* (airsec)", "s",
                           "t (s)"], tps)]
    pre = [[rb, "/".join(tp["modes"]), tp["kind"], f"{tp['s']:.5f}"]
           for rb, rows in summ["turning_points_before_start"].items() for tp in rows]
    parts += ["\nQuasi-steady trims for s in [0.18, 0.22] (around the program start):\n",
              format_table(["r_bar", "modes", "kind", "s"], pre) if pre else "none"]
    sp = summ["spurious_damping"]
    if sp.get("runs"):
        parts += [f"\n## Spurious damping of fixed-step RK4 ({sp['mode']}, r_bar={sp['r_bar']}, "
                  f"eps={sp['eps']:g}, to t*={sp['t_star_end']:.0f})\n",
                  format_table(["steps/period", "h (airsec)", "omega h",
                                "envelope RK4/exact", "frozen prediction", "phase lag (cycles)"],
                               [[f"{r['steps_per_period']:g}", f"{r['h']:.1f}",
                                 f"{r['omega_h']:.3f}", f"{r['ratio']:.4f}",
                                 f"{r['predicted']:.4f}", f"{r['phase_lag_cycles']:.3f}"]
                                for r in sp["runs"]])]
    parts += ["\n## Definitions\n"] + [f"- {d}" for d in summ.get("definitions", [])]
    return "\n".join(parts) + "\n"


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    _pyplot().close(fig)
    return path


def plot_study(study: MinorCircleStudy, out_dir: str | Path) -> list[Path]:
    """Draw the figures (PNG) into ``out_dir``; returns the files written.

    ``clocks.png`` (clocks against ``s``, per radius), ``response_<mode>_eps<eps>.png``
    (numerical, GMS-total, GMS-fast and their errors, cosine-like), ``radius_effect.png``
    (responses of the three circles, accumulated phase and decay) and
    ``spurious_damping.png``.
    """
    plt = _pyplot()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    radii, eps_all = study.settings["radii"], study.settings["epsilons"]
    files = []
    colours = {"short period": "C0", "phugoid": "C1", "dutch roll": "C2", "roll-spiral": "C3",
               "roll": "C4", "spiral": "C5"}
    fig, ax = plt.subplots(len(radii), 4, figsize=(16, 3.2 * len(radii)), squeeze=False)
    for i, rb in enumerate(radii):
        for e, ls in zip(eps_all, ("-", "--"), strict=False):
            m = study.models[rb, e]
            for c, block in enumerate(("long", "lat")):
                sol = study.clocks[rb, e, block]
                s = m.s(sol.t)
                for j, name in enumerate(sol.labels):
                    k = sol.clocks[:, j]
                    lab = f"{name}" if e == eps_all[0] and name not in sol.labels[:j] else None
                    ax[i, 2 * c].plot(s, k.real, ls, color=colours.get(name, "k"), label=lab)
                    im = np.where(k.imag > 0, k.imag, np.nan)
                    ax[i, 2 * c + 1].plot(s, im, ls, color=colours.get(name, "k"))
                for tp in sol.turning_points:
                    for a in ax[i, 2 * c:2 * c + 2]:
                        a.axvline(float(m.s(tp.time)), color="k", lw=0.6, ls=":")
        for c, block in enumerate(("longitudinal", "lateral")):
            ax[i, 2 * c].set_yscale("symlog", linthresh=1e-6)
            ax[i, 2 * c].set_ylim(-2e-3, 3e-5)
            ax[i, 2 * c].set_ylabel(f"r_bar={rb}: Re k (1/airsec)")
            ax[i, 2 * c + 1].set_yscale("log")
            ax[i, 2 * c + 1].set_ylabel("Im k (rad/airsec)")
            ax[i, 2 * c].set_title(f"{block} clocks, real part", fontsize=9)
            ax[i, 2 * c + 1].set_title(f"{block} clocks, imaginary part (>0)", fontsize=9)
            ax[i, 2 * c].legend(fontsize=7)
        for a in ax[i]:
            a.grid(alpha=0.3)
            a.set_xlabel("speed ratio s")
    fig.suptitle("Clocks against s (quasi-steady trims; solid/dashed: the two eps, which "
                 "coincide); dotted: turning points (past one, the 'roll-spiral' and "
                 "'phugoid' pairs are two real clocks)", fontsize=10)
    files.append(_save(fig, out / "clocks.png"))

    for e in eps_all:
        for mode in MODES:
            fig, ax = plt.subplots(len(radii), 2, figsize=(14, 3 * len(radii)), squeeze=False,
                                   gridspec_kw={"width_ratios": [3, 1.3]})
            for i, rb in enumerate(radii):
                r = study.responses[rb, e, mode, "cosine"]
                o, t = r.output, r.t_star
                ax[i, 0].plot(t, r.numerical[:, o], "k-", lw=1.8, label="numerical (DOP853)")
                ax[i, 0].plot(t, r.total[:, o], "C1--", lw=1.1, label="GMS-total")
                ax[i, 0].plot(t, r.fast[:, o], "C2:", lw=1.1, label="GMS-fast")
                ax[i, 0].set_ylabel(f"r_bar={rb}: {MODES[mode][2]}")
                ax[i, 1].semilogy(t, np.abs(r.total[:, o] - r.numerical[:, o]), "C1", lw=0.7,
                                  label="|total - num|")
                ax[i, 1].semilogy(t, np.abs(r.fast[:, o] - r.numerical[:, o]), "C2", lw=0.7,
                                  label="|fast - num|")
                ax[i, 1].semilogy(t, r.envelope, "k", lw=0.7, label="envelope")
                mt = r.metrics
                ax[i, 0].set_title(f"GMS-total err {mt['err_total']:.2%}, fast "
                                   f"{mt['err_fast']:.2%}; zero crossings within "
                                   f"{mt['zc_offset_fast']:.3f} (fast) / "
                                   f"{mt['zc_offset_total']:.3f} (total) periods", fontsize=9)
                for a in ax[i]:
                    a.grid(alpha=0.3)
            ax[0, 0].legend(fontsize=8, ncol=3)
            ax[0, 1].legend(fontsize=7)
            ax[-1, 0].set_xlabel("t* (airseconds)")
            ax[-1, 1].set_xlabel("t* (airseconds)")
            fig.suptitle(f"{mode}, eps={e:g}, cosine-like start along the eigenvector",
                         fontsize=10)
            files.append(_save(fig, out / f"response_{mode.replace(' ', '_')}_eps{e:g}.png"))

    e = max(eps_all)
    fig, ax = plt.subplots(2, 3, figsize=(16, 7), squeeze=False)
    for i, mode in enumerate(MODES):
        for rb in radii:
            r = study.responses[rb, e, mode, "cosine"]
            ax[i, 0].plot(r.t_star, r.numerical[:, r.output], lw=0.9, label=f"r_bar={rb}")
            sol = study.clocks[rb, e, MODES[mode][0]]
            j = _mode_clock(sol, mode)
            end = np.searchsorted(sol.t, study.program[rb, e, mode]["t_star_end"], "right")
            t, k = sol.t[:end], sol.clocks[:end, j]
            phase = np.concatenate(([0.0], np.cumsum(np.diff(t) * (k.imag[1:] + k.imag[:-1])
                                                     / 2)))
            decay = np.concatenate(([0.0], -np.cumsum(np.diff(t) * (k.real[1:] + k.real[:-1])
                                                      / 2)))
            ax[i, 1].plot(t, phase / (2 * np.pi), label=f"r_bar={rb}")
            ax[i, 2].plot(t, decay, label=f"r_bar={rb}")
        ax[i, 0].set_ylabel(f"{mode}: {MODES[mode][2]} (numerical)")
        ax[i, 1].set_ylabel("accumulated phase (cycles)")
        ax[i, 2].set_ylabel("accumulated decay (nepers)")
        for a in ax[i]:
            a.grid(alpha=0.3)
            a.legend(fontsize=8)
            a.set_xlabel("t* (airseconds)")
    fig.suptitle(f"Effect of the circle radius (eps={e:g})", fontsize=10)
    files.append(_save(fig, out / "radius_effect.png"))

    sp = study.spurious
    runs = [r for r in sp.get("runs", []) if r["steps_per_period"] < 20]
    if runs:
        fig, ax = plt.subplots(len(runs), 1, figsize=(12, 3 * len(runs)), squeeze=False)
        for a, r in zip(ax[:, 0], runs, strict=True):
            a.plot(r["t_star"], r["exact"], "k-", lw=1.5, label="exact (DOP853)")
            a.plot(r["t_star"], r["rk4"], "C3o-", ms=2.5, lw=0.7,
                   label=f"RK4, h={r['h']:.0f} airsec ({r['steps_per_period']:g} per period)")
            a.set_title(f"envelope RK4/exact at the end {r['ratio']:.3g} (frozen-clock "
                        f"prediction {r['predicted']:.3g}), phase lag "
                        f"{r['phase_lag_cycles']:.2f} cycles", fontsize=9)
            a.legend(fontsize=8)
            a.grid(alpha=0.3)
        ax[-1, 0].set_xlabel("t* (airseconds)")
        fig.suptitle(f"Spurious numerical damping: {sp['mode']}, r_bar={sp['r_bar']}, "
                     f"eps={sp['eps']:g}", fontsize=10)
        files.append(_save(fig, out / "spurious_damping.png"))
    return files
