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
    assert life.forced and any("EXTRAPOLATED" in w for w in life.warnings)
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
