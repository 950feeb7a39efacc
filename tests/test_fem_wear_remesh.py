"""Re-meshing of the FE Wear-Processor (issue 4, theory §5 sec. 4.4): only when needed, state mapped
consistently, factorisations reused while the mesh is unchanged, counts reported.

Reference for each scene: the same run on ONE fixed mesh whose refined zone covers the whole worn
contact from the start at the finest element size of the re-meshed run (no re-mesh needed), i.e.
the converged fixed-mesh answer the re-meshed run must reproduce.
"""
import json
import math

import numpy as np
import pytest

from fem.remesh import RemeshPolicy, map_nodal_field
from fem.wear import argatov_contact_radius_mm, ring_rigid_flattening
from fem.wear_scenes import build_wear_run, load_scene
from lifepredict.cli import main
from lifepredict.physics.hertz import line_contact, sphere_on_flat


def _run(sc, remesh=None, n_out=6):
    run = build_wear_run(sc, remesh=remesh)
    calls = []
    factory = run.processor.factory

    def counting_factory(radius, **kw):
        calls.append(radius)
        return factory(radius, **kw)

    run.processor.factory = counting_factory
    return run.processor.run(sc.distance_mm, n_out=n_out), calls


def _check_against_fixed(remeshed, calls, fixed, kd, load, wear_rtol, radius_rtol):
    assert remeshed.remeshes >= 2 and fixed.remeshes == 0
    # One model (mesh + factorisation) per re-mesh, reused for every step in between.
    assert len(calls) == remeshed.remeshes
    assert remeshed.steps > 10 * (remeshed.remeshes + 1)
    # Every step costs >= 1 solve, every re-mesh one more (plus the start).
    assert remeshed.contact_solves >= 1 + remeshed.steps + remeshed.rejected_steps + remeshed.remeshes
    assert remeshed.distance_mm == fixed.distance_mm
    for body in ("pin", "disc"):
        w, ref = np.array(remeshed.max_wear_mm[body][1:]), np.array(fixed.max_wear_mm[body][1:])
        if ref[-1] > 0:
            np.testing.assert_allclose(w, ref, rtol=wear_rtol)
    np.testing.assert_allclose(remeshed.contact_radius_mm[1:], fixed.contact_radius_mm[1:], rtol=radius_rtol)
    # The map conserves worn volume: still kD F s after every re-mesh (0.5 %, the figure).
    s = np.array(remeshed.distance_mm[1:])
    np.testing.assert_allclose(remeshed.volume_mm3["pin"][1:], kd * load * s, rtol=0.005)


def test_sphere_on_flat_remeshed_matches_fixed_fine_mesh():
    # a grows 2.3x over 60 mm: the graded mesh is regenerated (twice) as the contact outgrows
    # its refined zone, element size kept at 0.04 of the contact radius. Reference: one mesh with
    # the refined zone out to 3 a0 at element size 0.04 a0 (2x finer than the re-meshed run
    # at the end). Tolerances: wear 1 % (the step tolerance, 1 %, bounds the relative wear error
    # of each run; measured 0.6 %), contact radius 1 % (both runs within 0.2 % of a converged
    # elastic solution, docs/fe_wear.md; measured 0.15 %).
    base = dict(distance_mm=60.0, mesh_size=0.04)
    remeshed, calls = _run(load_scene("sphere-on-flat", **base))
    fixed, _ = _run(load_scene("sphere-on-flat", zone=3.0, **base), RemeshPolicy(enabled=False))
    sc = load_scene("sphere-on-flat")
    _check_against_fixed(remeshed, calls, fixed, sc.kd_pin, sc.load_n, wear_rtol=0.01, radius_rtol=0.01)


def test_ring_on_ring_remeshed_matches_fixed_fine_mesh():
    # theory §6.1 geometry at 1/10 of the top pressure and 10x kD (as in test_fem_wear_fe): the half
    # width grows 4.6x. Re-meshed (5 times): element 0.15 b0 at the start, scaled with the zone to
    # ~0.5 b0 at the end. Reference: zone 6 b0 at element 0.1 b0 throughout. Tolerances: wear 1 %
    # (step tolerance; measured 0.06 %), half width 1 % (measured 0.65 %).
    kw = dict(kd_pin=8e-12, kd_disc=2e-12, top_pressure_mpa=300.0, distance_mm=3.0e7)
    remeshed, calls = _run(load_scene("ring-on-ring", mesh_size=0.15, **kw))
    fixed, _ = _run(load_scene("ring-on-ring", mesh_size=0.1, zone=6.0, **kw),
                    RemeshPolicy(enabled=False))
    sc = load_scene("ring-on-ring", **kw)
    _check_against_fixed(remeshed, calls, fixed, sc.kd_pin, sc.ring_load_n, wear_rtol=0.01, radius_rtol=0.01)


