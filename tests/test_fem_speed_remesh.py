"""Re-mesh by scaling (issue 10): a re-meshed pin-on-disc mesh is a scaled copy of the first, and
its condensation is the first one's scaled, not refactorised; the disc block of a one-material
half-space pair is the pin block's mirror image and is condensed from the pin's factor.

References are independent of the scaling path: the same runs and models with every mesh
factorised (``reuse_factorisations=False`` / ``cache=None``). The scaling is exact algebra
(lambda^k K, far field 1/lambda), so only round-off separates them: 1e-9 relative is the issue's
bound; measured 1e-13..1e-15.
"""
import numpy as np
import pytest

from lifepredict.physics.materials import get_material

from fem.contact import CondensationCache
from fem.scenes import build_pin_on_disc_3d, build_sphere_axi
from fem.wear_scenes import build_wear_run, load_scene

SI = get_material("si3n4")


def _relmax(x, y):
    x, y = np.asarray(x, float), np.asarray(y, float)
    return float(np.max(np.abs(x - y)) / max(np.max(np.abs(y)), 1e-300))


@pytest.mark.parametrize("friction", [0.0, 0.5])
def test_scaled_remesh_gives_the_rebuilt_wear_history(friction):
    # Axisymmetric (friction 0) and 3D (friction 0.5, coarse Hex1 mesh) pin-on-disc runs long
    # enough for re-meshes; the scaled path must not factorise after the first mesh.
    kw = dict(distance_mm=40.0, mesh_size=0.2, tolerance=0.03) if friction == 0 else \
        dict(distance_mm=40.0, mesh_size_3d=0.5, quadratic_3d=False, tolerance=0.05)
    sc = load_scene("pin-on-disc", friction=friction, **kw)
    from fem import contact

    contact.CONDENSATION_CACHE.clear()
    run = build_wear_run(sc, reuse_factorisations=True)          # builds the first mesh
    first = run.processor.model.core.factorised
    before = contact.CONDENSATION_CACHE.misses
    scaled = run.processor.run(sc.distance_mm, n_out=5)
    rebuilt = build_wear_run(sc, reuse_factorisations=False).processor.run(sc.distance_mm, n_out=5)
    assert scaled.remeshes >= 1 and scaled.remeshes == rebuilt.remeshes
    assert first == ["pin"]                                       # the disc block is the pin's mirror
    assert contact.CONDENSATION_CACHE.misses == before            # no factorisation after the first mesh
    assert scaled.distance_mm == pytest.approx(rebuilt.distance_mm, rel=1e-9)
    assert scaled.steps == rebuilt.steps and scaled.contact_solves == rebuilt.contact_solves
    for name in ("pin", "disc"):
        assert _relmax(scaled.max_wear_mm[name], rebuilt.max_wear_mm[name]) < 1e-9
        assert _relmax(scaled.volume_mm3[name], rebuilt.volume_mm3[name]) < 1e-9
    assert _relmax(scaled.contact_radius_mm, rebuilt.contact_radius_mm) < 1e-9
    assert _relmax(scaled.max_pressure_mpa, rebuilt.max_pressure_mpa) < 1e-9


@pytest.mark.parametrize("builder,kw", [(build_sphere_axi, dict(mesh_size=0.2)),
                                        (build_pin_on_disc_3d, dict(mesh_size=0.5))])
def test_scaled_condensation_equals_the_factorised_one(builder, kw):
    # Load x 1.7^3: Hertz radius x 1.7, every mesh length x 1.7 (a scaled copy). Compliance,
    # far field, areas, the contact solution and the full displacement field agree with a fresh
    # factorisation of the scaled mesh.
    cache = CondensationCache()
    builder(0.2, 0.794, SI, SI, cache=cache, **kw)
    load = 0.2 * 1.7**3
    scaled = builder(load, 0.794, SI, SI, cache=cache, **kw).model
    fresh = builder(load, 0.794, SI, SI, cache=None, **kw).model
    assert scaled.factorised == [] and fresh.factorised == ["pin", "disc"] and cache.hits == 3  # + 1st mirror
    for which in ("pin", "disc"):
        a, b = getattr(scaled, which), getattr(fresh, which)
        assert a.scale == pytest.approx(1.7, rel=1e-12)
        for f in ("c_nn", "far_n", "area_mm2") + (("c_nt", "far_t") if b.c_nt is not None else ()):
            assert _relmax(getattr(a, f), getattr(b, f)) < 1e-9, f
    mu = 0.3 if scaled.friction_supported else 0.0
    rs, rf = scaled.solve(load, friction=mu), fresh.solve(load, friction=mu)
    assert rs.max_pressure_mpa == pytest.approx(rf.max_pressure_mpa, rel=1e-9)
    assert rs.approach_mm == pytest.approx(rf.approach_mm, rel=1e-9)
    assert _relmax(scaled.displacement_field(rs, "pin"), fresh.displacement_field(rf, "pin")) < 1e-9


def test_a_mesh_that_is_not_a_scaled_copy_is_factorised():
    # Another grading (growth) changes the shape: no reuse (the disc is still the pin's mirror).
    cache = CondensationCache()
    build_sphere_axi(0.2, 0.794, SI, SI, mesh_size=0.2, cache=cache)
    other = build_sphere_axi(0.2, 0.794, SI, SI, mesh_size=0.2, growth=1.4, cache=cache).model
    assert other.factorised == ["pin"] and cache.hits == 2


@pytest.mark.parametrize("builder,kw", [(build_sphere_axi, dict(mesh_size=0.2)),
                                        (build_pin_on_disc_3d, dict(mesh_size=0.5)),
                                        (build_pin_on_disc_3d, dict(mesh_size=0.5, quadratic=True))])
def test_mirrored_disc_equals_its_own_factorisation(builder, kw):
    # Half-space pair of one material: the disc block is the pin block reflected (z -> -z). Its
    # condensation from the pin's factor (signs of the vertical dofs flipped, far field solved
    # with the pin's factor on the disc's own Boussinesq/Cerruti values) equals a fresh one.
    mirrored = builder(0.2, 0.794, SI, SI, cache=CondensationCache(), **kw).model
    fresh = builder(0.2, 0.794, SI, SI, cache=None, **kw).model
    assert mirrored.factorised == ["pin"] and mirrored.disc.dof_map is not None
    a, b = mirrored.disc, fresh.disc
    for f in ("c_nn", "far_n", "area_mm2") + (("c_nt", "far_t") if b.c_nt is not None else ()):
        assert _relmax(getattr(a, f), getattr(b, f)) < 1e-9, f
    mu = 0.5 if fresh.friction_supported else 0.0
    rm, rf = mirrored.solve(0.2, friction=mu), fresh.solve(0.2, friction=mu)
    assert rm.max_pressure_mpa == pytest.approx(rf.max_pressure_mpa, rel=1e-9)
    assert rm.approach_mm == pytest.approx(rf.approach_mm, rel=1e-9)
    assert _relmax(mirrored.displacement_field(rm, "disc"), fresh.displacement_field(rf, "disc")) < 1e-9
    assert _relmax(mirrored.reaction_force_n(rm, "disc"), fresh.reaction_force_n(rf, "disc")) < 1e-9


def test_pair_of_two_materials_is_not_mirrored():
    # PTFE pin on Si3N4 disc: the blocks mirror but the stiffness does not: both factorised.
    model = build_sphere_axi(0.2, 0.794, get_material("ptfe"), SI, mesh_size=0.2, cache=CondensationCache()).model
    assert model.factorised == ["pin", "disc"]
