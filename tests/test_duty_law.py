"""A campaign's kD(p, v) law in the [[duty]] life (issue 20): every bin's wear rates carry the local
kD(p, v) of that bin's own path, and the rates still add linearly over the time shares.

References: the direct simulation of each bin alone with the law (``predict_life``: its own mesh
passes and cycle jumps, ``gears.wear.simulate_wear``), and the closed-form scaling of a power law
between bins (the band mean pressure q/(2b) goes as sqrt(q) on one geometry and material, the
sliding speed as the input speed, so a bin's local kD is the reference bin's times
(T_i/T_0)^(a/2) (n_i/n_0)^b at EVERY flank point).
"""
from __future__ import annotations

import dataclasses

import pytest

from lifepredict.calibration.campaign import PowerLaw
from lifepredict.gears.duty import duty_summary, predict_duty_life
from lifepredict.gears.geometry import scene_from_dict
from lifepredict.gears.life import predict_life
from lifepredict.report.page import si3n4_calibration
from tests.test_duty import BINS, PAIR, _with_duty

LAW = PowerLaw(k0=1.3e-8, a=-0.4, b=0.5, p0_mpa=400.0, v0_mm_s=300.0)


def _law_cal():
    cal = si3n4_calibration()
    return dataclasses.replace(cal, extra=dict(cal.extra, law="power", kd_law=dataclasses.asdict(LAW)))


@pytest.fixture(scope="module")
def singles():
    cal = _law_cal()
    out = []
    for t, n, _ in BINS:
        d = dict(PAIR, operation=dict(PAIR["operation"], input_torque_n_mm=t, input_speed_rpm=n))
        out.append(predict_life(scene_from_dict(d), cal, force=True))
    return out


def test_duty_life_with_a_law_follows_the_harmonic_rule_of_the_direct_simulations(singles):
    res = predict_duty_life(scene_from_dict(_with_duty(BINS)), _law_cal(), force=True)
    # a power law scales uniformly along the flank from bin to bin (module doc), so the bins still
    # limit at one flank node and the mix's life is 1 / sum(share_i / L_i) of the single-bin lives
    assert len({(r.limiting.gear, r.limiting.flank_position_mm) for r in singles}) == 1
    assert res.limiting.flank_position_mm == singles[0].limiting.flank_position_mm
    expected = 1.0 / sum(s / r.life_hours["p50"] for (_, _, s), r in zip(BINS, singles))
    # 1e-9: the rates do not depend on the worn profile with the law either (its pressure is the
    # nominal band mean), so the cycle jumps and the sum are exact up to round-off
    assert res.life_hours["p50"] == pytest.approx(expected, rel=1e-9)


def test_bin_lives_with_a_law_scale_as_the_power_law_says(singles):
    """L_i,law / L_i,const = C / ((T_i/T_0)^(a/2) (n_i/n_0)^b): the single-bin direct simulations with the
    law against the same without it (C: the geometry's constant, divided out by bin 0)."""
    cal = si3n4_calibration()
    const = [predict_life(scene_from_dict(dict(PAIR, operation=dict(PAIR["operation"], input_torque_n_mm=t,
                                                                    input_speed_rpm=n))), cal, force=True)
             for t, n, _ in BINS]
    ratio = [law.life_revolutions["p50"] / c.life_revolutions["p50"] * cal.kd / LAW.k0
             for law, c in zip(singles, const)]
    t0, n0, _ = BINS[0]
    for (t, n, _), r in zip(BINS, ratio):
        expect = ratio[0] / ((t / t0) ** (LAW.a / 2) * (n / n0) ** LAW.b)
        # 1e-9: two exact cycle-jump lives each (round-off); the law itself is not a constant factor
        assert r == pytest.approx(expect, rel=1e-9)
    assert max(ratio) / min(ratio) > 1.1          # the law moves the bins apart (not a no-op)


def test_duty_summary_bin_lives_carry_the_law(singles):
    s = duty_summary(scene_from_dict(_with_duty(BINS)), _law_cal())
    for row, r, (_, n, _) in zip(s["bins"], singles, BINS):
        # the bin alone at share 1, hours at the calibrated kD (the k0 of the law): the direct
        # simulation's life of that bin at its kD (its history, before the friction-scatter quantiles)
        hours = min(sr.history.life_revolutions for sr in r.stages) / (60.0 * n)
        assert row["life_hours_alone_p50"] == pytest.approx(hours, rel=1e-9)
