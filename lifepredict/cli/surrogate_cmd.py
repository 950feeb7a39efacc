"""``lifepredict surrogate build|build-gear|export-runs|predict``: train the wear surrogates, query one in milliseconds.

build    runs the DOE sweep through a simulator (FE wear processor by default; GIWM twin
         with --simulator giwm), cached and resumable, optionally a GIWM low-fidelity sweep
         for the multi-fidelity correction, fits the surrogate and saves DIR/model.skops.
build-gear  rebuilds the gear wear surrogate (the model behind ``report`` and ``design``): the
         seeded FE flank wear sweeps of lifepredict.gears.surrogate_build.DEFAULT_BUILD, cached
         per run in --work (resumable: a rerun runs only what is missing), in parallel locally
         (--jobs) or on a running Dask cluster (--dask-scheduler), fit, held-out check, model and
         card (its time and FE run counts) to --model.
export-runs  a build's finished runs as one zip (``build-gear --runs-from`` resumes from it elsewhere;
         lifepredict/cli/runs_cmd.py).
predict  wear depth vs cycles for one operating point with its band; refuses points
         outside the training envelope or the kD calibration's pressure/velocity window
         unless --allow-extrapolation (then flagged in every output).
"""
from __future__ import annotations

import math

from lifepredict.errors import InputError
from lifepredict.cli.common import (LineErrorParser, add_json_flag, add_material_args, check_flags, emit, guarded,
                                    log_line, material_from_args, progress)
from lifepredict.cli.gear_adaptive_flags import add_adaptive_flags
from lifepredict.cli.runs_cmd import add_runs_from, import_into_work, register_verbs

#: DOE cases of one build: 10 000 FE cases are days of CPU; the GP fit is O(n^3) in the rows.
MAX_CASES = 10_000
#: The LHS seed names a reproducible sweep; numpy's seed sequences take any integer >= 0, the
#: legacy RandomState (and the seeds derived for worker processes) 32 bits: one range for all.
MAX_SEED = 2**32 - 1


def register(subparsers) -> None:
    parser = subparsers.add_parser("surrogate", help="fast wear surrogate: build from simulator runs, predict")
    verbs = parser.add_subparsers(dest="surrogate_command", metavar="VERB", parser_class=LineErrorParser)
    verbs.required = True
    _register_build(verbs)
    _register_build_gear(verbs)
    _register_predict(verbs)


def _register_build(verbs) -> None:
    b = verbs.add_parser("build", help="run the training sweep (cached, resumable) and fit the surrogate",
                         description="Latin-hypercube sweep over Pi_s, load group FN/(Ec RP^2) and friction, "
                                     "each case run through the simulator, then a Gaussian-process correction "
                                     "of the Kauzlarich-Williams closed form is fitted. Finished cases are "
                                     "cached in DIR/cases by content hash: a rerun skips them, an interrupted "
                                     "build resumes.")
    b.add_argument("--cases", type=int, default=24, metavar="N", help="number of DOE cases (default 24)")
    b.add_argument("--low-fidelity", choices=("giwm", "none"), default="none",
                   help="giwm: also run a GIWM sweep and learn the FE/GIWM ratio on top of it (multi-fidelity); "
                        "none: single fidelity (default; see docs/surrogate.md for the measured difference)")
    b.add_argument("--low-cases", type=int, default=48, metavar="N", help="GIWM cases of the low-fidelity sweep")
    b.add_argument("--friction-max", type=float, default=None, metavar="MU",
                   help="upper friction of the design (default 1 for giwm, 0 for fe: friction 0 runs the "
                        "axisymmetric FE model, seconds per case; friction > 0 needs fem's 3D model)")
    b.add_argument("--fe-mesh-size", type=float, default=0.05, metavar="X",
                   help="FE element size / contact radius (default 0.05)")
    b.add_argument("--fe-tolerance", type=float, default=0.01, metavar="X",
                   help="FE sliding-step error tolerance (default 0.01)")
    b.add_argument("--jobs", type=int, default=1, metavar="J", help="parallel jobs (default 1)")
    b.add_argument("--out", default="surrogate-model", metavar="DIR",
                   help="output directory: training table, provenance.json, cases/, model.skops "
                        "(default ./surrogate-model)")
    b.add_argument("--seed", type=int, default=0, help="LHS seed (default 0)")
    b.add_argument("--simulator", choices=("fe", "giwm"), default="fe",
                   help="fe (FE wear processor, default; ~1-5 s per case) or giwm (low-fidelity twin, ~1 ms per case)")
    b.add_argument("--backend", choices=("loky", "dask"), default="loky",
                   help="loky: local processes (default); dask: joblib's dask backend (pip install "
                        "'lifepredict[dask]'), on --dask-scheduler or a local cluster of --jobs workers")
    b.add_argument("--dask-scheduler", metavar="ADDRESS", default=None,
                   help="address of a running dask.distributed scheduler, e.g. tcp://host:8786")
    b.add_argument("--calibration", metavar="FIT.json", default=None,
                   help="kD calibration (lifepredict fit --out) whose pressure/velocity window the model carries")
    b.add_argument("--format", choices=("parquet", "csv"), default="parquet", help="training table format")
    add_json_flag(b)
    b.set_defaults(func=guarded(_build))


