"""Unit checks of the FE core: stiffness assembly, the axisymmetric form, the LCP solver, the
re-solve API for the wear processor, bad input and non-convergence."""
import numpy as np
import pytest
from scipy.optimize import minimize

from fem.contact import solve_lcp
from fem.elasticity import assemble_stiffness
from fem.meshes import block_2d, block_3d, graded_coordinates, sphere_profile, symmetric_coordinates
from fem_reference_forms import skfem_axisymmetric_stiffness, skfem_stiffness
from fem.scenes import build_cylinder_2d, build_pin_on_disc_3d, build_ring_on_ring, build_sphere_axi
from lifepredict.errors import ConvergenceError, InputError
from lifepredict.physics.materials import get_material

SI = get_material("si3n4")
BRASS, STEEL200 = get_material("brass"), get_material("steel-200")


@pytest.mark.parametrize("kind", ["plane-strain", "3d", "axisymmetric"])
def test_vectorised_stiffness_equals_scikit_fem(kind):
    """The einsum assembly equals scikit-fem's own forms (linear_elasticity; the axisymmetric
    BilinearForm written for scikit-fem, whose correctness the patch test below checks)."""
    xs = symmetric_coordinates(0.1, 0.2, 1.0, 1.5)
    zs = graded_coordinates(0.1, 0.1, 1.0, 1.5)
    if kind == "3d":
        body = block_3d(xs, graded_coordinates(0.1, 0.2, 1.0, 1.5), zs, pin=True, profile=sphere_profile(3.0))
    elif kind == "axisymmetric":
        body = block_2d(graded_coordinates(0.1, 0.2, 1.0, 1.5), zs, pin=True, profile=sphere_profile(3.0),
                        axis_at_zero=True)
    else:
        body = block_2d(xs, zs, pin=True, profile=sphere_profile(3.0))
    st = assemble_stiffness(body.mesh, SI, kind)
    ref = skfem_axisymmetric_stiffness(st) if kind == "axisymmetric" else skfem_stiffness(st)
    assert abs(st.matrix - ref).max() < 1e-12 * abs(ref).max()


def test_axisymmetric_form_passes_patch_test():
    """A linear field (uniaxial stress sigma_zz = s, plus uniform radial strain) is reproduced:
    with its values imposed on the boundary, the interior residual K u vanishes, and the strain
    energy equals the exact pi r^2 L s^2 / (2E) of a cylinder under uniaxial stress."""
    xs = graded_coordinates(0.1, 0.3, 1.0, 1.3)
    zs = graded_coordinates(0.1, 0.3, 2.0, 1.3)
    body = block_2d(xs, zs, pin=True, axis_at_zero=True)
    st = assemble_stiffness(body.mesh, SI, "axisymmetric")
    s = -100.0
    r, z = body.mesh.doflocs
    u = np.zeros(2 * r.size)
    u[0::2] = -SI.nu * s / SI.e_mpa * r
    u[1::2] = s / SI.e_mpa * z
    res = st.matrix @ u
    boundary = np.union1d(np.union1d(body.outer_nodes, body.axis_nodes), body.surface_nodes)
    interior = np.setdiff1d(np.arange(r.size), boundary)
    assert np.max(np.abs(res.reshape(-1, 2)[interior])) < 1e-9 * np.max(np.abs(res))
    energy = 0.5 * u @ res
    assert energy == pytest.approx(np.pi * 1.0**2 * 2.0 * s**2 / (2 * SI.e_mpa), rel=1e-10)


def test_lcp_matches_quadratic_program():
    """Symmetric M: the LCP with a load constraint is the QP min 1/2 f'Mf + b'f, f >= 0, sum f = W."""
    rng = np.random.default_rng(3)
    n = 12
    a = rng.normal(size=(n, n))
    m = a @ a.T / n + np.eye(n)
    b = np.linspace(0, 1, n) ** 2 + 0.1 * rng.random(n)
    f, delta, active, hist = solve_lcp(m, b, 2.0)
    qp = minimize(lambda x: 0.5 * x @ m @ x + b @ x, np.full(n, 2.0 / n), jac=lambda x: m @ x + b,
                  bounds=[(0, None)] * n, constraints=[{"type": "eq", "fun": lambda x: x.sum() - 2.0}],
                  method="SLSQP", options={"ftol": 1e-14, "maxiter": 500})
    np.testing.assert_allclose(f, qp.x, atol=1e-6)
    g = b - delta + m @ f
    assert np.all(f >= 0) and np.all(g >= -1e-12) and abs(f @ g) < 1e-10


@pytest.fixture(scope="module")
def axi():
    return build_sphere_axi(0.2, 0.794, SI, SI, mesh_size=0.1)


