"""Independent check of the LTV pitch model against the nonlinear planar equations.

The nonlinear planar equations (:mod:`hypergym.models.planar`) are flown twice from the same
nominal start, once with a small angle-of-attack perturbation, under the same trim moment
history. Their difference is compared with

* the full perturbation model, the five-state Jacobian of the planar equations along the
  nominal (:func:`planar_jacobian`): the difference is the linearisation error, which must
  shrink in proportion to the perturbation;
* the reduced two-state model of :func:`~hypergym.models.reentry_pitch` (speed, radius and
  flight-path angle held at their nominal): the difference also holds the error of the
  reduction, which does not shrink with the perturbation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from hypergym.models.pitch import PitchModel
from hypergym.models.planar import PlanarTrim, planar_pitch_rates

__all__ = ["LinearisationCheck", "linearisation_check", "planar_jacobian"]

FloatArray = NDArray[np.float64]

_STEP = np.array([1e-3, 1e-8, 1e-2, 1e-8, 1e-9])
"""Central-difference steps for [V (m/s), gamma (rad), r (m), alpha (rad), q (rad/s)]."""


def planar_jacobian(trim: PlanarTrim, t: FloatArray,
                    x: FloatArray | None = None) -> tuple[FloatArray, FloatArray]:
    """Jacobians of the planar equations, by central differences (vectorised over time).

    Parameters
    ----------
    trim : PlanarTrim
        Nominal histories.
    t : ndarray
        Times (s), 1-D of length ``n``.
    x : ndarray, optional
        States ``(5, n)`` to linearise about; default the profile's nominal.

    Returns
    -------
    A : ndarray, shape (n, 5, 5)
        ``d f / d x`` for ``x = [V, gamma, r, alpha, q]``.
    B : ndarray, shape (n, 5, 1)
        ``d f / d delta_e``.
    """
    t = np.asarray(t, dtype=float)
    x0 = trim.states0(t) if x is None else np.asarray(x, dtype=float)
    A = np.zeros((t.size, 5, 5))
    for j in range(5):
        dx = np.zeros((5, 1))
        dx[j] = _STEP[j]
        fp = planar_pitch_rates(t, x0 + dx, 0.0, trim)
        fm = planar_pitch_rates(t, x0 - dx, 0.0, trim)
        A[:, :, j] = ((fp - fm) / (2 * _STEP[j])).T
    de = 1e-6
    B = ((planar_pitch_rates(t, x0, de, trim) - planar_pitch_rates(t, x0, -de, trim))
         / (2 * de)).T[:, :, None]
    return A, B


@dataclass(frozen=True)
class LinearisationCheck:
    """Result of :func:`linearisation_check` (angles in rad, times in s).

    Attributes
    ----------
    t : ndarray
        Output times.
    nonlinear : ndarray
        ``alpha_perturbed - alpha_nominal`` of the two nonlinear runs.
    full : ndarray
        Five-state Jacobian model's ``d alpha``.
    reduced : ndarray
        Two-state reduced model's ``d alpha``.
    full_rel_diff, reduced_rel_diff : float
        ``max |model - nonlinear| / max |nonlinear|``.
    nominal_drift : float
        Largest ``|alpha_nominal_run - alpha_0|`` (rad): how well the trim keeps the nominal.
    """

    t: FloatArray
    nonlinear: FloatArray
    full: FloatArray
    reduced: FloatArray
    full_rel_diff: float
    reduced_rel_diff: float
    nominal_drift: float


def linearisation_check(model: PitchModel, d_alpha0: float = float(np.deg2rad(0.1)), *,
                        t_end: float | None = None, n_out: int = 2001,
                        rtol: float = 1e-11) -> LinearisationCheck:
    """Compare nonlinear perturbed flight with both linear models along ``model``'s profile.

    Parameters
    ----------
    model : PitchModel
        The reduced model (and, through it, the profile).
    d_alpha0 : float
        Initial angle-of-attack perturbation (rad), default 0.1 deg.
    t_end : float, optional
        End time (s); default the end of the profile.
    n_out : int
        Number of output times.
    rtol : float
        Tolerance of the nonlinear integrations (DOP853).
    """
    trim = PlanarTrim(model.profile)
    p = model.profile
    t_end = float(p.t[-1] if t_end is None else t_end)
    t_out = np.linspace(p.t[0], t_end, n_out)
    x0 = trim.states0(float(p.t[0]))
    scale = np.array([1e3, 1.0, 1e6, 1.0, 1.0])

    def nl_pair(t: float, x: FloatArray) -> FloatArray:
        # nominal and perturbed flights integrated as one system, so that both take the same
        # steps and their truncation errors largely cancel in the difference
        return planar_pitch_rates(t, x.reshape(2, 5).T, 0.0, trim).T.ravel()

    xs = np.concatenate([x0, x0 + np.array([0, 0, 0, d_alpha0, 0])])
    sol = solve_ivp(nl_pair, (p.t[0], t_end), xs, method="DOP853", rtol=rtol,
                    atol=rtol * np.tile(scale, 2) * 1e-3, dense_output=True)
    if sol.status != 0:
        raise RuntimeError(f"nonlinear planar integration failed: {sol.message}")
    y_out = sol.sol(t_out)
    d_nl = y_out[8] - y_out[3]
    drift = float(np.max(np.abs(y_out[3] - trim.alpha0(t_out))))

    # linearise about the flown nominal (not the sampled profile) so that the difference is
    # the linearisation error alone
    grid = p.t[(p.t >= p.t[0]) & (p.t <= t_end)]
    A_full, _ = planar_jacobian(trim, grid, sol.sol(grid)[:5])
    A_spl = CubicSpline(grid, A_full.reshape(grid.size, 25))

    def lin_full(t: float, x: FloatArray) -> FloatArray:
        return A_spl(t).reshape(5, 5) @ x

    def lin_red(t: float, x: FloatArray) -> FloatArray:
        return model.A(t) @ x

    lin_opts = {"method": "DOP853", "rtol": 1e-10, "t_eval": t_out}
    full = solve_ivp(lin_full, (p.t[0], t_end), np.array([0, 0, 0, d_alpha0, 0.0]),
                     atol=1e-10 * abs(d_alpha0) * np.array([1e3, 1, 1e6, 1, 1]),
                     **lin_opts).y[3]
    red = solve_ivp(lin_red, (p.t[0], t_end), np.array([d_alpha0, 0.0]),
                    atol=1e-12 * abs(d_alpha0), **lin_opts).y[0]
    peak = float(np.max(np.abs(d_nl)))
    return LinearisationCheck(
        t=t_out, nonlinear=d_nl, full=full, reduced=red,
        full_rel_diff=float(np.max(np.abs(full - d_nl)) / peak),
        reduced_rel_diff=float(np.max(np.abs(red - d_nl)) / peak),
        nominal_drift=drift,
    )
