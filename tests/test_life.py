"""Life: scaling with kD and torque from independent runs, quantiles, window refusal, shipped calibration."""
import dataclasses
import json
import math

import numpy as np
import pytest

from lifepredict.errors import OutOfWindowError
from lifepredict.gears.wear import simulate_wear
from lifepredict.gears.geometry import load_scene
from lifepredict.gears.life import kd_quantiles, predict_life
from lifepredict.calibration.window import OperatingWindow, WearCalibration

SCENE = "lifepredict/data/planetary_si3n4.toml"
WIDE = OperatingWindow((1e-3, 1e5), (1e-3, 1e5))


def _life(st, kd, load=None, tol=0.05):
    h = simulate_wear(st.geometry, st.omega1_rad_s, load or st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2, kd,
                      (st.meshes_per_input_rev1, st.meshes_per_input_rev2), 0.005, tol=tol)
    return h.life_revolutions


def test_life_scales_as_one_over_kd_and_one_over_torque():
    st = load_scene(SCENE).stages[0]
    base = _life(st, 13.5e-9)
    # independent runs: wear 5 um >> tooth deflection 0.02 um, so h = H(kD N P') to the
    # resolution of the life interpolation (>= 20 jumps): 1 %
    assert _life(st, 27e-9) == pytest.approx(base / 2, rel=0.01)
    assert _life(st, 13.5e-9, load=2 * st.load_n_mm) == pytest.approx(base / 2, rel=0.01)


def test_cycle_jump_converged():
    st = load_scene(SCENE).stages[1]
    assert _life(st, 13.5e-9, tol=0.05) == pytest.approx(_life(st, 13.5e-9, tol=0.0125), rel=0.01)


def test_kd_quantiles_match_lognormal_and_order():
    q = kd_quantiles(1e-8, (0.8e-8, 1.25e-8))
    sigma = math.log(1.25 / 0.8) / (2 * 1.959964)
    # closed form without friction scatter (z_0.9 to 7 digits here: 4e-7 sigma relative); the
    # reference checks against scipy and a Monte Carlo are tests/test_kd_quantiles.py
    assert q["p10"] == pytest.approx(1e-8 * math.exp(-1.281552 * sigma), rel=1e-7)
    assert q["p90"] == pytest.approx(1e-8 * math.exp(1.281552 * sigma), rel=1e-7)
    assert q["p10"] <= q["p50"] <= q["p90"]
    # friction scatter widens the band (Sarkar factor)
    qf = kd_quantiles(1e-8, (0.8e-8, 1.25e-8), friction=0.5, friction_std=0.1)
    assert qf["p90"] / qf["p10"] > q["p90"] / q["p10"]


def test_life_quantiles_ordered_and_hours():
    scene = load_scene(SCENE)
    cal = WearCalibration(13.5e-9, (12e-9, 15e-9), WIDE)
    res = predict_life(scene, cal)
    lc, lh = res.life_revolutions, res.life_hours
    assert lc["p10"] <= lc["p50"] <= lc["p90"]
    assert lh["p50"] == pytest.approx(lc["p50"] / (scene.input_speed_rpm * 60), rel=1e-12)
    assert res.limiting.gear in ("sun", "planet", "ring")
    assert res.window.share_inside == 1.0 and res.window.limiting_point_inside


def test_window_refuses_and_force_marks():
    scene = load_scene(SCENE.replace(".toml", "_10000rpm.toml"))   # the documented refusal example
    cal = WearCalibration.load("lifepredict/data/si3n4_calibration.json")
    with pytest.raises(OutOfWindowError, match="outside"):
        predict_life(scene, cal)
    res = predict_life(scene, cal, force=True)
    assert res.forced and any(w.startswith("EXTRAPOLATED") for w in res.warnings)
    assert not res.window.limiting_point_inside and 0 < res.window.share_inside < 1


def test_shipped_calibration_is_the_documented_derivation():
    from lifepredict.physics.giwm import kauzlarich_williams
    from lifepredict.physics.hertz import sphere_on_flat
    from lifepredict.report.page import si3n4_calibration

    shipped = json.load(open("lifepredict/data/si3n4_calibration.json"))
    fresh = si3n4_calibration()          # lifepredict fit lifepredict/data/si3n4_campaign.toml, rebuilt
    assert np.allclose(shipped["window"]["pressure_mpa"], fresh.window.pressure_mpa, rtol=1e-9)
    assert shipped["kd_ci95"] == pytest.approx(list(fresh.kd_ci95), rel=1e-9)
    # independent references: Hertz p_max at 400 mN, the campaign's highest load (eq. 3.2), and the
    # Kauzlarich-Williams closed form hw = sqrt(FN kD s/(pi RP)) for 200 mN, 500 m (eq. 3.14): at
    # a = 0.19 mm the elastic part is negligible, so the GIWM mean pressure FN/(pi (2 RP hw - hw^2)) agrees to 1 %
    ec = 304000 / (2 * (1 - 0.24**2))
    assert shipped["window"]["pressure_mpa"][1] == pytest.approx(sphere_on_flat(0.4, 0.794, ec).p_max_mpa, rel=1e-9)
    hw = float(kauzlarich_williams(0.2, 0.794, 13.5e-9, np.array([500e3]))[-1])
    p_kw = 0.2 / (math.pi * (2 * 0.794 * hw - hw * hw))
    assert shipped["window"]["pressure_mpa"][0] == pytest.approx(p_kw, rel=0.01)
    assert shipped["window"]["velocity_mm_s"] == [200.0, 800.0]
    assert shipped["kd_ci95"][0] < shipped["kd"] < shipped["kd_ci95"][1]



def test_flank_side_of_internal_gear_is_reversed():
    # Ring (internal) teeth point inwards: its root circle is the LARGEST circle of the ring, so a
    # flank point outside the pitch circle lies towards the root, one inside towards the tip.
    from lifepredict.gears.life import flank_side

    ring = load_scene(lifepredict_data("planetary_si3n4.toml")).stages[1].gear2
    assert ring.internal
    r_pitch = 0.5 * 0.1 * ring.teeth          # module 0.1 mm in the shipped scene
    assert flank_side(r_pitch * 1.01, r_pitch, internal=True) == "root side of the pitch point"
    assert flank_side(r_pitch * 0.99, r_pitch, internal=True) == "tip side of the pitch point"
    assert flank_side(r_pitch * 1.01, r_pitch, internal=False) == "tip side of the pitch point"


def lifepredict_data(name):
    from importlib import resources

    return str(resources.files("lifepredict").joinpath("data", name))
