"""The solvers of :mod:`gms_accuracy_speed`: the GMS paths and the peers, each as a :class:`Spec`.

The ``run_*`` functions solve a :class:`~_gms_cases.Case` and return ``y`` at its evaluation
points: GMS-total (:func:`run_gms`, on a refinement of its grid), the lean and second-order
paths (:func:`run_lean`), ``solve_ivp`` DOP853 and LSODA (:func:`run_ivp`), riccati with its
stock or a barycentric dense output (:func:`run_riccati`, :func:`stable_riccati_dense_output`)
and pyoscode (:func:`run_pyoscode`), set up as in the benchmark's notes. The ``*_spec``
functions wrap them at one setting; :func:`headline_specs`, :func:`grid_study_specs`,
:func:`variant_specs` and :func:`sweep_specs` (loosest tolerance first) are the line-ups that
the measurement runs.
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
import pyoscode
import riccati
from _gms_cases import Case, FloatArray, _ivp

from controllers.gms import propagate, solve_second_order

__all__ = ["EARLY_STOP", "IVP_RTOLS", "PEER_FAMILIES", "PYOSCODE_GRIDS", "PYOSCODE_RTOLS",
           "RICCATI_EPS", "VARIANTS", "Spec", "barycentric_matrix", "gms_spec", "grid_study_specs",
           "headline_specs", "ivp_spec", "pyoscode_spec", "riccati_spec", "run_gms", "run_ivp",
           "run_lean", "run_pyoscode", "run_riccati", "stable_riccati_dense_output", "sweep_specs",
           "variant_specs"]

IVP_RTOLS = tuple(10.0**-k for k in range(3, 13))
RICCATI_EPS = tuple(10.0**-k for k in range(2, 13))
PYOSCODE_RTOLS = tuple(10.0**-k for k in range(2, 11))
PYOSCODE_GRIDS = (1, 10, 100)
PEER_FAMILIES = ("DOP853", "LSODA", "riccati", "riccati*", "pyoscode")
VARIANTS = {"GMS-lean": 1, "GMS-2": 2}  # family -> order of propagate()
_RICCATI_EVOLVE: Any = importlib.import_module("riccati.evolve")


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
