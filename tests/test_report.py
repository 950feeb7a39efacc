"""Lifetime report: HTML parses, every image embedded and captioned, tables not JSON dumps,
stable JSON keys, a refusal page without stale content, CLI contract."""
import base64
import json
import re
import shutil
from html.parser import HTMLParser
from xml.etree import ElementTree

import pytest

from lifepredict.calibration.window import WearCalibration
from lifepredict.cli import main
from lifepredict.gears.geometry import load_scene
from lifepredict.report.html import fmt
from lifepredict.report.page import REPORT_CSVS, REPORT_KEYS, run_demo_report, write_refusal

SCENE = "lifepredict/data/planetary_si3n4.toml"
CAL = "lifepredict/data/si3n4_calibration.json"


class _Collect(HTMLParser):
    """Tags, image sources, the figures (image count and caption text each) and the visible text."""

    def __init__(self):
        super().__init__()
        self.imgs, self.tags, self.figures, self.text = [], [], [], []
        self._open, self._skip = [], 0

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        self._open.append(tag)
        if tag in ("style", "script"):
            self._skip += 1
        if tag == "img":
            self.imgs.append(dict(attrs)["src"])
            if "figure" in self._open:
                self.figures[-1]["imgs"] += 1
        if tag == "figure":
            self.figures.append({"imgs": 0, "caption": ""})

    def handle_startendtag(self, tag, attrs):
        self.handle_starttag(tag, attrs)
        self.handle_endtag(tag)

    def handle_endtag(self, tag):
        if tag in ("style", "script"):
            self._skip -= 1
        while self._open:
            if self._open.pop() == tag:
                break

    def handle_data(self, data):
        if self._skip:
            return
        self.text.append(data)
        if "figcaption" in self._open:
            self.figures[-1]["caption"] += data


def parse(path):
    p = _Collect()
    p.feed(path.read_text(encoding="utf-8"))
    p.close()
    return p


class _Nesting(HTMLParser):
    """Every opened element closed in order (void elements excepted): the page is well formed."""
    VOID = {"meta", "img", "br", "hr", "link", "input"}

    def __init__(self):
        super().__init__()
        self.stack, self.errors = [], []

    def handle_starttag(self, tag, attrs):
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        if self.stack and self.stack[-1] == tag:
            self.stack.pop()
        else:
            self.errors.append((tag, self.stack[-3:], self.getpos()))


def malformed(path) -> list:
    n = _Nesting()
    n.feed(path.read_text(encoding="utf-8"))
    n.close()
    return n.errors + [("unclosed", t) for t in n.stack]


def visible(p) -> str:
    """The page's text with runs of ASCII whitespace as one space (the narrow no-break space of
    the thousands separator, U+202F, stays: str.split would break on it)."""
    return re.sub(r"[ \t\r\n]+", " ", " ".join(p.text)).strip()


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
    texts = []
    for src in p.imgs:  # inline SVG documents of real size whose text stays text (the browser sets it)
        assert src.startswith("data:image/svg+xml;base64,")
        root = ElementTree.fromstring(base64.b64decode(src.split(",", 1)[1]))
        assert root.tag == "{http://www.w3.org/2000/svg}svg"
        assert float(root.get("width").removesuffix("pt")) > 100 and float(root.get("height").removesuffix("pt")) > 100
        texts.append(" ".join(t.text or "" for t in root.iter("{http://www.w3.org/2000/svg}text")))
    assert "deepest flank wear" in texts[0] and "radius on gear" in texts[1] and "Pi_s" in texts[4]
    # the demo's stage runs where the Si3N4 tests ran (docs/calibration.md): a calibrated life, unmarked
    assert "EXTRAPOLATED" not in (out / "report.html").read_text(encoding="utf-8")


def test_demo_page_reads_like_a_report(demo):
    """The issue's findings are gone: no JSON dumps, no absolute path, no 'sun, sun', every
    figure captioned; the summary gives life in cycles, hours and days and the verdict."""
    out, payload = demo
    html = (out / "report.html").read_text(encoding="utf-8")
    p = parse(out / "report.html")
    text = visible(p)
    assert not malformed(out / "report.html")
    assert payload["scene"]["source"].startswith("/")           # the JSON keeps the absolute path ...
    assert payload["scene"]["source"] not in html and "planetary_si3n4.toml" in text  # ... the page the name
    assert '{"' not in text and "':" not in text                 # no dict dumps left in the visible text
    assert "sun, sun" not in text and "revolutions (sun for a planetary stage" not in text
    assert len(p.figures) == 5 and all(f["imgs"] == 1 and len(f["caption"].split()) > 25 for f in p.figures)
    assert len(p.imgs) == sum(f["imgs"] for f in p.figures)     # no image outside a captioned figure
    lc, lh, ld = payload["life_cycles"], payload["life_hours"], payload["life_days"]
    for q in ("p10", "p50", "p90"):   # the life table's row, formatted to 4 significant digits
        assert f"{q.upper()} {fmt(lc[q]).replace('&#8239;', chr(0x202f))} {fmt(lh[q])} {fmt(ld[q])}" in text
    assert "one revolution of the input shaft (the sun)" in text and "days (8 h/day)" in text
    # the verdict agrees with the window share (issue 23): the demo's limiting point is inside, some flank
    # points are not
    share = payload["window"]["share_inside"]
    assert ("Limiting point inside the tested window, but" if share < 1 else "Inside the tested window") in text
    assert "root side" in text
    for word in ("Method used", "Calibration", "Mesh stages", "Warnings", "Assumptions", "velocity window"):
        assert word in text
    # the velocity-window sensitivity is a table with one row per factor
    rows = re.findall(r"<tr[^>]*><th>&times;/&divide; ([0-9.]+)</th>", html)
    assert rows == list(payload["velocity_window_sensitivity"]["by_factor"])
    assert "@media print" in html and "<script" not in html and "http" not in html.split("</style>")[0]


