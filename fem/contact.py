"""Frictional deformable-deformable contact on condensed compliance (theory §2, 5).

Model (small strain, infinitesimal sliding, node-to-node on coincident surface
grids): candidate node i of the pin faces node i of the disc. With nodal contact
force f_i >= 0 (pin pushed up, disc pushed down) and, in gross sliding, Coulomb
friction mu*f_i opposing the sliding of the pin (pin slides in +x: -mu*f_i on
the pin, +mu*f_i on the disc; eq. 2.4 with |q| = mu*p), the gap is

    g = b - delta + M f,   M = sum_bodies (C_nn + s_t mu C_nt) + diag(extra)

where C_nn / C_nt are each body's normal displacement (into the body) at the
candidates from unit normal / unit +x tangential nodal forces, s_t = -1 (pin) /
+1 (disc), b the initial gap plus any offset (wear) and the far-field response,
and delta the rigid approach of the pin, a Lagrange multiplier for the load
sum(f) = F. Signorini (eqs. 2.1-2.3): f >= 0, g >= 0, f.g = 0. This small
dense (non-symmetric when mu != 0) LCP is solved exactly by a primal-dual
active-set (semi-smooth Newton) method, no penalty.

C is built once per mesh: one sparse LU per body with the candidate dofs
ordered last, whose trailing block is the condensed (Schur) stiffness; its
dense inverse is C (fem/ordering.py: this replaced one back-substitution per
candidate column, which dominated the 3D cost). Re-solving with another load, gap offset, extra compliance or
friction coefficient costs only the dense LCP (milliseconds), which is what the
wear processor needs.

One factorisation per distinct mesh (``CondensationCache``): a body whose mesh is a copy of an
already condensed one scaled by lambda (same connectivity, nodes lambda x the old ones, same
material, supports and candidates) is condensed by scaling, not refactorised. Linear elasticity
has no length scale: K(lambda) = lambda^k K (k = 1 for 3D and axisymmetric, 0 for plane strain),
so C(lambda) = C / lambda^k; the half-space (Boussinesq/Cerruti) boundary values are homogeneous of
degree -1 in the distance, so the far-field response scales as 1 / lambda whatever k; the
tributary areas scale as lambda^(k+1). The wear processor's re-meshes of a growing contact are such
copies (fem.wear_scenes sizes the blocks with the refined zone).

Disk store (opt-in: ``CondensationCache(directory=...)``, for the process-wide cache the environment
variable LIFEPREDICT_FE_CACHE=DIR): every body condensed here (factorised or mirrored) is also
written as one .npz (candidate compliance, far field, areas, node positions; no factor), named by
what the in-memory key holds except the modulus and by the node positions relative to the mesh
extent. A later process that builds lambda x the same mesh, of any modulus E, reads it instead of
assembling and factorising: K = lambda^k (E / E_stored) K_stored, so C, the far field and the areas
scale as above, and C and the far field also as E_stored / E. The sparse factor is made again only
if a displacement field is asked for (``LazyFactor``). Entry names and contents carry
``code_version()`` (a digest of the condensation sources and library versions): an edited source
never reads an old entry (old files are not deleted). Writes are atomic
(``lifepredict.files.atomic_write``); an unreadable or mismatched entry is logged as a warning,
condensed again and overwritten.
"""
from __future__ import annotations

import hashlib
import os
import time
import zipfile
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from lifepredict.errors import ConvergenceError, InputError, require_array, require_nonnegative, require_positive
from lifepredict.files import atomic_write
from lifepredict.physics.materials import Material
from lifepredict.progress import get_logger

from fem.elasticity import Stiffness, assemble_stiffness
from fem.halfspace import boussinesq, cerruti
from fem.meshes import BodyMesh, face_areas, projected_face_areas
from fem.ordering import SchurFactor, nested_dissection, node_adjacency, resolve_backend
from fem.results import ContactResult

FAR_FIELDS = ("half-space", "clamped")
CACHE_ENV = "LIFEPREDICT_FE_CACHE"   # directory of the process-wide cache's disk store (unset: memory only)
_LOG = get_logger(__name__)


@dataclass
class BodyCompliance:
    """One body condensed onto the candidate nodes (see module docstring for the signs)."""

    name: str
    body: BodyMesh
    stiffness_or_none: Stiffness | None   # None once condensed: assembled again on first use (stress fields)
    candidate_nodes: np.ndarray
    normal_sign: float          # +1: pin (into-body normal is +vertical), -1: disc
    friction_sign: float        # direction of the friction force on this body along +x: pin -1, disc +1
    fixed_dofs: np.ndarray
    free_dofs: np.ndarray
    fixed_unit_normal: np.ndarray      # Dirichlet values per N of total normal load (half-space far field)
    fixed_unit_tangential: np.ndarray  # ... per N of tangential load on this body along +x
    rigid_dofs: np.ndarray      # pin: vertical Dirichlet dofs that carry the rigid approach -delta
    lu: SchurFactor
    c_nn: np.ndarray
    c_nt: np.ndarray | None
    far_n: np.ndarray           # normal displacement at candidates per N of normal far-field load
    far_t: np.ndarray           # ... per N of tangential far-field load
    area_mm2: np.ndarray        # tributary areas of the candidates (whole ring for axisymmetric)
    material: Material | None = None
    kind: str = ""
    intorder: int | None = None
    scale: float = 1.0          # this mesh = scale x the factorised one (1: factorised here)
    matrix_or_none: object = None            # the stiffness matrix kept after condensation (csr)
    source: "BodyCompliance | None" = None   # a scaled (or mirrored) copy: the condensed body it maps
    dof_map: np.ndarray | None = None        # mirrored copy: dof d is the source's dof_map[d] ...
    dof_sign: np.ndarray | None = None       # ... with this sign (-1: the vertical components)

    @property
    def stiffness(self) -> Stiffness:
        """The body's assembled stiffness with its bases. Not kept after condensation (the 3D bases
        are ~150 MB a body and a wear run never needs them): assembled again when a stress field is
        asked for."""
        if self.stiffness_or_none is None:
            self.stiffness_or_none = assemble_stiffness(self.body.mesh, self.material, self.kind, self.intorder)
        return self.stiffness_or_none

    @property
    def matrix(self):
        """Stiffness matrix K [N/mm] (a scaled copy: scale^k times its source's)."""
        if self.matrix_or_none is not None:
            return self.matrix_or_none
        if self.stiffness_or_none is not None:
            return self.stiffness_or_none.matrix
        if self.source is not None:
            m = self.source.matrix * (self.scale / self.source.scale) ** stiffness_exponent(self.kind)
            if self.dof_map is not None:
                d = sp.diags(self.dof_sign)
                m = (d @ m[self.dof_map][:, self.dof_map] @ d).tocsr()
            return m
        return self.stiffness.matrix

    @property
    def dim(self) -> int:
        return self.body.mesh.doflocs.shape[0]

    def dof(self, nodes, component) -> np.ndarray:
        return self.dim * np.asarray(nodes, dtype=int) + component


