r"""GMS-total against the fastest oscillatory solvers: accuracy and speed (issue 3, item 7).

Everything runs in one process, on one machine, timed with :func:`time.perf_counter`.

Solvers
    * ``GMS``: :func:`controllers.gms.solve_second_order` (``.total``, ``slow="full"``) on a grid
      that contains the evaluation points (its output lives on its grid only). Timed: building
      the grid and the coefficient arrays, and the call.
    * ``GMS-lean``, ``GMS-2``: :func:`controllers.gms.propagate` (the lean path, only the total)
      with ``order=1`` (the same solution as ``GMS``, to rounding) and ``order=2`` (the
      second-order correction), on the same grid and samples as ``GMS``; each gets its own
      equal-accuracy comparison. Timed: building the grid and coefficients, and the call.
    * ``DOP853``, ``LSODA``: :func:`scipy.integrate.solve_ivp` on the first-order system,
      ``t_eval`` at the evaluation points, ``atol = 1e-3 rtol * A * [1, w(x0)]`` with
      ``A = hypot(y0, y0'/w(x0))`` the initial amplitude and ``w = sqrt(omega0)``.
    * ``riccati`` (Agocs & Barnett, adaptive Riccati defect correction): ``solversetup`` +
      ``solve`` with ``epsh = eps / 10``, ``hard_stop=True`` and dense output at the evaluation
      points. The independent variable is rescaled to ``s = (x - x0)/(x1 - x0)`` for it (its
      stepsize heuristics and the ``1e-8`` end test are absolute; unscaled, the Shuttle run
      returns garbage of size 1e65).
    * ``riccati*``: the same, with its dense-output interpolation matrix
      (``riccati.chebutils.interp``, a monomial Vandermonde solve in the *absolute* ``x`` of a
      Chebyshev step's 33 nodes) replaced, inside the timed call only, by a barycentric
      Lagrange matrix. Stock riccati 2.0.0's dense output in Chebyshev (non-oscillatory) steps
      is limited to ~1e-5 whatever ``eps`` by that ill-conditioning; its step values are not.
    * ``pyoscode``: ``pyoscode.solve`` on ``w = sqrt(omega0)``, ``g = omega1/2`` sampled on a
      uniform grid of ``grid * (M - 1) + 1`` points (``even_grid=True``), ``t_eval`` at the
      evaluation points. Timed: building the arrays and the solve.

Cases
    * ``bessel-N``: ``omega1 = 0``, ``omega0 = c exp(lambda x)``, ``x in [0, 2]``,
      ``lambda = 1``, ``c`` such that ``z = (2 sqrt(c)/lambda) exp(lambda x/2)`` advances by
      ``2 pi N`` (N cycles), sine-like start ``y(0) = 0``, ``y'(0) = sqrt(omega0(0))``. Exact
      ``y = A J0(z) + B Y0(z)`` (scipy.special). ``M = 2001`` uniform evaluation points; GMS's
      grid is those points (``grid x1``) or a ``k``-fold refinement of them.
    * ``shuttle``: :func:`hypergym.models.reentry_pitch` of :func:`shuttle_entry`, alpha's
      equation in ``xi`` (sine-like start), ~100 cycles. Peers see the coefficients as cubic
      splines of the samples (built inside each timed call); GMS uses the samples themselves on
      the (non-uniform) sample grid; ``GMS grid xk`` uses the splines resampled on a ``k``-fold
      refinement of it (spline build included in its time). The evaluation points are 2001 of
      the samples, evenly spread by index (every other one). Reference: ``solve_ivp`` DOP853 at
      ``rtol = 1e-13`` on the same splines (its distance to the ``rtol = 1e-12`` solution is
      recorded as the reference's uncertainty).

    * ``airy``: ``y'' + x y = 0`` on ``[4, 100]`` (105 cycles; the turning point at 0 is
      outside, slowness ``x^-1.5 <= 1/8``), sine-like start, exact ``A Ai(-x) + B Bi(-x)``.
    * ``minor-circle-sp``: the short-period mode of the r_bar = 0.5, eps = 1e-3 minor circle
      (:func:`minor_circle_case`, about 18 cycles), as a sampled case on 4001 samples.

Batched path
    On every Bessel case, :func:`controllers.gms.propagate_batch` on ``M = 1, 10, 100, 1000``
    profiles (``c`` scaled by ``1 +- 10 %``), building the ``(M, N)`` stack inside the timing;
    per-profile time = time / M, compared with the best single peer at the accuracy of the
    variant of the same order. Every profile's error is checked against its exact solution.

Error metric
    ``max |y - y_ref| / max |y_ref|`` over the ``M`` evaluation points, the same points for every
    solver.

Equal accuracy
    For each peer family the tolerance is swept (``solve_ivp``: ``rtol = 1e-3 ... 1e-12``, stopped
    at the first, i.e. loosest and cheapest, ``rtol`` whose error reaches GMS's; ``riccati``:
    ``eps = 1e-2 ... 1e-12``; ``pyoscode``: ``rtol = 1e-2 ... 1e-10`` on grids of 1, 10 and 100 x
    M points) and the cheapest setting with ``error <= error(GMS)`` is taken; the best peer is the
    cheapest of those.

Run ``python benchmarks/gms_accuracy_speed.py [--quick] [--cases NAME,...] [--out
benchmarks/results]``; it writes ``gms_accuracy_speed.json`` and ``.png`` (``--quick``: Bessel
10 and 100 cycles, 2 repeats, files with a ``_quick`` suffix; ``--cases bessel-1000,airy``:
those cases only, files with a ``_subset`` suffix).
"""

from __future__ import annotations

import argparse
import contextlib
import cProfile
import dataclasses
import functools
import importlib
import json
import math
import os
import platform
import pstats
import sys
import tempfile
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any, Protocol

import numpy as np
import pyoscode
import riccati
from _timing import time_call
from numpy.typing import NDArray
from scipy import special
from scipy.integrate import solve_ivp, trapezoid
from scipy.interpolate import CubicSpline
from tqdm import tqdm

from controllers.gms import propagate, propagate_batch, solve_second_order

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
ArrayLikeFloat = FloatArray | Sequence[float]

POINTS = 2001
BESSEL_CYCLES = (10, 100, 1_000, 10_000)
QUICK_CYCLES = (10, 100)
BESSEL_LAMBDA, BESSEL_SPAN = 1.0, 2.0
REFERENCE_RTOL = 1e-13
IVP_RTOLS = tuple(10.0**-k for k in range(3, 13))
RICCATI_EPS = tuple(10.0**-k for k in range(2, 13))
PYOSCODE_RTOLS = tuple(10.0**-k for k in range(2, 11))
PYOSCODE_GRIDS = (1, 10, 100)
PEER_FAMILIES = ("DOP853", "LSODA", "riccati", "riccati*", "pyoscode")
VARIANTS = {"GMS-lean": 1, "GMS-2": 2}  # family -> order of propagate()
BATCH_SIZES = (1, 10, 100, 1000)
AIRY_SPAN = (4.0, 100.0)
_RICCATI_EVOLVE: Any = importlib.import_module("riccati.evolve")


# ---------------------------------------------------------------------------------------------
# Coefficients and cases


