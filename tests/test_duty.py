"""Duty cycles (issue 23 item 2): [[duty]] bins, Archard wear summed over them, reversing drives.

The reference of the accumulation is the single-bin life of ``predict_life`` (the cycle-jumping
Winkler simulation, ``gears.wear.simulate_wear``: its own mesh passes and jumps), not the duty
module's rates: a mix of bins that limit at one flank point must give L = 1 / sum(share_i / L_i).
"""
from __future__ import annotations

import copy

import pytest

from lifepredict.errors import InputError
from lifepredict.gears.duty import duty_bins, predict_duty_life
from lifepredict.gears.geometry import scene_from_dict
from lifepredict.gears.life import predict_life
from lifepredict.report.page import si3n4_calibration

PAIR = {"scene": {"kind": "pair", "module_mm": 0.1, "pressure_angle_deg": 20.0, "face_width_mm": 0.5,
                  "allowable_wear_mm": 0.005},
        "operation": {"input_torque_n_mm": 0.5, "input_speed_rpm": 10000.0, "friction": 0.5, "friction_std": 0.05},
        "gears": {"pinion": {"teeth": 20, "material": "si3n4"}, "gear": {"teeth": 40, "material": "si3n4"}}}
BINS = [(0.5, 10000.0, 0.3), (0.3, 8000.0, 0.2), (0.7, 12000.0, 0.1), (0.4, 5000.0, 0.25), (0.6, 9000.0, 0.15)]


def _with_duty(bins, directions=None):
    d = copy.deepcopy(PAIR)
    d["duty"] = [{"input_torque_n_mm": t, "input_speed_rpm": n, "time_share": s,
                  **({"direction": directions[i]} if directions else {})} for i, (t, n, s) in enumerate(bins)]
    return d


def _single(torque, rpm):
    d = copy.deepcopy(PAIR)
    d["operation"].update(input_torque_n_mm=torque, input_speed_rpm=rpm)
    return predict_life(scene_from_dict(d), si3n4_calibration(), force=True)


@pytest.fixture(scope="module")
def singles():
    return [_single(t, n) for t, n, _ in BINS]


def test_five_bins_with_a_common_limiting_point_follow_the_harmonic_rule(singles):
    cal = si3n4_calibration()
    res = predict_duty_life(scene_from_dict(_with_duty(BINS)), cal, force=True)
    # the five bins limit at the same flank node (the premise of the rule)
    assert len({(r.limiting.gear, r.limiting.flank_position_mm) for r in singles}) == 1
    assert (res.limiting.gear, res.limiting.flank_position_mm) == (singles[0].limiting.gear,
                                                                   singles[0].limiting.flank_position_mm)
    expected = 1.0 / sum(s / r.life_hours["p50"] for (_, _, s), r in zip(BINS, singles))
    # 1e-9: the fast model's wear rates do not depend on the worn profile (gears.duty doc), so both
    # the single-bin cycle jumping and the sum are exact up to round-off of ~50 float operations
    assert res.life_hours["p50"] == pytest.approx(expected, rel=1e-9)
    # cycles: input revolutions at the time-weighted mean speed
    rpm = sum(n * s for _, n, s in BINS)
    assert res.life_revolutions["p50"] == pytest.approx(expected * 60 * rpm, rel=1e-9)


def test_a_reversing_bin_wears_the_other_flank_side(singles):
    cal = si3n4_calibration()
    one = singles[0]
    # half forward, half reverse at the same load: each flank side sees half the wear -> twice the life
    half = predict_duty_life(scene_from_dict(_with_duty([BINS[0][:2] + (0.5,), BINS[0][:2] + (0.5,)],
                                                         ["forward", "reverse"])), cal, force=True)
    assert half.life_hours["p50"] == pytest.approx(2 * one.life_hours["p50"], rel=1e-9)
    # mostly reverse: the coast flank limits, at 1/0.7 of the single-bin life
    rev = predict_duty_life(scene_from_dict(_with_duty([BINS[0][:2] + (0.3,), BINS[0][:2] + (0.7,)],
                                                        ["forward", "reverse"])), cal, force=True)
    assert rev.limiting.flank == one.limiting.flank + " (reverse flank)"
    assert rev.limiting.stage == "pinion-gear (reverse)"
    assert rev.life_hours["p50"] == pytest.approx(one.life_hours["p50"] / 0.7, rel=1e-9)


def test_without_duty_operation_is_the_one_bin():
    sc = scene_from_dict(copy.deepcopy(PAIR))
    (b,) = duty_bins(sc)
    assert (b.input_torque_n_mm, b.input_speed_rpm, b.time_share, b.direction) == (0.5, 10000.0, 1.0, "forward")


