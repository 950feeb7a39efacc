"""Peer benchmark (issue 10): our FE against tamaas (BEM-FFT) and the start-up costs, in ONE run.

Parts (``--only`` runs a subset, e.g. ``--only hertz wear``):
  hertz    axisymmetric Hertz (fem.scenes.build_sphere_axi) at several mesh sizes vs tamaas'
           Polonsky-Keer-Rey BEM on periodic grids, Si3N4/Si3N4 200 mN, R 0.794 mm: time, p_max and
           a errors against Hertz, and the time ratio FE/tamaas at equal error (0.3 %, 0.1 %). The FE
           in four states of fem.contact's condensation cache: cold without cache (cache=None: both
           bodies assembled and factorised), cold with the default cache (empty; the disc block is
           condensed as the pin's mirror image), warm in memory (the process built the same mesh
           for another load before) and warm from the disk store (LIFEPREDICT_FE_CACHE written by an
           earlier process); and the same blocks with one fine element layer in depth
           (depth_zone = mesh_size instead of zone / 2: half the nodes). Medians of --hertz-repeat
           interleaved fresh processes.
  wear     pin-on-disc to 71.36 mm (fem.wear_scenes preset): FE axisymmetric and FE 3D frictional
           (mu 0.5) against an explicit BEM wear loop on tamaas' contact solver (tamaas has no wear
           process of its own): 64^2 grid over 4 final contact radii, Euler steps at 0.9 of the
           stability limit ds < 4/(kD E* k_max), k_max = pi sqrt(2)/dx (the stiffest grid mode;
           above the limit the pressure oscillates: checked at 1.5x). Pin wear dh = kD p ds at every
           cell, disc wear along the track kD ds/(2 pi r_t) int p dx (eq. 4.10). Reference: FE
           axisymmetric at mesh 0.05, tolerance 0.003.
  ring     ring-on-ring, 6e5 rotations (preset defaults).
  3d       3D contact (fem.scenes.build_pin_on_disc_3d) at mesh 0.3, 0.2, 0.1: time, peak memory
           (ru_maxrss of the worker process, includes ~150 MB of imports), n-scaling exponent.
  threads  what the BLAS thread limit does: the same FE runs with one BLAS thread (our default)
           and with the libraries' default (LIFEPREDICT_BLAS_THREADS=0).
  conv     time vs error of the wear scenes (pin-on-disc axisymmetric and 3D, ring-on-ring): mesh x
           step tolerance against a finer reference run.
  startup  ``lifepredict --help``, an argument error, ``giwm pin ... --distance 500000 --json`` and the
           surrogate's load + first query (a script, and ``lifepredict surrogate predict``) against
           ``python -c "import numpy"``: medians of interleaved runs (wall clock of the whole process;
           the surrogate's in-process phases: ``bench_surrogate.py --startup``).
Every FE/BEM case runs in a fresh worker process; "cpu" = process time of build + solve inside it
(imports excluded), "wall" likewise. Ratios use process time: the machine is shared (2 cores,
several users), so wall times wait for a core, process time much less. The workers apply our
default BLAS limit (one thread) unless the environment says otherwise, as the CLI does.
Usage: python benchmarks/bench_peers.py [--only PART ...] [--repeat N]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
R_MM, LOAD_N = 0.794, 0.2
PARTS = ("hertz", "wear", "ring", "3d", "threads", "startup", "conv")
AXI_MESHES = (0.2, 0.14, 0.1, 0.08, 0.05)
BEM_GRIDS = ((8, 64), (8, 128), (16, 128), (16, 256), (24, 384))   # (cell / a, points per side)
D3_MESHES = (0.3, 0.2, 0.1)


# --------------------------------------------------------------------------- workers (subprocess)
def _si3n4_hertz():
    from lifepredict.physics.hertz import sphere_on_flat
    from lifepredict.physics.materials import effective_modulus_mpa, get_material

    si = get_material("si3n4")
    return si, sphere_on_flat(LOAD_N, R_MM, effective_modulus_mpa(si, si))


def _clock():
    return time.perf_counter(), time.process_time()


def _since(t):
    return {"wall_s": time.perf_counter() - t[0], "cpu_s": time.process_time() - t[1]}


def worker_fe_hertz(kind: str, h: float) -> dict:
    import scipy.sparse.linalg  # noqa: F401  imports are not part of the timing
    import skfem  # noqa: F401
    try:
        import sksparse.cholmod  # noqa: F401  (~25 ms; imported lazily by fem.ordering)
    except ImportError:
        pass

    from fem.contact import CONDENSATION_CACHE
    from fem.scenes import build_pin_on_disc_3d, build_sphere_axi

    si, hz = _si3n4_hertz()
    axi = dict(mesh_size=h, domain=8.0, growth=2.0)   # 8 a blocks graded by 2 (bench_fe_contact's tuned case)
    if kind.startswith("axi-layer"):   # ... with one fine element layer in depth instead of zone / 2
        axi["depth_zone"] = h
        kind_state = "axi-cold" if kind == "axi-layer" else "axi-disk"
    else:
        kind_state = kind
    if kind == "axi-warm":     # the process-wide cache holds the same mesh for another load (scaled copy)
        build_sphere_axi(1.5 * LOAD_N, R_MM, si, si, **axi).model.solve(1.5 * LOAD_N)
    t = _clock()
    if kind == "axi":          # no cache at all: both bodies assembled and factorised
        sc = build_sphere_axi(LOAD_N, R_MM, si, si, **axi, cache=None)
    elif kind_state in ("axi-cold", "axi-warm", "axi-disk"):
        # the default process-wide cache: empty (cold: the disc is the pin's mirror image, one
        # factorisation), holding the scaled mesh (warm), or empty in memory and reading the disk
        # store LIFEPREDICT_FE_CACHE that an earlier process wrote (disk)
        sc = build_sphere_axi(LOAD_N, R_MM, si, si, **axi)
    elif kind == "axi-default":  # the scene defaults (40 a blocks graded 1.25)
        sc = build_sphere_axi(LOAD_N, R_MM, si, si, mesh_size=h, cache=None)
    elif kind == "3d":
        sc = build_pin_on_disc_3d(LOAD_N, R_MM, si, si, mesh_size=h, cache=None)
    else:
        raise ValueError(kind)
    res = sc.model.solve(LOAD_N)
    c = CONDENSATION_CACHE
    return {"kind": kind, "h": h, "nodes": int(sc.model.n_nodes), **_since(t),
            "p_err": res.max_pressure_mpa / hz.p_max_mpa - 1, "a_err": res.contact_radius_mm / hz.a_mm - 1,
            "cache": f"{c.misses} factorised, {c.hits} memory, {c.disk_hits} disk"}


def worker_bem_hertz(cell: float, n: int) -> dict:
    import numpy as np
    import tamaas as tm

    from fem.contact import contact_edges

    tm.set_log_level(tm.LogLevel.error)
    _, hz = _si3n4_hertz()
    t = _clock()
    length = cell * hz.a_mm
    model = tm.ModelFactory.createModel(tm.model_type.basic_2d, [length, length], [n, n])
    model.E, model.nu = hz.ec_mpa, 0.0  # tamaas' E* = E/(1-nu^2): nu = 0 makes E the combined modulus
    x = np.arange(n) * length / n - length / 2
    xx, yy = np.meshgrid(x, x, indexing="ij")
    surface = -(xx**2 + yy**2) / (2 * R_MM)
    tm.PolonskyKeerRey(model, surface, 1e-12).solve(LOAD_N / length**2)
    p = np.array(model.traction).reshape(n, n)
    u = np.array(model.displacement).reshape(n, n)
    out = {"kind": "tamaas", "cell": cell, "n": n, **_since(t), "version": tm.__version__}
    gap = u - surface
    gap = gap - gap[p > 0].mean()
    left, right = contact_edges(x, p[:, n // 2], np.abs(gap[:, n // 2]))
    out.update(p_err=p.max() / hz.p_max_mpa - 1, a_err=0.5 * (right - left) / hz.a_mm - 1)
    return out


def worker_fe_wear(kind: str, mesh: float, tol: float, mesh_3d: float = 0.0) -> dict:
    import skfem  # noqa: F401

    from fem.wear_scenes import build_wear_run, load_scene

    over = {"distance_mm": 71.36}
    if kind == "pod-3d":
        over["friction"] = 0.5
    elif kind == "ring":
        over = {}
    scene = "ring-on-ring" if kind == "ring" else "pin-on-disc"
    if mesh > 0:
        over["mesh_size"] = mesh
    if mesh_3d > 0:
        over["mesh_size_3d"] = mesh_3d
    sc = load_scene(scene, **over)
    t = _clock()
    run = build_wear_run(sc, tolerance=tol if tol > 0 else None)
    h = run.processor.run(sc.distance_mm, n_out=2)
    out = {"kind": kind, "model": run.model_kind, "mesh": sc.mesh_size_3d if run.model_kind == "3d" else sc.mesh_size,
           "tol": tol if tol > 0 else sc.tolerance,
           **_since(t), "solves": h.contact_solves,
           "remeshes": h.remeshes, "pin_mm": h.max_wear_mm["pin"][-1], "disc_mm": h.max_wear_mm["disc"][-1],
           "a_mm": h.contact_radius_mm[-1], "p_mpa": h.max_pressure_mpa[-1]}
    if kind == "ring":
        out["rotations"] = sc.distance_mm / sc.rotation_mm
    return out


def worker_bem_wear(n: int, cells: float, safety: float) -> dict:
    """Explicit BEM wear loop on tamaas' PKR contact solver (see the module docstring)."""
    import numpy as np
    import tamaas as tm

    from fem.wear_scenes import load_scene
    from lifepredict.physics.giwm import pin_wear

    tm.set_log_level(tm.LogLevel.error)
    sc = load_scene("pin-on-disc", distance_mm=71.36)
    ec, kd_pin, kd_disc, s_end = sc.ec_mpa, sc.kd_pin, sc.kd_disc, sc.distance_mm
    # the cell spans `cells` final contact radii (GIWM estimate, not timed: a design input)
    a_end = float(pin_wear(sc.load_n, sc.pin_radius_mm, ec, kd_pin, s_end, step_mm=s_end).contact_radius_mm[-1])
    t = _clock()
    length = cells * a_end
    model = tm.ModelFactory.createModel(tm.model_type.basic_2d, [length, length], [n, n])
    model.E, model.nu = ec, 0.0
    dx = length / n
    x = np.arange(n) * dx - length / 2
    xx, yy = np.meshgrid(x, x, indexing="ij")
    base = -(xx**2 + yy**2) / (2 * sc.pin_radius_mm)
    surface = base.copy()                       # tamaas keeps a reference: updated in place
    solver = tm.PolonskyKeerRey(model, surface, 1e-8)
    h_pin, h_disc = np.zeros((n, n)), np.zeros(n)
    k_max = math.pi * math.sqrt(2.0) / dx
    steps = math.ceil(s_end / (safety * 4.0 / (kd_pin * ec * k_max)))
    ds = s_end / steps
    for _ in range(steps + 1):                  # the last solve gives the final state
        surface[...] = base - h_pin - h_disc[None, :]
        solver.solve(sc.load_n / length**2)
        p = np.array(model.traction, copy=False).reshape(n, n)
        if _ < steps:
            h_pin += kd_pin * ds * p
            h_disc += kd_disc * ds * p.sum(axis=0) * dx / (2 * math.pi * sc.track_radius_mm)
    out = {"kind": "tamaas-wear", "n": n, "cells": cells, "safety": safety, "steps": steps, "ds_mm": ds,
           **_since(t), "pin_mm": float(h_pin.max()), "disc_mm": float(h_disc.max()),
           "a_mm": math.sqrt((p > 0).sum() * dx * dx / math.pi), "p_mpa": float(p.max())}
    return out


