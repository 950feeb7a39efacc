"""lifepredict design of a 10 000-design Latin hypercube on the gear surrogate, page included.

What is measured (wall clock, shared 2-core box, --jobs 2): ``run_design`` (what
``lifepredict design --samples 10000`` runs: the sweep, the selection, sensitivities, the
verification of the top 3 against report, designs.csv/.parquet, design.html, design.json) on a
micro Si3N4 spur pair (m 0.1, z 20/40, the pair of tests/test_design_surrogate.py) varying

    module 0.1..0.14 mm, face width 0.55..0.8 mm (input torque 0.3 N mm, allowable wear 8 um,
    20 000 1/min), pinion teeth 18..30, gear teeth 40..52, material si3n4 / zro2

(ranges inside the gear surrogate's envelope for all but ~0.1 % of the designs: load group
1e-5..1.2e-4 and allowable wear over load group >= 1000 on the shipped model, a 12x span of the
load group at most, where these ranges alone move it ~20x; the designs outside fall back to the
scaled Winkler model, one direct run of ~1-2 s per module-and-teeth geometry, and are counted). Run
twice: a cold result cache, then warm (the geometry cache read back: no mesh pass). Printed: a
table of designs, tooth geometries, unworn mesh passes computed, inside / outside the envelope,
evaluation and whole-run seconds, and the page / files share.

    python benchmarks/bench_design_lhs.py [N_SAMPLES] [JOBS]

Since issue 23 a load or speed is a requirement, not a design variable: ``--samples`` refuses them
(a grid ``--vary`` of them is a capacity curve). They are therefore not sampled here; the scale-free
path treats them as it treats the module (no mesh pass per torque or speed). The issue-22 table with
torque and speed sampled as well (measured before that rule, same code path): 10 000 designs 50.7 s
cold, 16.0 s warm.
"""
from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

PAIR = {"scene": {"kind": "pair", "module_mm": 0.1, "pressure_angle_deg": 20.0, "face_width_mm": 0.5,
                  "allowable_wear_mm": 0.008},
        "operation": {"input_torque_n_mm": 0.3, "input_speed_rpm": 20000.0, "hours_per_day": 8.0,
                      "friction": 0.5, "friction_std": 0.05},
        "gears": {"pinion": {"teeth": 20, "profile_shift": 0.1, "material": "si3n4"},
                  "gear": {"teeth": 40, "profile_shift": 0.0, "material": "si3n4"}}}
VARY = ["scene.module_mm=0.1:0.14", "scene.face_width_mm=0.55:0.8", "gears.pinion.teeth=18:30",
        "gears.gear.teeth=40:52", "material=si3n4,zro2"]


def main(samples: int = 10_000, jobs: int = 2) -> int:
    from lifepredict.design.spec import to_toml
    from lifepredict.design.sweep import Target, calibration_from_options, run_design

    cal = calibration_from_options(None, 1.35e-8, "1:2000,100:1000", "1.2e-8:1.5e-8")
    with tempfile.TemporaryDirectory() as tmp:
        gear = Path(tmp, "pair.toml")
        gear.write_text(to_toml(PAIR), encoding="utf-8")
        cache = Path(tmp, "cache")
        cache.mkdir()
        print(f"{'run':6s} {'designs':>7} {'valid':>6} {'tooth geom.':>11} {'mesh passes':>11} {'inside':>6} "
              f"{'outside':>7} {'evaluate s':>10} {'select+sens s':>13} {'verify s':>8} {'outputs s':>9} "
              f"{'whole run s':>11}")
        for run in ("cold", "warm"):
            t = time.perf_counter()
            p = run_design(gear, VARY, cal, Path(tmp, f"out-{run}"), Target(hours=50.0), "p10", samples=samples,
                           seed=0, verify_k=3, jobs=jobs, method="surrogate", cache_dir=cache)
            wall = time.perf_counter() - t
            m, tm = p["method"], p["timing"]
            print(f"{run:6s} {p['designs']:7d} {p['valid']:6d} {m['surrogate_geometries']:11d} "
                  f"{m.get('mesh_passes', 0):11d} {m['inside_envelope']:6d} {m['outside_envelope']:7d} "
                  f"{tm['evaluate_s']:10.1f} {tm['select_sensitivity_s']:13.1f} {tm['verify_s']:8.1f} "
                  f"{tm['outputs_s']:9.1f} {wall:11.1f}")
        print(f"load average (1/5/15 min): {', '.join(f'{x:.1f}' for x in os.getloadavg())} on "
              f"{os.cpu_count()} cores; verification of the top 3 against report: max life error "
              f"{p['verification']['max_life_error']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(*(int(a) for a in sys.argv[1:3])))
