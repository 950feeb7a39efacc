"""Requirements apart from design variables (issue 23 item 1): a torque or speed --vary is a capacity
curve, never the objective nor the recommendation; [requirements] gives the target and limits."""
from __future__ import annotations

import json

import pandas as pd
import pytest

from lifepredict.cli import main
from lifepredict.design.sweep import Target, calibration_from_options, run_design
from lifepredict.errors import InputError
from lifepredict.report.page import shipped_scene_path

GEAR = shipped_scene_path()
KD, KD_CI, WINDOW = 1.35e-8, "1.2e-8:1.5e-8", "1:2000,100:1000"
BASE_TORQUE = 0.5     # the shipped scene's [operation] input torque


@pytest.fixture(scope="module")
def cal():
    return calibration_from_options(None, KD, WINDOW, KD_CI)


def test_a_torque_vary_never_becomes_the_recommendation(tmp_path, cal):
    # lower torques live longer and smaller stages would meet the target there: they must not be picked
    p = run_design(GEAR, ["scene.face_width_mm=0.3:0.7:3", "operation.input_torque_n_mm=0.1:0.3:3"], cal, tmp_path,
                   Target(hours=0.3), "p10", verify_k=0, method="scaled")
    df = pd.read_csv(tmp_path / "designs.csv")
    # the requirement's torque was put on the grid, and the recommendation sits there
    assert sorted(df["operation.input_torque_n_mm"].unique()) == [0.1, 0.2, 0.3, BASE_TORQUE]
    assert p["best"]["operation.input_torque_n_mm"] == BASE_TORQUE
    assert not df.loc[df["operation.input_torque_n_mm"] != BASE_TORQUE, "feasible"].any()
    # designs at the low torques meet the target with the same stage and a longer life: the old tie-break
    # (smaller stage, then longer life) would have recommended the lowest torque
    low = df[(df["operation.input_torque_n_mm"] < BASE_TORQUE) & df["meets_target"] & df["in_window"]]
    # (a smaller face at a lower torque can carry the same load per face width: the same life to
    # round-off, hence >= with 1e-12; at least one such design is strictly smaller)
    same = low[low["volume_mm3"] <= p["best"]["volume_mm3"] * (1 + 1e-12)]
    assert not same.empty and (same["life_cycles_p10"] >= p["best"]["life_cycles"]["p10"] * (1 - 1e-12)).all()
    assert (same["volume_mm3"] < p["best"]["volume_mm3"] * (1 - 1e-12)).any()
    # the recommended design is the smallest at the requirement that meets the target
    at = df[(df["operation.input_torque_n_mm"] == BASE_TORQUE) & df["in_window"] & df["meets_target"]]
    assert p["best"]["volume_mm3"] == at["volume_mm3"].min()
    roles = {v["key"]: v["role"] for v in p["varied"]}
    assert roles["operation.input_torque_n_mm"].startswith("requirement")


def test_torque_is_refused_as_objective(tmp_path, cal):
    with pytest.raises(InputError, match="torque and speed are requirements"):
        run_design(GEAR, ["scene.face_width_mm=0.3:0.7:3"], cal, tmp_path, Target(hours=0.3),
                   objective="-operation.input_torque_n_mm", verify_k=0, method="scaled")


def test_torque_with_lhs_is_refused(tmp_path, cal):
    with pytest.raises(InputError, match="a load or speed is a requirement"):
        run_design(GEAR, ["operation.input_torque_n_mm=0.1:0.3"], cal, tmp_path, Target(hours=0.3), samples=4,
                   verify_k=0, method="scaled")


