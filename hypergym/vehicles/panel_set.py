"""Newtonian loads of one rigid group of panels, with their forward-mode tangents.

The kernel of :class:`~hypergym.vehicles.panel.PanelModel` (pressure law, local incidence
and skin friction as in the notes of :mod:`hypergym.vehicles.panel`): ``_PanelSet.loads``
sums the force and moment coefficients of the panels of one rigid group (the fixed panels
about the c.g., or a control surface about its hinge point; positions in m, areas over the
reference area) for body velocities and rates over ``V`` (-, 1/m), and carries tangent
directions through the same formulas. ``_rotation_matrices`` rotates a control surface
about its hinge; ``_cross`` is the cross product of the kernel. Private to the panel model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__: list[str] = []

FloatArray = NDArray[np.float64]


def _rotation_matrices(axis: FloatArray, angle: FloatArray) -> FloatArray:
    """Rodrigues rotation matrices (N, 3, 3) about the unit ``axis`` by ``angle`` (N,)."""
    c, s = np.cos(angle)[:, None, None], np.sin(angle)[:, None, None]
    ax = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]],
                   [-axis[1], axis[0], 0.0]])
    return np.asarray(np.eye(3) * c + ax * s + np.outer(axis, axis) * (1 - c))


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """Cross product over the last axis (explicit components; faster than ``np.cross``)."""
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


@dataclass(frozen=True, eq=False)
class _PanelSet:
    """Panels of one rigid group in its own frame, with the products the loads need.

    ``r`` is measured from the group's origin (the c.g. for the fixed panels, the hinge point
    for a control surface); ``a`` is the area over the reference area.
    """

    r: FloatArray
    n: FloatArray
    a: FloatArray

    @classmethod
    def make(cls, r: FloatArray, n: FloatArray, area: FloatArray, S: float) -> _PanelSet:
        return cls(np.ascontiguousarray(r), np.ascontiguousarray(n), area / S)

    def __post_init__(self) -> None:
        object.__setattr__(self, "rxn", np.ascontiguousarray(_cross(self.r, self.n)))
        object.__setattr__(self, "r2", np.einsum("ij,ij->i", self.r, self.r))
        object.__setattr__(self, "rr", (self.r[:, :, None] * self.r[:, None, :]).reshape(-1, 9))

    def loads(self, v: FloatArray, om: FloatArray, K: FloatArray, cf: float,
              dv: FloatArray | None = None, dom: FloatArray | None = None
              ) -> tuple[FloatArray, ...]:
        """Force and moment (about the origin) coefficients and their tangents.

        ``v``, ``om``: (N, 3) velocity and rate over V (1/m); ``dv``, ``dom``: (N, k, 3)
        tangent directions. Returns F, M, F_pressure, M_pressure (N, 3) and dF, dM (N, k, 3).
        """
        rxn, r2, rr = self.rxn, self.r2, self.rr  # type: ignore[attr-defined]
        n, r, a = self.n, self.r, self.a
        s = v @ n.T + om @ rxn.T
        sp = np.maximum(s, 0.0)
        P = K[:, None] * sp**2 * a
        Fp, Mp = -(P @ n), -(P @ rxn)
        F, M = Fp.copy(), Mp.copy()
        orr = om @ r.T
        if cf:
            vxo = _cross(v, om)
            wsq = (np.einsum("ij,ij->i", v, v)[:, None] + 2 * (vxo @ r.T)
                   + np.einsum("ij,ij->i", om, om)[:, None] * r2 - orr**2)
            tn = np.sqrt(np.maximum(wsq - s**2, 0.0))
            c = cf * a * tn
            cr, cs = c @ r, c * s
            F -= v * c.sum(axis=1)[:, None] + _cross(om, cr) - cs @ n
            crr = (c @ rr).reshape(-1, 3, 3)
            M -= (_cross(cr, v) + om * (c @ r2)[:, None] - np.einsum("nij,nj->ni", crr, om)
                  - cs @ rxn)
        if dv is None or dom is None:
            return F, M, Fp, Mp
        ds = dv @ n.T + dom @ rxn.T  # (N, k, m)
        dP = 2.0 * (K[:, None] * sp * a)[:, None, :] * ds
        dF, dM = -(dP @ n), -(dP @ rxn)
        if cf:
            dwsq = (2 * np.einsum("ni,nki->nk", v, dv)[..., None]
                    + 2 * ((_cross(dv, om[:, None, :]) + _cross(v[:, None, :], dom)) @ r.T)
                    + 2 * np.einsum("ni,nki->nk", om, dom)[..., None] * r2
                    - 2 * orr[:, None, :] * (dom @ r.T))
            safe = np.where(tn > 0, tn, 1.0)[:, None, :]
            dtn = np.where(tn[:, None, :] > 0, (0.5 * dwsq - s[:, None, :] * ds) / safe, 0.0)
            dc = cf * a * dtn
            dcr = dc @ r
            dcs = dc * s[:, None, :] + c[:, None, :] * ds
            dF -= (dv * c.sum(axis=1)[:, None, None] + v[:, None, :] * dc.sum(axis=2)[..., None]
                   + _cross(dom, cr[:, None, :]) + _cross(om[:, None, :], dcr) - dcs @ n)
            dcrr = (dc @ rr).reshape(*dc.shape[:2], 3, 3)
            dM -= (_cross(dcr, v[:, None, :]) + _cross(cr[:, None, :], dv)
                   + dom * (c @ r2)[:, None, None] + om[:, None, :] * (dc @ r2)[..., None]
                   - np.einsum("nkij,nj->nki", dcrr, om) - np.einsum("nij,nkj->nki", crr, dom)
                   - dcs @ rxn)
        return F, M, Fp, Mp, dF, dM
