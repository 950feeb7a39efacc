"""Surrogate benchmark: the same queries answered by FE, the GIWM and the shipped surrogate.

FE (``fem.wear_scenes.simulate_pin_wear`` through ``surrogate.simulators.run_fe_wear_processor``,
at the shipped model's own solver settings) is the reference. The queries are a fresh
Latin hypercube (``--seed``, never trained on) in the shipped model's design space; each
FE run gives the wear curve at 11 log-spaced distances, and every point of it that lies
inside the model's training envelope is one query.

Prints:
1. the cost to build the shipped model's training set (from its model card: cases, rows,
   jobs, sweep wall time, fit time, file size);
2. per method (FE, GIWM, rigid closed form, surrogate one query, surrogate vectorised):
   time per query and the relative wear-depth error against FE (RMS and max) on the same
   query points;
3. per FE case: its dimensionless inputs, FE wall time and the errors of GIWM and surrogate;
4. with ``--convergence``: the FE reference's own discretisation error, the shipped settings
   (and the coarse test settings) against a finer run, at both ends of the design;
5. friction (issue 11 item 4): held-out 3D frictional FE runs (``--friction-cases``, LHS seed
   ``--friction-seed`` over friction 0..1): per run mu, FE wall time and the surrogate's errors,
   then RMS, max, 2-sigma band coverage and time per query; plus the FE's own step-control
   scatter on those runs (tolerance 4x finer) that the band has to cover;
6. with ``--startup N`` (alone: no FE runs): load + first query of the shipped model in fresh
   processes, N interleaved runs, medians: in-process phases (import of surrogate.persist,
   load_model, first and second query) and whole-process wall/CPU of that script and of
   ``lifepredict surrogate predict`` (the issue 10 target: load + first query <= 0.5 s),
   against ``python -c "import numpy"``; plus the heavy modules each process loaded.
Timings are wall clock on a shared 2-core machine: expect noise of tens of percent.

    python benchmarks/bench_surrogate.py [--cases 5] [--seed 4242] [--convergence] [--friction-cases 8]
        [--friction-seed 4343]
    python benchmarks/bench_surrogate.py --startup 9
"""
from __future__ import annotations

import argparse
import json
import time
import warnings

import numpy as np
import pandas as pd

from lifepredict.physics.giwm import pin_wear
from lifepredict.calibration.window import OperatingWindow
from surrogate.build import DEFAULT_CARD, DEFAULT_MODEL, default_space
from surrogate.doe import latin_hypercube, realise
from surrogate.model import INPUT_COLUMNS, closed_form_depth_mm, dimensionless
from surrogate.persist import load_model
from surrogate.simulators import SolverSettings, run_fe_wear_processor

WIDE = OperatingWindow((1e-3, 1e5), (1.0, 1e4))  # the query-time test is not about the kD window


def time_it(fun, repeat):
    """(wall, CPU) seconds per call. On a shared machine the wall time includes waiting for a
    core; the process CPU time is close to what an idle machine's wall time would be. Warmed
    up by min(repeat, 50) calls first: a fresh process's first ~200 single queries ran ~1.5x
    slower than the steady state (measured), which the timing is not about."""
    for _ in range(min(repeat, 50)):
        fun()
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(repeat):
        fun()
    return (time.perf_counter() - t0) / repeat, (time.process_time() - c0) / repeat


def timed(fun):
    t0, c0 = time.perf_counter(), time.process_time()
    out = fun()
    return out, time.perf_counter() - t0, time.process_time() - c0


