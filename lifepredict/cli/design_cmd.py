"""``lifepredict design GEAR.toml --vary KEY=LO:HI:N ...``: life maps over the design space.

Every design of the sweep (grid, or seeded LHS with ``--samples``) is validated like
``report`` (invalid designs are kept with their reason) and given its life P10/P50/P90, by
default on the gear wear surrogate as ``report`` computes it (outside the surrogate's envelope:
the scaled Winkler model, marked). Feasible: valid, limiting point inside the calibration
window, life at ``--quantile`` >= the target. The recommended design minimises ``--objective``
(default the stage volume) over the feasible set; the ``--verify`` best feasible designs are re-run
on a model of higher fidelity, one step up the chain scaled < surrogate < direct < fe
(``--verify-fe``: fe), re-ranked on it, a miss of the target flagged (lifepredict.design.verify). Writes
designs.csv, designs.parquet, design.html, design.json and best_design.toml to ``--out``;
results are cached per design in ``--out``/cache, so a re-run resumes. Calibration as for
``report``, required as there (Si3N4 gears: ``--calibration lifepredict/data/si3n4_calibration.json``);
a calibration measured on other materials than the gears' (base and swept) is refused unless
``--allow-material-mismatch`` (then marked in design.json). Every input (the base GEAR.toml as ``report``
validates it, the sweep, the flags, the output folders) is checked before any design is
evaluated: a bad one exits 2 with one line and writes nothing. A sweep has at most 100 000
designs (grid product or ``--samples``; lifepredict.design.spec.MAX_DESIGNS); ``--jobs`` above
the cores available is capped at them with one warning.
"""
from __future__ import annotations

from lifepredict.cli.common import add_json_flag, emit, guarded, summary_warnings



def register(subparsers) -> None:
    p = subparsers.add_parser("design", help="life maps over the design space (sweep, feasible set, best design)",
                              description=__doc__)
    p.add_argument("gear", metavar="GEAR.toml", help="base gear scene (see docs/gears.md)")
    p.add_argument("--vary", action="append", default=[], metavar="KEY=LO:HI:N",
                   help="swept key, dotted (scene.face_width_mm, operation.input_torque_n_mm, gears.sun.teeth, "
                        "...); integer keys step by integers (LO:HI = every integer); material=si3n4,zro2,steel "
                        "for a categorical key. Repeat for more keys; at most 100 000 designs in all")
    p.add_argument("--samples", type=int, metavar="N", help="N seeded Latin hypercube samples instead of the grid (1..100 000)")
    p.add_argument("--seed", type=int, default=0, help="LHS seed, an integer >= 0 (default 0)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--target-hours", type=float, metavar="H", help="required life [operating hours]")
    g.add_argument("--target-cycles", type=float, metavar="N", help="required life [input revolutions]")
    p.add_argument("--quantile", choices=("p10", "p50", "p90"), default=None,
                   help="life quantile the target applies to (default the scene's [requirements] quantile, else "
                        "p10: 90 %% of stages last longer)")
    p.add_argument("--objective", default="volume_mm3", metavar="KEY",
                   help="minimised over the feasible set (default volume_mm3; -KEY maximises)")
    p.add_argument("--calibration", metavar="FIT.json", help="wear calibration from 'lifepredict fit'")
    p.add_argument("--kd", type=float, metavar="X", help="wear coefficient kD [mm^3/(N*mm)] (with --window)")
    p.add_argument("--kd-ci", metavar="LO:HI", help="95 %% interval of --kd")
    p.add_argument("--window", metavar="P_LO:P_HI,V_LO:V_HI", help="calibration window with --kd (MPa, mm/s)")
    p.add_argument("--verify", type=int, default=3, metavar="K",
                   help="re-run the K best feasible designs on a model of higher fidelity (chain scaled < surrogate "
                        "< direct < fe; one step up from --method), re-rank on it and flag any that miss the "
                        "target (K >= 0, default 3)")
    p.add_argument("--verify-fe", action="store_true",
                   help="verify on the top of the chain: the FE flank wear of 'report --fe' (minutes per design) "
                        "with the FE pitch-point contact check")
    p.add_argument("--method", choices=("surrogate", "scaled", "direct"), default="surrogate",
                   help="surrogate: the FE-trained gear wear surrogate, what 'report' runs (default; outside its "
                        "envelope a design falls back to scaled); scaled: one direct Winkler run per distinct "
                        "geometry, exact scaling for the rest (what 'report --direct' gives); direct: the Winkler "
                        "simulation on every design")
    p.add_argument("--gear-model", metavar="MODEL.skops", default=None,
                   help="--method surrogate on a gear surrogate of your own (what 'lifepredict surrogate build-gear' "
                        "writes) instead of the shipped one")
    p.add_argument("--jobs", type=int, default=1, metavar="J", help="parallel workers (default 1; more than the cores available are capped at them, "
                                                           "with a warning)")
    p.add_argument("--backend", choices=("local", "dask"), default="local",
                   help="local: joblib processes; dask: a local Dask cluster of --jobs workers, or the running one "
                        "of --dask-scheduler (needs the [dask] extra)")
    p.add_argument("--dask-scheduler", metavar="ADDRESS", default=None,
                   help="address of a running dask.distributed scheduler, e.g. tcp://host:8786: the sweep's mesh "
                        "passes and simulations run on its workers (as 'surrogate build --dask-scheduler')")
    p.add_argument("--out", default="design-out", metavar="DIR", help="output directory (default design-out)")
    p.add_argument("--cache", metavar="DIR", help="result cache (default OUT/cache); share it between runs to reuse "
                                                 "the simulations")
    p.add_argument("--allow-material-mismatch", action="store_true",
                   help="use a calibration measured on other materials than the gears' (marked in design.json)")
    add_json_flag(p)
    p.set_defaults(func=guarded(handler))


