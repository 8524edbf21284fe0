r"""Triangulated surfaces of the generic hypersonic vehicle (SBIR report appendix A).

The geometry frame has the body-axis directions, x forward, y to the right, z down, and its
origin at the nose tip; lengths are in metres. A :class:`PanelSurface` is a set of flat
triangles with outward unit normals, areas and a component label per panel; the panel method
of :mod:`hypergym.vehicles.panel` integrates pressures over it.

The body (:func:`delta_body`)
-----------------------------
A delta of diamond cross-section is the pyramid ``P`` with its apex forward: leading edges
swept by ``Lambda``, cross-section a rhombus whose half-height is ``tau`` times its half-span.
Its four faces are planes. Blunting it with a spherical nose and cylindrical leading edges of
one radius ``R`` gives the offset body ``K + B_R``: ``K`` is ``P`` with every face moved inwards
by ``R``, ``B_R`` the ball of radius ``R``. Its surface is

* the four flat faces of ``P`` (bounded by the tangent lines of the cylinders),
* four cylinders of radius ``R`` about the edges of ``K`` (two leading edges, two ridges), each
  spanning the normals between its two faces, and
* a sphere of radius ``R`` about the apex of ``K``, spanning the normals between the four faces.

The surface is convex and tangent-continuous; the apex of ``P`` is placed so that the sphere's
front point is the nose tip (``x = 0``), and the base is the plane ``x = -length``. The base
faces aft: it is always in the Newtonian shadow, and it is not panelled.

Fin and elevons (:func:`wedge_fin`, :func:`wedge_elevon`)
--------------------------------------------------------
Control surfaces are wedges (thickness growing linearly from a sharp leading edge to a blunt
trailing edge) rather than flat plates. A Newtonian flat plate at zero incidence has zero force
slope (``d/d delta sin^2 delta = 0``), so a plate fin would give ``C_n,beta = 0`` and a plate
elevon no control power at zero local incidence; a wedge of half-angle ``delta_w`` keeps a
slope ``proportional to sin 2 delta_w`` on both faces.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "PanelSurface",
    "delta_body",
    "flat_plate",
    "grid_triangles",
    "wedge_elevon",
    "wedge_fin",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class PanelSurface:
    """Flat triangular panels with outward normals (geometry frame, m).

    Parameters
    ----------
    triangles : ndarray, shape (n, 3, 3)
        Vertices of each panel (m).
    normals : ndarray, shape (n, 3)
        Outward unit normals.
    groups : ndarray of int, shape (n,)
        Index into ``group_names`` of each panel's component.
    group_names : tuple of str
        Component names (for example ``"body"``, ``"fin"``, ``"elevon_right"``).
    """

    triangles: FloatArray
    normals: FloatArray
    groups: NDArray[np.int_]
    group_names: tuple[str, ...]

    def __post_init__(self) -> None:
        n = self.triangles.shape[0]
        if self.triangles.shape != (n, 3, 3) or self.normals.shape != (n, 3):
            raise ValueError("triangles must be (n, 3, 3) and normals (n, 3)")
        if self.groups.shape != (n,) or (n and self.groups.max() >= len(self.group_names)):
            raise ValueError("groups must be (n,) indices into group_names")
        if not np.allclose(np.linalg.norm(self.normals, axis=1), 1.0, atol=1e-12):
            raise ValueError("normals must be unit vectors")

    @cached_property
    def centroids(self) -> FloatArray:
        """Panel centroids (m), shape (n, 3)."""
        return np.asarray(self.triangles.mean(axis=1))

    @cached_property
    def areas(self) -> FloatArray:
        """Panel areas (m^2), shape (n,)."""
        e1 = self.triangles[:, 1] - self.triangles[:, 0]
        e2 = self.triangles[:, 2] - self.triangles[:, 0]
        return np.asarray(0.5 * np.linalg.norm(np.cross(e1, e2), axis=1))

    @property
    def n_panels(self) -> int:
        """Number of panels."""
        return int(self.triangles.shape[0])

    def mask(self, name: str) -> NDArray[np.bool_]:
        """Boolean mask of the panels of component ``name``."""
        if name not in self.group_names:
            raise ValueError(f"no component {name!r}; components: {self.group_names}")
        return np.asarray(self.groups == self.group_names.index(name))

    def select(self, *names: str) -> PanelSurface:
        """The sub-surface of the named components."""
        keep = np.zeros(self.n_panels, dtype=bool)
        for name in names:
            keep |= self.mask(name)
        return PanelSurface(self.triangles[keep], self.normals[keep], self.groups[keep],
                            self.group_names)

    def planform_area(self) -> float:
        """Area projected on the x-y plane by the downward-facing panels (m^2)."""
        down = self.normals[:, 2] > 0
        return float(np.sum(self.areas[down] * self.normals[down, 2]))

    def wetted_area(self) -> float:
        """Total panel area (m^2)."""
        return float(self.areas.sum())

    def __add__(self, other: PanelSurface) -> PanelSurface:
        names = self.group_names + tuple(n for n in other.group_names
                                         if n not in self.group_names)
        remap = np.array([names.index(n) for n in other.group_names], dtype=int)
        return PanelSurface(
            np.concatenate([self.triangles, other.triangles]),
            np.concatenate([self.normals, other.normals]),
            np.concatenate([self.groups, remap[other.groups]]),
            names,
        )


def grid_triangles(points: FloatArray, outward: Callable[[FloatArray], FloatArray],
                   name: str) -> PanelSurface:
    """Triangulate a structured grid of points, two triangles per cell.

    Parameters
    ----------
    points : ndarray, shape (nu, nv, 3)
        Surface points (m).
    outward : callable
        ``outward(centroids) -> directions``: any vector on the outer side at each centroid
        (only its sign against the panel normal is used).
    name : str
        Component name.

    Returns
    -------
    PanelSurface
        The panels, degenerate (zero-area) triangles dropped.
    """
    p = np.asarray(points, dtype=float)
    a, b, c, d = p[:-1, :-1], p[1:, :-1], p[1:, 1:], p[:-1, 1:]
    tri = np.concatenate([np.stack([a, b, c], axis=-2).reshape(-1, 3, 3),
                          np.stack([a, c, d], axis=-2).reshape(-1, 3, 3)])
    nrm = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    size = np.linalg.norm(nrm, axis=1)
    keep = size > 1e-12 * max(float(size.max()), 1e-300)
    tri, nrm, size = tri[keep], nrm[keep], size[keep]
    nrm = nrm / size[:, None]
    flip = np.einsum("ij,ij->i", nrm, outward(tri.mean(axis=1))) < 0
    tri[flip] = tri[flip][:, ::-1]
    nrm[flip] = -nrm[flip]
    return PanelSurface(tri, nrm, np.zeros(len(tri), dtype=int), (name,))


def _toward(direction: ArrayLike) -> Callable[[FloatArray], FloatArray]:
    """An ``outward`` hint for :func:`grid_triangles`: one fixed direction."""
    d = np.asarray(direction, dtype=float)

    def hint(c: FloatArray) -> FloatArray:
        return np.asarray(np.broadcast_to(d, c.shape))

    return hint


def _unit(v: FloatArray) -> FloatArray:
    return np.asarray(v / np.linalg.norm(v, axis=-1, keepdims=True))


def _arc(n0: FloatArray, n1: FloatArray, m: int) -> FloatArray:
    """``m`` unit vectors along the short great-circle arc from ``n0`` to ``n1``."""
    ang = np.arccos(np.clip(np.dot(n0, n1), -1.0, 1.0))
    s = np.linspace(0.0, 1.0, m)[:, None]
    return np.asarray((np.sin((1 - s) * ang) * n0 + np.sin(s * ang) * n1) / np.sin(ang))


def delta_body(length: float, sweep: float, thickness_ratio: float, nose_radius: float,
               *, n_face: int = 12, n_around: int = 8, n_along: int = 24,
               n_nose: int = 10) -> PanelSurface:
    """The blunted diamond-section delta body (see the module notes).

    Parameters
    ----------
    length : float
        Nose tip to base (m).
    sweep : float
        Leading-edge sweep ``Lambda`` (rad), in (0, pi/2).
    thickness_ratio : float
        ``tau``: half-height over half-span of the sharp cross-section (-).
    nose_radius : float
        Radius ``R`` of the spherical nose and of the cylindrical leading edges and ridges (m).
    n_face, n_around, n_along, n_nose : int
        Subdivisions: per flat-face side, around and along each cylinder, per side of the nose.

    Returns
    -------
    PanelSurface
        Component ``"body"``.
    """
    if not 0 < sweep < np.pi / 2 or thickness_ratio <= 0 or nose_radius <= 0:
        raise ValueError("need 0 < sweep < pi/2, thickness_ratio > 0 and nose_radius > 0")
    k, tau, R = np.tan(np.pi / 2 - sweep), thickness_ratio, nose_radius
    # station frame (X aft of the apex of P, Y right, Z down); converted to x = -X at the end
    face_n = {  # outward normals of the faces of P
        "UR": _unit(np.array([-k * tau, tau, -1.0])),
        "LR": _unit(np.array([-k * tau, tau, 1.0])),
        "LL": _unit(np.array([-k * tau, -tau, 1.0])),
        "UL": _unit(np.array([-k * tau, -tau, -1.0])),
    }
    nx = -face_n["UR"][0]
    x_apex_k = R / nx  # apex C of K, measured from the apex of P
    x_tip = x_apex_k - R  # nose tip
    x_base = x_tip + length
    C = np.array([x_apex_k, 0.0, 0.0])
    # edges of K (intersections of the inward-offset planes), as directions from C
    norm_n = np.sqrt(k**2 * tau**2 + tau**2 + 1)
    half_span_k = k * x_base - R * norm_n / tau
    half_height_k = k * tau * x_base - R * norm_n
    ends = {
        "R": np.array([x_base, half_span_k, 0.0]), "L": np.array([x_base, -half_span_k, 0.0]),
        "U": np.array([x_base, 0.0, -half_height_k]), "D": np.array([x_base, 0.0, half_height_k]),
    }
    # the right half (y >= 0) is panelled and mirrored, so that the surface is exactly
    # symmetric; the ridge cylinders and the nose are split in the plane of symmetry
    faces = {"UR": ("R", "U"), "LR": ("R", "D")}
    mid_u = _unit(face_n["UR"] + face_n["UL"])
    mid_d = _unit(face_n["LR"] + face_n["LL"])
    edges = {"R": (face_n["UR"], face_n["LR"], n_around),
             "U": (face_n["UR"], mid_u, max(n_around // 2, 1)),
             "D": (face_n["LR"], mid_d, max(n_around // 2, 1))}

    def to_geo(P: FloatArray) -> FloatArray:
        out = np.array(P, dtype=float, copy=True)
        out[..., 0] = -(out[..., 0] - x_tip)
        return out

    parts: list[PanelSurface] = []
    s = np.linspace(0.0, 1.0, n_face + 1)
    for name, (e1, e2) in faces.items():
        n = face_n[name]
        c0 = C + R * n
        d1, d2 = ends[e1] - C, ends[e2] - C
        p1 = c0 + d1 * (x_base - c0[0]) / d1[0]
        p2 = c0 + d2 * (x_base - c0[0]) / d2[0]
        # triangle c0-p1-p2 as a (u, v) grid collapsing at c0
        grid = c0 + s[:, None, None] * ((1 - s)[None, :, None] * (p1 - c0)
                                        + s[None, :, None] * (p2 - c0))
        ng = n * np.array([-1.0, 1.0, 1.0])
        parts.append(grid_triangles(to_geo(grid), _toward(ng), "body"))
    for name, (na, nb, n_arc) in edges.items():
        m = _arc(na, nb, n_arc + 1)  # (n_arc + 1, 3)
        e = _unit(ends[name] - C)
        t_max = (x_base - C[0] - R * m[:, 0]) / e[0]
        t = np.linspace(0.0, 1.0, n_along + 1)[:, None] * t_max[None, :]
        grid = C + t[..., None] * e + R * m[None, :, :]

        def out_cyl(c: FloatArray, e: FloatArray = e) -> FloatArray:
            # station frame direction from the axis, back in the geometry frame
            cs = c.copy()
            cs[:, 0] = x_tip - cs[:, 0]
            r = cs - C
            r = r - np.outer(r @ e, e)
            r[:, 0] = -r[:, 0]
            return r

        parts.append(grid_triangles(to_geo(grid), out_cyl, "body"))
    u = np.linspace(0.0, 1.0, n_nose + 1)
    uu, vv = np.meshgrid(u, 0.5 * np.linspace(0.0, 1.0, max(n_nose // 2, 1) + 1),
                         indexing="ij")
    blend = ((1 - uu)[..., None] * (1 - vv)[..., None] * face_n["UR"]
             + uu[..., None] * (1 - vv)[..., None] * face_n["LR"]
             + uu[..., None] * vv[..., None] * face_n["LL"]
             + (1 - uu)[..., None] * vv[..., None] * face_n["UL"])
    grid = C + R * _unit(blend)
    c_geo = to_geo(C[None, :])[0]

    def out_nose(c: FloatArray) -> FloatArray:
        return np.asarray(c - c_geo)

    parts.append(grid_triangles(to_geo(grid), out_nose, "body"))
    half = parts[0]
    for p in parts[1:]:
        half = half + p
    flip = np.array([1.0, -1.0, 1.0])
    mirror = PanelSurface(half.triangles[:, ::-1] * flip, half.normals * flip, half.groups,
                          half.group_names)
    return half + mirror


def wedge_fin(root_le: ArrayLike, root_chord: float, height: float, le_sweep: float,
              half_angle: float, *, root_slope: float = 0.0, n_chord: int = 8,
              n_span: int = 8, name: str = "fin") -> PanelSurface:
    """A vertical fin of wedge section on the upper side (geometry frame, m).

    The trailing edge is vertical; the half-thickness grows linearly from zero at the leading
    edge to ``chord tan(half_angle)`` at the trailing edge.

    Parameters
    ----------
    root_le : array_like, shape (3,)
        Root leading-edge point (m).
    root_chord, height : float
        Root chord and height above the root (m).
    le_sweep : float
        Leading-edge sweep (rad); the tip chord is ``root_chord - height tan(le_sweep)``.
    half_angle : float
        Wedge half-angle (rad).
    root_slope : float
        ``dz/dx`` of the root line (the body's ridge), so the root sits on the body.
    n_chord, n_span : int
        Panels per face chordwise and spanwise.
    name : str
        Component name.

    Returns
    -------
    PanelSurface
        Both faces of the fin.
    """
    x0, _, z0 = (float(v) for v in np.asarray(root_le, dtype=float))
    tip_chord = root_chord - height * np.tan(le_sweep)
    if tip_chord <= 0:
        raise ValueError(f"fin tip chord {tip_chord:.4g} m must be positive")
    xi = np.linspace(0.0, 1.0, n_chord + 1)[:, None]
    eta = np.linspace(0.0, 1.0, n_span + 1)[None, :]
    chord = root_chord + eta * (tip_chord - root_chord)
    x_le = x0 - eta * height * np.tan(le_sweep)
    x = x_le - xi * chord
    z = z0 + root_slope * (x - x0) * (1 - eta) - eta * height
    parts = []
    for side in (1.0, -1.0):
        y = side * xi * chord * np.tan(half_angle)
        pts = np.stack([x, y, z], axis=-1)
        parts.append(grid_triangles(pts, _toward([0.0, side, 0.0]), name))
    return parts[0] + parts[1]


def wedge_elevon(hinge_x: float, y_inner: float, y_outer: float, chord: float,
                 half_angle: float, *, n_chord: int = 4, n_span: int = 8,
                 name: str = "elevon_right") -> PanelSurface:
    """A trailing-edge control surface of wedge section behind the base (geometry frame, m).

    The hinge line is ``x = hinge_x, z = 0`` from ``y_inner`` to ``y_outer`` (negative ``y``
    for a left elevon); the surface extends aft by ``chord`` with faces at ``+-half_angle``.

    Parameters
    ----------
    hinge_x : float
        Hinge-line x (m), negative (aft of the nose).
    y_inner, y_outer : float
        Spanwise extent (m); the sign picks the side.
    chord : float
        Chord aft of the hinge (m).
    half_angle : float
        Wedge half-angle (rad).
    n_chord, n_span : int
        Panels per face.
    name : str
        Component name.

    Returns
    -------
    PanelSurface
        Upper and lower faces.
    """
    xi = np.linspace(0.0, 1.0, n_chord + 1)[:, None]
    y = np.linspace(y_inner, y_outer, n_span + 1)[None, :]
    x = hinge_x - xi * chord + 0 * y
    parts = []
    for side in (1.0, -1.0):  # lower (z > 0) and upper faces
        z = side * xi * chord * np.tan(half_angle) + 0 * y
        pts = np.stack([x, np.broadcast_to(y, x.shape), z], axis=-1)
        parts.append(grid_triangles(pts, _toward([0.0, 0.0, side]), name))
    return parts[0] + parts[1]


def flat_plate(length: float, width: float, *, n: int = 4, two_sided: bool = True,
               name: str = "plate") -> PanelSurface:
    """A rectangular flat plate in the x-y plane, centred on the origin (m).

    Parameters
    ----------
    length, width : float
        Extent along x and y (m).
    n : int
        Panels per side.
    two_sided : bool
        Panel both faces (normals +z and -z) or only the lower one (+z).
    name : str
        Component name.

    Returns
    -------
    PanelSurface
        The plate, for the analytic Newtonian limit ``C_N = 2 sin^2 alpha``.
    """
    x = np.linspace(length / 2, -length / 2, n + 1)
    y = np.linspace(-width / 2, width / 2, n + 1)
    xx, yy = np.meshgrid(x, y, indexing="ij")
    pts = np.stack([xx, yy, 0 * xx], axis=-1)
    out = grid_triangles(pts, _toward([0.0, 0.0, 1.0]), name)
    if two_sided:
        out = out + grid_triangles(pts, _toward([0.0, 0.0, -1.0]), name)
    return out