def test_map_conserves_volume_and_shape():
    # A worn spherical cap h = max(0, c^2 - r^2)/2R mapped between two real graded meshes, fine
    # (zone 1.6 a0, element 0.04 a0) -> coarse (zone 3.2 a0, element 0.08 a0) and back: worn
    # volume sum(h A) conserved to round-off (0.5 % asked), and the mapped depth is the cap at
    # the new nodes within 0.5 % of the worn volume (area-weighted L1), so the volume rescale
    # does not distort the profile. (Pointwise, a nodal field misses the slope jump c/R at the
    # cap edge by up to (c/R) x spacing/4: ~1 % of the depth, on one node.)
    sc = load_scene("sphere-on-flat", mesh_size=0.04)
    run = build_wear_run(sc)
    fine = run.processor.model
    coarse = run.processor.factory(2.0 * fine.refined_radius_mm)
    c = 0.75 * fine.refined_radius_mm
    cap = lambda m: np.maximum(0.0, (c * c - m.radial_mm**2) / (2 * sc.pin_radius_mm))  # noqa: E731
    for old, new in ((fine, coarse), (coarse, fine)):
        h_old = cap(old)
        h_new = map_nodal_field(old.coords_mm, old.area_mm2, h_old, new.coords_mm, new.area_mm2)
        vol = np.sum(h_old * old.area_mm2)
        assert np.sum(h_new * new.area_mm2) == pytest.approx(vol, rel=1e-12)
        assert np.sum(np.abs(h_new - cap(new)) * new.area_mm2) < 0.005 * vol
        assert h_new.max() == pytest.approx(h_old.max(), rel=0.005)


