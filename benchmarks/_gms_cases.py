r"""The test problems of :mod:`gms_accuracy_speed`: coefficients, cases, references, errors.

A :class:`Case` is an equation ``y'' + omega1 y' + omega0 y = 0`` on ``[x0, x1]`` with its
initial conditions, evaluation points and reference solution: ``bessel-N``, ``airy``,
``shuttle`` and ``minor-circle-sp`` (:data:`CASE_NAMES`, :func:`build_cases`; described in the
benchmark's notes). The peers see the coefficients through :class:`Coefficients` (analytic, or
cubic splines of samples), GMS through ``Case.gms_grid``. The sampled cases' references are
DOP853 runs of the same ``solve_ivp`` call the peers time (``_ivp``, with
``atol = 1e-3 rtol * A * [1, w(x0)]``); the error metric is :func:`relative_error`. The
independent variable is dimensionless for Bessel and Airy, ``xi`` (reference lengths flown) for
the Shuttle and ``t`` (s) for the minor circle.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray
from scipy import special
from scipy.integrate import solve_ivp, trapezoid
from scipy.interpolate import CubicSpline
from tqdm import tqdm

__all__ = ["AIRY_SPAN", "BESSEL_CYCLES", "BESSEL_LAMBDA", "BESSEL_SPAN", "CASE_NAMES", "POINTS",
           "QUICK_CYCLES", "REFERENCE_RTOL", "AiryCoefficients", "ArrayLikeFloat",
           "BesselCoefficients", "Case", "Coefficients", "FloatArray", "GridBuilder", "IntArray",
           "SplineCoefficients", "airy_case", "bessel_case", "bessel_exact", "build_cases",
           "minor_circle_case", "reference_solution", "refine_grid", "relative_error",
           "sampled_case", "shuttle_case"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
ArrayLikeFloat = FloatArray | Sequence[float]

POINTS = 2001
BESSEL_CYCLES = (10, 100, 1_000, 10_000)
QUICK_CYCLES = (10, 100)
BESSEL_LAMBDA, BESSEL_SPAN = 1.0, 2.0
REFERENCE_RTOL = 1e-13
AIRY_SPAN = (4.0, 100.0)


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
