r"""The generic hypersonic vehicle of the minor-circle study (SBIR report, appendix A).

Data and where each number comes from
-------------------------------------
From the SBIR report (``000``), appendix A and section 2.3 (after Drummond):

* delta planform, leading-edge sweep 75 deg, diamond cross-section, spherical nose and
  cylindrical leading edges;
* reference length ``L = 150 ft`` (nose tip to base here), reference area ``S = 5550 ft^2``;
* wing loading 24.5-58.5 lb/ft^2; cruise Mach 5-8.

The appendix also lists "x_CG = 1.375" (units unreadable in the OCR) and a dimension
"= 37 ft" (possibly the semi-span: ``150 ft x 37 ft = 5550 ft^2``, which would mean a 76.1 deg
sweep); neither could be decoded with confidence, so the sweep and reference values above are
kept and the rest is chosen here, each choice stated:

* wing loading 58.5 lb/ft^2, the report's maximum: the trim of the minor-circle program is
  limited by the lift available at ``s = 0.2`` and by the drag at ``s = 1.4``, and both grow with
  the weight, so an altitude that trims the heaviest vehicle trims every lighter one at a
  lower angle of attack;
* cross-section half-height / half-span ``tau = 0.2``; nose and leading-edge radius 1 ft;
* centre of gravity 104 ft aft of the nose (0.693 L) on the centreline: the Newtonian centre of
  pressure of the configuration with undeflected elevons lies at about 107.7 ft for every
  alpha (flat faces carry uniform pressure), so this gives a static margin of about 2.5 % of L,
  stable but trimmable with moderate nose-up elevon;
* inertia of a homogeneous solid diamond pyramid of the body's length, base half-span ``b``
  and half-height ``h`` about its centroid: ``I_x = m (b^2 + h^2)/10``,
  ``I_y = m (3 l^2/80 + h^2/10)``, ``I_z = m (3 l^2/80 + b^2/10)``, ``I_xz = 0``
  (no public inertia data exist for this vehicle);
* all-moving vertical fin of wedge section on the upper ridge: root chord 50 ft, height 30 ft,
  leading-edge sweep 45 deg, half-angle 5 deg, hinge at mid root chord. The body alone has
  ``C_n,beta < 0`` (-0.018 at Mach 6, alpha 5 deg); with this fin it is +0.016, and it
  stays positive up to alpha ~ 24 deg;
* elevons of wedge section (half-angle 4 deg, chord 15 ft) from 15 % to 95 % of the base
  half-span, hinged in the wing plane at the base; the same surfaces are the ailerons;
* skin friction ``c_f = 1e-3`` on all panels, an order of magnitude of turbulent hypersonic
  flat-plate friction at ``Re_L ~ 1e8`` (van Driest); it sets the zero-lift drag only;
* limits: alpha in [-10, 30] deg (the panel tables span [-15, 45] deg), elevon +-30 deg,
  aileron +-15 deg, fin +-20 deg, thrust in [0, 10 W] along the body x axis. The engine is not
  in the source; 10 W covers the steady 19.5 g turn of ``r_bar = 0.1`` at ``s = 1.4``.

Aerodynamic models
------------------
``vehicle.panels`` is the full panel method (:class:`~hypergym.vehicles.panel.PanelModel`);
``vehicle.aero`` is what the 6-DoF model calls. By default it is a :class:`TabulatedAero`:
bicubic splines over (alpha, delta_e) of the coefficients and of their derivatives with
respect to ``beta, p_hat, q_hat, r_hat, delta_a, delta_r``, so that it is nonlinear in the
symmetric variables and first order in the antisymmetric ones, and the Mach number enters
exactly through ``C_p,max`` (``C = C_p,max(M) P + F``). :class:`DerivativeTable` tabulates all
derivatives over (alpha, beta, Mach).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import NdBSpline, RegularGridInterpolator, make_interp_spline

from hypergym import units
from hypergym.vehicles.geometry import delta_body, wedge_elevon, wedge_fin
from hypergym.vehicles.newtonian import lees_cp_max
from hypergym.vehicles.panel import COEFFICIENT_NAMES, VARIABLE_NAMES, ControlSurface, PanelModel
from hypergym.vehicles.six_dof import AeroModel, ControlLimits, MassProperties
from hypergym.vehicles.wind_axes import wind_axis_coefficients

__all__ = [
    "AeroModel",
    "ControlLimits",
    "DerivativeTable",
    "GenericVehicle",
    "TabulatedAero",
    "derivative_table",
    "generic_hypersonic_vehicle",
    "stability_derivatives",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class TabulatedAero:
    """Splines over (alpha, delta_e) of the panel coefficients (see the module notes).

    Parameters
    ----------
    alpha_grid, delta_e_grid : ndarray
        Grid (rad), increasing.
    pressure, friction : ndarray, shape (n_alpha, n_delta_e, 42)
        Per node: the six coefficients, then their derivatives with respect to
        ``beta, p_hat, q_hat, r_hat, delta_a, delta_r`` (6 x 6, row-major); the pressure part
        per unit ``C_p,max``.
    law : {"modified", "newtonian"}
        How ``C_p,max`` depends on Mach.
    gamma : float
        Ratio of specific heats (-).
    """

    alpha_grid: FloatArray
    delta_e_grid: FloatArray
    pressure: FloatArray
    friction: FloatArray
    law: Literal["modified", "newtonian"] = "modified"
    gamma: float = 1.4

    @classmethod
    def from_panels(cls, panels: PanelModel, alpha_grid: ArrayLike,
                    delta_e_grid: ArrayLike) -> TabulatedAero:
        """Tabulate a panel model on a grid (rad)."""
        a = np.asarray(alpha_grid, dtype=float)
        d = np.asarray(delta_e_grid, dtype=float)
        aa, dd = np.meshgrid(a, d, indexing="ij")
        ctrl = np.stack([dd, 0 * dd, 0 * dd], axis=-1)
        P, dP, F, dF = panels.split(aa, 0.0, (0.0, 0.0, 0.0), ctrl)
        cols = [1, 2, 3, 4, 6, 7]  # beta, p, q, r, delta_a, delta_r
        pres = np.concatenate([P, dP[..., cols].reshape(*P.shape[:-1], 36)], axis=-1)
        fric = np.concatenate([F, dF[..., cols].reshape(*F.shape[:-1], 36)], axis=-1)
        return cls(a, d, pres, fric, panels.law, panels.gamma)

    @cached_property
    def _spline(self) -> NdBSpline:
        data = np.concatenate([self.pressure, self.friction], axis=-1)
        s1 = make_interp_spline(self.alpha_grid, data, k=3, axis=0)
        s2 = make_interp_spline(self.delta_e_grid, s1.c, k=3, axis=1)
        return NdBSpline((s1.t, s2.t), np.moveaxis(s2.c, 0, 1), 3)

    def cp_max(self, mach: ArrayLike) -> FloatArray:
        """``C_p,max`` (-) at Mach ``mach``."""
        if self.law == "newtonian":
            return np.full(np.shape(mach), 2.0)
        return lees_cp_max(mach, self.gamma)

    def coefficients(self, alpha: ArrayLike, beta: ArrayLike = 0.0, mach: ArrayLike = 10.0,
                     rates: ArrayLike = (0.0, 0.0, 0.0),
                     controls: ArrayLike = (0.0, 0.0, 0.0)) -> FloatArray:
        """Body-axis coefficients (..., 6); arguments as for :meth:`PanelModel.coefficients`.

        Raises
        ------
        ValueError
            If alpha or delta_e lies outside the table.
        """
        a = np.asarray(alpha, dtype=float)
        ctrl = np.asarray(controls, dtype=float)
        rt = np.asarray(rates, dtype=float)
        shape = np.broadcast_shapes(a.shape, np.shape(beta), np.shape(mach), rt.shape[:-1],
                                    ctrl.shape[:-1])
        a = np.broadcast_to(a, shape)
        de = np.broadcast_to(ctrl[..., 0], shape)
        for name, v, g in (("alpha", a, self.alpha_grid), ("delta_e", de, self.delta_e_grid)):
            if np.any(~np.isfinite(v)) or np.any(v < g[0]) or np.any(v > g[-1]):
                raise ValueError(f"{name} outside the aerodynamic table "
                                 f"[{np.rad2deg(g[0]):.4g}, {np.rad2deg(g[-1]):.4g}] deg")
        vals = self._spline(np.stack([a, de], axis=-1))
        x = np.concatenate([np.broadcast_to(np.asarray(beta, float), shape)[..., None],
                            np.broadcast_to(rt, (*shape, 3)),
                            np.broadcast_to(ctrl[..., 1:], (*shape, 2))], axis=-1)
        lin_p = np.einsum("...ij,...j->...i", vals[..., 6:42].reshape(*shape, 6, 6), x)
        lin_f = np.einsum("...ij,...j->...i", vals[..., 48:84].reshape(*shape, 6, 6), x)
        K = np.broadcast_to(self.cp_max(np.broadcast_to(np.asarray(mach, float), shape)), shape)
        return np.asarray(K[..., None] * (vals[..., :6] + lin_p) + vals[..., 42:48] + lin_f)


@dataclass(frozen=True, eq=False)
class DerivativeTable:
    """All coefficients and derivatives on an (alpha, beta, Mach) grid, interpolated linearly.

    Parameters
    ----------
    alpha, beta, mach : ndarray
        Grid (rad, rad, -).
    values : ndarray, shape (n_alpha, n_beta, n_mach, 6)
        Coefficients (``COEFFICIENT_NAMES``) at zero rates and deflections.
    derivatives : ndarray, shape (n_alpha, n_beta, n_mach, 6, 8)
        ``d C_i / d x_j``, ``x`` in ``VARIABLE_NAMES`` (per rad, per unit rate).
    """

    alpha: FloatArray
    beta: FloatArray
    mach: FloatArray
    values: FloatArray
    derivatives: FloatArray

    @cached_property
    def _interp(self) -> RegularGridInterpolator:
        data = np.concatenate([self.values, self.derivatives.reshape(*self.values.shape[:3], 48)],
                              axis=-1)
        return RegularGridInterpolator((self.alpha, self.beta, self.mach), data)

    def at(self, alpha: ArrayLike, beta: ArrayLike, mach: ArrayLike) -> tuple[FloatArray,
                                                                             FloatArray]:
        """Interpolated coefficients (..., 6) and derivatives (..., 6, 8)."""
        pts = np.stack(np.broadcast_arrays(np.asarray(alpha, float), np.asarray(beta, float),
                                           np.asarray(mach, float)), axis=-1)
        out = self._interp(pts.reshape(-1, 3)).reshape(*pts.shape[:-1], 54)
        return out[..., :6], out[..., 6:].reshape(*out.shape[:-1], 6, 8)

    def derivative(self, coefficient: str, variable: str, alpha: ArrayLike, beta: ArrayLike,
                   mach: ArrayLike) -> FloatArray:
        """One derivative, e.g. ``derivative("C_n", "beta", ...)`` (per rad or per unit rate)."""
        i, j = COEFFICIENT_NAMES.index(coefficient), VARIABLE_NAMES.index(variable)
        return self.at(alpha, beta, mach)[1][..., i, j]


def derivative_table(panels: PanelModel, alpha: ArrayLike, beta: ArrayLike,
                     mach: ArrayLike) -> DerivativeTable:
    """Compute a :class:`DerivativeTable` with the panel method (angles in rad)."""
    a, b, m = (np.asarray(x, dtype=float) for x in (alpha, beta, mach))
    aa, bb = np.meshgrid(a, b, indexing="ij")
    P, dP, F, dF = panels.split(aa, bb)
    K = panels.cp_max(m)
    vals = K[None, None, :, None] * P[:, :, None] + F[:, :, None]
    ders = K[None, None, :, None, None] * dP[:, :, None] + dF[:, :, None]
    return DerivativeTable(a, b, m, vals, ders)


def stability_derivatives(panels: PanelModel, alpha: float, beta: float = 0.0,
                          mach: float = 6.0) -> dict[str, float]:
    """Named body-axis and wind-axis derivatives at one condition (per rad, per unit rate).

    Rates are ``p_hat = p b/(2V)``, ``q_hat = q L/(2V)``, ``r_hat = r b/(2V)``. Keys are
    ``"C_m_alpha"``, ``"C_n_beta"``, ``"C_l_p"``, ... for every coefficient and variable, plus
    ``"C_L"``, ``"C_D"``, ``"C_L_alpha"`` and ``"C_D_alpha"``.
    """
    C, dC, _ = panels.derivatives(alpha, beta, mach)
    out = {f"{c}_{v.removesuffix('_hat')}": float(dC[i, j])
           for i, c in enumerate(COEFFICIENT_NAMES) for j, v in enumerate(VARIABLE_NAMES)}
    out.update({c: float(C[i]) for i, c in enumerate(COEFFICIENT_NAMES)})
    lift, drag, _ = wind_axis_coefficients(C, alpha, beta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    cx_a, cz_a = dC[0, 0], dC[2, 0]
    out["C_L"], out["C_D"] = float(lift), float(drag)
    if beta == 0.0:
        out["C_L_alpha"] = float(cx_a * sa + C[0] * ca - cz_a * ca + C[2] * sa)
        out["C_D_alpha"] = float(-(cx_a * ca - C[0] * sa + cz_a * sa + C[2] * ca))
    return out


@dataclass(frozen=True, eq=False)
class GenericVehicle(MassProperties):
    """Mass, inertia, aerodynamics, thrust and limits of a 6-DoF vehicle (SI units).

    Parameters
    ----------
    name : str
        Name.
    mass : float
        Mass (kg).
    Ixx, Iyy, Izz, Ixz : float
        Body-axis inertia about the c.g. (kg m^2); ``I_xz`` as in ``I = [[Ixx, 0, -Ixz], ...]``.
    panels : PanelModel
        Panel aerodynamics about the c.g.; its reference area, length and span are the
        vehicle's.
    aero : AeroModel
        The coefficients the 6-DoF model uses (the panel model itself or a table of it).
    thrust_angle : float
        ``gamma_T`` (rad): thrust along ``(cos gamma_T, 0, -sin gamma_T)``, through the c.g.
    limits : ControlLimits
        Trim limits.
    """

    name: str
    mass: float
    Ixx: float
    Iyy: float
    Izz: float
    Ixz: float
    panels: PanelModel
    aero: AeroModel
    thrust_angle: float
    limits: ControlLimits

    def __post_init__(self) -> None:
        self.check_positive()

    @property
    def reference_area(self) -> float:
        """``S`` (m^2)."""
        return self.panels.reference_area

    @property
    def reference_length(self) -> float:
        """``L`` (m), also the length in ``t* = (2V/L) t``."""
        return self.panels.reference_length

    @property
    def reference_span(self) -> float:
        """``b`` (m)."""
        return self.panels.reference_span

    @property
    def wing_loading(self) -> float:
        """``W / S`` at standard gravity (Pa)."""
        return self.weight / self.reference_area

    def with_aero(self, aero: AeroModel) -> GenericVehicle:
        """Copy with another aerodynamic model for the 6-DoF (for example ``self.panels``)."""
        return dataclasses.replace(self, aero=aero)


@lru_cache(maxsize=8)
def generic_hypersonic_vehicle(*, wing_loading_psf: float = 58.5, x_cg_ft: float = 104.0,
                               aero: Literal["table", "panel"] = "table",
                               law: Literal["modified", "newtonian"] = "modified",
                               skin_friction: float = 1e-3,
                               thrust_max_weights: float = 10.0) -> GenericVehicle:
    """The generic vehicle with the data of the module notes (cached per argument set).

    Parameters
    ----------
    wing_loading_psf : float
        ``W/S`` (lb/ft^2), within the report's 24.5-58.5.
    x_cg_ft : float
        Centre of gravity aft of the nose (ft).
    aero : {"table", "panel"}
        Model used by the 6-DoF: the splines of :class:`TabulatedAero` (fast, default) or
        the panel method itself.
    law : {"modified", "newtonian"}
        Pressure law.
    skin_friction : float
        ``c_f`` (-).
    thrust_max_weights : float
        Thrust limit in weights.

    Returns
    -------
    GenericVehicle
    """
    if not 24.5 <= wing_loading_psf <= 58.5:
        raise ValueError(f"wing loading {wing_loading_psf} lb/ft^2 outside the report's "
                         "24.5-58.5")
    ft = units.FT
    length, S = 150.0 * ft, 5550.0 * ft**2
    body = delta_body(length, np.deg2rad(75.0), 0.2, 1.0 * ft, n_face=4, n_around=8,
                      n_along=6, n_nose=8)
    tri = body.triangles
    half_span = float(tri[..., 1].max())
    half_height = float(-tri[..., 2].min())
    x_base = -length
    fin_root, fin_height = 50.0 * ft, 30.0 * ft
    k, tau, R = np.tan(np.deg2rad(15.0)), 0.2, 1.0 * ft
    apex_ahead = R * np.sqrt(k**2 * tau**2 + tau**2 + 1) / (k * tau) - R  # sharp apex of P
    slope = half_height / (length + apex_ahead)  # dz/dx of the upper ridge
    z_root = -(half_height - slope * fin_root)
    fin = wedge_fin((x_base + fin_root, 0.0, z_root), fin_root, fin_height, np.deg2rad(45.0),
                    np.deg2rad(5.0), root_slope=slope, n_chord=4, n_span=4)
    chord_e = 15.0 * ft
    y_in, y_out = 0.15 * half_span, 0.95 * half_span
    el_r = wedge_elevon(x_base, y_in, y_out, chord_e, np.deg2rad(4.0), n_chord=2, n_span=4,
                        name="elevon_right")
    el_l = wedge_elevon(x_base, -y_in, -y_out, chord_e, np.deg2rad(4.0), n_chord=2, n_span=4,
                        name="elevon_left")
    surface = body + fin + el_r + el_l
    cg = (-x_cg_ft * ft, 0.0, 0.0)
    controls = (
        ControlSurface("elevon_right", (x_base, 0.0, 0.0), (0.0, 1.0, 0.0), (1.0, 1.0, 0.0)),
        ControlSurface("elevon_left", (x_base, 0.0, 0.0), (0.0, 1.0, 0.0), (1.0, -1.0, 0.0)),
        ControlSurface("fin", (x_base + fin_root / 2, 0.0, 0.0), (0.0, 0.0, 1.0),
                       (0.0, 0.0, 1.0)),
    )
    panels = PanelModel(surface, S, length, 2 * half_span, cg, controls, law, skin_friction)
    mass = wing_loading_psf * units.LBF / ft**2 * S / units.G0
    b, h, l_ = half_span, half_height, length
    Ixx = mass * (b**2 + h**2) / 10
    Iyy = mass * (3 * l_**2 / 80 + h**2 / 10)
    Izz = mass * (3 * l_**2 / 80 + b**2 / 10)
    limits = ControlLimits(
        alpha=(np.deg2rad(-10.0), np.deg2rad(30.0)),
        delta_e=(np.deg2rad(-30.0), np.deg2rad(30.0)),
        delta_a=(np.deg2rad(-15.0), np.deg2rad(15.0)),
        delta_r=(np.deg2rad(-20.0), np.deg2rad(20.0)),
        thrust=(0.0, thrust_max_weights * mass * units.G0),
    )
    model: Any = panels
    if aero == "table":
        model = TabulatedAero.from_panels(panels, np.deg2rad(np.arange(-15.0, 45.01, 1.0)),
                                          np.deg2rad(np.arange(-40.0, 40.01, 4.0)))
    elif aero != "panel":
        raise ValueError(f"aero {aero!r} must be 'table' or 'panel'")
    return GenericVehicle("generic hypersonic delta (SBIR appendix A)", mass, Ixx, Iyy, Izz,
                          0.0, panels, model, 0.0, limits)