class Coefficients(Protocol):
    """What the peers need: vectorised coefficients and the first-order right-hand side."""

    def omega(self, x: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``(omega1(x), omega0(x))``."""
        ...

    def rhs(self, t: float, y: FloatArray) -> FloatArray:
        """``[y', -omega1 y' - omega0 y]`` at a scalar ``t``."""
        ...


class BesselCoefficients:
    """``omega1 = 0``, ``omega0 = c exp(lambda x)`` (analytic; nothing to build)."""

    def __init__(self, c: float, lam: float) -> None:
        self.c, self.lam = c, lam

    def omega(self, x: FloatArray) -> tuple[FloatArray, FloatArray]:
        x = np.asarray(x, dtype=float)
        return np.zeros_like(x), self.c * np.exp(self.lam * x)

    def rhs(self, t: float, y: FloatArray) -> FloatArray:
        return np.array([y[1], -self.c * math.exp(self.lam * t) * y[0]])


class SplineCoefficients:
    """Cubic splines (not-a-knot) of sampled ``omega1, omega0``, one two-column spline."""

    def __init__(self, x: FloatArray, omega1: FloatArray, omega0: FloatArray) -> None:
        self.spline = CubicSpline(x, np.column_stack((omega1, omega0)))

    def omega(self, x: FloatArray) -> tuple[FloatArray, FloatArray]:
        v = self.spline(x)
        return v[..., 0], v[..., 1]

    def rhs(self, t: float, y: FloatArray) -> FloatArray:
        a, b = self.spline(t)
        return np.array([y[1], -a * y[1] - b * y[0]])


GridBuilder = Callable[[int], tuple[FloatArray, FloatArray, FloatArray, IntArray]]


@dataclass(frozen=True)
class Case:
    """One test problem.

    Attributes
    ----------
    name : str
        Short identifier (``bessel-100``, ``shuttle``).
    cycles : float
        Number of oscillation cycles over the interval.
    x0, x1 : float
        Interval.
    xeval : ndarray
        Evaluation points (the same for every solver), ``xeval[0] = x0``, ``xeval[-1] = x1``.
    y0, dy0 : float
        Initial conditions at ``x0``.
    yref : ndarray
        Reference solution at ``xeval``.
    coefficients : callable
        Builds the peers' coefficient representation (called inside each timed solve).
    gms_grid : callable
        ``k -> (x, omega1, omega0, index)``: GMS's grid for refinement ``k`` (``k = 1`` the base
        grid) with its coefficients and the indices of ``xeval`` in it (called inside the
        timing).
    info : dict
        Case parameters and reference details for the JSON.
    """

    name: str
    cycles: float
    x0: float
    x1: float
    xeval: FloatArray
    y0: float
    dy0: float
    yref: FloatArray
    coefficients: Callable[[], Coefficients]
    gms_grid: GridBuilder
    info: dict[str, Any] = field(default_factory=dict)


def bessel_exact(x: FloatArray, c: float, lam: float, y0: float, dy0: float) -> FloatArray:
    """Exact solution of ``y'' + c exp(lam x) y = 0`` through ``(x[0], y0, dy0)``.

    ``y = A J0(z) + B Y0(z)`` with ``z = (2 sqrt(c)/lam) exp(lam x/2)``, ``dz/dx = lam z/2``.
    """
    z = 2.0 * math.sqrt(c) / lam * np.exp(lam * np.asarray(x, dtype=float) / 2.0)
    z0, dz0 = float(z[0]), lam * float(z[0]) / 2.0
    m = np.array([[special.j0(z0), special.y0(z0)],
                  [-special.j1(z0) * dz0, -special.y1(z0) * dz0]])
    a, b = np.linalg.solve(m, [y0, dy0])
    return np.asarray(a * special.j0(z) + b * special.y0(z))


def bessel_case(cycles: float, points: int = POINTS, lam: float = BESSEL_LAMBDA,
                span: float = BESSEL_SPAN) -> Case:
    """The Bessel case with ``cycles`` cycles on ``[0, span]`` (sine-like start)."""
    z0 = 2.0 * math.pi * cycles / (math.exp(lam * span / 2.0) - 1.0)
    c = (lam * z0 / 2.0) ** 2
    coef = BesselCoefficients(c, lam)
    xeval = np.linspace(0.0, span, points)
    y0, dy0 = 0.0, math.sqrt(c)

    def gms_grid(k: int) -> tuple[FloatArray, FloatArray, FloatArray, IntArray]:
        x = np.linspace(0.0, span, k * (points - 1) + 1)
        w1, w0 = coef.omega(x)
        return x, w1, w0, np.arange(0, x.size, k)

    z1 = z0 * math.exp(lam * span / 2.0)
    info = {
        "kind": "bessel", "c": c, "lambda": lam, "interval": [0.0, span], "z0": z0, "z1": z1,
        "initial_conditions": "sine-like: y(0) = 0, y'(0) = sqrt(omega0(0))",
        "reference": "A J0(z) + B Y0(z), scipy.special",
        # scipy's J0, Y0 at argument z reduce the phase in floating point: ~eps z (10x margin).
        "reference_uncertainty": 10.0 * float(np.finfo(float).eps) * z1,
        "gms_grid": "the evaluation points (uniform); grid xk: k-fold uniform refinement",
    }
    return Case(name=f"bessel-{cycles:g}", cycles=float(cycles), x0=0.0, x1=span, xeval=xeval,
                y0=y0, dy0=dy0, yref=bessel_exact(xeval, c, lam, y0, dy0),
                coefficients=lambda: coef, gms_grid=gms_grid, info=info)


def refine_grid(x: FloatArray, k: int) -> FloatArray:
    """Split every cell of ``x`` into ``k`` equal cells (``x`` is ``refine_grid(x, k)[::k]``)."""
    if k == 1:
        return np.asarray(x, dtype=float)
    inner = x[:-1, None] + np.diff(x)[:, None] * (np.arange(k) / k)
    return np.append(inner.ravel(), x[-1])


def reference_solution(coef: Coefficients, x0: float, x1: float, y0: float, dy0: float,
                       xeval: FloatArray, rtol: float) -> FloatArray:
    """``solve_ivp`` DOP853 at ``rtol`` with ``atol = 1e-3 rtol`` (scaled as the peers)."""
    return _ivp(coef, x0, x1, y0, dy0, xeval, "DOP853", rtol)


def sampled_case(name: str, x: FloatArray, omega1: FloatArray, omega0: FloatArray, y0: float,
                 dy0: float, points: int = POINTS, reference_rtol: float = REFERENCE_RTOL,
                 info: dict[str, Any] | None = None) -> Case:
    """A case given by samples of the coefficients (peers: cubic splines; GMS: the samples).

    The evaluation points are ``points`` of the samples, evenly spread by index. The reference
    is DOP853 at ``reference_rtol`` on the splines; the uncertainty recorded is its relative
    distance to the solution at ``10 reference_rtol``.
    """
    x = np.asarray(x, dtype=float)
    w1, w0 = np.asarray(omega1, dtype=float), np.asarray(omega0, dtype=float)
    idx = np.unique(np.round(np.linspace(0, x.size - 1, min(points, x.size))).astype(np.intp))
    xeval = x[idx]
    spline = SplineCoefficients(x, w1, w0)
    yref = reference_solution(spline, x[0], x[-1], y0, dy0, xeval, reference_rtol)
    coarse = reference_solution(spline, x[0], x[-1], y0, dy0, xeval, 10.0 * reference_rtol)

    def gms_grid(k: int) -> tuple[FloatArray, FloatArray, FloatArray, IntArray]:
        if k == 1:
            return x, w1, w0, idx
        xf = refine_grid(x, k)
        f1, f0 = SplineCoefficients(x, w1, w0).omega(xf)
        return xf, f1, f0, idx * k

    q = w0 - 0.25 * w1**2
    case_info = {
        "kind": "sampled", "interval": [float(x[0]), float(x[-1])], "samples": int(x.size),
        "reference": f"solve_ivp DOP853 rtol={reference_rtol:g} on cubic splines of the samples",
        "reference_uncertainty": relative_error(coarse, yref),
        "peer_coefficients": "scipy CubicSpline (not-a-knot) of the samples, built per solve",
        "gms_grid": ("grid x1: the raw samples on the sample grid (GMS's own finite differences "
                     "and Simpson on the non-uniform grid); grid xk: the splines resampled on a "
                     "k-fold refinement of the sample grid"),
        "evaluation_points": "every (samples-1)/(M-1)-th sample (evenly spread by index)",
        **(info or {}),
    }
    cycles = float(trapezoid(np.sqrt(np.abs(q)), x) / (2.0 * math.pi))
    return Case(name=name, cycles=cycles, x0=float(x[0]), x1=float(x[-1]), xeval=xeval,
                y0=float(y0), dy0=float(dy0), yref=yref,
                coefficients=lambda: SplineCoefficients(x, w1, w0), gms_grid=gms_grid,
                info=case_info)


def shuttle_case(points: int = POINTS) -> Case:
    """The Shuttle alpha equation along ``shuttle_entry()`` (sine-like start)."""
    from controllers.gms import sine_like
    from hypergym.models import reentry_pitch
    from hypergym.trajectories import shuttle_entry

    model = reentry_pitch(shuttle_entry())
    y0, dy0 = sine_like(model.xi, model.omega1, model.omega0)
    info = {"initial_conditions": "sine-like (controllers.gms.sine_like)",
            "variable": "xi (reference lengths flown)"}
    return sampled_case("shuttle", model.xi, model.omega1, model.omega0, y0, dy0, points,
                        info=info)


class AiryCoefficients:
    """``omega1 = 0``, ``omega0 = x``: ``y'' + x y = 0``, solved by ``Ai(-x)``, ``Bi(-x)``."""

    def omega(self, x: FloatArray) -> tuple[FloatArray, FloatArray]:
        x = np.asarray(x, dtype=float)
        return np.zeros_like(x), x

    def rhs(self, t: float, y: FloatArray) -> FloatArray:
        return np.array([y[1], -t * y[0]])


def airy_case(points: int = POINTS, span: tuple[float, float] = AIRY_SPAN) -> Case:
    """Airy on ``[4, 100]`` (turning point at 0; slowness ``x^-1.5`` <= 1/8), sine-like start."""
    x0, x1 = span
    xeval = np.linspace(x0, x1, points)
    y0, dy0 = 0.0, math.sqrt(x0)
    ai, aip, bi, bip = special.airy(-x0)
    a, b = np.linalg.solve(np.array([[ai, bi], [-aip, -bip]]), [y0, dy0])

    def exact(x: FloatArray) -> FloatArray:
        v = special.airy(-x)
        return np.asarray(a * v[0] + b * v[2])

    def gms_grid(k: int) -> tuple[FloatArray, FloatArray, FloatArray, IntArray]:
        x = np.linspace(x0, x1, k * (points - 1) + 1)
        return x, np.zeros_like(x), x, np.arange(0, x.size, k)

    zeta1 = 2.0 / 3.0 * x1**1.5
    info = {
        "kind": "airy", "interval": [x0, x1], "initial_conditions": "sine-like",
        "reference": "A Ai(-x) + B Bi(-x), scipy.special",
        "reference_uncertainty": 10.0 * float(np.finfo(float).eps) * zeta1,
        "gms_grid": "the evaluation points (uniform); grid xk: k-fold uniform refinement",
    }
    cycles = 2.0 / 3.0 * (x1**1.5 - x0**1.5) / (2.0 * math.pi)
    return Case(name="airy", cycles=cycles, x0=x0, x1=x1, xeval=xeval, y0=y0, dy0=dy0,
                yref=exact(xeval), coefficients=AiryCoefficients, gms_grid=gms_grid, info=info)


def minor_circle_case(points: int = POINTS, samples: int = 4001) -> Case:
    """The short-period mode along the r_bar = 0.5, eps = 1e-3 minor circle (about 18 cycles).

    Its clocks are the frozen short-period pair ``lambda(t)`` of the longitudinal block, so the
    mode equation is ``y'' - 2 Re(lambda) y' + |lambda|^2 y = 0`` in seconds. The pair's
    coefficients on the profile's 61 points are splined (cubic) onto ``samples`` points, which
    are then the case's samples.
    """
    from controllers.gms import sine_like
    from hypergym.models.minor_circle import minor_circle_ltv
    from hypergym.trajectories import cached_profile

    ltv = minor_circle_ltv(cached_profile(0.5, 1e-3, None))
    lam = ltv.eigenvalues("long")
    pair = lam[np.arange(lam.shape[0]), np.argmax(lam.imag, axis=1)]  # fastest oscillation
    t = np.linspace(ltv.t[0], ltv.t[-1], samples)
    w1, w0 = SplineCoefficients(ltv.t, -2.0 * pair.real, np.abs(pair) ** 2).omega(t)
    y0, dy0 = sine_like(t, w1, w0)
    info = {"initial_conditions": "sine-like", "variable": "t (s)",
            "mode": "short period, r_bar = 0.5, eps = 1e-3 (cached_profile)"}
    return sampled_case("minor-circle-sp", t, w1, w0, y0, dy0, points, info=info)


# ---------------------------------------------------------------------------------------------
# Solvers


def relative_error(y: ArrayLikeFloat, yref: FloatArray) -> float:
    """``max |y - yref| / max |yref|``; ``inf`` for a wrong shape or a non-finite value."""
    arr = np.asarray(y)
    if arr.shape != yref.shape or not np.all(np.isfinite(arr)):
        return math.inf
    return float(np.max(np.abs(arr.real - yref)) / np.max(np.abs(yref)))



def _ivp(coef: Coefficients, x0: float, x1: float, y0: float, dy0: float, xeval: FloatArray,
         method: str, rtol: float) -> FloatArray:
    w_start = math.sqrt(abs(float(coef.omega(np.array([x0]))[1][0])))
    amplitude = math.hypot(y0, dy0 / w_start) if w_start > 0.0 else max(abs(y0), abs(dy0), 1.0)
    atol = 1e-3 * rtol * amplitude * np.array([1.0, max(w_start, 1e-300)])
    sol = solve_ivp(coef.rhs, (x0, x1), [y0, dy0], method=method, rtol=rtol, atol=atol,
                    t_eval=xeval)
    if not sol.success:
        raise RuntimeError(f"solve_ivp {method} failed: {sol.message}")
    return np.asarray(sol.y[0])


def run_gms(case: Case, refine: int = 1) -> FloatArray:
    """GMS-total at ``case.xeval`` on grid refinement ``refine``."""
    x, w1, w0, idx = case.gms_grid(refine)
    return np.asarray(solve_second_order(x, w1, w0, case.y0, case.dy0).total[idx])


def run_ivp(case: Case, method: str, rtol: float) -> FloatArray:
    """``solve_ivp`` (``method``) at ``rtol`` on the case's coefficient representation."""
    coef = case.coefficients()
    return _ivp(coef, case.x0, case.x1, case.y0, case.dy0, case.xeval, method, rtol)


