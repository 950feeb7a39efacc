"""A gear life whose scene gives a friction coefficient says what friction does there (issue 22 item 1,
friction "where FE shows it matters"): it enters the pairs' normal loads through the torque balance
(theory §8.4.1) and the effective kD (the Sarkar factor). A scene without friction gets no such note;
the note names the scene's own coefficient; the scene's friction reaches the fast model's wear
simulation (the torque balance itself is checked against the FE tooth pair in
tests/test_gear_friction_load.py)."""
from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from lifepredict.calibration.window import OperatingWindow, WearCalibration
from lifepredict.gears.geometry import scene_from_dict
from lifepredict.gears.life import FRICTION_NOTE, predict_life

STEEL_PAIR = Path(__file__).parent / "data" / "spur_steel_m1_z20_40.toml"
CAL = WearCalibration(kd=1e-8, kd_ci95=(1e-8, 1e-8), window=OperatingWindow((1.0, 1e5), (1e-3, 1e6)), source="test")


def _life(friction):
    d = tomllib.loads(STEEL_PAIR.read_text(encoding="utf-8"))
    if friction is not None:
        d["operation"]["friction"] = friction
    return predict_life(scene_from_dict(d), CAL, force=True)


def test_the_friction_note_names_the_coefficient_and_only_with_friction():
    with_mu = _life(0.3)
    assert FRICTION_NOTE.format(mu=0.3) in with_mu.warnings
    assert "operation.friction = 0.3 enters the life twice" in FRICTION_NOTE.format(mu=0.3)
    without = _life(None)
    assert not any("operation.friction" in w for w in without.warnings)
    # the friction reaches the wear simulation: the life is the fast model's at this friction, not the
    # frictionless one (without a friction scatter the effective kD's quantiles are kD's own)
    from lifepredict.gears.wear import simulate_wear

    st = with_mu.stages[0].stage
    assert st.friction == 0.3

    def fast(mu):
        return simulate_wear(st.geometry, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2, CAL.kd,
                             (st.meshes_per_input_rev1, st.meshes_per_input_rev2), with_mu.scene.allowable_wear_mm,
                             friction=mu).life_revolutions

    # the same deterministic simulation as the life's own: equal to round-off
    wet, dry = with_mu.stages[0].history.life_revolutions, without.stages[0].history.life_revolutions
    assert wet == pytest.approx(fast(0.3), rel=1e-12) and dry == pytest.approx(fast(0.0), rel=1e-12)
    assert abs(wet / dry - 1.0) > 0.01
