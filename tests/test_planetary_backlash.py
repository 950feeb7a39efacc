"""The output (carrier) backlash increase of a planetary stage from its two meshes' backlash increases
(``gears.precision.carrier_backlash``; issue 23: backlash at the target, a planetary's at its output).

References, independent of the closed form (Delta th_c = (j_sp + j_pr) / (rb_sun + rb_ring)):
* a linear programme of the rigid-body constraints themselves, built from each stage's own mesh
  geometry (its two base radii; external mesh: the gap variable rb1 th1 + rb2 th2 is constant under
  conjugate motion, internal: rb1 th1 - rb2 th2): the extreme carrier angles with the sun held and the
  ring fixed (carrier frame: both turn by -th_c), the planet's rotation free;
* the stage ratio of the scene's own kinematics (``geometry``: Willis, the carrier's share of the sun
  speed): the sun's play with the carrier held is the carrier's play times the ratio. A sign error in
  either mesh's constraint breaks this (the carrier play would be (j_sp + j_pr) / (rb_ring - rb_sun));
* the textbook form for an unshifted stage: half of the two meshes' transverse backlash at the pitch
  circle, (j_sp / cos alpha + j_pr / cos alpha) / 2, at the planet centres.
Tolerance: 1e-9 relative; the LP's vertices are the same few divisions (HiGHS's feasibility
tolerance 1e-7 on constraints of size ~1e-3 mm is ~1e-10 mm, 1e-7 of the plays tested).
"""
import math

import numpy as np
import pytest

from lifepredict.design.spec import apply_design
from lifepredict.design.sweep import read_base
from lifepredict.gears import precision
from lifepredict.gears.geometry import scene_from_dict
from lifepredict.report.page import shipped_scene_path

RTOL = 1e-9
J = {"sun-planet": 1.7, "planet-ring": 0.6}     # normal backlash increases [um], unequal on purpose


def _shipped():
    return scene_from_dict(read_base(shipped_scene_path()), "test")


def _play_lp(scene, j_um: dict, held: str) -> float:
    """Extreme angles of the free member by linear programming: held = "sun" -> the carrier's play,
    held = "carrier" -> the sun's. Variables (th_sun, th_planet, th_ring) in the carrier frame."""
    from scipy.optimize import linprog

    sp = next(st for st in scene.stages if st.name == "sun-planet").geometry
    pr = next(st for st in scene.stages if st.name == "planet-ring").geometry
    assert not sp.internal and pr.internal
    # gap variables: external sun-planet rb_s th_s + rb_p th_p, internal planet-ring rb_p th_p - rb_r th_r
    rows = np.array([[sp.rb1_mm, sp.rb2_mm, 0.0], [0.0, pr.rb1_mm, -pr.rb2_mm]])
    b_hi = 1e-3 * np.array([j_um["sun-planet"], j_um["planet-ring"]])
    a_ub, b_ub = np.vstack([rows, -rows]), np.concatenate([b_hi, np.zeros(2)])
    if held == "sun":        # inertial sun and ring at rest: th_s = th_r = -th_c; free: th_c, th_p
        m = np.array([[-1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]])   # (th_s, th_p, th_r) = m @ (th_c, th_p)
    else:                    # carrier held: the carrier frame is the inertial one, ring fixed; free: th_s, th_p
        m = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
    a = a_ub @ m
    ext = []
    for sign in (1.0, -1.0):
        r = linprog([-sign, 0.0], A_ub=a, b_ub=b_ub, bounds=[(None, None)] * 2, method="highs")
        assert r.status == 0, r.message
        ext.append(r.x[0])
    return ext[0] - ext[1]


def test_carrier_play_equals_the_rigid_body_linear_programme():
    scene = _shipped()
    c = precision.carrier_backlash(scene, J)
    theta = _play_lp(scene, J, "sun")
    assert math.radians(c["carrier_angle_arcmin"] / 60.0) == pytest.approx(theta, rel=RTOL)
    assert c["carrier_circumferential_um"] == pytest.approx(1e3 * scene.stages[0].geometry.center_distance_mm
                                                             * theta, rel=RTOL)
    assert math.radians(c["input_angle_arcmin"] / 60.0) == pytest.approx(_play_lp(scene, J, "carrier"), rel=RTOL)


def test_input_play_is_the_output_play_through_the_stages_ratio():
    """Ratio from the scene's kinematics (the sun-planet mesh turns at omega_in (1 - carrier share))."""
    scene = _shipped()
    sp = scene.stages[0]
    carrier_share = 1.0 - sp.omega1_rad_s / (scene.input_speed_rpm * 2.0 * math.pi / 60.0)
    c = precision.carrier_backlash(scene, J)
    assert c["input_angle_arcmin"] / c["carrier_angle_arcmin"] == pytest.approx(1.0 / carrier_share, rel=RTOL)
    z = {k: g.teeth for k, g in scene.gears.items()}
    assert 1.0 / carrier_share == pytest.approx(1.0 + z["ring"] / z["sun"], rel=RTOL)


def test_unshifted_stage_moves_half_of_each_meshs_transverse_play():
    d = apply_design(read_base(shipped_scene_path()), {
        "gears.sun.teeth": 21, "gears.planet.teeth": 21, "gears.ring.teeth": 63, "gears.sun.profile_shift": 0.0,
        "gears.planet.profile_shift": 0.0, "gears.ring.profile_shift": 0.0})
    scene = scene_from_dict(d, "test")
    c = precision.carrier_backlash(scene, J)
    cos_a = math.cos(math.radians(scene.pressure_angle_deg))
    assert c["carrier_circumferential_um"] == pytest.approx(0.5 * (J["sun-planet"] + J["planet-ring"]) / cos_a,
                                                            rel=RTOL)


def test_report_state_carries_the_carrier_backlash_of_the_worn_meshes():
    """On the shipped stage's worn flanks: the carrier play of the state's own per-mesh increases, growing
    with the hours; a pair has none."""
    from lifepredict.calibration.window import WearCalibration
    from lifepredict.gears.life import predict_life
    from lifepredict.report.page import shipped_calibration_path

    scene = _shipped()
    res = predict_life(scene, WearCalibration.load(shipped_calibration_path()), force=True)
    life_h = res.life_hours["p50"]
    angles = []
    for h in (0.0, 0.3 * life_h, 0.8 * life_h):
        s = precision.state_at(res, h)
        c = s["carrier_backlash"]
        assert c["from_meshes_um"] == {k: s["backlash_increase_by_mesh_um"][k] for k in ("sun-planet", "planet-ring")}
        j = sum(c["from_meshes_um"].values())
        assert c["carrier_angle_arcmin"] == pytest.approx(
            math.degrees(1e-3 * j / (scene.stages[0].geometry.rb1_mm + scene.stages[1].geometry.rb2_mm)) * 60,
            rel=RTOL)
        angles.append(c["carrier_angle_arcmin"])
    assert angles[0] == pytest.approx(0.0, abs=1e-12) and angles[0] < angles[1] < angles[2]
    pair = apply_design(read_base(shipped_scene_path()), {})
    pair = {"scene": {**pair["scene"], "kind": "pair"}, "operation": pair["operation"],
            "gears": {"pinion": {"teeth": 20, "profile_shift": 0.1, "material": "si3n4"},
                      "gear": {"teeth": 40, "profile_shift": 0.0, "material": "si3n4"}}}
    assert precision.carrier_backlash(scene_from_dict(pair, "test"), J) is None
