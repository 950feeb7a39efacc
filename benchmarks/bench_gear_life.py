"""Gear life: run time vs error against problem size (flank nodes, traverse positions, jump tol).

Reference: the finest run (961 nodes, 481 positions, tol 0.0125). Prints one table per mesh
of the shipped Si3N4 planetary stage. Timings are wall clock on a shared 2-core machine.
"""
import time

from lifepredict.gears.wear import simulate_wear
from lifepredict.gears.geometry import load_scene

SIZES = [(61, 31, 0.2), (121, 61, 0.1), (241, 121, 0.05), (481, 241, 0.025), (961, 481, 0.0125)]


def run(st, nodes, positions, tol):
    t = time.perf_counter()
    h = simulate_wear(st.geometry, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2, 13.5e-9,
                      (st.meshes_per_input_rev1, st.meshes_per_input_rev2), 0.005, tol=tol, n_nodes=nodes,
                      n_positions=positions)
    return time.perf_counter() - t, h.life_revolutions, len(h.revolutions) - 1


def main():
    scene = load_scene("lifepredict/data/planetary_si3n4.toml")
    for st in scene.stages:
        rows = [(n, p, tol, *run(st, n, p, tol)) for n, p, tol in SIZES]
        ref = rows[-1][4]
        print(f"\n{st.name}: reference life {ref:.6g} input revolutions")
        print(f"{'nodes':>6} {'positions':>9} {'tol':>7} {'jumps':>6} {'time_s':>8} {'life':>12} {'rel_err':>9}")
        for n, p, tol, dt, life, jumps in rows:
            print(f"{n:6d} {p:9d} {tol:7.4f} {jumps:6d} {dt:8.3f} {life:12.6g} {abs(life / ref - 1):9.2e}")
    t = time.perf_counter()
    from lifepredict.report.page import run_demo_report
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        run_demo_report(d)
    print(f"\nfull demo report (2 meshes, plots, HTML/JSON/CSV): {time.perf_counter() - t:.2f} s")


if __name__ == "__main__":
    main()
