r"""Stability of slowly varying oscillations (R section 6).

The amplitude-decay criterion, its form for a vector system's modes, and the critical altitude
of a steep entry.

For ``y'' + omega_1 y' + omega_0 y = 0`` the Liouville substitution
``y = z exp(-1/2 int omega_1)`` gives ``z'' + Omega z = 0`` with
``Omega = omega_0 - omega_1^2/4 - omega_1'/2`` (R eq. 6.2-6.3). Where ``Omega > 0`` the GMS
(Liouville-Green) amplitude of ``y`` is ``Omega^{-1/4} exp(-1/2 int omega_1)``, so

.. math::

    \frac{d}{dx}\ln(\text{amplitude}) = -\frac{\Omega'}{4\Omega} - \frac{\omega_1}{2},

and the oscillation decays where ``Omega > 0`` and ``Omega'/Omega > -2 omega_1`` (R 6.4).

Steep entry, isothermal atmosphere (R 6.5-6.26). With ``rho = rho_0 exp(Lambda xi)``,
``Lambda = -beta L sin(gamma_0) > 0`` and gravity neglected, ``delta = delta_0 exp(Lambda xi)``,
``V'/V = -delta C_D``, so ``omega_1 = delta g_1`` with

.. math:: g_1 = C_{L\alpha} - C_D - \sigma(C_{m\dot\alpha} + C_{mq})

(R 6.23), while ``Omega = delta g_2 + delta^2 g_3`` to leading orders, so
``Omega'/Omega = kappa Lambda`` with ``kappa`` between 1 (the ``delta g_2`` term dominates, as
it does for the Shuttle) and 2 (the ``delta^2`` term dominates). The criterion becomes
``kappa Lambda > -2 delta_0 g_1 exp(Lambda xi)``: always met when ``g_1 > 0``; when
``g_1 < 0`` it fails past the critical distance

.. math:: \xi_c = \frac{1}{\Lambda}\ln\frac{-\kappa\Lambda}{2\delta_0 g_1},

and on the straight path ``h = h_0 + L \xi \sin\gamma_0`` below the critical altitude

.. math:: h_c = \frac{1}{\beta}\ln\frac{g_1 \rho_s S}{\kappa \beta m \sin\gamma_0}.

The source's (6.25) reads ``ln(-Lambda / (delta_0 g_1))``, which is this with ``kappa = 2``;
this module computes ``kappa`` from the coefficients instead of assuming it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from controllers.gms.clock import FloatArray, grid_derivative

__all__ = [
    "AmplitudeCriterion",
    "SteepEntryStability",
    "amplitude_criterion",
    "modal_growth",
    "steep_entry_stability",
]



@dataclass(frozen=True)
class AmplitudeCriterion:
    """The amplitude-decay criterion along a grid.

    Attributes
    ----------
    x : ndarray
        Grid.
    Omega : ndarray
        Liouville invariant ``omega_0 - omega_1^2/4 - omega_1'/2``.
    growth_rate : ndarray
        ``d ln(amplitude)/dx = -Omega'/(4 Omega) - omega_1/2`` (NaN where ``Omega <= 0``).
    decaying : ndarray of bool
        Where the criterion holds (``Omega > 0`` and ``Omega'/Omega > -2 omega_1``).
    onsets : ndarray
        Grid points (linearly interpolated) where the amplitude starts to grow.
    """

    x: FloatArray
    Omega: FloatArray
    growth_rate: FloatArray
    decaying: NDArray[np.bool_]
    onsets: FloatArray


def _as_grid(x: ArrayLike, *arrays: ArrayLike) -> list[FloatArray]:
    xs = np.asarray(x, dtype=float)
    if xs.ndim != 1 or xs.size < 5:
        raise ValueError(f"grid must be 1-D with at least 5 points, got shape {xs.shape}")
    if not np.all(np.isfinite(xs)) or np.any(np.diff(xs) <= 0):
        raise ValueError("grid must be finite and strictly increasing")
    out = [xs]
    for i, a in enumerate(arrays):
        arr = np.asarray(a, dtype=float)
        if arr.shape != xs.shape:
            raise ValueError(f"coefficient {i} has shape {arr.shape}, grid has {xs.shape}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"coefficient {i} contains NaN or inf")
        out.append(arr)
    return out


def amplitude_criterion(x: ArrayLike, omega1: ArrayLike, omega0: ArrayLike) -> AmplitudeCriterion:
    """Evaluate the amplitude-decay criterion (R 6.4) along a grid.

    Parameters
    ----------
    x : array_like
        Strictly increasing grid (the independent variable, e.g. ``xi``).
    omega1, omega0 : array_like
        Coefficients sampled on ``x``.

    Returns
    -------
    AmplitudeCriterion
    """
    xs, w1, w0 = _as_grid(x, omega1, omega0)
    Omega = w0 - w1**2 / 4 - np.gradient(w1, xs, edge_order=2) / 2
    with np.errstate(divide="ignore", invalid="ignore"):
        rate = np.where(Omega > 0,
                        -np.gradient(Omega, xs, edge_order=2) / (4 * Omega) - w1 / 2, np.nan)
    decaying = (Omega > 0) & (rate < 0)
    g = np.where(np.isnan(rate), 0.0, rate)
    idx = np.nonzero((g[:-1] < 0) & (g[1:] >= 0))[0]
    onsets = xs[idx] - g[idx] * (xs[idx + 1] - xs[idx]) / (g[idx + 1] - g[idx])
    return AmplitudeCriterion(xs, Omega, rate, decaying, onsets)


def modal_growth(t: ArrayLike, contributions: ArrayLike, output: int) -> FloatArray:
    r"""The amplitude-decay criterion of each mode of a vector GMS solution, in one output.

    Mode ``j`` contributes :math:`c_j(t)\, v_j(t)\, e^{\int \lambda_j}` (a column of
    :attr:`~controllers.gms.GMSLinearSolution.contributions`); its amplitude in output ``k``
    is the modulus of component ``k``, which the fast phase does not change, so its growth
    rate

    .. math:: g_j(t) = \frac{d}{dt} \ln |c_j v_{j,k}| + \mathrm{Re}\,\lambda_j

    is the frozen decay rate plus the slow variation of the amplitude and of the mode shape.
    The mode decays in that output where ``g_j < 0``: R 6.4's criterion for a scalar
    equation's single output, for a vector system's modes.

    Parameters
    ----------
    t : array_like, shape (N,)
        The solution's grid.
    contributions : array_like of complex, shape (N, n, n)
        ``contributions[i, j]``: mode ``j``'s term (a state vector) at ``t[i]``.
    output : int
        The state whose amplitude is measured.

    Returns
    -------
    ndarray, shape (N, n)
        ``g_j(t)`` (1/units of ``t``); NaN where the term is NaN (past a turning point) or
        zero (a mode the initial state does not excite).

    Raises
    ------
    ValueError
        For shapes that do not match, or an output outside the states.
    """
    tt = np.asarray(t, dtype=float)
    c = np.asarray(contributions)
    if c.ndim != 3 or c.shape[0] != tt.size or c.shape[1] != c.shape[2]:
        raise ValueError(f"contributions must be (N, n, n) on the grid of {tt.size} points, "
                         f"got {c.shape}")
    if not (isinstance(output, int | np.integer) and 0 <= output < c.shape[2]):
        raise ValueError(f"output={output!r} must be a state index in 0..{c.shape[2] - 1}")
    with np.errstate(divide="ignore", invalid="ignore"):
        log_amp = np.log(np.abs(c[:, :, output]))
    log_amp[~np.isfinite(log_amp)] = np.nan
    return np.asarray(grid_derivative(log_amp, tt), dtype=float)


@dataclass(frozen=True)
class SteepEntryStability:
    """Closed-form stability estimates of a steep entry (R 6.23-6.26), SI units.

    Attributes
    ----------
    g1 : float
        ``C_La - C_D - sigma (C_madot + C_mq)`` (-): stable for every altitude when positive.
    Lambda : float
        ``-beta L sin(gamma_0)`` (1/xi), positive in descent.
    delta0 : float
        ``rho(h_0) S L / (2 m)`` (-) at the start of the path.
    kappa : float
        ``Omega'/(Lambda Omega)`` used (1 to 2).
    xi_c : float
        Critical distance (reference lengths from the start); ``inf`` when ``g1 >= 0``.
    h_c : float
        Critical altitude (m); ``-inf`` when ``g1 >= 0``.
    """

    g1: float
    Lambda: float
    delta0: float
    kappa: float
    xi_c: float
    h_c: float

    @property
    def stable(self) -> bool:
        """Whether the oscillation decays at every altitude (``g1 > 0``)."""
        return self.g1 > 0


def steep_entry_stability(*, C_L_alpha: float, C_D: float, C_m_alpha_dot: float,
                          C_m_q: float, sigma: float, beta: float, rho_s: float,
                          reference_area: float, reference_length: float, mass: float,
                          flight_path_angle: float, h0: float,
                          kappa: float = 1.0) -> SteepEntryStability:
    """Critical distance and altitude of a steep entry in an isothermal atmosphere.

    Parameters
    ----------
    C_L_alpha, C_D : float
        Lift slope (1/rad) and drag coefficient (-) at trim.
    C_m_alpha_dot, C_m_q : float
        Pitch damping derivatives (1/rad, per ``L/V`` rates).
    sigma : float
        ``m L^2 / I_y`` (-).
    beta : float
        Inverse scale height (1/m).
    rho_s : float
        Density at zero altitude (kg/m^3).
    reference_area, reference_length, mass : float
        ``S`` (m^2), ``L`` (m), ``m`` (kg).
    flight_path_angle : float
        Constant path angle ``gamma_0`` (rad), negative.
    h0 : float
        Altitude where ``xi = 0`` (m).
    kappa : float
        ``Omega'/(Lambda Omega)``, 1 when ``delta g_2`` dominates ``Omega`` (default), 2 for
        the source's form.

    Returns
    -------
    SteepEntryStability
    """
    if not flight_path_angle < 0:
        raise ValueError(f"flight_path_angle {flight_path_angle!r} rad must be negative")
    if not 1.0 <= kappa <= 2.0:
        raise ValueError(f"kappa {kappa!r} must lie in [1, 2]")
    g1 = C_L_alpha - C_D - sigma * (C_m_alpha_dot + C_m_q)
    Lam = -beta * reference_length * np.sin(flight_path_angle)
    delta0 = rho_s * np.exp(-beta * h0) * reference_area * reference_length / (2 * mass)
    if g1 >= 0:
        return SteepEntryStability(g1, Lam, delta0, kappa, np.inf, -np.inf)
    xi_c = np.log(-kappa * Lam / (2 * delta0 * g1)) / Lam
    h_c = np.log(g1 * rho_s * reference_area
                 / (kappa * beta * mass * np.sin(flight_path_angle))) / beta
    return SteepEntryStability(g1, float(Lam), float(delta0), kappa, float(xi_c), float(h_c))
