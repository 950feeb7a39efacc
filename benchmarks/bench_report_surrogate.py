"""Wall time of `lifepredict report` on the shipped planetary (or each --scene): gear surrogate vs direct Winkler.

    python benchmarks/bench_report_surrogate.py [--repeats 5] [--scene GEAR.toml ...]

Each run is a fresh process (imports, the life, five figures, the page), the two variants
interleaved so that the box's load hits both alike; the shipped Si3N4 calibration with --force
(the shipped example's limiting point slides below the tested window, docs/design.md; other materials
with --allow-material-mismatch: a timing, not a life to use). Prints
min / median / max per scene and variant and the life each gave. Issue 22 target: the surrogate report
<= 2 s for any design inside the model's envelope (issue 11's was 3 s).

Run it with Python's bytecode cache on, as an install has it: where PYTHONDONTWRITEBYTECODE is set (some
sandboxes do), every fresh process compiles the ~70 modules it imports again, +0.4 s a report here
(`env -u PYTHONDONTWRITEBYTECODE python benchmarks/bench_report_surrogate.py`).
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--scene", action="append", default=None, metavar="GEAR.toml",
                    help="scene to report on (repeat; default the shipped planetary)")
    args = ap.parse_args(argv)
    scenes = [Path(p) for p in (args.scene or [ROOT / "lifepredict" / "data" / "planetary_si3n4.toml"])]
    cal = ROOT / "lifepredict" / "data" / "si3n4_calibration.json"
    variants = {"surrogate": [], "direct": ["--direct"]}
    times = {(sc.name, k): [] for sc in scenes for k in variants}
    lives = {}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeats):
            for scene in scenes:
                for name, extra in variants.items():
                    out = Path(tmp) / name
                    cmd = [sys.executable, "-m", "lifepredict", "report", str(scene), "--calibration", str(cal),
                           "--force", "--allow-material-mismatch", "--out", str(out), "--json", *extra]
                    t0 = time.perf_counter()
                    r = subprocess.run(cmd, capture_output=True, text=True, check=True)
                    times[scene.name, name].append(time.perf_counter() - t0)
                    d = json.loads(r.stdout)
                    lives[scene.name, name] = (d["life_cycles"]["p50"], d["method"]["extrapolation"])
    print(f"{'scene':>28} {'variant':>10} {'min s':>7} {'median s':>9} {'max s':>7} {'P50 cycles':>12} "
          f"{'extrapolation':>14}")
    for (sc, name), t in times.items():
        print(f"{sc:>28} {name:>10} {min(t):7.2f} {statistics.median(t):9.2f} {max(t):7.2f} "
              f"{lives[sc, name][0]:12.6g} {lives[sc, name][1]:>14}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
