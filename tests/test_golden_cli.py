"""The CLI JSON of the referee's runs and the demo is the same as before the package was
re-laid out into layers (goldens recorded from the flat layout, tests/data/golden/).

Re-recorded on purpose (``python tests/test_golden_cli.py --record NAME``, with the reason in the
commit): demo.json when the worn pressure of the window check became the band pressure (theory
§8.8.1) and when the report's life moved to the gear wear surrogate (issue 11; the direct
simulation the demo used before is report_direct.json, whose life fields equal the earlier demo's);
demo.json and report_direct.json when report.json gained ``provenance`` (issue 23: version, date,
input sha256, methods; not compared: it holds the date) and the Pi_s reasons became a gear's words
(criterion.reasons; every number unchanged); demo.json and report_direct.json when a scene with
``operation.friction`` got the note that the tooth-pair mechanics are frictionless (issue 22; one more
warning, every number unchanged); demo.json when the shipped gear surrogate became the wide model trained on
the converged FE (issue 22: the demo's life -0.66 %, the model's band, trained_on, and what the life sets:
the sliding distance of the criterion and the stages' wear at it), and again when ``surrogate.trained_on`` said
how many adaptive rounds the build made (none: "the held-out targets held after it"; every number unchanged);
demo.json when the shipped model became the 80-run adaptive build scored on a draw no rule read (issue 22:
the demo's life +0.88 %, and what it sets as before); demo.json and report_direct.json when the tooth friction
(the scene's 0.5) entered the pairs' normal loads through the torque balance (issue 22, theory §8.4.1: the
demo's life -14.2 %, as the FE's at mu 0.5; the friction note's words; the unworn p_max, the criterion and the
stages' wear with it); demo.json when the shipped model was rebuilt on FE runs whose positions sample every zone
of constant pair count (issue 22: the demo's life -0.59 %, the model's band, and what the life sets as before);
demo.json when each surrogate stage got its model card's held-out figures in its regime (``held_out``, issue 22;
every number unchanged, the demo's regimes meet every target so no warning is added).

Numbers must agree to 1e-9 relative (the algorithms did not change; the tolerance only
absorbs BLAS summation order); strings, keys and list lengths exactly. Wall-clock timings and
the library versions (``versions``) are not compared, and paths are compared relative to the output folder and the repository.
"""
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = ROOT / "tests" / "data" / "golden"
SI = ["--pin-material", "si3n4", "--disc-material", "si3n4"]
TIMINGS = {"wall_s", "build_s", "solve_s", "seconds"}
#: Keys whose values describe the machine, not the result: present, never compared
VOLATILE = TIMINGS | {"versions", "provenance"}
RUNS = {
    "decide_point_b": ["decide", "--load", "0.2", "--radius", "0.794", *SI, "--kd", "13.5e-9", "--distance", "8.6"],
    "giwm_pin_a0": ["giwm", "pin", "--load", "0.2", "--radius", "0.794", *SI, "--kd", "13.5e-9", "--distance",
                    "1.0", "--step", "1.0"],
    "fe_contact_sphere_axi": ["fe", "contact", "--scene", "sphere-axi", "--load", "0.2", "--radius", "0.794", *SI],
    "demo": ["demo", "--out", "{out}"],
    # the direct Winkler simulation of the shipped planetary, which the demo used before the gear
    # surrogate became the report's default (issue 11): its life fields equal the old demo golden
    "report_direct": ["report", "<root>/lifepredict/data/planetary_si3n4.toml", "--calibration",
                      "<root>/lifepredict/data/si3n4_calibration.json", "--force", "--direct", "--out", "{out}"],
}


def differences(got, want, where="$"):
    if isinstance(want, dict):
        if not isinstance(got, dict) or set(got) != set(want):
            return [f"{where}: keys {sorted(got) if isinstance(got, dict) else type(got).__name__} != {sorted(want)}"]
        return [d for k in want if k not in VOLATILE for d in differences(got[k], want[k], f"{where}.{k}")]
    if isinstance(want, list):
        if not isinstance(got, list) or len(got) != len(want):
            return [f"{where}: list of {len(got) if isinstance(got, list) else got!r} != {len(want)}"]
        return [d for i, (g, w) in enumerate(zip(got, want)) for d in differences(g, w, f"{where}[{i}]")]
    if isinstance(want, float) and isinstance(got, (int, float)) and not isinstance(got, bool):
        ok = math.isclose(got, want, rel_tol=1e-9, abs_tol=1e-300)
        return [] if ok else [f"{where}: {got!r} != {want!r}"]
    return [] if got == want else [f"{where}: {got!r} != {want!r}"]


@pytest.mark.parametrize("name", sorted(RUNS))
def test_cli_json_identical_to_the_flat_layout(tmp_path, name):
    out = tmp_path / "out"
    args = [a.replace("{out}", str(out)).replace("<root>", str(ROOT)) for a in RUNS[name]]
    r = subprocess.run([sys.executable, "-m", "lifepredict", *args, "--json"], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout.replace(str(out), "<out>").replace(str(ROOT), "<root>"))
    want = json.loads((GOLDEN / f"{name}.json").read_text(encoding="utf-8"))
    diffs = differences(got, want)
    assert not diffs, "\n".join(diffs[:20])


if __name__ == "__main__":   # re-record a golden file: python tests/test_golden_cli.py --record NAME
    import argparse
    import tempfile

    ap = argparse.ArgumentParser()
    ap.add_argument("--record", required=True, choices=sorted(RUNS))
    name = ap.parse_args().record
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        args = [a.replace("{out}", str(out)).replace("<root>", str(ROOT)) for a in RUNS[name]]
        r = subprocess.run([sys.executable, "-m", "lifepredict", *args, "--json"], capture_output=True, text=True,
                           timeout=600, check=True)
        text = r.stdout.replace(str(out), "<out>").replace(str(ROOT), "<root>")
    (GOLDEN / f"{name}.json").write_text(json.dumps(json.loads(text)), encoding="utf-8")
    print(f"recorded {GOLDEN / (name + '.json')}")
