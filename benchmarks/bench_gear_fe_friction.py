"""Does friction move the FE flank wear life? (issue 22 item 1: "friction 0-0.8 where FE shows it matters")

    python benchmarks/bench_gear_fe_friction.py [--scenes A.toml B.toml ...] [--mu 0 0.3 0.8] [--positions 12]

For each stage of each scene, the converged FE flank wear life (``simulate_fe_wear``, kD 1e-8, the scene's
allowable wear) at each friction coefficient of ``--mu``, and its change against mu = 0: the FE tooth
pair carries Coulomb friction along each flank node's own sliding (fem/tooth_friction.py), so the normal
loads, and with them the Archard wear, feel the friction through the tooth deflection. Prints a table:
scene:stage, mu, life [rev], change, roughness, wall [s], resident memory [MB].
Default scenes: the shipped planetary and the textbook steel pair (tests/data/spur_steel_m1_z20_40.toml).
"""
from __future__ import annotations

import argparse
import resource
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_SCENES = (ROOT / "lifepredict" / "data" / "planetary_si3n4.toml",
                  ROOT / "tests" / "data" / "spur_steel_m1_z20_40.toml")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", nargs="+", type=Path, default=list(DEFAULT_SCENES))
    ap.add_argument("--mu", nargs="+", type=float, default=[0.0, 0.3, 0.8])
    ap.add_argument("--positions", type=int, default=12)
    args = ap.parse_args(argv)

    from lifepredict.gears.fe_wear import simulate_fe_wear
    from lifepredict.gears.geometry import load_scene

    print(f"{'scene:stage':44s} {'mu':>5s} {'life [rev]':>12s} {'change':>8s} {'roughness':>9s} {'wall [s]':>8s} "
          f"{'RSS [MB]':>8s}")
    for path in args.scenes:
        sc = load_scene(path)
        for st in sc.stages:
            base = None
            for mu in args.mu:
                t0 = time.perf_counter()
                h = simulate_fe_wear(sc, st, 1e-8, sc.allowable_wear_mm, friction=mu, n_positions=args.positions)
                wall = time.perf_counter() - t0
                base = h.life_revolutions if base is None else base
                rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
                print(f"{path.stem + ':' + st.name:44s} {mu:5.2f} {h.life_revolutions:12.6g} "
                      f"{100.0 * (h.life_revolutions / base - 1.0):+7.2f}% {h.load_roughness:9.3f} {wall:8.1f} "
                      f"{rss:8.0f}", flush=True)


if __name__ == "__main__":
    main()
