r"""The LTV model along the accelerating minor-circle program (R 2.3.2): blocks and coupling.

:func:`minor_circle_ltv` linearises the 6-DoF model about the trims of a
:class:`~hypergym.trajectories.MinorCircleProfile` with the central differences of
:mod:`hypergym.models.local_linearisation` (steps and accuracy there);
:class:`MinorCircleLTV` holds the matrices on the profile grid, their blocks, the frozen
characteristic polynomials, the coupling measures and the splines between the trims.
:mod:`hypergym.models.minor_circle` re-exports the names.

Blocks
------
``u = delta V`` (m/s); angles in rad; rates are perturbations of the inertial body rates
(rad/s); ``theta, phi, psi`` are Euler angles relative to the local north-east-down frame.
The longitudinal block is ``(u, alpha, q, theta)``, the lateral ``(beta, p, r, phi)``; the
8 x 8 ``A8`` holds both with their coupling, and the full ``A`` adds heading, altitude,
latitude and longitude (which the decoupled blocks drop). ``w_long``, ``w_lat`` are the
coefficients of the frozen characteristic polynomials ``det(k I - A_block(t)) =
sum_i w_i(t) k^i`` (``w_4 = 1``), the ``w_i`` of R eq. 2.33 and theory sec. 3, per second or,
with :meth:`MinorCircleLTV.in_airseconds`, per airsecond.

The coupling on a circle is measured on the nondimensional system (``u/V``, rates times
``L/(2V)``, time in airseconds): the norm ratios ``||A_long,lat|| / ||A_long||`` and
``||A_lat,long|| / ||A_lat||`` (2-norms) and the largest shift of the eigenvalues of ``A8``
against the decoupled blocks, relative to the spectral radius. On the great circle the flight
is symmetric and the blocks decouple exactly. On banked circles the largest term is the Euler
kinematics ``theta' = q cos(phi) - r sin(phi)``: near 90 deg of bank the yaw rate, not the
pitch rate, moves the pitch attitude, so ``||A_long,lat|| / ||A_long||`` reaches 1; the short
period and Dutch roll move little, the slow modes (phugoid, spiral) a lot.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline
from scipy.optimize import linear_sum_assignment

from hypergym.flight.rigid_body import RigidBodyParams, to_local
from hypergym.models.local_linearisation import local_jacobian
from hypergym.trajectories.minor_circle import MinorCircleProfile

__all__ = ["LATERAL", "LONGITUDINAL", "MinorCircleLTV", "check_times", "minor_circle_ltv"]

FloatArray = NDArray[np.float64]

LONGITUDINAL = ("V", "alpha", "q", "theta")
"""States of the longitudinal block (indices 0-3 of the local state)."""
LATERAL = ("beta", "p", "r", "phi")
"""States of the lateral block (indices 4-7)."""


@dataclass(frozen=True, eq=False)
class MinorCircleLTV:
    """The LTV model along a profile (see the module notes).

    Parameters
    ----------
    profile : MinorCircleProfile
        The nominal.
    A : ndarray, shape (n, 12, 12)
        Coupled local-coordinate state matrices (1/s, SI units) on ``profile.t``.
    B : ndarray, shape (n, 12, 4)
        Input matrices for ``[T, delta_e, delta_a, delta_r]`` (SI).
    """

    profile: MinorCircleProfile
    A: FloatArray
    B: FloatArray

    @property
    def t(self) -> FloatArray:
        """Time grid (s)."""
        return self.profile.t

    @property
    def t_star(self) -> FloatArray:
        """Time grid in airseconds ``t* = int 2V/L dt``."""
        return self.profile.t_star

    @property
    def s(self) -> FloatArray:
        """Speed ratio on the grid (-)."""
        return self.profile.s

    @property
    def A8(self) -> FloatArray:
        """Coupled ``(u, alpha, q, theta, beta, p, r, phi)`` matrix (n, 8, 8)."""
        return self.A[:, :8, :8]

    @property
    def A_long(self) -> FloatArray:
        """Longitudinal block (n, 4, 4)."""
        return self.A[:, 0:4, 0:4]

    @property
    def A_lat(self) -> FloatArray:
        """Lateral block (n, 4, 4)."""
        return self.A[:, 4:8, 4:8]

    @property
    def A_long_lat(self) -> FloatArray:
        """Effect of the lateral states on the longitudinal rates (n, 4, 4)."""
        return self.A[:, 0:4, 4:8]

    @property
    def A_lat_long(self) -> FloatArray:
        """Effect of the longitudinal states on the lateral rates (n, 4, 4)."""
        return self.A[:, 4:8, 0:4]

    @property
    def B_long(self) -> FloatArray:
        """Longitudinal inputs ``[T, delta_e]`` (n, 4, 2)."""
        return self.B[:, 0:4, 0:2]

    @property
    def B_lat(self) -> FloatArray:
        """Lateral inputs ``[delta_a, delta_r]`` (n, 4, 2)."""
        return self.B[:, 4:8, 2:4]

    @staticmethod
    def _charpoly(A: FloatArray) -> FloatArray:
        return np.array([np.poly(a)[::-1] for a in A])

    @cached_property
    def w_long(self) -> FloatArray:
        """``w_0 .. w_4`` of ``det(k I - A_long)`` (n, 5), per second powers."""
        return self._charpoly(self.A_long)

    @cached_property
    def w_lat(self) -> FloatArray:
        """``w_0 .. w_4`` of ``det(k I - A_lat)`` (n, 5)."""
        return self._charpoly(self.A_lat)

    @property
    def airsecond_factor(self) -> FloatArray:
        """``dt / dt* = L / (2V)`` (s per airsecond) on the grid."""
        return self.profile.vehicle.reference_length / (2 * self.profile.speed)

    def in_airseconds(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """``A(t*) = A L/(2V)``, ``B L/(2V)`` and the ``w_i`` per airsecond.

        Returns
        -------
        A, B : ndarray
            ``d(delta y)/dt* = A delta y + B delta u`` with the same states and inputs.
        w_long, w_lat : ndarray, shape (n, 5)
            ``w_i (L/2V)^(4-i)``.
        """
        f = self.airsecond_factor
        powers = f[:, None] ** (4 - np.arange(5))[None, :]
        return (self.A * f[:, None, None], self.B * f[:, None, None], self.w_long * powers,
                self.w_lat * powers)

    @property
    def scaled_A8(self) -> FloatArray:
        """``A8`` of the nondimensional states ``u/V``, rates ``x L/(2V)``, per airsecond."""
        f = self.airsecond_factor
        V = self.profile.speed
        d = np.stack([1 / V, np.ones_like(V), f, np.ones_like(V), np.ones_like(V), f, f,
                      np.ones_like(V)], axis=-1)
        return self.A8 * d[:, :, None] / d[:, None, :] * f[:, None, None]

    def coupling(self) -> dict[str, FloatArray]:
        """Coupling measures along the profile (see the module notes), each (n,)."""
        A = self.scaled_A8
        nrm = np.linalg.norm
        long_lat = nrm(A[:, 0:4, 4:8], 2, axis=(1, 2)) / nrm(A[:, 0:4, 0:4], 2, axis=(1, 2))
        lat_long = nrm(A[:, 4:8, 0:4], 2, axis=(1, 2)) / nrm(A[:, 4:8, 4:8], 2, axis=(1, 2))
        shift = np.empty(len(A))
        for k, a in enumerate(A):
            lam = np.linalg.eigvals(a)
            mu = np.concatenate([np.linalg.eigvals(a[:4, :4]), np.linalg.eigvals(a[4:, 4:])])
            cost = np.abs(lam[:, None] - mu[None, :])
            i, j = linear_sum_assignment(cost)
            shift[k] = cost[i, j].max() / np.abs(lam).max()
        return {"long_from_lat": long_lat, "lat_from_long": lat_long,
                "eigenvalue_shift": shift}

    @cached_property
    def _splines(self) -> tuple[CubicSpline, CubicSpline]:
        return (CubicSpline(self.t, self.A, axis=0), CubicSpline(self.t, self.B, axis=0))

    def matrices(self, t: ArrayLike, block: str = "coupled") -> tuple[FloatArray, FloatArray]:
        """``A(t)`` and ``B(t)`` between the grid points: cubic splines over ``profile.t``.

        This is the model every environment and design uses between the trims.

        Parameters
        ----------
        t : array_like
            Times (s) within ``[t[0], t[-1]]``.
        block : {"long", "lat", "coupled", "full"}
            ``"long"``: ``(u, alpha, q, theta)`` with inputs ``[T, delta_e]``; ``"lat"``:
            ``(beta, p, r, phi)`` with ``[delta_a, delta_r]``; ``"coupled"``: the 8 states of
            :attr:`A8` with all four inputs; ``"full"``: all 12 states.

        Returns
        -------
        A, B : ndarray, shapes ``t.shape + (n, n)`` and ``t.shape + (n, m)``
            1/s and SI input units per second.

        Raises
        ------
        ValueError
            For an unknown block or a time outside the profile.
        """
        blocks = {"long": (slice(0, 4), slice(0, 2)), "lat": (slice(4, 8), slice(2, 4)),
                  "coupled": (slice(0, 8), slice(0, 4)), "full": (slice(0, 12), slice(0, 4))}
        if block not in blocks:
            raise ValueError(f"unknown block {block!r}; known: {sorted(blocks)}")
        tt = check_times(t, self.t)
        rows, cols = blocks[block]
        sa, sb = self._splines
        return (np.asarray(sa(tt))[..., rows, rows], np.asarray(sb(tt))[..., rows, cols])

    def eigenvalues(self, block: str = "long") -> FloatArray:
        """Frozen eigenvalues (n, 4) of a block (``"long"`` or ``"lat"``) or (n, 8) of A8."""
        mats = {"long": self.A_long, "lat": self.A_lat, "coupled": self.A8}[block]
        return np.array([np.linalg.eigvals(a) for a in mats])


def check_times(t: ArrayLike, grid: FloatArray) -> FloatArray:
    """``t`` as a float array, checked to be finite and within ``[grid[0], grid[-1]]`` (s).

    Raises
    ------
    ValueError
        Naming the range and the offending times.
    """
    tt = np.asarray(t, dtype=float)
    lo, hi = float(grid[0]), float(grid[-1])
    if not np.all(np.isfinite(tt)) or tt.min(initial=lo) < lo - 1e-9 * max(1.0, hi) or \
            tt.max(initial=hi) > hi * (1 + 1e-12) + 1e-9:
        raise ValueError(f"times must be finite and within the profile [{lo}, {hi}] s "
                         f"(got {tt.min(initial=lo)} to {tt.max(initial=hi)})")
    return tt


def minor_circle_ltv(profile: MinorCircleProfile) -> MinorCircleLTV:
    """Linearise the 6-DoF model about a profile's trims (see the module notes).

    Parameters
    ----------
    profile : MinorCircleProfile
        The trimmed nominal.

    Returns
    -------
    MinorCircleLTV
    """
    params = RigidBodyParams(profile.vehicle, profile.planet, profile.atmosphere)
    y = to_local(profile.states, profile.planet)
    A, B = local_jacobian(y, profile.control, params)
    return MinorCircleLTV(profile, A, B)
