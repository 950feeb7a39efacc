"""One page family (issue 23 item 5): report.html and design.html share the skeleton
(``lifepredict.report.html.page_shell``), state version, date, the sha256 of every input file and
the methods in the console's words; a gear page carries gear words; ``--verify K`` re-ranks the K
best feasible designs on a model of higher fidelity and flags the one that misses.

References: the hashes against ``hashlib`` on the files themselves, the version against the
installed distribution's metadata, the method words against the console line of the same run,
the verified lives against ``report`` run on the same design.
"""
import hashlib
import json
from datetime import datetime, timezone
from html.parser import HTMLParser
from importlib.metadata import version

import pytest

from lifepredict.cli import main
from lifepredict.design.sweep import Target, calibration_from_options, run_design
from lifepredict.design.verify import FIDELITY, miss_warnings, reference_for, verified_ranking
from lifepredict.report.html import METHOD_WORDS, verdict_words
from lifepredict.report.page import shipped_calibration_path, shipped_scene_path

SCENE = shipped_scene_path()
CAL = shipped_calibration_path()
KD, WINDOW = 1.35e-8, "1:3000,10:2000"       # a window holding the shipped example's limiting point
FW = "scene.face_width_mm=0.4:0.7:3"


class _Text(HTMLParser):
    def __init__(self):
        super().__init__()
        self.parts, self.classes = [], []

    def handle_starttag(self, tag, attrs):
        self.classes += [(tag, v) for k, v in attrs if k == "class"]

    def handle_data(self, data):
        self.parts.append(data)


def _page(path):
    p = _Text()
    p.feed(path.read_text(encoding="utf-8"))
    return " ".join(" ".join(p.parts).split()), p.classes


def sha(path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture(scope="module")
def report_run(tmp_path_factory):
    """report on the shipped scene (--force: a no-op where the limiting point is inside)."""
    out = tmp_path_factory.mktemp("report")
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["--no-progress", "report", str(SCENE), "--calibration", str(CAL), "--force", "--out", str(out)])
    assert code == 0
    return out, json.loads((out / "report.json").read_text(encoding="utf-8")), buf.getvalue()


@pytest.fixture(scope="module")
def design_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("design")
    cal = calibration_from_options(None, KD, WINDOW)
    payload = run_design(SCENE, [FW], cal, out, Target(hours=0.4), verify_k=2, method="scaled")
    return out, payload


def _provenance_checks(prov, text, files):
    assert prov["lifepredict"] == version("lifepredict") and f"lifepredict {prov['lifepredict']}" in text
    when = datetime.fromisoformat(prov["date"])
    assert abs((datetime.now(timezone.utc) - when).total_seconds()) < 3600 and prov["date"] in text
    got = {i["role"]: i for i in prov["inputs"]}
    for role, path in files.items():
        if path is None:   # given as values: the hash of their JSON, said so
            assert got[role]["from"] == "values"
        else:
            assert got[role]["sha256"] == sha(path) and got[role]["name"] == path.name
        assert got[role]["sha256"] in text


def test_report_page_states_version_date_hashes_and_the_consoles_method(report_run):
    out, payload, console = report_run
    text, classes = _page(out / "report.html")
    _provenance_checks(payload["provenance"], text, {"scene": SCENE, "calibration": CAL})
    # one source of method words: the console's "method:" line is the page's "Life from:"
    line = next(ln for ln in console.splitlines() if ln.startswith("method: "))
    words = line[len("method: "):]
    assert words in METHOD_WORDS.values() and f"Life from: {words}" in text
    assert payload["provenance"]["methods"] == [words]
    assert "GIWM / Hertz" not in text and ("header", "top") in classes


def test_gear_page_has_gear_words_and_a_verdict_consistent_with_the_share(report_run):
    out, payload, _ = report_run
    text, _ = _page(out / "report.html")
    # the Pi_s box and the whole page: no pin wording on a gear page (the calibration's source may say
    # where kD was measured: a pin-on-disc test)
    lowered = text.replace(payload["calibration"]["source"], "").lower()
    assert "axisymmetric" not in lowered and " pin " not in lowered and "pin-on-disc" not in lowered
    assert all("axisymmetric" not in r and "pin" not in r for r in payload["criterion"]["reasons"])
    share = payload["window"]["share_inside"]
    assert 0.0 < share < 1.0
    cls, words = verdict_words(True, share)
    # a limiting point inside with flank points outside is never "rests on measured wear behaviour" alone
    assert cls == "warn" and f"{100 * (1 - share):.1f} % of the flank points lie outside" in words
    assert verdict_words(True, 1.0)[0] == "ok" and verdict_words(False, 0.3)[0] == "bad"


def test_refusal_page_names_the_flag(tmp_path):
    slow = SCENE.with_name(SCENE.stem + "_10000rpm.toml")     # the documented refusal example (151 mm/s)
    code = main(["--no-progress", "report", str(slow), "--calibration", str(CAL), "--out", str(tmp_path)])
    assert code == 2
    text, _ = _page(tmp_path / "report.html")
    assert "--force" in text and "force=True" not in text


def test_design_page_is_in_the_family_and_in_hours(design_run):
    out, payload = design_run
    html = (out / "design.html").read_text(encoding="utf-8")
    text, classes = _page(out / "design.html")
    # the skeleton report.html uses: its CSS, header with the tag, cards, the run card and the footer
    from lifepredict.report.html import CSS

    assert CSS in html and ("header", "top") in classes and ("div", "card") in classes
    assert "The numbers on this page are those of design.json next to it." in text
    _provenance_checks(payload["provenance"], text, {"base scene": SCENE, "calibration": None})
    assert payload["provenance"]["methods"][0] == f"sweep: {METHOD_WORDS['scaled']}"
    assert "log10" not in html
    assert "Figure 1." in text and "black line: the target" in text


