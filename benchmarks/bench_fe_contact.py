"""Benchmark of the FE contact core: run time, peak memory and error vs mesh size (issue 3).

Cases (Si3N4 on Si3N4, 304 GPa / 0.24, FN = 200 mN, R = 0.794 mm, theory §3.4 / 6.2):
  1. axisymmetric Hertz (sphere-axi, half-space far field, Q2). Target: <= 0.1 % error in <= 0.5 s.
  2. 3D pin-on-disc half model (Hex1): frictionless half-space blocks against Hertz, the same model
     re-solved with mu = 0.5, and the theory §6.2 test rig (clamped slice, mu = 0.5; mesh grading 1.5 and 2).
     Target: p_max <= 0.5 %, a <= 1 % in <= 5 s and <= 1 GB.
  3. the same Hertz case with the BEM library tamaas (benchmark-only extra, ``pip install tamaas``;
     periodic FFT half-space, Polonsky-Keer CG) on several grids, and the time ratio at equal error.
Each run is a fresh subprocess: "time" = model build + one solve inside it (wall and CPU; the
machine is shared, wall times fluctuate), "peak MB" = its ru_maxrss (includes the
Python/numpy/scikit-fem imports, ~150 MB). "error" = max(|p_max err|, |a err|) against Hertz.
Usage: python benchmarks/bench_fe_contact.py [--quick] [--only axi|3d|rig|bem]
"""
from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time

R_MM, LOAD_N = 0.794, 0.2


def _hertz():
    from lifepredict.physics.hertz import sphere_on_flat
    from lifepredict.physics.materials import effective_modulus_mpa, get_material

    si = get_material("si3n4")
    return si, sphere_on_flat(LOAD_N, R_MM, effective_modulus_mpa(si, si))


def worker_fe(case: str, h: float) -> dict:
    """One FE build + solve (run inside a subprocess)."""
    si, hz = _hertz()
    import scipy.sparse.linalg  # noqa: F401  imports are not part of the timing
    import skfem  # noqa: F401

    from fem.scenes import build_pin_on_disc_3d, build_sphere_axi

    t0, c0 = time.perf_counter(), time.process_time()
    if case == "axi":
        # 8 a blocks graded by 2: the Boussinesq far field makes the block size matter little
        # (approach error <= 0.05 %); the defaults (40 a, 1.25) are in case "axi-default"
        sc = build_sphere_axi(LOAD_N, R_MM, si, si, mesh_size=h, domain=8.0, growth=2.0)
    elif case == "axi-default":
        sc = build_sphere_axi(LOAD_N, R_MM, si, si, mesh_size=h)
    elif case == "3d":
        sc = build_pin_on_disc_3d(LOAD_N, R_MM, si, si, mesh_size=h)
    elif case.startswith("3d-rig"):  # "3d-rig" (default grading 1.5) or "3d-rig-g2.0"
        growth = float(case[len("3d-rig-g"):]) if case.startswith("3d-rig-g") else 1.5
        sc = build_pin_on_disc_3d(LOAD_N, R_MM, si, si, mesh_size=h, far_field="clamped", friction=0.5,
                                  growth=growth)
    else:
        raise ValueError(case)
    res = sc.model.solve(LOAD_N)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    out = {"case": case, "h": h, "nodes": sc.model.n_nodes, "dofs": sc.model.n_dofs, "wall_s": wall, "cpu_s": cpu,
           "build_s": sc.model.build_s, "solve_s": res.solve_s, "p_err": res.max_pressure_mpa / hz.p_max_mpa - 1,
           "a_err": res.contact_radius_mm / hz.a_mm - 1, "d_err": res.approach_mm / hz.approach_mm - 1,
           "friction": res.friction}
    if case == "3d":  # the same model with friction: a re-solve costs only the dense LCP
        t1 = time.perf_counter()
        fr = sc.model.solve(LOAD_N, friction=0.5)
        out["mu05"] = {"solve_s": time.perf_counter() - t1, "p_err": fr.max_pressure_mpa / hz.p_max_mpa - 1,
                       "a_err": fr.contact_radius_mm / hz.a_mm - 1, "edges_over_a": [e / hz.a_mm for e in
                                                                                    fr.contact_edges_mm]}
    return out


