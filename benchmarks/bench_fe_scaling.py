"""n-scaling of the 3D contact build: sparse Cholesky (CHOLMOD) vs LU (SuperLU) condensation (issue 10).

Rows: "cholmod" / "superlu": each body factorised with that backend (no condensation cache: the
solver comparison); "default": the library as shipped (CHOLMOD if installed, and the condensation
cache, which condenses the disc block of this one-material half-space pair as the mirror image of
the pin block: "+mirror" = one factorisation for the two bodies).

Case: the 3D pin-on-disc half model of bench_fe_contact.py case 2 (Si3N4/Si3N4, 200 mN,
R 0.794 mm, Hex1, half-space blocks 5 a), mesh sizes h/a = 0.3 .. 0.1 (0.1: 23k nodes). Each run
is a fresh subprocess (own peak memory, no caches): "wall"/"cpu" = model build + one solve,
"factor" = CPU seconds of the factorisations and Schur blocks (fem.ordering.SchurFactor), "peak MB"
= ru_maxrss (includes ~130 MB of imports), "build MB" = peak - resident set before the build.
Exponents: least-squares slope of log(CPU time) and log(build MB) against log(nodes).
"dp"/"da"/"dd": p_max, contact radius and approach of the
CHOLMOD run relative to the SuperLU one (same ordering, same algebra: round-off only).
The shared 2-core machine makes wall times noisy: CPU seconds are the steadier figure.
Usage: python benchmarks/bench_fe_scaling.py [--quick] [--sizes 0.3 0.2 ...]
"""
from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time

import numpy as np

R_MM, LOAD_N = 0.794, 0.2


def worker(backend: str, h: float) -> dict:
    import scipy.sparse.linalg  # noqa: F401  imports are not part of the timing
    import skfem  # noqa: F401

    import fem.ordering as ordering
    from fem.scenes import build_pin_on_disc_3d
    from lifepredict.physics.materials import get_material

    from fem.contact import CONDENSATION_CACHE

    product = backend == "default"     # the library as shipped: auto backend + condensation cache
    if backend in ("cholmod", "default") and ordering.cholmod_available():
        import sksparse.cholmod  # noqa: F401
    if not product:
        ordering.DEFAULT_BACKEND = backend
    factor_s = [0.0]
    init = ordering.SchurFactor.__init__

    def timed(self, *a, **k):
        t = time.process_time()
        init(self, *a, **k)
        factor_s[0] += time.process_time() - t

    ordering.SchurFactor.__init__ = timed
    si = get_material("si3n4")
    with open("/proc/self/statm") as fh:   # resident set before the build (Linux)
        start_mb = int(fh.read().split()[1]) * resource.getpagesize() / 2**20
    t0, c0 = time.perf_counter(), time.process_time()
    sc = build_pin_on_disc_3d(LOAD_N, R_MM, si, si, mesh_size=h, cache=CONDENSATION_CACHE if product else None)
    res = sc.model.solve(LOAD_N)
    name = sc.model.pin.lu.backend_ + ("+mirror" if sc.model.factorised == ["pin"] else "") if product else \
        sc.model.pin.lu.backend_
    return {"backend": name, "h": h, "nodes": sc.model.n_nodes,
            "wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0, "factor_s": factor_s[0],
            "p": res.max_pressure_mpa, "a": res.contact_radius_mm, "d": res.approach_mm, "start_mb": start_mb}


def run_sub(backend: str, h: float) -> dict:
    proc = subprocess.run([sys.executable, __file__, "--worker", backend, str(h)], capture_output=True, text=True)
    if proc.returncode != 0:
        return {"error": (proc.stderr.strip().splitlines() or ["failed"])[-1]}
    return json.loads(proc.stdout.strip().splitlines()[-1])


def slope(x, y) -> float:
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="h/a = 0.3, 0.2, 0.15 only")
    ap.add_argument("--sizes", type=float, nargs="+")
    ap.add_argument("--worker", nargs=2, help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.worker:
        out = worker(a.worker[0], float(a.worker[1]))
        out["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print(json.dumps(out))
        return
    sizes = a.sizes or ((0.3, 0.2, 0.15) if a.quick else (0.3, 0.2, 0.15, 0.1))
    rows = {"cholmod": [], "superlu": [], "default": []}
    for h in sizes:  # interleaved: both backends see the same machine load
        for backend in rows:
            rows[backend].append(run_sub(backend, h))
    print("3D contact build (Hex1 half model, Si3N4 200 mN): CHOLMOD Cholesky vs SuperLU LU condensation")
    print(f"{'backend':>14} {'h/a':>5} {'nodes':>7} {'wall s':>7} {'cpu s':>6} {'factor s':>8} {'peak MB':>8} "
          f"{'build MB':>8} {'dp':>9} {'da':>9} {'dd':>9}")
    for i, h in enumerate(sizes):
        ref = rows["superlu"][i]
        for backend, rr in rows.items():
            r = rr[i]
            if "error" in r:
                print(f"{backend:>14} {h:5.2f}   failed: {r['error']}")
                continue
            d = {k: (r[k] / ref[k] - 1 if "error" not in ref else float("nan")) for k in ("p", "a", "d")}
            print(f"{r['backend']:>14} {h:5.2f} {r['nodes']:7d} {r['wall_s']:7.2f} {r['cpu_s']:6.2f} "
                  f"{r['factor_s']:8.2f} {r['peak_mb']:8.0f} {r['peak_mb'] - r['start_mb']:8.0f} "
                  f"{d['p']:+9.1e} {d['a']:+9.1e} {d['d']:+9.1e}")
    print("\nexponents vs nodes (log-log slope over the sizes above):")
    print(f"{'backend':>14} {'cpu':>6} {'factor':>7} {'memory':>7}")
    for backend, rr in rows.items():
        ok = [r for r in rr if "error" not in r]
        if len(ok) >= 2:
            n = [r["nodes"] for r in ok]
            print(f"{ok[0]['backend']:>14} {slope(n, [r['cpu_s'] for r in ok]):6.2f} "
                  f"{slope(n, [r['factor_s'] for r in ok]):7.2f} "
                  f"{slope(n, [r['peak_mb'] - r['start_mb'] for r in ok]):7.2f}")


if __name__ == "__main__":
    main()
