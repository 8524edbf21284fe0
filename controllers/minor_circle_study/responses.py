"""Mode responses: the numerical solution against GMS-total and GMS-fast of one mode.

See :mod:`controllers.minor_circle_study` (Comparisons).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from controllers.gms import solve_linear
from controllers.minor_circle_study.model import (
    _SYSTEM,
    MODES,
    WINDOW,
    CircleModel,
    FloatArray,
    _mode_clock,
)

__all__ = ["ModeResponse", "mode_response", "zero_crossing_offsets", "zero_crossings"]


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
