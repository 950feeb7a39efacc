"""Benchmark of the tooth-pair FE (issue 11 item 1) and the FE flank wear (item 2): run time against error.

Tables (printed, and written as JSON with --json):
  1. textbook steel pair (tests/data/spur_steel_m1_z20_40.toml: m 1, z 20/40, P' = 200 N/mm) at the
     pitch point against Hertz (p_max, half width) and ISO 6336 c'_th, per contact mesh size
     (element size / Hertz half width); at the outer points of single contact against ISO 6336-3
     Y_F Y_S. Targets: p_max <= 1 %, stiffness <= 15 %, root stress <= 10 %, one roll angle <= 2 s.
  2. the shipped planetary (lifepredict/data/planetary_si3n4.toml): both stages at the pitch point and
     in a double-contact position (time, dofs, load share, p_max vs Hertz).
  3. --wear: FE flank wear life of the planetary (kD = 13.5e-9 mm^2/N, the shipped calibration's) next to
     the Winkler path: life, max wear, worn p_max along the path (target <= 5 min for the FE life).
  4. --compare [REF]: one roll angle before/after the issue-11 speed-ups: the code of git commit REF
     (default 6cac7c6, before them; unpacked with ``git archive`` into a temporary folder) against the
     working tree, for the steel pair (pitch point and a double-contact position) and both planetary
     stages at the pitch point. Every run is a fresh
     subprocess, before and after interleaved, ``--runs`` each (medians): "cold" = the first build +
     solve in the process (lazy imports, outline caches), "warm" = the median of three more in the same
     process, "CLI" = wall time of ``lifepredict fe contact --scene gear-pair ... --json`` (process start,
     imports, build, solve, JSON). p_max error vs Hertz (of the pair with the highest pressure, with its
     FE load and flank radii) and the largest relative difference of the results between the two versions (max_pressure_mpa,
     load_share, mesh_stiffness_n_mm_um, transmission_error_um, root_stress_mpa; must stay <= 1e-9).
  5. --memory: bounded memory of the FE flank wear (issue 21 item 5). (a) per position: resident memory
     (growth of this process's RSS) and build CPU of one full position model (``ToothContactModel``:
     meshes, bases, stiffness, factorisation) at the root-stress fillet mesh m/20 and at the wear
     models' m/10, against its condensed contact operator (``.condensed()``, what ``FEMeshWear``
     keeps), both stages of the shipped planetary; (b) ``lifepredict report --fe`` in a fresh process (wall and CPU time, peak
     resident memory of the process) against the position count, on the shipped planetary and on a ZrO2
     micro planetary of the design space (sun 20, planet 16, ring 52, m 0.15, 4 planets: the issue's).
     Targets: shipped <= 30 s and <= 1.5 GB; design space <= 60 s and <= 2 GB (2-core machine).
"time" is the wall time of one build + solve in this process (the machine is shared: fluctuates).
Usage: python benchmarks/bench_gear_fe.py [--quick] [--wear] [--compare [REF] [--runs N]] [--memory [N ...]]
       [--json OUT.json]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

STEEL = ROOT / "tests" / "data" / "spur_steel_m1_z20_40.toml"
PLANETARY = ROOT / "lifepredict" / "data" / "planetary_si3n4.toml"


def steel_table(sizes):
    from test_gear_fe_contact import iso_c_th, iso_yf_ys   # the ISO formulas of the tests (GEARS.md)

    from lifepredict.gears import fe
    from lifepredict.gears.geometry import load_scene
    from lifepredict.physics.hertz import line_contact

    scene = load_scene(STEEL)
    st = scene.stages[0]
    g = st.geometry
    xi = g.xi_pitch_mm
    rho2 = g.line_length_mm - xi
    hz = line_contact(st.load_n_mm, xi * rho2 / (xi + rho2), st.ec_mpa)
    c_th = iso_c_th(20, 40)
    rows = []
    print(f"steel pair, pitch point: Hertz p_max {hz.p_max_mpa:.1f} MPa, b {1e3 * hz.b_mm:.2f} um, "
          f"ISO c'_th {c_th:.2f} N/(mm um)")
    print(f"{'mesh':>6} {'dofs':>7} {'time s':>7} {'p_max err':>10} {'b err':>8} {'c FE':>7} {'c err':>7}")
    for ms in sizes:
        t0 = time.perf_counter()
        model, res, _, _ = fe.tooth_contact(scene, position_mm=xi, mesh_size=ms)
        wall = time.perf_counter() - t0
        row = {"mesh_size": ms, "dofs": model.n_dofs, "time_s": wall,
               "p_max_err": res.max_pressure_mpa / hz.p_max_mpa - 1,
               "b_err": res.contact_half_width_mm / hz.b_mm - 1, "stiffness": res.mesh_stiffness_n_mm_um,
               "stiffness_err": res.mesh_stiffness_n_mm_um / c_th - 1}
        rows.append(row)
        print(f"{ms:6.3f} {row['dofs']:7d} {wall:7.2f} {100 * row['p_max_err']:9.3f}% {100 * row['b_err']:7.2f}% "
              f"{row['stiffness']:7.2f} {100 * row['stiffness_err']:6.1f}%")
    eps = g.contact_ratio
    root = []
    for which, xi_r, z, ra in (("pinion", g.xi_start_mm + 0.999 * g.base_pitch_mm, 20, 11.0),
                               ("gear", g.xi_end_mm - 0.999 * g.base_pitch_mm, 40, 21.0)):
        t0 = time.perf_counter()
        _, res, _, _ = fe.tooth_contact(scene, position_mm=xi_r)
        wall = time.perf_counter() - t0
        yf, ys = iso_yf_ys(z, 0.0, ra, eps)
        iso = st.load_n_mm * math.cos(math.radians(20)) * yf * ys
        root.append({"gear": which, "fe_mpa": res.root_stress_mpa[which], "iso_mpa": iso, "Y_F": yf, "Y_S": ys,
                     "ratio": res.root_stress_mpa[which] / iso, "time_s": wall})
        print(f"root stress {which} at its outer point of single contact: FE {res.root_stress_mpa[which]:.1f} MPa, "
              f"ISO (Y_F {yf:.3f}, Y_S {ys:.3f}) {iso:.1f} MPa, ratio {res.root_stress_mpa[which] / iso:.3f}, "
              f"{wall:.2f} s")
    return {"pitch": rows, "root": root}


def planetary_table():
    from lifepredict.gears import fe
    from lifepredict.gears.geometry import load_scene
    from lifepredict.physics.hertz import line_contact

    scene = load_scene(PLANETARY)
    rows = []
    print(f"{'stage':>12} {'xi mm':>7} {'pairs':>5} {'dofs':>7} {'time s':>7} {'shares':>14} {'p_max':>7} "
          f"{'Hertz':>7} {'c N/mm/um':>9} {'root MPa':>16}")
    for st in scene.stages:
        g = st.geometry
        for xi in (g.xi_pitch_mm, g.xi_start_mm + 0.3 * (g.path_length_mm - g.base_pitch_mm)):
            t0 = time.perf_counter()
            model, res, _, _ = fe.tooth_contact(scene, st.name, position_mm=xi)
            wall = time.perf_counter() - t0
            # Hertz of the pair with the highest pressure (p_max is the maximum over the pairs), its FE load
            ref = max(res.pairs, key=lambda q: q.max_pressure_mpa)
            hz = line_contact(ref.load_n_mm, float(g.equivalent_radius_mm(ref.xi_mm)), st.ec_mpa)
            row = {"stage": st.name, "xi_mm": xi, "pairs": len(res.pairs), "dofs": model.n_dofs, "time_s": wall,
                   "load_share": res.load_share, "p_max_mpa": res.max_pressure_mpa, "hertz_mpa": hz.p_max_mpa,
                   "stiffness": res.mesh_stiffness_n_mm_um, "root_stress_mpa": res.root_stress_mpa}
            rows.append(row)
            print(f"{st.name:>12} {xi:7.4f} {len(res.pairs):5d} {model.n_dofs:7d} {wall:7.2f} "
                  f"{'/'.join(f'{s:.3f}' for s in res.load_share):>14} {res.max_pressure_mpa:7.1f} {hz.p_max_mpa:7.1f} "
                  f"{res.mesh_stiffness_n_mm_um:9.2f} {res.root_stress_mpa['pinion']:7.2f}/{res.root_stress_mpa['gear']:.2f}")
    return rows


def wear_table():
    import numpy as np

    from lifepredict.gears.fe_wear import simulate_fe_wear
    from lifepredict.gears.geometry import load_scene
    from lifepredict.gears.wear import simulate_wear

    scene = load_scene(PLANETARY)
    kd = 13.5e-9
    out = []
    t_all = time.perf_counter()
    for st in scene.stages:
        t0 = time.perf_counter()
        h = simulate_fe_wear(scene, st, kd, scene.allowable_wear_mm)
        t_fe = time.perf_counter() - t0
        t0 = time.perf_counter()
        w = simulate_wear(st.geometry, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2, kd,
                          (st.meshes_per_input_rev1, st.meshes_per_input_rev2), scene.allowable_wear_mm)
        t_w = time.perf_counter() - t0

        def rough(p):
            """mean |p_j - (p_j-1 + p_j+1)/2| / mean p over the loaded positions: position-to-position jitter."""
            p = np.asarray(p)[np.asarray(p) > 0]
            return float(np.mean(np.abs(p[1:-1] - 0.5 * (p[2:] + p[:-2]))) / np.mean(p)) if p.size > 2 else 0.0

        row = {"stage": st.name, "fe_life_rev": h.life_revolutions, "winkler_life_rev": w.life_revolutions,
               "fe_time_s": t_fe, "winkler_time_s": t_w, "fe_jumps": int(len(h.revolutions) - 1),
               "fe_worn_p_max_range_mpa": [float(np.min(h.last.p_max_mpa[h.last.load_n_mm > 0])),
                                           float(np.max(h.last.p_max_mpa))],
               "winkler_worn_p_max_range_mpa": [float(np.min(w.last.p_max_mpa[w.last.load_n_mm > 0])),
                                                float(np.max(w.last.p_max_mpa))],
               "fe_worn_p_jitter": rough(h.last.p_max_mpa), "winkler_worn_p_jitter": rough(w.last.p_max_mpa)}
        out.append(row)
        print(f"{st.name}: life FE {h.life_revolutions:.4g} rev ({t_fe:.0f} s, {row['fe_jumps']} jumps) vs Winkler "
              f"{w.life_revolutions:.4g} rev ({t_w:.1f} s); worn p_max FE {row['fe_worn_p_max_range_mpa'][0]:.0f}.."
              f"{row['fe_worn_p_max_range_mpa'][1]:.0f} MPa (jitter {100 * row['fe_worn_p_jitter']:.1f} %), Winkler "
              f"{row['winkler_worn_p_max_range_mpa'][0]:.0f}..{row['winkler_worn_p_max_range_mpa'][1]:.0f} MPa "
              f"(jitter {100 * row['winkler_worn_p_jitter']:.1f} %)")
    print(f"FE wear life of the planetary: {time.perf_counter() - t_all:.0f} s in all")
    return out


BEFORE_REF = "6cac7c6"     # the last commit before the issue-11 speed-ups of the tooth-pair FE
CASES = (("steel", STEEL, None, "pitch"), ("steel", STEEL, None, "double"),
         ("sun-planet", PLANETARY, "sun-planet", "pitch"), ("planet-ring", PLANETARY, "planet-ring", "pitch"))


def _position(g, where):
    """xi [mm] of a case: the pitch point, or a double-contact position (as in planetary_table)."""
    return g.xi_pitch_mm if where == "pitch" else g.xi_start_mm + 0.3 * (g.path_length_mm - g.base_pitch_mm)


def _worker(root, path, stage, where, repeats):
    """One fresh process on the code in ``root``: cold + warm build/solve at one position (JSON on stdout)."""
    sys.path.insert(0, root)
    import fem.tooth_contact
    from lifepredict.gears import fe
    from lifepredict.gears.geometry import load_scene
    from lifepredict.physics.hertz import line_contact

    if not fem.tooth_contact.__file__.startswith(root):
        raise SystemExit(f"imported {fem.tooth_contact.__file__}, not the code in {root}")
    scene = load_scene(path)
    st = fe.find_stage(scene, stage)
    g = st.geometry
    times = []
    for _ in range(1 + repeats):
        t0 = time.perf_counter()
        _, res, _, xi = fe.tooth_contact(scene, stage, position_mm=_position(g, where))
        times.append(time.perf_counter() - t0)
    # Hertz of the pair with the highest pressure, with its FE load and flank radii
    ref = max(res.pairs, key=lambda q: q.max_pressure_mpa)
    hz = line_contact(ref.load_n_mm, float(g.equivalent_radius_mm(ref.xi_mm)), st.ec_mpa)
    print(json.dumps({"cold_s": times[0], "warm_s": statistics.median(times[1:]), "hertz_mpa": hz.p_max_mpa,
                      "max_pressure_mpa": res.max_pressure_mpa, "load_share": res.load_share,
                      "mesh_stiffness_n_mm_um": res.mesh_stiffness_n_mm_um,
                      "transmission_error_um": res.transmission_error_um,
                      "root_stress_mpa": [res.root_stress_mpa["pinion"], res.root_stress_mpa["gear"]]}))


def _run(cmd, cwd, env=None):
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    if proc.returncode:
        raise RuntimeError(f"{' '.join(map(str, cmd))} failed:\n{proc.stderr[-2000:]}")
    return proc.stdout, wall


def _results(d):
    return [d["max_pressure_mpa"], *d["load_share"], d["mesh_stiffness_n_mm_um"], d["transmission_error_um"],
            *d["root_stress_mpa"]]


def compare_table(ref=BEFORE_REF, runs=5):
    """Before/after table of one roll angle (see the module docstring, item 4)."""
    with tempfile.TemporaryDirectory(prefix="bench_gear_fe_") as tmp:
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", "--format=tar", ref, "fem", "lifepredict"],
                                 capture_output=True, check=True).stdout
        subprocess.run(["tar", "-x", "-C", tmp], input=archive, check=True)
        versions = {"before": tmp, "after": str(ROOT)}
        # as a user runs it: byte code cached (here PYTHONDONTWRITEBYTECODE may be set, which made every
        # process compile the project's modules again, ~0.1 s), in a private cache warmed once per version
        env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
        env["PYTHONPYCACHEPREFIX"] = str(Path(tmp) / "pycache")
        for root in versions.values():
            _run(_cli_cmd(root, STEEL, None, "pitch"), ROOT, env)
        out = {(v, c[0], c[3]): {"cold": [], "warm": [], "cli": [], "res": None} for v in versions for c in CASES}
        for _ in range(runs):                       # interleaved: the box's load hits both alike
            for name, path, stage, where in CASES:
                for v, root in versions.items():
                    stdout, _ = _run([sys.executable, __file__, "--worker", root, str(path), stage or "", where, "3"],
                                     ROOT, env)
                    d = json.loads(stdout.strip().splitlines()[-1])
                    cell = out[(v, name, where)]
                    cell["cold"].append(d["cold_s"])
                    cell["warm"].append(d["warm_s"])
                    cell["res"] = d
                    _, wall = _run(_cli_cmd(root, path, stage, where), ROOT, env)
                    cell["cli"].append(wall)
    rows = []
    print(f"one roll angle, before ({ref}) / after (working tree), medians of {runs} interleaved fresh processes; "
          "p_max error vs Hertz of the pair with the highest pressure (its FE load)")
    print(f"{'scene':>12} {'position':>8} {'cold s':>13} {'warm s':>13} {'CLI s':>13} {'p_max err vs Hertz':>21} "
          f"{'max rel diff':>12}")
    for name, _, _, where in CASES:
        b, a = out[("before", name, where)], out[("after", name, where)]
        med = {k: (statistics.median(b[k]), statistics.median(a[k])) for k in ("cold", "warm", "cli")}
        err = [d["res"]["max_pressure_mpa"] / d["res"]["hertz_mpa"] - 1 for d in (b, a)]
        diff = max(abs(x - y) / abs(x) for x, y in zip(_results(b["res"]), _results(a["res"])))
        rows.append({"scene": name, "position": where, **{f"{k}_s": list(v) for k, v in med.items()},
                     "p_max_err_vs_hertz": err, "max_rel_diff": diff})
        hertz = f"{100 * err[0]:+8.3f}% / {100 * err[1]:+7.3f}%"
        print(f"{name:>12} {where:>8} " + " ".join(f"{x:5.2f} / {y:5.2f}" for x, y in med.values())
              + f" {hertz} {diff:12.1e}")
    return rows


def _cli_cmd(root, path, stage, where):
    """``lifepredict fe contact --scene gear-pair`` at one position, on the code in ``root``."""
    return [sys.executable, "-c", f"import sys; sys.path.insert(0, {root!r}); from lifepredict.cli import main; "
            "sys.exit(main())", "fe", "contact", "--scene", "gear-pair", "--gear", str(path), "--position-mm",
            _xi(path, stage, where), "--json"] + (["--stage", stage] if stage else [])


def _xi(path, stage, where):
    from lifepredict.gears import fe
    from lifepredict.gears.geometry import load_scene

    return repr(_position(fe.find_stage(load_scene(path), stage).geometry, where))


# ------------------------------------------------------------------------------------ --memory
CALIBRATION = ROOT / "lifepredict" / "data" / "si3n4_calibration.json"


def _rss_mb() -> float:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS"):
                return int(line.split()[1]) / 1024
    return float("nan")


def zro2_planetary(directory) -> Path:
    """The issue's ZrO2 micro planetary (sun 20, planet 16, ring 52, m 0.15, 4 planets) from the shipped
    scene (profile shifts kept: planet +0.2, ring +0.4, both centre distances 2.7 mm + shift)."""
    text = PLANETARY.read_text(encoding="utf-8")
    for old, new in (("module_mm = 0.1", "module_mm = 0.15"), ("planets = 3", "planets = 4"),
                     ('material = "si3n4"', 'material = "zro2"')):
        text = text.replace(old, new)
    for gear, z in (("sun", 20), ("planet", 16), ("ring", 52)):
        head = f"[gears.{gear}]\nteeth = "
        i = text.index(head) + len(head)
        text = text[:i] + str(z) + text[text.index("\n", i):]
    path = Path(directory) / "planetary_zro2.toml"
    path.write_text(text, encoding="utf-8")
    return path


def _memory_worker(mode, scene_path, positions):
    """One measurement in this (fresh) process; prints one JSON line."""
    import gc
    import resource

    if mode == "position":
        from lifepredict.gears.fe import tooth_pair
        from lifepredict.gears.geometry import load_scene
        from fem.tooth_condensed import WEAR_FILLET_REL
        from fem.tooth_contact import ToothContactModel

        scene = load_scene(scene_path)
        rows = []
        for st, hf in [(st, hf) for st in scene.stages for hf in (1 / 20, WEAR_FILLET_REL)]:
            pair, g = tooth_pair(scene, st), st.geometry
            xi = g.xi_start_mm + 0.5 / 12 * g.base_pitch_mm      # the first position (double contact)
            opts = dict(mesh_size=0.15, zone=4.0, h_fillet_rel=hf)
            ToothContactModel(pair, xi, st.load_n_mm, **opts)   # warm: imports, caches
            gc.collect()
            r0, c0 = _rss_mb(), time.process_time()
            model = ToothContactModel(pair, xi, st.load_n_mm, **opts)
            r1, cpu = _rss_mb(), time.process_time() - c0
            factor_mb = 0.0
            for body in model.bodies.values():
                f = body.factor
                if getattr(f, "lu", None) is not None:
                    factor_mb += 12e-6 * (f.lu.L.nnz + f.lu.U.nnz)
                elif getattr(f, "chol", None) is not None:
                    factor_mb += 12e-6 * f.chol.L().nnz
            k_mb = sum(1e-6 * (b.k.data.nbytes + b.k.indices.nbytes + b.k.indptr.nbytes) for b in model.bodies.values())
            cond = model.condensed()
            rows.append({"stage": st.name, "fillet_rel": hf, "build_cpu_s": cpu, "nodes": sum(b.sector.mesh.p.shape[1] for b in model.bodies.values()),
                         "full_model_rss_mb": r1 - r0, "factor_mb": factor_mb, "stiffness_mb": k_mb,
                         "condensed_mb": cond.nbytes / 1e6, "backend": model.bodies["pinion"].factor.backend_})
            del model
        print(json.dumps({"positions": rows}))
        return
    import contextlib
    import io

    from lifepredict.cli import main as cli

    args = ["report", scene_path, "--calibration", str(CALIBRATION), "--fe", "--positions", positions,
            "--allow-material-mismatch", "--json", "--out", tempfile.mkdtemp(prefix="bench-memory-")]
    t0, c0 = time.perf_counter(), time.process_time()
    with contextlib.redirect_stdout(io.StringIO()) as out, contextlib.redirect_stderr(io.StringIO()):
        code = cli(args)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    ru = resource.getrusage(resource.RUSAGE_SELF)
    try:
        life = json.loads(out.getvalue()).get("life", {})
    except ValueError:
        life = {}
    print(json.dumps({"wall_s": wall, "cpu_s": cpu, "peak_rss_gb": ru.ru_maxrss / 1024 ** 2, "exit": code,
                      "life": life}))


def _memory_run(mode, scene_path, positions="0"):
    env = dict(os.environ, OMP_NUM_THREADS="1")
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, __file__, "--memory-worker", mode, str(scene_path), str(positions)],
                         capture_output=True, text=True, env=env, check=True)
    return {**json.loads(out.stdout.strip().splitlines()[-1]), "process_wall_s": time.perf_counter() - t0}


def memory_table(position_counts):
    tmp = tempfile.mkdtemp(prefix="bench-memory-")
    scenes = {"shipped Si3N4": PLANETARY, "ZrO2 20/16/52": zro2_planetary(tmp)}
    per = _memory_run("position", PLANETARY)["positions"]
    print("memory per position (shipped planetary, one position model of each stage)")
    print(f"{'stage':>12} {'fillet/m':>8} {'nodes':>6} {'build CPU s':>11} {'full model MB':>13} {'factor MB':>9} "
          f"{'stiffness MB':>12} {'condensed MB':>12} backend")
    for r in per:
        print(f"{r['stage']:>12} {r['fillet_rel']:8.3f} {r['nodes']:6d} {r['build_cpu_s']:11.2f} "
              f"{r['full_model_rss_mb']:13.0f} {r['factor_mb']:9.0f} "
              f"{r['stiffness_mb']:12.1f} {r['condensed_mb']:12.3f} {r['backend']}")
    rows = []
    print("report --fe (fresh process; CPU = this process's user + system; peak RSS of the process)")
    print(f"{'scene':>14} {'positions':>9} {'wall s':>7} {'process s':>9} {'CPU s':>6} {'peak RSS GB':>11} exit")
    for name, path in scenes.items():
        for n in position_counts:
            r = _memory_run("report", path, n)
            rows.append({"scene": name, "positions": n, **r})
            print(f"{name:>14} {n:9d} {r['wall_s']:7.1f} {r['process_wall_s']:9.1f} {r['cpu_s']:6.1f} "
                  f"{r['peak_rss_gb']:11.2f} {r['exit']}",
                  flush=True)
    return {"per_position": per, "report": rows}


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--worker":
        _worker(sys.argv[2], sys.argv[3], sys.argv[4] or None, sys.argv[5], int(sys.argv[6]))
        return
    if len(sys.argv) > 1 and sys.argv[1] == "--memory-worker":
        _memory_worker(*sys.argv[2:5])
        return
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="one mesh size only")
    ap.add_argument("--wear", action="store_true", help="also the FE wear life of the planetary (minutes)")
    ap.add_argument("--compare", nargs="?", const=BEFORE_REF, metavar="REF",
                    help=f"only the before/after table against git commit REF (default {BEFORE_REF})")
    ap.add_argument("--runs", type=int, default=5, help="--compare: fresh processes per version and scene")
    ap.add_argument("--memory", nargs="*", type=int, metavar="N",
                    help="only the memory tables: report --fe at these position counts (default 12 24)")
    ap.add_argument("--json", metavar="OUT.json")
    a = ap.parse_args()
    if a.memory is not None:
        res = {"memory": memory_table(a.memory or [12, 24])}
    elif a.compare:
        res = {"compare": compare_table(a.compare, a.runs)}
    else:
        res = {"steel": steel_table([0.1] if a.quick else [0.2, 0.15, 0.1, 0.07]), "planetary": planetary_table()}
        if a.wear:
            res["wear"] = wear_table()
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=2), encoding="utf-8")


if __name__ == "__main__":
    main()
