"""Materials and environment travel with kD (issue 20, item 3).

A calibration records its pin and disc materials and environment (``fit`` writes them, the
shipped Si3N4 one has them); ``report``, ``design`` and ``surrogate predict`` refuse a
calibration measured on another material pair (exit 2, one line naming both pairs) unless
``--allow-material-mismatch``, which marks the result; a calibration recording no materials
warns once and is used; ``design`` without a calibration is refused as ``report`` is.
"""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from lifepredict.calibration.materials import check_pair, same_material
from lifepredict.calibration.window import WearCalibration
from lifepredict.errors import InputError
from lifepredict.physics.materials import get_material
from lifepredict.schema import check_calibration

from test_corpus_malformed import run_in_process

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "lifepredict" / "data"
SHIPPED = DATA / "si3n4_calibration.json"
SCENE = DATA / "planetary_si3n4.toml"
PAIR = "si3n4/si3n4"


def _zro2_scene(tmp_path, scene=None) -> str:
    p = tmp_path / "zro2.toml"
    p.write_text((scene or SCENE).read_text(encoding="utf-8").replace('material = "si3n4"', 'material = "zro2"'),
                 encoding="utf-8")
    return str(p)


def _calibration(tmp_path, name="cal.json", drop=(), **changes) -> str:
    """The shipped calibration with a window wide enough for the example, keys dropped / changed."""
    d = json.loads(SHIPPED.read_text(encoding="utf-8"))
    d["window"] = {"pressure_mpa": [0.1, 5000.0], "velocity_mm_s": [1.0, 5000.0]}
    for k in drop:
        d.pop(k)
    d.update(changes)
    p = tmp_path / name
    p.write_text(json.dumps(d), encoding="utf-8")
    return str(p)


def _refused_one_line(code, stderr, tb, command, gears="zro2/zro2"):
    assert code == 2 and not tb, stderr + tb
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert lines[0].startswith(f"lifepredict {command}: error: the calibration was measured on {PAIR}")
    assert gears in lines[0] and "--allow-material-mismatch" in lines[0]


# ------------------------------------------------------------------ the shipped calibration and fit
def test_shipped_calibration_records_its_materials():
    cal = WearCalibration.load(SHIPPED)
    assert (cal.extra["pin_material"], cal.extra["disc_material"]) == ("si3n4", "si3n4")
    assert cal.extra["environment"] == "unknown"


def _wear_csv(tmp_path) -> str:
    p = tmp_path / "t.csv"
    p.write_text("distance_mm,wear_mm\n0,0\n1000,0.001\n2000,0.0016\n3000,0.002\n4000,0.0023\n", encoding="utf-8")
    return str(p)


def test_fit_writes_the_materials_and_the_environment(tmp_path):
    out = tmp_path / "fit.json"
    code, err, tb = run_in_process(["fit", _wear_csv(tmp_path), "--load", "0.2", "--radius", "0.794",
                                    "--pin-material", "zro2", "--disc-E", "200000", "--disc-nu", "0.3",
                                    "--velocity", "400", "--environment", "air, 23 C, 50 % RH", "--out", str(out),
                                    "--json"])
    assert code == 0 and not tb, err + tb
    d = json.loads(out.read_text(encoding="utf-8"))
    assert d["pin_material"] == "zro2" and d["disc_material"] == {"e_mpa": 200000.0, "nu": 0.3}
    assert d["environment"] == "air, 23 C, 50 % RH"
    WearCalibration.load(out)   # reads back


def test_flat_pin_fit_without_materials_records_them_unknown(tmp_path):
    out = tmp_path / "fit.json"
    code, err, tb = run_in_process(["fit", _wear_csv(tmp_path), "--load", "0.2", "--flat-pin-area", "0.5",
                                    "--velocity", "400", "--out", str(out), "--json"])
    assert code == 0 and not tb, err + tb
    d = json.loads(out.read_text(encoding="utf-8"))
    assert d["pin_material"] is None and d["disc_material"] is None and d["environment"] == "unknown"


def test_fit_refuses_a_multiline_environment(tmp_path):
    code, err, tb = run_in_process(["fit", _wear_csv(tmp_path), "--load", "0.2", "--flat-pin-area", "0.5",
                                    "--velocity", "400", "--environment", "air\nwet"])
    assert code == 2 and "--environment" in err and len(err.strip().splitlines()) == 1