def _register_build_gear(verbs) -> None:
    b = verbs.add_parser("build-gear", help="rebuild the gear wear surrogate from its seeded FE sweeps (cached, "
                                            "resumable)",
                         description="Runs (or reuses from --work) the seeded FE flank wear runs of the gear "
                                     "surrogate's design (training, held-out) and the Winkler linearity runs, fits "
                                     "the GP, checks the held-out runs and writes the model and its card. Finished "
                                     "runs are cached in --work by content hash: a rerun runs only what is "
                                     "missing, an interrupted build resumes. docs/gear_surrogate.md.")
    b.add_argument("--work", default="gear-surrogate-work", metavar="DIR",
                   help="FE/Winkler run cache (default ./gear-surrogate-work); `surrogate export-runs` packs it "
                        "into one zip that --runs-from reads on another machine")
    b.add_argument("--model", default="gear-surrogate/gear_surrogate.skops", metavar="PATH",
                   help="model file to write, its card beside it (.json); lifepredict/data/gear_surrogate.skops "
                        "replaces the shipped one (default gear-surrogate/gear_surrogate.skops)")
    b.add_argument("--fe-cases", type=int, default=None, metavar="N", help="FE training runs per seeded block "
                                                                          "(default the shipped build's)")
    b.add_argument("--fe-seeds", default=None, metavar="S1,S2,...", help="seeds of the training blocks")
    b.add_argument("--holdout-cases", type=int, default=None, metavar="N", help="held-out FE runs per block")
    b.add_argument("--holdout-seeds", default=None, metavar="S1,S2,...", help="seeds of the held-out blocks")
    b.add_argument("--winkler-cases", type=int, default=None, metavar="N", help="Winkler linearity-check runs")
    b.add_argument("--no-extra", action="store_true",
                   help="leave out the shipped build's extra design (its first, wider design's runs inside the space)")
    b.add_argument("--named", action="append", default=[], metavar="GEAR.toml",
                   help="also run each stage of this scene by FE and compare (repeat; the shipped card: "
                        "lifepredict/data/planetary_si3n4.toml and tests/data/spur_steel_m1_z20_40.toml)")
    b.add_argument("--jobs", type=int, default=1, metavar="J", help="parallel FE runs (default 1)")
    b.add_argument("--backend", choices=("loky", "dask"), default="loky",
                   help="loky: local processes (default); dask: a local Dask cluster of --jobs workers, or the "
                        "running one of --dask-scheduler (pip install 'lifepredict[dask]')")
    b.add_argument("--dask-scheduler", metavar="ADDRESS", default=None,
                   help="address of a running dask.distributed scheduler, e.g. tcp://host:8786")
    b.add_argument("--space", choices=("default", "wide"), default="default",
                   help="design space: default (the shipped build's) or wide (pressure angle 14.5-25 deg, two "
                        "materials, z1 10-80, shifts -0.5..0.8, allowable wear 10-1e4 load groups; opt-in, "
                        "docs/gear_surrogate.md)")
    add_adaptive_flags(b)
    add_runs_from(b)
    add_json_flag(b)
    b.set_defaults(func=guarded(_build_gear))
    register_verbs(verbs)


def _seeds(text, flag: str):
    if text is None:
        return None
    try:
        seeds = tuple(int(t) for t in str(text).split(",") if t.strip())
    except ValueError:
        raise InputError(f"{flag}: expected comma-separated integers, got {text!r}") from None
    if not seeds or any(not 0 <= x <= MAX_SEED for x in seeds):
        raise InputError(f"{flag}: every seed must be an integer >= 0 and <= {MAX_SEED}, got {text!r}")
    return seeds


