"""Pressure from the stress tensor (theory §5, eqs. 4.1-4.6) and nodal normals."""
from __future__ import annotations

import numpy as np

from fem.elasticity import Stiffness, stress_at_quadrature


def _mass_factor(stiff: Stiffness):
    """LU of the scalar mass matrix of a body (cached on the Stiffness: the projection is reused)."""
    cached = getattr(stiff, "_mass_lu", None)
    if cached is not None:
        return cached
    from scipy.sparse.linalg import splu
    from skfem import asm
    from skfem.models.poisson import mass as mass_form

    sb = stiff.scalar_basis
    vals = np.stack([np.asarray(sb.basis[i][0]) for i in range(sb.Nbfun)])  # (nloc, nel, nqp), for the rhs
    mass = asm(mass_form, sb).tocsc()
    # MMD on A'+A: ~3x less fill than SuperLU's default COLAMD on these symmetric matrices
    lu = splu(mass, permc_spec="MMD_AT_PLUS_A")
    stiff._mass_lu = (lu, vals)
    return stiff._mass_lu


def nodal_stress(stiff: Stiffness, u: np.ndarray) -> np.ndarray:
    """Stress [MPa] at every node, shape (3, 3, n_nodes): L2 projection of the quadrature-point stress
    onto the body's scalar (continuous) basis (one mass factorisation, all six components at once)."""
    sig = stress_at_quadrature(stiff, u)
    sb = stiff.scalar_basis
    lu, vals = _mass_factor(stiff)
    pairs = [(i, j) for i in range(3) for j in range(i, 3)]
    comps = np.stack([sig[i, j] for i, j in pairs])  # (6, nel, nqp)
    local = np.einsum("ieq,ceq,eq->cei", vals, comps, sb.dx, optimize=True)  # (6, nel, nloc)
    dofs = sb.element_dofs.T.ravel()
    rhs = np.stack([np.bincount(dofs, weights=local[c].ravel(), minlength=sb.N) for c in range(len(pairs))],
                   axis=1)
    proj = lu.solve(rhs)
    out = np.zeros((3, 3, sb.N))
    for c, (i, j) in enumerate(pairs):
        out[i, j] = out[j, i] = proj[:, c]
    return out


def contact_face_facets(mesh, surface_nodes: np.ndarray) -> np.ndarray:
    """Boundary facets whose vertices all lie on the contact face."""
    on = np.zeros(mesh.doflocs.shape[1], dtype=bool)
    on[surface_nodes] = True
    facets = mesh.boundary_facets()
    return facets[np.all(on[mesh.facets[:, facets]], axis=0)]


def _facet_nodes(mesh, facets: np.ndarray) -> list[np.ndarray]:
    """Node ids on each facet: its vertices, plus the mid-side node for quadratic quadrilaterals."""
    from skfem import MeshHex2, MeshQuad2

    if isinstance(mesh, MeshHex2):
        raise NotImplementedError("stress-route normals on Hex2 faces are not implemented (use Hex1)")
    verts = mesh.facets[:, facets]
    if isinstance(mesh, MeshQuad2):
        return [np.append(verts[:, k], mesh.nvertices + f) for k, f in enumerate(facets)]
    return [verts[:, k] for k in range(facets.size)]


def nodal_normals(mesh, surface_nodes: np.ndarray) -> np.ndarray:
    """Unit INWARD normals at every node, (dim, n_nodes); zero off the contact face.

    eqs. 4.3-4.5 (2D): the average of the adjacent edge normals; eq. 4.6 (3D): the average of
    the adjacent face normals (cross product of the face diagonals). Each facet normal is oriented
    inward by n.s >= 0 with s pointing from the facet centre into its element (the the theory's rule with
    an interior node).
    """
    pts = mesh.doflocs
    dim = pts.shape[0]
    facets = contact_face_facets(mesh, surface_nodes)
    verts = mesh.p[:, mesh.facets[:, facets]]  # (dim, nverts_per_facet, nf)
    if dim == 2:
        t = verts[:, 1] - verts[:, 0]
        n = np.array([-t[1], t[0]])
    else:
        d1 = verts[:, 2] - verts[:, 0]
        d2 = verts[:, 3] - verts[:, 1]
        n = np.cross(d1.T, d2.T).T
    n /= np.linalg.norm(n, axis=0)
    elem = mesh.f2t[0, facets]
    s = mesh.p[:, mesh.t[:, elem]].mean(axis=1) - verts.mean(axis=1)
    n *= np.where(np.sum(n * s, axis=0) >= 0.0, 1.0, -1.0)
    out = np.zeros((dim, pts.shape[1]))
    for k, nodes in enumerate(_facet_nodes(mesh, facets)):
        out[:, nodes] += n[:, k:k + 1]
    norm = np.linalg.norm(out, axis=0)
    nz = norm > 0
    out[:, nz] /= norm[nz]
    return out


def stress_route_pressure(stiff: Stiffness, body_mesh, u: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """Contact pressure [MPa] at ``nodes`` from the stress tensor (eqs. 4.1, 4.2).

    t_j = sigma_ij n_i, p = -t_j n_j with n the unit inward normal: the the theory's p = t.n with compression
    counted positive (sigma_nn = -p on a loaded face; n.sigma.n does not depend on the sign of n).
    """
    sig = nodal_stress(stiff, u)
    n = nodal_normals(body_mesh.mesh, body_mesh.surface_nodes)[:, nodes]
    dim = n.shape[0]
    s = sig[:dim, :dim][:, :, nodes]
    traction = np.einsum("ijk,ik->jk", s, n)
    return -np.einsum("jk,jk->k", traction, n)
