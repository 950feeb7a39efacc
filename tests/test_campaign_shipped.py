"""The shipped Si3N4 calibration is what ``lifepredict fit lifepredict/data/si3n4_campaign.toml``
writes, from records the build script reconstructs as it says; the shipped example's demo report is
inside that window (no EXTRAPOLATED mark), and the documented refusal example (the same stage at
10 000 1/min) refuses and, forced, is marked."""
import importlib.util
import json
from pathlib import Path

import pytest

from lifepredict.cli import main

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "lifepredict" / "data"


def _numbers_agree(got, want, where="$"):
    """Keys and strings exactly, numbers to 1e-9 relative (the same fit twice; BLAS order only)."""
    if isinstance(want, dict):
        assert set(got) == set(want), where
        for k in want:
            _numbers_agree(got[k], want[k], f"{where}.{k}")
    elif isinstance(want, list):
        assert len(got) == len(want), where
        for i, (g, w) in enumerate(zip(got, want)):
            _numbers_agree(g, w, f"{where}[{i}]")
    elif isinstance(want, float):
        assert got == pytest.approx(want, rel=1e-9, abs=1e-300), where
    else:
        assert got == want, where


def test_the_shipped_calibration_is_the_fit_of_the_shipped_campaign(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)     # the JSON names its records relative to the repository, as the build does
    out = tmp_path / "fit.json"
    assert main(["fit", "lifepredict/data/si3n4_campaign.toml", "--out", str(out)]) == 0
    _numbers_agree(json.loads(out.read_text()), json.loads((DATA / "si3n4_calibration.json").read_text()))


def test_the_records_are_the_reconstruction_the_build_script_states():
    spec = importlib.util.spec_from_file_location("build", ROOT / "benchmarks" / "build_si3n4_campaign.py")
    build = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(build)
    for load in build.LOADS_N:
        text = (DATA / f"si3n4_test_{load * 1e3:g}mN.csv").read_text(encoding="utf-8")
        assert "RECONSTRUCTION" in text
        # whole-um values: a last-digit change of the GIWM cannot move a rounded value unless it
        # sits on a half-um boundary, which none of the 101 points does
        assert text == build.record(load)


def test_the_shipped_calibration_keeps_its_keys_and_records_the_campaign():
    d = json.loads((DATA / "si3n4_calibration.json").read_text())
    for key in ("kd", "kd_ci95", "window", "pin_material", "disc_material", "environment", "warnings", "source"):
        assert key in d
    assert d["pin_material"] == d["disc_material"] == "si3n4"
    assert [t["load_n"] for t in d["tests"]] == [0.2, 0.4]
    # the reconstructions are the GIWM at the published 13.5e-9, rounded to 1 um: each test's fit
    # recovers it to the rounding (0.29 um rms on 23-33 um: < 1 %)
    for t in d["tests"]:
        assert t["kd"] == pytest.approx(13.5e-9, rel=0.01)
    assert d["law"] == "constant" and d["dependence_test"]["p_value"] > 0.01
    # the +-1 um of the rig on h ~ sqrt(kD): 2 x 1/23.4 = 8.6 % for 200 mN alone, 4.9 % pooled with
    # 400 mN (1/33 um): the interval is at least that wide
    lo, hi = d["kd_ci95"]
    assert (hi - lo) / 2 / d["kd"] > 1.96 * 0.049 * 0.99


def test_the_demo_report_is_calibrated(tmp_path):
    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out)]) == 0
    text = (out / "report.json").read_text(encoding="utf-8")
    assert "EXTRAPOLATED" not in text
    d = json.loads(text)
    assert d["window"]["limiting_point_inside"] and not d["forced"] and not d["refused"]
    lp = d["window"]["limiting_point"]
    lo, hi = d["window"]["velocity_mm_s"]
    assert all(lo <= v <= hi for v in lp["velocity_mm_s"])


def test_the_refusal_example_refuses_then_forced_is_marked(tmp_path, capsys):
    scene = str(DATA / "planetary_si3n4_10000rpm.toml")
    cal = str(DATA / "si3n4_calibration.json")
    assert main(["report", scene, "--calibration", cal, "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert "outside the calibration window" in err and "lifepredict plan" in err
    assert main(["report", scene, "--calibration", cal, "--force", "--out", str(tmp_path / "f")]) == 0
    d = json.loads((tmp_path / "f" / "report.json").read_text(encoding="utf-8"))
    assert d["forced"] and any(w.startswith("EXTRAPOLATED") for w in d["warnings"])