@pytest.mark.parametrize("bins, words", [
    ([(0.5, 1e4, 0.5), (0.3, 8e3, 0.4)], "sum to 0.9, must sum to 1"),
    ([(0.5, 1e4, 1.2)], "time_share must be > 0 and <= 1, got 1.2"),
    ([(-0.5, 1e4, 1.0)], "input_torque_n_mm must be > 0"),
])
def test_bad_duty_bins_are_one_line_input_errors(bins, words):
    with pytest.raises(InputError) as e:
        scene_from_dict(_with_duty(bins))
    assert words in str(e.value) and "\n" not in str(e.value)


def test_a_bad_direction_names_the_choices():
    with pytest.raises(InputError, match="direction must be one of forward, reverse"):
        scene_from_dict(_with_duty([(0.5, 1e4, 1.0)], ["backwards"]))


def test_a_reversed_planetary_swaps_the_planet_flanks():
    """Planetary: the planet's two loaded flanks swap meshes in reverse; the sun and ring wear their coast
    flanks. Symmetric teeth: an all-reverse duty has the forward life, on the sun's reverse flank."""
    import tomllib

    from lifepredict.gears.duty import reverse_flank_names
    from lifepredict.report.page import shipped_scene_path

    d = tomllib.loads(shipped_scene_path().read_text(encoding="utf-8"))
    op = d["operation"]
    cal = si3n4_calibration()
    fwd = predict_duty_life(scene_from_dict(d), cal, force=True)
    d["duty"] = [{"input_torque_n_mm": op["input_torque_n_mm"], "input_speed_rpm": op["input_speed_rpm"],
                  "time_share": 1.0, "direction": "reverse"}]
    sc = scene_from_dict(d)
    names = reverse_flank_names(sc)
    assert names["planet (sun side)"] == "planet (ring side)" and names["sun"] == "sun (reverse flank)"
    rev = predict_duty_life(sc, cal, force=True)
    # the same wear on mirrored flanks: the same life to round-off
    assert rev.life_hours["p50"] == pytest.approx(fwd.life_hours["p50"], rel=1e-12)
    assert rev.limiting.flank == names[fwd.limiting.flank]


def test_per_bin_on_the_gear_surrogate():
    """A duty on the gear surrogate: one bin equal to [operation] gives the surrogate's own life; two bins
    that limit on one stage give 1 / sum(share_i / L_i) of the surrogate's single-bin lives."""
    import tomllib

    from lifepredict.gears.surrogate_life import predict_life_surrogate, shipped_model
    from lifepredict.report.page import shipped_scene_path

    model = shipped_model()
    d = tomllib.loads(shipped_scene_path().read_text(encoding="utf-8"))
    cal = si3n4_calibration()
    bins = [(0.5, 10000.0, 0.7), (0.4, 8000.0, 0.3)]
    singles = []
    for t, n, _ in bins:
        dd = copy.deepcopy(d)
        dd["operation"].update(input_torque_n_mm=t, input_speed_rpm=n)
        singles.append(predict_life_surrogate(scene_from_dict(dd), cal, model, force=True))
    one = copy.deepcopy(d)
    one["duty"] = [{"input_torque_n_mm": 0.5, "input_speed_rpm": 10000.0, "time_share": 1.0}]
    res1 = predict_duty_life(scene_from_dict(one), cal, force=True, surrogate=model)
    assert res1.extrapolation == "surrogate" and res1.surrogate["used"] is True
    # the factor makes the bin's fast-model stage life the surrogate's: equal to round-off (a ratio and
    # a product of the same numbers)
    assert res1.life_hours["p50"] == pytest.approx(singles[0].life_hours["p50"], rel=1e-9)
    two = copy.deepcopy(d)
    two["duty"] = [{"input_torque_n_mm": t, "input_speed_rpm": n, "time_share": s} for t, n, s in bins]
    res2 = predict_duty_life(scene_from_dict(two), cal, force=True, surrogate=model)
    assert {s.limiting.stage for s in singles} == {res2.limiting.stage}
    expected = 1.0 / sum(s / r.life_hours["p50"] for (_, _, s), r in zip(bins, singles))
    # the bins' corrected rate profiles are the fast model's shapes: they peak at one node (same limiting
    # point), so the harmonic rule is exact to round-off
    assert res2.life_hours["p50"] == pytest.approx(expected, rel=1e-9)


def test_per_bin_factors_of_the_fast_model_itself_are_one(singles):
    """The per-bin machinery (gear surrogate, FE) with the fast model's own single-bin lives as the model:
    every factor is 1 (the cycle-jumping life equals the rate-based life) and the duty life is unchanged.
    (The FE per bin, ``report --fe`` on a duty scene, runs minutes per bin: not run here.)"""
    from lifepredict.gears.duty import bin_factors, duty_passes

    cal = si3n4_calibration()
    sc = scene_from_dict(_with_duty(BINS))
    passes = duty_passes(sc, cal.kd)
    factors, _ = bin_factors(sc, passes, lambda s: predict_life(s, cal, force=True))
    # 1e-9: the Winkler path's wear rates are profile-independent, its life is the rate-based one to round-off
    assert all(f == pytest.approx(1.0, rel=1e-9) for f in factors.values())
