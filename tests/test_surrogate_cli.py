"""``lifepredict surrogate build|predict``: contract names, JSON keys, refusals, cache reuse."""
import contextlib
import io
import json
import math
import shutil

import pytest

from lifepredict.cli import main
from lifepredict.physics.giwm import pin_wear
from lifepredict.physics.materials import effective_modulus_mpa, get_material
from lifepredict.calibration.window import OperatingWindow, WearCalibration
from datapaths import TE67_DIR

CONTRACT_KEYS = {"cycles", "wear_depth_mm", "wear_depth_lo_mm", "wear_depth_hi_mm", "in_window", "warnings"}


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """A small GIWM-twin surrogate built through the CLI (8 cases, 2 jobs) carrying a calibration window."""
    root = tmp_path_factory.mktemp("cli")
    # Window of a 200 mN Si3N4 test at 400 mm/s (theory §3.4), generous in pressure.
    cal = WearCalibration(kd=13.5e-9, kd_ci95=(12e-9, 15e-9), window=OperatingWindow((1.0, 2000.0), (350.0, 450.0)),
                          model="sarkar")
    cal.save(root / "fit.json")
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["surrogate", "build", "--simulator", "giwm", "--cases", "8", "--jobs", "2", "--out", str(root / "model"),
                     "--calibration", str(root / "fit.json"), "--json"])
    assert code == 0, err.getvalue()
    return root, json.loads(out.getvalue()), err.getvalue()


def _run(capsys, argv):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_build_reports_and_a_rerun_uses_the_cache(built, capsys):
    root, first, log = built
    # --json silences every progress line (issue 23: a clean terminal), so the stderr log holds none
    assert first["n_run"] == 8 and first["n_cached"] == 0 and "case 8/8 done" not in log
    assert first["calibration_window"] == {"pressure_mpa": [1.0, 2000.0], "velocity_mm_s": [350.0, 450.0]}
    # the fitted kernel in scikit-learn's notation, as the saved model reads back
    from surrogate.persist import load_model

    assert first["kernel"] == str(load_model(first["model"]).gp_) and "Matern(length_scale=[" in first["kernel"]
    rerun = root / "rerun"
    shutil.copytree(root / "model", rerun)
    code, out, err = _run(capsys, ["surrogate", "build", "--simulator", "giwm", "--cases", "8", "--out", str(rerun),
                                   "--json"])
    second = json.loads(out)
    assert code == 0 and second["n_run"] == 0 and second["n_cached"] == 8
    assert second["table_hash"] == first["table_hash"]
    assert second["calibration_window"] is None  # built without --calibration: carries none


PREDICT = ["--load", "0.2", "--radius", "0.794", "--pin-material", "si3n4", "--disc-material", "si3n4",
           "--friction", "0.5", "--track-radius", "3", "--velocity", "400"]


def test_predict_json_contract_and_values(built, capsys):
    code, out, err = _run(capsys, ["surrogate", "predict", str(built[0] / "model"), *PREDICT, "--cycles", "2,20,200",
                                   "--calibration", str(built[0] / "fit.json"), "--json"])
    assert code == 0, err
    res = json.loads(out)
    assert CONTRACT_KEYS <= set(res)
    assert res["cycles"] == [2.0, 20.0, 200.0] and res["in_window"] is True
    # Against the simulator itself (Sarkar kD, eq. 2.36), at the same distances.
    ec = effective_modulus_mpa(get_material("si3n4"), get_material("si3n4"))
    kd_eff = 13.5e-9 * math.sqrt(1 + 3 * 0.5**2)
    spc = 2 * math.pi * 3
    for n, w, lo, hi in zip(res["cycles"], res["wear_depth_mm"], res["wear_depth_lo_mm"], res["wear_depth_hi_mm"]):
        truth = pin_wear(0.2, 0.794, ec, kd_eff, n * spc, step_mm=n * spc).final()["wear_depth_mm"]
        assert w == pytest.approx(truth, rel=0.03)  # the accuracy target
        assert lo <= w <= hi


