"""Flank wear per mesh and over cycles against Flodin & Andersson and volume balance; FE at the pitch."""
import numpy as np
import pytest

from lifepredict.gears.contact import path_of_contact
from lifepredict.gears.fe import EquivalentCylinders, fe_contact_at_mesh
from lifepredict.gears.wear import flank_grids, mesh_pass
from lifepredict.gears.geometry import load_scene

SCENE = "lifepredict/data/planetary_si3n4.toml"


def _unworn(stage, sharing="elastic"):
    g = stage.geometry
    grids = flank_grids(g, 481)
    z = np.zeros(481)
    mp = mesh_pass(g, stage.omega1_rad_s, stage.load_n_mm, stage.ec_mpa, stage.mesh_stiffness_n_mm2, z, z, grids,
                   n_positions=481, sharing=sharing)
    return g, grids, mp


@pytest.mark.parametrize("which", [0, 1])
def test_wear_per_mesh_matches_flodin_andersson(which):
    st = load_scene(SCENE).stages[which]
    g, grids, mp = _unworn(st)
    cp = path_of_contact(g, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, n_points=2001)
    ref = np.interp(grids[0].rho_mm, cp.rho1_mm, cp.wear_per_mesh1_per_kd)
    # away from the load steps at the single/double contact boundaries (where a cell straddles
    # the jump) the volume deposit must reproduce kD p_mean s1 to the grid resolution
    pb = g.base_pitch_mm
    steps = np.array([g.xi_start_mm + pb, g.xi_end_mm - pb])
    far = np.min(np.abs(grids[0].rho_mm[:, None] - steps[None, :]), axis=1) > 0.01 * g.path_length_mm
    rel = np.abs(mp.rate1 - ref) / ref.max()
    # interior nodes: cell averages vs point values differ by O(cell^2) -> measured < 1e-3
    assert rel[far][1:-1].max() < 0.005
    # the end nodes hold half-cell averages of the steep 1/rho1 rise at the root: O(cell) there,
    # measured 1-3 % at 481 nodes
    assert rel[[0, -1]].max() < 0.05


def test_pitch_point_zero_and_maximum_at_the_ends_of_active_profile():
    st = load_scene(SCENE).stages[0]
    g, grids, mp = _unworn(st)
    for grid, rate, rho_p in ((grids[0], mp.rate1, g.xi_pitch_mm), (grids[1], mp.rate2, float(g.rho2_mm(g.xi_pitch_mm)))):
        at_pitch = np.interp(rho_p, grid.rho_mm, rate)
        # vs is linear through zero at the pitch point: the cell holding it gets ~ its half width of slope
        assert at_pitch < 0.01 * rate.max()
        assert np.argmax(rate) in (0, 1, len(rate) - 2, len(rate) - 1)


def test_pinion_and_gear_wear_in_the_ratio_of_their_sliding_distances():
    st = load_scene(SCENE).stages[0]
    g, grids, mp = _unworn(st)
    cp = path_of_contact(g, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, n_points=2001)
    # Archard with one kD: both flanks lose the same volume; depths per mesh go as s1 : s2 = v2 : v1
    j = np.argmin(np.abs(cp.xi_mm - (g.xi_start_mm + 0.3 * (g.xi_pitch_mm - g.xi_start_mm))))
    h1 = np.interp(cp.rho1_mm[j], grids[0].rho_mm, mp.rate1)
    h2 = np.interp(cp.rho2_mm[j], grids[1].rho_mm, mp.rate2)
    expect = cp.sliding_per_mesh1_mm[j] / cp.sliding_per_mesh2_mm[j]
    assert h1 / h2 == pytest.approx(expect, rel=0.01)
    vol1 = np.trapezoid(mp.rate1, grids[0].s_mm)
    vol2 = np.trapezoid(mp.rate2, grids[1].s_mm)
    assert vol1 == pytest.approx(vol2, rel=0.01)


def test_worn_sharing_equalises_clearance_growth():
    st = load_scene(SCENE).stages[0]
    g, grids, mp = _unworn(st, sharing="worn")
    n1, n2 = 1.0, 1.0
    # a pair in the double zone near the root and its partner one base pitch later
    xi = g.xi_start_mm + 0.2 * (g.xi_end_mm - g.base_pitch_mm - g.xi_start_mm)
    from lifepredict.gears.wear import worn_load_sharing
    from lifepredict.gears.contact import pairs_at

    pos, k = pairs_at(g, [xi])
    share = worn_load_sharing(g, st.omega1_rad_s, pos, st.load_n_mm, (n1, n2))[0]
    on = ~np.isnan(pos[0])
    p = pos[0][on]
    v1 = st.omega1_rad_s * p
    v2 = st.omega1_rad_s * g.speed_ratio * g.rho2_mm(p)
    growth = share[on] * np.abs(v1 - v2) * (n1 / v1 + n2 / v2)
    assert len(p) == 2 and growth[0] == pytest.approx(growth[1], rel=1e-6)  # 1e-9 A_ref regularisation
    assert share.sum() == pytest.approx(st.load_n_mm, rel=1e-12)