def _ordered_q2_face(x: np.ndarray) -> bool:
    """Are the face nodes, sorted by x, corner, mid-side, corner, ... of Q2 edges (a face that is a
    graph over x, mid-side nodes at the edge mid-points as ``block_2d`` places them)?"""
    if x.size < 3 or x.size % 2 == 0:
        return False
    x0, xm, x2 = x[:-1:2], x[1::2], x[2::2]
    return bool(np.all(x2 > x0) and np.all(np.abs(xm - 0.5 * (x0 + x2)) <= 1e-6 * (x2 - x0)))


def tributary_areas(body: BodyMesh, stiffness: Stiffness, nodes: np.ndarray) -> np.ndarray:
    """A_i = integral of the nodal shape function over the contact face [mm^2] (x 2 pi r for axisymmetric).

    A consistent nodal load for a uniform pressure p is p*A_i, so p_i = f_i/A_i is exact for
    uniform pressure and the "tributary area" route of theory §5 for any element order.
    """
    from skfem import FacetBasis, LinearForm, MeshQuad2, asm

    mesh = body.mesh
    if isinstance(mesh, MeshQuad2):
        face = body.surface_nodes[np.argsort(mesh.doflocs[0, body.surface_nodes], kind="stable")]
        height, x = mesh.doflocs[1, face], mesh.doflocs[0, face]
        flat = face.size % 2 == 1 and np.ptp(height) <= 1e-14 * max(np.ptp(mesh.doflocs[1]), 1e-300) and \
            np.allclose(x[1::2], 0.5 * (x[:-1:2] + x[2::2]), rtol=0.0, atol=1e-12 * max(np.ptp(x), 1e-300))
        if flat:
            # flat 2D face (the half-space blocks): its projection is the face itself, and the
            # 4-point Gauss rule of ``projected_face_areas`` integrates N_i (x 2 pi r) exactly, as
            # the FacetBasis below does, without building a facet basis (~3 ms a body)
            areas = np.zeros(body.n_nodes)
            areas[face] = projected_face_areas(x, stiffness.kind == "axisymmetric")
            return areas[nodes]
        if _ordered_q2_face(x):
            # a curved 2D face that is a graph over x (the clamped sphere, the ring section): the same
            # 4-point Gauss rule on the arc length. Not FacetBasis: its isoparametric inverse map has an
            # absolute 1e-12 Newton tolerance on the reference coordinates, which resolve only
            # ulp(x)/h -- 5e-11 for the ring section 10 mm off the axis with h = 0.05 b = 4e-5 mm at a
            # 1 N load, so every ring load below ~1e4 N stalled there (and a re-mesh at mesh 0.05 did)
            areas = np.zeros(body.n_nodes)
            areas[face] = face_areas(x, height, stiffness.kind == "axisymmetric")
            return areas[nodes]
    on_face = np.zeros(body.n_nodes, dtype=bool)
    on_face[body.surface_nodes] = True
    facets = mesh.boundary_facets()
    facet_nodes = mesh.facets[:, facets]
    keep = facets[np.all(on_face[facet_nodes], axis=0)]
    fb = FacetBasis(mesh, stiffness.scalar_basis.elem, facets=keep, intorder=6)
    axisym = stiffness.kind == "axisymmetric"

    @LinearForm
    def area(v, w):
        return 2.0 * np.pi * w.x[0] * v if axisym else v

    return asm(area, fb)[nodes]


def _schur_factor(name, body, stiffness, candidates, fixed, vert, with_tangential):
    """(factor, free dofs, positions of the normal candidate dofs among them): the free-free stiffness
    factorised with the candidate dofs (normal, then tangential) last."""
    k = stiffness.matrix
    dim = body.mesh.doflocs.shape[0]
    ndof = k.shape[0]
    free = np.setdiff1d(np.arange(ndof), fixed)
    pos = np.full(ndof, -1)
    pos[free] = np.arange(free.size)
    n_pos = pos[dim * candidates + vert]
    t_pos = pos[dim * candidates] if with_tangential else np.zeros(0, dtype=int)
    if np.any(n_pos < 0) or np.any(t_pos < 0):
        raise InputError(f"{name}: a contact candidate node is constrained; reduce the candidate zone")
    last = np.concatenate([n_pos, t_pos])
    node_order = nested_dissection(body.mesh.doflocs,
                                   node_adjacency(stiffness.element_dofs, body.n_nodes))
    dof_order = pos[(dim * node_order[:, None] + np.arange(dim)).ravel()]
    dof_order = dof_order[dof_order >= 0]
    is_last = np.zeros(free.size, dtype=bool)
    is_last[last] = True
    return SchurFactor(k[free][:, free], last, dof_order[~is_last[dof_order]]), free, n_pos


def _condense(name, body, stiffness, candidates, normal_sign, friction_sign, fixed, fixed_n, fixed_t,
              rigid, vert, with_tangential):
    """Factorise the free-free stiffness with the candidate dofs last; compliance = inverse Schur block."""
    k = stiffness.matrix
    factor, free, n_pos = _schur_factor(name, body, stiffness, candidates, fixed, vert, with_tangential)
    compliance = np.linalg.inv(factor.schur)
    nc = candidates.size
    # displacement into the body per unit force into the body: the two normal signs cancel
    c_nn = np.ascontiguousarray(compliance[:nc, :nc])
    c_nt = np.ascontiguousarray(normal_sign * compliance[:nc, nc:]) if with_tangential else None
    kfd = k[free][:, fixed]
    far = factor.solve(-np.column_stack([kfd @ fixed_n, kfd @ fixed_t]))
    far_n = normal_sign * far[n_pos, 0]
    far_t = normal_sign * far[n_pos, 1]
    area = tributary_areas(body, stiffness, candidates)
    return BodyCompliance(name, body, stiffness, candidates, normal_sign, friction_sign, fixed, free,
                          fixed_n, fixed_t, rigid, factor, c_nn, c_nt, far_n, far_t, area,
                          stiffness.material, stiffness.kind)


def stiffness_exponent(kind: str) -> int:
    """k in K(lambda * mesh) = lambda^k K(mesh): stiffness ~ E L in 3D and axisymmetric (whole ring),
    E (per unit thickness) in plane strain."""
    return 0 if kind == "plane-strain" else 1


class ScaledFactor:
    """The factorisation of K seen as that of lambda^k K (a scaled copy of the mesh)."""

    def __init__(self, base, factor: float):
        self.base = base
        self.factor = float(factor)

    @property
    def schur(self) -> np.ndarray:
        return self.factor * self.base.schur

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        return self.base.solve(rhs) / self.factor


