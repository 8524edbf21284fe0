r"""Parameter-free parts of the minor-circle LTV model, its parameter scalings and gust input.

Exact split
-----------
:func:`~hypergym.flight.rigid_body.rigid_body_rates` multiplies the aerodynamic force by
``force_scale`` and the aerodynamic moment by ``moment_scale``
(:class:`~hypergym.flight.rigid_body.RigidBodyParams`); thrust, gravity, the gyroscopic term and
the kinematics do not depend on them. The local-coordinate rates
``F(y, u) = local_rates(x(y), xdot)`` are affine in ``xdot`` for fixed ``x`` (the Euler-angle
rows add the body rates to a term linear in the position rate), so ``F`` is affine in both
scales, ``F = F_kin + f F_force + m F_moment``, and so is every central difference of it:

.. math::

    A(f, m) = A_\mathrm{kin} + f A_\mathrm{force} + m A_\mathrm{moment}, \qquad
    A_\mathrm{kin} = A(0, 0),\; A_\mathrm{force} = A(1, 0) - A_\mathrm{kin},\;
    A_\mathrm{moment} = A(0, 1) - A_\mathrm{kin},

and likewise for ``B``, each from :func:`~hypergym.models.minor_circle.local_jacobian` at the
profile's nominal with the steps of :func:`~hypergym.models.minor_circle.minor_circle_ltv`. The
truncation errors of the differences are affine in the scales too and cancel from the split;
what is left is round-off, about ``1e-16 |F| / h`` per entry (``h`` the step,
:data:`~hypergym.models.minor_circle.STEP_SCALE`). The aerodynamic loads do not depend on the
thrust, so the thrust columns of ``B_force`` and ``B_moment`` are set to zero (they hold only
that round-off). ``A_force`` is non-zero only in the ``V, alpha, beta`` rows and ``A_moment``
only in the ``q, p, r`` rows.

Parameter scalings
------------------
:meth:`LTVParts.system` assembles ``A(t)``, ``B(t)``, ``E(t)`` for the scale factors of
:data:`SCALE_NAMES`, each exact for the 6-DoF model linearised about the *held* nominal:

============  ===================================================================================
``density``   air density at every altitude (and its gradient): every aerodynamic term
``force``     the aerodynamic force coefficients ``C_X, C_Y, C_Z`` (all their derivatives)
``moment``    the aerodynamic moment coefficients ``C_l, C_m, C_n``
``inertia``   the inertia tensor, uniformly (``I -> k I``)
``control``   the aerodynamic effect of the deflections: columns ``delta_e, delta_a, delta_r``
============  ===================================================================================

.. math::

    A = A_\mathrm{kin} + \rho_s c_F A_\mathrm{force} + \frac{\rho_s c_M}{k_I} A_\mathrm{moment},
    \qquad
    B = B_\mathrm{kin} + (\rho_s c_F B_\mathrm{force} + \frac{\rho_s c_M}{k_I}
        B_\mathrm{moment})\,\mathrm{diag}(1, c_\delta, c_\delta, c_\delta).

Inertia: ``(k I)^{-1} (M_a - \omega \times k I \omega) = I^{-1} M_a / k - I^{-1}(\omega \times
I \omega)``, so a uniform scaling divides the aerodynamic-moment part by ``k`` and leaves the
gyroscopic term, which sits in ``A_kin``, unchanged (tests: the Jacobian of the vehicle with
``k I``). The control scale acts on the linear model only (the coefficient tables are nonlinear
in ``delta_e``), like ``C_m_delta_e_scale`` of the re-entry environment.

The nominal trajectory is held, as in the re-entry environment: the states and controls about
which the parts are taken are the nominal vehicle's trims, whatever the scales. A scaled vehicle
is not in trim there; the imbalance ``(rho_s c_F - 1) F_force + (rho_s c_M / k_I - 1) F_moment``
at the nominal is a forcing the perturbation model leaves out.

Gust input
----------
Gust vector ``w = [u_g, v_g, w_g, p_g, q_g, r_g]`` (m/s, m/s, m/s, rad/s, rad/s, rad/s), in the
order of :data:`hypergym.turbulence.CHANNELS`. Sign convention: ``w`` is the perturbation of the
*air-relative* motion, so the aerodynamics see the airspeed ``V + u_g``, sideslip
``beta + v_g / V``, angle of attack ``alpha + w_g / V`` and body rates ``p + p_g``, ``q + q_g``,
``r + r_g``, as in the re-entry environment (``alpha_g = w_g / V``). Flipping the sign of all six
channels of a Dryden field (the wind velocity and its gradients) gives this vector, and the
Dryden relations ``q_g = -d w_g / dx``, ``r_g = d v_g / dx`` hold for it unchanged, so the output
of :class:`hypergym.turbulence.DrydenGenerator` or
:mod:`hypergym.envs.gusts` can be fed in directly.

Kinematics, gravity, thrust and the gyroscopic term see the body's motion. So a gust changes
only the aerodynamic force and moment, and the local rates see that change through the body's
own kinematic map ``L(x)``, the linear part of
:func:`~hypergym.flight.rigid_body.local_rates` at the body state:

.. math::

    \delta\dot y = A\,\delta y + B\,\delta u + E\,w, \qquad
    E = L(x) \frac{\partial \dot x_\mathrm{aero}}{\partial(V_a, \beta_a, \alpha_a, p_a, q_a, r_a)}
        \mathrm{diag}(1, 1/V, 1/V, 1, 1, 1),

with ``\dot x_aero`` the aerodynamic parts of ``vdot`` (force over mass) and ``omega dot``
(``I^{-1}`` times the moment), differenced over the air-relative variables with the steps of
``local_jacobian``, with ``E = rho_s c_F E_force + (rho_s c_M / k_I) E_moment``. This is not the
aerodynamic part of the ``V, beta, alpha, p, q, r`` columns of ``A``: those also carry the change
of ``L`` with the body's own velocity. In the moment rows (``q, p, r``), where ``L`` is the
identity, the two agree; in the force rows they differ by the rotation of the aerodynamic force
into the body's flight path, for example ``E[V, w_g] = A_aero[V, alpha] / V + lift / (m V)``
(an up-gust tilts the lift forward) and, in the ``alpha`` row, by ``alpha_dot_aero / V`` in the
``u_g`` column (the turning rate ``F_n / (m V)`` has the body's ``V`` in its denominator, not
the airspeed), half of the airspeed term. The tests check ``E`` against the rates of the 6-DoF
model with the aerodynamics evaluated at the air-relative motion and the body's kinematics.
Not modelled: the ``C_alpha_dot`` -like lag terms (the model has none) and the gust gradient
across the span beyond ``p_g, q_g, r_g``.

Blocks
------
``"long"``: states ``(V, alpha, q, theta)``, inputs ``[T, delta_e]``, gusts ``[u_g, w_g, q_g]``;
``"lat"``: ``(beta, p, r, phi)``, ``[delta_a, delta_r]``, ``[v_g, p_g, r_g]``; ``"coupled"``:
the 8 states of :attr:`~hypergym.models.minor_circle.MinorCircleLTV.A8`, all four inputs and all
six gusts; ``"full"``: all 12 states. Between the grid points every part is a cubic spline over
``profile.t``, as in :meth:`~hypergym.models.minor_circle.MinorCircleLTV.matrices` (splines are
linear in their data, so splining the parts and assembling equals splining the assembly).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline

from hypergym.flight.rigid_body import (
    RigidBodyParams,
    from_local,
    local_rates,
    rigid_body_rates,
    to_local,
)
from hypergym.models.local_linearisation import STEP_SCALE, local_jacobian
from hypergym.models.minor_circle_model import check_times
from hypergym.trajectories.minor_circle import MinorCircleProfile

__all__ = [
    "BLOCKS",
    "GUST_STATES",
    "SCALE_NAMES",
    "LTVParts",
    "check_scales",
    "combine_parts",
    "minor_circle_parts",
]

FloatArray = NDArray[np.float64]

SCALE_NAMES = ("density", "force", "moment", "inertia", "control")
"""Scale factors of :meth:`LTVParts.system` (module notes)."""
GUST_STATES = (0, 4, 1, 5, 2, 6)
"""Local states whose air-relative values gusts ``u, v, w, p, q, r`` shift: V, beta, alpha,
p, q, r."""
BLOCKS = {"long": (slice(0, 4), slice(0, 2), np.array([0, 2, 4])),
          "lat": (slice(4, 8), slice(2, 4), np.array([1, 3, 5])),
          "coupled": (slice(0, 8), slice(0, 4), np.arange(6)),
          "full": (slice(0, 12), slice(0, 4), np.arange(6))}
"""Rows (states), input columns and gust columns of each block."""


def check_scales(**scales: ArrayLike) -> dict[str, FloatArray]:
    """Validate scale factors (keywords of :data:`SCALE_NAMES`) and return them as arrays.

    Every factor must be finite and ``>= 0``; ``inertia`` must be ``> 0``. Arrays broadcast.

    Raises
    ------
    ValueError
        Naming the factor and the offending value.
    """
    out = {}
    for name, value in scales.items():
        if name not in SCALE_NAMES:
            raise ValueError(f"unknown scale factor {name!r}; known: {SCALE_NAMES}")
        a = np.asarray(value, dtype=float)
        low_ok = a > 0 if name == "inertia" else a >= 0
        bad = ~(np.isfinite(a) & low_ok)
        if np.any(bad):
            rule = "> 0" if name == "inertia" else ">= 0"
            raise ValueError(f"{name} scale must be finite and {rule}, got "
                             f"{a[bad].flat[0]!r}")
        out[name] = a
    return out


@dataclass(frozen=True, eq=False)
class LTVParts:
    """Parameter-free parts of ``A``, ``B`` and ``E`` on a profile grid (module notes).

    Parameters
    ----------
    profile : MinorCircleProfile
        The held nominal; the grid is ``profile.t``.
    A_kin, A_force, A_moment : ndarray, shape (n, 12, 12)
        Parts of the local-coordinate state matrix (1/s, SI units).
    B_kin, B_force, B_moment : ndarray, shape (n, 12, 4)
        Parts of the input matrix for ``[T (N), delta_e, delta_a, delta_r (rad)]``.
    E_force, E_moment : ndarray, shape (n, 12, 6)
        Parts of the gust input matrix for ``[u_g, v_g, w_g (m/s), p_g, q_g, r_g (rad/s)]``
        (there is no kinematic part).
    """

    profile: MinorCircleProfile
    A_kin: FloatArray
    A_force: FloatArray
    A_moment: FloatArray
    B_kin: FloatArray
    B_force: FloatArray
    B_moment: FloatArray
    E_force: FloatArray
    E_moment: FloatArray

    @property
    def t(self) -> FloatArray:
        """Time grid (s)."""
        return self.profile.t

    @cached_property
    def _spline(self) -> CubicSpline:
        parts = (self.A_kin, self.A_force, self.A_moment, self.B_kin, self.B_force,
                 self.B_moment, self.E_force, self.E_moment)
        n = len(self.t)
        return CubicSpline(self.t, np.concatenate([p.reshape(n, -1) for p in parts], axis=1),
                           axis=0)

    def _parts_at(self, t: ArrayLike | None) -> tuple[FloatArray, ...]:
        if t is None:
            return (self.A_kin, self.A_force, self.A_moment, self.B_kin, self.B_force,
                    self.B_moment, self.E_force, self.E_moment)
        tt = check_times(t, self.t)
        flat = np.asarray(self._spline(tt))
        sizes = (144, 144, 144, 48, 48, 48, 72, 72)
        shapes = ((12, 12),) * 3 + ((12, 4),) * 3 + ((12, 6),) * 2
        bounds = np.cumsum((0, *sizes))
        return tuple(flat[..., a:b].reshape(*tt.shape, *s)
                     for a, b, s in zip(bounds[:-1], bounds[1:], shapes, strict=True))

    def system(self, t: ArrayLike | None = None, block: str = "full", *,
               density: ArrayLike = 1.0, force: ArrayLike = 1.0, moment: ArrayLike = 1.0,
               inertia: ArrayLike = 1.0, control: ArrayLike = 1.0
               ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``A``, ``B`` and ``E`` for scale factors, at times ``t`` or on the grid.

        Parameters
        ----------
        t : array_like, optional
            Times (s) within ``[t[0], t[-1]]`` (cubic splines of the parts); default the grid
            ``profile.t`` itself (the parts as computed, no spline).
        block : {"long", "lat", "coupled", "full"}
            States, inputs and gust channels kept (module notes, :data:`BLOCKS`).
        density, force, moment, inertia, control : array_like
            Scale factors (-) of :data:`SCALE_NAMES`, broadcast against ``t`` (for example one
            per environment with a scalar ``t``). Finite, ``>= 0``; ``inertia > 0``.

        Returns
        -------
        A : ndarray, shape ``shape + (n, n)``
            1/s.
        B : ndarray, shape ``shape + (n, m)``
            Per second per input unit (N or rad).
        E : ndarray, shape ``shape + (n, g)``
            Per second per gust unit (m/s or rad/s).

        Here ``shape`` is the broadcast shape of ``t`` (or ``(len(profile.t),)``) and the
        factors.

        Raises
        ------
        ValueError
            For a bad scale factor (named), an unknown block or a time outside the profile.
        """
        if block not in BLOCKS:
            raise ValueError(f"unknown block {block!r}; known: {sorted(BLOCKS)}")
        rows, cols, gust = BLOCKS[block]
        return combine_parts(self.parts_at(t, rows, cols, gust), np.arange(4)[cols],
                             density=density, force=force, moment=moment, inertia=inertia,
                             control=control)

    def parts_at(self, t: ArrayLike | None, rows: Any = slice(None), inputs: Any = slice(None),
                 gusts: Any = slice(None)) -> tuple[FloatArray, ...]:
        """The eight parts at times ``t`` (or on the grid), restricted to a block.

        Parameters
        ----------
        t : array_like, optional
            Times (s), as for :meth:`system`.
        rows : index
            States kept (of the 12), rows and columns of the ``A`` parts.
        inputs, gusts : index
            Columns kept of ``[T, delta_e, delta_a, delta_r]`` and of the six gust channels.

        Returns
        -------
        tuple of ndarray
            ``A_kin, A_force, A_moment, B_kin, B_force, B_moment, E_force, E_moment`` (units
            of the attributes), each value that of the whole part at the same time.
        """
        Ak, Af, Am, Bk, Bf, Bm, Ef, Em = (p[..., rows, :] for p in self._parts_at(t))
        return (Ak[..., rows], Af[..., rows], Am[..., rows], Bk[..., inputs], Bf[..., inputs],
                Bm[..., inputs], Ef[..., gusts], Em[..., gusts])

    def matrices(self, t: ArrayLike, block: str = "coupled", **scales: ArrayLike
                 ) -> tuple[FloatArray, FloatArray]:
        """``A(t)``, ``B(t)`` like :meth:`MinorCircleLTV.matrices`, with scale factors.

        Keywords are the scale factors of :meth:`system`; with none this equals
        :meth:`~hypergym.models.minor_circle.MinorCircleLTV.matrices` to round-off.
        """
        A, B, _ = self.system(t, block, **scales)
        return A, B

    def gust_matrix(self, t: ArrayLike, block: str = "coupled", **scales: ArrayLike
                    ) -> FloatArray:
        """``E(t)`` (per second per m/s or rad/s of gust), scale factors as in :meth:`system`."""
        return self.system(t, block, **scales)[2]