def test_fidelity_chain_and_reference():
    assert FIDELITY == ("scaled", "surrogate", "direct", "fe")
    # one step up the chain; --verify-fe: the top
    assert reference_for("scaled", False) == "report" and reference_for("surrogate", False) == "direct"
    assert reference_for("direct", False) == "fe" and all(reference_for(m, True) == "fe" for m in FIDELITY[:3])


def test_verified_ranking_flags_a_miss_and_reranks():
    """Three candidates in the sweep's order; on the reference the first falls below the 2 h target
    (the issue's 1.995 h < 2 h) and the third leaves the window: the second becomes the verified best."""
    def e(i, hours, inside):
        return {"index": i, "design_id": f"d{i}", "life_fast": 2.1 * 3600, "life_reference_cycles": hours * 3600,
                "life_reference_hours": hours, "in_window_reference": inside, "reference_model": "fe"}

    rows = [e(7, 1.995, True), e(3, 2.4, True), e(5, 3.0, False)]
    r = verified_ranking(rows, 2.0, "hours")
    assert r["verified_best"] == 3 and r["misses"] == [7, 5] and r["order"] == [3, 5, 7]
    assert [x["misses_target"] for x in rows] == [True, False, True]
    lines = miss_warnings({"rows": rows}, Target(hours=2.0), "p10")
    assert len(lines) == 2 and "design #7" in lines[0] and "1.995 h < target 2 h" in lines[0]
    assert "outside the calibration window" in lines[1]


def test_design_verification_flags_the_recommended_design_that_misses(tmp_path, design_run):
    """A real sweep (scaled model) whose target lies between the recommended design's sweep life and its
    life on the reference (report's gear surrogate): the verification flags it, re-ranks, and the page says so."""
    _, first = design_run
    row = first["verification"]["rows"][0]
    assert row["index"] == first["best"]["index"] and first["verification"]["reference_model"] == "report"
    fast_h, ref_h = first["best"]["life_hours"]["p10"], row["life_reference_hours"]
    assert ref_h != pytest.approx(fast_h, rel=1e-4)     # two models: their lives differ
    lo, hi = sorted((fast_h, ref_h))
    if ref_h > fast_h:
        pytest.skip("the reference outlives the sweep here: no target lies between with the sweep feasible")
    target = 0.5 * (lo + hi)
    cal = calibration_from_options(None, KD, WINDOW)
    p = run_design(SCENE, [FW], cal, tmp_path, Target(hours=target), verify_k=2, method="scaled")
    ver = p["verification"]
    assert p["best"]["index"] == first["best"]["index"]      # the sweep still recommends it
    assert ver["misses"][0] == p["best"]["index"] and ver["rows"][0]["misses_target"] is True
    assert ver["ranking"][-1] == p["best"]["index"] or ver["ranking"][0] != p["best"]["index"]
    assert any(w.startswith("VERIFICATION: design #") for w in p["warnings"])
    text, _ = _page(tmp_path / "design.html")
    assert "RECOMMENDED DESIGN MISSES ON VERIFICATION" in text and "MISSES" in text


def test_fe_reference_uses_the_fe_wear_life_and_flags_the_issues_miss():
    """--verify-fe (reference fe): the entry's reference life is the FE wear's, in hours at the design's own
    speed; the issue's case, FE 1.995 h against a 2 h target on a design the sweep gave 2.05 h, is flagged."""
    from lifepredict.design.model import Design, DesignRow
    from lifepredict.design.verify import _entry

    rev_per_h = 3000.0 * 60.0                   # 3000 1/min
    sweep = DesignRow(design_id="d0", valid=True, reason="", method="surrogate", in_window=True,
                      life_cycles_p10=2.05 * rev_per_h, life_hours_p10=2.05, window_share=1.0)
    direct = DesignRow(design_id="d0", valid=True, reason="", method="direct", in_window=True,
                       life_cycles_p10=2.2 * rev_per_h, life_hours_p10=2.2, window_share=1.0)
    fe_check = {"life_cycles": {"p10": 1.995 * rev_per_h}, "in_window": True}
    e = _entry(0, Design({"scene.face_width_mm": 0.4}, {}, "d0"), sweep, direct, fe_check, "fe", "p10")
    assert e["reference_model"] == "fe" and e["independent"] is True
    assert e["life_reference_cycles"] == 1.995 * rev_per_h
    assert e["life_reference_hours"] == pytest.approx(1.995, rel=1e-12)   # one product and quotient: round-off
    r = verified_ranking([e], 2.0, "hours")
    assert r["misses"] == [0] and r["verified_best"] is None and e["misses_target"] is True
    assert "1.995 h < target 2 h" in miss_warnings({"rows": [e]}, Target(hours=2.0), "p10")[0]


def test_compare_page_is_in_the_family(tmp_path):
    """compare.html on the same skeleton: the run card with each design file's sha256 and the methods."""
    from lifepredict.calibration.window import WearCalibration
    from lifepredict.design.compare import run_compare
    from lifepredict.report.html import CSS

    payload = run_compare([SCENE], WearCalibration.load(CAL), tmp_path, target_hours=0.3)
    html = (tmp_path / "compare.html").read_text(encoding="utf-8")
    text, classes = _page(tmp_path / "compare.html")
    assert CSS in html and ("header", "top") in classes
    assert "The numbers on this page are those of compare.json next to it." in text
    _provenance_checks(payload["provenance"], text, {"design 1": SCENE, "calibration": None})
    assert payload["provenance"]["methods"] == [payload["designs"][0]["method"]["words"]]