def _candidate_order(mapped: np.ndarray, src_nodes: np.ndarray) -> np.ndarray | None:
    """q with mapped == src_nodes[q] (the same candidate set in another order), else None.

    The model orders its candidates by their exact lateral coordinates, and nodes of one grid
    column differ by ulps (Hex2 mid-nodes): a scaled copy may list them in another order."""
    if mapped.size != src_nodes.size:
        return None
    o = np.argsort(src_nodes)
    idx = np.minimum(np.searchsorted(src_nodes[o], mapped), mapped.size - 1)
    if not np.array_equal(src_nodes[o][idx], mapped):
        return None
    return o[idx]


def _scaled_body(src: BodyCompliance, lam: float, name, body, candidates, fixed, fixed_n, fixed_t,
                 rigid) -> BodyCompliance | None:
    """``src`` condensed on a mesh ``lam`` times larger (module docstring): no factorisation.
    None if the candidates are not the source's."""
    q = _candidate_order(candidates, src.candidate_nodes)
    if q is None:
        return None
    k = stiffness_exponent(src.kind)
    cs = lam ** -k
    base = src.lu.base if isinstance(src.lu, ScaledFactor) else src.lu
    total = src.scale * lam
    qq = np.ix_(q, q)
    return BodyCompliance(name, body, None, candidates, src.normal_sign, src.friction_sign, fixed,
                          src.free_dofs, fixed_n, fixed_t, rigid, ScaledFactor(base, total ** k),
                          src.c_nn[qq] * cs, None if src.c_nt is None else src.c_nt[qq] * cs, src.far_n[q] / lam,
                          src.far_t[q] / lam, src.area_mm2[q] * lam ** (k + 1), src.material, src.kind,
                          src.intorder, total, source=src.source if src.source is not None else src)


class MappedFactor:
    """The factorisation of K_src seen as that of K = s D P^T K_src P D: the free dofs of a mirrored
    copy map to the source's (``free_map``) with signs ``free_sign`` (D), stiffness factor s."""

    def __init__(self, base, free_map: np.ndarray, free_sign: np.ndarray, factor: float, last_sign: np.ndarray):
        self.base, self.free_map, self.free_sign, self.factor = base, free_map, free_sign, float(factor)
        self.last_sign = last_sign
        self.backend_ = getattr(base, "backend_", "")

    @property
    def schur(self) -> np.ndarray:
        d = self.last_sign
        return self.factor * (d[:, None] * self.base.schur * d[None, :])

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        rhs = np.asarray(rhs, dtype=float)
        sign = self.free_sign if rhs.ndim == 1 else self.free_sign[:, None]
        b = np.zeros((self.base.n,) + rhs.shape[1:])
        b[self.free_map] = sign * rhs
        return sign * self.base.solve(b)[self.free_map] / self.factor


def _mirror_map(points: np.ndarray, src_points: np.ndarray, vert: int, rtol: float):
    """(lambda, perm) with points[:, i] = lambda * R src_points[:, perm[i]], R the reflection of the
    vertical axis, or None. Nodes are matched by their sorted rounded coordinates."""
    q = np.array(points, dtype=float, copy=True)
    q[vert] *= -1.0
    lam = float(np.linalg.norm(q) / np.linalg.norm(src_points))
    if not lam > 0:
        return None
    q /= lam
    scale = float(np.max(np.abs(src_points)))
    grid = 1e-6 * scale   # far below any node spacing, far above round-off

    def order(p):
        return np.lexsort(np.round(p / grid).astype(np.int64)[::-1])

    o_new, o_src = order(q), order(src_points)
    perm = np.empty(q.shape[1], dtype=np.int64)
    perm[o_new] = o_src
    if np.max(np.abs(q - src_points[:, perm])) > rtol * scale:
        return None
    return lam, perm


def _same_elements(t_new: np.ndarray, t_src: np.ndarray, perm: np.ndarray) -> bool:
    """Do the new elements, with their nodes mapped by ``perm``, make the source's element set?"""
    a = np.sort(perm[t_new], axis=0)
    b = np.sort(t_src, axis=0)
    return np.array_equal(a[:, np.lexsort(a[::-1])], b[:, np.lexsort(b[::-1])])


def _mirrored_body(src: BodyCompliance, lam: float, perm: np.ndarray, name, body, candidates, normal_sign,
                   friction_sign, fixed, fixed_n, fixed_t, rigid, vert, with_tangential):
    """``src`` condensed on its mirror image (vertical axis reflected, scaled by ``lam``, nodes
    renumbered by ``perm``): the pin's block condenses the disc's of a flat (half-space) pair of one
    material. Stiffness K = lam^k D P^T K_src P D (D: -1 on the vertical dofs), so the compliance is
    D C_src D / lam^k; the far field is solved with the source's factor. None if the supports or
    the candidates do not map onto the source's."""
    dim = body.mesh.doflocs.shape[0]
    q = _candidate_order(perm[candidates], src.candidate_nodes)
    if q is None:
        return None
    ndof = dim * body.n_nodes
    dof_map = (dim * perm[:, None] + np.arange(dim)).ravel()
    dof_sign = np.ones(ndof)
    dof_sign[vert::dim] = -1.0
    if not np.array_equal(np.sort(dof_map[fixed]), src.fixed_dofs):
        return None
    k = stiffness_exponent(src.kind)
    s = lam ** k
    free = np.setdiff1d(np.arange(ndof), fixed)
    src_pos = np.full(ndof, -1)
    src_pos[src.free_dofs] = np.arange(src.free_dofs.size)
    free_map = src_pos[dof_map[free]]
    nc = candidates.size
    last_sign = np.concatenate([-np.ones(nc), np.ones(nc if with_tangential else 0)])
    factor = MappedFactor(src.lu, free_map, dof_sign[free], s, last_sign)
    qq = np.ix_(q, q)
    c_nn = src.c_nn[qq] / s
    # normal-tangential block: one vertical index, so the reflection flips its sign
    c_nt = None if src.c_nt is None else (normal_sign / src.normal_sign) * (-src.c_nt[qq]) / s
    # far field: the new supports' values carried to the source's dofs, solved there, carried back
    u_src = np.zeros((src.fixed_dofs.size, 2))
    at = np.searchsorted(src.fixed_dofs, dof_map[fixed])
    u_src[at, 0] = dof_sign[fixed] * fixed_n
    u_src[at, 1] = dof_sign[fixed] * fixed_t
    ksrc = src.matrix
    far_src = src.lu.solve(-(ksrc[src.free_dofs][:, src.fixed_dofs] @ u_src))
    pos = np.full(ndof, -1)
    pos[free] = np.arange(free.size)
    n_pos = pos[dim * candidates + vert]
    far = -far_src[free_map[n_pos]]            # vertical components: reflected
    return BodyCompliance(name, body, None, candidates, normal_sign, friction_sign, fixed, free, fixed_n,
                          fixed_t, rigid, factor, c_nn, c_nt, normal_sign * far[:, 0], normal_sign * far[:, 1],
                          src.area_mm2[q] * lam ** (k + 1), src.material, src.kind, src.intorder, lam,
                          source=src, dof_map=dof_map, dof_sign=dof_sign)


