"""Inside the envelope, the FE cannot mesh every design (envelope_coverage's ``fe_refused_inside``): the basic
rack's root fillet overlaps the neighbouring tooth. No FE run trained or checked the surrogate there, so its
life says so, with the tooth mesh's own reason; a design the FE meshes gets no such warning."""
from __future__ import annotations

from pathlib import Path

from lifepredict.calibration.window import OperatingWindow, WearCalibration
from lifepredict.gears.fe import tooth_mesh_refusal
from lifepredict.gears.geometry import load_scene
from lifepredict.gears.surrogate_doe import GearCase, fe_validity
from lifepredict.gears.surrogate_life import predict_life_surrogate

CAL = WearCalibration(kd=1e-8, kd_ci95=(1e-8, 1e-8), window=OperatingWindow((1e-3, 1e6), (1e-6, 1e9)), source="test")
PLANETARY = Path(__file__).resolve().parents[1] / "lifepredict" / "data" / "planetary_si3n4.toml"
# from a seeded item-1 Latin hypercube (surrogate_wide.item1_lhs, seed 0): valid, inside the envelope
UNMESHABLE = GearCase(z1=31, z2=36, x1=0.015878545134241584, x2=-0.09372771600969254, internal=False,
                      load_group=0.00029315817174156304, wear_group=0.07001497844576114, freq_ratio=2.0911398706843536,
                      nu=0.25332626656227275, module_mm=1.0, e_mpa=200000.0, kd=1e-08,
                      pressure_angle_deg=24.54267880717854)


def test_the_surrogate_life_names_teeth_the_fe_cannot_mesh():
    scene, stage = UNMESHABLE.scene_and_stage()
    why = tooth_mesh_refusal(scene, stage)
    assert why and "root fillet overlaps the neighbouring tooth" in why
    assert fe_validity(UNMESHABLE) == f"FE tooth mesh: {why}"
    res = predict_life_surrogate(scene, CAL, force=True)
    assert res.surrogate["used"]            # inside the envelope: the surrogate answers
    notes = [w for w in res.warnings if "cannot mesh these teeth" in w]
    assert len(notes) == 1 and why in notes[0] and notes[0].startswith(stage.name)
    planetary = load_scene(PLANETARY)
    assert all(tooth_mesh_refusal(planetary, st) is None for st in planetary.stages)
    ok = predict_life_surrogate(planetary, CAL, force=True)
    assert not any("cannot mesh these teeth" in w for w in ok.warnings)
