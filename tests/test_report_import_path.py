"""What a report on the gear surrogate loads: neither matplotlib nor pandas (the speed design of issue 22).

The report's figures are SVG written by ``lifepredict.report.svgplot`` and the model's modules import
pandas lazily (``lifepredict.lazy.LazyModule``); together the two imports were 0.9-1.5 s of the report's
2 s budget (benchmarks/bench_report_surrogate.py). The check runs the report in a fresh interpreter and
lists the loaded modules; it bites when either comes back (shown on the GIWM plot, which draws a PNG with matplotlib).
"""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

DATA = Path(__file__).resolve().parents[1] / "lifepredict" / "data"

PROBE = """
import json, sys
from lifepredict.cli import main
rc = main(sys.argv[1:])
print(json.dumps({"rc": rc, "loaded": sorted(m for m in ("pandas", "matplotlib") if m in sys.modules)}))
"""


def _loaded(argv, tmp_path):
    r = subprocess.run([sys.executable, "-c", PROBE, *argv], capture_output=True, text=True, check=True,
                       cwd=tmp_path)
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_a_surrogate_report_loads_neither_matplotlib_nor_pandas(tmp_path):
    out = _loaded(["report", str(DATA / "planetary_si3n4.toml"), "--calibration",
                   str(DATA / "si3n4_calibration.json"), "--force", "--at-hours", "0.2", "--out", str(tmp_path / "r")],
                  tmp_path)   # with the state at hours: its precision figure is SVG too
    assert out["rc"] == 0 and out["loaded"] == []
    payload = json.loads((tmp_path / "r" / "report.json").read_text())
    assert payload["method"]["extrapolation"] == "surrogate" and "at_hours" in payload   # the path this is about


def test_the_probe_sees_a_page_that_draws_with_matplotlib(tmp_path):
    out = _loaded(["giwm", "pin", "--load", "0.2", "--radius", "4.3", "--pin-material", "Si3N4", "--disc-material",
                   "Si3N4", "--kd", "1e-8", "--distance", "1000", "--plot", str(tmp_path / "g.png")], tmp_path)
    assert out["rc"] == 0 and "matplotlib" in out["loaded"]
