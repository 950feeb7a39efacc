"""Lifetime report: HTML parses, every image embedded, stable JSON keys, CLI contract."""
import base64
import json
from html.parser import HTMLParser

import pytest

from lifepredict.cli import main
from lifepredict.report.page import REPORT_KEYS, run_demo_report

SCENE = "lifepredict/data/planetary_si3n4.toml"
CAL = "lifepredict/data/si3n4_calibration.json"


class _Collect(HTMLParser):
    def __init__(self):
        super().__init__()
        self.imgs, self.tags = [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        if tag == "img":
            self.imgs.append(dict(attrs)["src"])


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo")
    return out, run_demo_report(out)


def test_demo_report_files_html_and_images(demo):
    out, payload = demo
    for name in ("report.html", "report.json", "path_of_contact.csv", "wear_vs_cycles.csv", "wear_profiles.csv",
                 "operating_points.csv", "life.csv"):
        assert (out / name).is_file()
    p = _Collect()
    p.feed((out / "report.html").read_text(encoding="utf-8"))
    p.close()
    assert "html" in p.tags and "table" in p.tags
    assert len(p.imgs) == 5  # wear vs cycles, profiles, path of contact, p-v map, Pi map
    for src in p.imgs:
        assert src.startswith("data:image/png;base64,")
        assert base64.b64decode(src.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"
    assert "EXTRAPOLATED" in (out / "report.html").read_text(encoding="utf-8")  # demo is forced, marked


def test_report_json_schema_is_stable(demo):
    out, payload = demo
    d = json.loads((out / "report.json").read_text(encoding="utf-8"))
    assert set(d) == REPORT_KEYS == {
        "life_cycles", "life_hours", "life_days", "limiting", "method", "window", "warnings", "forced", "refused",
        "kd_quantiles", "scene", "stages", "calibration", "criterion", "assumptions", "files", "cycles_unit",
        "velocity_window_sensitivity"}
    for key in ("life_cycles", "life_hours"):
        assert set(d[key]) == {"p10", "p50", "p90"}
        assert d[key]["p10"] <= d[key]["p50"] <= d[key]["p90"]
    assert {"gear", "flank_position_mm"} <= set(d["limiting"])
    assert {"share_inside", "limiting_point_inside"} <= set(d["window"])
    assert set(d["method"]) == {"criterion", "contact", "wear", "extrapolation"}
    assert all(v in ("giwm", "hertz", "fe", "surrogate") for v in d["method"].values())
    assert d["forced"] is True and d["warnings"][0].startswith("demo: the unforced run refused")


def test_cli_refuses_outside_window_then_forces(tmp_path, capsys):
    code = main(["report", SCENE, "--calibration", CAL, "--out", str(tmp_path / "a"), "--json"])
    assert code == 2
    assert "outside the calibration window" in capsys.readouterr().err
    refused = json.loads((tmp_path / "a" / "report.json").read_text())
    assert refused["refused"] is True and refused["life_cycles"] is None and set(refused) == REPORT_KEYS
    code = main(["report", SCENE, "--kd", "13.5e-9", "--kd-ci", "12e-9:15e-9", "--window", "1:3000,10:2000",
                 "--out", str(tmp_path / "b"), "--json"])
    assert code == 0
    d = json.loads(capsys.readouterr().out)
    assert d["window"]["limiting_point_inside"] is True and d["forced"] is False


@pytest.mark.parametrize("argv, word", [
    ([], "calibration is needed"),
    (["--kd", "1e-8", "--window", "1:2"], "--window must look like"),
    (["--kd", "1e-8", "--window", "5:1,1:2"], "reversed"),
    (["--kd", "-1", "--window", "1:2,1:2"], "kD"),
])
def test_cli_bad_input_one_line(tmp_path, capsys, argv, word):
    assert main(["report", SCENE, "--out", str(tmp_path)] + argv) == 2
    err = capsys.readouterr().err
    assert word in err and err.count("\n") == 1