def test_predict_refuses_outside_the_window_and_flags_when_allowed(built, capsys):
    base = ["surrogate", "predict", str(built[0] / "model"), *PREDICT[:-1], "900", "--cycles", "20", "--kd", "13.5e-9"]
    code, out, err = _run(capsys, base + ["--json"])
    assert code == 2 and out == ""
    assert "sliding velocity 900..900 mm/s is outside the tested window [350, 450] mm/s" in err
    assert len(err.strip().splitlines()) == 1
    code, out, err = _run(capsys, base + ["--json", "--allow-extrapolation"])
    res = json.loads(out)
    assert code == 0 and res["in_window"] is False
    assert any(w.startswith("EXTRAPOLATED: sliding velocity") for w in res["warnings"])
    code, out, _ = _run(capsys, base + ["--allow-extrapolation"])
    assert "in window: NO" in out and "warning: EXTRAPOLATED" in out


def test_predict_input_errors(built, capsys):
    model = str(built[0] / "model")
    code, _, err = _run(capsys, ["surrogate", "predict", model, *PREDICT, "--cycles", "10,-3", "--kd", "1e-8"])
    assert code == 2 and "--cycles" in err
    code, _, err = _run(capsys, ["surrogate", "predict", model, *PREDICT, "--cycles", "10"])
    assert code == 2 and "--kd" in err
    code, _, err = _run(capsys, ["surrogate", "predict", str(built[0] / "nope"), *PREDICT, "--cycles", "10", "--kd", "1e-8"])
    assert code == 2 and "no surrogate model" in err


def test_fe_is_the_default_simulator_with_an_optional_giwm_low_fidelity(tmp_path, capsys):
    """Two fast FE cases (coarse settings) + 4 GIWM cases: the JSON says what was run."""
    code, out, err = _run(capsys, ["surrogate", "build", "--cases", "2", "--jobs", "2", "--fe-mesh-size", "0.1",
                                   "--fe-tolerance", "0.03", "--low-fidelity", "giwm", "--low-cases", "4",
                                   "--out", str(tmp_path / "fe"), "--json"])
    assert code == 0, err
    res = json.loads(out)
    assert res["simulator"] == "fe" and res["n_run"] == 2 and res["n_rows"] == 22
    assert res["low_fidelity"]["simulator"] == "giwm" and res["low_fidelity"]["n_cases"] == 4
    assert res["envelope"]["friction"] == [0.0, 0.0]  # FE answers friction 0 only (for now)
    prov = json.loads((tmp_path / "fe" / "provenance.json").read_text())
    assert prov["simulator"] == "fe" and prov["solver_settings"]["fe_mesh_size"] == 0.1
    code, _, err = _run(capsys, ["surrogate", "build", "--cases", "0", "--out", str(tmp_path / "x")])
    assert code == 2 and "--cases" in err


def test_predict_defaults_to_the_shipped_model(capsys):
    """MODEL omitted or 'default': the FE-trained model of surrogate/data with its Si3N4 window."""
    args = ["--load", "0.2", "--radius", "0.794", "--pin-material", "si3n4", "--disc-material", "si3n4",
            "--friction", "0", "--track-radius", "3", "--velocity", "400", "--cycles", "100,1000", "--kd", "13.5e-9",
            "--json"]
    code, out, err = _run(capsys, ["surrogate", "predict", *args])
    assert code == 0, err
    omitted = json.loads(out)
    code, out, err = _run(capsys, ["surrogate", "predict", "default", *args])
    named = json.loads(out)
    assert code == 0 and omitted == named
    assert CONTRACT_KEYS <= set(named) and named["in_window"] is True
    assert named["model"].endswith("default_surrogate.skops")
    # Issue 11 item 4: the measured Si3N4 friction (~0.5) is inside the shipped envelope (mu 0..1,
    # the 3D frictional FE sweep). Sarkar's kD_eff = kD sqrt(1 + 3 mu^2) (eq. 2.36) at mu = 0.5
    # is sqrt(1.75) kD, so in the wear-dominated runs here (h ~ sqrt(kD_eff), eq. 3.14) the depth
    # grows by 1.75^0.25 = 1.150; the elastic correction (the FE's, < 1 % between the two FE
    # models at mu 0 and mu > 0, docs/surrogate.md) is the tolerance: 2 %.
    rough = list(args)
    rough[rough.index("--friction") + 1] = "0.5"
    code, out, err = _run(capsys, ["surrogate", "predict", *rough])
    assert code == 0, err
    res = json.loads(out)
    assert res["in_window"] is True
    for h, h0 in zip(res["wear_depth_mm"], named["wear_depth_mm"]):
        assert h / h0 == pytest.approx(1.75**0.25, rel=0.02)
    rough[rough.index("--friction") + 1] = "1.2"
    code, _, err = _run(capsys, ["surrogate", "predict", *rough])
    assert code == 2 and "friction coefficient 1.2..1.2 is outside the training envelope [0, 1]" in err


