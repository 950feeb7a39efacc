"""Linear elasticity stiffness matrices with scikit-fem: plane strain, axisymmetric, 3D.

scikit-fem has no axisymmetric form, so it is written here: with w.x[0] = r,
strains (e_rr, e_zz, e_tt = u_r/r, g_rz) and the weight 2*pi*r, so nodal forces
are whole-ring forces [N] and their sum is the total load.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lifepredict.errors import InputError
from lifepredict.physics.materials import Material

KINDS = ("axisymmetric", "plane-strain", "3d")


def lame_mpa(material: Material) -> tuple[float, float]:
    """(lambda, mu) [MPa] of an isotropic material (3D / axisymmetric / plane strain)."""
    e, nu = material.e_mpa, material.nu
    return e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)), e / (2.0 * (1.0 + nu))


def element_for(mesh, kind: str):
    """Vector element matching the mesh: Quad2 / Hex2 on quadratic meshes, Quad1 / Hex1 otherwise."""
    from skfem import (ElementHex1, ElementHex2, ElementQuad1, ElementQuad2, ElementVector, MeshHex2,
                       MeshQuad2)

    if kind == "3d":
        scalar = ElementHex2() if isinstance(mesh, MeshHex2) else ElementHex1()
    else:
        scalar = ElementQuad2() if isinstance(mesh, MeshQuad2) else ElementQuad1()
    return ElementVector(scalar), scalar


def default_intorder(scalar_element) -> int:
    """Tensor Gauss order 2p (p = 1 or 2): exact for the stiffness of undistorted Q1/Q2/Hex1/Hex2
    elements (products of gradients are degree 2p per direction). scikit-fem's default is
    higher and made Hex1 assembly ~10x slower for no accuracy gain."""
    from skfem import ElementHex2, ElementQuad2

    return 4 if isinstance(scalar_element, (ElementQuad2, ElementHex2)) else 2


@dataclass
class Stiffness:
    """Assembled body: ``matrix`` (csr, N/mm), ``kind``, ``material``, ``element_dofs`` (nloc, nel);
    ``scalar_basis`` and ``basis`` (vector) of scikit-fem.

    The bases are built on first use (stress fields, facet integrals, the scikit-fem reference forms of the tests):
    the assembly of a mesh of affine Q2 elements (``affine_quad2``: the flat blocks) needs neither,
    and building them took ~4 ms of the ~20 ms a 2D body costs to condense."""

    matrix: object
    kind: str
    material: Material
    mesh: object
    intorder: int
    element_dofs: np.ndarray
    scalar_basis_or_none: object = None
    basis_or_none: object = None

    @property
    def scalar_basis(self):
        if self.scalar_basis_or_none is None:
            from skfem import Basis

            self.scalar_basis_or_none = Basis(self.mesh, element_for(self.mesh, self.kind)[1], intorder=self.intorder)
        return self.scalar_basis_or_none

    @property
    def basis(self):
        if self.basis_or_none is None:
            from skfem import ElementVector

            self.basis_or_none = self.scalar_basis.with_element(ElementVector(self.scalar_basis.elem))
        return self.basis_or_none


@dataclass
class QuadratureArrays:
    """What the stiffness contraction needs of a scalar basis: shape values (nloc, nel, nqp),
    gradients (nloc, dim, nel, nqp), global coordinates (dim, nel, nqp) and weights x |det J|
    (nel, nqp) at the quadrature points, element dofs (nloc, nel), number of dofs."""

    vals: np.ndarray
    grads: np.ndarray
    x: np.ndarray
    dx: np.ndarray
    element_dofs: np.ndarray
    n: int


def basis_arrays(scalar_basis) -> QuadratureArrays:
    """``QuadratureArrays`` of a scikit-fem scalar basis."""
    nloc = scalar_basis.Nbfun
    vals = np.stack([np.asarray(scalar_basis.basis[i][0]) for i in range(nloc)])
    grads = np.stack([scalar_basis.basis[i][0].grad for i in range(nloc)])
    x = np.asarray(scalar_basis.global_coordinates())
    return QuadratureArrays(vals, grads, x, np.asarray(scalar_basis.dx), scalar_basis.element_dofs, scalar_basis.N)


def quad2_element_dofs(mesh) -> np.ndarray:
    """scikit-fem's ElementQuad2 dof numbering on a MeshQuad2 (= its ``doflocs`` order): the 4
    vertices, the 4 edges (after all vertices), the centre (after all edges); (9, nel)."""
    nv, nf = mesh.nvertices, mesh.facets.shape[1]
    return np.vstack([mesh.t, nv + mesh.t2f, nv + nf + np.arange(mesh.t.shape[1])[None, :]])


def affine_quad2(mesh, order: int, rtol: float = 1e-12) -> QuadratureArrays | None:
    """``QuadratureArrays`` of the ElementQuad2 basis on a MeshQuad2 whose elements are all
    parallelograms with their mid-side and centre nodes at the mid-points (the flat blocks of
    ``fem.meshes.block_2d``), computed directly; None for any other mesh.

    For such an element the isoparametric map is affine, x = p0 + J xi, so the gradients are
    J^-T times the reference ones and dx = |det J| w: the same quantities scikit-fem's isoparametric
    basis evaluates point by point (to round-off), without building it."""
    from skfem import ElementQuad2, MeshQuad2
    from skfem.quadrature import get_quadrature

    if not isinstance(mesh, MeshQuad2):
        return None
    elem = ElementQuad2()
    dofs = quad2_element_dofs(mesh)
    pts = mesh.doflocs[:, dofs]                                   # (2, 9, nel)
    p0 = pts[:, 0]
    jac = np.stack([pts[:, 1] - p0, pts[:, 3] - p0], axis=-1)     # (2, nel, 2): J[a, e, k] = dx_a / dxi_k
    ref = elem.doflocs.T                                          # (2, 9) reference node positions
    mapped = p0[:, None, :] + np.einsum("aek,kn->ane", jac, ref)
    extent = max(float(np.ptp(mesh.doflocs[0])), float(np.ptp(mesh.doflocs[1])))
    if np.max(np.abs(mapped - pts)) > rtol * extent:
        return None
    xq, wq = get_quadrature(mesh.elem.refdom, order)              # (2, nqp), (nqp,)
    nloc = elem.doflocs.shape[0]
    vals, rgrads = zip(*(elem.lbasis(xq, i) for i in range(nloc)))
    det = jac[0, :, 0] * jac[1, :, 1] - jac[0, :, 1] * jac[1, :, 0]
    inv = np.stack([np.stack([jac[1, :, 1], -jac[0, :, 1]]), np.stack([-jac[1, :, 0], jac[0, :, 0]])]) / det
    # inv[k, a, e] = dxi_k / dx_a; grad_a N = sum_k dN/dxi_k dxi_k/dx_a
    grads = np.einsum("kae,ikq->iaeq", inv, np.stack(rgrads))
    vals = np.broadcast_to(np.stack(vals)[:, None, :], (nloc, det.size, xq.shape[1]))
    x = p0[:, :, None] + np.einsum("aek,kq->aeq", jac, xq)
    dx = np.abs(det)[:, None] * wq[None, :]
    return QuadratureArrays(vals, grads, x, dx, dofs, mesh.doflocs.shape[1])


def assemble_stiffness(mesh, material: Material, kind: str, intorder: int | None = None) -> Stiffness:
    """Stiffness of one body: K u = f with u [mm], f [N] (whole-ring forces for axisymmetric)."""
    from skfem import Basis

    if kind not in KINDS:
        raise InputError(f"kind must be one of {', '.join(KINDS)}, got {kind!r}")
    _, scalar = element_for(mesh, kind)
    order = default_intorder(scalar) if intorder is None else int(intorder)
    if kind == "axisymmetric":
        order += 1  # the 2*pi*r weight raises the integrand degree by one
    arrays = affine_quad2(mesh, order) if kind != "3d" else None
    scalar_basis = None
    if arrays is None:
        scalar_basis = Basis(mesh, scalar, intorder=order)
        arrays = basis_arrays(scalar_basis)
    lam, mu = lame_mpa(material)
    if kind == "axisymmetric":
        matrix = axisymmetric_stiffness(arrays, lam, mu)
    else:
        matrix = isotropic_stiffness(arrays, lam, mu)
    return Stiffness(matrix, kind, material, mesh, order, arrays.element_dofs, scalar_basis)


def _scatter(q: QuadratureArrays, ke: np.ndarray, dim: int):
    """Global csr matrix from element matrices ke (nel, nloc*dim, nloc*dim); dofs dim*node + component
    (scikit-fem's ElementVector numbering)."""
    import scipy.sparse as sp

    nodes = q.element_dofs  # (nloc, nel)
    nloc = nodes.shape[0]
    dofs = (dim * nodes.T[:, :, None] + np.arange(dim)).reshape(nodes.shape[1], nloc * dim)  # (nel, nloc*dim)
    m = nloc * dim
    rows = np.repeat(dofs, m, axis=1).ravel()
    cols = np.tile(dofs, (1, m)).ravel()
    n = dim * q.n
    return sp.csr_matrix((ke.reshape(-1), (rows, cols)), shape=(n, n))


def _arrays(basis_or_arrays) -> QuadratureArrays:
    return basis_or_arrays if isinstance(basis_or_arrays, QuadratureArrays) else basis_arrays(basis_or_arrays)


def axisymmetric_stiffness(scalar_basis, lam: float, mu: float):
    """Axisymmetric stiffness (strains rr, zz, tt = u_r/r, rz; weight 2 pi r) as batched B^T D B.

    ``scalar_basis``: a scikit-fem scalar basis or its ``QuadratureArrays``. Same matrix as the
    scikit-fem BilinearForm of tests/fem_reference_forms.py (tested); scikit-fem's kernel call per pair of local dofs took
    ~0.3 s of the 0.7 s axisymmetric Hertz run.
    """
    q = _arrays(scalar_basis)
    vals, grads = q.vals, q.grads  # (nloc, nel, nqp), (nloc, 2, nel, nqp)
    nloc = vals.shape[0]
    r = q.x[0]  # (nel, nqp)
    nel, nqp = r.shape
    b = np.zeros((nel, nqp, 4, nloc, 2))
    b[:, :, 0, :, 0] = np.moveaxis(grads[:, 0], 0, -1)  # e_rr = du_r/dr
    b[:, :, 1, :, 1] = np.moveaxis(grads[:, 1], 0, -1)  # e_zz = du_z/dz
    b[:, :, 2, :, 0] = np.moveaxis(vals, 0, -1) / r[:, :, None]  # e_tt = u_r/r
    b[:, :, 3, :, 0] = np.moveaxis(grads[:, 1], 0, -1)  # g_rz = du_r/dz + du_z/dr
    b[:, :, 3, :, 1] = np.moveaxis(grads[:, 0], 0, -1)
    b = b.reshape(nel, nqp, 4, 2 * nloc)
    dmat = np.zeros((4, 4))
    dmat[:3, :3] = lam + 2.0 * mu * np.eye(3)
    dmat[3, 3] = mu
    # ke = sum_q B^T D B 2 pi r dx as one batched matmul over the (q, strain) axis (einsum with
    # optimize=True spent milliseconds of a cold 2D build choosing its contraction path; D B by a
    # plain einsum: matmul broadcasting the 4 x 4 D over (nel, nqp) was slower)
    wdb = np.einsum("ab,eqbj->eqaj", dmat, b) * (2.0 * np.pi * r * q.dx)[:, :, None, None]
    m = 2 * nloc
    ke = np.matmul(np.swapaxes(b.reshape(nel, nqp * 4, m), 1, 2), wdb.reshape(nel, nqp * 4, m))
    return _scatter(q, ke, 2)


def isotropic_stiffness(scalar_basis, lam: float, mu: float):
    """Plane strain / 3D isotropic stiffness from the scalar basis gradients, contracted with einsum.

    ``scalar_basis``: a scikit-fem scalar basis or its ``QuadratureArrays``. Same matrix as
    ``asm(linear_elasticity(lam, mu), vector_basis)`` (tested), but one vectorised contraction
    instead of scikit-fem's kernel call per pair of local vector dofs (576 calls for Hex1), which
    took ~6 s for 7k hexahedra. Dof numbering: dim*node + component (scikit-fem's ElementVector).
    """
    q = _arrays(scalar_basis)
    grads = q.grads  # (nloc, dim, nel, nqp)
    nloc, dim = grads.shape[:2]
    # a[e, i, a, j, b] = sum_q dN_i/dx_a dN_j/dx_b dx
    a = np.einsum("iaeq,jbeq,eq->eiajb", grads, grads, q.dx, optimize=True)
    ke = lam * a + mu * np.swapaxes(a, 2, 4)  # lam*div*div + mu*(dN_i/dx_b dN_j/dx_a)
    dot = np.einsum("eicjc->eij", a)
    for c in range(dim):
        ke[:, :, c, :, c] += mu * dot
    return _scatter(q, ke.reshape(ke.shape[0], nloc * dim, nloc * dim), dim)


def stress_at_quadrature(stiff: Stiffness, u: np.ndarray) -> np.ndarray:
    """Cauchy stress [MPa] at the quadrature points, shape (3, 3, nelems, nqp) (2D: zz = hoop / out of plane)."""
    field = stiff.basis.interpolate(u)
    g = field.grad
    lam, mu = lame_mpa(stiff.material)
    dim = g.shape[0]
    eps = np.zeros((3, 3) + g.shape[2:])
    eps[:dim, :dim] = 0.5 * (g + np.swapaxes(g, 0, 1))
    if stiff.kind == "axisymmetric":
        r = np.asarray(stiff.basis.global_coordinates()[0])
        eps[2, 2] = np.asarray(field[0]) / r
    tr = eps[0, 0] + eps[1, 1] + eps[2, 2]
    sigma = 2.0 * mu * eps
    for i in range(3):
        sigma[i, i] += lam * tr
    return sigma
