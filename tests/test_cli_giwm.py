"""CLI `giwm`, `decide`, `demo`: contract (JSON keys, referee numbers) and a malformed-input corpus.

Run in-process through lifepredict.cli.main (fast); argparse errors exit through SystemExit(2).
"""
import json
import math

import pytest

from lifepredict.cli import main
from lifepredict.physics.hertz import sphere_on_flat
from lifepredict.physics.materials import effective_modulus_mpa, get_material

SI = ["--pin-material", "si3n4", "--disc-material", "si3n4"]
CASE = ["--load", "0.2", "--radius", "0.794", *SI, "--kd", "13.5e-9"]
DISC = ["giwm", "disc", "--load", "20", "--radius", "3.175", "--pin-material", "wc", "--disc-material", "dlc",
        "--kd", "21e-11"]


def run(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:          # argparse errors
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def run_json(argv, capsys):
    code, out, err = run(argv + ["--json"], capsys)
    assert code == 0, err
    return json.loads(out)


def test_referee_decide_point_b(capsys):
    d = run_json(["decide", "--distance", "8.6", *CASE], capsys)
    assert d["pi_s"] == pytest.approx(0.009148, rel=0.01) and d["method"] == "giwm"
    assert {"pi_s", "pi_e", "method", "reasons", "threshold"} <= set(d)
    assert isinstance(d["reasons"], list) and d["reasons"]


def test_referee_giwm_pin_initial_radius(capsys):
    d = run_json(["giwm", "pin", *CASE, "--distance", "1.0", "--step", "1.0"], capsys)
    ec = effective_modulus_mpa(get_material("si3n4"), get_material("si3n4"))
    assert d["contact_radius_mm"][0] == pytest.approx(sphere_on_flat(0.2, 0.794, ec).a_mm, rel=1e-9)
    for key in ("distance_mm", "wear_depth_mm", "contact_radius_mm", "mean_pressure_mpa"):
        assert len(d[key]) == 2
    assert d["final"]["wear_depth_mm"] == d["wear_depth_mm"][-1]
    assert math.isfinite(d["pi_s"]) and math.isfinite(d["pi_e"])


def test_giwm_pin_every_csv_plot_text(tmp_path, capsys):
    csv, png = tmp_path / "c.csv", tmp_path / "p.png"
    d = run_json(["giwm", "pin", *CASE, "--distance", "1000", "--step", "1", "--every", "100",
                  "--sarkar", "0.226,0.496,32.877", "--csv", str(csv), "--plot", str(png)], capsys)
    assert len(d["distance_mm"]) == 11 and d["distance_mm"][-1] == 1000
    assert csv.read_text().splitlines()[0].startswith("distance_mm,wear_depth_mm")
    assert png.read_bytes()[:4] == b"\x89PNG"
    code, out, err = run(["giwm", "pin", *CASE, "--distance", "1000"], capsys)
    assert code == 0 and "Pi_s" in out and not err


def test_giwm_disc_json(capsys):
    d = run_json([*DISC, "--revolutions", "1000", "--every", "100"], capsys)
    assert d["revolutions"][-1] == 1000 and len(d["revolutions"]) == 11
    assert d["half_length"] == "flowchart" and d["final"]["wear_depth_mm"] > 0


def test_decide_text_and_demo(tmp_path, capsys):
    code, out, _ = run(["decide", "--distance", "0.55", "--load", "0.2", "--radius", "0.794", "--pin-material",
                        "ptfe", "--disc-material", "steel", "--kd", "92e-8"], capsys)
    assert code == 0 and out.startswith("method: FE")
    d = run_json(["demo", "--out", str(tmp_path / "demo")], capsys)["giwm"]
    assert [c["load_n"] for c in d["curves"]] == [0.2, 0.4, 0.8]
    # more load, more wear after 500 m (Fig. 3.2)
    hw = [c["final"]["wear_depth_mm"] for c in d["curves"]]
    assert hw[0] < hw[1] < hw[2]
    assert all(x["method"] == "giwm" for x in d["decisions"]) and d["point_b"]["method"] == "giwm"
    assert (tmp_path / "demo" / "giwm_si3n4.png").stat().st_size > 1000


@pytest.mark.parametrize("cmd", [["giwm", "--help"], ["decide", "--help"], ["demo", "--help"]])
def test_help(cmd, capsys):
    code, out, _ = run(cmd, capsys)
    assert code == 0 and "usage" in out


PIN = ["giwm", "pin", "--radius", "0.794", *SI, "--kd", "13.5e-9", "--distance", "100"]
DEC = ["decide", "--radius", "0.794", *SI, "--kd", "13.5e-9", "--distance", "8.6"]
CORPUS = [
    # load
    PIN + ["--load", "-0.2"], PIN + ["--load", "0"], PIN + ["--load", "nan"], PIN + ["--load", "abc"],
    PIN + ["--load", "inf"], PIN[:2] + PIN[2:],                                   # missing --load
    DEC + ["--load", "-1"], DEC + ["--load", "nan"], DEC,                          # decide load
    # radius
    ["giwm", "pin", "--load", "0.2", "--radius", "0", *SI, "--kd", "1e-8", "--distance", "10"],
    ["giwm", "pin", "--load", "0.2", "--radius", "-1", *SI, "--kd", "1e-8", "--distance", "10"],
    ["decide", "--load", "0.2", "--radius", "nan", *SI, "--kd", "1e-8", "--distance", "10"],
    # materials
    ["giwm", "pin", "--load", "0.2", "--radius", "0.794", "--pin-material", "unobtainium", "--disc-material",
     "si3n4", "--kd", "1e-8", "--distance", "10"],
    ["giwm", "pin", "--load", "0.2", "--radius", "0.794", "--disc-material", "si3n4", "--kd", "1e-8",
     "--distance", "10"],                                                          # missing pin material
    ["giwm", "pin", "--load", "0.2", "--radius", "0.794", "--pin-material", "si3n4", "--pin-E", "3e5",
     "--pin-nu", "0.2", "--disc-material", "si3n4", "--kd", "1e-8", "--distance", "10"],   # both
    ["giwm", "pin", "--load", "0.2", "--radius", "0.794", "--pin-E", "3e5", "--pin-nu", "0.5",
     "--disc-material", "si3n4", "--kd", "1e-8", "--distance", "10"],             # nu = 0.5
    ["giwm", "pin", "--load", "0.2", "--radius", "0.794", "--pin-E", "3e5", "--pin-nu", "-1.2",
     "--disc-material", "si3n4", "--kd", "1e-8", "--distance", "10"],             # nu < -1
    ["giwm", "pin", "--load", "0.2", "--radius", "0.794", "--pin-E", "-3e5", "--pin-nu", "0.2",
     "--disc-material", "si3n4", "--kd", "1e-8", "--distance", "10"],             # E < 0
    ["giwm", "pin", "--load", "0.2", "--radius", "0.794", "--pin-E", "3e5", "--disc-material", "si3n4",
     "--kd", "1e-8", "--distance", "10"],                                         # E without nu
    ["decide", "--load", "0.2", "--radius", "0.794", "--pin-material", "si3n4", "--kd", "1e-8",
     "--distance", "10"],                                                          # missing disc material
    # kD
    ["giwm", "pin", "--load", "0.2", "--radius", "0.794", *SI, "--kd", "0", "--distance", "10"],
    ["giwm", "pin", "--load", "0.2", "--radius", "0.794", *SI, "--kd", "-1e-8", "--distance", "10"],
    ["decide", "--load", "0.2", "--radius", "0.794", *SI, "--kd", "nan", "--distance", "10"],
    ["giwm", "pin", "--load", "0.2", "--radius", "0.794", *SI, "--distance", "10"],          # missing kd
    # distance / step
    ["giwm", "pin", "--load", "0.2", "--radius", "0.794", *SI, "--kd", "1e-8"],              # no distance
    ["giwm", "pin", "--load", "0.2", "--radius", "0.794", *SI, "--kd", "1e-8", "--distance", "-5"],
    ["giwm", "pin", "--load", "0.2", "--radius", "0.794", *SI, "--kd", "1e-8", "--distance", "10",
     "--step", "20"],                                                              # step > distance
    ["giwm", "pin", "--load", "0.2", "--radius", "0.794", *SI, "--kd", "1e-8", "--distance", "10",
     "--step", "0"],
    ["giwm", "pin", "--load", "0.2", "--radius", "0.794", *SI, "--kd", "1e-8", "--distance", "1e9",
     "--step", "1e-3"],                                                            # too many points
    ["decide", "--load", "0.2", "--radius", "0.794", *SI, "--kd", "1e-8"],         # decide: no distance
    ["decide", "--load", "0.2", "--radius", "0.794", *SI, "--kd", "1e-8", "--distance", "0"],
    ["giwm", "pin", "--load", "0.2", "--radius", "0.794", *SI, "--kd", "1e-3", "--distance", "1e6"],  # worn through
    # sarkar
    PIN + ["--load", "0.2", "--sarkar", "0.2,0.4"], PIN + ["--load", "0.2", "--sarkar", "a,b,c"],
    PIN + ["--load", "0.2", "--sarkar", "0.2,0.4,-3"], PIN + ["--load", "0.2", "--sarkar", "0.2,-0.4,3"],
    PIN + ["--load", "0.2", "--sarkar", "nan,0.4,3"], PIN + ["--load", "0.2", "--sarkar", "si3n4-300mN"],
    # options in the wrong place / bad choices
    PIN + ["--load", "0.2", "--pressure", "peak"], PIN + ["--load", "0.2", "--revolutions", "10"],
    PIN + ["--load", "0.2", "--half-length", "eq311"], PIN + ["--load", "0.2", "--every", "0"],
    DISC + ["--revolutions", "10", "--step", "1"], DISC + ["--revolutions", "10", "--pressure", "max"],
    DISC, DISC + ["--revolutions", "10", "--distance", "100"], DISC + ["--revolutions", "-10"],
    DISC + ["--revolutions", "10", "--track-radius", "0"], DISC + ["--revolutions", "10", "--half-length", "x"],
    ["giwm", "ring", "--load", "0.2"], ["giwm"],
    PIN + ["--load", "0.2", "--csv", "/nonexistent-dir/x.csv"],
    DEC + ["--load", "0.2", "--threshold", "-1"], DEC + ["--load", "0.2", "--threshold", "nan"],
]


@pytest.mark.parametrize("argv", CORPUS, ids=[f"case{i:02d}" for i in range(len(CORPUS))])
def test_malformed_input_rejected(argv, capsys):
    code, out, err = run(argv, capsys)
    assert code == 2, (argv, code, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err and "error" in lines[0], err
    assert out == ""


def test_corpus_size():
    assert len(CORPUS) >= 30