def test_predict_of_the_calibrating_si3n4_test_is_inside_its_window(capsys):
    """`surrogate predict` of the shipped Si3N4 calibration's own test (200 mN, 500 m on a 3 mm
    track, 400 mm/s) with that calibration: inside (it was refused before issue 13 item 6).

    500 m on a 3 mm track is 26 525.82 revolutions; the user states 26 526 whole revolutions
    (500.0033 m), whose GIWM end pressure is 3.3e-6 below the window's edge: inside the 1e-5
    edge tolerance (WINDOW_RTOL: half a revolution of quantisation). A test 0.3 % longer
    (26 600 revolutions) is outside, and the message shows the digits that differ.
    """
    import math

    from surrogate.build import DEFAULT_CALIBRATION

    cycles = 5e5 / (2 * math.pi * 3.0)
    args = ["--load", "0.2", "--radius", "0.794", "--pin-material", "si3n4", "--disc-material", "si3n4",
            "--friction", "0", "--track-radius", "3", "--velocity", "400", "--calibration", str(DEFAULT_CALIBRATION),
            "--json"]
    code, out, err = _run(capsys, ["surrogate", "predict", *args, "--cycles", repr(cycles)])
    assert code == 0, err
    res = json.loads(out)
    assert res["in_window"] is True and not any(w.startswith("EXTRAPOLATED") for w in res["warnings"])
    code, out, err = _run(capsys, ["surrogate", "predict", *args, "--cycles", "26526"])
    assert code == 0, err
    assert json.loads(out)["in_window"] is True
    code, out, err = _run(capsys, ["surrogate", "predict", *args, "--cycles", "26600"])
    assert code == 2
    assert "is outside the tested window" in err and "contact pressure" in err


def test_predict_flat_pin_from_a_te67_fit(tmp_path, capsys):
    """End to end: 'lifepredict fit' on the TE67 PPS 60 N export as a flat pin, then 'surrogate predict
    --geometry flat' at the 100 N test's load: pressure FN/A outside the one-load window -> refused,
    flagged when allowed; the answer is the closed form kD FN s / A (eq. 2.35), area from the fit."""
    from pathlib import Path

    te67 = TE67_DIR / "PPS_60N_1.tsv"
    code, _, err = _run(capsys, ["fit", str(te67), "--flat-pin-area", "28.27", "--out", str(tmp_path / "fit.json")])
    assert code == 0, err
    fit = WearCalibration.load(tmp_path / "fit.json")
    args = ["surrogate", "predict", "--geometry", "flat", "--friction", "0", "--track-radius", "22",
            "--velocity", "150", "--cycles", "100,1000", "--calibration", str(tmp_path / "fit.json"), "--json"]
    code, out, err = _run(capsys, [*args, "--load", str(fit.load_n)])
    res = json.loads(out)
    assert code == 0 and res["in_window"] is True and CONTRACT_KEYS <= set(res)
    assert res["area_mm2"] == 28.27 and res["ec_mpa"] is None and res["pi_s"] == [None, None]
    s = [n * 2 * math.pi * 22 for n in res["cycles"]]
    assert res["wear_depth_mm"] == pytest.approx([fit.kd * fit.load_n * x / 28.27 for x in s], rel=1e-12)
    assert res["wear_depth_lo_mm"] == res["wear_depth_mm"] == res["wear_depth_hi_mm"]
    code, out, err = _run(capsys, [*args, "--load", "98.1"])
    assert code == 2 and "contact pressure 3.47..3.47 MPa is outside the tested window [2.117, 2.117] MPa" in err
    code, out, err = _run(capsys, [*args, "--load", "98.1", "--allow-extrapolation"])
    res = json.loads(out)
    assert code == 0 and res["in_window"] is False and all(res["extrapolated"])
    assert res["wear_depth_mm"][1] == pytest.approx(fit.kd * 98.1 * s[1] / 28.27, rel=1e-12)
    code, _, err = _run(capsys, [*args[:-3], "--load", "60", "--kd", "1e-7", "--json"])  # no calibration: no area
    assert code == 2 and "--pin-area" in err
    code, _, err = _run(capsys, ["surrogate", "predict", *PREDICT[2:], "--load", "0.2", "--cycles", "10",
                                 "--kd", "1e-8", "--pin-area", "3"])
    assert code == 2 and "--geometry flat" in err