def handler(args) -> int:
    from lifepredict.design.sweep import Target, calibration_from_options, run_design

    from lifepredict.design.materials import design_check
    from lifepredict.report.html import method_words

    cal = calibration_from_options(args.calibration, args.kd, args.window, args.kd_ci)
    material_notes, mismatch = design_check(args, cal)
    payload = run_design(args.gear, args.vary, cal, args.out, Target(args.target_hours, args.target_cycles),
                         args.quantile, args.samples, args.seed, args.objective, args.verify, args.verify_fe,
                         args.jobs, args.backend, args.method, progress=not args.json, cache_dir=args.cache,
                         notes=material_notes, material_mismatch=mismatch, calibration_path=args.calibration,
                         dask_address=args.dask_scheduler, gear_model=args.gear_model)
    b = payload["best"]
    keys = [v["key"] for v in payload["varied"]]
    q = payload["quantile"]
    keys = [k for k in keys if not k.startswith("operation.")] + [k for k in keys if k.startswith("operation.")]
    lines = [f"{payload['designs']} designs: {payload['valid']} valid, {payload['out_of_window']} outside the "
             f"window, {payload['feasible']} feasible ({payload['seconds']:.1f} s, "
             f"{payload['geometries']} geometries simulated)"]
    if b is None:
        lines.append("no feasible design")
    else:
        lines.append("recommended: " + ", ".join(f"{k} = {b[k]}" for k in keys)
                     + f"; life {q.upper()} {b['life_cycles'][q]:.4g} rev = {b['life_hours'][q]:.4g} h"
                     + (f" (gear surrogate band {b['life_cycles_band']['lo']:.4g}..{b['life_cycles_band']['hi']:.4g} "
                        "rev)" if b["life_cycles_band"]["lo"] is not None else "")
                     + f"; method: {method_words(b['method'])}")
    v = payload["verification"]
    if v["k"]:
        err = "n/a" if v["max_life_error"] is None else f"{v['max_life_error']:.2g}"
        lines.append(f"verification of the {v['k']} best feasible designs against {v['reference']}: max life "
                     f"difference {err}, window verdicts agree: {v['window_verdicts_agree']}, "
                     f"{len(v['misses'])} miss the target there"
                     + "".join(f"; {n} not independent (the sweep's model reproduces the reference there)"
                               for n in [sum(not r.get("independent", True) for r in v["rows"])] if n))
    lines += summary_warnings(payload["warnings"], "design.html")
    lines.append(f"written to {args.out}/design.html")
    emit(args, payload, "\n".join(lines))
    return 0