def _build_gear_command(args) -> str:
    """The command line of this build, from its parsed flags (recorded in the card)."""
    import shlex

    words = ["lifepredict", "surrogate", "build-gear", "--work", str(args.work), "--model", str(args.model)]
    for flag in ("fe_cases", "fe_seeds", "holdout_cases", "holdout_seeds", "winkler_cases", "dask_scheduler"):
        if getattr(args, flag) is not None:
            words += [f"--{flag.replace('_', '-')}", str(getattr(args, flag))]
    words += ["--no-extra"] if args.no_extra else []
    if getattr(args, "space", "default") != "default":
        words += ["--space", args.space]
    if getattr(args, "adaptive", False):
        words += ["--adaptive", "--budget", str(args.budget), "--batch", str(args.batch), "--pool", str(args.pool)]
        for flag in ("report_seed", "band_target", "friction_seed"):
            if getattr(args, flag, None) is not None:
                words += ["--" + flag.replace("_", "-"), str(getattr(args, flag))]
        words += ["--friction-max", str(args.friction_max)] if args.friction_max else []
        words += ["--fe-noise", str(args.fe_noise)] if args.fe_noise is not None else []
        words += ["--shrinkage", args.shrinkage] + (["--pick", args.pick] if args.pick != "band" else [])
        words += [f"--{f.replace('_', '-')}" for f in ("band_narrow", "transient") if getattr(args, f)]
        words += ["--transient-fit", args.transient_fit] if args.transient_fit != "lstsq" else []
    for n in args.named:
        words += ["--named", str(n)]
    words += ["--jobs", str(args.jobs), "--backend", args.backend]
    return shlex.join(words)


def _build_gear(args) -> int:
    from lifepredict.files import output_lock
    from lifepredict.gears.surrogate_build import rebuild

    build = {}
    for flag, key in (("fe_cases", "fe_cases"), ("holdout_cases", "holdout_cases"), ("winkler_cases", "winkler_cases")):
        v = getattr(args, flag)
        if v is not None:
            if not 1 <= v <= MAX_CASES:
                raise InputError(f"--{flag.replace('_', '-')} must be >= 1 and <= {MAX_CASES}, got {v}")
            build[key] = v
    for flag, key in (("fe_seeds", "fe_seed"), ("holdout_seeds", "holdout_seed")):
        seeds = _seeds(getattr(args, flag), f"--{flag.replace('_', '-')}")
        if seeds is not None:
            build[key] = seeds
    if args.no_extra:
        build["extra_parts"] = ()
    if args.jobs < 1:
        raise InputError(f"--jobs must be >= 1, got {args.jobs}")
    if args.dask_scheduler is not None:
        from lifepredict.design.runner import check_dask_address

        check_dask_address(args.dask_scheduler)
    backend = "dask" if args.dask_scheduler else args.backend
    if backend == "dask":
        try:
            import dask.distributed  # noqa: F401
        except ImportError:
            raise InputError("--backend dask needs the dask extra: pip install 'lifepredict[dask]'") from None

    def on_case(i, n, key):
        progress(f"surrogate build-gear: run {i}/{n} done ({key})")

    if args.space == "wide":
        from surrogate.gear_doe_wide import WIDE_SPACE

        build["space"] = WIDE_SPACE
        build.setdefault("extra_parts", ())   # the shipped build's extra design is of the default space
    if args.adaptive:
        return _build_gear_adaptive(args, build, backend, on_case)
    with output_lock(args.work, "--work"):
        import_into_work(args)
        b, path = rebuild(args.work, args.model, n_jobs=args.jobs, backend=backend, dask_address=args.dask_scheduler,
                          on_case=on_case, named_scenes=tuple(args.named),
                          command=_build_gear_command(args), **build)
    ho, runs = b.card["holdout"], b.card["build"]
    payload = {"model": str(path), "card": str(path.with_suffix(".json")), "fe_runs": runs["fe_runs"],
               "fe_runs_run": runs["fe_runs_run"], "fe_runs_reused": runs["fe_runs_reused"],
               "wall_s": runs["wall_s"], "holdout": {k: ho[k] for k in ("n", "median_abs_life_error",
                                                                         "max_abs_life_error", "coverage")}}
    text = (f"gear surrogate written to {path} (card {path.with_suffix('.json').name})\n"
            f"  {runs['fe_runs']} FE runs ({runs['fe_runs_run']} run, {runs['fe_runs_reused']} reused from {args.work}), "
            f"{runs['wall_s']:.1f} s\n"
            f"  held-out: {ho['n']} runs, median |life error| {100 * ho['median_abs_life_error']:.2f} %, max "
            f"{100 * ho['max_abs_life_error']:.2f} %, band coverage {100 * ho['coverage']:.0f} %")
    emit(args, payload, text)
    return 0