def test_fe_plane_strain_matches_hertz_at_the_pitch_point():
    st = load_scene(SCENE).stages[0]
    g = st.geometry
    xp = g.xi_pitch_mm
    pair = EquivalentCylinders(xp, float(g.rho2_mm(xp)), st.load_n_mm, st.gear1.material, st.gear2.material)
    res = fe_contact_at_mesh(pair, mesh_size=0.2)
    # fem's cylinder-2d converges to Hertz as (b/L)^2 and with the element size (b/5 here);
    # a 1 % band covers the discretisation (measured 0.24 % at b/5, 0.06 % at b/10)
    assert res.p_max_fe_mpa == pytest.approx(res.p_max_hertz_mpa, rel=0.01)
    assert res.half_width_fe_mm == pytest.approx(res.half_width_hertz_mm, rel=0.05)


# --- worn-profile pressure for the window check (band pressure, theory §8.8.1, eqs. 8.27b-8.27c) ---

STEEL = "tests/data/spur_steel_m1_z20_40.toml"


def _history(scene_path, which, n_nodes, tol=0.05):
    from lifepredict.gears.wear import simulate_wear

    scene = load_scene(scene_path)
    st = scene.stages[which]
    kd = 13.5e-9 if scene_path == SCENE else 1e-8
    return simulate_wear(st.geometry, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2, kd,
                         (st.meshes_per_input_rev1, st.meshes_per_input_rev2), scene.allowable_wear_mm, tol=tol,
                         n_nodes=n_nodes)


@pytest.mark.parametrize("scene_path, which, sharing",
                         [(SCENE, 0, "elastic"), (SCENE, 1, "worn"), (STEEL, 0, "elastic")])
def test_band_pressure_is_hertz_on_the_unworn_profile(scene_path, which, sharing):
    from lifepredict.physics.hertz import line_contact

    st = load_scene(scene_path).stages[which]
    g, grids = st.geometry, flank_grids(st.geometry, 481)
    z = np.zeros(481)
    mp = mesh_pass(g, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2, z, z, grids,
                   n_positions=241, sharing=sharing)
    on = mp.load_n_mm > 0
    # Johnson eq. 4.45 point by point (the independent closed form), including the path ends
    # where the raw Winkler window is truncated by the tip; the ratio F_worn / F_unworn is
    # exactly 1 on the unworn gap, so only round-off remains
    ref = np.array([line_contact(q, float(g.equivalent_radius_mm(x)), st.ec_mpa).p_max_mpa
                    for q, x in zip(mp.load_n_mm[on], mp.rho1_mm[on])])
    np.testing.assert_allclose(mp.p_max_mpa[on], ref, rtol=1e-9)
    assert np.all(mp.p_max_mpa[~on] == 0.0)


@pytest.mark.parametrize("scene_path, which, coarse, fine", [(SCENE, 0, 1921, 3841), (STEEL, 0, 481, 1921)])
def test_band_pressure_converges_with_the_flank_grid_raw_winkler_does_not(scene_path, which, coarse, fine):
    a, b = _history(scene_path, which, coarse).last, _history(scene_path, which, fine).last
    on = b.load_n_mm > 0
    np.testing.assert_array_equal(a.xi_mm, b.xi_mm)  # same traverse positions on both grids
    band = np.max(np.abs(a.p_max_mpa[on] / b.p_max_mpa[on] - 1))
    raw = np.max(np.abs(a.p_max_raw_mpa[on] / b.p_max_raw_mpa[on] - 1))
    # Measured on sun-planet, band pressure against 3841 nodes: 47 % (481), 18 % (961), 5.9 % (1921),
    # i.e. about 3x smaller per doubling, so 1921 nodes (spacing 0.085 um = b/7 at the median band)
    # is within 10 % of the converged value; docs/gears.md states that bound. Steel pair (b ~ 70 um
    # >> node spacing): 0.8 % already at 481 nodes, the same bound holds with margin.
    assert band < 0.10
    # the raw local Winkler p_max (nm-scale gap) does not converge: 73 % / 430 % apart here
    assert raw > 3.0 * band and raw > 0.2


def test_band_pressure_does_not_change_the_wear():
    from lifepredict.gears.wear import jump_to_allowable

    scene = load_scene(SCENE)
    st = scene.stages[0]
    h = _history(SCENE, 0, 481)
    n1, n2 = st.meshes_per_input_rev1, st.meshes_per_input_rev2

    def rates(a, b, dn):  # the wear rates alone, no pressure computed
        mp = mesh_pass(st.geometry, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2, a, b,
                       h.grids, 241, sharing="worn", meshes_per_rev=(n1, n2), pressure=False)
        assert np.all(np.isnan(mp.p_max_mpa))
        return 13.5e-9 * n1 * mp.rate1, 13.5e-9 * n2 * mp.rate2, mp

    revs, hh1, hh2, life, *_ = jump_to_allowable(rates, 481, scene.allowable_wear_mm, 0.05, 400)
    assert h.life_revolutions == pytest.approx(life, rel=1e-12)
    np.testing.assert_allclose(h.revolutions, revs, rtol=1e-12)
    np.testing.assert_allclose(h.h1, hh1, rtol=1e-12, atol=0.0)
    np.testing.assert_allclose(h.h2, hh2, rtol=1e-12, atol=0.0)
    # and the final pass's rates with and without the band pressure are the same arrays
    mp = mesh_pass(st.geometry, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2, hh1[-1], hh2[-1],
                   h.grids, 241, sharing="worn", meshes_per_rev=(n1, n2))
    np.testing.assert_allclose(mp.rate1, h.last.rate1, rtol=1e-12, atol=0.0)
    np.testing.assert_allclose(mp.p_max_mpa, h.last.p_max_mpa, rtol=1e-12, atol=0.0)
