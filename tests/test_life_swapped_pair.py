"""The limiting flank point of a pair is found on whichever gear wears deepest, gear 2 included.

Independent reference: the same pair driven from the other gear. Swapping the roles of the
20- and 50-tooth gears (torque x 50/20 and speed x 20/50 on the new input, so the tooth forces
and the sliding speeds are the same) is the same physical mesh, so the deepest-worn point must be
the same point of the same 20-tooth flank, now gear 2 of the scene, with the same life in hours
and the life in input revolutions scaled by 20/50.
"""
import pytest

from lifepredict.calibration.window import OperatingWindow, WearCalibration
from lifepredict.gears.geometry import load_scene
from lifepredict.gears.life import predict_life

WIDE = OperatingWindow((1e-3, 1e5), (1e-3, 1e5))
CAL = WearCalibration(13.5e-9, (12e-9, 15e-9), WIDE)
SCENE = """[scene]
kind = "pair"
module_mm = 0.1
pressure_angle_deg = 20.0
face_width_mm = 0.5
allowable_wear_mm = 0.005
[operation]
input_torque_n_mm = {torque}
input_speed_rpm = {speed}
[gears.pinion]
teeth = {z1}
profile_shift = {x1}
material = "si3n4"
[gears.gear]
teeth = {z2}
profile_shift = {x2}
material = "si3n4"
"""
# The two runs share the flank grids and see the same rate fields, so they take the same cycle
# jumps; only the traverse is parametrised by the other gear's roll angle and the arithmetic is
# done in another order. Measured 1e-13; 1e-6 leaves room for the order of summation on another
# BLAS build and still fails on any change of the physics (the life moves by >= 1 % per jump).
RTOL = 1e-6


@pytest.fixture(scope="module")
def lives(tmp_path_factory):
    d = tmp_path_factory.mktemp("swap")
    small_drives = d / "small_drives.toml"
    large_drives = d / "large_drives.toml"
    small_drives.write_text(SCENE.format(torque=0.5, speed=10000.0, z1=20, x1=0.2, z2=50, x2=0.1))
    large_drives.write_text(SCENE.format(torque=0.5 * 50 / 20, speed=10000.0 * 20 / 50,
                                         z1=50, x1=0.1, z2=20, x2=0.2))
    return predict_life(load_scene(str(small_drives)), CAL), predict_life(load_scene(str(large_drives)), CAL)


def test_the_limiting_point_is_found_on_gear_2(lives):
    a, b = lives
    assert a.limiting.gear == "pinion" and b.limiting.gear == "gear"
    assert b.limiting.flank_position_mm == pytest.approx(a.limiting.flank_position_mm, rel=RTOL)
    assert b.limiting.pitch_radius_mm == pytest.approx(a.limiting.pitch_radius_mm, rel=RTOL)
    assert b.limiting.position == a.limiting.position


def test_the_swapped_pair_has_the_same_life(lives):
    a, b = lives
    assert b.life_hours["p50"] == pytest.approx(a.life_hours["p50"], rel=RTOL)
    assert b.life_revolutions["p50"] == pytest.approx(a.life_revolutions["p50"] * 20 / 50, rel=RTOL)
