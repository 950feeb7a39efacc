"""Structured graded meshes generated in code (no external mesher).

Every body is a tensor-product block in reference coordinates, graded so the
elements are fine (size ``h``) in the contact zone and grow geometrically away
from it, then mapped so its contact face follows a profile. Both bodies of a
contact pair are built on the SAME in-plane grid in the refined zone, so their
surface nodes coincide there and node-to-node pairing is exact for small
strain / infinitesimal sliding (theory §5).

Quadratic geometry (MeshQuad2 / MeshHex2) is used with quadratic elements so
that mid-side nodes sit on the true profile: with straight chords the gap at a
mid-side node would be off by h^2/(8R), i.e. ~(h/a)^2/8 of the Hertz approach,
which is 0.1 % at h = a/10 -- as large as the accuracy target.

Axis conventions: 2D (axisymmetric r-z, plane strain x-y): coordinate 0 is the
lateral one (r or x, the sliding direction in plane strain), coordinate 1 the
vertical one. 3D: x is the sliding direction, y across the track (half model
y >= 0, cut on the sliding plane y = 0), z vertical. The disc (lower body)
occupies vertical coordinate <= 0 with its top face at 0; the pin (upper body)
has its lowest point at 0 and its contact face at height ``profile(lateral)``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from lifepredict.errors import InputError, require_positive

Profile = Callable[[np.ndarray], np.ndarray]


def graded_coordinates(h_mm: float, zone_mm: float, length_mm: float, growth: float = 1.3) -> np.ndarray:
    """Node coordinates 0 = x0 < x1 < ... = length: spacing ``h`` up to ``zone``, then x growth per element.

    The last element is stretched/shrunk so the grid ends exactly at ``length``.
    """
    h = require_positive("element size", h_mm, "mm")
    zone = max(float(zone_mm), 0.0)
    length = require_positive("domain length", length_mm, "mm")
    if growth < 1.0:
        raise InputError(f"mesh growth ratio must be >= 1, got {growth:g}")
    n_uniform = int(np.ceil(min(zone, length) / h - 1e-9))
    xs = list(np.arange(n_uniform + 1) * h)
    step = h
    while xs[-1] < length - 1e-12 * length:
        step *= growth
        xs.append(xs[-1] + step)
    xs = np.asarray(xs)
    if len(xs) > 2 and xs[-1] - length > 0.5 * (xs[-1] - xs[-2]):
        xs = xs[:-1]  # drop a near-empty last element rather than make a sliver
    xs[-1] = length
    return xs


def symmetric_coordinates(h_mm: float, zone_mm: float, length_mm: float, growth: float = 1.3) -> np.ndarray:
    """Graded coordinates on [-length, length], fine around 0 (mirror of ``graded_coordinates``)."""
    half = graded_coordinates(h_mm, zone_mm, length_mm, growth)
    return np.concatenate([-half[:0:-1], half])


@dataclass
class BodyMesh:
    """One body: the scikit-fem mesh plus the named node sets the contact model needs.

    ``surface_nodes``: indices (into ``mesh.doflocs``) of the nodes on the contact face;
    ``outer_nodes``: the truncated far boundary (Dirichlet: fixed, rigid approach or
    half-space displacements); ``top_nodes``: the loaded face of the pin (or the fixed
    bottom of the disc); ``axis_nodes``: r = 0 (axisymmetric) or the symmetry plane y = 0 (3D).
    ``is_pin``: the upper body (contact face facing down).
    """

    mesh: object
    surface_nodes: np.ndarray
    outer_nodes: np.ndarray
    top_nodes: np.ndarray
    axis_nodes: np.ndarray
    is_pin: bool
    sides_nodes: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))

    @property
    def nodes(self) -> np.ndarray:
        return self.mesh.doflocs

    @property
    def n_nodes(self) -> int:
        return self.mesh.doflocs.shape[1]


def _close(a, b, scale):
    return np.abs(a - b) <= 1e-9 * scale


def _node_tolerance(points, *grids) -> float:
    """The ``scale`` of ``_close`` for a block: its extent, but at most 1e6 x the smallest node step
    of its grids (mid-side nodes: half the element), so that the tolerance stays a millionth of the
    node step. 1e-9 x the extent alone was 6e-9 mm on a ring section (body 6 mm, 10 mm off the
    axis), the node step of a 1e-6 N contact 2e-8 mm: the next node layer was almost inside it."""
    extent = max(float(np.ptp(p)) for p in points)
    step = min(float(np.min(np.diff(np.asarray(g, dtype=float)))) for g in grids if len(g) > 1)
    return min(extent, 1e6 * 0.5 * step)


def _check_not_folded(mesh) -> None:
    """Raise if the isoparametric map of an element changes orientation (folded element).

    det(dF) at the 3 x 3 Lobatto points (corners, mid-sides, centre) of every element must have
    one sign over the whole mesh (the tensor grid's orientation)."""
    pts = np.array([0.0, 0.5, 1.0])
    ref = np.array(np.meshgrid(pts, pts)).reshape(2, -1)
    det = mesh._mapping().detDF(ref)
    sign = np.sign(np.median(det))
    bad = np.flatnonzero(np.min(sign * det, axis=1) <= 0.0)
    if bad.size:
        c = mesh.doflocs[:, mesh.t[:, bad[0]]].mean(axis=1)
        raise InputError(f"mesh: {bad.size} element(s) folded by the face profile (first near "
                         f"({c[0]:.4g}, {c[1]:.4g}) mm): the profile crosses the next node layer; "
                         "use a finer first layer or a smoother profile")


def projected_face_areas(x_face_mm: np.ndarray, axisymmetric: bool) -> np.ndarray:
    """Tributary areas of the nodes of a quadratic (Q2) face, projected on the contact plane.

    ``x_face_mm``: lateral coordinates of the face nodes in order, corner, mid-side, corner, ...
    (odd count; mid-side nodes at the element mid-points, as ``block_2d`` places them). Returns
    A_i = integral of N_i dx (x 2 pi x axisymmetric) over the face's projection: for a face whose
    nodes moved only vertically (a worn face, ``block_2d(profile=...)``) these are the areas of
    the flat face, the weights of the vertical (gap-direction) wear depth in the worn volume."""
    x = np.asarray(x_face_mm, dtype=float)
    if x.size < 3 or x.size % 2 == 0:
        raise InputError("a quadratic face needs an odd number (>= 3) of nodes")
    gp, gw = np.polynomial.legendre.leggauss(4)
    t = 0.5 * (gp + 1.0)
    shape = np.array([2 * (t - 0.5) * (t - 1.0), 4 * t * (1.0 - t), 2 * t * (t - 0.5)])   # (3, nq)
    x0, x2 = x[0:-1:2], x[2::2]
    xq = x0[:, None] + (x2 - x0)[:, None] * t[None, :]                                  # (ne, nq)
    weight = 0.5 * gw[None, :] * (x2 - x0)[:, None] * (2.0 * np.pi * xq if axisymmetric else 1.0)
    local = np.einsum("aq,eq->ea", shape, weight)                                        # (ne, 3)
    areas = np.zeros(x.size)
    idx = np.arange(0, x.size - 1, 2)
    for a in range(3):
        np.add.at(areas, idx + a, local[:, a])
    return areas


def face_areas(x_face_mm: np.ndarray, y_face_mm: np.ndarray, axisymmetric: bool) -> np.ndarray:
    """Tributary areas A_i = integral of N_i ds (x 2 pi x axisymmetric) over a curved quadratic face.

    Nodes in order corner, mid-side, corner, ... (as ``projected_face_areas``), at positions
    (x, y); each edge is the isoparametric quadratic through its three nodes, integrated with the
    4-point Gauss rule on its arc length (the rule of a scikit-fem ``FacetBasis`` with intorder 6,
    without its inverse map). For a flat face this is ``projected_face_areas``."""
    x, y = np.asarray(x_face_mm, dtype=float), np.asarray(y_face_mm, dtype=float)
    if x.size < 3 or x.size % 2 == 0 or y.shape != x.shape:
        raise InputError("a quadratic face needs an odd number (>= 3) of nodes, with x and y alike")
    gp, gw = np.polynomial.legendre.leggauss(4)
    t = 0.5 * (gp + 1.0)
    shape = np.array([2 * (t - 0.5) * (t - 1.0), 4 * t * (1.0 - t), 2 * t * (t - 0.5)])   # (3, nq)
    dshape = np.array([4 * t - 3.0, 4.0 - 8.0 * t, 4 * t - 1.0])                          # d/dt
    xe = np.stack([x[0:-1:2], x[1::2], x[2::2]], axis=1)                                 # (ne, 3)
    ye = np.stack([y[0:-1:2], y[1::2], y[2::2]], axis=1)
    # differences to the edge's first node: a face 10 mm off the axis with 1e-8 mm edges keeps its
    # tangent to relative 1e-7 instead of losing it to ulp(10 mm)
    dx, dy = xe - xe[:, :1], ye - ye[:, :1]
    ds = np.hypot(dx @ dshape, dy @ dshape)                                              # (ne, nq)
    xq = xe[:, :1] + dx @ shape
    weight = 0.5 * gw[None, :] * ds * (2.0 * np.pi * xq if axisymmetric else 1.0)
    local = np.einsum("aq,eq->ea", shape, weight)
    areas = np.zeros(x.size)
    idx = np.arange(0, x.size - 1, 2)
    for a in range(3):
        np.add.at(areas, idx + a, local[:, a])
    return areas


def block_2d(xs: np.ndarray, heights: np.ndarray, *, pin: bool, profile: Profile | None = None,
             axis_at_zero: bool = False, quadratic: bool = True) -> BodyMesh:
    """Quadrilateral block on the tensor grid ``xs`` x ``heights``.

    Disc (``pin=False``): vertical coordinate -heights[::-1] .. 0 (fine at the top, 0); with a
    ``profile`` d(x) >= 0 (worn material, e.g. a wear groove) the top face is moved down to
    y = -d(x): y = y_ref - d(x)*(1 + y_ref/H), the bottom stays at -H.
    Pin (``pin=True``): reference height eta in ``heights`` (fine at 0), mapped to
    y = profile(x) + eta*(H - profile(x))/H so the bottom follows the profile and the
    top stays flat at y = H.
    Only the vertical coordinate is mapped (columns stay vertical, x of every node, mid-side
    nodes included, is that of the tensor grid), so the pin and disc faces keep coincident
    lateral node positions. An element the mapping folds (Jacobian changing sign: a profile
    that crosses the next node layer) raises ``InputError``.
    """
    from skfem import MeshQuad, MeshQuad2

    heights = np.asarray(heights, dtype=float)
    height = heights[-1]
    ys = heights if pin else -heights[::-1]
    base = MeshQuad.init_tensor(np.asarray(xs, float), ys)
    mesh = MeshQuad2.from_mesh(base) if quadratic else base
    pts = mesh.doflocs.copy()
    if profile is not None:
        g = np.asarray(profile(pts[0]), dtype=float)
        if pin:
            if np.any(g >= height):
                raise InputError("pin height must exceed the profile height over the modelled width")
            pts[1] = g + pts[1] * (height - g) / height
        else:
            if np.any(g < 0) or np.any(g >= height):
                raise InputError("disc face depth must lie in [0, disc height) over the modelled width")
            pts[1] = pts[1] - g * (1.0 + pts[1] / height)
        mesh = MeshQuad2(pts, mesh.t) if quadratic else MeshQuad(pts, mesh.t)
        _check_not_folded(mesh)
    pts = mesh.doflocs
    scale = _node_tolerance(pts, xs, heights)
    x, y = pts
    xmin, xmax = xs[0], xs[-1]
    face = profile(x) if profile is not None else 0.0
    if pin:
        surface = np.nonzero(_close(y - face, 0.0, scale))[0]
        top = np.nonzero(_close(y, height, scale))[0]
    else:
        surface = np.nonzero(_close(y + face, 0.0, scale))[0]
        top = np.nonzero(_close(y, -height, scale))[0]
    side_max = np.nonzero(_close(x, xmax, scale))[0]
    side_min = np.nonzero(_close(x, xmin, scale))[0]
    axis = side_min if axis_at_zero else np.zeros(0, dtype=int)
    sides = side_max if axis_at_zero else np.union1d(side_min, side_max)
    outer = np.union1d(top, sides)
    return BodyMesh(mesh, surface, outer, top, axis, pin, sides)


def block_3d(xs: np.ndarray, ys: np.ndarray, heights: np.ndarray, *, pin: bool,
             profile: Profile | None = None, quadratic: bool = False) -> BodyMesh:
    """Hexahedral block on ``xs`` x ``ys`` x heights; the pin's bottom follows ``profile(sqrt(x^2+y^2))``.

    ``ys`` starts at 0: the half model cut on the sliding plane y = 0 (symmetry).
    """
    from skfem import MeshHex, MeshHex2

    if profile is None:
        profile = np.zeros_like
    heights = np.asarray(heights, dtype=float)
    height = heights[-1]
    zs = heights if pin else -heights[::-1]
    base = MeshHex.init_tensor(np.asarray(xs, float), np.asarray(ys, float), zs)
    mesh = MeshHex2.from_mesh(base) if quadratic else base
    pts = mesh.doflocs.copy()
    if pin:
        g = profile(np.hypot(pts[0], pts[1]))
        if np.any(g >= height):
            raise InputError("pin height must exceed the profile height over the modelled width")
        pts[2] = g + pts[2] * (height - g) / height
        mesh = MeshHex2(pts, mesh.t) if quadratic else MeshHex(pts, mesh.t)
    pts = mesh.doflocs
    scale = _node_tolerance(pts, xs, ys, heights)
    x, y, z = pts
    if pin:
        surface = np.nonzero(_close(z, profile(np.hypot(x, y)), scale))[0]
        top = np.nonzero(_close(z, height, scale))[0]
    else:
        surface = np.nonzero(_close(z, 0.0, scale))[0]
        top = np.nonzero(_close(z, -height, scale))[0]
    sym = np.nonzero(_close(y, ys[0], scale))[0]
    sides = np.nonzero(_close(x, xs[0], scale) | _close(x, xs[-1], scale) | _close(y, ys[-1], scale))[0]
    outer = np.union1d(top, sides)
    return BodyMesh(mesh, surface, outer, top, sym, pin, sides)


def sphere_profile(radius_mm: float) -> Profile:
    """Height of a sphere (or cylinder) of radius R above its lowest point: R - sqrt(R^2 - r^2)."""
    r0 = float(radius_mm)

    def profile(r):
        r = np.asarray(r, dtype=float)
        # r^2 / (R + sqrt(R^2 - r^2)), the same height without the cancellation of R - sqrt(R^2 - r^2):
        # that difference loses ~eps R absolute, which at r ~ 1e-7 R (a tiny load's contact, where the
        # height is 5e-15 R) was a 2 % error in the gap and 68 % in the cylinder-2d p_max at 1e-9 N/mm
        return r * r / (r0 + np.sqrt(np.clip(r0 * r0 - r * r, 0.0, None)))

    return profile
