"""FE flank wear life against the number of FE mesh positions per base pitch (run time vs error).

    python benchmarks/bench_gear_fe_positions.py [--cases 4 8 18] [--positions 12 24 48]

The cases are design points of the gear surrogate's held-out FE design (the shipped card's
``provenance.holdout_parts``), each run as in the surrogate sweep (1 mm module, tol 0.05) with
``n_positions`` FE solves per mesh pass. Prints per run the life in wear time tau (eq. 8.29),
its change against the finest run, the worn load curve's roughness (``fe_wear.load_roughness``,
the resolution check; > ROUGHNESS_LIMIT: not resolved) and the wall time. Measured on this box
(docs/fe_wear.md, "Resolution in mesh positions").
"""
from __future__ import annotations

import argparse
import json
import time


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", type=int, nargs="+", default=[4, 8, 18])
    ap.add_argument("--positions", type=int, nargs="+", default=[12, 24, 48])
    args = ap.parse_args(argv)

    from lifepredict.gears.fe_wear import ROUGHNESS_LIMIT, simulate_fe_wear
    from lifepredict.gears.surrogate_build import design_from_parts, shipped_card_path
    from lifepredict.gears.surrogate_doe import case_of

    card = json.loads(shipped_card_path().read_text(encoding="utf-8"))
    design = design_from_parts(card["provenance"]["holdout_parts"])
    tol = card["provenance"]["build"]["tol"]
    print(f"{'case':>4} {'mesh':>8} {'z1/z2':>8} {'eps':>5} {'positions':>9} {'life tau':>10} {'vs finest %':>11} "
          f"{'roughness':>9} {'resolved':>8} {'wall s':>7}")
    for cid in args.cases:
        case = case_of(design.iloc[cid])
        scene, st = case.scene_and_stage()
        rows = []
        for n in sorted(args.positions):
            t0 = time.perf_counter()
            h = simulate_fe_wear(scene, st, case.kd, case.allowable_mm, tol=tol, n_positions=n)
            wall = time.perf_counter() - t0
            tau = case.kd * st.load_n_mm * st.meshes_per_input_rev1 * h.life_revolutions / case.module_mm
            rows.append((n, tau, h.load_roughness, wall))
        finest = rows[-1][1]
        for n, tau, rough, wall in rows:
            print(f"{cid:>4} {'internal' if case.internal else 'external':>8} {f'{case.z1}/{case.z2}':>8} "
                  f"{st.geometry.contact_ratio:5.2f} {n:>9} {tau:10.5g} {100 * (tau / finest - 1):11.2f} "
                  f"{rough:9.3f} {str(rough <= ROUGHNESS_LIMIT):>8} {wall:7.1f}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
