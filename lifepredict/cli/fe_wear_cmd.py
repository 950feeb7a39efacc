"""``lifepredict fe wear``: the FE Wear-Processor on a preset scene (optionally a TOML scene file).

Heavy imports (scikit-fem, the processor) happen inside the handler so ``--help`` stays fast.
"""
from __future__ import annotations

from pathlib import Path

from lifepredict.errors import InputError
from lifepredict.cli.common import add_json_flag, emit, progress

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
    add_json_flag(p)
    p.set_defaults(func=handle)


def handle(args) -> int:
    import math

    from fem.wear import write_outputs
    from fem.wear_scenes import build_wear_run, load_scene

    sc = load_scene(args.scene, args.scene_file)
    if args.distance is not None:
        if not (args.distance > 0 and math.isfinite(args.distance)):
            raise InputError(f"--distance must be > 0 [mm], got {args.distance:g}")
        distance = args.distance
    elif args.rotations is not None:
        if not (args.rotations > 0 and math.isfinite(args.rotations)):
            raise InputError(f"--rotations must be > 0, got {args.rotations:g}")
        distance = args.rotations * sc.rotation_mm
    else:
        distance = sc.distance_mm
    if args.tolerance is not None and not (args.tolerance > 0):
        raise InputError(f"--tolerance must be > 0, got {args.tolerance:g}")
    if not (args.checkpoint_every >= 0 and math.isfinite(args.checkpoint_every)):
        raise InputError(f"--checkpoint-every must be >= 0 [s], got {args.checkpoint_every:g}")
    if args.resume and not args.out:
        raise InputError("--resume needs --out DIR (the directory of the interrupted run)")
    n_out = args.n_out or sc.n_out
    run = build_wear_run(sc, stepping=args.stepping, tolerance=args.tolerance)  # decisions: logging, stderr
    ckpt = Path(args.out) / "checkpoint.npz" if args.out else None
    hist = run.processor.run(distance, n_out=n_out, checkpoint=ckpt, resume=args.resume,
                             progress=not args.no_progress, checkpoint_every_s=args.checkpoint_every)
    if args.out:
        for path in write_outputs(hist, args.out, run.model_kind):
            progress(f"wrote {path}")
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
