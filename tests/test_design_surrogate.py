"""lifepredict design on the gear wear surrogate (``--method surrogate``, the default).

Reference: what ``report`` runs on each design, computed independently per design at run time:
``gears.surrogate_life.predict_life_surrogate`` (its own unworn mesh pass per stage) inside the
envelope, the direct simulation outside. The design model makes one mesh pass per geometry and
scales it (rates ~ q, Hertz p_max ~ sqrt(q Ec), sliding ~ speed: exact in the Winkler pass,
so agreement to float round-off is expected; 1e-9 is the brief's tolerance, far above the
~1e-15 of a few scaled multiplications and far below any modelling difference). No surrogate
number is hard-coded: the shipped model may be rebuilt.
"""
from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import pandas as pd
import pytest

from lifepredict.cli import main
from lifepredict.design.model import Design
from lifepredict.design.scaled_model import ScaledLifeModel
from lifepredict.design.spec import apply_design, content_hash
from lifepredict.design.surrogate_model import SurrogateLifeModel
from lifepredict.design.sweep import calibration_from_options, read_base
from lifepredict.gears.geometry import scene_from_dict
from lifepredict.gears.surrogate_life import envelope_reasons, predict_life_surrogate, shipped_model
from lifepredict.report.page import shipped_scene_path

GEAR = shipped_scene_path()
KD, KD_CI, WINDOW = 1.35e-8, "1.2e-8:1.5e-8", "1:2000,100:1000"
CAL_FLAGS = ["--kd", str(KD), "--kd-ci", KD_CI, "--window", WINDOW]
RTOL = 1e-9
LIFE_KEYS = tuple(f"life_{u}_{q}" for u in ("cycles", "hours") for q in ("p10", "p50", "p90"))

# a micro Si3N4 spur pair inside the surrogate's envelope (load group P'/(Ec m) ~ 2e-5,
# allowable wear over load group ~ 2500 > the trained 1000; checked in the test, not assumed)
PAIR = apply_design(tomllib.loads((Path(__file__).parent / "data" / "micro_si3n4_pair_20_40.toml")
                                 .read_text(encoding="utf-8")), {"operation.input_torque_n_mm": 0.15})


@pytest.fixture(scope="module")
def cal():
    return calibration_from_options(None, KD, WINDOW, KD_CI)


@pytest.fixture(scope="module")
def model():
    return shipped_model()


def _designs(base, points):
    out = []
    for p in points:
        s = apply_design(base, p)
        out.append(Design(p, s, content_hash(s)))
    return out


def _assert_report_equal(row, design, cal, model, quantile="p10"):
    """The row against predict_life_surrogate on the design's scene (what report computes)."""
    scene = scene_from_dict(design.scene)
    res = predict_life_surrogate(scene, cal, model, force=True)
    assert row.method == "surrogate" and row.valid and row.surrogate_outside == ""
    for q in ("p10", "p50", "p90"):
        assert getattr(row, f"life_cycles_{q}") == pytest.approx(res.life_revolutions[q], rel=RTOL)
        assert getattr(row, f"life_hours_{q}") == pytest.approx(res.life_hours[q], rel=RTOL)
    lim = res.limiting
    assert (row.limiting_stage, row.limiting_gear, row.limiting_flank, row.limiting_position) == \
        (lim.stage, lim.gear, lim.flank, lim.position)
    assert row.limiting_radius_mm == pytest.approx(lim.flank_position_mm, rel=RTOL)
    w = res.window
    assert row.in_window == w.limiting_point_inside
    assert row.window_share == pytest.approx(w.share_inside, rel=RTOL)
    assert row.limiting_p_initial_mpa == pytest.approx(w.limiting_point.pressure_mpa[0], rel=RTOL)
    assert row.limiting_velocity_mm_s == pytest.approx(w.limiting_point.velocity_mm_s[0], rel=RTOL)
    # the band at the quantile: the limiting stage's model band at kD, through the kD quantile of that life
    lo, hi = res.surrogate["life_band_cycles_at_kd"]
    kq = res.kd_quantiles[{"p10": "p90", "p50": "p50", "p90": "p10"}[quantile]]
    assert row.life_cycles_band_lo == pytest.approx(lo * cal.kd / kq, rel=RTOL)
    assert row.life_cycles_band_hi == pytest.approx(hi * cal.kd / kq, rel=RTOL)
    if quantile == "p10":   # report's own figure
        assert row.life_cycles_band_lo == pytest.approx(res.surrogate["life_band_cycles"]["p10_lo"], rel=RTOL)
    if quantile == "p90":
        assert row.life_cycles_band_hi == pytest.approx(res.surrogate["life_band_cycles"]["p90_hi"], rel=RTOL)
    return res


