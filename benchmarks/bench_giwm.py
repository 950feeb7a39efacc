"""Benchmark: GIWM run time against error, with problem size (not a test).

pin : Si3N4 200 mN, kD 13.5e-9, 500 m. Closed form (lifepredict.physics.giwm.pin_wear) at several output
      steps, and the dissertation's explicit Euler loop (pin_wear_euler). Error: final wear depth
      against the Richardson extrapolation of Euler at 1 mm and 0.5 mm (second-order reference).
disc: WC pin on DLC, 20 N, kD 21e-11, r = 3 mm, 1e6 revolutions. Closed form (disc_wear) every
      revolution and thinned, and the literal per-revolution loop (disc_wear_per_revolution).
      Error: final wear depth against the per-revolution loop (the flow chart itself).
Timings: best of N wall-clock runs on a shared 2-core machine (noisy).

    python benchmarks/bench_giwm.py
"""
import math
import time

from lifepredict.physics import giwm
from lifepredict.physics.materials import effective_modulus_mpa, get_material


def best(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def main():
    si = get_material("si3n4")
    ec = effective_modulus_mpa(si, si)
    args = (0.2, 0.794, ec, 13.5e-9, 500e3)
    t1, e1 = best(lambda: giwm.pin_wear_euler(*args, 1.0), 1)
    t05, e05 = best(lambda: giwm.pin_wear_euler(*args, 0.5), 1)
    ref = 2 * e05.final()["wear_depth_mm"] - e1.final()["wear_depth_mm"]
    rows = [("pin explicit Euler (eq. 3.5)", "ds = 1 mm", len(e1), t1, e1.final()["wear_depth_mm"]),
            ("pin explicit Euler (eq. 3.5)", "ds = 0.5 mm", len(e05), t05, e05.final()["wear_depth_mm"])]
    for step in (1.0, 10.0, 1000.0):
        t, c = best(lambda: giwm.pin_wear(*args, step), 7)
        rows.append(("pin closed form", f"output step {step:g} mm", len(c), t, c.final()["wear_depth_mm"]))
    t, c = best(lambda: giwm.pin_wear(0.2, 0.794, ec, 10.2e-9, 500e3, 1.0, sarkar=giwm.SARKAR_SI3N4[0.2]), 7)
    rows_sarkar = ("pin closed form + Sarkar", "output step 1 mm", len(c), t, None)
    print("Pin GIWM, Si3N4 200 mN, 500 m; reference hw = Richardson(Euler 1 mm, 0.5 mm) = "
          f"{ref * 1e3:.9f} um")
    print(f"{'method':32s} {'resolution':22s} {'points':>9s} {'time [ms]':>10s} {'rel. error hw':>14s}")
    for name, res, n, t, hw in rows + [rows_sarkar]:
        err = "-" if hw is None else f"{abs(hw / ref - 1):.2e}"
        print(f"{name:32s} {res:22s} {n:9d} {t * 1e3:10.1f} {err:>14s}")

    ecd = effective_modulus_mpa(get_material("wc"), get_material("dlc"))
    dargs = (20.0, 3.175, ecd, 21e-11)
    tl, loop = best(lambda: giwm.disc_wear_per_revolution(*dargs, 1_000_000, track_radius_mm=3.0), 1)
    ref_d = loop.final()["wear_depth_mm"]
    print(f"\nDisc GIWM, WC/DLC 20 N, 1e6 revolutions; reference hw = per-revolution loop = {ref_d * 1e3:.9f} um")
    print(f"{'method':32s} {'resolution':22s} {'points':>9s} {'time [ms]':>10s} {'rel. error hw':>14s}")
    print(f"{'disc per-revolution loop':32s} {'1 rev':22s} {len(loop):9d} {tl * 1e3:10.1f} {'(reference)':>14s}")
    for every in (1, 10, 1000):
        t, c = best(lambda: giwm.disc_wear(*dargs, revolutions=1_000_000, every=every), 7)
        err = abs(c.final()["wear_depth_mm"] / ref_d - 1)
        print(f"{'disc closed form':32s} {f'every {every} rev':22s} {len(c):9d} {t * 1e3:10.1f} {err:14.2e}")


if __name__ == "__main__":
    main()