@dataclass
class CondensationCache:
    """Condensed bodies by mesh shape (least recently used first out): one factorisation per distinct
    mesh. ``find`` returns (condensed body, lambda) for a mesh that is lambda x a stored one: same
    connectivity and key (kind, material, supports, candidates, ...), nodes lambda x the stored
    ones to ``rtol`` of the mesh extent (generated meshes: a few ulps); ``find_mirror`` one whose
    mesh is the mirror image of a stored one (the two flat blocks of a half-space pair)."""

    max_bodies: int = 4
    rtol: float = 1e-11
    directory: str | Path | None = None   # on-disk store (module docstring); None: memory only
    _items: OrderedDict = field(default_factory=OrderedDict, repr=False)
    hits: int = 0      # bodies condensed from a stored one (scaled or mirrored)
    misses: int = 0    # bodies factorised (and stored)
    disk_hits: int = 0  # bodies read from the disk store

    def find(self, key, points: np.ndarray):
        for k, (pts, entry) in self._items.items():
            if k[0] != key or pts.shape != points.shape:
                continue
            lam = float(np.vdot(points, pts) / np.vdot(pts, pts))
            if lam > 0 and np.max(np.abs(points - lam * pts)) <= self.rtol * np.max(np.abs(points)):
                self._items.move_to_end(k)
                return entry, lam
        return None

    def find_mirror(self, mirror_key, body: BodyMesh, vert: int):
        """(condensed body, lambda, perm) of a stored mesh whose mirror image (vertical axis
        reflected), scaled by lambda and renumbered by perm, is ``body``'s mesh; else None."""
        for k, (pts, entry) in self._items.items():
            if k[2] != mirror_key or pts.shape != body.mesh.doflocs.shape:
                continue
            found = _mirror_map(body.mesh.doflocs, pts, vert, self.rtol)
            if found is not None and _same_elements(body.mesh.t, entry.body.mesh.t, found[1]):
                self._items.move_to_end(k)
                return entry, found[0], found[1]
        return None

    def store(self, key, points: np.ndarray, entry: BodyCompliance, mirror_key=None) -> None:
        self._items[(key, id(entry), mirror_key)] = (np.array(points, copy=True), entry)
        while len(self._items) > self.max_bodies:
            self._items.popitem(last=False)

    def clear(self) -> None:
        self._items.clear()

    # -------------------------------------------------------------- disk store
    def _path(self, key, points: np.ndarray) -> Path:
        """Entry file of a body: its key without E and its node positions relative to the mesh extent,
        rounded (a rounding that falls the other way for a scaled copy only costs a miss; the nodes
        are matched to ``rtol`` on reading)."""
        grid = np.round(points * (1e7 / max(float(np.max(np.abs(points))), 1e-300))).astype(np.int64)
        h = hashlib.sha1(f"{code_version()} {key[:-1]!r} {points.shape}".encode())
        h.update(np.ascontiguousarray(grid).tobytes())
        return Path(self.directory) / f"{h.hexdigest()}.npz"

    def load(self, key, points: np.ndarray):
        """(stored arrays, lambda) of a body whose mesh is lambda x a stored one (any modulus), else
        None. An unreadable, foreign or mismatched entry is logged and treated as missing: the body
        is condensed again and the entry overwritten."""
        if self.directory is None:
            return None
        path = self._path(key, points)
        try:
            with np.load(path, allow_pickle=False) as z:
                data = {k: z[k] for k in z.files}
            if str(data["version"]) != code_version():
                raise ValueError("written by another code version")
            pts = data["points"]
            if pts.shape != points.shape:
                raise ValueError(f"mesh shape {pts.shape}, expected {points.shape}")
            lam = float(np.vdot(points, pts) / np.vdot(pts, pts))
            if not (lam > 0 and np.max(np.abs(points - lam * pts)) <= self.rtol * np.max(np.abs(points))):
                raise ValueError("node positions do not match")
            if not float(data["e_mpa"]) > 0:
                raise ValueError("no modulus")
        except FileNotFoundError:
            return None
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
            _LOG.warning("FE condensation cache: ignoring entry %s (%s); condensing again", path.name, exc)
            return None
        return data, lam

    def save(self, key, points: np.ndarray, entry: "BodyCompliance") -> None:
        """Write a condensed body (arrays only, no factor) to the disk store, atomically; a store
        that cannot be written is logged, never an error of the solve."""
        if self.directory is None:
            return
        arrays = {"version": np.array(code_version()), "points": np.asarray(points, dtype=float),
                  "e_mpa": np.array(float(entry.material.e_mpa)), "candidate_nodes": entry.candidate_nodes,
                  "c_nn": entry.c_nn, "c_nt": np.zeros((0, 0)) if entry.c_nt is None else entry.c_nt,
                  "far_n": entry.far_n, "far_t": entry.far_t, "area": entry.area_mm2}
        path = self._path(key, points)

        def write(tmp: Path) -> None:
            with open(tmp, "wb") as fh:
                np.savez(fh, **arrays)

        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            atomic_write(path, write)
        except OSError as exc:
            _LOG.warning("FE condensation cache: could not write %s (%s)", path, exc)


_CODE_FILES = ("contact.py", "elasticity.py", "halfspace.py", "meshes.py", "ordering.py")
_code_version: list = []


def code_version() -> str:
    """Digest of what a stored condensation depends on: the sources of the condensation path (this
    module, elasticity, half-space, meshes, ordering) and the versions of lifepredict, numpy,
    scipy, scikit-fem and scikit-sparse. Editing any of those files invalidates every disk entry."""
    if not _code_version:
        import scipy
        import skfem

        import lifepredict

        h = hashlib.sha1()
        for lib in (lifepredict, np, scipy, skfem):
            h.update(f"{lib.__name__} {getattr(lib, '__version__', '?')};".encode())
        try:
            import sksparse
            h.update(f"sksparse {getattr(sksparse, '__version__', '?')};".encode())
        except ImportError:
            pass
        here = Path(__file__).resolve().parent
        for name in _CODE_FILES:
            h.update((here / name).read_bytes())
        _code_version.append(h.hexdigest()[:24])
    return _code_version[0]


class LazyFactor:
    """The factor of a body read from the disk store (which holds its condensed blocks, not the
    factor): the sparse factorisation is made on first use (a displacement field, a mirrored copy's
    far field, the Schur block)."""

    def __init__(self, make, n: int):
        self._make, self.n = make, int(n)
        self.factor_ = None
        self.backend_ = resolve_backend()

    def _factor(self):
        if self.factor_ is None:
            self.factor_ = self._make()
        return self.factor_

    @property
    def schur(self) -> np.ndarray:
        return self._factor().schur

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        return self._factor().solve(rhs)