def test_requirements_section_sets_target_and_volume_limit(tmp_path, capsys):
    text = GEAR.read_text(encoding="utf-8").replace("hours_per_day = 8.0\n", "")
    req = "\n[requirements]\nlife_hours = 0.3\nquantile = \"p50\"\nhours_per_day = 8.0\nmax_volume_mm3 = 1e-9\n"
    gear = tmp_path / "req.toml"
    gear.write_text(text + req, encoding="utf-8")
    code = main(["design", str(gear), "--vary", "scene.face_width_mm=0.3:0.7:3", "--kd", str(KD), "--kd-ci", KD_CI,
                 "--window", WINDOW, "--verify", "0", "--method", "scaled", "--out", str(tmp_path / "o"), "--json"])
    assert code == 0
    d = json.loads(capsys.readouterr().out)
    # the target and quantile come from [requirements]; no stage is below 1e-9 mm^3: nothing feasible
    assert d["target"]["hours"] == 0.3 and d["quantile"] == "p50"
    assert d["feasible"] == 0 and d["best"] is None
    df = pd.read_csv(tmp_path / "o" / "designs.csv")
    assert (df["meets_target"] & df["in_window"]).any()


def test_precision_limits_pick_the_smallest_design_that_meets_them(tmp_path, cal):
    """max_backlash_increase_um: the smallest feasible stages wear most (narrow face), so a tight backlash
    limit moves the recommendation to a wider face; the limit is met by the worn state at the target."""
    from lifepredict.design.requirements import precision_at_target
    from lifepredict.design.sweep import read_base
    from lifepredict.design.spec import apply_design

    base_text = GEAR.read_text(encoding="utf-8")
    free = run_design(GEAR, ["scene.face_width_mm=0.4:0.8:3"], cal, tmp_path / "free", Target(hours=0.3),
                      verify_k=0, method="scaled")
    w0 = free["best"]["scene.face_width_mm"]
    base = read_base(GEAR)
    p0 = precision_at_target(apply_design(base, {"scene.face_width_mm": w0}), cal, 0.3, "p10")
    # a limit just below the free recommendation's backlash increase at the target
    limit = 0.99 * p0["backlash_increase_um"]
    gear = tmp_path / "limited.toml"
    gear.write_text(base_text + f"\n[requirements]\nmax_backlash_increase_um = {limit!r}\n", encoding="utf-8")
    lim = run_design(gear, ["scene.face_width_mm=0.4:0.8:3"], cal, tmp_path / "lim", Target(hours=0.3),
                     verify_k=0, method="scaled")
    b = lim["best"]
    assert b["scene.face_width_mm"] > w0
    rec = b["precision_at_target"]
    assert rec["checked"][0]["meets_limits"] is False and rec["checked"][-1]["meets_limits"] is True
    assert rec["checked"][-1]["backlash_increase_um"] <= limit


def test_design_on_a_duty_scene_runs_the_duty(tmp_path, cal):
    """A [[duty]] base scene: the direct design model takes every bin (its life is report --direct's on the
    same design), the scaled / surrogate models and an [operation] torque axis are refused."""
    from lifepredict.report.page import run_report

    duty = ("\n[[duty]]\ninput_torque_n_mm = 0.5\ninput_speed_rpm = 10000.0\ntime_share = 0.8\n"
            "[[duty]]\ninput_torque_n_mm = 0.3\ninput_speed_rpm = 6000.0\ntime_share = 0.2\ndirection = \"reverse\"\n")
    gear = tmp_path / "duty.toml"
    gear.write_text(GEAR.read_text(encoding="utf-8") + duty, encoding="utf-8")
    with pytest.raises(InputError, match="needs --method direct"):
        run_design(gear, ["scene.face_width_mm=0.5:0.6:2"], cal, tmp_path / "x", Target(hours=0.3), verify_k=0)
    with pytest.raises(InputError, match="bins set the loads"):
        run_design(gear, ["operation.input_torque_n_mm=0.3:0.6:2"], cal, tmp_path / "y", Target(hours=0.3),
                   verify_k=0, method="direct")
    p = run_design(gear, ["scene.face_width_mm=0.5:0.6:2"], cal, tmp_path / "d", Target(hours=0.3), verify_k=0,
                   method="direct")
    rep = run_report(tmp_path / "d" / "best_design.toml", cal, tmp_path / "r", surrogate=False)
    assert "duty" in rep
    for q in ("p10", "p50", "p90"):
        # the same duty simulation twice (design's direct model and report --direct): round-off
        assert p["best"]["life_hours"][q] == pytest.approx(rep["life_hours"][q], rel=1e-9)
