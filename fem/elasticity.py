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


def _axisymmetric_form(lam: float, mu: float):
    from skfem import BilinearForm

    @BilinearForm
    def form(u, v, w):
        r = w.x[0]
        # strain components (rr, zz, tt, rz engineering) of trial and test fields
        eu = (u.grad[0][0], u.grad[1][1], u[0] / r, u.grad[0][1] + u.grad[1][0])
        ev = (v.grad[0][0], v.grad[1][1], v[0] / r, v.grad[0][1] + v.grad[1][0])
        tr_u = eu[0] + eu[1] + eu[2]
        tr_v = ev[0] + ev[1] + ev[2]
        energy = lam * tr_u * tr_v + 2.0 * mu * (eu[0] * ev[0] + eu[1] * ev[1] + eu[2] * ev[2]) \
            + mu * eu[3] * ev[3]
        return 2.0 * np.pi * r * energy

    return form


@dataclass
class Stiffness:
    """Assembled body: ``scalar_basis``, ``matrix`` (csr, N/mm), ``kind``, ``material``; ``basis`` (vector).

    The vector basis is built on first use (stress fields, the scikit-fem reference forms) from the
    scalar one (same quadrature): the assembly needs only the scalar basis, and building the vector
    one took ~3 ms of the ~20 ms a 2D body costs to condense."""

    scalar_basis: object
    matrix: object
    kind: str
    material: Material
    basis_or_none: object = None

    @property
    def basis(self):
        if self.basis_or_none is None:
            from skfem import ElementVector

            self.basis_or_none = self.scalar_basis.with_element(ElementVector(self.scalar_basis.elem))
        return self.basis_or_none


def assemble_stiffness(mesh, material: Material, kind: str, intorder: int | None = None) -> Stiffness:
    """Stiffness of one body: K u = f with u [mm], f [N] (whole-ring forces for axisymmetric)."""
    from skfem import Basis, asm

    if kind not in KINDS:
        raise InputError(f"kind must be one of {', '.join(KINDS)}, got {kind!r}")
    _, scalar = element_for(mesh, kind)
    order = default_intorder(scalar) if intorder is None else int(intorder)
    if kind == "axisymmetric":
        order += 1  # the 2*pi*r weight raises the integrand degree by one
    scalar_basis = Basis(mesh, scalar, intorder=order)
    lam, mu = lame_mpa(material)
    if kind == "axisymmetric":
        matrix = axisymmetric_stiffness(scalar_basis, lam, mu)
    else:
        matrix = isotropic_stiffness(scalar_basis, lam, mu)
    return Stiffness(scalar_basis, matrix, kind, material)


def skfem_stiffness(stiff: Stiffness):
    """The same matrix through scikit-fem's own ``linear_elasticity`` form (reference for the tests)."""
    from skfem import asm
    from skfem.models.elasticity import linear_elasticity

    return asm(linear_elasticity(*lame_mpa(stiff.material)), stiff.basis).tocsr()


def skfem_axisymmetric_stiffness(stiff: Stiffness):
    """The axisymmetric matrix through a scikit-fem BilinearForm (reference for the vectorised one)."""
    from skfem import asm

    return asm(_axisymmetric_form(*lame_mpa(stiff.material)), stiff.basis).tocsr()


def _scatter(scalar_basis, ke: np.ndarray, dim: int):
    """Global csr matrix from element matrices ke (nel, nloc*dim, nloc*dim); dofs dim*node + component
    (scikit-fem's ElementVector numbering)."""
    import scipy.sparse as sp

    nloc = scalar_basis.Nbfun
    nodes = scalar_basis.element_dofs  # (nloc, nel)
    dofs = (dim * nodes.T[:, :, None] + np.arange(dim)).reshape(nodes.shape[1], nloc * dim)  # (nel, nloc*dim)
    m = nloc * dim
    rows = np.repeat(dofs, m, axis=1).ravel()
    cols = np.tile(dofs, (1, m)).ravel()
    n = dim * scalar_basis.N
    return sp.csr_matrix((ke.reshape(-1), (rows, cols)), shape=(n, n))


def axisymmetric_stiffness(scalar_basis, lam: float, mu: float):
    """Axisymmetric stiffness (strains rr, zz, tt = u_r/r, rz; weight 2 pi r) as one einsum over B^T D B.

    Same matrix as the BilinearForm ``_axisymmetric_form`` (tested); scikit-fem's kernel call per pair
    of local dofs took ~0.3 s of the 0.7 s axisymmetric Hertz run.
    """
    nloc = scalar_basis.Nbfun
    vals = np.stack([np.asarray(scalar_basis.basis[i][0]) for i in range(nloc)])  # (nloc, nel, nqp)
    grads = np.stack([scalar_basis.basis[i][0].grad for i in range(nloc)])  # (nloc, 2, nel, nqp)
    r = np.asarray(scalar_basis.global_coordinates()[0])  # (nel, nqp)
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
    # optimize=True spent milliseconds of a cold 2D build choosing its contraction path)
    wdb = np.matmul(dmat, b) * (2.0 * np.pi * r * scalar_basis.dx)[:, :, None, None]
    m = 2 * nloc
    ke = np.matmul(np.swapaxes(b.reshape(nel, nqp * 4, m), 1, 2), wdb.reshape(nel, nqp * 4, m))
    return _scatter(scalar_basis, ke, 2)


def isotropic_stiffness(scalar_basis, lam: float, mu: float):
    """Plane strain / 3D isotropic stiffness from the scalar basis gradients, contracted with einsum.

    Same matrix as ``asm(linear_elasticity(lam, mu), vector_basis)`` (tested), but one vectorised
    contraction instead of scikit-fem's kernel call per pair of local vector dofs (576 calls for Hex1),
    which took ~6 s for 7k hexahedra. Dof numbering: dim*node + component (scikit-fem's ElementVector).
    """
    nloc = scalar_basis.Nbfun
    grads = np.stack([scalar_basis.basis[i][0].grad for i in range(nloc)])  # (nloc, dim, nel, nqp)
    dim = grads.shape[1]
    dx = scalar_basis.dx  # (nel, nqp): weights * |det J|
    # a[e, i, a, j, b] = sum_q dN_i/dx_a dN_j/dx_b dx
    a = np.einsum("iaeq,jbeq,eq->eiajb", grads, grads, dx, optimize=True)
    ke = lam * a + mu * np.swapaxes(a, 2, 4)  # lam*div*div + mu*(dN_i/dx_b dN_j/dx_a)
    dot = np.einsum("eicjc->eij", a)
    for c in range(dim):
        ke[:, :, c, :, c] += mu * dot
    return _scatter(scalar_basis, ke.reshape(ke.shape[0], nloc * dim, nloc * dim), dim)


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
