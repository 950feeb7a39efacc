"""Tooth geometry of fem/gear_mesh.py against ISO 6336-3 and the involute relations (no FE)."""
import math

import numpy as np
import pytest

from fem.gear_mesh import ToothSpec, _rack_fillet, sector_mesh, tooth_outline


def iso_critical_section(z, x=0.0, alpha_deg=20.0, h_fp=1.25, rho_fp=0.38):
    """ISO 6336-3 method B: root chord s_Fn and fillet radius rho_F at the 30-degree tangent (units of m)."""
    a = math.radians(alpha_deg)
    e = math.pi / 4 - h_fp * math.tan(a) - (1 - math.sin(a)) * rho_fp / math.cos(a)
    g = rho_fp - h_fp + x
    h = 2 / z * (math.pi / 2 - e) - math.pi / 3
    th = math.pi / 6
    for _ in range(200):
        th = 2 * g / z * math.tan(th) - h
    s_fn = z * math.sin(math.pi / 3 - th) + math.sqrt(3) * (g / math.cos(th) - rho_fp)
    rho_f = rho_fp + 2 * g * g / (math.cos(th) * (z * math.cos(th) ** 2 - 2 * g))
    return s_fn, rho_f


@pytest.mark.parametrize("z, x", [(20, 0.0), (40, 0.0), (18, 0.2)])
def test_rack_fillet_matches_iso_critical_section(z, x):
    """The generated trochoid (envelope of the rack tip corner) has ISO's root chord and fillet radius at
    the point where its tangent makes 30 degrees with the tooth centre line."""
    sp = ToothSpec(1.0, z, x, 20.0, z / 2 + 1 + x, z / 2 - 1.25 + x)
    r, psi = _rack_fillet(sp, n=40000)
    px, py = r * np.sin(psi), r * np.cos(psi)       # right fillet, tooth centre line along +y
    dx, dy = np.gradient(px), np.gradient(py)
    ang = np.degrees(np.arctan2(np.abs(dx), np.abs(dy)))
    i = int(np.argmin(np.abs(ang - 30.0)))
    kappa = np.abs(dx * np.gradient(dy) - dy * np.gradient(dx)) / (dx * dx + dy * dy) ** 1.5
    s_fn, rho_f = iso_critical_section(z, x)
    # sampling: 4e4 points over the generating roll; measured agreement ~1e-5
    assert 2 * px[i] == pytest.approx(s_fn, rel=1e-3)
    assert 1 / kappa[i] == pytest.approx(rho_f, rel=2e-3)


def test_outline_involute_and_ring_space():
    m, z, x = 0.1, 54, 0.4
    ring = ToothSpec(m, z, x, 20.0, z * m / 2 - (1 - x) * m, z * m / 2 + (1.25 + x) * m, internal=True)
    o = tooth_outline(ring)
    # ring space width at the reference circle e = m (pi/2 + 2 x tan a) (KHK), tooth = pitch - space
    r = z * m / 2
    tooth = 2 * r * float(ring.psi_involute(r))
    assert tooth == pytest.approx(math.pi * m - m * (math.pi / 2 + 2 * x * math.tan(math.radians(20))), rel=1e-12)
    # the involute part of the outline lies between the tip and form circles, outline closed at the space centre
    inv = o.kind == 1
    assert o.r[inv].min() >= min(ring.tip_radius_mm, o.form_radius_mm) - 1e-12
    assert o.psi[-1] == pytest.approx(math.pi / z)


def test_sector_mesh_is_valid_and_graded():
    from fem.gear_mesh import RefineTarget

    sp = ToothSpec(1.0, 20, 0.0, 20.0, 11.0, 8.75)
    th = math.pi / 2 + 2 * math.pi / 20 + float(sp.psi_involute(10.0))
    x, y = 10 * math.cos(th), 10 * math.sin(th)
    sm = sector_mesh(sp, 3, [RefineTarget(x, y, 0.005, 0.02, 0.45, th - math.pi / 2)], fillet_teeth=(1,))
    p, t = sm.mesh.p, sm.mesh.t
    a, b, c = p[:, t[0]], p[:, t[1]], p[:, t[2]]
    area = np.abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])) / 2
    assert area.min() > 0
    # no holes, no overlaps: the triangles fill the sector bounded by the exact outline, the two radial
    # cuts and the rim circle (shoelace area of that polygon; the mesh boundary is its chords at m/5..m/20: 7e-4)
    from fem.gear_mesh import sector_outline

    dense, _ = sector_outline(sp, 3)
    th0, th1 = sm.side_angles
    arc = np.linspace(th1, th0, 4001)
    poly = np.concatenate([dense, [sp.rim_mm * np.cos(arc), sp.rim_mm * np.sin(arc)]], axis=1)
    shoelace = 0.5 * abs(np.sum(poly[0] * np.roll(poly[1], -1) - np.roll(poly[0], -1) * poly[1]))
    assert area.sum() == pytest.approx(shoelace, rel=2e-3)
    bnd = sm.mesh.boundary_facets()
    edges = np.hypot(*(p[:, t[0]] - p[:, t[1]]))
    cen = p[:, t].mean(axis=1)
    near = np.hypot(cen[0] - x, cen[1] - y) < 0.01
    assert edges[near].max() < 0.012 and edges.max() > 0.3   # fine at the contact, coarse at the rim
    assert bnd.size > 100