def combine_parts(parts: tuple[FloatArray, ...], input_columns: ArrayLike, *,
                  density: ArrayLike = 1.0, force: ArrayLike = 1.0, moment: ArrayLike = 1.0,
                  inertia: ArrayLike = 1.0, control: ArrayLike = 1.0
                  ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``A``, ``B`` and ``E`` from the parts (:meth:`LTVParts.parts_at`) and scale factors.

    The exact affine dependence on the scale factors of :data:`SCALE_NAMES`: the force parts
    scale with ``density * force``, the moment parts with ``density * moment / inertia``, and
    the control-surface columns of ``B`` with ``control`` besides (the thrust column not).

    Parameters
    ----------
    parts : tuple of ndarray
        The eight parts, with leading shape ``shape``.
    input_columns : array_like of int
        Which of ``[T, delta_e, delta_a, delta_r]`` the columns of the ``B`` parts are.
    density, force, moment, inertia, control : array_like
        Scale factors (-), broadcast against ``shape``; validated.

    Returns
    -------
    A, B, E : ndarray
        As :meth:`LTVParts.system` returns them.
    """
    s = check_scales(density=density, force=force, moment=moment, inertia=inertia,
                     control=control)
    cf = s["density"] * s["force"]
    cm = s["density"] * s["moment"] / s["inertia"]
    Ak, Af, Am, Bk, Bf, Bm, Ef, Em = parts
    cf_, cm_ = cf[..., None, None], cm[..., None, None]
    col = np.ones((*s["control"].shape, 4))
    col[..., 1:] = s["control"][..., None]
    col = col[..., None, np.asarray(input_columns)]
    A = Ak + cf_ * Af + cm_ * Am
    B = Bk + (cf_ * Bf + cm_ * Bm) * col
    E = cf_ * Ef + cm_ * Em
    return np.asarray(A), np.asarray(B), np.asarray(E)


def _gust_parts(y: FloatArray, u: FloatArray, params: RigidBodyParams
                ) -> tuple[FloatArray, FloatArray]:
    """``E_force``, ``E_moment`` (n, 12, 6): aerodynamic rates over the air-relative motion."""
    n = len(y)
    V = y[:, 0]
    k = STEP_SCALE
    rate = k["rate_hat"] * 2 * V / params.vehicle.reference_length
    ang = np.full_like(V, k["angle"])
    h = np.stack([k["speed"] * V, ang, ang, rate, rate, rate], axis=-1)  # (n, 6)
    shift = np.zeros((n, 6, 12))
    shift[:, np.arange(6), list(GUST_STATES)] = h
    y_air = np.concatenate([y[:, None] + shift, y[:, None] - shift], axis=1)  # (n, 12, 12)
    x_air = from_local(y_air, params.planet)
    U = np.repeat(u[:, None], 12, axis=1)

    def xdot(f: float, m: float) -> FloatArray:
        return rigid_body_rates(0.0, x_air, U, replace(params, force_scale=f, moment_scale=m))

    kin = xdot(0.0, 0.0)
    x_body = np.repeat(from_local(y, params.planet)[:, None], 6, axis=1)
    zero = local_rates(x_body, np.zeros_like(x_body), params.planet)
    per_unit = np.stack([np.ones_like(V), 1 / V, 1 / V, np.ones_like(V), np.ones_like(V),
                         np.ones_like(V)], axis=-1)
    out = []
    for f, m in ((1.0, 0.0), (0.0, 1.0)):
        aero = xdot(f, m) - kin
        d = (aero[:, :6] - aero[:, 6:]) / (2 * h[..., None])  # d xdot_aero / d air var
        E = local_rates(x_body, d, params.planet) - zero  # (n, 6, 12)
        out.append(np.asarray((E * per_unit[..., None]).transpose(0, 2, 1)))
    return out[0], out[1]


def minor_circle_parts(profile: MinorCircleProfile) -> LTVParts:
    """Split the profile's LTV model into its parameter-free parts (see the module notes).

    Parameters
    ----------
    profile : MinorCircleProfile
        The trimmed nominal, held.

    Returns
    -------
    LTVParts
        With no scale factors, ``A_kin + A_force + A_moment`` is the ``A`` of
        :func:`~hypergym.models.minor_circle.minor_circle_ltv` to finite-difference round-off.
    """
    params = RigidBodyParams(profile.vehicle, profile.planet, profile.atmosphere)
    y = to_local(profile.states, profile.planet)
    u = np.asarray(profile.control, dtype=float)
    A0, B0 = local_jacobian(y, u, replace(params, force_scale=0.0, moment_scale=0.0))
    Af, Bf = local_jacobian(y, u, replace(params, force_scale=1.0, moment_scale=0.0))
    Am, Bm = local_jacobian(y, u, replace(params, force_scale=0.0, moment_scale=1.0))
    Bf, Bm = Bf - B0, Bm - B0
    Bf[..., 0] = 0.0  # the aerodynamics do not depend on the thrust (only round-off was here)
    Bm[..., 0] = 0.0
    Ef, Em = _gust_parts(y, u, params)
    return LTVParts(profile, A0, Af - A0, Am - A0, B0, Bf, Bm, Ef, Em)