def test_planetary_variants_share_one_pass_and_equal_report(cal, model):
    """Torque, face width, material, speed, allowable wear and friction scatter at one geometry, a
    second module, and an invalid design: one mesh pass per geometry, each valid row equal to
    predict_life_surrogate on its own scene."""
    base = read_base(GEAR)
    points = [{}, {"operation.input_torque_n_mm": 0.6, "scene.face_width_mm": 0.4},
              {"operation.input_torque_n_mm": 0.3, "scene.face_width_mm": 0.7},
              {"material": "zro2", "operation.input_speed_rpm": 16000.0},
              {"scene.allowable_wear_mm": 0.008, "operation.friction_std": 0.1},
              {"scene.module_mm": 0.12}, {"scene.module_mm": 0.12, "operation.input_torque_n_mm": 0.9},
              {"gears.sun.profile_shift": -0.15}]
    designs = _designs(base, points)
    m = SurrogateLifeModel(cal, model=model)
    rows = m.predict(designs)
    assert not rows[-1].valid and "undercut" in rows[-1].reason and rows[-1].method == "surrogate"
    # the second module is the same tooth geometry: one mesh pass serves both (geometry_cache)
    assert m.stats_["surrogate_geometries"] == 1 and m.stats_["inside_envelope"] == 7
    for row, d in zip(rows[:-1], designs[:-1]):
        assert envelope_reasons(scene_from_dict(d.scene), model) == []
        _assert_report_equal(row, d, cal, model)
    # the lives are the surrogate's, not the Winkler model's scaled lives (else this test proves little)
    scaled = ScaledLifeModel(cal).predict(designs[:3])
    assert max(abs(r.life_cycles_p10 / s.life_cycles_p10 - 1) for r, s in zip(rows, scaled)) > 1e-6


def test_pair_variants_equal_report_and_band_at_p90(cal, model):
    """An external spur pair: torque, teeth (new geometries) and material variants; the band at the
    P90 quantile is report's p90_hi."""
    points = [{}, {"operation.input_torque_n_mm": 0.25}, {"gears.pinion.teeth": 22},
              {"gears.pinion.teeth": 22, "material": "zro2", "scene.face_width_mm": 0.4},
              {"operation.input_speed_rpm": 5000.0, "scene.allowable_wear_mm": 0.008}]
    designs = _designs(PAIR, points)
    m = SurrogateLifeModel(cal, model=model, quantile="p90")
    rows = m.predict(designs)
    assert m.stats_["surrogate_geometries"] == 2 and m.stats_["outside_envelope"] == 0
    for row, d in zip(rows, designs):
        assert envelope_reasons(scene_from_dict(d.scene), model) == []
        _assert_report_equal(row, d, cal, model, quantile="p90")
    # the mesh passes in two joblib processes (shipped model loaded there): the same rows
    assert SurrogateLifeModel(cal, n_jobs=2, quantile="p90").predict(designs) == rows


def test_outside_the_envelope_falls_back_to_the_scaled_model_and_says_why(cal, model, tmp_path):
    """A 28 deg pressure angle (trained 14.5-25) and an allowable wear of 0.22 m (trained up to 0.2 m) lie
    outside the trained box: the scaled (Winkler) model's row, marked, with the envelope's reasons; inside
    designs of the same sweep stay on the surrogate."""
    base = read_base(GEAR)
    designs = _designs(base, [{"scene.pressure_angle_deg": 28.0}, {"scene.allowable_wear_mm": 0.022}, {}])
    rows = SurrogateLifeModel(cal, model=model, cache_dir=tmp_path).predict(designs)
    scaled = ScaledLifeModel(cal, cache_dir=tmp_path).predict(designs[:2])
    for row, ref, d, what in zip(rows, scaled, designs, ("pressure_angle_deg = 28", "wear_group")):
        assert row.method.startswith("scaled") and what in row.surrogate_outside
        assert row.surrogate_outside == "; ".join(envelope_reasons(scene_from_dict(d.scene), model))
        for k in LIFE_KEYS + ("window_share", "limiting_p_final_mpa"):
            assert getattr(row, k) == getattr(ref, k), k
        assert row.life_cycles_band_lo is None
    assert rows[2].method == "surrogate"


def _run(argv, capsys):
    code = main(argv + ["--json"])
    cap = capsys.readouterr()
    assert code == 0, cap.err
    return json.loads(cap.out)