def inside(model, X):
    d = dimensionless(X)
    ok = np.ones(len(X), bool)
    for k in ("pi_s", "load_group", "friction"):
        ok &= (d[k] >= model.envelope_[k][0]) & (d[k] <= model.envelope_[k][1])
    return ok


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=5, help="held-out FE runs (default 5)")
    ap.add_argument("--seed", type=int, default=4242, help="LHS seed of the held-out runs (default 4242)")
    ap.add_argument("--convergence", action="store_true", help="also Table 4 (FE settings vs a finer run)")
    ap.add_argument("--friction-cases", type=int, default=8,
                    help="held-out 3D frictional FE runs (Table 5, default 8; 0: skip)")
    ap.add_argument("--friction-seed", type=int, default=4343, help="LHS seed of the frictional runs (default 4343)")
    ap.add_argument("--startup", type=int, default=0, metavar="N",
                    help="only Table 6: load + first query in N interleaved fresh processes")
    args = ap.parse_args()
    if args.startup:
        startup(args.startup)
        return
    warnings.simplefilter("ignore")
    model = load_model(DEFAULT_MODEL)
    card = json.loads(DEFAULT_CARD.read_text())
    settings = SolverSettings(**model.provenance_["solver_settings"])

    print("Table 1 - cost to build the shipped training set (surrogate/data/default_surrogate.json)")
    b = card["build"]
    print(f"{'simulator':>9} {'cases':>6} {'rows':>6} {'jobs':>5} {'sweep_s':>8} {'per_case_s':>11} {'fit_s':>6} "
          f"{'model_kB':>9}")
    print(f"{card['simulator']:>9} {card['n_cases']:6d} {card['n_rows']:6d} {b['n_jobs']:5d} {b['sweep_wall_s']:8.1f} "
          f"{b['sweep_wall_s'] * b['n_jobs'] / card['n_cases']:11.2f} {b['fit_s']:6.2f} {card['size_bytes'] / 1024:9.0f}")

    cases = realise(latin_hypercube(default_space("fe"), args.cases, args.seed))
    rows, per_case = [], []
    for i, c in enumerate(cases):
        fe, t_fe, c_fe = timed(lambda: run_fe_wear_processor(c, settings))
        s = fe["distance_mm"].to_numpy(float)
        curve, t_giwm, c_giwm = timed(lambda: pin_wear(c.load_n, c.radius_mm, c.ec_mpa, c.kd, c.run_distance_mm,
                                                       step_mm=c.run_distance_mm / settings.n_steps,
                                                       pressure=settings.pressure))
        giwm = np.interp(s, curve.distance_mm, curve.wear_depth_mm)  # on the GIWM step grid: exact points
        X = pd.DataFrame({"load_n": c.load_n, "radius_mm": c.radius_mm, "ec_mpa": c.ec_mpa, "kd": c.kd,
                          "friction": c.friction, "distance_mm": s})[list(INPUT_COLUMNS)]
        ok = inside(model, X)
        for j in np.flatnonzero(ok):
            rows.append({"case": i, **X.iloc[j].to_dict(), "cycles": s[j] / c.sliding_per_cycle_mm,
                         "spc": c.sliding_per_cycle_mm, "fe": fe["wear_depth_mm"].iloc[j], "giwm": giwm[j]})
        d = dimensionless(X.iloc[[-1]])
        per_case.append({"case": i, "lambda": float(d["load_group"][0]), "pi_s_end": float(d["pi_s"][0]),
                         "zeta_end": float(d["zeta"][0]), "n_in": int(ok.sum()), "fe_s": t_fe, "fe_cpu_s": c_fe,
                         "giwm_s": t_giwm, "giwm_cpu_s": c_giwm})
    q = pd.DataFrame(rows)
    X = q[list(INPUT_COLUMNS)]
    sur, lo, hi = model.predict_interval(X)
    q["surrogate"], q["lo"], q["hi"] = sur, lo, hi
    q["closed_form"] = closed_form_depth_mm(q.load_n, q.radius_mm, q.kd, q.distance_mm)

    def err(col, sel=slice(None)):
        rel = (q[col] / q["fe"] - 1.0).to_numpy()[sel]
        return float(np.sqrt(np.mean(rel**2))), float(np.abs(rel).max())

    # Query times. FE and GIWM: one run per curve (a run answers all of its cycle counts), so
    # their per-query time is the run's. Surrogate: query() is the designer's path (window
    # check, band, pressure); predict_interval is the vectorised batch.
    pc = pd.DataFrame(per_case)
    r0 = q.iloc[0]
    t_query = time_it(lambda: model.query(load_n=r0.load_n, radius_mm=r0.radius_mm, ec_mpa=r0.ec_mpa, kd=r0.kd,
                                          friction=r0.friction, cycles=[r0.cycles], sliding_per_cycle_mm=r0.spc,
                                          velocity_mm_s=400.0, window=WIDE), 200)
    t_batch = np.array(time_it(lambda: model.predict_interval(X), 50)) / len(X)
    big = pd.concat([X] * max(1, 1000 // len(X)), ignore_index=True)
    t_big = np.array(time_it(lambda: model.predict_interval(big), 10)) / len(big)
    t_cf = np.array(time_it(lambda: closed_form_depth_mm(q.load_n, q.radius_mm, q.kd, q.distance_mm), 50)) / len(X)

    print(f"\nTable 2 - the same {len(q)} queries ({args.cases} held-out FE runs x in-envelope outputs, LHS seed "
          f"{args.seed}); relative wear-depth error vs FE")
    print(f"{'method':>38} {'wall_ms':>10} {'cpu_ms':>10} {'rms_err':>9} {'max_err':>9} {'speed-up_vs_FE':>15}")
    fe_ms = 1e3 * pc["fe_s"].mean()
    gi, cf, su = err("giwm"), err("closed_form"), err("surrogate")
    table = [("FE wear processor (reference, 1 run)", (pc["fe_s"].mean(), pc["fe_cpu_s"].mean()), (0.0, 0.0)),
             (f"GIWM pin_wear (1 run, {settings.n_steps} steps)", (pc["giwm_s"].mean(), pc["giwm_cpu_s"].mean()), gi),
             ("rigid closed form (vectorised)", t_cf, cf),
             ("surrogate query() (window, band)", t_query, su),
             (f"surrogate predict_interval, batch {len(X)}", t_batch, su),
             (f"surrogate predict_interval, batch {len(big)}", t_big, None)]
    for name, (wall, cpu), e in table:
        es = f"{e[0]:9.2e} {e[1]:9.2e}" if e is not None else f"{'':>9} {'':>9}"
        print(f"{name:>38} {1e3 * wall:10.4g} {1e3 * cpu:10.4g} {es} {fe_ms / (1e3 * wall):15.0f}")
    cover = float(np.mean((q["fe"] >= q["lo"]) & (q["fe"] <= q["hi"])))
    print(f"surrogate 2-sigma band contains FE at {100 * cover:.0f} % of the queries")

    print("\nTable 3 - per held-out FE case")
    print(f"{'case':>4} {'lambda':>9} {'Pi_s_end':>9} {'zeta_end':>9} {'n_in':>5} {'fe_s':>6} {'giwm_max':>9} "
          f"{'sur_rms':>9} {'sur_max':>9}")
    for r in per_case:
        sel = (q["case"] == r["case"]).to_numpy()
        if not sel.any():
            print(f"{r['case']:4d} {r['lambda']:9.2e} {r['pi_s_end']:9.2e} {r['zeta_end']:9.2e} {0:5d} {r['fe_s']:6.1f}")
            continue
        g, s_ = err("giwm", sel), err("surrogate", sel)
        print(f"{r['case']:4d} {r['lambda']:9.2e} {r['pi_s_end']:9.2e} {r['zeta_end']:9.2e} {r['n_in']:5d} "
              f"{r['fe_s']:6.1f} {g[1]:9.2e} {s_[0]:9.2e} {s_[1]:9.2e}")


    if args.convergence:
        convergence(settings)
    if args.friction_cases:
        frictional(model, settings, args.friction_cases, args.friction_seed)


STARTUP_PHASES = """
import json, sys, time
t0 = time.perf_counter()
from surrogate.persist import load_model
t1 = time.perf_counter()
m = load_model(sys.argv[1])
t2 = time.perf_counter()
q = dict(load_n=0.4, radius_mm=0.794, ec_mpa=161290.0, kd=13.5e-9, friction=0.0, cycles=[10.0, 1e4],
         sliding_per_cycle_mm=18.85, velocity_mm_s=400.0, allow_extrapolation=True)
m.query(**q)
t3 = time.perf_counter()
m.query(**q)
t4 = time.perf_counter()
heavy = ("sklearn", "skops", "pandas", "scipy", "threadpoolctl")
print(json.dumps({"import_s": t1 - t0, "load_s": t2 - t1, "first_query_s": t3 - t2, "second_query_s": t4 - t3,
                  "loaded": sorted({k.split(".")[0] for k in sys.modules if k.split(".")[0] in heavy})}))
"""

CLI_PREDICT = ["surrogate", "predict", "--load", "0.2", "--radius", "0.794", "--pin-material", "si3n4",
               "--disc-material", "si3n4", "--friction", "0.5", "--track-radius", "3", "--velocity", "400",
               "--cycles", "10,1000", "--kd", "1.35e-8", "--json"]


def startup(repeat: int):
    """Table 6: medians of ``repeat`` interleaved fresh processes (the box's load drifts)."""
    import os
    import resource
    import statistics
    import subprocess
    import sys

    py = sys.executable
    cmds = {"python -c 'import numpy'": [py, "-c", "import numpy"],
            "load + 2 queries (script)": [py, "-c", STARTUP_PHASES, str(DEFAULT_MODEL)],
            "lifepredict surrogate predict": [py, "-m", "lifepredict", *CLI_PREDICT]}
    wall = {k: [] for k in cmds}
    cpu = {k: [] for k in cmds}
    phases = []
    for _ in range(repeat):
        for k, c in cmds.items():
            r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
            t = time.perf_counter()
            r = subprocess.run(c, capture_output=True, text=True)
            wall[k].append(time.perf_counter() - t)
            r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu[k].append(r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime)
            if r.returncode != 0:
                raise SystemExit(f"start-up: {' '.join(c[:3])} exited {r.returncode}: {r.stderr[-400:]}")
            if k.startswith("load"):
                phases.append(json.loads(r.stdout.strip().splitlines()[-1]))
    print(f"Table 6 - start-up of the shipped surrogate: medians of {repeat} interleaved fresh processes "
          f"(load average {os.getloadavg()[0]:.1f})")
    print(f"{'command':>30} {'wall_s':>7} {'cpu_s':>7} {'/numpy wall':>12}")
    base = statistics.median(wall["python -c 'import numpy'"])
    for k in cmds:
        w = statistics.median(wall[k])
        print(f"{k:>30} {w:7.3f} {statistics.median(cpu[k]):7.3f} {w / base:12.2f}")
    print("  in-process phases of the script (medians, s):")
    for key in ("import_s", "load_s", "first_query_s", "second_query_s"):
        print(f"{key:>30} {statistics.median(p[key] for p in phases):9.4f}")
    print(f"  load + first query in-process: "
          f"{statistics.median(p['import_s'] + p['load_s'] + p['first_query_s'] for p in phases):.3f} s (target 0.5 s "
          "for the whole process); heavy modules loaded: " + ", ".join(phases[-1]["loaded"]))


def frictional(model, settings: SolverSettings, n_cases: int, seed: int):
    """Table 5: the shipped model against held-out 3D frictional FE runs (friction 0..1)."""
    from dataclasses import replace

    cases = realise(latin_hypercube(default_space("fe", 1.0), n_cases, seed))
    finer = replace(settings, fe_tolerance=settings.fe_tolerance / 4)
    print(f"\nTable 5 - {n_cases} held-out 3D frictional FE runs (LHS seed {seed}, friction 0..1): surrogate vs FE")
    print(f"{'case':>4} {'mu':>6} {'lambda':>9} {'Pi_s_end':>9} {'n_in':>5} {'fe_s':>6} {'fe_fine_s':>9} "
          f"{'fe_scatter':>10} {'sur_rms':>9} {'sur_max':>9} {'cover':>6}")
    allrel, allin, allfe, t_q, scat = [], [], [], [], []
    for i, c in enumerate(cases):
        fe, t_fe, _ = timed(lambda: run_fe_wear_processor(c, settings))
        fine, t_fine, _ = timed(lambda: run_fe_wear_processor(c, finer))
        X = pd.DataFrame({"load_n": c.load_n, "radius_mm": c.radius_mm, "ec_mpa": c.ec_mpa, "kd": c.kd,
                          "friction": c.friction,
                          "distance_mm": fe["distance_mm"].to_numpy(float)})[list(INPUT_COLUMNS)]
        ok = inside(model, X)
        y = fe["wear_depth_mm"].to_numpy(float)[ok]
        sc = np.log(fe["wear_depth_mm"].to_numpy(float) / fine["wear_depth_mm"].to_numpy(float))
        scat.append(sc)
        d = dimensionless(X.iloc[[-1]])
        if not ok.any():
            print(f"{i:4d} {c.friction:6.3f} {d['load_group'][0]:9.2e} {d['pi_s'][0]:9.2e} {0:5d} {t_fe:6.2f}")
            continue
        p, lo, hi = model.predict_interval(X[ok])
        rel = p / y - 1.0
        inb = (y >= lo) & (y <= hi)
        allrel.append(rel), allin.append(inb)
        r0 = X[ok].iloc[len(y) // 2]
        t_q.append(time_it(lambda: model.query(load_n=c.load_n, radius_mm=c.radius_mm, ec_mpa=c.ec_mpa, kd=c.kd,
                                               friction=c.friction, cycles=[r0.distance_mm / c.sliding_per_cycle_mm],
                                               sliding_per_cycle_mm=c.sliding_per_cycle_mm, velocity_mm_s=400.0,
                                               window=WIDE), 100))
        print(f"{i:4d} {c.friction:6.3f} {d['load_group'][0]:9.2e} {d['pi_s'][0]:9.2e} {int(ok.sum()):5d} {t_fe:6.2f} "
              f"{t_fine:9.2f} {np.sqrt(np.mean(sc**2)):10.2e} {np.sqrt(np.mean(rel**2)):9.2e} {np.abs(rel).max():9.2e} "
              f"{inb.mean():6.2f}")
    rel, inb, sc = np.concatenate(allrel), np.concatenate(allin), np.concatenate(scat)
    print(f"{'all':>4}: {rel.size} queries, RMS {np.sqrt(np.mean(rel**2)):.2e}, max {np.abs(rel).max():.2e}, "
          f"2-sigma band coverage {100 * inb.mean():.0f} %, query() {1e3 * np.mean([t[0] for t in t_q]):.3f} ms wall "
          f"({1e3 * np.mean([t[1] for t in t_q]):.3f} ms CPU); "
          f"FE step-control scatter (tol {settings.fe_tolerance:g} vs {finer.fe_tolerance:g}) RMS "
          f"{np.sqrt(np.mean(sc**2)):.2e}")


def convergence(shipped: SolverSettings):
    """FE wear at the outputs for coarse (tests), shipped and finer settings, vs the finest."""
    from dataclasses import replace

    levels = [("coarse (CLI/data tests)", 0.1, 0.03), ("shipped", shipped.fe_mesh_size, shipped.fe_tolerance),
              ("fine", 0.035, 0.005)]
    design = pd.DataFrame({"pi_s": [0.03, 1e-3, 5e-3], "load_group": [1e-7, 1e-4, 3e-6], "friction": 0.0,
                           "geometry": "sphere", "kd_ratio": 0.0})
    print("\nTable 4 - FE discretisation: relative wear-depth difference vs the fine run (mesh 0.035, tol 0.005)")
    print(f"{'case':>28} {'settings':>24} {'mesh':>6} {'tol':>6} {'run_s':>7} {'max_rel':>9} {'end_rel':>9}")
    for c, (ps, lam) in zip(realise(design), zip(design.pi_s, design.load_group)):
        out = {}
        for name, mesh, tol in levels:
            t0 = time.perf_counter()
            out[name] = (run_fe_wear_processor(c, replace(shipped, fe_mesh_size=mesh, fe_tolerance=tol))
                         ["wear_depth_mm"].to_numpy(float), time.perf_counter() - t0)
        ref = out["fine"][0]
        for name, mesh, tol in levels:
            rel = out[name][0] / ref - 1.0
            print(f"{f'lambda {lam:.0e}, Pi_s end {ps:.0e}':>28} {name:>24} {mesh:6.3f} {tol:6.3f} {out[name][1]:7.1f} "
                  f"{np.abs(rel).max():9.2e} {rel[-1]:+9.2e}")


if __name__ == "__main__":
    main()
