"""``lifepredict fit``: happy paths (CSV sphere, TE67 flat pin, --out round trip) and a
malformed-input corpus: every case must give exit code 2 and ONE line on stderr."""
import json
import math

import numpy as np
import pytest

from lifepredict.physics import giwm
from lifepredict.cli import main
from lifepredict.calibration.readers import WearTest, write_csv_test
from lifepredict.calibration.window import WearCalibration
from datapaths import TE67_DIR

DATA = TE67_DIR
TE67_60 = str(DATA / "PPS_60N_1.tsv")
EC_SI3N4 = 1.0 / (2 * (1 - 0.24**2) / 304000.0)   # eq. 3.1


@pytest.fixture(scope="module")
def si3n4_csv(tmp_path_factory):
    """GIWM Si3N4 curve at 200 mN, kD 13.5e-9, +-1 um noise, as a distance_mm/wear_mm CSV."""
    rng = np.random.default_rng(99)
    s = np.linspace(0, 500e3, 151)[1:]
    c = giwm.pin_wear(0.2, 0.794, EC_SI3N4, 13.5e-9, 500e3, step_mm=100.0)
    y = np.interp(s, c.distance_mm, c.wear_depth_mm) + rng.normal(0, 1e-3, s.size)
    p = tmp_path_factory.mktemp("fit") / "si3n4.csv"
    write_csv_test(WearTest(s, y, 0.2, np.full(s.size, 400.0)), p)
    return str(p)


def _run(capsys, argv):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_fit_csv_sphere_json_and_out(capsys, tmp_path, si3n4_csv):
    out_json = tmp_path / "fit.json"
    code, out, err = _run(capsys, ["fit", si3n4_csv, "--radius", "0.794", "--pin-material", "si3n4",
                                   "--disc-material", "si3n4", "--json", "--out", str(out_json)])
    assert code == 0, err
    d = json.loads(out)
    for key in ("kd", "kd_ci95", "rmse_mm", "n_points", "window", "warnings"):
        assert key in d
    lo, hi = d["kd_ci95"]
    assert lo <= 13.5e-9 <= hi and d["kd"] == pytest.approx(13.5e-9, rel=0.02)   # 1 um noise: ~0.7 % SE
    assert d["load_n"] == 0.2                                         # taken from the file's load_n
    assert d["window"]["pressure_mpa"][1] == pytest.approx(1169.0, abs=1.0)   # Hertz p_max, theory §3.2
    assert d["window"]["velocity_mm_s"] == [200.0, 800.0]           # 400 mm/s x/ the default tolerance 2
    assert d["velocity_tolerance"] == 2.0 and d["swept"]["velocity_mm_s"] == [400.0, 400.0]
    cal = WearCalibration.load(out_json)                              # what report --calibration reads
    assert cal.kd == d["kd"] and list(cal.kd_ci95) == d["kd_ci95"]


def test_fit_velocity_flag_ignored_warning_names_the_flag(capsys, tmp_path, si3n4_csv):
    # the file records 400 mm/s: a --velocity outside it is ignored with a warning naming the flag
    args = ["fit", si3n4_csv, "--radius", "0.794", "--pin-material", "si3n4", "--disc-material", "si3n4",
            "--velocity", "100"]
    code, out, err = _run(capsys, args + ["--json", "--out", str(tmp_path / "fit.json")])
    assert code == 0, err
    d = json.loads(out)
    w = "--velocity 100 mm/s ignored: the data records 400..400 mm/s"
    assert w in d["warnings"] and d["window"]["velocity_mm_s"] == [200.0, 800.0]
    assert w in WearCalibration.load(tmp_path / "fit.json").warnings   # the file the command wrote
    code, out, _ = _run(capsys, args)
    assert code == 0 and f"warning: {w}" in out.splitlines()


def test_fit_te67_flat_pin_text_plot_and_load_override(capsys, tmp_path):
    fig = tmp_path / "fit.png"
    code, out, err = _run(capsys, ["fit", TE67_60, "--flat-pin-area", "28.27", "--plot", str(fig)])
    assert code == 0, err
    assert out.startswith("kD = ") and "tested window" in out and fig.stat().st_size > 1000
    code, out, err = _run(capsys, ["fit", TE67_60, "--flat-pin-area", "28.27", "--load", "80", "--json"])
    d = json.loads(out)
    # fit_kd says "load_n = 80 N ..." (test_calibrate); the command shows its flag, in JSON and text
    assert d["load_n"] == 80.0 and "--load 80 N overrides the file's load 59.841 N" in d["warnings"]
    assert not any(w.startswith("load_n") for w in d["warnings"])
    code, out, _ = _run(capsys, ["fit", TE67_60, "--flat-pin-area", "28.27", "--load", "80"])
    assert code == 0 and "warning: --load 80 N overrides the file's load 59.841 N" in out.splitlines()
    # With a flat pin, FN/A is the window pressure.
    assert d["window"]["pressure_mpa"] == pytest.approx([80 / 28.27] * 2)
    # An explicit load scales the flat-pin kD by F_file/F (h = kD F s / A).
    code, out2, _ = _run(capsys, ["fit", TE67_60, "--flat-pin-area", "28.27", "--json"])
    assert json.loads(out2)["kd"] * 59.841 == pytest.approx(d["kd"] * 80.0, rel=1e-6)


def test_fit_bootstrap_and_trim(capsys):
    code, out, err = _run(capsys, ["fit", TE67_60, "--flat-pin-area", "28.27", "--ci", "bootstrap",
                                   "--n-boot", "30", "--trim-run-in", "10%", "--json"])
    assert code == 0, err
    d = json.loads(out)
    assert "bootstrap" in d["ci_method"] and any("run-in trimmed" in w for w in d["warnings"])


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return str(p)