def _friction_options(args, options: dict) -> dict:
    """``--friction-max`` / ``--friction-seed``: the space admitting friction 0..MU and its held-out draw's seed."""
    from dataclasses import replace

    from lifepredict.schema import FRICTION_MAX

    mu = args.friction_max
    if not (math.isfinite(mu) and 0.0 <= mu <= FRICTION_MAX):
        raise InputError(f"--friction-max must be >= 0 and <= {FRICTION_MAX:g}, got {mu}")
    if mu == 0.0:
        if args.friction_seed is not None:
            raise InputError("--friction-seed needs --friction-max > 0 (the friction range its draw covers)")
        return {}
    seed = args.friction_seed
    if seed is None:
        raise InputError(f"--friction-max {mu:g} needs --friction-seed S: a held-out draw with friction scores the "
                         "friction the model admits")
    if not 0 <= seed <= MAX_SEED or seed in (options.get("holdout_seed", 62), args.report_seed):
        raise InputError(f"--friction-seed {seed} must be in 0..{MAX_SEED} and differ from the other held-out draws' "
                         "seeds (--holdout-seeds, --report-seed)")
    return {"space": replace(options["space"], friction=(0.0, float(mu))), "friction_seed": int(seed)}


def _build_gear_adaptive(args, build: dict, backend: str, on_case) -> int:
    """``build-gear --adaptive``: ``lifepredict.gears.surrogate_adaptive.rebuild_adaptive``."""
    from lifepredict.files import output_lock
    from lifepredict.gears.surrogate_adaptive import rebuild_adaptive
    from lifepredict.gears.surrogate_build import MICRO_GEAR_SPACE

    for flag in ("budget", "batch", "pool"):
        if not 1 <= getattr(args, flag) <= MAX_CASES:
            raise InputError(f"--{flag} must be >= 1 and <= {MAX_CASES}, got {getattr(args, flag)}")
    options = {"space": build.get("space", MICRO_GEAR_SPACE), "budget": args.budget, "batch": args.batch,
               "pool": args.pool, "named_scenes": tuple(args.named),
               "shrinkage": None if args.shrinkage == "none" else args.shrinkage,
               "report_seed": args.report_seed, "band_target": args.band_target, "pick": args.pick,
               "band_narrow": args.band_narrow, "transient": args.transient, "keep_rounds": args.keep_rounds,
               "transient_fit": args.transient_fit}
    if args.transient_fit != "lstsq" and not args.transient:
        raise InputError("--transient-fit fits the transient's coefficients: it needs --transient")
    if args.band_target is not None and not (math.isfinite(args.band_target) and args.band_target > 0):
        raise InputError(f"--band-target must be > 0 (a band half-width in log life), got {args.band_target}")
    if args.fe_noise is not None:
        if not (math.isfinite(args.fe_noise) and 0.0 <= args.fe_noise < 1.0):
            raise InputError(f"--fe-noise must be >= 0 and < 1 (a standard deviation of log life), got {args.fe_noise}")
        options["fe_noise"] = args.fe_noise
    for key, opt in (("fe_cases", "start_cases"), ("holdout_cases", "holdout_per_regime")):
        if key in build:
            options[opt] = build[key]
    for key, opt in (("fe_seed", "start_seed"), ("holdout_seed", "holdout_seed")):
        if key in build:
            options[opt] = build[key][0]
    if args.report_seed is not None and args.report_seed == options.get("holdout_seed", 62):
        raise InputError(f"--report-seed {args.report_seed} is the stop rule's held-out seed (--holdout-seeds): "
                         "the reported draw must be another one")
    options.update(_friction_options(args, options))

    def on_round(info):
        ho = info["holdout"]
        progress(f"surrogate build-gear --adaptive: round {info['round']}, {info['training_runs']} training runs, "
                 f"held-out median {100 * ho['median_abs_life_error']:.2f} % max {100 * ho['max_abs_life_error']:.2f} %"
                 f" coverage {100 * ho['coverage']:.0f} % ({info['wall_s']:.0f} s)")

    with output_lock(args.work, "--work"):
        import_into_work(args)
        b, path = rebuild_adaptive(args.work, args.model, n_jobs=args.jobs, backend=backend,
                                   dask_address=args.dask_scheduler, on_case=on_case, on_round=on_round,
                                   command=_build_gear_command(args), **options)
    ad, ho = b.card["adaptive"], b.card["holdout"]
    payload = {"model": str(path), "card": str(path.with_suffix(".json")), "stop": ad["stop"],
               "rounds": len(ad["rounds"]), "training_runs": ad["rounds"][-1]["training_runs"],
               "holdout": {k: ho[k] for k in ("n", "median_abs_life_error", "max_abs_life_error", "coverage")},
               "by_regime": ho["by_regime"], "wall_s": b.card["build"]["wall_s"]}
    lines = [f"gear surrogate written to {path} (card {path.with_suffix('.json').name}): {ad['stop']} after "
             f"{len(ad['rounds'])} rounds, {payload['training_runs']} training runs"]
    lines += [f"  {r['regime']}: n {r['n']}, median {100 * r['median_abs_life_error']:.2f} %, max "
              f"{100 * r['max_abs_life_error']:.2f} %, coverage {100 * r['coverage']:.0f} %"
              + (f" (fast model alone: median {100 * r['fast_median_abs_life_error']:.2f} %, max "
                 f"{100 * r['fast_max_abs_life_error']:.2f} %)" if "fast_max_abs_life_error" in r else "")
              for r in ho["by_regime"]]
    if not ad["reported_holdout"]["read_by_stop_rule"]:
        st = ad["stop_holdout"]
        payload["stop_holdout"] = {k: st["holdout"][k] for k in ("n", "median_abs_life_error", "max_abs_life_error",
                                                                 "coverage")}
        lines.insert(1, f"  (held-out draw seed {ad['reported_holdout']['seed']}, which the stop rule never read; "
                        f"on its draw, seed {st['seed']}: median {100 * st['holdout']['median_abs_life_error']:.2f} %, "
                        f"max {100 * st['holdout']['max_abs_life_error']:.2f} %, coverage "
                        f"{100 * st['holdout']['coverage']:.0f} %)")
    fr = b.card.get("friction_holdout")
    if fr:
        payload["friction_holdout"] = {k: fr["holdout"][k] for k in ("n", "median_abs_life_error",
                                                                     "max_abs_life_error", "coverage")}
        lines.append(f"  held-out draw with friction {fr['friction'][0]:g}..{fr['friction'][1]:g} (seed {fr['seed']}): "
                     f"median {100 * fr['holdout']['median_abs_life_error']:.2f} %, max "
                     f"{100 * fr['holdout']['max_abs_life_error']:.2f} %, coverage {100 * fr['holdout']['coverage']:.0f} %")
    emit(args, payload, "\n".join(lines))
    return 0


