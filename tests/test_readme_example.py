"""The README's Python API example runs as printed, and its numbers hold against independent values.

The code block under "## Python API" is extracted from README.md and executed from the project
root (as the README says). Checks:
* the fitted kD recovers the kD the record was generated with (13.5e-9, theory §3.4);
* Pi_s is eq. 3.15b evaluated here by hand, and near the dissertation's point B (0.009148);
* the life agrees with the golden direct report run (kD = 13.5e-9, another CI) through the scaling
  h(N; kD) = H(kD N) of eq. 8.26;
* the "prints" block in the README is what the code prints (to the printed digits).
"""
import contextlib
import io
import json
import math
import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
# the direct simulation of the shipped planetary (predict_life; the demo itself now uses the gear surrogate)
GOLDEN_DEMO = ROOT / "tests" / "data" / "golden" / "report_direct.json"
FLOAT = r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?"


def readme_blocks():
    text = README.read_text(encoding="utf-8")
    section = text[text.index("## Python API"):]
    section = section[:section.index("\n## ", 4)]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    printed = re.search(r"prints\s*\n\s*```\n(.*?)```", section, re.S).group(1)
    return code, printed


@pytest.fixture(scope="module")
def run():
    code, printed = readme_blocks()
    ns = {"__name__": "readme_example"}
    out = io.StringIO()
    cwd = os.getcwd()
    os.chdir(ROOT)  # the README runs it from the project root (relative scene path)
    try:
        with contextlib.redirect_stdout(out):
            exec(compile(code, str(README), "exec"), ns)
    finally:
        os.chdir(cwd)
    return ns, out.getvalue(), printed


def test_fit_recovers_the_generating_kd(run):
    ns, _, _ = run
    fit = ns["fit"]
    # The record is the GIWM at kD = 13.5e-9 plus 1 um Gaussian noise on ~23 um of wear at 500 m.
    # hw ~ sqrt(kD) once wear dominates, so d kD/kD = 2 d hw/hw: the standard error with 101
    # points is ~2 * (1/23.4) / sqrt(101) ~ 0.9 %; 5 % is > 5 standard errors.
    assert fit.kd == pytest.approx(13.5e-9, rel=0.05)
    lo, hi = fit.kd_ci95
    assert lo < 13.5e-9 < hi  # the 95 % interval covers the true value (fixed seed)


def test_pi_s_is_eq_3_15b_and_point_b(run):
    ns, _, _ = run
    d, fit = ns["d"], ns["fit"]
    ec = 1.0 / (2.0 * (1.0 - 0.24**2) / 304e3)          # eq. 3.1, Si3N4 on Si3N4 [MPa]
    pi_s = math.sqrt(0.2 / (ec**2 * 0.794 * fit.kd * 8.6))  # eq. 3.15b
    assert d.pi_s == pytest.approx(pi_s, rel=1e-12)
    # Pi_s ~ kD^-1/2: within 5 % of kD the published point B (0.009148; its Ec is rounded,
    # -0.17 %) is matched to ~3 %.
    assert d.pi_s == pytest.approx(0.009148, rel=0.03)
    assert d.method == "giwm"  # point B: axisymmetric wear, the global model is enough


def test_life_scales_with_kd_like_the_golden_demo(run):
    ns, _, _ = run
    life = ns["life"]
    demo = json.loads(GOLDEN_DEMO.read_text(encoding="utf-8"))
    # Same scene, another kD and CI. Life revolutions = N_sim(kD) kD / kD_q (eq. 8.26, 8.27) with
    # N_sim(kD) kD independent of kD (the wear law is linear in kD and the cycle jumps scale with
    # it), so N_q kD_q must agree to rounding (1e-6 leaves room for summation order only).
    mine = life.life_revolutions["p50"] * life.kd_quantiles["p50"]
    golden = demo["life_cycles"]["p50"] * demo["kd_quantiles"]["p50"]
    assert mine == pytest.approx(golden, rel=1e-6)
    h = life.life_hours
    assert h["p10"] < h["p50"] < h["p90"]
    # the shipped stage runs where the test ran (its scene's comments): a calibrated life
    assert not life.forced and life.window.limiting_point_inside
    assert not any("EXTRAPOLATED" in w for w in life.warnings)
    assert life.limiting.gear == demo["limiting"]["gear"]


def test_readme_prints_what_the_code_prints(run):
    _, out, printed = run
    got, shown = out.strip().splitlines(), printed.strip().splitlines()
    assert len(got) == len(shown)
    for g, s in zip(got, shown):
        assert re.sub(FLOAT, "#", g) == re.sub(FLOAT, "#", s), (g, s)
        # the README shows 3-4 significant digits: equal to half a unit of the last one
        for a, b in zip(re.findall(FLOAT, g), re.findall(FLOAT, s)):
            assert float(a) == pytest.approx(float(b), rel=5e-3), (g, s)


def designer_session():
    """The commands of the README's "typical session of a designer" block, one string each."""
    text = README.read_text(encoding="utf-8")
    section = text[text.index("A typical session of a designer"):]
    block = re.search(r"```bash\n(.*?)```", section, re.S).group(1)
    lines = block.replace("\\\n", " ").splitlines()
    return [ln.strip() for ln in lines if ln.strip() and not ln.lstrip().startswith("#")]


def test_the_designer_walkthrough_as_written_ends_in_a_calibrated_life(tmp_path, capsys):
    """fit, decide, report as the README prints them, on a mytest.csv of the Si3N4 test (theory
    §3.4: 200 mN, 0.794 mm pin, 500 m, GIWM at 13.5e-9 plus the rig's 1 um noise): the report
    gives a life inside the window, with no EXTRAPOLATED mark anywhere in report.json."""
    import shlex

    import numpy as np

    from lifepredict.calibration.readers import WearTest, write_csv_test
    from lifepredict.cli import main
    from lifepredict.physics import giwm

    ec = 1.0 / (2.0 * (1.0 - 0.24**2) / 304e3)
    c = giwm.pin_wear(0.2, 0.794, ec, 13.5e-9, 500e3, step_mm=5e3)
    y = c.wear_depth_mm + np.random.default_rng(1).normal(0.0, 1e-3, len(c.distance_mm))
    write_csv_test(WearTest(c.distance_mm, y), tmp_path / "mytest.csv")   # no load, no speed: the flags give them
    (tmp_path / "lifepredict").mkdir()
    (tmp_path / "lifepredict" / "data").symlink_to(ROOT / "lifepredict" / "data")   # the README's relative path
    commands = designer_session()
    assert [shlex.split(c)[1] for c in commands] == ["fit", "decide", "report"]
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        for cmd in commands:
            argv = shlex.split(cmd)
            assert argv[0] == "lifepredict"
            code = main(argv[1:])
            assert code == 0, (cmd, capsys.readouterr().err)
    finally:
        os.chdir(cwd)
    report = json.loads((tmp_path / "report" / "report.json").read_text(encoding="utf-8"))
    assert report["window"]["limiting_point_inside"] and not report["forced"] and not report["refused"]
    assert "EXTRAPOLATED" not in json.dumps(report)
    assert report["life_hours"]["p50"] > 0