def test_cli_reports_solves_and_remeshes(capsys):
    # Counts are part of the JSON contract; the Argatov sphere outgrows its first zone at once.
    assert main(["fe", "wear", "--scene", "sphere-on-flat", "--distance", "10", "--json", "--no-progress"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["remeshes"] >= 1 and sum("re-mesh at" in line for line in out["log"]) == out["remeshes"]
    assert out["contact_solves"] >= 1 + out["steps"] + out["remeshes"]


# --------------------------------------------------------------------------- worn-profile re-mesh
def _ring_pair(**kw):
    """The same ring-on-ring run re-meshed on the worn profile and with all wear as a gap offset."""
    out = {}
    for worn in (True, False):
        sc = load_scene("ring-on-ring", worn_geometry=worn, **kw)
        run = build_wear_run(sc)
        out[worn] = (sc, run.processor, run.processor.run(sc.distance_mm, n_out=4))
    return out


def _total(h):
    return np.array(h.max_wear_mm["pin"]) + np.array(h.max_wear_mm["disc"])


def test_ring_worn_geometry_carries_wear_and_matches_gap_offset_at_spec_end():
    # theory §6.1 as specified, 6e5 rotations (brass wears 0.26 mm = 0.09 R). After a worn-profile
    # re-mesh the mesh carries the wear: the pin face sits at circle + h_pin, the disc face at
    # -h_disc, and the unworn gap the processor sees is the circle again (u_wear moved from the
    # gap offset into the geometry, nothing lost or counted twice).
    runs = _ring_pair()
    sc, proc, worn = runs[True]
    _, _, offset = runs[False]
    assert worn.remeshes >= 2 and any("on the worn profile" in line for line in worn.log)
    m = proc.model
    x = m.coords_mm[:, 0]
    circle = sc.pin_radius_mm - np.sqrt(sc.pin_radius_mm**2 - x**2)
    np.testing.assert_allclose(m.initial_gap_mm, circle, rtol=0, atol=1e-12)
    np.testing.assert_allclose(m.core.initial_gap_mm - circle, m.geometry_wear_mm, rtol=0, atol=1e-12)
    for body, sign, unworn in (("pin", 1.0, circle), ("disc", -1.0, 0.0)):
        c = getattr(m.core, body)
        face_y = c.body.nodes[1, c.candidate_nodes]
        knots_x, knots_h = proc.geometry_knots[body]
        np.testing.assert_allclose(sign * (face_y - unworn), np.interp(x, knots_x, knots_h), rtol=0, atol=1e-12)
    assert m.geometry_wear_mm.max() > 0.8 * _total(worn)[-2]      # the last re-mesh came after output 2
    # Archard through the worn-geometry re-meshes: kD F s per body (0.5 %, as for the gap offset;
    # the rings slide 2 pi r, not 2 pi r_mean, per rotation: O((a/R)^2) ~ 0.4 % here) and brass/steel = 4.
    s = np.array(worn.distance_mm[1:])
    for body, kd in (("pin", sc.kd_pin), ("disc", sc.kd_disc)):
        np.testing.assert_allclose(worn.volume_mm3[body][1:], kd * sc.ring_load_n * s, rtol=0.005)
    np.testing.assert_allclose(np.array(worn.max_wear_mm["pin"][1:]) / worn.max_wear_mm["disc"][1:], 4.0, rtol=1e-6)
    # Worn geometry vs the small-slope gap offset at the reference end: the difference (measured +0.18 %
    # total wear, -0.06 to -0.3 % half width, +0.6 % peak pressure; docs/fe_wear.md) is the stiffness of the worn
    # rings. It must lie inside the runs' own discretisation error at mesh 0.1 (0.2-0.9 % on the wear,
    # benchmark table), and must not be zero (else the geometry would not carry the wear).
    dw = _total(worn)[-1] / _total(offset)[-1] - 1
    da = worn.contact_radius_mm[-1] / offset.contact_radius_mm[-1] - 1
    print(f"\nring 6e5 rot.: worn-geometry vs gap-offset: total wear {dw:+.3%}, half width {da:+.3%}, "
          f"peak pressure {worn.max_pressure_mpa[-1] / offset.max_pressure_mpa[-1] - 1:+.3%}")
    assert 1e-4 < abs(dw) < 0.01 and abs(da) < 0.01


def test_ring_worn_geometry_rigid_flattening_regime():
    # 1/10 of the reference top pressure, 10x kD: the half width reaches 4.6 Hertz half widths (5
    # re-meshes on the worn profile). Independent reference: the rigid flattening closed form
    # (both surfaces wearing), FE/rigid within 1 % where a_rigid >= 4 b (the FE's own mesh/step
    # error, test_ring_on_ring_remeshed_matches_fixed_fine_mesh); the gap-offset run agrees with
    # the worn-geometry one within 0.2 % (measured 0.04 %: the rings' worn caps are thin).
    runs = _ring_pair(kd_pin=8e-12, kd_disc=2e-12, top_pressure_mpa=300.0, distance_mm=3.0e7, mesh_size=0.15)
    sc, _, worn = runs[True]
    _, _, offset = runs[False]
    assert worn.remeshes >= 4
    q = sc.ring_load_n / (2 * math.pi * sc.mean_radius_mm)
    b = line_contact(q, sc.pin_radius_mm, sc.ec_mpa).b_mm
    s = np.array(worn.distance_mm[1:])
    a, total, _, _ = ring_rigid_flattening(sc.kd_pin, sc.kd_disc, q, sc.pin_radius_mm, s)
    rigid_like = a / b >= 4.0
    assert rigid_like.sum() >= 1
    np.testing.assert_allclose(_total(worn)[1:][rigid_like], total[rigid_like], rtol=0.01)
    np.testing.assert_allclose(_total(worn)[1:], _total(offset)[1:], rtol=0.002)
    for body, kd in (("pin", sc.kd_pin), ("disc", sc.kd_disc)):
        np.testing.assert_allclose(worn.volume_mm3[body][1:], kd * sc.ring_load_n * s, rtol=0.005)


def test_sphere_worn_geometry_small_wear_agrees_with_gap_offset_and_argatov():
    # Small wear (0.25 um on R = 0.794 mm): carrying it in the mesh or in the gap must give the
    # same answer (0.1 %; measured 4e-5 wear, 2e-5 radius), within Argatov's 2 %, and the worn
    # volume stays kD F s (0.5 %) through the worn-geometry re-meshes (2 here).
    res = {}
    for worn in (True, False):
        sc = load_scene("sphere-on-flat", distance_mm=60.0, mesh_size=0.08, worn_geometry=worn)
        res[worn] = build_wear_run(sc).processor.run(sc.distance_mm, n_out=7)
    w, g = res[True], res[False]
    assert w.remeshes >= 2 and any("on the worn profile" in line for line in w.log)
    assert not any("on the worn profile" in line for line in g.log)
    np.testing.assert_allclose(w.max_wear_mm["pin"][1:], g.max_wear_mm["pin"][1:], rtol=0.001)
    np.testing.assert_allclose(w.contact_radius_mm[1:], g.contact_radius_mm[1:], rtol=0.001)
    s = np.array(w.distance_mm)
    a0 = sphere_on_flat(sc.load_n, sc.pin_radius_mm, sc.ec_mpa).a_mm
    np.testing.assert_allclose(w.contact_radius_mm, argatov_contact_radius_mm(a0, sc.kd_pin, sc.load_n, s,
                                                                             sc.pin_radius_mm), rtol=0.02)
    np.testing.assert_allclose(w.volume_mm3["pin"][1:], sc.kd_pin * sc.load_n * s[1:], rtol=0.005)


def test_ring_remesh_mesh_005_tol_003_builds():
    # Regression: at mesh 0.05, tol 0.03 (6e5 rotations) the second re-mesh used to fail inside
    # scikit-fem's FacetBasis ("Newton iteration didn't converge"): the wear factory meshed the
    # semicircle out to its vertical tangent, and the first-layer element under the flank was too
    # ill-conditioned for the isoparametric inverse map's absolute 1e-12 tolerance. The section is
    # now truncated at +-80 deg (as in fem.scenes.build_ring_on_ring). The run completes with its
    # re-meshes and keeps Archard's volume and the kD ratio.
    sc = load_scene("ring-on-ring", mesh_size=0.05, tolerance=0.03)
    full = build_wear_run(sc).processor.run(sc.distance_mm, n_out=2)
    assert full.remeshes >= 2
    s = full.distance_mm[-1]
    for body, kd in (("pin", sc.kd_pin), ("disc", sc.kd_disc)):
        assert full.volume_mm3[body][-1] == pytest.approx(kd * sc.ring_load_n * s, rel=0.005)
    assert full.max_wear_mm["pin"][-1] / full.max_wear_mm["disc"][-1] == pytest.approx(4.0, rel=1e-6)


def test_ring_worn_geometry_resume_reproduces_uninterrupted(tmp_path):
    # A run stopped after a worn-profile re-mesh resumes to the uninterrupted result: the worn
    # geometry (its wear knots) is in the checkpoint and the mesh is rebuilt from it.
    sc = load_scene("ring-on-ring", distance_mm=3.0e5 * 2 * math.pi * 10.0)
    full = build_wear_run(sc).processor.run(sc.distance_mm, n_out=3)
    assert full.remeshes >= 1
    ck = tmp_path / "ring.npz"
    first = build_wear_run(sc).processor
    part = first.run(sc.distance_mm, n_out=3, checkpoint=ck, stop_after_steps=full.steps - 2)
    assert part.remeshes >= 1 and first.geometry_knots
    resumed = build_wear_run(sc).processor.run(sc.distance_mm, n_out=3, checkpoint=ck, resume=True)
    assert resumed.remeshes == full.remeshes and resumed.distance_mm == full.distance_mm
    for body in ("pin", "disc"):
        np.testing.assert_allclose(resumed.max_wear_mm[body], full.max_wear_mm[body], rtol=1e-12)
    np.testing.assert_allclose(resumed.contact_radius_mm, full.contact_radius_mm, rtol=1e-12)
    with pytest.raises(Exception, match="worn_geometry"):
        build_wear_run(load_scene("ring-on-ring", distance_mm=sc.distance_mm, worn_geometry=False)).processor.run(
            sc.distance_mm, n_out=3, checkpoint=ck, resume=True)


def test_tensor_grid_map_uses_the_nodes_own_coordinates():
    """The tensor-grid detection groups nodes by coordinates rounded to 1e-9 of the mesh size;
    the interpolation axes must be the nodes' own coordinates, not the rounded keys. A bilinear
    map reproduces a linear field exactly, so on a grid whose lines sit off the rounding lattice
    the only error left is float round-off: a few ulp of values O(1), far below 1e-12. With the
    rounded axes the lines moved by up to 5e-10 and the error was ~slope * 5e-10 = 1e-9."""
    from fem.remesh import _map_on_tensor_grid

    rng = np.random.default_rng(7)
    x = np.sort(rng.uniform(0.0, 1.0, 9)) + 1.234567891234e-10
    y = np.sort(rng.uniform(0.0, 1.0, 7)) + 3.21987654321e-10
    X, Y = np.meshgrid(x, y, indexing="ij")
    old = np.column_stack([X.ravel(), Y.ravel()])
    f = lambda c: 1.0 + 2.0 * c[:, 0] + 3.0 * c[:, 1]  # noqa: E731
    new = rng.uniform([x[0], y[0]], [x[-1], y[-1]], size=(200, 2))
    mapped = _map_on_tensor_grid(old, f(old), new)
    assert mapped is not None
    np.testing.assert_allclose(mapped, f(new), rtol=0, atol=1e-12)