def _register_predict(verbs) -> None:
    p = verbs.add_parser("predict", help="wear depth vs cycles with uncertainty band from a built surrogate",
                         description="Pin wear depth (maximum linear wear) at the given cycle counts. The "
                                     "sliding distance is cycles x sliding per cycle (--sliding-per-cycle, or "
                                     "2 pi x --track-radius). Contact pressure (Hertz maximum at the start down "
                                     "to the worn mean pressure) and --velocity are checked against the kD "
                                     "calibration window; every input against the training envelope.")
    p.add_argument("model", metavar="MODEL", nargs="?", default="default",
                   help="model.skops, the build directory holding it, or 'default' (the shipped FE-trained "
                        "model, surrogate/data/default_surrogate.skops; also when omitted)")
    p.add_argument("--load", type=float, required=True, metavar="N", help="normal load FN [N]")
    p.add_argument("--radius", type=float, default=None, metavar="MM",
                   help="pin tip radius RP [mm] (required unless --geometry flat)")
    add_material_args(p, "pin")
    add_material_args(p, "disc")
    p.add_argument("--kd", type=float, default=None, metavar="MM2_N",
                   help="wear coefficient kD [mm^3/(N mm)] (default: the calibration's)")
    p.add_argument("--friction", type=float, required=True, metavar="MU",
                   help="friction coefficient; enters as Sarkar's kD sqrt(1+3 mu^2) (eq. 2.36)")
    p.add_argument("--cycles", required=True, metavar="N1,N2,...", help="comma-separated cycle counts")
    spc = p.add_mutually_exclusive_group(required=True)
    spc.add_argument("--sliding-per-cycle", type=float, metavar="MM", help="sliding distance per cycle [mm]")
    spc.add_argument("--track-radius", type=float, metavar="MM",
                     help="pin-on-disc wear-track radius [mm]: sliding per cycle = 2 pi r")
    p.add_argument("--velocity", type=float, required=True, metavar="MM_S", help="sliding velocity [mm/s]")
    p.add_argument("--calibration", metavar="FIT.json", default=None,
                   help="kD calibration JSON (lifepredict fit --out): pressure/velocity window and default kD "
                        "(default: the window the model was built with)")
    p.add_argument("--geometry", choices=("sphere", "cylinder", "tooth", "flat"), default="sphere",
                   help="contact geometry class (default sphere); flat: a flat-ended pin of constant contact "
                        "area --pin-area (closed form h = kD FN s / A, no radius or materials needed)")
    p.add_argument("--pin-area", type=float, default=None, metavar="MM2",
                   help="contact area of a flat pin [mm^2] (with --geometry flat; default: the calibration's, "
                        "when it was fitted as a flat pin)")
    p.add_argument("--kd-ratio", type=float, default=0.0, metavar="X",
                   help="kD of the disc / kD of the pin (default 0: hard disc)")
    p.add_argument("--allow-material-mismatch", action="store_true",
                   help="use a --calibration measured on another pin/disc pair (marked material_mismatch)")
    p.add_argument("--allow-extrapolation", action="store_true",
                   help="answer outside the window/envelope instead of refusing; results are flagged")
    add_json_flag(p)
    p.set_defaults(func=guarded(_predict))


