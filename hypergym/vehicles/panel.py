r"""Newtonian panel aerodynamics with rotation-induced incidence and control deflections.

Pressure laws (thesis ``002``, eqs. 30-31; Anderson, *Hypersonic and High-Temperature Gas
Dynamics*, sec. 3.2, for Lees' form):

.. math::

    C_p = C_{p,max} \sin^2\delta \quad (\sin\delta > 0), \qquad C_p = 0 \text{ in the shadow},

with ``C_p,max = 2`` (Newton, eq. 30) or Lees' stagnation value behind a normal shock
(:func:`lees_cp_max`, modified Newtonian). The thesis' own eq. 31 (shock-angle substitution)
is fitted for ``1.2 < M < 3`` and is not used at hypersonic Mach.

Local incidence
---------------
A panel at ``r`` (from the moment reference, body axes) with outward normal ``n`` moves through
the air with ``v = V_b + omega x r``. With ``w = v / V``

.. math::

    \sin\delta = w \cdot n, \qquad C_p = C_{p,max} \max(w\cdot n, 0)^2,

so the freestream's ``alpha`` and ``beta`` and the body rates all act through the same
normal velocity: rate derivatives come out of the rotation-induced incidence, and control
derivatives out of rotating the control panels about their hinges. An optional skin friction
``tau = c_f q |w_t| w_t`` (``w_t`` the tangential part of ``w``) acts against the tangential
motion on every panel.

Coefficients are body-axis: ``C_X, C_Y, C_Z`` (force / (q S)), ``C_l = M_x / (q S b)``,
``C_m = M_y / (q S L)``, ``C_n = M_z / (q S b)``; rates are nondimensional,
``p_hat = p b / (2V)``, ``q_hat = q L / (2V)``, ``r_hat = r b / (2V)``. There is no
``alpha_dot`` derivative: Newtonian pressures are quasi-steady.

:meth:`PanelModel.coefficients` is the full force and moment routine, vectorised over a batch
of flight conditions; :meth:`PanelModel.derivatives` differentiates it analytically (forward
mode through the same formulas), for ``alpha, beta, p_hat, q_hat, r_hat, delta_e, delta_a,
delta_r`` and Mach.

The parts live in their own modules, re-exported here: Lees' coefficient
(:func:`lees_cp_max`, :func:`lees_cp_max_derivative`) in :mod:`hypergym.vehicles.newtonian`,
the loads of one rigid panel group in :mod:`hypergym.vehicles.panel_set`, and
:func:`wind_axis_coefficients` in :mod:`hypergym.vehicles.wind_axes`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hypergym.vehicles.geometry import PanelSurface
from hypergym.vehicles.newtonian import lees_cp_max, lees_cp_max_derivative
from hypergym.vehicles.panel_set import _cross, _PanelSet, _rotation_matrices
from hypergym.vehicles.wind_axes import wind_axis_coefficients

__all__ = [
    "COEFFICIENT_NAMES",
    "VARIABLE_NAMES",
    "ControlSurface",
    "PanelModel",
    "lees_cp_max",
    "lees_cp_max_derivative",
    "wind_axis_coefficients",
]

FloatArray = NDArray[np.float64]

COEFFICIENT_NAMES = ("C_X", "C_Y", "C_Z", "C_l", "C_m", "C_n")
"""Order of the six body-axis coefficients."""
VARIABLE_NAMES = ("alpha", "beta", "p_hat", "q_hat", "r_hat", "delta_e", "delta_a", "delta_r")
"""Order of the variables of :meth:`PanelModel.derivatives`."""

_CHUNK = 64


@dataclass(frozen=True)
class ControlSurface:
    """A group of panels that rotates about a hinge line.

    Parameters
    ----------
    group : str
        Component name in the surface.
    hinge_point : tuple of float
        A point of the hinge line (geometry frame, m).
    hinge_axis : tuple of float
        Unit vector; positive deflection is a right-handed rotation about it.
    mixing : tuple of float
        Deflection = ``mixing . (delta_e, delta_a, delta_r)`` (rad).
    """

    group: str
    hinge_point: tuple[float, float, float]
    hinge_axis: tuple[float, float, float]
    mixing: tuple[float, float, float]


@dataclass(frozen=True, eq=False)
class PanelModel:
    """Panel aerodynamics of a triangulated vehicle (SI; coefficients as in the module notes).

    Parameters
    ----------
    surface : PanelSurface
        All panels (geometry frame: x forward from the nose, y right, z down; m).
    reference_area : float
        ``S`` (m^2).
    reference_length : float
        ``L`` (m), for ``C_m`` and ``q_hat``.
    reference_span : float
        ``b`` (m), for ``C_l``, ``C_n``, ``p_hat`` and ``r_hat``.
    moment_reference : tuple of float
        Moment reference point, the centre of gravity (geometry frame, m).
    controls : tuple of ControlSurface
        Movable panel groups.
    law : {"modified", "newtonian"}
        ``C_p,max`` from Lees (Mach-dependent) or 2.
    skin_friction : float
        Constant skin-friction coefficient ``c_f`` on every panel (-).
    gamma : float
        Ratio of specific heats for Lees' coefficient (-).
    """

    surface: PanelSurface
    reference_area: float
    reference_length: float
    reference_span: float
    moment_reference: tuple[float, float, float]
    controls: tuple[ControlSurface, ...] = ()
    law: Literal["modified", "newtonian"] = "modified"
    skin_friction: float = 0.0
    gamma: float = 1.4

    def __post_init__(self) -> None:
        if self.law not in ("modified", "newtonian"):
            raise ValueError(f"law {self.law!r} must be 'modified' or 'newtonian'")
        for c in self.controls:
            self.surface.mask(c.group)  # raises for an unknown group
            if not np.isclose(np.linalg.norm(c.hinge_axis), 1.0):
                raise ValueError(f"hinge axis of {c.group} must be a unit vector")

    def cp_max(self, mach: ArrayLike) -> FloatArray:
        """``C_p,max`` (-) at Mach ``mach``: Lees' value or 2."""
        if self.law == "newtonian":
            return np.full(np.shape(mach), 2.0)
        return lees_cp_max(mach, self.gamma)

    def _cp_max_dmach(self, mach: FloatArray) -> FloatArray:
        if self.law == "newtonian":
            return np.zeros_like(mach)
        return lees_cp_max_derivative(mach, self.gamma)

    @cached_property
    def _sets(self) -> tuple[_PanelSet, list[tuple[_PanelSet, FloatArray, FloatArray,
                                                    FloatArray]]]:
        """The fixed panels (about the c.g.) and each control group (about its hinge)."""
        cg = np.asarray(self.moment_reference, dtype=float)
        srf, S = self.surface, self.reference_area
        moving = np.zeros(srf.n_panels, dtype=bool)
        groups = []
        for c in self.controls:
            m = srf.mask(c.group)
            moving |= m
            hinge = np.asarray(c.hinge_point, dtype=float)
            groups.append((_PanelSet.make(srf.centroids[m] - hinge, srf.normals[m],
                                          srf.areas[m], S),
                           np.asarray(c.hinge_axis, dtype=float),
                           np.asarray(c.mixing, dtype=float), hinge - cg))
        fixed = _PanelSet.make(srf.centroids[~moving] - cg, srf.normals[~moving],
                               srf.areas[~moving], S)
        return fixed, groups

    def _inputs(self, alpha: ArrayLike, beta: ArrayLike, mach: ArrayLike, rates: ArrayLike,
                controls: ArrayLike) -> tuple[FloatArray, ...]:
        a = np.asarray(alpha, dtype=float)
        shape = np.broadcast_shapes(a.shape, np.shape(beta), np.shape(mach),
                                    np.shape(rates)[:-1], np.shape(controls)[:-1])
        a = np.broadcast_to(a, shape).ravel()
        b = np.broadcast_to(np.asarray(beta, dtype=float), shape).ravel()
        m = np.broadcast_to(np.asarray(mach, dtype=float), shape).ravel()
        w = np.broadcast_to(np.asarray(rates, dtype=float), (*shape, 3)).reshape(-1, 3)
        d = np.broadcast_to(np.asarray(controls, dtype=float), (*shape, 3)).reshape(-1, 3)
        return a, b, m, w, d, np.asarray(shape)

    def coefficients(self, alpha: ArrayLike, beta: ArrayLike = 0.0, mach: ArrayLike = 10.0,
                     rates: ArrayLike = (0.0, 0.0, 0.0),
                     controls: ArrayLike = (0.0, 0.0, 0.0)) -> FloatArray:
        """Body-axis force and moment coefficients, vectorised over flight conditions.

        Parameters
        ----------
        alpha, beta : array_like
            Angle of attack and sideslip (rad).
        mach : array_like
            Mach number (-), at least 1 for the modified law.
        rates : array_like, shape (..., 3)
            ``p_hat, q_hat, r_hat`` (-).
        controls : array_like, shape (..., 3)
            ``delta_e, delta_a, delta_r`` (rad).

        Returns
        -------
        ndarray, shape (..., 6)
            ``C_X, C_Y, C_Z, C_l, C_m, C_n`` about the moment reference.
        """
        a, b, m, w, d, shape = self._inputs(alpha, beta, mach, rates, controls)
        out = np.empty((a.size, 6))
        for i in range(0, a.size, _CHUNK):
            sl = slice(i, i + _CHUNK)
            out[sl] = self._loads(a[sl], b[sl], w[sl], d[sl], self.cp_max(m[sl]),
                                  self.skin_friction, tangents=False)[0]
        return out.reshape(*shape, 6)

    def derivatives(self, alpha: ArrayLike, beta: ArrayLike = 0.0, mach: ArrayLike = 10.0,
                    rates: ArrayLike = (0.0, 0.0, 0.0),
                    controls: ArrayLike = (0.0, 0.0, 0.0)) -> tuple[FloatArray, FloatArray,
                                                                    FloatArray]:
        """Coefficients and their analytic derivatives.

        Parameters
        ----------
        alpha, beta, mach, rates, controls
            As for :meth:`coefficients`.

        Returns
        -------
        C : ndarray, shape (..., 6)
            Coefficients (``COEFFICIENT_NAMES``).
        dC : ndarray, shape (..., 6, 8)
            ``d C_i / d x_j`` for ``x`` in ``VARIABLE_NAMES`` (per rad, per unit rate).
        dC_dmach : ndarray, shape (..., 6)
            Mach derivative (-).
        """
        a, b, m, w, d, shape = self._inputs(alpha, beta, mach, rates, controls)
        c_out = np.empty((a.size, 6))
        d_out = np.empty((a.size, 6, 8))
        m_out = np.empty((a.size, 6))
        for i in range(0, a.size, _CHUNK // 4):
            sl = slice(i, i + _CHUNK // 4)
            K = self.cp_max(m[sl])
            c_out[sl], d_out[sl], p_part = self._loads(a[sl], b[sl], w[sl], d[sl], K,
                                                       self.skin_friction, tangents=True)
            m_out[sl] = p_part * (self._cp_max_dmach(m[sl]) / K)[:, None]
        return (c_out.reshape(*shape, 6), d_out.reshape(*shape, 6, 8),
                m_out.reshape(*shape, 6))

    def split(self, alpha: ArrayLike, beta: ArrayLike = 0.0,
              rates: ArrayLike = (0.0, 0.0, 0.0), controls: ArrayLike = (0.0, 0.0, 0.0)
              ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Pressure part per unit ``C_p,max`` and friction part, with their derivatives.

        The coefficients are exactly ``C = C_p,max(M) P + F``: the Mach number enters only
        through ``C_p,max``. Tables (:mod:`hypergym.vehicles.generic`) store ``P`` and ``F``.

        Parameters
        ----------
        alpha, beta, rates, controls
            As for :meth:`coefficients`.

        Returns
        -------
        P, dP, F, dF : ndarray
            Shapes (..., 6), (..., 6, 8), (..., 6), (..., 6, 8).
        """
        a, b, _, w, d, shape = self._inputs(alpha, beta, 10.0, rates, controls)
        out = [np.empty((a.size, 6)), np.empty((a.size, 6, 8)), np.empty((a.size, 6)),
               np.empty((a.size, 6, 8))]
        for i in range(0, a.size, _CHUNK // 4):
            sl = slice(i, i + _CHUNK // 4)
            n = a[sl].size
            out[0][sl], out[1][sl], _ = self._loads(a[sl], b[sl], w[sl], d[sl], np.ones(n), 0.0,
                                                    tangents=True)
            out[2][sl], out[3][sl], _ = self._loads(a[sl], b[sl], w[sl], d[sl], np.zeros(n),
                                                    self.skin_friction, tangents=True)
        return (out[0].reshape(*shape, 6), out[1].reshape(*shape, 6, 8),
                out[2].reshape(*shape, 6), out[3].reshape(*shape, 6, 8))

    def _loads(self, alpha: FloatArray, beta: FloatArray, rates: FloatArray,
               controls: FloatArray, K: FloatArray, cf: float, *, tangents: bool
               ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Coefficients, their tangents and the pressure part (N, 6) at ``C_p,max = K``."""
        L, b = self.reference_length, self.reference_span
        ca, sa, cb, sb = np.cos(alpha), np.sin(alpha), np.cos(beta), np.sin(beta)
        N = alpha.size
        v = np.stack([ca * cb, sb, sa * cb], axis=-1)
        scale = np.array([2.0 / b, 2.0 / L, 2.0 / b])
        om = rates * scale
        dv = np.zeros((N, 8, 3))
        dom = np.zeros((N, 8, 3))
        if tangents:
            dv[:, 0] = np.stack([-sa * cb, 0 * sa, ca * cb], -1)
            dv[:, 1] = np.stack([-ca * sb, cb, -sa * sb], -1)
            for k in range(3):
                dom[:, 2 + k, k] = scale[k]
        fixed, groups = self._sets
        out = fixed.loads(v, om, K, cf, dv, dom) if tangents else fixed.loads(v, om, K, cf)
        F, M, Fp, Mp = (x.copy() for x in out[:4])
        dF, dM = (out[4].copy(), out[5].copy()) if tangents else (dv, dom)
        for pset, axis, mixing, h in groups:
            R = _rotation_matrices(axis, controls @ mixing)
            RT = R.transpose(0, 2, 1)
            vg = np.einsum("nij,nj->ni", RT, v + _cross(om, h))
            omg = np.einsum("nij,nj->ni", RT, om)
            if tangents:
                dvg = np.einsum("nij,nkj->nki", RT, dv + _cross(dom, h))
                domg = np.einsum("nij,nkj->nki", RT, dom)
                for j in range(3):
                    dvg[:, 5 + j] = -mixing[j] * _cross(axis, vg)
                    domg[:, 5 + j] = -mixing[j] * _cross(axis, omg)
                Fg, Mg, Fpg, Mpg, dFg, dMg = pset.loads(vg, omg, K, cf, dvg, domg)
            else:
                Fg, Mg, Fpg, Mpg = pset.loads(vg, omg, K, cf)
            Fb = np.einsum("nij,nj->ni", R, Fg)
            Mh = np.einsum("nij,nj->ni", R, Mg)
            F += Fb
            M += Mh + _cross(h, Fb)
            Fpb = np.einsum("nij,nj->ni", R, Fpg)
            Fp += Fpb
            Mp += np.einsum("nij,nj->ni", R, Mpg) + _cross(h, Fpb)
            if tangents:
                dFb = np.einsum("nij,nkj->nki", R, dFg)
                dMh = np.einsum("nij,nkj->nki", R, dMg)
                for j in range(3):
                    dFb[:, 5 + j] += mixing[j] * _cross(axis, Fb)
                    dMh[:, 5 + j] += mixing[j] * _cross(axis, Mh)
                dF += dFb
                dM += dMh + _cross(h, dFb)
        ref = np.array([b, L, b])
        coeff = np.concatenate([F, M / ref], axis=-1)
        dcoeff = np.concatenate([dF, dM / ref], axis=-1).transpose(0, 2, 1)
        return coeff, dcoeff, np.concatenate([Fp, Mp / ref], axis=-1)
