"""A gear life whose scene gives a friction coefficient says what friction does and does not do there
(issue 22 item 1, friction "where FE shows it matters"): it enters through the effective kD only (the
Sarkar factor), the tooth-pair mechanics of every wear path are frictionless, and the FE with friction
moved the converged life by up to ~20 % (benchmarks/bench_gear_fe_friction.py; docs/gear_surrogate.md).
A scene without friction gets no such note; the note names the scene's own coefficient."""
from __future__ import annotations

import tomllib
from pathlib import Path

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
    assert "operation.friction = 0.3 enters the life through the effective kD only" in FRICTION_NOTE.format(mu=0.3)
    without = _life(None)
    assert not any("operation.friction" in w for w in without.warnings)
    # the note changes no number: without a friction scatter the effective kD's quantiles are kD's own
    assert with_mu.life_revolutions == without.life_revolutions
