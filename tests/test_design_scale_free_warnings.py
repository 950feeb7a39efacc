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


def _deflection_um(torque_n_mm=0.6):
    rb1 = 0.1 * 20 * math.cos(math.radians(20.0)) / 2.0
    load = torque_n_mm / (rb1 * 0.5)
    c = 14e3 * _ec(304e3, 0.24, 304e3, 0.24) / _ec(206e3, 0.3, 206e3, 0.3)
    return 1e3 * load / c, c


def _check_ratio_line(reason, allowable_um, side, bound_load_groups, torque_n_mm=0.6):
    assert "comparable" not in reason and "tens of per cent" not in reason
    deflection_um, c = _deflection_um(torque_n_mm)
    m = re.search(r"allowable wear ([\d.e+-]+) um is ([\d.e+-]+) x the tooth deflection P'/c' = ([\d.]+) um "
                  rf"\(the trained runs: {side} ([\d.e+-]+) x\)", reason)
    assert m, reason
    h, ratio, d, trained = map(float, m.groups())
    assert math.isclose(h, allowable_um, rel_tol=5e-3)
    assert math.isclose(d, deflection_um, rel_tol=5e-3)
    assert math.isclose(ratio, allowable_um / deflection_um, rel_tol=5e-3)
    # the trained bound: N load groups at this stage's c'/Ec, h/delta = N (c'/Ec) m / m
    assert math.isclose(trained, bound_load_groups * c / _ec(304e3, 0.24, 304e3, 0.24), rel_tol=5e-3)


def test_wear_over_deflection_is_computed_not_called_comparable():
    """1 um of allowable wear on this pair at 10 N mm: below the trained 10 load groups (the wear about the
    deflection); the shipped model refuses and says so with the numbers."""
    scene = scene_from_dict(apply_design(PAIR, {"scene.allowable_wear_mm": 0.001, "operation.input_torque_n_mm": 10.0}))
    (reason,) = envelope_reasons(scene, shipped_model())
    _check_ratio_line(reason, 1.0, "at least", 10.0, torque_n_mm=10.0)
    # report's refusal of the surrogate carries the same computed line
    try:
        predict_life_surrogate(scene, None, shipped_model())
    except OutsideEnvelope as exc:
        assert exc.reasons == [reason]
    else:
        raise AssertionError("outside the envelope, predict_life_surrogate must refuse")


def test_above_the_trained_wear_the_ratio_is_computed_too():
    """20 um of allowable wear at 0.05 N mm: above the trained 10^4 load groups."""
    scene = scene_from_dict(apply_design(PAIR, {"scene.allowable_wear_mm": 0.02, "operation.input_torque_n_mm": 0.05}))
    (reason,) = envelope_reasons(scene, shipped_model())
    assert "is above the trained 10000" in reason
    _check_ratio_line(reason, 20.0, "at most", 1e4, torque_n_mm=0.05)


def test_the_old_narrow_model_names_its_bound_as_before():
    """The model shipped until 2026-12-24 (tests/data/gear_surrogate_narrow.skops, >= 1000 load groups)
    refuses the 2 um pair of the issue with the computed line."""
    from pathlib import Path

    from lifepredict.gears.surrogate_model import GearWearSurrogate
    from surrogate.persist import load_estimator

    narrow = load_estimator(Path(__file__).parent / "data" / "gear_surrogate_narrow.skops", GearWearSurrogate)
    (reason,) = envelope_reasons(scene_from_dict(PAIR), narrow)
    _check_ratio_line(reason, 2.0, "at least", 1000.0)


def test_a_design_inside_has_no_ratio_warning():
    scene = scene_from_dict(apply_design(PAIR, {"scene.allowable_wear_mm": 0.006, "operation.input_torque_n_mm": 0.3}))
    assert envelope_reasons(scene, shipped_model()) == []