def _parse_cycles(text: str) -> list[float]:
    out = []
    for item in str(text).split(","):
        item = item.strip()
        if not item:
            continue
        try:
            v = float(item)
        except ValueError:
            raise InputError(f"--cycles: {item!r} is not a number") from None
        if not math.isfinite(v) or v <= 0:
            raise InputError(f"--cycles: every cycle count must be > 0, got {item}")
        if v > 1e15:
            raise InputError(f"--cycles: every cycle count must be <= 1e+15, got {item}")
        out.append(v)
    if not out:
        raise InputError("--cycles is empty")
    return out


def _build(args) -> int:
    from lifepredict.calibration.window import WearCalibration
    from surrogate.build import build_surrogate, default_space
    from surrogate.simulators import SolverSettings

    from lifepredict.files import output_lock
    from lifepredict.schema import CASE_RANGES, Key

    for name in ("cases", "jobs", "low_cases"):
        if getattr(args, name) < 1:
            raise InputError(f"--{name.replace('_', '-')} must be >= 1, got {getattr(args, name)}")
        if name != "jobs" and getattr(args, name) > MAX_CASES:
            raise InputError(f"--{name.replace('_', '-')} must be <= {MAX_CASES}, got {getattr(args, name)}")
    if not 0 <= args.seed <= MAX_SEED:
        raise InputError(f"--seed must be an integer >= 0 and <= {MAX_SEED}, got {args.seed}")
    check_flags(args, {"--friction-max": CASE_RANGES["friction"], "--fe-mesh-size": CASE_RANGES["mesh_size"],
                       "--fe-tolerance": Key("number", "", 0.0, 1.0, lo_open=True)})
    window = WearCalibration.load(args.calibration).window.to_dict() if args.calibration else None
    with output_lock(args.out, "--out"):   # checked before any work; a second build into it is refused
        return _build_locked(args, window)


def _discard_damaged_cache(out_dir) -> None:
    """A damaged cache entry (truncated or foreign DIR/cases/<hash>.parquet: a disk error, a
    copy cut short) is removed with one warning line so that the sweep recomputes that case;
    entries are written atomically, so a killed build never leaves one."""
    from pathlib import Path

    import pandas as pd

    damaged = []
    for entry in sorted(Path(out_dir, "cases").glob("*.parquet")):
        try:
            frame = pd.read_parquet(entry)
            if frame.empty:
                raise ValueError("no rows")
        except Exception:  # noqa: BLE001 - any unreadable entry is recomputed, never trusted
            damaged.append(entry)
    for entry in damaged:
        entry.unlink(missing_ok=True)
    if damaged:
        log_line(f"lifepredict surrogate: warning: discarded {len(damaged)} damaged cache entr"
                 f"{'y' if len(damaged) == 1 else 'ies'} in {Path(out_dir, 'cases')} ({damaged[0].name}"
                 f"{', ...' if len(damaged) > 1 else ''}); recomputing")