def barycentric_matrix(s: FloatArray, t: FloatArray) -> FloatArray:
    """Lagrange interpolation matrix from nodes ``s`` to points ``t`` (barycentric, stable).

    A drop-in for ``riccati.chebutils.interp`` (which solves a monomial Vandermonde system in
    the unscaled coordinates). Nodes are mapped to ``[-1, 1]`` first.
    """
    s, t = np.asarray(s, dtype=float), np.asarray(t, dtype=float)
    centre, half = 0.5 * (s.max() + s.min()), 0.5 * (s.max() - s.min())
    u, v = (s - centre) / half, (t - centre) / half
    d = u[:, None] - u[None, :]
    np.fill_diagonal(d, 1.0)
    weights = 1.0 / d.prod(axis=1)
    diff = v[:, None] - u[None, :]
    hit = diff == 0.0
    diff[hit] = 1.0
    kernel = weights / diff
    mat = kernel / kernel.sum(axis=1, keepdims=True)
    rows = hit.any(axis=1)
    mat[rows] = hit[rows]
    return np.asarray(mat)


@contextlib.contextmanager
def stable_riccati_dense_output() -> Iterator[None]:
    """Temporarily replace riccati's dense-output interpolation by :func:`barycentric_matrix`."""
    original = _RICCATI_EVOLVE.interp
    _RICCATI_EVOLVE.interp = barycentric_matrix
    try:
        yield
    finally:
        _RICCATI_EVOLVE.interp = original