def test_recommended_life_is_reports_life_on_best_design(tmp_path, capsys, cal, model):
    """The default design run recommends a design whose life is what ``report best_design.toml`` gives
    (JSON, 1e-9), and --verify checks against report's path."""
    out = tmp_path / "d"
    # P'/b up to 1.5 x the shipped example's: inside the envelope (asserted below)
    p = _run(["design", str(GEAR), "--vary", "scene.face_width_mm=0.4:0.7:3",
              "--vary", "operation.input_torque_n_mm=0.4:0.6:3", "--target-hours", "0.4", "--verify", "2",
              *CAL_FLAGS, "--out", str(out)], capsys)
    assert p["method"]["model"] == "surrogate" and p["method"]["inside_envelope"] == 9
    b = p["best"]
    assert b["method"] == "surrogate" and b["surrogate_outside"] == ""
    rep = _run(["report", str(out / "best_design.toml"), *CAL_FLAGS, "--out", str(tmp_path / "r")], capsys)
    assert rep["surrogate"]["used"] is True
    for q in ("p10", "p50", "p90"):
        assert b["life_cycles"][q] == pytest.approx(rep["life_cycles"][q], rel=RTOL)
        assert b["life_hours"][q] == pytest.approx(rep["life_hours"][q], rel=RTOL)
    assert (b["limiting"]["gear"], b["limiting"]["flank"], b["limiting"]["position"]) == \
        (rep["limiting"]["gear"], rep["limiting"]["flank"], rep["limiting"]["position"])
    assert b["in_window"] == rep["window"]["limiting_point_inside"]
    assert b["life_cycles_band"]["lo"] == pytest.approx(rep["surrogate"]["life_band_cycles"]["p10_lo"], rel=RTOL)
    # --verify: one step up the fidelity chain (design.verify): the surrogate sweep against the direct
    # simulation of report --direct, an independent model (its difference is the models', not 0)
    v = p["verification"]
    # the K best FEASIBLE designs: at most the feasible count (a torque axis is a requirement axis: only the
    # designs at the required torque are feasible)
    assert v["k"] == min(2, p["feasible"]) >= 1 and v["reference_model"] == "direct" and v["window_verdicts_agree"]
    assert all(r["reference"] == "direct" and r["independent"] for r in v["rows"])
    assert v["rows"][0]["index"] == b["index"]
    rep_d = _run(["report", str(out / "best_design.toml"), *CAL_FLAGS, "--direct", "--out", str(tmp_path / "rd")],
                 capsys)
    assert v["rows"][0]["life_reference_cycles"] == pytest.approx(rep_d["life_cycles"]["p10"], rel=RTOL)
    # sensitivity on the surrogate: the +-2 % face-width neighbours' lives as report computes them
    sens = {e["key"]: e for e in p["sensitivity"]}["scene.face_width_mm"]
    x0 = b["scene.face_width_mm"]
    base = read_base(out / "best_design.toml")
    lives = []
    for x in (0.98 * x0, 1.02 * x0):
        s = scene_from_dict(apply_design(base, {"scene.face_width_mm": x}))
        lives.append(predict_life_surrogate(s, cal, model, force=True).life_revolutions["p10"])
    d_ref = (math.log(lives[1]) - math.log(lives[0])) / (math.log(1.02 * x0) - math.log(0.98 * x0))
    # lives to 1e-9 over a log step of 0.04: the derivative to ~5e-8
    assert sens["dlnlife_dlnkey"] == pytest.approx(d_ref, rel=1e-7) and sens["note"] == ""
    # torque capacity on the surrogate: report's life at (face width, T_max) is the target
    tc = p["torque_capacity"]
    assert tc["key"] == "scene.face_width_mm" and all(tc["converged"])
    for x, t in zip(tc["values"], tc["max_torque_n_mm"]):
        s = scene_from_dict(apply_design(base, {"scene.face_width_mm": x, "operation.input_torque_n_mm": t}))
        assert predict_life_surrogate(s, cal, model, force=True).life_hours["p10"] == pytest.approx(0.4, rel=1e-8)
    df = pd.read_csv(out / "designs.csv")
    assert {"life_cycles_band_lo", "life_cycles_band_hi", "surrogate_outside"} <= set(df.columns)
    assert (df["life_cycles_band_lo"] < df["life_cycles_p10"]).all()
    assert (df["life_cycles_p10"] < df["life_cycles_band_hi"]).all()
    html = (out / "design.html").read_text(encoding="utf-8")
    assert "gear surrogate band" in html and "Verification (direct simulation" in html


def test_outside_design_is_verified_against_the_direct_simulation_like_report(tmp_path, capsys, cal):
    """All designs outside the envelope (allowable wear 0.22 m): the scaled model's life, which is
    what report (falling back to the direct simulation) gives on best_design.toml."""
    out = tmp_path / "d"
    p = _run(["design", str(GEAR), "--vary", "scene.allowable_wear_mm=0.022:0.022:1",
              "--vary", "scene.face_width_mm=0.4:0.6:2", "--verify", "1", *CAL_FLAGS, "--out", str(out)], capsys)
    b = p["best"]
    assert b["method"] == "scaled" and "wear_group" in b["surrogate_outside"]
    assert p["method"]["outside_envelope"] == 2 and any("envelope" in w for w in p["warnings"])
    v = p["verification"]["rows"][0]
    # outside the envelope the sweep's row is the scaled model, which reproduces the direct simulation
    # exactly: the verification says it is no independent check
    assert v["reference"] == "direct" and abs(v["life_error"]) < RTOL and v["independent"] is False
    rep = _run(["report", str(out / "best_design.toml"), *CAL_FLAGS, "--out", str(tmp_path / "r")], capsys)
    assert rep["surrogate"]["used"] is False
    for q in ("p10", "p50", "p90"):
        assert b["life_cycles"][q] == pytest.approx(rep["life_cycles"][q], rel=RTOL)
    assert math.isclose(b["limiting"]["radius_mm"], rep["limiting"]["flank_position_mm"], rel_tol=RTOL)