def test_inside_polygon_matches_matplotlib():
    """fem.gear_mesh.inside_polygon is matplotlib's crossing test (Path.contains_points, the reference it
    replaced) vectorised: the same answer for every point, also for the ties the y-sorting could get
    wrong (points at the height of a vertex, on vertices, on edge midpoints)."""
    from matplotlib.path import Path

    from fem.gear_mesh import inside_polygon, sector_outline

    sp = ToothSpec(1.0, 20, 0.0, 20.0, 11.0, 8.75)
    dense, _ = sector_outline(sp, 3)
    top = dense[:, ::40]
    th0, th1 = math.atan2(top[1, 0], top[0, 0]), math.atan2(top[1, -1], top[0, -1])
    arc = np.linspace(th1, th0, 60)
    poly = np.concatenate([top, [sp.rim_mm * np.cos(arc), sp.rim_mm * np.sin(arc)]], axis=1)
    rng = np.random.default_rng(11)
    lo, hi = poly.min(axis=1) - 0.5, poly.max(axis=1) + 0.5
    random = lo[:, None] + (hi - lo)[:, None] * rng.random((2, 20000))
    level = np.array([rng.uniform(lo[0], hi[0], poly.shape[1]), poly[1]])      # at each vertex's height
    mids = 0.5 * (poly + np.roll(poly, -1, axis=1))
    pts = np.concatenate([random, level, poly, mids], axis=1)
    ours = inside_polygon(poly, pts)
    assert np.array_equal(ours, Path(poly.T).contains_points(pts.T))
    assert 0.1 < ours[:20000].mean() < 0.9          # the sample has points on both sides


def test_fem_tooth_mesh_and_gears_share_one_involute():
    """One copy of the involute geometry (lifepredict.physics.gear_geometry): the closed forms
    inv(a) = tan(a) - a and rb = r cos(alpha), the same base circle and tooth half angle in fem's
    tooth mesh as in the gear scene, the mesh outline's flank on that involute, and the FE tooth pair's
    path of contact and Ec equal to the gear scene's."""
    from pathlib import Path

    import fem.gear_mesh
    import fem.tooth_contact
    from lifepredict.gears import fe as gear_fe
    from lifepredict.gears import geometry
    from lifepredict.gears.geometry import load_scene
    from lifepredict.physics import gear_geometry as gg
    from lifepredict.physics.materials import effective_modulus_mpa

    a = np.linspace(0.05, 0.8, 7)
    assert gg.involute(0.35) == math.tan(0.35) - 0.35
    np.testing.assert_array_equal(gg.involute(a), np.tan(a) - a)
    assert gg.inverse_involute(gg.involute(0.35)) == pytest.approx(0.35, rel=1e-14)
    assert not hasattr(fem.gear_mesh, "involute")             # no second copy in fem
    assert geometry.involute is gg.involute and geometry.inverse_involute is gg.inverse_involute
    assert fem.tooth_contact._flank_curve is gg.involute_points
    alpha = math.radians(20.0)
    sp = ToothSpec(1.0, 20, 0.2, 20.0, 11.2, 8.95)
    assert sp.base_radius_mm == pytest.approx(10.0 * math.cos(alpha), rel=1e-15)
    assert sp.base_radius_mm == gg.base_radius_mm(1.0, 20, alpha)
    # the outline's flank points lie on the involute: psi(R) = s/(2r) + inv(alpha) - inv(acos(rb/R))
    o = tooth_outline(sp)
    rr, psi = o.r[o.kind == 1], o.psi[o.kind == 1]
    s_ref = math.pi / 2 + 2 * 0.2 * math.tan(alpha)
    closed = s_ref / 20.0 + (math.tan(alpha) - alpha) - (np.tan(np.arccos(sp.base_radius_mm / rr))
                                                          - np.arccos(sp.base_radius_mm / rr))
    np.testing.assert_allclose(psi, closed, rtol=0, atol=1e-14)
    # FE tooth pair vs the gear scene's mesh geometry: the same numbers from the same functions
    data = Path(__file__).parent / "data"
    for path in (data / "spur_steel_m1_z20_40.toml",
                 Path(__file__).parents[1] / "lifepredict" / "data" / "planetary_si3n4.toml"):
        scene = load_scene(path)
        for st in scene.stages:
            g, pair = st.geometry, gear_fe.tooth_pair(scene, st)
            assert (pair.rb1, pair.rb2) == (g.rb1_mm, g.rb2_mm)
            assert (pair.xi_start_mm, pair.xi_end_mm, pair.xi_pitch_mm) == (g.xi_start_mm, g.xi_end_mm,
                                                                             g.xi_pitch_mm)
            assert (pair.line_length_mm, pair.base_pitch_mm) == (g.line_length_mm, g.base_pitch_mm)
            assert pair.rho2_mm(g.xi_pitch_mm) == float(g.rho2_mm(g.xi_pitch_mm))
            assert pair.ec_mpa == st.ec_mpa == effective_modulus_mpa(st.gear1.material, st.gear2.material)


def test_one_hertz_half_width():
    """The half width of the gear models is physics.hertz's (Johnson eq. 4.45), scalar and vectorised."""
    from lifepredict.gears.contact import hertz_line_arrays
    from lifepredict.physics.hertz import line_contact, line_half_width_mm

    assert line_half_width_mm(50.0, 3.2, 1.1e5) == line_contact(50.0, 3.2, 1.1e5).b_mm
    assert line_half_width_mm(50.0, 3.2, 1.1e5) == pytest.approx(math.sqrt(4 * 50.0 * 3.2 / (math.pi * 1.1e5)),
                                                                 rel=1e-15)
    q, r = np.array([0.0, 10.0, 50.0]), np.array([1.0, 2.0, 3.2])
    np.testing.assert_array_equal(hertz_line_arrays(q, r, 1.1e5)[0], [0.0] + [line_contact(x, y, 1.1e5).b_mm
                                                                            for x, y in zip(q[1:], r[1:])])
