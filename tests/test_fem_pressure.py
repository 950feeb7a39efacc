"""Pressure on both surfaces two ways (theory §5): nodal forces over tributary areas vs the
stress route t = sigma.n, p = t.n with inward nodal normals (eqs. 4.1-4.6)."""
import numpy as np
import pytest

from fem.meshes import block_3d, graded_coordinates, sphere_profile, symmetric_coordinates
from fem.pressure import nodal_normals, stress_route_pressure
from fem.scenes import build_cylinder_2d, build_pin_on_disc_3d, build_sphere_axi
from lifepredict.physics.materials import get_material

SI = get_material("si3n4")
STEEL = get_material("steel")
PTFE = get_material("ptfe")


def _both_routes(scene, load):
    m = scene.model
    res = m.solve(load)
    out = {}
    for which in ("pin", "disc"):
        body = m.pin if which == "pin" else m.disc
        u = m.displacement_field(res, which)
        stress = stress_route_pressure(body.stiffness, body.body, u, body.candidate_nodes)
        force = res.pressure_pin_mpa if which == "pin" else res.pressure_disc_mpa
        out[which] = (stress, force)
    return m, res, out


def _build(case, h):
    if case == "axi":
        return build_sphere_axi(0.2, 0.794, SI, SI, mesh_size=h, far_field="clamped"), 0.2
    if case == "2d-ptfe":
        return build_cylinder_2d(1.0, 5.0, PTFE, STEEL, mesh_size=h, friction=0.5), 1.0
    return build_pin_on_disc_3d(0.2, 0.794, SI, SI, mesh_size=h), 0.2


@pytest.mark.parametrize("case,sizes,tol", [("axi", (0.1, 0.05), 0.005), ("2d-ptfe", (0.1, 0.05), 0.02),
                                            ("3d", (0.25, 0.2), 0.08)])
def test_stress_route_agrees_with_force_route(case, sizes, tol):
    # Max difference over |r| < 0.8 a relative to p_max, at the finer mesh; it must shrink with h.
    # Measured: quadratic elements 0.8 % -> 0.3 % (axisymmetric Si3N4), 4.4 % -> 1.4 % on the soft,
    # nearly incompressible PTFE pin; trilinear hexahedra recover the surface stress only to first
    # order: ~6 % at h = a/5.
    worst = []
    for h in sizes:
        sc, load = _build(case, h)
        m, res, routes = _both_routes(sc, load)
        inner = m.radial_mm < 0.8 * sc.contact_size_mm
        pmax = res.max_pressure_mpa
        diffs = []
        for which, (stress, force) in routes.items():
            diffs.append(np.max(np.abs(stress - force)[inner]) / pmax)
            # away from the contact (r > 1.2 a; the edge itself has a square-root stress gradient that
            # the projection smears) both are ~0: traction-free surface, up to the recovery error
            outside = ~res.active & (m.radial_mm > 1.2 * sc.contact_size_mm)
            assert np.max(np.abs(stress[outside])) < 3 * tol * pmax, which
        worst.append(max(diffs))
    assert worst[1] < tol
    assert worst[1] < worst[0]


def test_pressure_on_both_surfaces_balances():
    sc = build_cylinder_2d(1.0, 5.0, PTFE, STEEL, mesh_size=0.1, friction=0.5)
    res = sc.model.solve(1.0)
    # same nodal forces, each surface's own tributary lengths: both integrate to the load
    assert np.sum(res.pressure_pin_mpa * sc.model.pin.area_mm2) == pytest.approx(1.0, rel=1e-12)
    assert np.sum(res.pressure_disc_mpa * sc.model.disc.area_mm2) == pytest.approx(1.0, rel=1e-12)
    np.testing.assert_allclose(res.shear_mpa, 0.5 * res.pressure_disc_mpa)


def test_nodal_normals_of_a_sphere_cap_point_inward():
    """Eq. 4.6 on the pin tip of the 3D rig (sphere R = 0.794 mm, graded Hex1 mesh, elements up to
    0.076 mm on the cap): face-average normals vs the exact sphere normal. Only the mesh is built."""
    radius = 0.794
    xs = symmetric_coordinates(0.01, 0.03, 0.3, 1.5)
    ys = graded_coordinates(0.01, 0.03, 0.3, 1.5)
    zs = graded_coordinates(0.01, 0.015, 0.3, 1.5)
    body = block_3d(xs, ys, zs, pin=True, profile=sphere_profile(radius))
    n = nodal_normals(body.mesh, body.surface_nodes)[:, body.surface_nodes]
    x, y, z = body.mesh.doflocs[:, body.surface_nodes]
    exact = np.array([0.0, 0.0, radius])[:, None] - np.array([x, y, z])
    exact /= np.linalg.norm(exact, axis=0)  # inward normal of the sphere surface = towards its centre
    interior = (np.abs(x) < 0.9 * x.max()) & (y > 0) & (y < 0.9 * y.max())
    assert np.all(n[2, interior] > 0.9)  # inward = up, into the pin
    # the two face normals averaged at a node are tilted by -/+ h/(2R); on a uniform grid they cancel,
    # on a grid graded by g they leave ~(g - 1) h/(4R) = 0.012 (g = 1.5, h = 0.076 mm); measured 0.013
    # (two lateral directions). Bound used: h/(4R) = 0.024, i.e. the O(h/R) of a first-order normal.
    h_max = float(np.max(np.diff(xs)))
    assert np.max(np.linalg.norm(n[:, interior] - exact[:, interior], axis=0)) < h_max / (4 * radius)
    disc = block_3d(xs, ys, zs, pin=False)
    nd = nodal_normals(disc.mesh, disc.surface_nodes)[:, disc.surface_nodes]
    np.testing.assert_allclose(nd[2], -1.0)  # flat disc top: inward = -z