def _stored_body(data: dict, lam: float, name, body, material: Material, kind, intorder, candidates,
                 normal_sign, friction_sign, fixed, fixed_n, fixed_t, rigid, vert, with_tangential):
    """A body condensed from a disk entry of its mesh / lambda (module docstring): K = s K_stored with
    s = lambda^k E / E_stored, so C = C_stored / s, the far field (prescribed values ~ 1/(E rho))
    ~ 1 / (lambda E), areas ~ lambda^(k+1). None if the candidates are not the entry's."""
    q = _candidate_order(candidates, data["candidate_nodes"])
    if q is None:
        return None
    k = stiffness_exponent(kind)
    ratio = material.e_mpa / float(data["e_mpa"])
    s = lam ** k * ratio
    qq = np.ix_(q, q)
    c_nt = data["c_nt"][qq] / s if with_tangential else None
    dim = body.mesh.doflocs.shape[0]
    free = np.setdiff1d(np.arange(dim * body.n_nodes), fixed)
    out = BodyCompliance(name, body, None, candidates, normal_sign, friction_sign, fixed, free, fixed_n, fixed_t,
                         rigid, None, data["c_nn"][qq] / s, c_nt, data["far_n"][q] / (lam * ratio),
                         data["far_t"][q] / (lam * ratio), data["area"][q] * lam ** (k + 1), material, kind,
                         intorder)
    out.lu = LazyFactor(lambda: _schur_factor(name, body, out.stiffness, candidates, fixed, vert,
                                              with_tangential)[0], free.size)
    return out


def _default_directory():
    return os.environ.get(CACHE_ENV) or None


# Process-wide: a wear run's re-meshes and a family of runs (other loads: scaled meshes) share it;
# with LIFEPREDICT_FE_CACHE=DIR also across processes (the disk store).
CONDENSATION_CACHE = CondensationCache(directory=_default_directory())


