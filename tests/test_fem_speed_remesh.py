"""Re-mesh by scaling (issue 10): a re-meshed pin-on-disc mesh is a scaled copy of the first, and
its condensation is the first one's scaled, not refactorised.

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
    before = contact.CONDENSATION_CACHE.misses
    scaled = build_wear_run(sc, reuse_factorisations=True).processor.run(sc.distance_mm, n_out=5)
    factorised = contact.CONDENSATION_CACHE.misses - before
    rebuilt = build_wear_run(sc, reuse_factorisations=False).processor.run(sc.distance_mm, n_out=5)
    assert scaled.remeshes >= 1 and scaled.remeshes == rebuilt.remeshes
    assert factorised == 2            # pin and disc of the first mesh only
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
    assert scaled.factorised == [] and fresh.factorised == ["pin", "disc"] and cache.hits == 2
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
    # Another grading (growth) changes the shape: no reuse.
    cache = CondensationCache()
    build_sphere_axi(0.2, 0.794, SI, SI, mesh_size=0.2, cache=cache)
    other = build_sphere_axi(0.2, 0.794, SI, SI, mesh_size=0.2, growth=1.4, cache=cache).model
    assert other.factorised == ["pin", "disc"] and cache.hits == 0