def worker_tamaas(n: int, cell: float) -> dict:
    """Periodic BEM (tamaas) Hertz on an n x n grid over a cell of ``cell`` * a (subprocess)."""
    import numpy as np
    import tamaas as tm

    from fem.contact import contact_edges

    si, hz = _hertz()
    ec = hz.ec_mpa
    tm.set_log_level(tm.LogLevel.error)
    t0, c0 = time.perf_counter(), time.process_time()
    length = cell * hz.a_mm
    model = tm.ModelFactory.createModel(tm.model_type.basic_2d, [length, length], [n, n])
    model.E, model.nu = ec, 0.0  # tamaas' E* = E/(1-nu^2): nu = 0 makes it the combined modulus
    x = np.arange(n) * length / n - length / 2
    xx, yy = np.meshgrid(x, x, indexing="ij")
    surface = -(xx**2 + yy**2) / (2 * R_MM)
    solver = tm.PolonskyKeerRey(model, surface, 1e-12)
    solver.solve(LOAD_N / length**2)  # mean pressure over the periodic cell
    p = np.array(model.traction).reshape(n, n)
    u = np.array(model.displacement).reshape(n, n)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    gap = u - surface
    gap = gap - gap[p > 0].mean()
    row = n // 2  # the line y = 0 through the centre
    left, right = contact_edges(x, p[:, row], np.abs(gap[:, row]))
    return {"case": "tamaas", "n": n, "cell": cell, "points": n * n, "wall_s": wall, "cpu_s": cpu,
            "p_err": p.max() / hz.p_max_mpa - 1, "a_err": 0.5 * (right - left) / hz.a_mm - 1,
            "version": tm.__version__}


def run_sub(args: list[str]) -> dict:
    """Run one worker in a fresh interpreter (its own peak memory, no caches shared between runs)."""
    proc = subprocess.run([sys.executable, __file__, "--worker", *args], capture_output=True, text=True)
    if proc.returncode != 0:
        return {"error": (proc.stderr.strip().splitlines() or ["failed"])[-1]}
    return json.loads(proc.stdout.strip().splitlines()[-1])


def err(r) -> float:
    return max(abs(r["p_err"]), abs(r["a_err"]))