def worker(args: list[str]) -> dict:
    from lifepredict.progress import blas_threads

    kind = args[0]
    with blas_threads(whole_process=True) as limit:  # LIFEPREDICT_BLAS_THREADS, else 1: what the CLI applies
        if kind in ("axi-default", "3d") or kind in FE_MODES:
            out = worker_fe_hertz(kind, float(args[1]))
        elif kind == "tamaas":
            out = worker_bem_hertz(float(args[1]), int(args[2]))
        elif kind in ("pod-axi", "pod-3d", "ring"):
            out = worker_fe_wear(kind, *map(float, args[1:]))
        elif kind == "tamaas-wear":
            out = worker_bem_wear(int(args[1]), float(args[2]), float(args[3]))
        else:
            raise ValueError(kind)
    out["blas_threads"] = limit
    out["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # Linux: kB
    return out


def run_sub(*args, env=None) -> dict:
    full = dict(os.environ, **(env or {}))
    proc = subprocess.run([sys.executable, __file__, "--worker", *map(str, args)], capture_output=True,
                          text=True, env=full, cwd=ROOT)
    if proc.returncode != 0:
        return {"error": (proc.stderr.strip().splitlines() or ["failed"])[-1], "args": args}
    return json.loads(proc.stdout.strip().splitlines()[-1])


# --------------------------------------------------------------------------- parts
def err(r) -> float:
    return max(abs(r["p_err"]), abs(r["a_err"]))


def fastest_at(rows, target):
    ok = [r for r in rows if "error" not in r and err(r) <= target]
    return min(ok, key=lambda r: r["cpu_s"]) if ok else None


def _ratio(x, y, key="cpu_s"):
    return f"{x[key] / y[key]:.2f}" if x and y and y[key] > 0 else "-"


FE_MODES = {"axi": "cold, no cache", "axi-cold": "cold, default", "axi-warm": "warm, memory",
            "axi-disk": "warm, disk", "axi-layer": "1 layer: cold, default", "axi-layer-disk": "1 layer: warm, disk"}


def _median_row(runs):
    """The run with the median process time, with the medians and the spread of the repeats."""
    good = [r for r in runs if "error" not in r]
    if not good:
        return runs[0]
    cpu = sorted(r["cpu_s"] for r in good)
    row = dict(sorted(good, key=lambda r: r["cpu_s"])[(len(good) - 1) // 2])
    row.update(cpu_s=statistics.median(cpu), wall_s=statistics.median(r["wall_s"] for r in good),
               cpu_min=cpu[0], cpu_max=cpu[-1], repeats=len(good))
    return row


def part_hertz(results, repeat=5):
    """FE in four cache states against tamaas; every case ``repeat`` times in fresh processes,
    interleaved (the box's load drifts), medians of process time."""
    import shutil
    import tempfile

    store = tempfile.mkdtemp(prefix="lifepredict-fe-cache-")
    disk_env, no_disk = {"LIFEPREDICT_FE_CACHE": store}, {"LIFEPREDICT_FE_CACHE": ""}
    try:
        for h in AXI_MESHES:   # write the disk store (untimed): the first process of a user's session
            run_sub("axi-disk", h, env=disk_env)
            run_sub("axi-layer-disk", h, env=disk_env)
        cases = [(m, h) for h in AXI_MESHES for m in FE_MODES] + [("axi-default", h) for h in (0.1, 0.05)]
        fe_runs = {c: [] for c in cases}
        bem_runs = {g: [] for g in BEM_GRIDS}
        for _ in range(repeat):
            for c in cases:
                fe_runs[c].append(run_sub(*c, env=disk_env if c[0].endswith("-disk") else no_disk))
            for g in BEM_GRIDS:
                bem_runs[g].append(run_sub("tamaas", *g))
    finally:
        shutil.rmtree(store, ignore_errors=True)
    fe = [_median_row(fe_runs[c]) for c in cases]
    bem = [_median_row(bem_runs[g]) for g in BEM_GRIDS]
    print("\n1. Axisymmetric Hertz vs tamaas BEM-FFT (Si3N4/Si3N4, 200 mN, R 0.794 mm); errors against Hertz")
    print(f"   medians of {repeat} interleaved fresh processes; cpu = process time of build + solve (imports, and"
          " for 'warm, memory' a first build at 1.5x the load, excluded)")
    print(f"{'solver':>38} {'h/a | grid':>10} {'nodes':>7} {'cpu s':>7} {'min':>6} {'max':>6} {'wall s':>7} "
          f"{'p_max err':>9} {'a err':>8}  cache")
    for r in fe + bem:
        if "error" in r:
            print(f"{'failed':>38} {r['args']}: {r['error']}")
            continue
        label = (f"FE axi 8a/g2 {FE_MODES[r['kind']]}" if r["kind"] in FE_MODES
                 else "FE axi default" if r["kind"] == "axi-default"
                 else f"tamaas {r.get('version', '')} {r.get('cell', 0):.0f} a")
        size = f"{r['h']:.3g}" if "h" in r else f"{r['n']}^2"
        print(f"{label:>38} {size:>10} {r.get('nodes', r.get('n', 0) ** 2):7d} {r['cpu_s']:7.4f} "
              f"{r['cpu_min']:6.3f} {r['cpu_max']:6.3f} {r['wall_s']:7.4f} {100 * r['p_err']:+8.3f}% "
              f"{100 * r['a_err']:+7.3f}%  {r.get('cache', '')}")
    print("\n   equal error (fastest median by process time with max(|p err|, |a err|) <= target)")
    print(f"{'target':>8} {'FE state':>22} {'FE h':>6} {'FE cpu s':>9} {'tamaas':>14} {'tam cpu s':>9} "
          f"{'FE/tamaas':>9} {'issue target':>12}")
    rows = []
    for target, goal in ((0.003, 1.5), (0.001, 0.7)):
        b = fastest_at(bem, target)
        bl = f"{b['cell']:.0f}a {b['n']}^2" if b else "none"
        for mode, state in FE_MODES.items():
            f = fastest_at([r for r in fe if r.get("kind") == mode], target)
            print(f"{100 * target:7.2f}% {state:>22} {f['h'] if f else float('nan'):6.3g} "
                  f"{f['cpu_s'] if f else float('nan'):9.4f} {bl:>14} {b['cpu_s'] if b else float('nan'):9.4f} "
                  f"{_ratio(f, b):>9} {'<= ' + str(goal):>12}")
            rows.append({"target": target, "state": state, "fe": f, "bem": b})
    results["hertz"] = {"fe": fe, "bem": bem, "equal_error": rows, "runs": {
        "fe": {f"{m} {h}": v for (m, h), v in fe_runs.items()},
        "bem": {f"{c} {n}": v for (c, n), v in bem_runs.items()}}}


def part_wear(results):
    fe_axi = run_sub("pod-axi", 0, 0)
    fe_3d = run_sub("pod-3d", 0, 0)
    ref = run_sub("pod-axi", 0.05, 0.003)
    bem = run_sub("tamaas-wear", 64, 4.0, 0.9)
    bem_fine = run_sub("tamaas-wear", 128, 4.0, 0.9)
    print("\n2. Pin-on-disc Si3N4 200 mN to 71.36 mm: FE wear processor vs explicit BEM wear loop on tamaas")
    print(f"{'run':>30} {'cpu s':>7} {'wall s':>7} {'solves':>7} {'pin [nm]':>9} {'disc [nm]':>9} "
          f"{'a [um]':>7} {'p_max':>7} {'d pin':>7} {'d a':>7}")
    rows = (("FE axi (default 0.1, 0.01)", fe_axi), ("FE 3D mu 0.5 (default)", fe_3d),
            ("FE axi ref (0.05, 0.003)", ref), ("tamaas loop 64^2, 0.9 stable", bem),
            ("tamaas loop 128^2, 0.9 stable", bem_fine))
    for label, r in rows:
        if "error" in r:
            print(f"{label:>30} failed: {r['error']}")
            continue
        dp = r["pin_mm"] / ref["pin_mm"] - 1 if "pin_mm" in ref else float("nan")
        da = r["a_mm"] / ref["a_mm"] - 1 if "a_mm" in ref else float("nan")
        print(f"{label:>30} {r['cpu_s']:7.2f} {r['wall_s']:7.2f} {r.get('solves', r.get('steps', 0)):7d} "
              f"{r['pin_mm'] * 1e6:9.2f} {r['disc_mm'] * 1e6:9.3f} {r['a_mm'] * 1e3:7.2f} {r['p_mpa']:7.1f} "
              f"{100 * dp:+6.2f}% {100 * da:+6.2f}%")
    ok = all("error" not in r for r in (fe_axi, fe_3d, bem))
    if ok:
        print(f"   process-time ratios vs the 64^2 loop: FE axi {_ratio(fe_axi, bem)} (issue target <= 1), "
              f"FE 3D frictional {_ratio(fe_3d, bem)} (target <= 4)")
    results["wear"] = dict(rows)


def part_ring(results):
    r = run_sub("ring", 0, 0)
    print("\n3. Ring-on-ring, 6e5 rotations (defaults)")
    if "error" in r:
        print(f"   failed: {r['error']}")
    else:
        print(f"   {r['rotations']:.3g} rotations: cpu {r['cpu_s']:.2f} s, wall {r['wall_s']:.2f} s (target <= 1.5 s), "
              f"{r['solves']} solves, {r['remeshes']} re-meshes; brass {r['pin_mm'] * 1e3:.3f} um, "
              f"steel {r['disc_mm'] * 1e3:.3f} um")
    results["ring"] = r


def part_conv(results):
    """Time vs error of the wear scenes: mesh x step tolerance against a finer run of the same model
    (pin-on-disc 3D frictional: against the axisymmetric reference; identical materials, so
    friction does not couple with the normal problem and the two models solve the same case)."""
    pod_ref = results.get("wear", {}).get("FE axi ref (0.05, 0.003)") or run_sub("pod-axi", 0.05, 0.003)
    ring_ref = run_sub("ring", 0.05, 0.003)
    cases = [("pin-on-disc axi", pod_ref, [("pod-axi", m, t) for m in (0.2, 0.1) for t in (0.03, 0.01)]),
             ("pin-on-disc 3D mu 0.5", pod_ref, [("pod-3d", 0, t, m3) for m3 in (0.5, 0.35) for t in (0.03, 0.01)]),
             ("ring-on-ring 6e5 rot.", ring_ref, [("ring", m, t) for m in (0.2, 0.1) for t in (0.03, 0.01)])]
    print("\n7. Wear scenes, time vs error (error of the final wear depth and contact radius against the reference)")
    print(f"{'scene':>22} {'mesh':>5} {'tol':>6} {'cpu s':>7} {'wall s':>7} {'solves':>7} {'wear err':>9} "
          f"{'a err':>8}")
    out = {}
    for title, ref, runs in cases:
        if "error" in ref:
            print(f"{title:>22} reference failed: {ref['error']}")
            continue
        wear = (lambda r: r["pin_mm"] + r["disc_mm"]) if title.startswith("ring") else (lambda r: r["pin_mm"])
        print(f"{title:>22} {ref['mesh']:5.3g} {ref['tol']:6.3g} {ref['cpu_s']:7.2f} {ref['wall_s']:7.2f} "
              f"{ref['solves']:7d} {'(ref)':>9} {'(ref)':>8}")
        rows = []
        for args in runs:
            r = run_sub(*args)
            if "error" in r:
                print(f"{title:>22} {args[1:]} failed: {r['error'][:60]}")
                continue
            r["wear_err"], r["a_err"] = wear(r) / wear(ref) - 1, r["a_mm"] / ref["a_mm"] - 1
            rows.append(r)
            print(f"{'':>22} {r['mesh']:5.3g} {r['tol']:6.3g} {r['cpu_s']:7.2f} {r['wall_s']:7.2f} {r['solves']:7d} "
                  f"{100 * r['wear_err']:+8.2f}% {100 * r['a_err']:+7.2f}%")
        out[title] = {"ref": ref, "runs": rows}
    results["conv"] = out


def _slope(xs, ys):
    import numpy as np

    lx, ly = np.log(xs), np.log(ys)
    return float(np.polyfit(lx, ly, 1)[0])


def part_3d(results):
    rows = [run_sub("3d", h) for h in D3_MESHES]
    print("\n4. 3D contact (half model, Hex1, half-space blocks 5 a), build + one solve")
    print(f"{'h/a':>6} {'nodes':>7} {'cpu s':>7} {'wall s':>7} {'peak MB':>8} {'p_max err':>9} {'a err':>8}")
    good = [r for r in rows if "error" not in r]
    for r in rows:
        if "error" in r:
            print(f"   failed: {r['error']}")
            continue
        print(f"{r['h']:6.3g} {r['nodes']:7d} {r['cpu_s']:7.2f} {r['wall_s']:7.2f} {r['peak_mb']:8.0f} "
              f"{100 * r['p_err']:+8.3f}% {100 * r['a_err']:+7.3f}%")
    if len(good) >= 2:
        n = [r["nodes"] for r in good]
        print(f"   scaling: cpu ~ n^{_slope(n, [r['cpu_s'] for r in good]):.2f} over all sizes; between the two "
              f"finest: cpu ~ n^{_slope(n[-2:], [r['cpu_s'] for r in good[-2:]]):.2f}, peak memory ~ "
              f"n^{_slope(n[-2:], [r['peak_mb'] for r in good[-2:]]):.2f} (target at h 0.1: <= 5 s, <= 1 GB)")
    results["3d"] = rows


def part_threads(results):
    cases = (("3d", 0.2), ("pod-axi", 0, 0), ("pod-3d", 0, 0))
    print("\n5. BLAS threads: one (our default) vs the libraries' default (LIFEPREDICT_BLAS_THREADS=0)")
    print(f"{'case':>14} {'1 thr cpu':>9} {'1 thr wall':>10} {'lib cpu':>8} {'lib wall':>9} {'wall ratio':>10}")
    rows = []
    for case in cases:
        one = run_sub(*case, env={"LIFEPREDICT_BLAS_THREADS": "1"})
        lib = run_sub(*case, env={"LIFEPREDICT_BLAS_THREADS": "0"})
        if "error" in one or "error" in lib:
            print(f"{case[0]:>14} failed: {one.get('error') or lib.get('error')}")
            continue
        print(f"{case[0]:>14} {one['cpu_s']:9.2f} {one['wall_s']:10.2f} {lib['cpu_s']:8.2f} {lib['wall_s']:9.2f} "
              f"{one['wall_s'] / lib['wall_s']:10.2f}")
        rows.append({"case": case, "one": one, "lib": lib})
    results["threads"] = rows


STARTUP_SURROGATE = """
from surrogate.build import DEFAULT_MODEL
from surrogate.persist import load_model
m = load_model(DEFAULT_MODEL)
m.query(load_n=0.4, radius_mm=0.794, ec_mpa=161290.0, kd=13.5e-9, friction=0.0, cycles=[10.0, 1e4],
        sliding_per_cycle_mm=18.85, velocity_mm_s=400.0, allow_extrapolation=True)
"""


def part_startup(results, repeat):
    py = sys.executable
    giwm = [py, "-m", "lifepredict", "giwm", "pin", "--load", "0.2", "--radius", "0.5", "--pin-material",
            "si3n4", "--disc-material", "si3n4", "--kd", "1e-6", "--distance", "500000", "--json"]
    cmds = {"python -c 'import numpy'": [py, "-c", "import numpy"],
            "lifepredict --help": [py, "-m", "lifepredict", "--help"],
            "argument error": [py, "-m", "lifepredict", "giwm", "pin", "--load", "x"],
            "input error (--load -1)": giwm[:6] + ["-1"] + giwm[7:],
            "giwm pin 500 m --json": giwm,
            "surrogate load + query": [py, "-c", STARTUP_SURROGATE],
            "surrogate predict (CLI)": [py, "-m", "lifepredict", "surrogate", "predict", "--load", "0.2", "--radius",
                                        "0.794", "--pin-material", "si3n4", "--disc-material", "si3n4", "--friction",
                                        "0.5", "--track-radius", "3", "--velocity", "400", "--cycles", "10,1000",
                                        "--kd", "1.35e-8", "--json"]}
    times = {k: [] for k in cmds}
    cpu = {k: [] for k in cmds}
    for _ in range(repeat):
        for k, c in cmds.items():  # interleaved: the box's load drifts over a run
            r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
            t = time.perf_counter()
            rc = subprocess.run(c, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT).returncode
            times[k].append(time.perf_counter() - t)
            if rc != (2 if "error" in k else 0):  # a failing command would time its error path
                raise SystemExit(f"start-up: {' '.join(c)} exited {rc}")
            r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu[k].append(r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime)
    base = statistics.median(times["python -c 'import numpy'"])
    base_cpu = statistics.median(cpu["python -c 'import numpy'"])
    print(f"\n6. Start-up: medians of {repeat} interleaved runs (whole process)")
    print(f"{'command':>26} {'wall s':>7} {'cpu s':>7} {'/ numpy wall':>12} {'/ numpy cpu':>11} {'target':>16}")
    targets = {"lifepredict --help": "<= 2x numpy", "argument error": "<= 2x numpy",
               "input error (--load -1)": "<= 2x numpy",
               "giwm pin 500 m --json": "<= 1 s", "surrogate load + query": "<= 0.5 s",
               "surrogate predict (CLI)": "<= 0.5 s"}
    out = {}
    for k in cmds:
        w, c = statistics.median(times[k]), statistics.median(cpu[k])
        out[k] = {"wall_s": w, "cpu_s": c, "runs": times[k]}
        print(f"{k:>26} {w:7.3f} {c:7.3f} {w / base:12.2f} {c / base_cpu:11.2f} {targets.get(k, ''):>16}")
    results["startup"] = out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--only", nargs="+", choices=PARTS, help="run these parts only")
    ap.add_argument("--repeat", type=int, default=7, help="start-up: interleaved runs per command (default 7)")
    ap.add_argument("--hertz-repeat", type=int, default=5,
                    help="hertz: interleaved fresh-process runs per case (default 5)")
    ap.add_argument("--json", metavar="FILE", help="also write all measurements as JSON")
    ap.add_argument("--worker", nargs="+", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.worker:
        print(json.dumps(worker(a.worker)))
        return
    parts = a.only or PARTS
    t0 = time.perf_counter()
    try:
        import tamaas
        tam = f"tamaas {tamaas.__version__}"
    except ImportError:
        tam = "tamaas NOT installed (pip install tamaas, the .[bench] extra): BEM rows will fail"
    print(f"Peer benchmark, {tam}; python {sys.version.split()[0]}, {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.1f}; BLAS threads in the workers: "
          f"{os.environ.get('LIFEPREDICT_BLAS_THREADS', '1 (default)')}")
    results = {}
    for part in parts:
        if part == "startup":
            part_startup(results, a.repeat)
        elif part == "hertz":
            part_hertz(results, a.hertz_repeat)
        else:
            globals()[f"part_{part}"](results)
    print(f"\nwhole run {time.perf_counter() - t0:.0f} s; load average now {os.getloadavg()[0]:.1f}")
    if a.json:
        Path(a.json).write_text(json.dumps(results, indent=1, default=str))


if __name__ == "__main__":
    main()
