"""lifepredict design of a Latin hypercube on the gear surrogate, page included (issue 22: 10 000
designs <= 60 s; issue 23: 1 000 designs <= 15 s "with its page").

What is measured (wall clock, shared 2-core box, --jobs 2): ``run_design`` (what
``lifepredict design --samples N`` runs: the sweep, the selection, sensitivities, the
verification of the top 3 against report, designs.csv/.parquet, design.html, design.json) on a
micro Si3N4 spur pair (m 0.1, z 20/40, the pair of tests/test_design_surrogate.py) varying

    module 0.1..0.14 mm, face width 0.55..0.8 mm (input torque 0.3 N mm, allowable wear 8 um,
    20 000 1/min), pinion teeth 18..30, gear teeth 40..52, material si3n4 / zro2

(ranges inside the gear surrogate's envelope for all but ~0.6 % of the designs: load group
1e-5..1.2e-4 and allowable wear over load group >= 1000 on the shipped model; the designs outside
fall back to the scaled Winkler model, one direct run per module-and-teeth geometry, and are
counted). Two targets: 50 h (no design meets it: no recommendation, what the issue-22 figures
used) and 5 h (about a third meet it: a recommendation, its sensitivities and torque capacity,
the verification of the 3 best feasible designs). Each run twice: a cold result cache, then warm
(the geometry cache read back: no mesh pass). Then the same as a user runs it: the command
``python -m lifepredict --no-progress design ... --jobs J`` in a fresh process (the imports
included), cold (new --out, new --cache) and warm (new --out, the same --cache).

    python benchmarks/bench_design_lhs.py [N_SAMPLES] [JOBS]      (default 1000 2)

Since issue 23 a load or speed is a requirement, not a design variable: ``--samples`` refuses them
(a grid ``--vary`` of them is a capacity curve). They are therefore not sampled here; the scale-free
path treats them as it treats the module (no mesh pass per torque or speed). The issue-22 table with
torque and speed sampled as well (measured before that rule, same code path): 10 000 designs 50.7 s
cold, 16.0 s warm.

Measured (issue 23, branch des23, 1 000 designs, --jobs 2; "before" = ab7ac44, the code at the
start of that work, run with this script through PYTHONPATH):

Wall seconds, CPU seconds in parentheses where measured (the CLI: the command and the workers it
waited for; run_design: this process, so a lower bound where the old code ran on workers: those
rows are left without it). 50 h: no design meets the target (no recommendation); 5 h: 249 of 1 000
feasible, so a recommendation, its sensitivities, the torque capacity solved on the surrogate and
the verification of the 3 best against the direct simulation. Cold: new result cache; warm: the
same cache (no mesh pass). Runs interleaved before / after on this 2-core box shared with 2-3 other
helpers' FE runs (load average 2-7 on 2 cores: wall up to 2x CPU).

| code | run (UTC) | load avg | CLI 50 h cold | CLI 50 h warm | CLI 5 h cold | CLI 5 h warm | run_design 50 h cold | 50 h warm | 5 h cold | 5 h warm |
|---|---|---|---|---|---|---|---|---|---|---|
| before (ab7ac44) | 20:46 | 5.7-6.6 | 51.0 | 19.1 | 82.8 | 19.6 | 42.9 | 7.1 | 82.0 | 10.9 |
| before | 20:53 | 5.9-7.0 | 32.9 | 15.7 | 110.7 | 19.7 | 33.7 | 3.7 | 56.9 | 7.8 |
| before | 21:03 | 4.3-4.8 | 33.0 | 15.3 | 77.6 | 17.8 | 24.7 | 4.5 | 57.3 | 7.5 |
| before | 21:09 | 3.1-3.2 | 20.5 (20.6) | 6.0 (6.9) | 37.8 (46.5) | 13.1 (12.6) | 24.7 | 4.0 | 26.8 | 5.4 |
| before | 21:14 | 2.8-2.9 | 22.8 (22.4) | 7.7 (7.4) | 48.0 (47.5) | 10.9 (11.2) | 36.2 | 6.6 | 63.5 | 5.3 |
| after (2f25cfd: no in-process rule for the verification's direct runs yet) | 20:51 | 5.9-6.6 | 11.0 | 7.8 | 23.6 | 14.5 | 10.2 | 6.0 | 15.2 | 7.5 |
| after (8413ee0, final code) | 20:58 | 4.3-6.7 | 9.0 | 8.6 | 20.5 | 11.0 | 9.8 | 5.3 | 14.1 | 5.6 |
| after (final) | 21:01 | 4.3-4.8 | 11.6 | 9.4 | 15.9 | 9.1 | 10.6 | 5.0 | 15.8 | 7.0 |
| after (final) | 21:08 | 2.6-3.2 | **8.1** (6.0) | 6.8 (5.1) | **13.5** (9.8) | 7.4 (5.4) | 4.6 (4.6) | 2.7 (2.7) | 11.1 (11.0) | 6.7 (5.1) |
| after (final) | 21:12 | 1.9-2.8 | **10.0** (6.4) | 6.9 (4.7) | 18.9 (12.0) | 11.2 (7.4) | 10.8 (7.6) | 4.2 (2.9) | 13.9 (8.9) | 5.8 (4.0) |

(docs/performance.md, "design of 1 000 designs": what changed and where the time went.)
"""
from __future__ import annotations