def fastest_at(rows, target):
    ok = [r for r in rows if "error" not in r and err(r) <= target]
    return min(ok, key=lambda r: r["wall_s"]) if ok else None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="fewer mesh sizes")
    ap.add_argument("--only", choices=("axi", "3d", "rig", "bem"), help="run one part only")
    ap.add_argument("--worker", nargs="+", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.worker:
        kind = a.worker[0]
        out = worker_tamaas(int(a.worker[1]), float(a.worker[2])) if kind == "tamaas" else \
            worker_fe(kind, float(a.worker[1]))
        out["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # Linux: kB
        print(json.dumps(out))
        return
    axi_h = (0.2, 0.1, 0.08, 0.05) if a.quick else (0.2, 0.14, 0.1, 0.08, 0.07, 0.05, 0.035)
    d3_h = (0.3, 0.2) if a.quick else (0.4, 0.3, 0.25, 0.2, 0.15)
    print("FE contact benchmark: Si3N4/Si3N4, 200 mN, R 0.794 mm "
          "(wall/CPU: build + one solve in a fresh process; shared 2-core machine)")
    hdr = (f"{'case':>8} {'h/a':>6} {'nodes':>7} {'wall s':>7} {'cpu s':>6} {'solve ms':>8} {'peak MB':>8} "
           f"{'p_max err':>9} {'a err':>8} {'approach':>8}")
    want = lambda part: a.only in (None, part)  # noqa: E731
    axi, d3, tam = [], [], []
    if want("axi"):
        axi = _axi_part(axi_h, hdr, a.quick)
    if want("3d"):
        d3 = _3d_part(d3_h, hdr)
    if want("rig"):
        print("\n   theory §6.2 test rig (pin tip 0.45 R wide and high, disc slice 1 mm, clamped), mu = 0.5:")
        print(hdr)
        for case, h in (("3d-rig-g2.0", 0.3), ("3d-rig", 0.3)) if a.quick else \
                (("3d-rig-g2.0", 0.3), ("3d-rig-g2.0", 0.2), ("3d-rig", 0.3), ("3d-rig", 0.2)):
            _fe_row(run_sub([case, str(h)]))
    if want("bem"):
        tam = _bem_part(a.quick)
    if tam:
        _equal_error(axi, d3, tam)


def _axi_part(axi_h, hdr, quick):
    axi = [run_sub(["axi", str(h)]) for h in axi_h]
    print("\n1. axisymmetric Hertz (Q2, half-space far field, 8 a blocks graded 2). Target <= 0.1 % in <= 0.5 s")
    print(hdr)
    for r in axi:
        _fe_row(r)
    print("   default scene settings (40 a blocks graded 1.25):")
    for h in ((0.05,) if quick else (0.1, 0.05)):
        _fe_row(run_sub(["axi-default", str(h)]))
    return axi


def _3d_part(d3_h, hdr):
    d3 = [run_sub(["3d", str(h)]) for h in d3_h]
    print("\n2. 3D pin-on-disc half model (Hex1), frictionless half-space blocks (5 a) vs Hertz. "
          "Target p_max <= 0.5 %, a <= 1 % in <= 5 s, <= 1 GB")
    print(hdr)
    for r in d3:
        _fe_row(r)
    print("   same models re-solved with mu = 0.5 (identical materials: no coupling expected):")
    print(f"{'h/a':>15} {'solve ms':>8} {'p_max err':>9} {'a err':>8} {'edges/a (trail, lead)':>24}")
    for r in d3:
        if "mu05" in r:
            f = r["mu05"]
            print(f"{r['h']:15.3g} {1e3 * f['solve_s']:8.1f} {100 * f['p_err']:+8.3f}% {100 * f['a_err']:+7.3f}% "
                  f"{f['edges_over_a'][0]:+11.4f} {f['edges_over_a'][1]:+11.4f}")
    return d3


def _bem_part(quick):
    tam = []
    grids = ((8, 64), (16, 128), (16, 256)) if quick else ((8, 64), (8, 128), (16, 128), (16, 256), (24, 384),
                                                             (32, 512))
    for cell, n in grids:
        r = run_sub(["tamaas", str(n), str(cell)])
        if "error" in r:
            print(f"\n3. tamaas: not available or failed ({r['error']}); BEM comparison skipped")
            return []
        tam.append(r)
    if tam:
        print(f"\n3. tamaas {tam[0]['version']} BEM (periodic FFT half-space) on the same Hertz case")
        print(f"{'cell/a':>8} {'grid':>6} {'wall s':>7} {'cpu s':>6} {'peak MB':>8} {'p_max err':>9} {'a err':>8}")
        for r in tam:
            print(f"{r['cell']:8.0f} {r['n']:6d} {r['wall_s']:7.3f} {r['cpu_s']:6.2f} {r['peak_mb']:8.0f} "
                  f"{100 * r['p_err']:+8.3f}% {100 * r['a_err']:+7.3f}%")
    return tam


def _equal_error(axi, d3, tam):
    """Fastest run of each solver whose error is within the target; BEM time / FE time."""
    print("\n   time at equal error (fastest run with max(|p err|, |a err|) <= target; FE = axisymmetric):")
    print(f"{'target':>8} {'FE wall s':>9} {'3D FE s':>8} {'BEM wall s':>10} {'BEM / FE-axi':>12} {'BEM / 3D':>9}")
    for target in (0.01, 0.005, 0.002, 0.001):
        fe, f3, bem = fastest_at(axi, target), fastest_at(d3, target), fastest_at(tam, target)
        cell = lambda r: f"{r['wall_s']:.3f}" if r else "-"  # noqa: E731
        ratio = lambda x, y: f"{x['wall_s'] / y['wall_s']:.2f}" if x and y else "-"  # noqa: E731
        print(f"{100 * target:7.2f}% {cell(fe):>9} {cell(f3):>8} {cell(bem):>10} {ratio(bem, fe):>12} "
              f"{ratio(bem, f3):>9}")


def _fe_row(r):
    if "error" in r:
        print(f"   failed: {r['error']}")
        return
    print(f"{r['case']:>8} {r['h']:6.3g} {r['nodes']:7d} {r['wall_s']:7.2f} {r['cpu_s']:6.2f} "
          f"{1e3 * r['solve_s']:8.1f} {r['peak_mb']:8.0f} {100 * r['p_err']:+8.3f}% {100 * r['a_err']:+7.3f}% "
          f"{100 * r['d_err']:+7.3f}%")


if __name__ == "__main__":
    main()