# ------------------------------------------------------------------ schema
@pytest.mark.parametrize("key,value,words", [
    ("pin_material", 5, "pin_material"),
    ("pin_material", [304000, 0.24], "pin_material"),
    ("disc_material", {"e_mpa": -1.0, "nu": 0.2}, "e_mpa"),
    ("disc_material", {"e_mpa": 3e5}, "nu"),
    ("disc_material", {"e_mpa": 3e5, "nu": 0.7}, "nu"),
    ("pin_material", {"e_mpa": 3e5, "nu": 0.2, "colour": "grey"}, "colour"),
    ("pin_material", "unobtainium", "unknown material"),
    ("environment", 23, "environment"),
])
def test_schema_rejects_a_malformed_materials_block(key, value, words, tmp_path):
    """Through the loader (the schema checks types; the loader, a layer up, the library names)."""
    from lifepredict.calibration.window import WearCalibration

    d = json.loads(SHIPPED.read_text(encoding="utf-8"))
    d[key] = value
    p = tmp_path / "x.json"
    p.write_text(json.dumps(d), encoding="utf-8")
    with pytest.raises(InputError) as exc:
        WearCalibration.load(p)
    assert words in str(exc.value) and "x.json" in str(exc.value)


def test_schema_accepts_tables_and_nulls():
    d = json.loads(SHIPPED.read_text(encoding="utf-8"))
    d.update(pin_material={"e_mpa": 304000.0, "nu": 0.24}, disc_material=None, environment=None)
    check_calibration(d, "x")


# ------------------------------------------------------------------ the rule
def test_a_pair_matches_by_name_or_by_e_and_nu_in_any_order():
    si, zr = get_material("si3n4"), get_material("zro2")
    assert same_material("si3n4", si) and same_material({"e_mpa": si.e_mpa, "nu": si.nu}, si)
    assert not same_material("zro2", si) and not same_material({"e_mpa": si.e_mpa, "nu": 0.3}, si)
    cal = WearCalibration.load(SHIPPED)
    cal.extra.update(pin_material="zro2", disc_material={"e_mpa": si.e_mpa, "nu": si.nu})
    assert check_pair(cal, [(si, zr)], allow=False) == ([], False)     # the set, not the order
    with pytest.raises(InputError, match="measured on zro2/.*the gears are si3n4/si3n4"):
        check_pair(cal, [(si, si)], allow=False)


# ------------------------------------------------------------------ report
def test_report_refuses_another_material_pair_in_one_line(tmp_path):
    code, err, tb = run_in_process(["report", _zro2_scene(tmp_path), "--calibration", str(SHIPPED),
                                    "--out", str(tmp_path / "out")])
    _refused_one_line(code, err, tb, "report")
    assert not (tmp_path / "out").exists()


def test_report_allow_material_mismatch_marks_json_and_page(tmp_path):
    out = tmp_path / "out"
    code, err, tb = run_in_process(["report", _zro2_scene(tmp_path), "--calibration", _calibration(tmp_path),
                                    "--allow-material-mismatch", "--force", "--out", str(out), "--json"])
    assert code == 0 and not tb, err + tb
    d = json.loads((out / "report.json").read_text(encoding="utf-8"))
    assert d["calibration"]["material_mismatch"] is True
    mark = [w for w in d["warnings"] if w.startswith("MATERIAL MISMATCH")]
    assert len(mark) == 1 and PAIR in mark[0] and "zro2/zro2" in mark[0]
    assert "MATERIAL MISMATCH" in (out / "report.html").read_text(encoding="utf-8")


def test_an_allowed_mismatch_is_marked_in_a_refused_report_too(tmp_path):
    """The shipped planetary at 10 000 1/min (the refusal example) slides below the calibration's
    window: unforced, the run is refused (and keeps its work); the mismatch it was allowed is marked
    there as well."""
    out = tmp_path / "out"
    shipped_window = json.loads(SHIPPED.read_text(encoding="utf-8"))["window"]   # 200..800 mm/s
    cal = _calibration(tmp_path, window=shipped_window)
    slow = SCENE.with_name("planetary_si3n4_10000rpm.toml")
    code, err, tb = run_in_process(["report", _zro2_scene(tmp_path, slow), "--calibration", cal,
                                    "--allow-material-mismatch", "--out", str(out), "--json"])
    assert code == 2 and not tb and "outside the calibration window" in err, err + tb
    d = json.loads((out / "report.json").read_text(encoding="utf-8"))
    assert d["refused"] is True and d["calibration"]["material_mismatch"] is True
    assert [w for w in d["warnings"] if w.startswith("MATERIAL MISMATCH")]


def test_report_matching_pair_passes_unmarked(tmp_path):
    out = tmp_path / "out"
    code, err, tb = run_in_process(["report", str(SCENE), "--calibration", _calibration(tmp_path),
                                    "--out", str(out), "--json"])
    assert code == 0 and not tb, err + tb
    d = json.loads((out / "report.json").read_text(encoding="utf-8"))
    assert "material_mismatch" not in d["calibration"]
    assert not [w for w in d["warnings"] if "MATERIAL" in w or "materials" in w]