def _build_locked(args, window) -> int:
    from surrogate.build import build_surrogate, default_space
    from surrogate.simulators import SolverSettings

    _discard_damaged_cache(args.out)

    settings = SolverSettings(fe_mesh_size=args.fe_mesh_size, fe_tolerance=args.fe_tolerance)
    space = default_space(args.simulator, args.friction_max)
    low = None if args.low_fidelity == "none" else args.low_fidelity

    def on_case(i, n, key):
        progress(f"surrogate build: case {i}/{n} done ({key})")

    res = build_surrogate(args.out, simulator=args.simulator, n_cases=args.cases, seed=args.seed, n_jobs=args.jobs,
                          backend=args.backend, dask_address=args.dask_scheduler, fmt=args.format, settings=settings,
                          space=space, low_fidelity=low, low_cases=args.low_cases, calibration_window=window,
                          on_case=on_case)
    sweep, model = res.sweep, res.model
    progress(f"surrogate build: {sweep.n_run} cases run, {sweep.n_cached} reused from cache "
             f"({sweep.wall_s:.1f} s); fitted on {len(sweep.table)} rows in {res.fit_s:.1f} s")
    payload = {"model": str(res.path), "table": str(sweep.path), "simulator": args.simulator,
               "n_cases": sweep.provenance["n_cases"], "n_rows": len(sweep.table), "n_run": sweep.n_run,
               "n_cached": sweep.n_cached, "sweep_wall_s": sweep.wall_s, "fit_s": res.fit_s, "jobs": args.jobs,
               "backend": args.backend, "training_hash": model.training_hash_, "table_hash": model.source_table_hash_,
               "envelope": model.envelope_, "calibration_window": window, "kernel": str(model.gp_),
               "low_fidelity": None if res.low_sweep is None else {
                   "simulator": low, "n_cases": res.low_sweep.provenance["n_cases"], "n_run": res.low_sweep.n_run,
                   "sweep_wall_s": res.low_sweep.wall_s, "table_hash": res.low_sweep.provenance["training_hash"]}}
    text = (f"surrogate written to {res.path} ({args.simulator}"
            f"{' + GIWM low fidelity' if res.low_sweep is not None else ''})\n"
            f"  {payload['n_cases']} cases ({sweep.n_run} run, {sweep.n_cached} cached), "
            f"{payload['n_rows']} rows, sweep {sweep.wall_s:.1f} s, fit {res.fit_s:.1f} s\n"
            f"  envelope: Pi_s {model.envelope_['pi_s']}, load group {model.envelope_['load_group']}, "
            f"friction {model.envelope_['friction']}\n"
            f"  calibration window: {window if window else 'none (give --calibration at predict time)'}")
    emit(args, payload, text)
    return 0


def _pin_geometry(args, calibration) -> tuple:
    """(flat-pin area or None, Ec or None, material notes, mismatch) of ``surrogate predict``'s pin."""
    from lifepredict.physics.materials import effective_modulus_mpa

    material_notes, mismatch = [], False
    area = None
    if args.geometry == "flat":
        area = args.pin_area
        if area is None and calibration is not None:
            area = (calibration.extra.get("geometry") or {}).get("area_mm2")
        if area is None:
            raise InputError("--geometry flat needs --pin-area MM2 (or a flat-pin --calibration)")
        ec = None
    else:
        if args.pin_area is not None:
            raise InputError("--pin-area is a flat pin's input: give --geometry flat with it")
        if args.radius is None:
            raise InputError(f"--radius is required for --geometry {args.geometry}")
        pin, disc = material_from_args(args, "pin"), material_from_args(args, "disc")
        ec = effective_modulus_mpa(pin, disc)
        if calibration is not None:
            from lifepredict.calibration.materials import check_pair

            material_notes, mismatch = check_pair(calibration, [(pin, disc)], args.allow_material_mismatch,
                                                  what="the pin/disc")
        if args.geometry == "sphere":
            from lifepredict.cli.common import check_hertz_args

            check_hertz_args(args, ec)
    return area, ec, material_notes, mismatch