import os
import subprocess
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
CAL = ("1.35e-8", "1:2000,100:1000", "1.2e-8:1.5e-8")   # kD, window, kD 95 % interval
TARGETS_H = (50.0, 5.0)


def _cpu_s(children: bool = False) -> float:
    """CPU seconds (user + system) of this process and its workers so far, or of its waited-for children
    (a command run by ``subprocess``, with the workers it waited for): on a shared box the wall time
    carries the other jobs' load, the CPU time does not."""
    import resource

    who = resource.RUSAGE_CHILDREN if children else resource.RUSAGE_SELF
    r = resource.getrusage(who)
    own = r.ru_utime + r.ru_stime
    if children:
        return own
    k = resource.getrusage(resource.RUSAGE_CHILDREN)   # loky workers are not waited for until exit: a lower bound
    return own + k.ru_utime + k.ru_stime


def _library_runs(gear: Path, tmp: str, samples: int, jobs: int) -> None:
    from lifepredict.design.sweep import Target, calibration_from_options, run_design

    cal = calibration_from_options(None, float(CAL[0]), CAL[1], CAL[2])
    print(f"{'target':>6} {'run':6s} {'designs':>7} {'feasible':>8} {'tooth geom.':>11} {'mesh passes':>11} "
          f"{'inside':>6} {'outside':>7} {'setup s':>7} {'evaluate s':>10} {'select+sens s':>13} {'verify s':>8} "
          f"{'outputs s':>9} {'whole run s':>11} {'CPU s':>6}")
    for hours in TARGETS_H:
        cache = Path(tmp, f"cache-{hours:g}")
        for run in ("cold", "warm"):
            t, c = time.perf_counter(), _cpu_s()
            p = run_design(gear, VARY, cal, Path(tmp, f"out-{hours:g}-{run}"), Target(hours=hours), "p10",
                           samples=samples, seed=0, verify_k=3, jobs=jobs, method="surrogate", cache_dir=cache)
            wall, cpu = time.perf_counter() - t, _cpu_s() - c
            m, tm = p["method"], p["timing"]
            print(f"{hours:5g}h {run:6s} {p['designs']:7d} {p['feasible']:8d} {m['surrogate_geometries']:11d} "
                  f"{m.get('mesh_passes', 0):11d} {m['inside_envelope']:6d} {m['outside_envelope']:7d} "
                  f"{tm['setup_s']:7.1f} {tm['evaluate_s']:10.1f} {tm['select_sensitivity_s']:13.1f} "
                  f"{tm['verify_s']:8.1f} {tm['outputs_s']:9.1f} {wall:11.1f} {cpu:6.1f}")


def _cli_runs(gear: Path, tmp: str, samples: int, jobs: int) -> None:
    vary = [a for v in VARY for a in ("--vary", v)]
    print(f"{'target':>6} {'run':6s} {'command wall s':>14} {'CPU s':>6}   (python -m lifepredict --no-progress design ..., "
          "a new process; CPU: it and its workers)")
    for hours in TARGETS_H:
        cache = Path(tmp, f"cli-cache-{hours:g}")
        for run in ("cold", "warm"):
            argv = [sys.executable, "-m", "lifepredict", "--no-progress", "design", str(gear), *vary,
                    "--samples", str(samples), "--seed", "0", "--target-hours", f"{hours:g}", "--kd", CAL[0],
                    "--window", CAL[1], "--kd-ci", CAL[2], "--jobs", str(jobs), "--verify", "3",
                    "--out", str(Path(tmp, f"cli-out-{hours:g}-{run}")), "--cache", str(cache)]
            t, c = time.perf_counter(), _cpu_s(children=True)
            r = subprocess.run(argv, capture_output=True, text=True, env={**os.environ, "OMP_NUM_THREADS": "1"})
            wall, cpu = time.perf_counter() - t, _cpu_s(children=True) - c
            if r.returncode != 0:
                raise SystemExit(f"design exited {r.returncode}: {r.stderr[-2000:]}")
            print(f"{hours:5g}h {run:6s} {wall:14.1f} {cpu:6.1f}")


def main(samples: int = 1000, jobs: int = 2) -> int:
    from lifepredict.design.spec import to_toml

    with tempfile.TemporaryDirectory() as tmp:
        gear = Path(tmp, "pair.toml")
        gear.write_text(to_toml(PAIR), encoding="utf-8")
        load0 = os.getloadavg()
        _library_runs(gear, tmp, samples, jobs)
        _cli_runs(gear, tmp, samples, jobs)
        print(f"load average (1/5/15 min) before / after: {', '.join(f'{x:.1f}' for x in load0)} / "
              f"{', '.join(f'{x:.1f}' for x in os.getloadavg())} on {os.cpu_count()} cores")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(*(int(a) for a in sys.argv[1:3])))