@pytest.mark.parametrize("x, text", [
    (525983.4680363899, "526&#8239;000"), (0.8766391133939831, "0.8766"), (1.35e-08,
     "<span class='nw'>1.35&#8239;&times;&#8239;10<sup>-8</sup></span>"), (10000.0, "10&#8239;000"), (1.0, "1"), (2445.844, "2446"),
    (6773448.8, "6&#8239;773&#8239;000"), (3.2e7, "<span class='nw'>3.2&#8239;&times;&#8239;10<sup>7</sup></span>"), (0.0, "0"),
    (None, "&mdash;"), (True, "yes"), (54, "54"),
])
def test_numbers_are_formatted_to_four_significant_digits(x, text):
    assert fmt(x) == text


def test_refusal_page_replaces_an_earlier_report(demo, tmp_path):
    """A refused run into a folder holding a full report leaves no life figure of the old run behind."""
    out, payload = demo
    folder = tmp_path / "reused"
    shutil.copytree(out, folder)
    scene = load_scene(payload["scene"]["source"])
    cal = WearCalibration.load("lifepredict/data/si3n4_calibration.json")
    refused = write_refusal(folder, scene, cal, "limiting flank point is outside the calibration window: test")
    assert not any((folder / name).exists() for name in REPORT_CSVS)
    assert set(refused["files"]) <= {f.name for f in folder.iterdir()}
    p = parse(folder / "report.html")
    text = visible(p)
    assert not malformed(folder / "report.html")
    assert "REFUSED" in text and "No life figure" in text and "outside the calibration window: test" in text
    assert not p.imgs and "Life to the allowable wear" not in text and "EXTRAPOLATED everywhere" in text
    assert fmt(payload["life_cycles"]["p50"]).replace("&#8239;", chr(0x202f)) not in text
    assert "planetary_si3n4.toml" in text and payload["scene"]["source"] not in text


def test_report_json_schema_is_stable(demo):
    out, payload = demo
    d = json.loads((out / "report.json").read_text(encoding="utf-8"))
    assert set(d) == REPORT_KEYS == {
        "life_cycles", "life_hours", "life_days", "limiting", "method", "window", "warnings", "forced", "refused",
        "kd_quantiles", "scene", "stages", "calibration", "criterion", "assumptions", "files", "cycles_unit",
        "velocity_window_sensitivity", "surrogate", "versions", "provenance"}
    # the versions it was computed with, as the installed distributions say (not our own record)
    from importlib.metadata import version

    assert {"python", "lifepredict", "numpy", "scipy", "scikit-learn", "scikit-fem"} <= set(d["versions"])
    assert all(d["versions"][k] == version(k) for k in ("numpy", "scipy", "scikit-learn", "scikit-fem"))
    for key in ("life_cycles", "life_hours"):
        assert set(d[key]) == {"p10", "p50", "p90"}
        assert d[key]["p10"] <= d[key]["p50"] <= d[key]["p90"]
    assert {"gear", "flank_position_mm"} <= set(d["limiting"])
    assert {"share_inside", "limiting_point_inside"} <= set(d["window"])
    assert set(d["method"]) == {"criterion", "contact", "wear", "extrapolation"}
    assert all(v in ("giwm", "hertz", "fe", "surrogate") for v in d["method"].values())
    assert d["forced"] is False and d["refused"] is False and not any("EXTRAPOLATED" in w for w in d["warnings"])


def test_cli_refuses_outside_window_then_forces(tmp_path, capsys):
    slow = SCENE.replace(".toml", "_10000rpm.toml")    # the documented refusal example (151 mm/s)
    code = main(["report", slow, "--calibration", CAL, "--out", str(tmp_path / "a"), "--json"])
    assert code == 2
    cap = capsys.readouterr()
    assert "outside the calibration window" in cap.err and cap.err.count("\n") == 1
    refused = json.loads((tmp_path / "a" / "report.json").read_text())
    # a refusal keeps its work (issue 21 item 4): the life and the limiting point, marked REFUSED
    assert refused["refused"] is True and refused["forced"] is False and set(refused) == REPORT_KEYS
    assert refused["life_cycles"]["p10"] <= refused["life_cycles"]["p50"] <= refused["life_cycles"]["p90"]
    assert refused["limiting"]["gear"] and refused["window"]["limiting_point_inside"] is False
    assert refused["warnings"][0].startswith("REFUSED: ") and "not valid for use" in refused["warnings"][0]
    assert json.loads(cap.out) == refused      # --json prints it, exit 2
    code = main(["report", SCENE, "--kd", "13.5e-9", "--kd-ci", "12e-9:15e-9", "--window", "1:3000,10:2000",
                 "--out", str(tmp_path / "b"), "--json"])
    assert code == 0
    d = json.loads(capsys.readouterr().out)
    assert d["window"]["limiting_point_inside"] is True and d["forced"] is False
    text = visible(parse(tmp_path / "b" / "report.html"))
    assert "EXTRAPOLATED" not in text
    # the verdict agrees with the share of flank points inside (issue 23): never "every flank point" while
    # some are outside, and the share outside is stated
    share = d["window"]["share_inside"]
    if share < 1.0:
        assert "Limiting point inside the tested window, but" in text and "every flank point" not in text
        assert f"{100 * (1 - share):.1f} % of the flank points lie outside" in text
    else:
        assert "Inside the tested window: every flank point" in text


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
