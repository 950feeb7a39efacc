"""Wear's effect on precision (issue 23 item 3): backlash and transmission error at H hours,
``report --target-hours`` / ``--at-hours``."""
from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from lifepredict.cli import main
from lifepredict.gears import precision as pr
from lifepredict.gears.fe import tooth_contact
from lifepredict.gears.geometry import scene_from_dict
from lifepredict.gears.life import predict_life
from lifepredict.report.page import si3n4_calibration

PAIR = {"scene": {"kind": "pair", "module_mm": 0.1, "pressure_angle_deg": 20.0, "face_width_mm": 0.5,
                  "allowable_wear_mm": 0.005},
        "operation": {"input_torque_n_mm": 0.5, "input_speed_rpm": 10000.0, "friction": 0.5, "friction_std": 0.05},
        "gears": {"pinion": {"teeth": 20, "material": "si3n4"}, "gear": {"teeth": 40, "material": "si3n4"}}}


@pytest.fixture(scope="module")
def life():
    return predict_life(scene_from_dict(copy.deepcopy(PAIR)), si3n4_calibration(), force=True)


@pytest.fixture(scope="module")
def fe(life):
    return pr.ToothFETransmission(life.scene, life.stages[0].stage, n_positions=4)


def test_transmission_error_at_zero_hours_is_the_unworn_tooth_fe(life, fe):
    sr = life.stages[0]
    z = np.zeros(len(sr.history.grids[0].s_mm))
    te = fe.te_mm(sr.history.grids, z, z)
    for xi, t in zip(fe.positions, te):
        _, res, _, _ = tooth_contact(life.scene, sr.stage.name, position_mm=float(xi), mesh_size=0.15, zone=4.0)
        # the same FE model and load solved twice (exact active-set LCP): equal to round-off of the solve
        assert 1e3 * t == pytest.approx(res.transmission_error_um, rel=1e-9)
    s0 = pr.state_at(life, 0.0, model=pr.MODEL_FE, fe_models={sr.stage.name: fe})
    assert s0["transmission_error_um"] == pytest.approx(1e3 * te.max(), rel=1e-12)
    assert s0["backlash_increase_um"] == 0.0 and s0["max_wear_um"] == 0.0


def test_backlash_and_transmission_error_grow_monotonically_with_hours(life):
    c = pr.precision_curves(life, 1.2 * life.life_hours["p50"], n=13)
    for key in ("max_wear_um", "backlash_increase_um", "transmission_error_um"):
        assert np.all(np.diff(c[key]) > 0), key
    # at the P50 life the deepest wear is the allowable 5 um (the history's own end point)
    at_life = pr.state_at(life, life.life_hours["p50"])
    assert at_life["max_wear_um"] == pytest.approx(5.0, rel=1e-9)
    # unloaded play never exceeds the sum of the deepest wear of both flanks
    assert at_life["backlash_increase_um"] <= 2 * at_life["max_wear_um"]


def test_fast_model_transmission_error_within_10_percent_of_tooth_fe_at_a_worn_state(life, fe):
    sr = life.stages[0]
    h1, h2, _ = pr.profiles_at(sr.history, 0.5 * sr.history.life_revolutions)
    fast = pr.stage_state(sr, h1, h2)
    fem = pr.stage_state(sr, h1, h2, pr.MODEL_FE, fe)
    # the target. The two models share the worn clearance along the line of action and differ
    # in the elastic part (ISO 6336 c' scaled by Ec against the FE's bending, rim and Hertz compliance)
    # and in where the worn contact settles; at half the life the clearance (~2.5 um) dominates.
    assert fast.transmission_error_um == pytest.approx(fem.transmission_error_um, rel=0.10)


def _write_pair(path):
    lines = []
    for sec in ("scene", "operation"):
        lines.append(f"[{sec}]")
        lines += [f"{k} = {json.dumps(v)}" for k, v in PAIR[sec].items()]
    for g, d in PAIR["gears"].items():
        lines.append(f"[gears.{g}]")
        lines += [f"{k} = {json.dumps(v)}" for k, v in d.items()]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return str(path)


def test_report_target_pass_fail_and_state_at_hours(tmp_path, capsys, life):
    gear = _write_pair(tmp_path / "pair.toml")
    args = ["report", gear, "--kd", "13.5e-9", "--kd-ci", "12e-9:15e-9", "--window", "1:3000,10:2000", "--direct",
            "--json"]
    lh = life.life_hours
    code = main(args + ["--out", str(tmp_path / "a"), "--target-hours", f"{0.9 * lh['p50']}", "--at-hours", "0.2"])
    assert code == 0
    d = json.loads(capsys.readouterr().out)
    t = d["target"]
    assert set(t) >= {"hours", "pass", "margin_p10", "margin_p50"}
    assert t["margin_p50"] == pytest.approx(d["life_hours"]["p50"] / t["hours"], rel=1e-12)
    assert t["margin_p10"] == pytest.approx(d["life_hours"]["p10"] / t["hours"], rel=1e-12)
    assert t["pass"] is (d["life_hours"]["p10"] >= t["hours"])
    a = d["at_hours"]
    assert a["hours"] == 0.2 and a["model"] == pr.MODEL_FAST and not a["beyond_life"]
    assert 0 < a["p50"]["max_wear_um"] < a["p10"]["max_wear_um"]   # P10: the higher kD wears more
    assert a["p50"]["stages"][0]["profiles"][0]["wear_um"]
    assert len(a["curves"]["hours"]) == len(a["curves"]["transmission_error_um"])
    html = (tmp_path / "a" / "report.html").read_text(encoding="utf-8")
    assert "State after" in html and "precision_vs_hours" in html and "Target" in html
    # the page with the new blocks passes the headless browser check (skipped without Chromium)
    _browser_check(tmp_path / "a" / "report.html", tmp_path)
    # a target above the P10 life fails
    main(args + ["--out", str(tmp_path / "b"), "--target-hours", f"{1.5 * lh['p90']}"])
    d = json.loads(capsys.readouterr().out)
    assert d["target"]["pass"] is False and d["target"]["margin_p50"] < 1 and "at_hours" not in d


def test_bad_hours_are_one_line_errors(tmp_path, capsys):
    gear = _write_pair(tmp_path / "pair.toml")
    code = main(["report", gear, "--kd", "13.5e-9", "--window", "1:3000,10:2000", "--target-hours", "-1",
                 "--out", str(tmp_path / "x")])
    err = capsys.readouterr().err
    assert code == 2 and "--target-hours" in err and err.count("\n") == 1


def _browser_check(page, tmp):
    from tests.test_report_browser import chromium, render

    try:
        chromium()
    except pytest.skip.Exception:
        return
    probe, log = render(page, tmp)
    assert probe["images"] == 6 and probe["broken"] == 0 and probe["fetched"] == 0 and probe["errors"] == 0
    assert not [line for line in log.splitlines() if "Uncaught" in line or ":CONSOLE" in line]
