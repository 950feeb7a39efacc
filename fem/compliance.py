"""One body condensed onto its contact candidates (``BodyCompliance``), and the four ways to get it.

A ``BodyRequest`` says what is to be condensed (mesh, material, supports, candidates, signs); a
body is then

* ``condense``: factorised (``fem.ordering.SchurFactor``), its compliance the inverse Schur block;
* ``scaled_body``: a copy of one condensed on a mesh lambda times smaller (no factorisation);
* ``mirrored_body``: a copy of one condensed on the mirror image of its mesh;
* ``stored_body``: read from a disk-store entry (``fem.condensation_cache``).

Which of them is used is the cache's decision (``fem.condensation_cache.condense_body``); the
scaling laws are in the ``fem.contact`` module docstring.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from lifepredict.errors import InputError
from lifepredict.physics.materials import Material

from fem.elasticity import Stiffness, assemble_stiffness
from fem.factor import Factor, LazyFactor, MappedFactor, ScaledFactor
from fem.meshes import BodyMesh, face_areas, projected_face_areas
from fem.ordering import SchurFactor, nested_dissection, node_adjacency


@dataclass(frozen=True, eq=False)
class BodyRequest:
    """What one body of a contact model is condensed from (the model's mesh, material and supports)."""

    name: str                   # 'pin' | 'disc'
    body: BodyMesh
    material: Material
    kind: str                   # 'axisymmetric' | 'plane-strain' | '3d'
    far_field: str
    intorder: int | None
    candidates: np.ndarray      # candidate nodes, in the model's order
    normal_sign: float          # +1: pin (into-body normal is +vertical), -1: disc
    friction_sign: float        # direction of the friction force on this body along +x: pin -1, disc +1
    fixed: np.ndarray           # Dirichlet dofs (sorted)
    fixed_n: np.ndarray         # their values per N of total normal load (half-space far field)
    fixed_t: np.ndarray         # ... per N of tangential load on this body along +x
    rigid: np.ndarray           # pin: vertical Dirichlet dofs that carry the rigid approach -delta
    vert: int                   # index of the vertical axis
    with_tangential: bool       # friction couples (not axisymmetric)

    @property
    def points(self) -> np.ndarray:
        return self.body.mesh.doflocs


@dataclass(frozen=True, eq=False)
class BodyCompliance:
    """One body condensed onto the candidate nodes (see the ``fem.contact`` docstring for the signs)."""

    name: str
    body: BodyMesh
    candidate_nodes: np.ndarray
    normal_sign: float
    friction_sign: float
    fixed_dofs: np.ndarray
    free_dofs: np.ndarray
    fixed_unit_normal: np.ndarray      # Dirichlet values per N of total normal load (half-space far field)
    fixed_unit_tangential: np.ndarray  # ... per N of tangential load on this body along +x
    rigid_dofs: np.ndarray
    lu: Factor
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
    # the stiffness assembled again on first use (not a value of the body: a memo)
    _assembled: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def stiffness(self) -> Stiffness:
        """The body's assembled stiffness with its bases. Not kept after condensation (the 3D bases
        are ~150 MB a body and a wear run never needs them): assembled again when a stress field is
        asked for."""
        if "stiffness" not in self._assembled:
            self._assembled["stiffness"] = assemble_stiffness(self.body.mesh, self.material, self.kind,
                                                              self.intorder)
        return self._assembled["stiffness"]

    @property
    def matrix(self):
        """Stiffness matrix K [N/mm] (a scaled copy: scale^k times its source's)."""
        if self.matrix_or_none is not None:
            return self.matrix_or_none
        if "stiffness" in self._assembled:
            return self._assembled["stiffness"].matrix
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


def _request_fields(req: BodyRequest) -> dict:
    """The BodyCompliance fields that come from the request as they are."""
    return dict(name=req.name, body=req.body, candidate_nodes=req.candidates, fixed_dofs=req.fixed,
                fixed_unit_normal=req.fixed_n, fixed_unit_tangential=req.fixed_t, rigid_dofs=req.rigid)


def stiffness_exponent(kind: str) -> int:
    """k in K(lambda * mesh) = lambda^k K(mesh): stiffness ~ E L in 3D and axisymmetric (whole ring),
    E (per unit thickness) in plane strain."""
    return 0 if kind == "plane-strain" else 1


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


def _free_positions(req: BodyRequest) -> tuple[np.ndarray, np.ndarray]:
    """(free dofs, position of each dof among them or -1)."""
    ndof = req.points.shape[0] * req.body.n_nodes
    free = np.setdiff1d(np.arange(ndof), req.fixed)
    pos = np.full(ndof, -1)
    pos[free] = np.arange(free.size)
    return free, pos


def schur_factor(req: BodyRequest, stiffness: Stiffness):
    """(factor, free dofs, positions of the normal candidate dofs among them): the free-free stiffness
    factorised with the candidate dofs (normal, then tangential) last."""
    k = stiffness.matrix
    dim = req.points.shape[0]
    free, pos = _free_positions(req)
    n_pos = pos[dim * req.candidates + req.vert]
    t_pos = pos[dim * req.candidates] if req.with_tangential else np.zeros(0, dtype=int)
    if np.any(n_pos < 0) or np.any(t_pos < 0):
        raise InputError(f"{req.name}: a contact candidate node is constrained; reduce the candidate zone")
    last = np.concatenate([n_pos, t_pos])
    node_order = nested_dissection(req.points, node_adjacency(stiffness.element_dofs, req.body.n_nodes))
    dof_order = pos[(dim * node_order[:, None] + np.arange(dim)).ravel()]
    dof_order = dof_order[dof_order >= 0]
    is_last = np.zeros(free.size, dtype=bool)
    is_last[last] = True
    return SchurFactor(k[free][:, free], last, dof_order[~is_last[dof_order]]), free, n_pos


def condense(req: BodyRequest) -> BodyCompliance:
    """Assemble and factorise the free-free stiffness with the candidate dofs last; compliance =
    inverse Schur block. The stiffness matrix is kept, its bases are not."""
    stiffness = assemble_stiffness(req.body.mesh, req.material, req.kind, req.intorder)
    k = stiffness.matrix
    factor, free, n_pos = schur_factor(req, stiffness)
    compliance = np.linalg.inv(factor.schur)
    nc = req.candidates.size
    # displacement into the body per unit force into the body: the two normal signs cancel
    c_nn = np.ascontiguousarray(compliance[:nc, :nc])
    c_nt = np.ascontiguousarray(req.normal_sign * compliance[:nc, nc:]) if req.with_tangential else None
    kfd = k[free][:, req.fixed]
    far = factor.solve(-np.column_stack([kfd @ req.fixed_n, kfd @ req.fixed_t]))
    return BodyCompliance(**_request_fields(req), normal_sign=req.normal_sign, friction_sign=req.friction_sign,
                          free_dofs=free, lu=factor, c_nn=c_nn, c_nt=c_nt,
                          far_n=req.normal_sign * far[n_pos, 0], far_t=req.normal_sign * far[n_pos, 1],
                          area_mm2=tributary_areas(req.body, stiffness, req.candidates),
                          material=stiffness.material, kind=stiffness.kind, intorder=req.intorder,
                          matrix_or_none=k)


def candidate_order(mapped: np.ndarray, src_nodes: np.ndarray) -> np.ndarray | None:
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


def scaled_body(src: BodyCompliance, lam: float, req: BodyRequest) -> BodyCompliance | None:
    """``src`` condensed on a mesh ``lam`` times larger (``fem.contact`` docstring): no factorisation.
    None if the candidates are not the source's."""
    q = candidate_order(req.candidates, src.candidate_nodes)
    if q is None:
        return None
    k = stiffness_exponent(src.kind)
    cs = lam ** -k
    base = src.lu.base if isinstance(src.lu, ScaledFactor) else src.lu
    total = src.scale * lam
    qq = np.ix_(q, q)
    return BodyCompliance(**_request_fields(req), normal_sign=src.normal_sign, friction_sign=src.friction_sign,
                          free_dofs=src.free_dofs, lu=ScaledFactor(base, total ** k), c_nn=src.c_nn[qq] * cs,
                          c_nt=None if src.c_nt is None else src.c_nt[qq] * cs,
                          far_n=src.far_n[q] / lam, far_t=src.far_t[q] / lam,
                          area_mm2=src.area_mm2[q] * lam ** (k + 1), material=src.material, kind=src.kind,
                          intorder=src.intorder, scale=total,
                          source=src.source if src.source is not None else src)


def mirrored_body(src: BodyCompliance, lam: float, perm: np.ndarray, req: BodyRequest) -> BodyCompliance | None:
    """``src`` condensed on its mirror image (vertical axis reflected, scaled by ``lam``, nodes
    renumbered by ``perm``): the pin's block condenses the disc's of a flat (half-space) pair of one
    material. Stiffness K = lam^k D P^T K_src P D (D: -1 on the vertical dofs), so the compliance is
    D C_src D / lam^k; the far field is solved with the source's factor. None if the supports or
    the candidates do not map onto the source's."""
    dim, vert, fixed = req.points.shape[0], req.vert, req.fixed
    q = candidate_order(perm[req.candidates], src.candidate_nodes)
    if q is None:
        return None
    ndof = dim * req.body.n_nodes
    dof_map = (dim * perm[:, None] + np.arange(dim)).ravel()
    dof_sign = np.ones(ndof)
    dof_sign[vert::dim] = -1.0
    if not np.array_equal(np.sort(dof_map[fixed]), src.fixed_dofs):
        return None
    k = stiffness_exponent(src.kind)
    s = lam ** k
    free, pos = _free_positions(req)
    src_pos = np.full(ndof, -1)
    src_pos[src.free_dofs] = np.arange(src.free_dofs.size)
    free_map = src_pos[dof_map[free]]
    nc = req.candidates.size
    last_sign = np.concatenate([-np.ones(nc), np.ones(nc if req.with_tangential else 0)])
    factor = MappedFactor(src.lu, free_map, dof_sign[free], s, last_sign)
    qq = np.ix_(q, q)
    c_nn = src.c_nn[qq] / s
    # normal-tangential block: one vertical index, so the reflection flips its sign
    c_nt = None if src.c_nt is None else (req.normal_sign / src.normal_sign) * (-src.c_nt[qq]) / s
    # far field: the new supports' values carried to the source's dofs, solved there, carried back
    u_src = np.zeros((src.fixed_dofs.size, 2))
    at = np.searchsorted(src.fixed_dofs, dof_map[fixed])
    u_src[at, 0] = dof_sign[fixed] * req.fixed_n
    u_src[at, 1] = dof_sign[fixed] * req.fixed_t
    ksrc = src.matrix
    far_src = src.lu.solve(-(ksrc[src.free_dofs][:, src.fixed_dofs] @ u_src))
    n_pos = pos[dim * req.candidates + vert]
    far = -far_src[free_map[n_pos]]            # vertical components: reflected
    return BodyCompliance(**_request_fields(req), normal_sign=req.normal_sign, friction_sign=req.friction_sign,
                          free_dofs=free, lu=factor, c_nn=c_nn, c_nt=c_nt,
                          far_n=req.normal_sign * far[:, 0], far_t=req.normal_sign * far[:, 1],
                          area_mm2=src.area_mm2[q] * lam ** (k + 1), material=src.material, kind=src.kind,
                          intorder=src.intorder, scale=lam, source=src, dof_map=dof_map, dof_sign=dof_sign)


def stored_body(data: dict, lam: float, req: BodyRequest) -> BodyCompliance | None:
    """A body condensed from a disk entry of its mesh / lambda (``fem.contact`` docstring): K = s K_stored
    with s = lambda^k E / E_stored, so C = C_stored / s, the far field (prescribed values ~ 1/(E rho))
    ~ 1 / (lambda E), areas ~ lambda^(k+1). None if the candidates are not the entry's. The sparse
    factor is made again on first use (``LazyFactor``)."""
    q = candidate_order(req.candidates, data["candidate_nodes"])
    if q is None:
        return None
    k = stiffness_exponent(req.kind)
    ratio = req.material.e_mpa / float(data["e_mpa"])
    s = lam ** k * ratio
    qq = np.ix_(q, q)
    c_nt = data["c_nt"][qq] / s if req.with_tangential else None
    free, _ = _free_positions(req)
    made: list[BodyCompliance] = []      # the body itself, for its (memoised) stiffness
    lu = LazyFactor(lambda: schur_factor(req, made[0].stiffness)[0], free.size)
    out = BodyCompliance(**_request_fields(req), normal_sign=req.normal_sign, friction_sign=req.friction_sign,
                         free_dofs=free, lu=lu, c_nn=data["c_nn"][qq] / s, c_nt=c_nt,
                         far_n=data["far_n"][q] / (lam * ratio), far_t=data["far_t"][q] / (lam * ratio),
                         area_mm2=data["area"][q] * lam ** (k + 1), material=req.material, kind=req.kind,
                         intorder=req.intorder)
    made.append(out)
    return out
