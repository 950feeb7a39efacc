"""FE flank wear life against the number of FE mesh positions per base pitch (run time vs error).

    python benchmarks/bench_gear_fe_positions.py [--cases 4 8 18] [--draw reported|stop|friction] [--frictionless]
        [--scenes GEAR.toml ...] [--positions 12 24 48] [--mesh-size 0.15] [--allowable MM] [--winkler]
        [--deposit nominal|band|contact] [--controller rates|profile] [--gap pair|profile]

The cases are design points of one of the shipped gear surrogate's held-out draws (``--draw``: the card's
``holdout``, the stop rule's ``adaptive.stop_holdout`` or the ``friction_holdout``; a case is its
``case_id``, ``surrogate_adaptive.holdout_design``; ``--frictionless``: at mu = 0), each run as in the
surrogate sweep (1 mm module, tol 0.05) with
``n_positions`` FE solves per mesh pass; ``--scenes``: also every stage of these scene files
(their own module, material and kD of 1e-8 to their allowable wear). Prints per run the life in wear time tau (eq. 8.29),
its change against the finest run, the worn load curve's roughness (``fe_wear.load_roughness``,
the resolution check; > ROUGHNESS_LIMIT: not resolved), the wall time and the peak resident memory of
the process so far. Measured on this box (docs/fe_wear.md, "Resolution in mesh positions";
docs/performance.md, "FE flank wear: positions"). Each run at a fixed position count (adaptive
positions off), with the default deposit and jump control of ``FEMeshWear`` / ``simulate_fe_wear``
unless ``--deposit`` / ``--controller`` are given. ``--lean`` is kept for old command lines: the
position models are condensed (contact operator only) by default since issue 21 item 5.
``--winkler``: also the direct (Winkler) simulation's life and the FE/Winkler ratio.
"""
from __future__ import annotations

import argparse
import json
import time


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", type=int, nargs="*", default=[4, 8, 18])
    ap.add_argument("--draw", choices=["reported", "stop", "friction"], default="reported")
    ap.add_argument("--frictionless", action="store_true", help="run the draw's designs at mu = 0")
    ap.add_argument("--scenes", nargs="*", default=[])
    ap.add_argument("--positions", type=int, nargs="+", default=[12, 24, 48])
    ap.add_argument("--mesh-size", type=float, default=0.15)
    ap.add_argument("--lean", action="store_true")
    ap.add_argument("--allowable", type=float, default=None, help="allowable wear [mm] of the --scenes runs")
    ap.add_argument("--winkler", action="store_true")
    ap.add_argument("--deposit", default=None, help="FEMeshWear deposit (default: FEMeshWear's)")
    ap.add_argument("--controller", default=None, help="simulate_fe_wear controller (default: its own)")
    ap.add_argument("--gap", default=None, help="FEMeshWear gap offset, pair|profile (default: FEMeshWear's)")
    args = ap.parse_args(argv)
    import resource

    from lifepredict.gears.fe_wear import ROUGHNESS_LIMIT, FEMeshWear, simulate_fe_wear
    from lifepredict.gears.wear import simulate_wear

    cls = FEMeshWear
    fe_opts = {"deposit": args.deposit} if args.deposit else {}
    if args.gap:
        fe_opts["gap"] = args.gap
    sim_opts = {"controller": args.controller} if args.controller else {}
    from dataclasses import replace

    from lifepredict.gears.surrogate_adaptive import holdout_design
    from lifepredict.gears.surrogate_build import shipped_card_path
    from lifepredict.gears.surrogate_doe import case_of

    card = json.loads(shipped_card_path().read_text(encoding="utf-8"))
    design = holdout_design(card, args.draw)
    tol = card["adaptive"]["settings"]["tol"] if "adaptive" in card else card["provenance"]["build"]["tol"]
    print(f"{'case':>4} {'mesh':>8} {'z1/z2':>8} {'eps':>5} {'positions':>9} {'life tau':>10} {'vs finest %':>11} "
          f"{'roughness':>9} {'resolved':>8} {'wall s':>7}")
    runs = []
    for cid in args.cases:
        case = case_of(design.iloc[cid])
        if args.frictionless:
            case = replace(case, friction=0.0)
        runs.append((str(cid), *case.scene_and_stage(), case.kd, case.allowable_mm, case.module_mm))
    from pathlib import Path

    from lifepredict.gears.geometry import load_scene

    for path in args.scenes:
        sc = load_scene(path)
        for st in sc.stages:
            runs.append((f"{Path(path).stem}:{st.name}", sc, st, 1e-8, args.allowable or sc.allowable_wear_mm,
                         sc.module_mm))
    for label, scene, st, kd, allow, m in runs:
        rows = []
        for n in sorted(args.positions):
            t0 = time.perf_counter()
            fw = cls(scene, st, n_positions=n, mesh_size=args.mesh_size, friction=st.friction, **fe_opts)
            h = simulate_fe_wear(scene, st, kd, allow, tol=tol, model=fw, **sim_opts)
            wall = time.perf_counter() - t0
            tau = kd * st.load_n_mm * st.meshes_per_input_rev1 * h.life_revolutions / m
            rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6
            rows.append((n, tau, h.load_roughness, wall, len(h.passes)))
            print(f"  {label}: {n} positions: tau {tau:.5g}, roughness {h.load_roughness:.3f}, {wall:.1f} s, "
                  f"peak RSS {rss:.2f} GB", flush=True)
            del fw, h
        finest = rows[-1][1]
        ratio = ""
        if args.winkler:
            w = simulate_wear(st.geometry, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2, kd,
                              (st.meshes_per_input_rev1, st.meshes_per_input_rev2), allow, tol=tol)
            ratio = f" Winkler tau {kd * st.load_n_mm * st.meshes_per_input_rev1 * w.life_revolutions / m:.5g}"
        g = st.geometry
        for i, (n, tau, rough, wall, jumps) in enumerate(rows):
            step = f" vs previous {100 * (tau / rows[i - 1][1] - 1):+.2f} %" if i else ""
            print(f"{label:>4} {'internal' if g.internal else 'external':>8} "
                  f"{f'{st.gear1.teeth}/{st.gear2.teeth}':>8} {g.contact_ratio:5.2f} {n:>9} {tau:10.5g} "
                  f"{100 * (tau / finest - 1):11.2f} {rough:9.3f} {str(rough <= ROUGHNESS_LIMIT):>8} {wall:7.1f}"
                  f" jumps {jumps}{step}{ratio if i == len(rows) - 1 else ''}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
