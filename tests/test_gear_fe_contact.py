"""Tooth-pair FE on real involute teeth (fem/gear_mesh.py, fem/tooth_contact.py) against closed forms.

References, computed here from the formulas (GEARS.md), independently of the FE:
- Hertz line contact with the flank radii of curvature at the pitch point (Johnson eq. 4.45);
- ISO 6336-1 method B theoretical single-pair stiffness c'_th = 1/q';
- ISO 6336-3 method B tooth-root stress sigma_F0 = F_t/(b m) Y_F Y_S at the outer point of single
  tooth contact (form factor from the 30-degree tangent section, stress-correction factor).
"""
import json
import math
from pathlib import Path

import pytest

from lifepredict.cli import main
from lifepredict.gears import fe as gear_fe
from lifepredict.gears.geometry import load_scene
from lifepredict.physics.hertz import line_contact

DATA = Path(__file__).parent / "data"
STEEL_PAIR = DATA / "spur_steel_m1_z20_40.toml"
PLANETARY = Path(__file__).parents[1] / "lifepredict" / "data" / "planetary_si3n4.toml"


def inv(a):
    return math.tan(a) - a


def iso_c_th(z1, z2, x1=0.0, x2=0.0):
    """ISO 6336-1 eq. (q'): theoretical single stiffness [N/(mm um)] of a solid steel spur pair."""
    q = (0.04723 + 0.15551 / z1 + 0.25791 / z2 - 0.00635 * x1 - 0.11654 * x1 / z1 - 0.00193 * x2
         - 0.24188 * x2 / z2 + 0.00529 * x1 ** 2 + 0.00182 * x2 ** 2)
    return 1.0 / q


def iso_yf_ys(z, x, ra_mm, eps_alpha, m=1.0, alpha_deg=20.0, h_fp=1.25, rho_fp=0.38):
    """ISO 6336-3 method B (spur, basic rack without protuberance): (Y_F, Y_S) at the outer point of
    single tooth contact of this gear. Lengths in mm, h_fp and rho_fp in units of m."""
    a = math.radians(alpha_deg)
    e = math.pi / 4 * m - h_fp * m * math.tan(a) - (1 - math.sin(a)) * rho_fp * m / math.cos(a)
    g = rho_fp - h_fp + x
    h = 2 / z * (math.pi / 2 - e / m) - math.pi / 3
    th = math.pi / 6
    for _ in range(200):
        th = 2 * g / z * math.tan(th) - h
    s_fn = z * math.sin(math.pi / 3 - th) + math.sqrt(3) * (g / math.cos(th) - rho_fp)
    rho_f = rho_fp + 2 * g * g / (math.cos(th) * (z * math.cos(th) ** 2 - 2 * g))
    d, db = m * z, m * z * math.cos(a)
    d_en = 2 * math.hypot(math.sqrt(ra_mm ** 2 - (db / 2) ** 2) - math.pi * d * math.cos(a) / z * (eps_alpha - 1),
                          db / 2)
    a_en = math.acos(db / d_en)
    g_e = (0.5 * math.pi + 2 * x * math.tan(a)) / z + inv(a) - inv(a_en)
    a_fen = a_en - g_e
    h_fe = 0.5 * ((math.cos(g_e) - math.sin(g_e) * math.tan(a_fen)) * d_en / m - z * math.cos(math.pi / 3 - th)
                  - g / math.cos(th) + rho_fp)
    yf = 6 * h_fe * math.cos(a_fen) / (s_fn ** 2 * math.cos(a))
    el = s_fn / h_fe
    ys = (1.2 + 0.13 * el) * (s_fn / (2 * rho_f)) ** (1 / (1.21 + 2.3 / el))
    return yf, ys


@pytest.fixture(scope="module")
def steel():
    scene = load_scene(STEEL_PAIR)
    st = scene.stages[0]
    g = st.geometry
    # contact ratio from the tip circles (GEARS.md), independently of the geometry module
    m, a = 1.0, math.radians(20.0)
    rb1, rb2 = 10 * math.cos(a), 20 * math.cos(a)
    g_alpha = math.sqrt(11 ** 2 - rb1 ** 2) + math.sqrt(21 ** 2 - rb2 ** 2) - 30 * math.sin(a)
    eps = g_alpha / (math.pi * m * math.cos(a))
    return scene, st, g, eps