GOOD = "distance_mm,wear_mm,load_n,velocity_mm_s\n0,0,1,10\n100,0.001,1,10\n200,0.002,1,10\n300,0.003,1,10\n"
FLAT = ["--flat-pin-area", "1"]

# (id, file content or None for a missing file, extra args, text expected in the error line)
CASES = [
    ("missing-file", None, FLAT, "does not exist"),
    ("empty-file", "", FLAT, "is empty"),
    ("wrong-columns", "dist,depth\n0,0\n1,1\n2,2\n", FLAT + ["--format", "csv"], "missing column distance_mm"),
    ("undetectable", "dist,depth\n0,0\n1,1\n2,2\n", FLAT, "cannot tell the file format"),
    ("text-in-numbers", "distance_mm,wear_mm\n0,0\n1,0.x1\n2,2\n", FLAT, "is not a number"),
    ("nan-load-in-file", "distance_mm,wear_mm,load_n\n0,0,nan\n1,1,1\n2,2,1\n", FLAT, "load_n is empty, NaN"),
    ("nan-load-flag", GOOD, FLAT + ["--load", "nan"], "load must be finite"),
    ("negative-load", GOOD, FLAT + ["--load", "-5"], "load must be > 0"),
    ("negative-radius", GOOD, ["--radius", "-1", "--pin-material", "si3n4", "--disc-material", "si3n4"],
     "--radius must be > 0"),
    ("zero-area", GOOD, ["--flat-pin-area", "0"], "--flat-pin-area must be > 0"),
    ("unknown-material", GOOD, ["--radius", "1", "--pin-material", "unobtainium", "--disc-material", "steel"],
     "unknown material 'unobtainium'"),
    ("missing-disc-material", GOOD, ["--radius", "1", "--pin-material", "steel"], "disc: give a material name"),
    ("no-geometry", GOOD, [], "give --radius MM"),
    ("unknown-format", GOOD, FLAT + ["--format", "xlsx"], "unknown format 'xlsx'"),
    ("unknown-model", GOOD, FLAT + ["--model", "linear"], "unknown model 'linear'"),
    ("unknown-ci", GOOD, FLAT + ["--ci", "jackknife"], "unknown CI method"),
    ("bad-sarkar", GOOD, FLAT + ["--model", "sarkar", "--sarkar", "0.2,0.5"], "--sarkar needs three numbers"),
    ("sarkar-no-friction", GOOD, FLAT + ["--model", "sarkar"], "needs mu(s)"),
    ("distance-not-monotone", "distance_mm,wear_mm\n0,0\n5,1\n3,2\n9,3\n", FLAT + ["--load", "1", "--velocity", "1"],
     "not monotone"),
    ("swapped-columns", "distance_mm,wear_mm\n0,9\n1,6\n2,3\n3,0\n", FLAT + ["--load", "1", "--velocity", "1"],
     "wear decreases"),
    ("no-load-anywhere", "distance_mm,wear_mm\n0,0\n1,1\n2,2\n", FLAT + ["--velocity", "1"], "records no load"),
    ("no-velocity", "distance_mm,wear_mm\n0,0\n1,1\n2,2\n", FLAT + ["--load", "1"], "give --velocity"),
    ("bad-trim", GOOD, FLAT + ["--trim-run-in", "abc"], "--trim-run-in must be"),
    ("trim-too-long", GOOD, FLAT + ["--trim-run-in", "1000"], "fewer than 3 points remain"),
    ("bad-out-dir", GOOD, FLAT + ["--out", "/nonexistent-dir/x/fit.json"], "cannot write --out"),
    ("binary-file", "\x00\x01\x02" * 50, FLAT, "looks binary"),
    ("negative-velocity", "distance_mm,wear_mm,velocity_mm_s\n0,0,1\n1,1,-1\n2,2,1\n", FLAT + ["--load", "1"],
     "velocity_mm_s is negative"),
]


@pytest.mark.parametrize("name, content, extra, message", CASES, ids=[c[0] for c in CASES])
def test_fit_malformed_input(capsys, tmp_path, name, content, extra, message):
    path = str(tmp_path / "absent.csv") if content is None else _write(tmp_path, f"{name}.csv", content)
    code, out, err = _run(capsys, ["fit", path, *extra])
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("lifepredict fit: error: ") and message in lines[0], lines[0]


def test_good_corpus_file_is_accepted(capsys, tmp_path):
    """The base file of the corpus is itself valid: the failures above come from the change."""
    code, out, err = _run(capsys, ["fit", _write(tmp_path, "good.csv", GOOD), *FLAT, "--json"])
    assert code == 0, err
    assert json.loads(out)["kd"] == pytest.approx(1e-5, rel=1e-9)   # h = kD F s / A: 1e-3/(1*100)
    assert math.isfinite(json.loads(out)["rmse_mm"])


def test_bootstrap_refusal_names_the_parameter_and_the_cli_names_the_flag():
    """calibration.fit speaks in parameters (ci='profile'); the CLI shows its flag (--ci profile)."""
    import inspect

    from lifepredict.calibration import fit as fit_module
    from lifepredict.cli.common import flag_message
    from lifepredict.errors import InputError

    src = inspect.getsource(fit_module)
    assert "--ci" not in src and 'param="ci", value="profile"' in src
    exc = InputError("... the data do not determine kD (more data, or {param})", param="ci", value="profile")
    assert str(exc).endswith("(more data, or ci='profile')")
    assert flag_message(exc).endswith("(more data, or --ci profile)")