def run_riccati(case: Case, eps: float, stable: bool = False) -> FloatArray:
    """riccati (``solversetup`` + ``solve``) in ``s = (x - x0)/(x1 - x0)``, ``epsh = eps/10``."""
    coef = case.coefficients()
    x0, span = case.x0, case.x1 - case.x0

    def w(s: FloatArray) -> FloatArray:
        return span * np.sqrt(coef.omega(x0 + span * s)[1])

    def g(s: FloatArray) -> FloatArray:
        return 0.5 * span * coef.omega(x0 + span * s)[0]

    patch = stable_riccati_dense_output() if stable else contextlib.nullcontext()
    with patch, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        info = riccati.solversetup(w, g)
        out = riccati.solve(info, 0.0, 1.0, case.y0, span * case.dy0, eps=eps, epsh=0.1 * eps,
                            xeval=(case.xeval - x0) / span, hard_stop=True)
    y = np.asarray(np.real(out[6]))
    # riccati stops once within 1e-8 of xf; evaluation points past its last step (xf itself,
    # when the last step ends at 1 - 4e-15) are left at 0. Give them the last step's value.
    past = (case.xeval - x0) / span > out[0][-1]
    y[past] = np.real(out[1][-1])
    return y


def run_pyoscode(case: Case, rtol: float, grid: int = 10) -> FloatArray:
    """pyoscode on ``w, g`` sampled on ``grid * (M - 1) + 1`` uniform points."""
    coef = case.coefficients()
    ts = np.linspace(case.x0, case.x1, grid * (case.xeval.size - 1) + 1)
    w1, w0 = coef.omega(ts)
    out = pyoscode.solve(ts, np.sqrt(w0), 0.5 * w1, case.x0, case.x1, case.y0, case.dy0,
                         t_eval=case.xeval, rtol=rtol, even_grid=True)
    return np.asarray(np.real(np.asarray(out["x_eval"])))


@dataclass(frozen=True)
class Spec:
    """A solver at one setting: ``run(case) -> y at case.xeval``."""

    family: str
    setting: str
    params: dict[str, float]
    run: Callable[[Case], FloatArray]

    @property
    def label(self) -> str:
        return f"{self.family} {self.setting}"


def gms_spec(refine: int = 1) -> Spec:
    return Spec("GMS", f"grid x{refine}", {"refine": refine},
                lambda case: run_gms(case, refine))


def ivp_spec(method: str, rtol: float) -> Spec:
    return Spec(method, f"rtol={rtol:.0e}", {"rtol": rtol},
                lambda case: run_ivp(case, method, rtol))


def riccati_spec(eps: float, stable: bool = False) -> Spec:
    return Spec("riccati*" if stable else "riccati", f"eps={eps:.0e}",
                {"eps": eps, "epsh": 0.1 * eps}, lambda case: run_riccati(case, eps, stable))


def pyoscode_spec(rtol: float, grid: int = 10) -> Spec:
    return Spec("pyoscode", f"rtol={rtol:.0e} grid={grid}M", {"rtol": rtol, "grid": grid},
                lambda case: run_pyoscode(case, rtol, grid))


def run_lean(case: Case, order: int) -> FloatArray:
    """:func:`controllers.gms.propagate` (the lean path) at ``case.xeval`` on the base grid."""
    x, w1, w0, idx = case.gms_grid(1)
    return np.asarray(propagate(x, w1, w0, case.y0, case.dy0, order=order)[idx])


def variant_specs() -> list[Spec]:
    """The lean first-order path and the second-order path (each compared on its own)."""
    return [Spec(family, f"order {order}", {"order": order}, functools.partial(run_lean,
                                                                            order=order))
            for family, order in VARIANTS.items()]


def headline_specs() -> list[Spec]:
    """The table's solvers: GMS and each peer at two settings."""
    return [
        gms_spec(1),
        ivp_spec("DOP853", 1e-6), ivp_spec("DOP853", 1e-10),
        ivp_spec("LSODA", 1e-6), ivp_spec("LSODA", 1e-10),
        riccati_spec(1e-6), riccati_spec(1e-12),
        riccati_spec(1e-6, stable=True), riccati_spec(1e-12, stable=True),
        pyoscode_spec(1e-4), pyoscode_spec(1e-8),
    ]


def grid_study_specs(case: Case, quick: bool) -> list[Spec]:
    """GMS on refined grids (does the accuracy depend on GMS's grid?)."""
    factors = (4,) if quick else ((2, 4, 8) if case.info.get("kind") == "sampled" else (4, 16))
    return [gms_spec(k) for k in factors]


def sweep_specs(family: str, quick: bool) -> list[Spec]:
    """A peer family's tolerance sweep, loosest first."""
    if family in ("DOP853", "LSODA"):
        return [ivp_spec(family, r) for r in IVP_RTOLS]
    if family in ("riccati", "riccati*"):
        eps = RICCATI_EPS[::2] if quick else RICCATI_EPS
        return [riccati_spec(e, stable=family == "riccati*") for e in eps]
    if family == "pyoscode":
        grids = (10,) if quick else PYOSCODE_GRIDS
        rtols = PYOSCODE_RTOLS[::2] if quick else PYOSCODE_RTOLS
        return [pyoscode_spec(r, gr) for gr in grids for r in rtols]
    raise ValueError(f"unknown family {family!r}")


EARLY_STOP = ("DOP853", "LSODA")  # cost grows monotonically as rtol tightens: stop at the first hit


# ---------------------------------------------------------------------------------------------
# Measurement


@dataclass(frozen=True)
class Measurement:
    """Time and error of one solver setting on one case."""

    family: str
    setting: str
    params: dict[str, float]
    time_s: float
    time_min_s: float
    runs: int
    error: float
    failure: str | None = None
    stderr: tuple[str, ...] = ()

    @property
    def label(self) -> str:
        return f"{self.family} {self.setting}"

    def as_dict(self) -> dict[str, Any]:
        return {"family": self.family, "setting": self.setting, "label": self.label,
                "params": self.params, "time_s": _num(self.time_s),
                "time_min_s": _num(self.time_min_s), "runs": self.runs,
                "error": _num(self.error), "failure": self.failure,
                "stderr_lines": len(self.stderr), "stderr_sample": list(self.stderr[:2])}


