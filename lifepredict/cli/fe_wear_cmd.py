"""``lifepredict fe wear``: the FE Wear-Processor on a preset scene (optionally a TOML scene file).

Heavy imports (scikit-fem, the processor) happen inside the handler so ``--help`` stays fast.
"""
from __future__ import annotations

from pathlib import Path

from lifepredict.errors import InputError
from lifepredict.cli.common import (add_json_flag, add_max_memory_flag, emit, guarded, held_logs, log_line,
                                    replay)

#: Output points: each costs at least one contact solve and one stored profile; 10 000 is
#: hours of FE and ~1 GB of profiles on the default meshes.
MAX_N_OUT = 10_000
#: Files a wear run writes into --out (an earlier run's set is replaced as a whole).
OWNED = ("wear_history.csv", "wear_history.parquet", "wear_profile_*.vtu", "wear_profiles.csv",
         "wear_profiles.parquet", "wear_log.txt")
KEEP = ("checkpoint.npz", "checkpoint.inputs.json")

SCENE_CHOICES = ("pin-on-disc", "ring-on-ring", "sphere-on-flat")
STEPPING_CHOICES = ("implicit", "explicit-delta", "explicit-eps")


def register(verbs) -> None:
    p = verbs.add_parser("wear", help="local Archard wear on both surfaces (pin-on-disc, ring-on-ring, "
                                      "sphere-on-flat)")
    p.add_argument("--scene", required=True, choices=SCENE_CHOICES, help="preset scene (theory §6.1/6.2, Argatov)")
    p.add_argument("scene_file", nargs="?", metavar="SCENE.toml", help="TOML file overriding preset keys")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--distance", type=float, metavar="MM", help="sliding distance [mm]")
    g.add_argument("--rotations", type=float, metavar="N", help="number of rotations (2 pi r each)")
    p.add_argument("--tolerance", type=float, metavar="X", help="implicit step tolerance (relative wear error)")
    p.add_argument("--stepping", choices=STEPPING_CHOICES, default="implicit",
                   help="implicit (default, unconditionally stable) or the seed's explicit strategies")
    p.add_argument("--n-out", type=int, default=None, metavar="N", help="number of output points")
    p.add_argument("--out", metavar="DIR", help="write CSV/Parquet time series, VTU profiles and the checkpoint here")
    p.add_argument("--resume", action="store_true", help="continue the interrupted run in --out DIR")
    p.add_argument("--checkpoint-every", type=float, default=10.0, metavar="S",
                   help="write the checkpoint in --out DIR every S seconds of wall time (default 10; 0: every step)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    add_max_memory_flag(p)
    add_json_flag(p)
    p.set_defaults(func=guarded(handle))


def handle(args) -> int:
    """The steps: every input checked (before any work or log line), the run, the output."""
    from fem.wear_scenes import load_wear_scene

    sc = load_wear_scene(args.scene, args.scene_file)
    distance, n_out = _checked_inputs(args, sc)
    run, hist = _run(args, sc, distance, n_out)
    kd = {"pin": sc.kd_pin, "disc": sc.kd_disc}
    load = sc.ring_load_n if sc.scene == "ring-on-ring" else sc.load_n
    payload = {
        "scene": sc.scene, "model": run.model_kind, "stepping": args.stepping,
        "distance_mm": hist.distance_mm,
        "pin_wear_mm": hist.max_wear_mm["pin"], "disc_wear_mm": hist.max_wear_mm["disc"],
        "contact_radius_mm": hist.contact_radius_mm, "max_pressure_mpa": hist.max_pressure_mpa,
        "contact_solves": hist.contact_solves, "remeshes": hist.remeshes, "steps": hist.steps,
        "rejected_steps": hist.rejected_steps, "wall_s": hist.wall_s,
        "worn_volume_mm3": {b: hist.volume_mm3[b][-1] for b in ("pin", "disc")},
        "archard_volume_mm3": {b: kd[b] * load * hist.distance_mm[-1] for b in ("pin", "disc")},
        "decisions": run.decisions, "log": hist.log,
    }
    text = (f"{sc.scene} ({run.model_kind}), s = {hist.distance_mm[-1]:.6g} mm: pin wear "
            f"{hist.max_wear_mm['pin'][-1] * 1e3:.4g} um, disc wear {hist.max_wear_mm['disc'][-1] * 1e3:.4g} um, "
            f"contact radius {hist.contact_radius_mm[-1]:.4g} mm, max pressure {hist.max_pressure_mpa[-1]:.4g} MPa; "
            f"{hist.contact_solves} contact solves, {hist.remeshes} re-meshes, {hist.wall_s:.1f} s")
    emit(args, payload, text)
    return 0


def _checked_inputs(args, sc) -> tuple[float, int]:
    """(sliding distance [mm], output points) of the run, every flag and the scene's size checked:
    the distance against the pin's geometric end (GIWM closed form), the FE model's memory."""
    import math

    from fem.memory import check_resources
    from lifepredict.schema import CASE_RANGES, Key, check_value

    if args.distance is not None:
        distance = check_value("--distance", args.distance, CASE_RANGES["distance_mm"])
    elif args.rotations is not None:
        rot = check_value("--rotations", args.rotations, Key("number", "", 0.0, 1e12, lo_open=True))
        distance = check_value("--rotations x 2 pi r", rot * sc.rotation_mm, CASE_RANGES["distance_mm"])
    else:
        distance = sc.distance_mm
    if args.tolerance is not None and not (args.tolerance > 0 and args.tolerance <= 1):
        raise InputError(f"--tolerance must be > 0 and <= 1, got {args.tolerance:g}")
    if not (args.checkpoint_every >= 0 and math.isfinite(args.checkpoint_every)):
        raise InputError(f"--checkpoint-every must be >= 0 [s], got {args.checkpoint_every:g}")
    if args.resume and not args.out:
        raise InputError("--resume needs --out DIR (the directory of the interrupted run)")
    n_out = sc.n_out if args.n_out is None else args.n_out
    if not 2 <= n_out <= MAX_N_OUT:
        raise InputError(f"--n-out must be >= 2 and <= {MAX_N_OUT} (each output point is at least one contact "
                         f"solve and one stored profile: {n_out:.3g} points), got {n_out}")
    if sc.scene != "ring-on-ring" and sc.kd_pin > 0:
        # the spherical pin's geometric end, from the GIWM closed form (milliseconds): past it the FE
        # scene has no sphere left either, and its stepping would only grind (hours for 1e11 mm)
        from lifepredict.physics.giwm import pin_wear

        try:
            pin_wear(sc.load_n, sc.pin_radius_mm, sc.ec_mpa, sc.kd_pin, distance, step_mm=distance)
        except InputError as exc:
            flag = "--distance" if args.distance is not None else "--rotations" if args.rotations else "distance_mm"
            raise InputError(f"{flag} ({distance:.4g} mm of sliding): {exc}") from None
    # resource estimate of the FE model before it is built (Hex2 3D elements: node spacing half the edge)
    if sc.uses_3d:
        check_resources(f"mesh_size_3d = {sc.mesh_size_3d:g}", "3d", sc.mesh_size_3d / 2, args.max_memory)
    else:
        check_resources(f"mesh_size = {sc.mesh_size:g}", "axisymmetric", sc.mesh_size, args.max_memory)
    return distance, n_out


def _run(args, sc, distance: float, n_out: int):
    """(run, history) of the wear processor, its files staged into --out (written as a set)."""
    import contextlib
    import dataclasses

    from fem.checkpoint import check_resume, start_run
    from fem.wear import write_outputs
    from fem.wear_scenes import build_wear_run
    from lifepredict.files import staged_output

    inputs = {k: v for k, v in dataclasses.asdict(sc).items() if k != "notes"}
    inputs.update(distance_mm=distance, n_out=n_out, stepping=args.stepping, tolerance=args.tolerance)
    ckpt = Path(args.out) / "checkpoint.npz" if args.out else None
    staged = staged_output(args.out, "--out", owned=OWNED, keep=KEEP) if args.out else contextlib.nullcontext()
    with staged as stage:
        if ckpt is not None:
            (check_resume if args.resume else start_run)(ckpt, inputs)
        # the build's decisions are printed only once it succeeded (an error is the only line);
        # with --json nothing is printed (they are in the JSON's decisions and log)
        with held_logs() as held:
            run = build_wear_run(sc, stepping=args.stepping, tolerance=args.tolerance)
        if not args.json:
            replay(held)
        with held_logs() if args.json else contextlib.nullcontext():
            hist = run.processor.run(distance, n_out=n_out, checkpoint=ckpt, resume=args.resume,
                                     progress=not (args.no_progress or args.json),
                                     checkpoint_every_s=args.checkpoint_every)
        if args.out:
            written = write_outputs(hist, stage, run.model_kind)
    if args.out and not args.json:
        for path in written:
            log_line(f"wrote {Path(args.out) / Path(path).name}")
    return run, hist