@pytest.fixture(scope="module")
def pitch(steel):
    scene, st, g, _ = steel
    return gear_fe.tooth_contact(scene, position_mm=g.xi_pitch_mm)


def test_pitch_point_hertz(steel, pitch):
    scene, st, g, _ = steel
    _, res, _, xi = pitch
    rho1, rho2 = xi, g.line_length_mm - xi
    hz = line_contact(st.load_n_mm, rho1 * rho2 / (rho1 + rho2), st.ec_mpa)
    assert res.load_share == pytest.approx([1.0], abs=1e-12)   # single-pair zone carries all of it
    # target 1 %: measured 0.1-0.3 % at the default size (h = b/10 on the flank, surface-aligned rows)
    assert res.max_pressure_mpa == pytest.approx(hz.p_max_mpa, rel=0.01)
    # the half width is read between nodes (fem.contact.contact_edges): +-2.5 % at h = b/10
    assert res.contact_half_width_mm == pytest.approx(hz.b_mm, rel=0.03)


def test_single_pair_stiffness_vs_iso(pitch):
    _, res, _, _ = pitch
    c_th = iso_c_th(20, 40)
    assert c_th == pytest.approx(16.27, abs=0.01)   # GEARS.md: 16.3 for the 20/40 unshifted pair
    # target 15 % (issue 11); the FE sector (clamped 3.5 m below the root) gives ~+10 %
    assert res.mesh_stiffness_n_mm_um == pytest.approx(c_th, rel=0.15)
    assert res.transmission_error_um == pytest.approx(200.0 / res.mesh_stiffness_n_mm_um, rel=1e-12)


@pytest.mark.parametrize("which", ["pinion", "gear"])
def test_root_stress_vs_iso(steel, which):
    scene, st, g, eps = steel
    pb = g.base_pitch_mm
    # outer point of single tooth contact of this gear, just inside the single-pair zone
    xi = g.xi_start_mm + 0.999 * pb if which == "pinion" else g.xi_end_mm - 0.999 * pb
    _, res, _, _ = gear_fe.tooth_contact(scene, position_mm=xi)
    assert len(res.pairs) == 1
    z, ra = (20, 11.0) if which == "pinion" else (40, 21.0)
    yf, ys = iso_yf_ys(z, 0.0, ra, eps)
    ft = st.load_n_mm * math.cos(math.radians(20.0))      # F_t/b at the reference circle
    sigma_iso = ft / 1.0 * yf * ys
    # target 10 %; measured FE/ISO 0.986 (pinion), 0.965 (gear)
    assert res.root_stress_mpa[which] == pytest.approx(sigma_iso, rel=0.10)


def test_load_sharing_double_contact(steel):
    scene, st, g, _ = steel
    xi = g.xi_start_mm + 0.3 * (g.path_length_mm - g.base_pitch_mm)   # in the first double-contact zone
    model, res, _, _ = gear_fe.tooth_contact(scene, position_mm=xi)
    assert len(res.pairs) == 2
    assert sum(q.load_n_mm for q in res.pairs) == pytest.approx(st.load_n_mm, rel=1e-10)
    assert sum(res.load_share) == pytest.approx(1.0, abs=1e-12)
    assert all(0.05 < s < 0.95 for s in res.load_share)
    # two pairs in parallel: the mesh is stiffer than one pair at the pitch point (~18 N/(mm um))
    assert res.mesh_stiffness_n_mm_um > 1.5 * iso_c_th(20, 40)
    # Coulomb friction: the torque balance sum f (1 + mu s xi/rb1) = T/rb1 holds
    mu = 0.3
    fr = model.solve(st.load_n_mm, friction=mu)
    torque = sum(q.load_n_mm * (1 + mu * q.sliding_sign * q.xi_mm / g.rb1_mm) for q in fr.pairs)
    assert torque == pytest.approx(st.load_n_mm, rel=1e-10)
    assert sum(fr.load_share) == pytest.approx(1.0, abs=1e-12)