def _num(value: float) -> float | None:
    """JSON-safe float (``None`` for NaN or inf)."""
    return float(value) if math.isfinite(value) else None


def measure(case: Case, spec: Spec, repeats: int,
            drain: Callable[[], str] | None = None) -> Measurement:
    """Median time over up to ``repeats`` runs, and the error of the first run.

    A solver that raises is recorded with ``error = inf`` and the exception as ``failure``.
    ``drain`` returns what was written to the (captured) stderr since its last call; its
    distinct lines are kept (pyoscode prints step-count warnings there).
    """
    try:
        timing = time_call(lambda: spec.run(case), repeats)
    except Exception as exc:  # a peer failing is a result, not a crash
        out = Measurement(spec.family, spec.setting, spec.params, math.nan, math.nan, 0,
                          math.inf, f"{type(exc).__name__}: {exc}")
    else:
        err = relative_error(timing.result, case.yref)
        out = Measurement(spec.family, spec.setting, spec.params, timing.median,
                          min(timing.runs), len(timing.runs), err,
                          None if math.isfinite(err) else "non-finite output")
    if drain is not None:
        lines = tuple(dict.fromkeys(ln for ln in drain().splitlines() if ln.strip()))
        out = dataclasses.replace(out, stderr=lines)
    return out


@contextlib.contextmanager
def captured_stderr() -> Iterator[tuple[IO[str], Callable[[], str]]]:
    """Send file descriptor 2 to a temporary file (C++ solvers write warnings there).

    Yields a text stream on the original stderr (for the progress bar) and a ``drain()``
    returning what was captured since its previous call.
    """
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "stderr.txt"
        sink = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_APPEND)
        terminal = os.fdopen(os.dup(saved), "w")
        os.dup2(sink, 2)
        reader = path.open("r", errors="replace")

        def drain() -> str:
            sys.stderr.flush()
            return reader.read()

        try:
            yield terminal, drain
        finally:
            sys.stderr.flush()
            os.dup2(saved, 2)
            for fd in (saved, sink):
                os.close(fd)
            terminal.close()
            reader.close()


def cheapest_within(measurements: Sequence[Measurement], target: float) -> Measurement | None:
    """The fastest measurement whose error is at most ``target`` (``None`` if there is none)."""
    ok = [m for m in measurements if math.isfinite(m.time_s) and m.error <= target]
    return min(ok, key=lambda m: m.time_s) if ok else None


def warm_up() -> None:
    """Run every solver once on a tiny case (imports, first-call setup); not timed."""
    case = bessel_case(2.0, points=101)
    for spec in [gms_spec(1), *variant_specs(), ivp_spec("DOP853", 1e-6),
                 ivp_spec("LSODA", 1e-6), riccati_spec(1e-6), riccati_spec(1e-6, stable=True),
                 pyoscode_spec(1e-4)]:
        spec.run(case)
    run_batch(case, np.full(3, case.info["c"]), 1)


def run_case(case: Case, repeats: int, sweep_repeats: int, quick: bool,
             bar: tqdm | None = None, drain: Callable[[], str] | None = None,
             variants: Sequence[Spec] = ()) -> dict[str, Any]:
    """All measurements for one case, as a JSON-ready dict.

    ``variants`` are further GMS paths (:func:`variant_specs`); each gets its own
    equal-accuracy comparison against the same sweeps, which then run on to the smallest of
    their errors (the solve_ivp sweeps stop at the first ``rtol`` reaching it).
    """
    cache: dict[str, Measurement] = {}

    def get(spec: Spec, reps: int) -> Measurement:
        if spec.label not in cache:
            if bar is not None:
                bar.set_postfix_str(f"{case.name}: {spec.label}")
            cache[spec.label] = measure(case, spec, reps, drain)
        if bar is not None:
            bar.update(1)
        return cache[spec.label]

    headline = [get(s, repeats) for s in headline_specs()]
    gms = headline[0]
    grid_study = [gms, *[get(s, repeats) for s in grid_study_specs(case, quick)]]
    extra = [get(s, repeats) for s in variants]
    target = gms.error
    stop_at = min([target, *[m.error for m in extra]])
    sweeps: dict[str, list[Measurement]] = {}
    for family in PEER_FAMILIES:
        specs = sweep_specs(family, quick)
        done: list[Measurement] = []
        for j, spec in enumerate(specs):
            done.append(get(spec, sweep_repeats))
            if family in EARLY_STOP and done[-1].error <= stop_at:
                if bar is not None:
                    bar.update(len(specs) - j - 1)
                break
        sweeps[family] = done
    row = m_row(gms)
    return {
        "name": case.name, "cycles": case.cycles, "points": int(case.xeval.size), **case.info,
        "gms": row(gms),
        "table": [row(m) for m in headline],
        "gms_grid_study": [row(m) for m in grid_study],
        "sweeps": {f: [row(m) for m in ms] for f, ms in sweeps.items()},
        "equal_accuracy": equal_accuracy(gms, sweeps, row),
        "variants": {m.family: {"measurement": m.as_dict(),
                                "equal_accuracy": equal_accuracy(m, sweeps, m_row(m))}
                     for m in extra},
    }


def m_row(ref: Measurement) -> Callable[[Measurement], dict[str, Any]]:
    """JSON row of a measurement with its time ratio to ``ref``."""
    def row(m: Measurement) -> dict[str, Any]:
        d = m.as_dict()
        d["ratio_to_gms"] = _num(m.time_s / ref.time_s)
        return d
    return row


def equal_accuracy(gms: Measurement, sweeps: dict[str, list[Measurement]],
                   row: Callable[[Measurement], dict[str, Any]]) -> dict[str, Any]:
    """The cheapest setting of each peer with error <= ``gms.error``, and the best of them."""
    target = gms.error
    per_family = {f: cheapest_within(sweeps[f], target) for f in PEER_FAMILIES}
    found = [m for m in per_family.values() if m is not None]
    best = min(found, key=lambda m: m.time_s) if found else None
    return {
        "target_error": _num(target),
        "gms_time_s": _num(gms.time_s),
        "per_family": {f: (row(m) if m else None) for f, m in per_family.items()},
        "best": row(best) if best else None,
        "best_ratio_to_gms": _num(best.time_s / gms.time_s) if best else None,
        "best_ratio_to_gms_min_times": (_num(best.time_min_s / gms.time_min_s) if best
                                        else None),
        "goal_10x_met": bool(best is None or best.time_s >= 10.0 * gms.time_s),
    }


def planned_runs(cases: Sequence[Case], quick: bool) -> int:
    """Progress-bar total: headline + variants + grid study + every sweep setting, per case."""
    per = len(headline_specs()) + len(VARIANTS) + sum(len(sweep_specs(f, quick))
                                                      for f in PEER_FAMILIES)
    return sum(per + len(grid_study_specs(c, quick)) for c in cases)


