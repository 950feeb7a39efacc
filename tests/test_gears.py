"""Gear geometry, validation and path-of-contact kinematics against hand calculations."""
import math

import numpy as np
import pytest

from lifepredict.errors import InputError
from lifepredict.gears.contact import hertz_line_arrays, load_sharing, path_of_contact
from lifepredict.gears.geometry import Gear, build_mesh, load_scene, scene_from_dict
from lifepredict.physics.hertz import line_contact
from lifepredict.physics.materials import get_material, effective_modulus_mpa

STEEL = get_material("steel")
SCENE = "lifepredict/data/planetary_si3n4.toml"


def textbook():
    return build_mesh(Gear("pinion", 20, 0.0, STEEL), Gear("gear", 40, 0.0, STEEL), 2.0, 20.0, 10.0)


def test_textbook_pair_against_hand_calculation():
    # m = 2 mm, alpha = 20 deg, z = 20/40, unshifted (Niemann/Winter, any textbook):
    #   r1 = m z1/2 = 20, r2 = 40, a = 60 mm; rb = r cos(alpha): 18.79385, 37.58770 mm
    #   ra = r + m: 22, 42 mm;  p_b = pi m cos(alpha) = 5.90426 mm
    #   g_alpha = sqrt(ra1^2 - rb1^2) + sqrt(ra2^2 - rb2^2) - a sin(alpha)
    #           = 11.43639 + 18.73938 - 20.52121 = 9.65456 mm;  eps_alpha = g/p_b = 1.63518
    #   pitch point radii of curvature rho1 = r1 sin(alpha) = 6.84040, rho2 = 13.68081 mm,
    #   R = rho1 rho2/(rho1 + rho2) = 4.56027 mm
    g = textbook()
    assert g.base_pitch_mm == pytest.approx(5.90426, abs=1e-5)
    assert g.path_length_mm == pytest.approx(9.65456, abs=1e-5)
    assert g.contact_ratio == pytest.approx(1.63518, abs=1e-5)
    assert g.xi_pitch_mm == pytest.approx(6.84040, abs=1e-5)
    assert float(g.rho2_mm(g.xi_pitch_mm)) == pytest.approx(13.68081, abs=1e-5)
    assert float(g.equivalent_radius_mm(g.xi_pitch_mm)) == pytest.approx(4.56027, abs=1e-5)
    assert g.center_distance_mm == pytest.approx(60.0, abs=1e-12)


def test_sliding_zero_at_pitch_and_largest_at_root_and_tip():
    g = textbook()
    cp = path_of_contact(g, 100.0, 50.0, effective_modulus_mpa(STEEL, STEEL), n_points=401)
    vs = np.interp(g.xi_pitch_mm, cp.xi_mm, cp.sliding_mm_s)
    # linear in xi across the pitch point: interpolation error is round-off only
    assert abs(vs) < 1e-9 * np.abs(cp.sliding_mm_s).max()
    # vs = omega1 (1 + u) (xi - xi_P) for an external pair (u = z2/z1 = 2): extremes at the ends
    assert np.argmax(np.abs(cp.sliding_mm_s)) in (0, len(cp.xi_mm) - 1)
    assert cp.sliding_mm_s[0] == pytest.approx(100.0 * 1.5 * (g.xi_start_mm - g.xi_pitch_mm), rel=1e-12)
    assert cp.sliding_mm_s[0] < 0 < cp.sliding_mm_s[-1]


def test_flodin_andersson_sliding_distance_uses_hertz_half_width():
    g = textbook()
    ec = effective_modulus_mpa(STEEL, STEEL)
    cp = path_of_contact(g, 100.0, 50.0, ec, n_points=101)
    j = 7  # double contact zone near the root: each pair carries half the load
    assert cp.pairs_in_contact[j] == 2 and cp.load_n_mm[j] == pytest.approx(25.0)
    hz = line_contact(25.0, cp.equivalent_radius_mm[j], ec)
    assert cp.half_width_mm[j] == pytest.approx(hz.b_mm, rel=1e-12)
    assert cp.p_max_mpa[j] == pytest.approx(hz.p_max_mpa, rel=1e-12)
    s1 = 2 * hz.b_mm * abs(cp.v1_mm_s[j] - cp.v2_mm_s[j]) / cp.v1_mm_s[j]
    assert cp.sliding_per_mesh1_mm[j] == pytest.approx(s1, rel=1e-12)
    b, p = hertz_line_arrays([10.0, 0.0], [2.0, 2.0], ec)
    assert b[0] == pytest.approx(line_contact(10.0, 2.0, ec).b_mm, rel=1e-14) and p[1] == 0.0


def test_load_sharing_matches_a_root_solve():
    from scipy.optimize import brentq

    gaps = np.array([[0.0, 1e-4, np.nan], [0.0, 5e-3, 2e-4]])
    c, load = 2e4, 10.0
    share, delta = load_sharing(gaps, load, c)
    for row, d in zip(gaps, delta):
        g = row[~np.isnan(row)]
        ref = brentq(lambda x: np.sum(c * np.clip(x - g, 0, None)) - load, 0, 1)
        assert d == pytest.approx(ref, rel=1e-10)
    assert share.sum(axis=1) == pytest.approx([load, load], rel=1e-12)
    assert share[1, 1] == 0.0  # clearance 5 um >> deflection 0.5 um: that pair is unloaded