def run_json(capsys, *argv):
    code = main(["fe", "contact", *map(str, argv), "--json"])
    out = capsys.readouterr()
    assert code == 0, out.err
    return json.loads(out.out)


def test_planetary_ring_stage_cli(capsys, tmp_path):
    """The shipped Si3N4 planetary, internal planet-ring mesh at its pitch point, through the CLI contract."""
    scene = load_scene(PLANETARY)
    st = scene.stages[1]
    g = st.geometry
    roll = math.degrees(g.xi_pitch_mm / g.rb1_mm)
    d = run_json(capsys, "--scene", "gear-pair", "--gear", PLANETARY, "--stage", "planet-ring",
                 "--roll-angle", roll, "--out", tmp_path)
    for key in ("max_pressure_mpa", "contact_half_width_mm", "load_share", "mesh_stiffness_n_mm_um",
                "transmission_error_um", "root_stress_mpa", "wall_s"):
        assert key in d
    assert set(d["root_stress_mpa"]) == {"planet", "ring"}
    assert d["load_share"] == pytest.approx([1.0])
    xi = g.xi_pitch_mm
    hz = line_contact(st.load_n_mm, float(g.equivalent_radius_mm(xi)), st.ec_mpa)   # concave ring flank
    assert d["max_pressure_mpa"] == pytest.approx(hz.p_max_mpa, rel=0.01)
    assert all(v > 0 for v in d["root_stress_mpa"].values())
    assert (tmp_path / "planet.vtu").exists() and (tmp_path / "ring.vtu").exists()


def test_planetary_sun_stage_hertz():
    scene = load_scene(PLANETARY)
    st = scene.stages[0]
    g = st.geometry
    _, res, _, xi = gear_fe.tooth_contact(scene, "sun-planet", position_mm=g.xi_pitch_mm)
    hz = line_contact(st.load_n_mm, float(g.equivalent_radius_mm(xi)), st.ec_mpa)
    assert res.max_pressure_mpa == pytest.approx(hz.p_max_mpa, rel=0.01)


def test_bad_input_names_the_flag(capsys):
    code = main(["fe", "contact", "--scene", "gear-pair", "--gear", str(PLANETARY), "--position-mm", "5", "--json"])
    err = capsys.readouterr().err
    assert code == 2 and "--position-mm" in err
    code = main(["fe", "contact", "--scene", "gear-pair", "--gear", str(PLANETARY), "--stage", "nope",
                 "--roll-angle", "20", "--json"])
    err = capsys.readouterr().err
    assert code == 2 and "--stage" in err


def test_cholmod_amd_order_matches_nested_dissection(steel, pitch):
    """The CHOLMOD build orders the interior by AMD (fem/tooth_contact._interior_order), the SuperLU one by
    the nested dissection of fem/ordering: two orderings and two factorisations of the same SPD matrix,
    so the same condensed compliance and results up to round-off. 1e-9 relative is the bound the
    speed-ups of issue 11 must keep (measured ~1e-12: the condensed compliance is a 228 x 228 inverse)."""
    from fem.ordering import cholmod_available

    if not cholmod_available():
        pytest.skip("scikit-sparse (CHOLMOD) not installed: only the nested-dissection path exists")
    scene, st, g, _ = steel
    model, res, _, _ = pitch
    ref_model, ref, _, _ = gear_fe.tooth_contact(scene, position_mm=g.xi_pitch_mm, backend="superlu")
    assert {b.factor.backend_ for b in model.bodies.values()} == {"cholmod"}
    assert {b.factor.backend_ for b in ref_model.bodies.values()} == {"superlu"}
    scale = abs(ref_model.m_ee).max()
    assert abs(model.m_ee - ref_model.m_ee).max() <= 1e-9 * scale
    for key in ("max_pressure_mpa", "mesh_stiffness_n_mm_um", "transmission_error_um", "contact_half_width_mm"):
        assert getattr(res, key) == pytest.approx(getattr(ref, key), rel=1e-9)
    assert res.load_share == pytest.approx(ref.load_share, rel=1e-9)
    for name in ("pinion", "gear"):
        assert res.root_stress_mpa[name] == pytest.approx(ref.root_stress_mpa[name], rel=1e-9)
