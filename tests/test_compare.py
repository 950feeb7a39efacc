"""Designs side by side (issue 23 item 4): ``lifepredict compare`` JSON and its page in Chromium."""
from __future__ import annotations

import json

import pytest

from lifepredict.cli import main
from lifepredict.report.page import shipped_calibration_path, shipped_scene_path

CAL = ["--calibration", str(shipped_calibration_path())]


@pytest.fixture(scope="module")
def compared(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("compare")
    base = shipped_scene_path().read_text(encoding="utf-8")
    a, b = tmp / "a.toml", tmp / "b.toml"
    a.write_text(base, encoding="utf-8")
    b.write_text(base.replace("face_width_mm = 0.5", "face_width_mm = 0.7"), encoding="utf-8")
    out = tmp / "out"
    return a, b, out, main(["compare", str(a), str(b), *CAL, "--target-hours", "0.8", "--out", str(out), "--json"])


def test_compare_json_has_every_column_per_design(compared, capsys):
    a, b, out, code = compared
    assert code == 0
    d = json.loads((out / "compare.json").read_text(encoding="utf-8"))
    from lifepredict.design.compare import COMPARE_KEYS

    assert set(d) == set(COMPARE_KEYS)
    assert [x["name"] for x in d["designs"]] == ["a", "b"]
    for x in d["designs"]:
        assert x["life_hours"]["p10"] <= x["life_hours"]["p50"] <= x["life_hours"]["p90"]
        assert x["target"]["margin_p10"] == pytest.approx(x["life_hours"]["p10"] / 0.8, rel=1e-12)
        assert {"gear", "flank_position_mm"} <= set(x["limiting"]) and 0 <= x["window_share_inside"] <= 1
        assert x["method"]["words"] and x["volume_mm3"] > 0
        assert x["at_target"]["backlash_increase_um"] > 0 and x["at_target"]["transmission_error_um"] > 0
    wa, wb = d["designs"]
    # the same load on a 1.4x wider face: the load per face width and the wear rates fall by 1/1.4
    # (Archard, linear in the load), so the life rises by 1.4 (fast model, exact up to round-off)
    assert wb["life_hours"]["p50"] / wa["life_hours"]["p50"] == pytest.approx(1.4, rel=1e-9)
    assert wb["volume_mm3"] / wa["volume_mm3"] == pytest.approx(1.4, rel=1e-12)


def test_compare_gives_the_planetary_output_backlash_and_it_scales_with_the_face(compared, tmp_path):
    """The carrier's backlash increase of each planetary design, checked by Archard's scaling: on the
    1.4x wider face the wear at N cycles is the narrow face's at N / 1.4 (h = H(kD N P') where wear, not
    elasticity, sets the load sharing), so design b at 0.8 h has design a's carrier backlash at 0.8 / 1.4 h.
    Exact for the wear alone; the tooth deflection P'/c' (1/1.4 smaller on b) still enters the load
    sharing in double contact (the backlash is a maximum over the base pitch, double contact included;
    the life above sits in single contact and scales to 1e-9), so the scaling holds to the deflection's
    share of the worn clearances. Measured 9e-7; 1e-4 leaves room for it and still catches a missing
    mesh or a wrong radius (>= 10 %)."""
    a, _, out, _ = compared
    wb = json.loads((out / "compare.json").read_text(encoding="utf-8"))["designs"][1]
    assert main(["compare", str(a), *CAL, "--target-hours", str(0.8 / 1.4), "--out", str(tmp_path / "a"),
                 "--json"]) == 0
    wa = json.loads((tmp_path / "a" / "compare.json").read_text(encoding="utf-8"))["designs"][0]
    ca, cb = wa["at_target"]["carrier_backlash"], wb["at_target"]["carrier_backlash"]
    assert cb["carrier_angle_arcmin"] > 0
    assert cb["carrier_angle_arcmin"] == pytest.approx(ca["carrier_angle_arcmin"], rel=1e-4)
    assert cb["carrier_circumferential_um"] == pytest.approx(ca["carrier_circumferential_um"], rel=1e-4)
    page = (out / "compare.html").read_text(encoding="utf-8")
    assert "output (carrier) backlash increase at target [arcmin]" in page and "um at the planets" in page


def test_compare_page_passes_the_browser_check(compared, tmp_path):
    from tests.test_report_browser import render

    _, _, out, _ = compared
    probe, log = render(out / "compare.html", tmp_path)
    assert probe["broken"] == 0 and probe["fetched"] == 0 and probe["errors"] == 0
    assert not [line for line in log.splitlines() if "Uncaught" in line or ":CONSOLE" in line]
    text = (out / "compare.html").read_text(encoding="utf-8")
    assert "Designs side by side" in text and "margin P10" in text


def test_compare_refuses_a_bad_target_in_one_line(tmp_path, capsys):
    code = main(["compare", str(shipped_scene_path()), *CAL, "--target-hours", "0", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 2 and "--target-hours" in err and err.count("\n") == 1


def test_compare_checks_each_designs_materials(tmp_path, capsys):
    base = shipped_scene_path().read_text(encoding="utf-8")
    z = tmp_path / "z.toml"
    z.write_text(base.replace('material = "si3n4"', 'material = "zro2"'), encoding="utf-8")
    args = ["compare", str(shipped_scene_path()), str(z), *CAL, "--json"]
    code = main(args + ["--out", str(tmp_path / "a")])
    err = capsys.readouterr().err
    # the Si3N4 calibration on ZrO2 gears: refused before any life is computed, as report refuses it
    assert code == 2 and "--allow-material-mismatch" in err and err.count("\n") == 1
    assert not (tmp_path / "a" / "compare.json").exists()
    assert main(args + ["--out", str(tmp_path / "b"), "--allow-material-mismatch"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert [x["material_mismatch"] for x in d["designs"]] == [False, True]
    assert d["designs"][1]["notes"][0].startswith("MATERIAL MISMATCH")
