"""Benchmark of the FE Wear-Processor: run time vs error, and the theory §6 runs end to end.

Prints tables (timings are wall clock on a shared 2-core machine: noisy).
  1. pin-on-disc Si3N4 200 mN (theory §6.2, axisymmetric, friction 0) to 71.36 mm: the default run
     against the GIWM, then run time vs error (step tolerance x mesh size) against a converged
     reference (mesh size 0.025, tolerance 1e-3). Target: <= 30 s.
  2. ring-on-ring (theory §6.1), 6e5 rotations: the default run, then run time vs error against a
     converged reference (mesh size 0.05, tolerance 1e-3). Target: <= 30 s. Then the worn-profile
     re-mesh (default) against the gap-offset (small-slope) approximation, and with more re-meshes.
  3. the whole 500 m Si3N4 test at 200 mN (default settings) next to the GIWM: table, CSV and PNG
     in benchmarks/out/ (fe_wear_500m.csv, fe_wear_500m.png). Target: <= 5 min.
"error" columns: relative error of the final pin (ring: total) wear depth and of the final
contact radius (ring: half width) against the reference.
Usage: python benchmarks/bench_fe_wear.py [--quick] [--only pod|ring|500m]
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from fem.wear_scenes import build_wear_run, load_scene
from lifepredict.physics.giwm import pin_wear

OUT = Path(__file__).resolve().parent / "out"


def run(sc, tol=None, n_out=11):
    r = build_wear_run(sc, tolerance=tol)
    t = time.perf_counter()
    h = r.processor.run(sc.distance_mm, n_out=n_out)
    return h, time.perf_counter() - t


def giwm_curve(sc, s):
    g = pin_wear(sc.load_n, sc.pin_radius_mm, sc.ec_mpa, sc.kd_pin, sc.distance_mm,
                 step_mm=sc.distance_mm / 2000)
    return np.interp(s, g.distance_mm, g.wear_depth_mm)


def pin_table(sc, h, wall, title):
    s = np.array(h.distance_mm)
    giwm = giwm_curve(sc, s)
    fe = np.array(h.max_wear_mm["pin"])
    print(f"\n{title}: wall {wall:.1f} s, {h.contact_solves} contact solves, {h.remeshes} re-meshes, "
          f"{h.steps} steps ({h.rejected_steps} rejected)")
    print(f"{'s [mm]':>10} {'FE pin [nm]':>12} {'GIWM [nm]':>10} {'FE-GIWM [nm]':>13} {'disc [nm]':>10} "
          f"{'a [um]':>8} {'p_max [MPa]':>11}")
    for i in range(len(s)):
        print(f"{s[i]:10.5g} {fe[i] * 1e6:12.2f} {giwm[i] * 1e6:10.2f} {(fe[i] - giwm[i]) * 1e6:13.2f} "
              f"{h.max_wear_mm['disc'][i] * 1e6:10.3f} {h.contact_radius_mm[i] * 1e3:8.2f} {h.max_pressure_mpa[i]:11.1f}")
    return s, fe, giwm


def convergence(scene, base, meshes, tols, ref_mesh, ref_tol, wear_of):
    ref, wall_ref = run(load_scene(scene, mesh_size=ref_mesh, **base), tol=ref_tol, n_out=2)
    print(f"\n{scene}: run time vs error; reference mesh {ref_mesh:g}, tol {ref_tol:g}: {wall_ref:.1f} s, "
          f"{ref.contact_solves} solves, {ref.remeshes} re-meshes")
    print(f"{'mesh':>6} {'tol':>7} {'wall [s]':>9} {'solves':>7} {'remesh':>7} {'wear err':>9} {'a err':>9}")
    rows = []
    for mesh in meshes:
        for tol in tols:
            try:
                h, wall = run(load_scene(scene, mesh_size=mesh, **base), tol=tol, n_out=2)
            except Exception as exc:  # noqa: BLE001 - a failing configuration is a result of the table
                print(f"{mesh:6.3f} {tol:7.3f}   failed: {type(exc).__name__}: {str(exc)[:80]}")
                continue
            ew = wear_of(h) / wear_of(ref) - 1
            ea = h.contact_radius_mm[-1] / ref.contact_radius_mm[-1] - 1
            rows.append((mesh, tol, wall, h.contact_solves, h.remeshes, ew, ea))
            print(f"{mesh:6.3f} {tol:7.3f} {wall:9.2f} {h.contact_solves:7d} {h.remeshes:7d} {ew:+9.2e} {ea:+9.2e}")
    return rows


def pin_on_disc(quick):
    sc = load_scene("pin-on-disc", distance_mm=71.36)
    h, wall = run(sc, n_out=9)
    pin_table(sc, h, wall, "pin-on-disc Si3N4 200 mN to 71.36 mm (default: mesh 0.1, tol 0.01)")
    convergence("pin-on-disc", {"distance_mm": 71.36}, (0.2, 0.1) if quick else (0.2, 0.1, 0.05),
                (0.1, 0.03, 0.01), 0.025, 1e-3, lambda x: x.max_wear_mm["pin"][-1])


def ring(quick):
    sc0 = load_scene("ring-on-ring")
    base = {"distance_mm": 6e5 * sc0.rotation_mm}
    sc = load_scene("ring-on-ring", **base)
    h, wall = run(sc, n_out=7)
    print(f"\nring-on-ring 6e5 rotations (default: mesh 0.1, tol 0.01): wall {wall:.1f} s, {h.contact_solves} solves, "
          f"{h.remeshes} re-meshes, {h.steps} steps")
    print(f"{'rotations':>10} {'brass [um]':>11} {'steel [um]':>11} {'ratio':>6} {'a [mm]':>7} {'p_max [MPa]':>11}")
    for i, s in enumerate(h.distance_mm):
        up, lo = h.max_wear_mm["pin"][i], h.max_wear_mm["disc"][i]
        print(f"{s / sc.rotation_mm:10.4g} {up * 1e3:11.3f} {lo * 1e3:11.3f} {up / lo if lo else float('nan'):6.3f} "
              f"{h.contact_radius_mm[i]:7.3f} {h.max_pressure_mpa[i]:11.1f}")
    convergence("ring-on-ring", base, (0.2, 0.1) if quick else (0.2, 0.1, 0.05), (0.1, 0.03, 0.01), 0.05, 1e-3,
                lambda x: x.max_wear_mm["pin"][-1] + x.max_wear_mm["disc"][-1])
    worn_vs_offset(base, (0.1,) if quick else (0.1, 0.05))


def worn_vs_offset(base, meshes, tol=0.01):
    """Ring-on-ring 6e5 rotations: re-mesh on the worn profile vs all wear as a gap offset (the
    small-slope approximation), and worn geometry re-meshed more often (element-height trigger)."""
    from fem.remesh import RemeshPolicy

    print("\nring-on-ring 6e5 rotations: worn-profile re-mesh vs gap offset (tol "
          f"{tol:g}); differences relative to the gap-offset run")
    print(f"{'mesh':>6} {'re-mesh':>22} {'wall [s]':>9} {'remesh':>7} {'total [um]':>11} {'d wear':>8} "
          f"{'d a':>8} {'d p_max':>8}")
    for mesh in meshes:
        ref = None
        for label, worn, frac in (("gap offset", False, 1e9), ("worn, zone trigger", True, 1e9),
                                  ("worn, 0.5 x el. height", True, 0.5), ("worn, 0.25 x el. height", True, 0.25)):
            sc = load_scene("ring-on-ring", mesh_size=mesh, worn_geometry=worn, **base)
            r = build_wear_run(sc, tolerance=tol, remesh=RemeshPolicy(height_fraction=frac))
            t = time.perf_counter()
            h = r.processor.run(sc.distance_mm, n_out=2)
            wall = time.perf_counter() - t
            tot = h.max_wear_mm["pin"][-1] + h.max_wear_mm["disc"][-1]
            if ref is None:
                ref = (tot, h.contact_radius_mm[-1], h.max_pressure_mpa[-1])
            print(f"{mesh:6.3f} {label:>22} {wall:9.2f} {h.remeshes:7d} {tot * 1e3:11.3f} {tot / ref[0] - 1:+8.2%} "
                  f"{h.contact_radius_mm[-1] / ref[1] - 1:+8.2%} {h.max_pressure_mpa[-1] / ref[2] - 1:+8.2%}")


def whole_test(n_out=51):
    """The whole 500 m Si3N4 test at 200 mN (default settings), next to the GIWM: CSV + PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sc = load_scene("pin-on-disc", distance_mm=5e5)
    h, wall = run(sc, n_out=n_out)
    s, fe, giwm = pin_table(sc, h, wall, "pin-on-disc Si3N4 200 mN, whole 500 m test")
    OUT.mkdir(exist_ok=True)
    frame = h.to_frame()
    frame["giwm_pin_wear_mm"] = giwm
    frame.to_csv(OUT / "fe_wear_500m.csv", index=False)
    fig, (ax, dax) = plt.subplots(2, 1, figsize=(6.4, 5.6), dpi=100, sharex=True, height_ratios=(2.2, 1))
    ax.plot(s / 1e3, fe * 1e3, "o-", ms=3, label=f"FE wear-processor (axisymmetric), {wall:.0f} s")
    ax.plot(s / 1e3, giwm * 1e3, "--", label="GIWM (theory §3.1)")
    ax.plot(s / 1e3, np.array(h.max_wear_mm["disc"]) * 1e3, ":", label="FE disc wear")
    ax.set_ylabel("max. linear wear [um]")
    ax.set_title("Si3N4 pin on Si3N4 disc, 200 mN, kD 13.5e-9 mm^3/(N mm)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    dax.plot(s / 1e3, (fe - giwm) * 1e6, "o-", ms=3)
    dax.axhline(0.0, color="k", lw=0.5)
    dax.set_xlabel("sliding distance [m]")
    dax.set_ylabel("FE - GIWM [nm]")
    dax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(OUT / "fe_wear_500m.png")
    print(f"wrote {OUT / 'fe_wear_500m.csv'} and {OUT / 'fe_wear_500m.png'}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--only", choices=("pod", "ring", "500m"))
    args = ap.parse_args()
    if args.only in (None, "pod"):
        pin_on_disc(args.quick)
    if args.only in (None, "ring"):
        ring(args.quick)
    if args.only in (None, "500m"):
        whole_test()
