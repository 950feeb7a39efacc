"""``report --gear-model`` and ``design --gear-model``: a gear surrogate of the user's own (what
``surrogate build-gear`` writes) instead of the shipped one.

Reference: a wide model built here on Winkler runs (the FE run of each point replaced by the real Winkler
simulation, as tests/test_gear_surrogate_wide.py does). The Winkler path's life is exactly H / r0 (its
rates do not change with wear), so that model's correction is 0 and its life must be the direct Winkler
simulation's, which ``report --direct`` gives: 1e-6 relative (the direct run reaches the allowable wear
by cycle jumps to the jump controller's tolerance on a linear history, i.e. to round-off; the margin is
for the report's rounding of nothing but its float sums). The scene, a 25 deg pair, is inside both the
shipped model's envelope and this one's (the wide space, 14.5-25 deg): without the flag the report names
the shipped file, with it the user's, and its life is the Winkler one.
"""
from __future__ import annotations

import json
import tomllib
from pathlib import Path

import pytest

import lifepredict.gears.surrogate_doe as doe
from lifepredict.cli import main
from lifepredict.design.spec import to_toml

ROOT = Path(__file__).resolve().parents[1]
STEEL_PAIR = ROOT / "tests" / "data" / "spur_steel_m1_z20_40.toml"
#: a bare kD with a window wide enough for every flank point (no material of a calibration to match)
CAL = ["--kd", "1e-8", "--window", "1:100000,0.001:1000000", "--force"]


@pytest.fixture
def wide_model(tmp_path, monkeypatch, capsys):
    real = doe._run
    monkeypatch.setattr(doe, "_run", lambda method, scene, st, case, tol: real("winkler", scene, st, case, tol))
    model = tmp_path / "m" / "mine.skops"
    rc = main(["surrogate", "build-gear", "--work", str(tmp_path / "w"), "--model", str(model), "--space", "wide",
               "--adaptive", "--fe-cases", "5", "--fe-seeds", "3", "--holdout-cases", "1", "--holdout-seeds", "4",
               "--batch", "2", "--budget", "7", "--pool", "12", "--json"])
    assert rc == 0
    capsys.readouterr()
    return model


def _scene_at_25_deg(tmp_path) -> Path:
    d = tomllib.loads(STEEL_PAIR.read_text(encoding="utf-8"))
    d["scene"]["pressure_angle_deg"] = 25.0
    p = tmp_path / "pair25.toml"
    p.write_text(to_toml(d), encoding="utf-8")
    return p


def _report(argv, capsys):
    rc = main(["report", *argv, "--json"])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    return json.loads(cap.out)


def test_report_and_design_run_on_the_users_model(tmp_path, capsys, wide_model):
    scene = _scene_at_25_deg(tmp_path)
    # without the flag: the shipped (wide) model, whose envelope takes a 25 deg pair (14.5-25 deg)
    shipped = _report([str(scene), *CAL, "--out", str(tmp_path / "a")], capsys)
    assert shipped["surrogate"]["used"] is True and shipped["surrogate"]["model"] == "lifepredict/data/gear_surrogate.skops"
    mine = _report([str(scene), *CAL, "--gear-model", str(wide_model), "--out", str(tmp_path / "b")], capsys)
    assert mine["surrogate"]["used"] is True and mine["surrogate"]["model"] == str(wide_model)
    assert "seeded adaptive design" in mine["surrogate"]["trained_on"]
    assert mine["method"]["extrapolation"] == "surrogate"
    direct = _report([str(scene), *CAL, "--direct", "--out", str(tmp_path / "c")], capsys)
    for q in ("p10", "p50", "p90"):
        assert mine["life_cycles"][q] == pytest.approx(direct["life_cycles"][q], rel=1e-6)
    # design on the same model: its best row is what report --gear-model gives on best_design.toml
    rc = main(["design", str(scene), "--vary", "scene.face_width_mm=8:12:2", "--gear-model", str(wide_model),
               *CAL[:4], "--target-hours", "1", "--verify", "0", "--out", str(tmp_path / "d"), "--json"])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    d = json.loads(cap.out)
    assert d["method"]["model"] == "surrogate" and d["best"]["method"] == "surrogate"
    best = _report([str(tmp_path / "d" / "best_design.toml"), *CAL, "--gear-model", str(wide_model),
                    "--out", str(tmp_path / "e")], capsys)
    assert d["best"]["life_cycles"]["p10"] == pytest.approx(best["life_cycles"]["p10"], rel=1e-9)


def test_a_missing_model_or_one_with_direct_is_refused(tmp_path, capsys):
    rc = main(["report", str(STEEL_PAIR), *CAL, "--gear-model", str(tmp_path / "none.skops"), "--out",
               str(tmp_path / "r")])
    assert rc == 2 and "no such file" in capsys.readouterr().err
    rc = main(["report", str(STEEL_PAIR), *CAL, "--gear-model", str(tmp_path / "none.skops"), "--direct", "--out",
               str(tmp_path / "r2")])
    assert rc == 2 and "--gear-model" in capsys.readouterr().err
    rc = main(["design", str(STEEL_PAIR), "--vary", "scene.face_width_mm=8:12:2", *CAL[:4], "--gear-model",
               str(tmp_path / "none.skops"), "--out", str(tmp_path / "d")])
    assert rc == 2 and "no such file" in capsys.readouterr().err and not (tmp_path / "d" / "design.json").exists()