def profile_gms(case: Case, calls: int = 20, top: int = 5,
                run: Callable[[Case], object] = run_gms) -> list[dict[str, Any]]:
    """cProfile of ``calls`` GMS calls on ``case``: the ``top`` functions by own time.

    numpy's ufuncs (``cos``, ``sqrt``, products) are not profiled on their own: their time is
    the own time of the function that calls them.
    """
    run(case)
    prof = cProfile.Profile()
    prof.enable()
    for _ in range(calls):
        run(case)
    prof.disable()
    stats = pstats.Stats(prof).stats  # type: ignore[attr-defined]
    rows = []
    for (path, line, func), (_, ncalls, tottime, cumtime, _) in stats.items():
        rows.append({"function": f"{Path(path).name}:{line}({func})", "ncalls": ncalls // calls,
                     "tottime_ms_per_call": 1e3 * tottime / calls,
                     "cumtime_ms_per_call": 1e3 * cumtime / calls})
    rows.sort(key=lambda r: r["tottime_ms_per_call"], reverse=True)
    return rows[:top]


def batch_profiles(case: Case, m: int, seed: int = 0) -> tuple[FloatArray, FloatArray]:
    """``m`` Bessel profiles around ``case`` (``c`` scaled by 1 +- 10 %): ``(c, x)``."""
    scale = 1.0 + 0.1 * np.random.default_rng(seed).uniform(-1.0, 1.0, m)
    return case.info["c"] * scale, case.gms_grid(1)[0]


def run_batch(case: Case, c: FloatArray, order: int) -> FloatArray:
    """:func:`controllers.gms.propagate_batch` on the Bessel stack ``c`` (built inside)."""
    x = np.linspace(case.x0, case.x1, case.xeval.size)
    w0 = c[:, None] * np.exp(case.info["lambda"] * x)
    return np.asarray(propagate_batch(x, np.zeros(x.size), w0, 0.0, np.sqrt(c), order=order))


def batch_study(case: Case, variant_rows: dict[str, Any], repeats: int,
                sizes: Sequence[int] = BATCH_SIZES) -> list[dict[str, Any]]:
    """Per-profile cost of the batched path at each ``M``, against the best single peer.

    The peer time is that case's best peer at the accuracy of the single-profile variant of
    the same order (``variant_rows``); the batch's own error is checked on every profile
    against its exact Bessel solution.
    """
    rows = []
    for family, order in VARIANTS.items():
        best = variant_rows[family]["equal_accuracy"]["best"]
        for m in sizes:
            c, x = batch_profiles(case, m)
            timing = time_call(functools.partial(run_batch, case, c, order), repeats)
            errors = [relative_error(y, bessel_exact(x, ci, case.info["lambda"], 0.0,
                                                     math.sqrt(ci)))
                      for y, ci in zip(timing.result, c, strict=True)]
            per = timing.median / m
            rows.append({
                "family": family, "order": order, "M": m, "time_s": timing.median,
                "per_profile_s": per, "runs": len(timing.runs), "error_max": max(errors),
                "best_peer": best["label"] if best else None,
                "best_peer_time_s": best["time_s"] if best else None,
                "ratio_best_peer_to_per_profile": (best["time_s"] / per) if best else None,
            })
    return rows