def test_resolve_with_gap_offset_and_extra_compliance(axi):
    m = axi.model
    base = m.solve(0.2)
    # a uniform offset is a rigid shift: same forces, approach larger by the offset
    shifted = m.solve(0.2, gap_offset_mm=np.full(m.n_candidates, 1e-5))
    np.testing.assert_allclose(shifted.nodal_force_n, base.nodal_force_n, atol=1e-12)
    assert shifted.approach_mm == pytest.approx(base.approach_mm + 1e-5, rel=1e-9)
    # extra compliance of a uniform Winkler layer, kappa [mm/MPa] -> kappa/A_i [mm/N] per node (the
    # axis node of the quadratic face has A = 0: give it its neighbour's area): a softer interface
    # spreads the load (lower peak, larger contact)
    area = np.maximum(m.area_mm2, m.area_mm2[1])
    extra = 0.05 * base.approach_mm / base.max_pressure_mpa / area
    soft = m.solve(0.2, extra_compliance=extra)
    assert soft.max_pressure_mpa < base.max_pressure_mpa
    assert soft.contact_radius_mm > base.contact_radius_mm
    # the solution satisfies Signorini with the modified system (complementarity to round-off)
    mm, b, w = m.system(0.2, 0.0, extra_compliance=extra)
    g = b - soft.approach_mm + mm @ soft.nodal_force_n
    assert np.all(g > -1e-12 * base.approach_mm) and np.all(soft.nodal_force_n >= 0)
    with pytest.raises(InputError, match="gap_offset_mm"):
        m.solve(0.2, gap_offset_mm=np.zeros(3))


def test_bad_input_is_named(axi):
    with pytest.raises(InputError, match="radius"):
        build_sphere_axi(0.2, -1.0, SI, SI)
    with pytest.raises(InputError, match="radius"):
        build_sphere_axi(0.2, 0.0, SI, SI)
    with pytest.raises(InputError, match="mesh size"):
        build_sphere_axi(0.2, 0.794, SI, SI, mesh_size=0.9)
    with pytest.raises(InputError, match="load"):
        build_sphere_axi(-1, 0.794, SI, SI)
    with pytest.raises(InputError, match="load"):  # 20x the load: the contact leaves the refined zone
        axi.model.solve(4.0)
    with pytest.raises(InputError, match="radius"):  # contact radius not small against the sphere
        build_sphere_axi(1e4, 0.05, SI, SI)


def test_nonconvergence_raises_with_history(axi):
    m, b, w = axi.model.system(0.2, 0.0)
    with pytest.raises(ConvergenceError) as info:
        solve_lcp(m, b, w, max_iter=1)
    assert info.value.history and "active" in info.value.history[0]


def test_ring_on_ring_is_hertzian_like():
    """theory §6.1: initial pressure Hertzian (line-contact like, peak ~12 GPa). b/R = 0.31 and the
    ring curvature make it differ from the line-contact Hertz values by a few per cent."""
    sc = build_ring_on_ring(None, BRASS, STEEL200, mesh_size=0.1)
    res = sc.model.solve(sc.load_n)
    assert res.max_pressure_mpa == pytest.approx(sc.hertz.p_max_mpa, rel=0.03)
    assert res.contact_radius_mm == pytest.approx(sc.hertz.b_mm, rel=0.05)
    assert 11000 < res.max_pressure_mpa < 13500
    assert sc.model.reaction_force_n(res, "disc")[1] == pytest.approx(sc.load_n, rel=1e-8)


def test_cylinder_load_is_per_length():
    sc = build_cylinder_2d(5.0, 5.0, SI, SI, mesh_size=0.2)
    res = sc.model.solve(5.0)
    assert res.total_force_n == pytest.approx(5.0)
    assert sc.hertz.load_per_length_n_per_mm == 5.0


SCENE_BUILDERS = {
    "sphere-axi": lambda **k: build_sphere_axi(k.pop("load", 0.2), k.pop("radius", 0.794), SI, SI, **k),
    "cylinder-2d": lambda **k: build_cylinder_2d(k.pop("load", 1.0), k.pop("radius", 5.0), SI, SI, **k),
    "pin-on-disc-3d": lambda **k: build_pin_on_disc_3d(k.pop("load", 0.2), k.pop("radius", 0.794), SI, SI, **k),
    "ring-on-ring": lambda **k: build_ring_on_ring(k.pop("load", None), BRASS, STEEL200,
                                                   radius_mm=k.pop("radius", None), **k),
}


@pytest.mark.parametrize("scene", sorted(SCENE_BUILDERS))
def test_every_scene_refuses_impossible_geometry(scene):
    """Issue 3 'Bad input': each scene names the parameter; a fresh model that cannot converge in the
    allowed iterations raises ConvergenceError carrying the active-set history."""
    build = SCENE_BUILDERS[scene]
    for radius in (0.0, -1.0, float("nan")):
        with pytest.raises(InputError, match="radius"):
            build(radius=radius)
    with pytest.raises(InputError, match="load"):
        build(load=0.0)
    with pytest.raises(InputError, match="mesh size"):  # element larger than half the contact size
        build(mesh_size=0.6)
    sc = build(mesh_size=0.3)
    with pytest.raises(ConvergenceError) as info:  # fresh model: the active set needs several steps
        sc.model.solve(sc.load_n, max_iter=1)
    assert len(info.value.history) == 1 and "active" in info.value.history[0]
    res = sc.model.solve(sc.load_n)
    assert res.iterations > 1 and res.total_force_n == pytest.approx(sc.load_n, rel=1e-12)
    with pytest.raises(InputError, match="load .*refined zone"):  # contact a = (3x)^(1/3) a0 > zone
        sc.model.solve(3.0 * sc.load_n)