def test_report_old_calibration_without_materials_warns_once_and_works(tmp_path):
    old = _calibration(tmp_path, drop=("pin_material", "disc_material", "environment"))
    out = tmp_path / "out"
    code, err, tb = run_in_process(["report", _zro2_scene(tmp_path), "--calibration", old, "--force",
                                    "--out", str(out), "--json"])
    assert code == 0 and not tb, err + tb
    d = json.loads((out / "report.json").read_text(encoding="utf-8"))
    said = [w for w in d["warnings"] if "does not record the materials" in w]
    assert len(said) == 1 and "zro2/zro2" in said[0]
    assert "material_mismatch" not in d["calibration"]


# ------------------------------------------------------------------ design
DESIGN = ["--vary", "scene.face_width_mm=0.5:0.5:1", "--verify", "0", "--method", "scaled"]


def test_design_without_a_calibration_is_refused_as_report_is(tmp_path):
    code, err, tb = run_in_process(["design", str(SCENE), *DESIGN, "--out", str(tmp_path / "d")])
    code_r, err_r, _ = run_in_process(["report", str(SCENE), "--out", str(tmp_path / "r")])
    assert code == code_r == 2 and not tb
    assert err.split("error: ", 1)[1] == err_r.split("error: ", 1)[1]


def test_design_refuses_another_material_pair_in_one_line(tmp_path):
    code, err, tb = run_in_process(["design", _zro2_scene(tmp_path), *DESIGN, "--calibration", str(SHIPPED),
                                    "--out", str(tmp_path / "d")])
    _refused_one_line(code, err, tb, "design")
    assert not (tmp_path / "d").exists()


def test_design_refuses_a_swept_material_the_calibration_was_not_measured_on(tmp_path):
    code, err, tb = run_in_process(["design", str(SCENE), "--vary", "material=si3n4,zro2", "--verify", "0",
                                    "--method", "scaled", "--calibration", str(SHIPPED),
                                    "--out", str(tmp_path / "d")])
    _refused_one_line(code, err, tb, "design")


def test_design_allow_material_mismatch_marks_design_json(tmp_path):
    out = tmp_path / "d"
    code, err, tb = run_in_process(["design", _zro2_scene(tmp_path), *DESIGN, "--calibration",
                                    _calibration(tmp_path), "--allow-material-mismatch", "--out", str(out), "--json"])
    assert code == 0 and not tb, err + tb
    d = json.loads((out / "design.json").read_text(encoding="utf-8"))
    assert d["calibration"]["material_mismatch"] is True
    assert [w for w in d["warnings"] if w.startswith("MATERIAL MISMATCH") and "zro2/zro2" in w]


def test_design_matching_pair_and_old_calibration(tmp_path):
    out = tmp_path / "d"
    code, err, tb = run_in_process(["design", str(SCENE), *DESIGN, "--calibration", _calibration(tmp_path),
                                    "--out", str(out), "--json"])
    assert code == 0 and not tb, err + tb
    d = json.loads((out / "design.json").read_text(encoding="utf-8"))
    assert "material_mismatch" not in d["calibration"]
    old = _calibration(tmp_path, "old.json", drop=("pin_material", "disc_material"))
    code, err, tb = run_in_process(["design", str(SCENE), *DESIGN, "--calibration", old, "--out", str(out),
                                    "--json"])
    assert code == 0 and not tb, err + tb
    d = json.loads((out / "design.json").read_text(encoding="utf-8"))
    assert len([w for w in d["warnings"] if "does not record the materials" in w]) == 1


# ------------------------------------------------------------------ surrogate predict
PREDICT = ["surrogate", "predict", "--load", "0.2", "--radius", "0.794", "--friction", "0", "--cycles", "10,100",
           "--track-radius", "3", "--velocity", "400", "--allow-extrapolation", "--json"]


def test_surrogate_predict_refuses_another_pin_disc_pair(tmp_path):
    code, err, tb = run_in_process([*PREDICT, "--pin-material", "zro2", "--disc-material", "zro2",
                                    "--calibration", str(SHIPPED)])
    assert code == 2 and not tb
    lines = err.strip().splitlines()
    assert len(lines) == 1 and f"measured on {PAIR}" in lines[0] and "the pin/disc are zro2/zro2" in lines[0]
    assert "--allow-material-mismatch" in lines[0]


def test_surrogate_predict_allow_and_match(tmp_path, capsys):
    from lifepredict.cli import main

    assert main([*PREDICT, "--pin-material", "zro2", "--disc-material", "zro2", "--calibration", str(SHIPPED),
                 "--allow-material-mismatch"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["material_mismatch"] is True and [w for w in d["warnings"] if w.startswith("MATERIAL MISMATCH")]
    assert main([*PREDICT, "--pin-material", "si3n4", "--disc-material", "si3n4", "--calibration", str(SHIPPED)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["material_mismatch"] is False and not [w for w in d["warnings"] if "MATERIAL" in w]