def machine_info() -> dict[str, Any]:
    """Where and with what the benchmark ran."""
    versions = {}
    for mod in ("numpy", "scipy", "riccati", "pyoscode"):
        try:
            from importlib.metadata import version

            versions[mod] = version(mod)
        except Exception:  # pragma: no cover - metadata missing
            versions[mod] = "unknown"
    threads = {k: os.environ[k] for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                                          "MKL_NUM_THREADS") if k in os.environ}
    affinity = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None
    return {
        "cpu_count": os.cpu_count(), "usable_cpus": affinity,
        "platform": platform.platform(), "machine": platform.machine(),
        "processor": platform.processor(), "python": sys.version.split()[0],
        "versions": versions, "thread_env": threads,
        "loadavg_start": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
        "date_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }


def summarise(cases: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Goal checks across cases."""
    bessel = [c for c in cases if c.get("kind") == "bessel"]
    out: dict[str, Any] = {
        "goal_10x_at_equal_accuracy": {c["name"]: c["equal_accuracy"]["goal_10x_met"]
                                       for c in cases},
        "best_ratio_at_equal_accuracy": {c["name"]: c["equal_accuracy"]["best_ratio_to_gms"]
                                         for c in cases},
    }
    if bessel:
        times = [c["gms"]["time_s"] for c in bessel]
        errors = [c["gms"]["error"] for c in bessel]
        cycles = [c["cycles"] for c in bessel]
        out["gms_vs_cycles"] = {"cycles": cycles, "time_s": times, "error": errors,
                                "time_max_over_min": max(times) / min(times)}
        if len(bessel) > 1:
            out["gms_error_slope_vs_cycles"] = float(np.polyfit(np.log(cycles), np.log(errors),
                                                                1)[0])
        out["best_peer_at_gms_accuracy_vs_cycles"] = {
            c["name"]: (c["equal_accuracy"]["best"] or {}).get("label") for c in bessel}
    out["variants"] = {c["name"]: {f: {"error": v["measurement"]["error"],
                                       "time_s": v["measurement"]["time_s"],
                                       "best_ratio": v["equal_accuracy"]["best_ratio_to_gms"],
                                       "goal_10x_met": v["equal_accuracy"]["goal_10x_met"]}
                                   for f, v in c.get("variants", {}).items()} for c in cases}
    out["second_order_gain"] = {}
    for c in cases:
        errs = [c.get("variants", {}).get(f, {}).get("measurement", {}).get("error")
                for f in VARIANTS]
        if len(errs) == 2:  # None: a failed (non-finite) run
            out["second_order_gain"][c["name"]] = (_num(errs[0] / errs[1]) if None not in errs
                                                   else None)
    out["batch_goal_100x_at_M1000"] = {
        f"{c['name']} {r['family']}": bool((r["ratio_best_peer_to_per_profile"] or math.inf)
                                           >= 100.0)
        for c in cases for r in c.get("batch", []) if r["M"] == 1000}
    return out


# ---------------------------------------------------------------------------------------------
# Report


def _fmt_t(t: float | None) -> str:
    return "      n/a" if t is None else f"{1e3 * t:9.2f}"


def _fmt_e(e: float | None) -> str:
    return "     fail" if e is None else f"{e:9.2e}"


def _fmt_r(r: float | None) -> str:
    return "    n/a" if r is None else f"{r:7.1f}"


def format_report(results: dict[str, Any]) -> str:
    """The printed tables: per-case times and errors, then the equal-accuracy comparison."""
    lines = ["Error = max|y - y_ref| / max|y_ref| over the evaluation points; "
             "time = median wall clock (ms); ratio = time / GMS time.", ""]
    head = f"{'case':<12} {'solver':<32} {'time[ms]':>9} {'runs':>4} {'error':>9} {'t/tGMS':>7}"
    lines += [head, "-" * len(head)]
    for c in results["cases"]:
        seen = set()
        for r in c["table"] + c["gms_grid_study"]:
            if r["label"] in seen:
                continue
            seen.add(r["label"])
            lines.append(f"{c['name']:<12} {r['label']:<32} {_fmt_t(r['time_s'])} "
                         f"{r['runs']:>4} {_fmt_e(r['error'])} {_fmt_r(r['ratio_to_gms'])}")
        lines.append("")
    lines.append("Equal accuracy: for each peer the cheapest swept setting with error <= GMS's "
                 "error")
    head = (f"{'case':<12} {'GMS err':>9} {'GMS ms':>7}  {'peer':<9} {'setting':<20} "
            f"{'time[ms]':>9} {'error':>9} {'t/tGMS':>7}")
    lines += [head, "-" * len(head)]
    for c in results["cases"]:
        eq = c["equal_accuracy"]
        lead = f"{c['name']:<12} {_fmt_e(eq['target_error'])} {1e3 * eq['gms_time_s']:7.2f}  "
        for f in PEER_FAMILIES:
            m = eq["per_family"][f]
            if m is None:
                lines.append(f"{lead}{f:<9} {'(none reached it)':<20}")
            else:
                lines.append(f"{lead}{f:<9} {m['setting']:<20} {_fmt_t(m['time_s'])} "
                             f"{_fmt_e(m['error'])} {_fmt_r(m['ratio_to_gms'])}")
        best = eq["best"]
        verdict = "met" if eq["goal_10x_met"] else "NOT met"
        lines.append(f"{lead}{'=> best':<9} {best['label'] if best else '-':<30} "
                     f"ratio {_fmt_r(eq['best_ratio_to_gms'])} (min times: "
                     f"{_fmt_r(eq['best_ratio_to_gms_min_times']).strip()})  "
                     f"10x goal {verdict}")
        lines.append("")
    return "\n".join(lines + variant_report(results))


def variant_report(results: dict[str, Any]) -> list[str]:
    """Tables of the lean and second-order paths and of the batched path."""
    lines = ["Lean (order 1) and second-order (order 2) paths: each against the cheapest peer "
             "setting with error <= its own", ""]
    head = (f"{'case':<16} {'path':<9} {'error':>9} {'time[ms]':>9}  {'best peer':<30} "
            f"{'time[ms]':>9} {'ratio':>7}  10x")
    lines += [head, "-" * len(head)]
    for c in results["cases"]:
        for fam, v in c.get("variants", {}).items():
            m, eq = v["measurement"], v["equal_accuracy"]
            best = eq["best"]
            lines.append(f"{c['name']:<16} {fam:<9} {_fmt_e(m['error'])} {_fmt_t(m['time_s'])}  "
                         f"{(best['label'] if best else '(none reached it)'):<30} "
                         f"{_fmt_t(best['time_s'] if best else None)} "
                         f"{_fmt_r(eq['best_ratio_to_gms'])}  "
                         f"{'met' if eq['goal_10x_met'] else 'NOT met'}")
    gains = results["summary"].get("second_order_gain", {})
    if gains:
        lines += ["", "Second-order gain (error order 1 / error order 2): " + ", ".join(
            f"{k} {v:.3g}" for k, v in gains.items() if v is not None)]
    rows = [(c["name"], r) for c in results["cases"] for r in c.get("batch", [])]
    if rows:
        lines += ["", "Batched path (propagate_batch): per-profile time at M profiles; ratio = "
                  "best single peer at that order's accuracy / per-profile time", ""]
        head = (f"{'case':<16} {'path':<9} {'M':>5} {'per prof[ms]':>12} {'err max':>9}  "
                f"{'ratio':>7}")
        lines += [head, "-" * len(head)]
        for name, r in rows:
            lines.append(f"{name:<16} {r['family']:<9} {r['M']:>5} "
                         f"{1e3 * r['per_profile_s']:12.4f} {_fmt_e(r['error_max'])}  "
                         f"{_fmt_r(r['ratio_best_peer_to_per_profile'])}")
    return lines


_COLORS = {"GMS": "k", "DOP853": "tab:blue", "LSODA": "tab:orange", "riccati": "tab:green",
           "riccati*": "tab:olive", "pyoscode": "tab:red"}


def plot_results(results: dict[str, Any], path: Path) -> None:
    """Time vs error per case, and time vs cycles (Bessel) per solver, log-log."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cases = results["cases"]
    ncols = 3
    nrows = math.ceil((len(cases) + 1) / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(5.2 * ncols, 4.3 * nrows), squeeze=False)
    flat = list(axes.ravel())
    markers = "os^vDP<>Xph*"
    cap = 10.0  # errors above this (failed runs) are drawn at the cap

    def shown(e: float) -> float:
        return min(e, cap)

    for ax, c in zip(flat, cases, strict=False):
        for fam, ms in c["sweeps"].items():
            pts = [(shown(m["error"]), m["time_s"]) for m in ms if m["error"] and m["time_s"]]
            if pts:
                e, t = zip(*pts, strict=True)
                ax.scatter(e, t, s=10, color=_COLORS[fam], alpha=0.35)
        for j, r in enumerate(c["table"]):
            if r["error"] and r["time_s"]:
                ax.scatter(shown(r["error"]), r["time_s"], s=60 if r["family"] == "GMS" else 36,
                           marker="*" if r["family"] == "GMS" else markers[j % len(markers)],
                           color=_COLORS[r["family"]], label=r["label"], zorder=3)
        for fam, v in c.get("variants", {}).items():
            m = v["measurement"]
            if m["error"] and m["time_s"]:
                ax.scatter(shown(m["error"]), m["time_s"], s=70, zorder=4, color="k",
                           marker="P" if fam == "GMS-lean" else "X", label=f"{fam} (propagate)")
        for r in c["gms_grid_study"][1:]:
            if r["error"] and r["time_s"]:
                ax.scatter(r["error"], r["time_s"], s=25, marker="*", color="0.5", zorder=3,
                           label="GMS refined grid")
        eq = c["equal_accuracy"]
        if eq["target_error"]:
            ax.axvline(eq["target_error"], color="k", ls=":", lw=0.8)
        if eq["best"]:
            ax.scatter(eq["best"]["error"], eq["best"]["time_s"], s=140, facecolors="none",
                       edgecolors="k", zorder=4, label="best peer at GMS accuracy")
        ax.set(xscale="log", yscale="log", xlabel=f"relative max error (capped at {cap:g})",
               ylabel="time [s]",
               title=f"{c['name']} ({c['cycles']:.0f} cycles)")
        ax.grid(True, which="major", alpha=0.3)
    ax = flat[len(cases)]
    bessel = [c for c in cases if c.get("kind") == "bessel"]
    if bessel:
        cyc = [c["cycles"] for c in bessel]
        labels = [r["label"] for r in bessel[0]["table"]]
        for j, lab in enumerate(labels):
            rows = [next(r for r in c["table"] if r["label"] == lab) for c in bessel]
            times = [r["time_s"] if r["time_s"] else np.nan for r in rows]
            ax.plot(cyc, times, marker=markers[j % len(markers)], color=_COLORS[rows[0]["family"]],
                    lw=2.5 if rows[0]["family"] == "GMS" else 1.0, label=lab)
        best = [c["equal_accuracy"]["best"]["time_s"] if c["equal_accuracy"]["best"] else np.nan
                for c in bessel]
        ax.plot(cyc, best, "k--", marker="o", mfc="none", label="best peer at GMS accuracy")
        ax.set(xscale="log", yscale="log", xlabel="cycles (Bessel case)", ylabel="time [s]",
               title="time vs number of cycles")
        ax.grid(True, which="major", alpha=0.3)
    for extra in flat[len(cases) + 1:]:
        extra.axis("off")
    handles, names = flat[0].get_legend_handles_labels()
    uniq = dict(zip(names, handles, strict=True))
    fig.legend(uniq.values(), uniq.keys(), loc="lower center", ncol=5, fontsize=8,
               frameon=False)
    fig.suptitle("GMS-total vs solve_ivp, riccati, pyoscode: time vs error "
                 f"({results['settings']['points']} evaluation points)")
    fig.tight_layout(rect=(0, 0.08, 1, 0.97))
    fig.savefig(path, dpi=130)
    plt.close(fig)


CASE_NAMES = (*(f"bessel-{n:g}" for n in BESSEL_CYCLES), "shuttle", "airy", "minor-circle-sp")


def build_cases(names: Sequence[str], points: int = POINTS) -> list[Case]:
    """The cases called ``names`` (from :data:`CASE_NAMES`), in that order."""
    unknown = [n for n in names if n not in CASE_NAMES]
    if unknown:
        raise ValueError(f"unknown case(s) {unknown}; choose from {', '.join(CASE_NAMES)}")
    builders: dict[str, Callable[[], Case]] = {
        "shuttle": lambda: shuttle_case(points), "airy": lambda: airy_case(points),
        "minor-circle-sp": lambda: minor_circle_case(points)}
    for n in BESSEL_CYCLES:
        builders[f"bessel-{n:g}"] = functools.partial(bessel_case, n, points)
    if any(n in ("shuttle", "minor-circle-sp") for n in names):
        tqdm.write("building the sampled cases (references) ...")
    return [builders[n]() for n in names]


def run_benchmark(quick: bool = False, points: int = POINTS,
                  case_names: Sequence[str] | None = None) -> dict[str, Any]:
    """Build the cases, warm up, measure everything; returns the JSON-ready results.

    ``case_names`` (default: every case, or Bessel 10 and 100 cycles with ``quick``) selects a
    subset of :data:`CASE_NAMES`; the profiles are taken of the selected cases only.
    """
    repeats, sweep_repeats = (2, 2) if quick else (7, 3)
    started = time.perf_counter()
    if case_names is None:
        case_names = [f"bessel-{n:g}" for n in QUICK_CYCLES] if quick else list(CASE_NAMES)
    cases = build_cases(case_names, points)
    warm_up()
    machine = machine_info()
    load, ncpu = machine["loadavg_start"], machine["cpu_count"] or 1
    machine["busy_at_start"] = bool(load and load[0] > 0.5 * ncpu)
    if machine["busy_at_start"]:
        tqdm.write(f"warning: load average {load[0]:.2f} on {ncpu} CPUs; other processes will "
                   "inflate the timings (multi-threaded BLAS calls in riccati suffer most)")
    results_cases = []
    with captured_stderr() as (terminal, drain), \
            tqdm(total=planned_runs(cases, quick), unit="run", desc="(case, solver)",
                 file=terminal) as bar:
        for case in cases:
            results_cases.append(run_case(case, repeats, sweep_repeats, quick, bar, drain,
                                          variants=variant_specs()))
            if case.info.get("kind") == "bessel":
                results_cases[-1]["batch"] = batch_study(case, results_cases[-1]["variants"],
                                                         repeats)
            if hasattr(os, "getloadavg"):  # contention shows up in the timings: record it
                results_cases[-1]["loadavg_after"] = list(os.getloadavg())
    profile = {} if quick else {c.name: profile_gms(c) for c in cases
                                if c.name in ("bessel-10000", "shuttle")}
    big = next((c for c in cases if c.name == "bessel-10000"), None)
    if not quick and big is not None:  # where the lean, second-order and batched paths go
        stack = batch_profiles(big, 1000)[0]
        profile["bessel-10000 GMS-lean"] = profile_gms(big, 200, run=lambda c: run_lean(c, 1))
        profile["bessel-10000 GMS-2"] = profile_gms(big, 200, run=lambda c: run_lean(c, 2))
        profile["bessel-10000 batch M=1000"] = profile_gms(
            big, 3, run=lambda c: run_batch(c, stack, 1))
    machine["loadavg_end"] = list(os.getloadavg()) if hasattr(os, "getloadavg") else None
    return {
        "benchmark": "gms_accuracy_speed",
        "machine": machine,
        "settings": {
            "quick": quick, "cases": list(case_names), "points": points, "repeats": repeats,
            "sweep_repeats": sweep_repeats,
            "timing": ("time.perf_counter, median; runs drop to 3 if the first run takes "
                       "> 0.5 s and to 1 if > 3 s; one untimed warm-up of every solver"),
            "error_metric": "max |y - y_ref| / max |y_ref| over the evaluation points",
            "ivp_atol": "1e-3 * rtol * hypot(y0, y0'/w(x0)) * [1, w(x0)], w = sqrt(omega0)",
            "riccati": "x rescaled to [0, 1]; epsh = eps/10; hard_stop=True; "
                       "riccati* = dense output by barycentric interpolation",
            "pyoscode": "w, g on grid*(M-1)+1 uniform points, even_grid=True",
            "sweeps": {"solve_ivp_rtol": list(IVP_RTOLS), "riccati_eps": list(RICCATI_EPS),
                       "pyoscode_rtol": list(PYOSCODE_RTOLS),
                       "pyoscode_grid": list(PYOSCODE_GRIDS),
                       "early_stop": "solve_ivp sweeps stop at the first rtol reaching GMS's "
                                     "error"},
            "wall_time_s": None,
        },
        "cases": results_cases,
        "summary": summarise(results_cases),
        "gms_profile_top5": profile,
        "_wall_start": started,
    }


def write_results(results: dict[str, Any], out: Path, quick: bool,
                  subset: bool = False) -> tuple[Path, Path]:
    """Write the JSON and the PNG into ``out``; returns their paths.

    The files are ``gms_accuracy_speed`` with a ``_quick`` suffix for a quick run and
    ``_subset`` for a chosen subset of cases (neither overwrites the full run's files).
    """
    out.mkdir(parents=True, exist_ok=True)
    stem = "gms_accuracy_speed" + ("_quick" if quick else "") + ("_subset" if subset else "")
    started = results.pop("_wall_start", None)
    if started is not None:
        results["settings"]["wall_time_s"] = time.perf_counter() - started
    json_path, png_path = out / f"{stem}.json", out / f"{stem}.png"
    json_path.write_text(json.dumps(results, indent=1, allow_nan=False) + "\n")
    plot_results(results, png_path)
    return json_path, png_path


def main(argv: Sequence[str] | None = None) -> int:
    """Command-line entry point."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true",
                        help="Bessel 10 and 100 cycles only, 2 repeats (smoke run)")
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "results",
                        help="output directory (default benchmarks/results)")
    parser.add_argument("--cases", type=lambda s: [n.strip() for n in s.split(",") if n.strip()],
                        default=None, metavar="NAME[,NAME...]",
                        help=f"run only these cases (of {', '.join(CASE_NAMES)}); files get "
                             "a _subset suffix")
    args = parser.parse_args(argv)
    try:
        results = run_benchmark(quick=args.quick, case_names=args.cases)
    except ValueError as exc:  # an unknown case name
        parser.error(str(exc))
    json_path, png_path = write_results(results, args.out, args.quick,
                                        subset=args.cases is not None)
    print(format_report(results))
    if results["gms_profile_top5"]:
        print("\nGMS hotspots (cProfile, own time per call):")
        for name, rows in results["gms_profile_top5"].items():
            print(f"  {name}:")
            for r in rows:
                print(f"    {r['tottime_ms_per_call']:7.3f} ms  x{r['ncalls']:<3} {r['function']}")
    print(f"\nwrote {json_path} and {png_path} "
          f"({results['settings']['wall_time_s']:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
