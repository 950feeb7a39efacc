"""lifepredict design: designs per second and the verification error of the fast model.

What is measured (wall clock, shared 2-core box, cold cache, --jobs 2):
  a 10 000-design grid on the shipped Si3N4 planetary stage with the shipped calibration,
  module 0.08..0.14 mm (4) x face width 0.3..0.8 mm (25) x input torque 0.2..2 N mm (25)
  x input speed 10 000 / 20 000 1/min (2) x material si3n4 / zro2 (2), target 0.2 h at P10.
  The fast path ("scaled", lifepredict.design.scaled_model) simulates each of the 4 distinct
  geometries directly once and scales the rest exactly; the worn-profile pressure (window
  check) is computed at 9 load nodes per geometry and interpolated, its error measured at
  the midpoints. Printed: time to evaluate the 10 000 designs, the whole run (selection,
  sensitivities, verification, files, HTML), and the error against the direct simulation
  (gears.life.predict_life, what `report` runs) of the top candidates (--verify 5) and of
  6 seeded random designs, plus the direct time per design.
"""
import random
import sys
import tempfile
import time

from lifepredict.design.model import DirectLifeModel
from lifepredict.design.sweep import Target, calibration_from_options, make_designs, read_base, run_design
from lifepredict.design.spec import parse_vary
from lifepredict.report.page import shipped_calibration_path, shipped_scene_path

VARY = ["scene.module_mm=0.08:0.14:4", "scene.face_width_mm=0.3:0.8:25", "operation.input_torque_n_mm=0.2:2.0:25",
        "operation.input_speed_rpm=10000:20000:2", "material=si3n4,zro2"]


def main(jobs: int = 2):
    cal = calibration_from_options(str(shipped_calibration_path()))   # design requires one, as report does
    gear = shipped_scene_path()
    with tempfile.TemporaryDirectory() as out:
        t = time.perf_counter()
        # the scaled model (what this benchmark measures; the default --method surrogate: bench_design_surrogate.py)
        p = run_design(gear, VARY, cal, out, Target(hours=0.2), "p10", verify_k=5, jobs=jobs, method="scaled")
        wall = time.perf_counter() - t
        import os

        print(f"load average during the run (1/5/15 min): {', '.join(f'{x:.1f}' for x in os.getloadavg())} "
              "on 2 cores")
        tm, m = p["timing"], p["method"]
        print(f"designs {p['designs']}  valid {p['valid']}  outside window {p['out_of_window']}  "
              f"feasible {p['feasible']}  geometries simulated directly {m['geometries']}")
        print(f"evaluate {tm['evaluate_s']:.1f} s = {tm['designs_per_s']:.0f} designs/s "
              f"({1e3 * tm['evaluate_s'] / p['designs']:.2f} ms per design)")
        print(f"whole run {wall:.1f} s: sensitivities {tm['select_sensitivity_s']:.1f} s, verification "
              f"{tm['verify_s']:.1f} s, files+html {tm['outputs_s']:.1f} s")
        print(f"worn-profile pressure interpolation (sampled at node midpoints and left-out nodes): limiting point <= "
              f"{m['max_pressure_interp_error']:.3g}, window share <= {m['max_share_interp_error']:.3g}; "
              f"{m['borderline_exact']} borderline designs computed exactly, {m['borderline_unresolved']} "
              "missing the target left interpolated")
        b = p["best"]
        if b:
            print("recommended: " + ", ".join(f"{v['key']}={b[v['key']]}" for v in p["varied"])
                  + f"  life P10 {b['life_hours']['p10']:.3g} h")
        print("\nverification of the top candidates (direct simulation):")
        print(f"{'design':60s} {'life err':>9} {'p_fin err':>9} {'share f/d':>12} {'window f/d':>10}")
        for r in p["verification"]["rows"]:
            pt = ", ".join(f"{k.split('.')[-1]}={v}" for k, v in r["point"].items())
            print(f"{pt[:60]:60s} {r['life_error']:9.1e} {r['limiting_p_final_error'] or 0:9.1e} "
                  f"{r['window_share_fast']:.3f}/{r['window_share_direct']:.3f} "
                  f"{str(r['in_window_fast'])[0]}/{str(r['in_window_direct'])[0]:>8}")
        # seeded random designs (not only the top): error and direct cost per design
        import pandas as pd

        df = pd.read_parquet(f"{out}/designs.parquet")
        base = read_base(gear)
        designs = make_designs(base, [parse_vary(v, base) for v in VARY])
        pick = random.Random(1).sample(range(len(designs)), 6)
        t = time.perf_counter()
        direct = DirectLifeModel(cal, n_jobs=jobs).predict([designs[i] for i in pick])
        dt = (time.perf_counter() - t) / len(pick) * jobs
        print("\nrandom designs:")
        errs, perrs, serrs, agree = [], [], [], True
        print(f"{'design':60s} {'p_fin err':>9} {'sampled':>8} {'share err':>9} {'sampled':>8}")
        for i, d in zip(pick, direct):
            f = df.iloc[i]
            errs.append(abs(f["life_cycles_p10"] / d.life_cycles_p10 - 1))
            perrs.append(abs(f["limiting_p_final_mpa"] / d.limiting_p_final_mpa - 1))
            serrs.append(abs(f["window_share"] - d.window_share))
            agree &= bool(f["in_window"]) == d.in_window
            pt = ", ".join(f"{k.split('.')[-1]}={v}" for k, v in designs[i].point.items())
            # realised error of this design against the error its geometry group sampled
            print(f"{pt[:60]:60s} {perrs[-1]:9.3f} {f['pressure_interp_error']:8.3f} {serrs[-1]:9.4f} "
                  f"{f['share_interp_error']:8.4f}")
        print(f"max life error {max(errs):.1e}, limiting worn-profile pressure {max(perrs):.3g}, window share "
              f"{max(serrs):.3g}, window verdicts agree: {agree}")
        print(f"direct simulation {dt:.2f} s per design per core -> 10 000 designs on {jobs} cores "
              f"~ {1e4 * dt / jobs / 60:.0f} min (fast path: {tm['evaluate_s']:.0f} s)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 2)
