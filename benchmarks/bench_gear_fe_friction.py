"""Does friction move the FE flank wear life, and does the fast model follow? (issue 22 item 1: "friction
0-0.8 where FE shows it matters")

    python benchmarks/bench_gear_fe_friction.py [--scenes A.toml B.toml ...] [--mu 0 0.3 0.8] [--positions 12]

For each stage of each scene, the converged FE flank wear life (``simulate_fe_wear``, kD 1e-8, the scene's
allowable wear) at each friction coefficient of ``--mu``, and its change against mu = 0: the FE tooth
pair carries Coulomb friction along each flank node's own sliding (fem/tooth_friction.py), so the normal
loads, and with them the Archard wear, feel the friction through the torque balance and the tooth
deflection. Beside it the fast model's life change (``gears.wear.simulate_wear(friction=mu)``: the torque
balance alone, ``gears.contact.friction_torque_factor``) and its wall time. Prints a table: scene:stage,
mu, FE life [rev], FE change, fast change, roughness, FE wall [s], fast wall [s], resident memory [MB].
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
    from lifepredict.gears.wear import simulate_wear

    print(f"{'scene:stage':44s} {'mu':>5s} {'FE life':>12s} {'FE chg':>8s} {'fast chg':>8s} {'roughness':>9s} "
          f"{'FE [s]':>7s} {'fast [s]':>8s} {'RSS [MB]':>8s}")
    for path in args.scenes:
        sc = load_scene(path)
        for st in sc.stages:
            base = fast_base = None
            for mu in args.mu:
                t0 = time.perf_counter()
                h = simulate_fe_wear(sc, st, 1e-8, sc.allowable_wear_mm, friction=mu, n_positions=args.positions)
                wall = time.perf_counter() - t0
                t0 = time.perf_counter()
                fast = simulate_wear(st.geometry, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2,
                                     1e-8, (st.meshes_per_input_rev1, st.meshes_per_input_rev2), sc.allowable_wear_mm,
                                     friction=mu).life_revolutions
                fast_wall = time.perf_counter() - t0
                base = h.life_revolutions if base is None else base
                fast_base = fast if fast_base is None else fast_base
                rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
                print(f"{path.stem + ':' + st.name:44s} {mu:5.2f} {h.life_revolutions:12.6g} "
                      f"{100.0 * (h.life_revolutions / base - 1.0):+7.2f}% {100.0 * (fast / fast_base - 1.0):+7.2f}% "
                      f"{h.load_roughness:9.3f} {wall:7.1f} {fast_wall:8.2f} {rss:8.0f}", flush=True)


if __name__ == "__main__":
    main()
