"""A life from the gear surrogate names the limit of the FE runs it learned from above a contact ratio of 2
(docs/fe_wear.md, "Contact ratios above 2"): the ratio it prints is the stage's own, computed from the path of
contact. At or below 2 there is no such note, nor on a life from the FE flank wear itself (which now cuts the load
curve at every pair change and doubles its positions there) or from the fast model."""
from __future__ import annotations

import math

from lifepredict.calibration.window import OperatingWindow, WearCalibration
from lifepredict.gears.life import StageResult, contact_ratio_note, life_from_stages
from lifepredict.gears.surrogate_doe import GearCase
from lifepredict.gears.wear import simulate_wear

CAL = WearCalibration(kd=1e-8, kd_ci95=(1e-8, 1e-8), window=OperatingWindow((1e-3, 1e6), (1e-6, 1e9)), source="test")


def _case(z1, z2, internal, alpha):
    return GearCase(z1=z1, z2=z2, x1=0.0, x2=0.0, internal=internal, load_group=1e-4, wear_group=0.1, freq_ratio=1.0,
                    nu=0.3, module_mm=1.0, e_mpa=200000.0, kd=1e-8, pressure_angle_deg=alpha)


def _life(case, wear_method, extrapolation="giwm"):
    scene, st = case.scene_and_stage()
    h = simulate_wear(st.geometry, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2, CAL.kd,
                      (st.meshes_per_input_rev1, st.meshes_per_input_rev2), case.allowable_mm)
    return st, life_from_stages(scene, CAL, [StageResult(st, h)], force=True, wear_method=wear_method,
                                extrapolation=extrapolation)


def test_the_note_names_the_stage_s_own_contact_ratio_above_2_and_only_there():
    high = _case(40, 200, True, 15.0)        # internal, fine pressure angle: eps > 2
    st, res = _life(high, "fe", "surrogate")
    g = st.geometry
    eps = (g.xi_end_mm - g.xi_start_mm) / (math.pi * high.module_mm * math.cos(math.radians(15.0)))   # p_b = pi m cos(alpha)
    assert eps > 2.0
    note = contact_ratio_note(st)
    assert note in res.warnings and f"contact ratio {eps:.3f} > 2" in note
    for method in ("giwm", "fe"):             # the fast model splits every zone exactly; the FE now does too
        _, direct = _life(high, method)
        assert not any("contact ratio" in w for w in direct.warnings)
    low_st, low = _life(_case(20, 40, False, 20.0), "fe", "surrogate")
    assert low_st.geometry.contact_ratio < 2.0 and contact_ratio_note(low_st) is None
    assert not any("contact ratio" in w for w in low.warnings)
