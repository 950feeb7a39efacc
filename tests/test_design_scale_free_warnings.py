"""Every envelope warning that names a physical ratio computes it (issue 22, item 1, last sentence).

A fallback once called a 2 um allowable wear "comparable with the tooth deflection" where the
deflection was ~0.08 um (25x smaller). The message now states the allowable wear, the deflection
P'/c' and their ratio. Reference, independent of the code: the deflection by hand, P' = T / (rb1 b)
(the normal load per face width of a spur pair, rb1 = m z1 cos(alpha) / 2) over the ISO 6336
single-pair stiffness c' = 14 N/(mm um) scaled by the combined modulus (docs/gears.md), with Ec of
eq. 3.1 for Si3N4 (304 GPa, 0.24) and the ISO steel (206 GPa, 0.3). The numbers are compared as
printed (3 significant digits): 0.5 % relative, half a unit of the last printed digit and more.
"""
from __future__ import annotations

import math
import re

from lifepredict.design.spec import apply_design
from lifepredict.gears.geometry import scene_from_dict
from lifepredict.gears.surrogate_life import OutsideEnvelope, envelope_reasons, predict_life_surrogate, shipped_model

PAIR = {"scene": {"kind": "pair", "module_mm": 0.1, "pressure_angle_deg": 20.0, "face_width_mm": 0.5,
                  "allowable_wear_mm": 0.002},
        "operation": {"input_torque_n_mm": 0.6, "input_speed_rpm": 20000.0, "hours_per_day": 8.0},
        "gears": {"pinion": {"teeth": 20, "profile_shift": 0.1, "material": "si3n4"},
                  "gear": {"teeth": 40, "profile_shift": 0.0, "material": "si3n4"}}}


def _ec(e1, nu1, e2, nu2):
    return 1.0 / ((1 - nu1**2) / e1 + (1 - nu2**2) / e2)


def test_wear_over_deflection_is_computed_not_called_comparable():
    scene = scene_from_dict(PAIR)
    (reason,) = envelope_reasons(scene, shipped_model())
    assert "comparable" not in reason and "tens of per cent" not in reason
    rb1 = 0.1 * 20 * math.cos(math.radians(20.0)) / 2.0
    load = 0.6 / (rb1 * 0.5)
    c = 14e3 * _ec(304e3, 0.24, 304e3, 0.24) / _ec(206e3, 0.3, 206e3, 0.3)
    deflection_um = 1e3 * load / c
    m = re.search(r"allowable wear ([\d.]+) um is ([\d.]+) x the tooth deflection P'/c' = ([\d.]+) um "
                  r"\(the trained runs: at least ([\d.]+) x\)", reason)
    assert m, reason
    h, ratio, d, trained = map(float, m.groups())
    assert h == 2.0
    assert math.isclose(d, deflection_um, rel_tol=5e-3)
    assert math.isclose(ratio, 2.0 / deflection_um, rel_tol=5e-3)
    # the trained bound: 1000 load groups at this stage's c'/Ec, h/delta = 1000 (c'/Ec) m / m
    assert math.isclose(trained, 1000.0 * c / _ec(304e3, 0.24, 304e3, 0.24), rel_tol=5e-3)
    # report's refusal of the surrogate carries the same computed line
    try:
        predict_life_surrogate(scene, None, shipped_model())
    except OutsideEnvelope as exc:
        assert exc.reasons == [reason]
    else:
        raise AssertionError("outside the envelope, predict_life_surrogate must refuse")


def test_a_design_inside_has_no_ratio_warning():
    scene = scene_from_dict(apply_design(PAIR, {"scene.allowable_wear_mm": 0.006, "operation.input_torque_n_mm": 0.3}))
    assert envelope_reasons(scene, shipped_model()) == []