def _planetary(**changes):
    return scene_from_dict(_planetary_dict(**changes))


def _planetary_dict(**changes):
    d = {"scene": {"kind": "planetary", "module_mm": 0.1, "pressure_angle_deg": 20.0, "face_width_mm": 0.5,
                   "allowable_wear_mm": 0.005},
         "operation": {"input_torque_n_mm": 0.5, "input_speed_rpm": 10000.0},
         "planetary": {"planets": 3},
         "gears": {"sun": {"teeth": 18, "profile_shift": 0.0, "material": "si3n4"},
                   "planet": {"teeth": 18, "profile_shift": 0.2, "material": "si3n4"},
                   "ring": {"teeth": 54, "profile_shift": 0.4, "material": "si3n4"}}}
    for path, value in changes.items():
        *keys, last = path.split(".")
        t = d
        for k in keys:
            t = t[k]
        t[last] = value
    return d


def test_planetary_mesh_counts_and_loads():
    s = load_scene(SCENE)
    sp, pr = s.stages
    # Willis, ring fixed: carrier = sun * zs/(zs + zr) = 0.25; sun relative to carrier 0.75 rev/rev
    assert sp.meshes_per_input_rev1 == pytest.approx(3 * 0.75)     # sun tooth meets 3 planets
    assert sp.meshes_per_input_rev2 == pytest.approx(0.75 * 18 / 18)  # planet flank, sun side
    assert pr.meshes_per_input_rev1 == pytest.approx(0.75)          # planet flank, ring side
    assert pr.meshes_per_input_rev2 == pytest.approx(3 * 0.25)      # ring tooth meets 3 planets / carrier rev
    # normal force per planet = T / (N rb_sun) = 0.5 / (3 * 0.9 cos 20) N, per 0.5 mm face width
    assert sp.load_n_mm == pytest.approx(0.5 / (3 * 0.9 * math.cos(math.radians(20))) / 0.5, rel=1e-12)
    assert pr.load_n_mm == sp.load_n_mm
    assert sp.geometry.center_distance_mm == pytest.approx(pr.geometry.center_distance_mm, rel=1e-12)


@pytest.mark.parametrize("changes, word", [
    ({"gears.ring.teeth": 55}, "assembly"),
    ({"planetary.planets": 5}, "planetary.planets"),
    ({"gears.sun.teeth": 12}, "gears.sun.profile_shift"),        # rack undercut: x_min = 1 - 12 sin^2/2 = 0.30
    ({"gears.planet.profile_shift": 0.0, "gears.ring.profile_shift": 0.0}, "interference"),
    ({"gears.ring.profile_shift": 0.3}, "centre distance"),
    ({"scene.module_mm": -1.0}, "scene.module_mm"),
    ({"gears.sun.material": "unobtainium"}, "unknown material"),
    ({"gears.sun.profile_shift": 1.2}, "pointed"),
])
def test_invalid_scenes_name_the_parameter(changes, word):
    with pytest.raises(InputError, match=word):
        _planetary(**changes)


def test_a_misnamed_gear_section_is_named_in_the_refusal():
    """A pair scene with [gears.wheel] for [gears.gear] (and a planetary with [gears.annulus] for the ring):
    the refusal says which sections it needs and which it got."""
    pair = {"scene": {"kind": "pair", "module_mm": 0.1, "pressure_angle_deg": 20.0, "face_width_mm": 0.5,
                      "allowable_wear_mm": 0.005},
            "operation": {"input_torque_n_mm": 0.5, "input_speed_rpm": 10000.0},
            "gears": {"pinion": {"teeth": 20, "material": "steel"}, "wheel": {"teeth": 40, "material": "steel"}}}
    with pytest.raises(InputError, match=r"needs exactly \[gears.pinion\] and \[gears.gear\], got "
                                         r"\[gears.pinion\], \[gears.wheel\]"):
        scene_from_dict(pair)
    d = _planetary_dict()
    d["gears"]["annulus"] = d["gears"].pop("ring")
    with pytest.raises(InputError, match=r"got \[gears.sun\], \[gears.planet\], \[gears.annulus\]"):
        scene_from_dict(d)


def test_contact_ratio_below_one_is_refused():
    from lifepredict.gears.contact import MeshGeometry

    # stub teeth: z = 20, m = 1, tip radius 10.4 mm (addendum 0.4 m): eps_alpha = 0.70
    a = math.radians(20)
    g = MeshGeometry(10 * math.cos(a), 10 * math.cos(a), 10.4, 10.4, 20.0, a, math.pi * math.cos(a), 1.0)
    assert g.contact_ratio == pytest.approx(0.7019, abs=1e-4)
    with pytest.raises(InputError, match="contact ratio"):
        path_of_contact(g, 10.0, 1.0, 1e5)