def _digest(*arrays) -> str:
    h = hashlib.sha1()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(str(a.dtype).encode() + str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _mirror_key(body: BodyMesh, material: Material, kind, far_field, vert, with_tangential, intorder):
    """What must be equal for a body to be condensed as the mirror image of a stored one (the
    node-by-node match is checked on lookup)."""
    mesh = body.mesh
    return (kind, far_field, type(mesh).__name__, material.e_mpa, material.nu, intorder, vert,
            bool(with_tangential), resolve_backend(), mesh.doflocs.shape, mesh.t.shape)


def _shape_key(name, body: BodyMesh, material: Material, kind, far_field, candidates, fixed, rigid, vert,
               with_tangential, intorder):
    """What must be equal (besides the scaled node positions) for a condensed body to be reused."""
    mesh = body.mesh
    # E last: the disk store keys on the rest (a body's compliance is exactly 1/E times its E = 1 one)
    return (name, kind, far_field, type(mesh).__name__, material.nu, intorder, vert, bool(with_tangential),
            body.is_pin, resolve_backend(), _digest(mesh.t, np.sort(candidates), fixed, rigid), material.e_mpa)


def _boundary_conditions(body: BodyMesh, material: Material, kind: str, far_field: str, vert: int,
                         friction_supported: bool):
    """(fixed dofs, values per N normal load, values per N tangential load, rigid-approach dofs)."""
    dim = body.mesh.doflocs.shape[0]
    pts = body.mesh.doflocs
    dofs, val_n, val_t = [], [], []

    def fix(nodes, comp, vn=None, vt=None):
        nodes = np.asarray(nodes, dtype=int)
        dofs.append(dim * nodes + comp)
        val_n.append(np.zeros(nodes.size) if vn is None else vn)
        val_t.append(np.zeros(nodes.size) if vt is None else vt)

    if body.axis_nodes.size:
        fix(body.axis_nodes, 0 if kind == "axisymmetric" else 1)  # u_r = 0 on the axis / u_y = 0 on y = 0
    if far_field == "half-space":
        nodes = np.setdiff1d(body.outer_nodes, body.axis_nodes if kind == "axisymmetric" else [])
        p = pts[:, nodes]
        depth = p[vert] if body.is_pin else -p[vert]
        depth = np.maximum(depth, 0.0)
        if kind == "axisymmetric":
            x, y = p[0], np.zeros(nodes.size)
        else:
            x, y = p[0], p[1]
        un = boussinesq(x, y, depth, 1.0, material)
        ut = cerruti(x, y, depth, 1.0, material) if friction_supported else np.zeros_like(un)
        vsign = 1.0 if body.is_pin else -1.0  # depth axis -> global vertical
        comps = [0, vert] if kind == "axisymmetric" else [0, 1, vert]
        for c in comps:
            src = 2 if c == vert else c
            fix(nodes, c, un[src] * (vsign if c == vert else 1.0), ut[src] * (vsign if c == vert else 1.0))
        rigid_nodes = nodes if body.is_pin else np.zeros(0, dtype=int)
    else:  # clamped test rig (theory §6.2): disc bottom fixed; pin top kept parallel, held laterally
        if body.is_pin:
            lateral = [] if kind == "axisymmetric" else list(range(dim - 1))
        else:
            lateral = list(range(dim - 1))
        for c in lateral + [vert]:
            fix(body.top_nodes, c)
        rigid_nodes = body.top_nodes if body.is_pin else np.zeros(0, dtype=int)
    fixed = np.concatenate(dofs)
    vn = np.concatenate(val_n)
    vt = np.concatenate(val_t)
    fixed, idx = np.unique(fixed, return_index=True)
    return fixed, vn[idx], vt[idx], dim * rigid_nodes + vert


def _match_nodes(disc_pts, pin_pts, scale):
    """Indices into pin_pts with the same lateral coordinates as each disc point (coincident grids).

    Nearest pin point within a thousandth of the smallest candidate spacing, one pin point per disc
    point. The tolerance is relative to the spacing, not to the body size ``scale``: the ring-on-ring
    mesh sits 10 mm off the axis with elements of 0.05 b, and bins of 1e-7 x its size (1e-6 mm) put
    several candidates of a 1e-6 N contact (b = 8e-7 mm) on one pin node, which then came twice in
    the condensation ordering ("ordering is not a permutation"). The grids are built from the same
    coordinate arrays, so they coincide to a few ulps of ``scale``, far below the tolerance."""
    from scipy.spatial import cKDTree

    disc_pts, pin_pts = np.atleast_2d(disc_pts).T, np.atleast_2d(pin_pts).T
    if disc_pts.shape[0] > 1:
        spacing = float(cKDTree(disc_pts).query(disc_pts, k=2)[0][:, 1].min())
    else:
        spacing = float(scale)
    dist, out = cKDTree(pin_pts).query(disc_pts)
    roundoff = 64 * np.finfo(float).eps * float(scale)
    if not 1e-3 * spacing > roundoff:   # the spacing is round-off: the grid cannot be told apart
        raise InputError(f"contact candidates {spacing:.3g} mm apart at a body size of {scale:.3g} mm: "
                         "below floating-point resolution")
    if np.any(dist > 1e-3 * spacing) or np.unique(out).size != out.size:
        raise InputError("pin and disc surface grids do not coincide in the candidate zone (mesh builder bug "
                         "or candidate zone wider than the pin)")
    return out


class ContactModel:
    """Two deformable bodies condensed onto their paired candidate contact nodes; built once per mesh.

    kind: 'axisymmetric' | 'plane-strain' | '3d'. far_field: 'half-space' (Boussinesq/Cerruti
    displacements on the truncated boundary: Hertz's half-space, approach of distant points) or
    'clamped' (test rig: disc bottom fixed, pin top kept parallel and held laterally).
    gap_profile: optional callable(radial distance) -> extra initial gap [mm], for flat (half-space) blocks
    where the pin profile enters only through the gap, exactly as in Hertz theory.
    candidate_radius_mm: lateral distance from the initial contact point within which surface nodes are
    contact candidates (the refined zone). load_fraction: share of the load carried by the model
    (0.5 for the 3D half model). friction: default Coulomb coefficient (gross sliding in +x).
    cache: where condensed bodies are looked up and stored (scaled copies are not refactorised,
    module docstring); None: always factorise.
    """

    def __init__(self, pin: BodyMesh, disc: BodyMesh, pin_material: Material, disc_material: Material,
                 kind: str, candidate_radius_mm: float, *, far_field: str = "half-space",
                 load_fraction: float = 1.0, friction: float = 0.0, center_mm=None, intorder=None,
                 gap_profile=None, cache: CondensationCache | None = CONDENSATION_CACHE):
        t0 = time.perf_counter()
        if far_field not in FAR_FIELDS:
            raise InputError(f"far field must be one of {', '.join(FAR_FIELDS)}, got {far_field!r}")
        self.kind = kind
        self.far_field = far_field
        self.load_fraction = float(load_fraction)
        self.friction = require_nonnegative("friction", friction)
        self.pin_material, self.disc_material = pin_material, disc_material
        dim = disc.mesh.doflocs.shape[0]
        self.dim = dim
        self.vert = dim - 1
        self.friction_supported = kind != "axisymmetric"  # axisymmetric sliding is circumferential: decoupled
        lateral_axes = [0] if dim == 2 else [0, 1]
        center = np.zeros(len(lateral_axes)) if center_mm is None else np.atleast_1d(center_mm).astype(float)
        self.center_mm = center
        dpts = disc.mesh.doflocs[:, disc.surface_nodes]
        lat = dpts[lateral_axes] - center[:, None]
        dist = np.sqrt(np.sum(lat * lat, axis=0))
        rc = require_positive("candidate radius", candidate_radius_mm, "mm")
        sel = dist <= rc * (1 + 1e-9)
        if np.count_nonzero(sel) < 3:
            raise InputError("mesh size: fewer than 3 surface nodes in the contact zone; refine mesh_size",
                             param="mesh_size")
        disc_c = disc.surface_nodes[sel]
        order = np.lexsort(dpts[lateral_axes][::-1][:, sel]) if dim == 3 else np.argsort(dpts[0, sel])
        disc_c = disc_c[order]
        scale = float(np.ptp(disc.mesh.doflocs[0]))
        pin_surface_lat = pin.mesh.doflocs[np.ix_(lateral_axes, pin.surface_nodes)]
        pin_c = pin.surface_nodes[_match_nodes(disc.mesh.doflocs[np.ix_(lateral_axes, disc_c)],
                                               pin_surface_lat, scale)]
        self.coords_mm = disc.mesh.doflocs[:, disc_c].T.copy()
        self.lateral_mm = self.coords_mm[:, lateral_axes] - center
        self.radial_mm = np.sqrt(np.sum(self.lateral_mm**2, axis=1))
        self.initial_gap_mm = pin.mesh.doflocs[self.vert, pin_c] - disc.mesh.doflocs[self.vert, disc_c]
        if gap_profile is not None:  # half-space idealisation: flat blocks, the profile enters as a gap only
            self.initial_gap_mm = self.initial_gap_mm + gap_profile(self.radial_mm)
        self.candidate_radius_mm = rc
        self.n_candidates = disc_c.size
        bodies = []
        self.factorised = []   # names of the bodies factorised here (the others: scaled copies)
        for name, body, mat, cand, nsign, tsign in (("pin", pin, pin_material, pin_c, 1.0, -1.0),
                                                   ("disc", disc, disc_material, disc_c, -1.0, 1.0)):
            fixed, vn, vt, rigid = _boundary_conditions(body, mat, kind, far_field, self.vert,
                                                        self.friction_supported)
            key = _shape_key(name, body, mat, kind, far_field, cand, fixed, rigid, self.vert,
                             self.friction_supported, intorder)
            hit = cache.find(key, body.mesh.doflocs) if cache is not None else None
            scaled = _scaled_body(hit[0], hit[1], name, body, cand, fixed, vn, vt, rigid) if hit else None
            if scaled is not None:
                cache.hits += 1
                bodies.append(scaled)
                continue
            mkey = _mirror_key(body, mat, kind, far_field, self.vert, self.friction_supported, intorder)
            stored = cache.load(key, body.mesh.doflocs) if cache is not None else None
            if stored is not None:
                restored = _stored_body(stored[0], stored[1], name, body, mat, kind, intorder, cand, nsign, tsign,
                                        fixed, vn, vt, rigid, self.vert, self.friction_supported)
                if restored is not None:
                    cache.disk_hits += 1
                    cache.store(key, body.mesh.doflocs, restored, mkey)
                    bodies.append(restored)
                    continue
            mirror = cache.find_mirror(mkey, body, self.vert) if cache is not None else None
            if mirror is not None:
                mirrored = _mirrored_body(mirror[0], mirror[1], mirror[2], name, body, cand, nsign, tsign, fixed,
                                          vn, vt, rigid, self.vert, self.friction_supported)
                if mirrored is not None:
                    cache.hits += 1
                    cache.save(key, body.mesh.doflocs, mirrored)
                    bodies.append(mirrored)
                    continue
            stiff = assemble_stiffness(body.mesh, mat, kind, intorder)
            condensed = _condense(name, body, stiff, cand, nsign, tsign, fixed, vn, vt, rigid, self.vert,
                                  self.friction_supported)
            condensed.intorder = intorder
            condensed.matrix_or_none, condensed.stiffness_or_none = stiff.matrix, None
            del stiff
            self.factorised.append(name)
            if cache is not None:
                cache.misses += 1
                cache.store(key, body.mesh.doflocs, condensed, mkey)
                cache.save(key, body.mesh.doflocs, condensed)
            bodies.append(condensed)
        self.pin, self.disc = bodies
        self.n_nodes = pin.n_nodes + disc.n_nodes
        self.n_dofs = dim * self.n_nodes
        self._c_nn = self.pin.c_nn + self.disc.c_nn
        self._c_nt = (self.pin.friction_sign * self.pin.c_nt + self.disc.friction_sign * self.disc.c_nt) \
            if self.friction_supported else None
        self._last_active = None
        # candidates on the rim of the refined zone: contact reaching them has left the zone
        spacing = float(np.min(self.radial_mm[self.radial_mm > 1e-9 * rc]))  # node spacing at the centre
        self._zone_edge = self.radial_mm > self.radial_mm.max() - 0.75 * spacing
        self.build_s = time.perf_counter() - t0

    # ------------------------------------------------------------------ solve
    def system(self, load_n: float, friction: float, gap_offset_mm=None, extra_compliance=None):
        """(M, b, model load): the dense contact system g = b - delta + M f, sum f = model load."""
        mu = friction if self.friction_supported else 0.0
        m = self._c_nn.copy()
        if mu:
            m += mu * self._c_nt
        b = self.initial_gap_mm.copy()
        if self.far_field == "half-space":
            b += load_n * (self.pin.far_n + self.disc.far_n)
            if mu:
                b += mu * load_n * (self.pin.friction_sign * self.pin.far_t + self.disc.friction_sign * self.disc.far_t)
        if gap_offset_mm is not None:
            off = require_array("gap_offset_mm", gap_offset_mm)
            if off.shape != b.shape:
                raise InputError(f"gap_offset_mm must have shape ({b.size},), got {off.shape}")
            b += off
        if extra_compliance is not None:
            extra = require_array("extra_compliance", extra_compliance, nonnegative=True)
            if extra.shape != b.shape:
                raise InputError(f"extra_compliance must have shape ({b.size},), got {extra.shape}")
            m[np.diag_indices_from(m)] += extra
        return m, b, load_n * self.load_fraction

    def solve(self, load_n: float, gap_offset_mm=None, extra_compliance=None, friction: float | None = None,
              max_iter: int = 200) -> ContactResult:
        """Contact under total normal load ``load_n`` [N] (per mm of length for plane strain).

        gap_offset_mm (n_c,): added to the initial gap at the candidates (worn material, +: removed).
        extra_compliance (n_c,): [mm per N of nodal force] added to the diagonal of M (an implicit
        wear increment dh = kD*ds*p = kD*ds*f/A_i acts as compliance kD*ds/A_i; A_i =
        ``model.area_mm2``). friction: Coulomb coefficient (default: the model's).
        """
        t0 = time.perf_counter()
        load = require_positive("load", load_n, "N")
        mu = self.friction if friction is None else require_nonnegative("friction", friction)
        m, b, w = self.system(load, mu, gap_offset_mm, extra_compliance)
        f, delta, active, history = solve_lcp(m, b, w, initial_active=self._last_active, max_iter=max_iter)
        self._last_active = active
        gap = b - delta + m @ f
        if np.any(active & self._zone_edge):
            raise InputError(f"load {load:g} N: the contact reaches the edge of the refined zone "
                             f"(candidate radius {self.candidate_radius_mm:g} mm); build the model for this load")
        if np.count_nonzero(active) < 3:
            raise InputError(f"mesh size: only {np.count_nonzero(active)} node(s) in contact; refine mesh_size",
                             param="mesh_size")
        return self._result(load, mu, f, delta, gap, active, history, time.perf_counter() - t0)

    @property
    def area_mm2(self) -> np.ndarray:
        """Tributary areas of the candidate nodes on the disc surface [mm^2] (whole rings for axisymmetric)."""
        return self.disc.area_mm2

    def nodal_pressure(self, f: np.ndarray, which: str = "disc") -> np.ndarray:
        """Force route (theory §5): p_i = f_i / A_i [MPa] on the pin or disc surface.

        The axis node of a quadratic axisymmetric face has A_i = integral of 2 pi r N_i = 0 exactly
        (and f_i ~ 0); there the pressure, even in r, is extrapolated as c0 + c2 r^2 from the two
        nearest nodes on the same face.
        """
        area = (self.pin if which == "pin" else self.disc).area_mm2
        regular = area > 1e-9 * area.max()
        p = np.zeros_like(f)
        p[regular] = f[regular] / area[regular]
        for i in np.flatnonzero(~regular):
            d = np.hypot(*(self.lateral_mm[regular] - self.lateral_mm[i]).T) if self.dim == 3 else \
                np.abs(self.lateral_mm[regular, 0] - self.lateral_mm[i, 0])
            j1, j2 = np.flatnonzero(regular)[np.argsort(d)[:2]]
            r1, r2 = np.sort(d)[:2]
            p[i] = (p[j1] * r2**2 - p[j2] * r1**2) / (r2**2 - r1**2) if r2 > r1 else p[j1]
        return p

    def _result(self, load, mu, f, delta, gap, active, history, wall):
        p_pin = self.nodal_pressure(f, "pin")
        p_disc = self.nodal_pressure(f, "disc")
        mu_eff = mu if self.friction_supported else 0.0
        u_pin = self._surface_displacement(self.pin, f, mu_eff, load, delta)
        u_disc = self._surface_displacement(self.disc, f, mu_eff, load, 0.0)
        line = self.profile_line()
        on_axis = self.kind == "axisymmetric" and not np.any(self.center_mm)
        x_line = self.lateral_mm[line, 0]
        left, right = contact_edges(x_line, p_disc[line], gap[line], symmetric=on_axis)
        radius = right if on_axis else 0.5 * (right - left)
        return ContactResult(
            kind=self.kind, coords_mm=self.coords_mm, pressure_pin_mpa=p_pin, pressure_disc_mpa=p_disc,
            shear_mpa=mu * p_disc, gap_mm=gap, nodal_force_n=f, displacement_pin_mm=u_pin,
            displacement_disc_mm=u_disc, active=active, contact_radius_mm=radius,
            contact_edges_mm=(left, right), approach_mm=delta, total_force_n=float(f.sum() / self.load_fraction),
            max_pressure_mpa=float(p_disc.max()), friction=mu, load_n=load, profile_x_mm=x_line,
            profile_pressure_mpa=p_disc[line], iterations=len(history), history=history, solve_s=wall)

    def profile_line(self) -> np.ndarray:
        """Candidate indices along the sliding direction through the contact centre, sorted by x."""
        if self.dim == 2:
            return np.argsort(self.lateral_mm[:, 0])
        on = np.nonzero(np.abs(self.lateral_mm[:, 1]) <= 1e-9 * self.candidate_radius_mm)[0]
        return on[np.argsort(self.lateral_mm[on, 0])]

    def _surface_displacement(self, body: BodyCompliance, f, mu, load, delta):
        """Vertical displacement [mm] of the candidates (global sign), from the condensed blocks."""
        w = body.c_nn @ f
        if mu:
            w = w + body.c_nt @ (body.friction_sign * mu * f)
        if self.far_field == "half-space":
            w = w + load * body.far_n + (mu * load * body.friction_sign * body.far_t if mu else 0.0)
        return body.normal_sign * w - delta

    # ------------------------------------------------------------------ fields on demand
    def displacement_field(self, result: ContactResult, which: str) -> np.ndarray:
        """Full displacement vector [mm] of body ``which`` ('pin' | 'disc'): one back-substitution."""
        body = self.pin if which == "pin" else self.disc
        k = body.matrix
        dim = body.dim
        u = np.zeros(k.shape[0])
        mu = result.friction if self.friction_supported else 0.0
        load = result.load_n
        ud = np.zeros(body.fixed_dofs.size)
        if self.far_field == "half-space":
            ud = load * body.fixed_unit_normal + mu * load * body.friction_sign * body.fixed_unit_tangential
        u[body.fixed_dofs] = ud
        rhs = np.zeros(k.shape[0])
        rhs[dim * body.candidate_nodes + self.vert] += body.normal_sign * result.nodal_force_n
        if mu:
            rhs[dim * body.candidate_nodes + 0] += body.friction_sign * mu * result.nodal_force_n
        free = body.free_dofs
        u[free] = body.lu.solve(rhs[free] - k[free][:, body.fixed_dofs] @ ud)
        if which == "pin":
            u[self.vert::dim] -= result.approach_mm  # rigid approach of the pin
        return u

    def reaction_force_n(self, result: ContactResult, which: str) -> np.ndarray:
        """Sum of the reaction forces [N] at the constrained dofs of a body, per component (model share)."""
        body = self.pin if which == "pin" else self.disc
        u = self.displacement_field(result, which)
        if which == "pin":
            u = u.copy()
            u[self.vert::body.dim] += result.approach_mm  # rigid motion carries no force
        r = body.matrix @ u
        out = np.zeros(body.dim)
        for c in range(body.dim):
            dofs = body.fixed_dofs[body.fixed_dofs % body.dim == c]
            out[c] = r[dofs].sum()
        return out


def solve_lcp(m: np.ndarray, b: np.ndarray, load: float, *, initial_active=None, max_iter: int = 200,
              weights=None):
    """Find f >= 0, delta: g = b - delta + M f >= 0, f.g = 0, weights.f = load (primal-dual active set).

    Returns (f, delta, active mask, history). The semi-smooth Newton step on
    f - max(0, f - c g) = 0 solves the equality system on the current active set and
    moves every violated node at once; if a set repeats (cycling, possible for a
    non-symmetric M) it falls back to one node per step (least-index rule, finite for P-matrices).
    """
    n = b.size
    wts = np.ones(n) if weights is None else np.asarray(weights, float)
    scale_g = max(float(np.ptp(b)), float(np.abs(np.diag(m)).mean()) * load / n, 1e-300)
    tol_g = 1e-11 * scale_g
    if initial_active is not None and np.any(initial_active):
        active = np.asarray(initial_active, bool).copy()
    else:
        active = np.zeros(n, dtype=bool)
        active[np.argmin(b)] = True
    history, seen, single_step = [], set(), False
    f = np.zeros(n)
    delta = 0.0
    for it in range(max_iter):
        idx = np.nonzero(active)[0]
        k = idx.size
        a = np.zeros((k + 1, k + 1))
        a[:k, :k] = m[np.ix_(idx, idx)]
        a[:k, k] = -1.0
        a[k, :k] = wts[idx]
        rhs = np.concatenate([-b[idx], [load]])
        try:
            sol = np.linalg.solve(a, rhs)
        except np.linalg.LinAlgError as exc:
            raise ConvergenceError(f"singular active-set system at iteration {it}", history) from exc
        f = np.zeros(n)
        f[idx] = sol[:k]
        delta = sol[k]
        g = b - delta + m @ f
        neg_f = active & (f < 0.0)
        pen = ~active & (g < -tol_g)
        history.append(f"it {it}: active {k}, negative forces {int(neg_f.sum())}, "
                       f"penetrating {int(pen.sum())}, min g {g.min():.3e} mm, delta {delta:.6e} mm")
        if not neg_f.any() and not pen.any():
            return f, delta, active, history
        key = active.tobytes()
        if key in seen:
            single_step = True
        seen.add(key)
        new = active.copy()
        if single_step:
            i = int(np.nonzero(neg_f | pen)[0][0])
            new[i] = not new[i]
        else:
            new[neg_f] = False
            new[pen] = True
        if not new.any():
            new[np.argmin(g)] = True
        active = new
    raise ConvergenceError(f"contact active set did not converge in {max_iter} iterations", history)


def contact_edges(x: np.ndarray, p: np.ndarray, gap: np.ndarray, symmetric: bool = False):
    """Contact edges (left, right) [mm] along a sorted line of nodes, located between nodes.

    Near a smooth contact edge p ~ sqrt(distance inside) and g ~ distance^(3/2) outside
    (Johnson 1985, sec. 4.2), so p^2 (inside) and g^(2/3) (outside) are locally linear in x;
    each is extrapolated to zero from the two nodes nearest the edge and the two estimates
    are averaged, clamped between the last-but-one contact node (a node barely in contact may
    lie just outside the true edge: clamping at the last one gave +0.75 % in a) and the first
    open one. The estimate still scatters by about +-0.4 % of a (axisymmetric Q2, h = a/16..a/10)
    with the position of the nodes relative to the edge (docs/fe_contact.md); a quadratic p^2
    fit over several nodes and a gap-only estimate scattered as much.
    ``symmetric``: the line starts on the axis (axisymmetric r >= 0): left = -right.
    """
    act = p > 0
    if not act.any():
        return 0.0, 0.0
    centre = int(np.argmax(p))

    def edge(direction):
        i = centre
        while 0 <= i + direction < x.size and act[i + direction]:
            i += direction
        j = i + direction
        if not (0 <= j < x.size):
            return float(x[i])
        k = i - direction
        k_ok = 0 <= k < x.size and act[k]
        lo, hi = sorted((x[k] if k_ok else x[i], x[j]))
        est = []
        if k_ok and p[k] > p[i]:
            est.append(x[i] + p[i] ** 2 * (x[i] - x[k]) / (p[k] ** 2 - p[i] ** 2))
        jj = j + direction
        if 0 <= jj < x.size and gap[jj] > gap[j] > 0:
            g1, g2 = gap[j] ** (2 / 3), gap[jj] ** (2 / 3)
            est.append(x[j] - g1 * (x[jj] - x[j]) / (g2 - g1))
        est = np.mean(est) if est else 0.5 * (x[i] + x[j])
        return float(np.clip(est, lo, hi))

    right = edge(+1)
    left = -right if symmetric else edge(-1)
    return left, right