def _sliding_per_cycle(args, cycles) -> float:
    """Sliding per cycle [mm] from --track-radius or --sliding-per-cycle, with the sliding distance
    of the first and last cycle count checked."""
    from lifepredict.schema import CASE_RANGES

    if args.track_radius is not None:
        if not args.track_radius > 0:
            raise InputError(f"--track-radius must be > 0, got {args.track_radius}")
        spc = 2.0 * math.pi * args.track_radius
        per = f"2 pi x --track-radius {args.track_radius:g}"
    else:
        spc = args.sliding_per_cycle
        per = f"--sliding-per-cycle {spc:g}"
    # the sliding distance every model sees, in the range every command uses (1e-300 cycles
    # would only underflow inside the model, 1e15 overflow the wear law)
    from lifepredict.schema import check_number

    for c in (min(cycles), max(cycles)):
        check_number(f"--cycles {c:g} x {per} mm (sliding distance)", c * spc, CASE_RANGES["distance_mm"])
    return spc


def _predict(args) -> int:
    from lifepredict.calibration.window import WearCalibration
    from surrogate.persist import load_model

    from surrogate.build import DEFAULT_MODEL

    from lifepredict.schema import CASE_RANGES

    cycles = _parse_cycles(args.cycles)
    check_flags(args, {"--load": CASE_RANGES["load_n"], "--radius": CASE_RANGES["radius_mm"],
                       "--kd": CASE_RANGES["kd"], "--friction": CASE_RANGES["friction"],
                       "--track-radius": CASE_RANGES["track_radius_mm"],
                       "--sliding-per-cycle": CASE_RANGES["sliding_per_cycle_mm"],
                       "--velocity": CASE_RANGES["velocity_mm_s"], "--pin-area": CASE_RANGES["area_mm2"]})
    if not (math.isfinite(args.kd_ratio) and 0.0 <= args.kd_ratio <= 1e3):
        raise InputError(f"--kd-ratio must be >= 0 and <= 1000, got {args.kd_ratio:g}")
    model_ref = DEFAULT_MODEL if args.model == "default" else args.model
    model = load_model(model_ref)
    calibration = WearCalibration.load(args.calibration) if args.calibration else None
    notes, mismatch = [], False
    kd = args.kd
    if kd is None:
        if calibration is None:
            raise InputError("give --kd, or --calibration FIT.json to take kD from the fit")
        kd = calibration.kd
        if calibration.model != "sarkar" and args.friction > 0:
            notes.append(f"kD {kd:.4g} was fitted with the {calibration.model} law; the surrogate multiplies it by "
                         "Sarkar's sqrt(1+3 mu^2): give --friction 0 to use it unchanged")
    if args.friction < 0 or not math.isfinite(args.friction):
        raise InputError(f"--friction must be >= 0, got {args.friction}")
    area, ec, material_notes, mismatch = _pin_geometry(args, calibration)
    notes[:0] = material_notes
    spc = _sliding_per_cycle(args, cycles)
    result = model.query(load_n=args.load, radius_mm=args.radius, ec_mpa=ec, kd=kd, friction=args.friction,
                         cycles=cycles, sliding_per_cycle_mm=spc, velocity_mm_s=args.velocity,
                         window=calibration.window if calibration else None, geometry=args.geometry,
                         kd_ratio=args.kd_ratio, area_mm2=area, allow_extrapolation=args.allow_extrapolation)
    result.warnings.extend(notes)
    payload = result.to_dict()
    payload.update({"ec_mpa": ec, "area_mm2": area, "geometry": args.geometry, "kd": kd, "sliding_per_cycle_mm": spc, "model": str(model_ref),
                    "training_hash": model.training_hash_, "material_mismatch": mismatch})
    lines = [f"{'cycles':>12} {'wear_mm':>12} {'lo_mm':>12} {'hi_mm':>12} {'p_mean_MPa':>11}"]
    for i in range(len(result.cycles)):
        flag = " *" if result.extrapolated[i] else ""
        lines.append(f"{result.cycles[i]:12.6g} {result.wear_depth_mm[i]:12.5g} {result.wear_depth_lo_mm[i]:12.5g} "
                     f"{result.wear_depth_hi_mm[i]:12.5g} {result.mean_pressure_mpa[i]:11.5g}{flag}")
    lines.append(f"in window: {'yes' if result.in_window else 'NO (extrapolated)'}")
    lines += [f"warning: {w}" for w in result.warnings]
    emit(args, payload, "\n".join(lines))
    return 0
