"""``lifepredict giwm pin|disc``: the global incremental wear model of a pin-on-disc test (theory §3)."""
from __future__ import annotations

import argparse
import math

from lifepredict.errors import InputError
from lifepredict.cli.common import (add_common_case_args, add_json_flag, check_case_args, check_flags,
                                    check_hertz_args, effective_modulus_from_args, emit, guarded, progress)

#: Named friction fits accepted by --sarkar (Table 3.1, theory §1).
SARKAR_PRESETS = {"si3n4-200mn": 0.2, "si3n4-400mn": 0.4, "si3n4-800mn": 0.8}


def register(subparsers) -> None:
    from lifepredict.physics.materials import material_names

    p = subparsers.add_parser(
        "giwm", help="global incremental wear model (pin or disc wear) of a pin-on-disc test",
        description="Wear depth, contact radius, mean pressure and elastic approach over sliding distance "
                    "for a spherical pin on a flat disc (theory §3.1 pin wear, 3.2 disc wear), optionally with "
                    "Sarkar's friction-modified wear law.",
        epilog=f"built-in materials: {', '.join(material_names())}. Units: N, mm, MPa, kD in mm^3/(N mm).",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("body", choices=("pin", "disc"), help="which body wears: pin (hard disc) or disc (hard pin)")
    add_common_case_args(p)
    p.add_argument("--revolutions", type=float, metavar="N",
                   help="disc only: number of revolutions (instead of --distance)")
    p.add_argument("--step", type=float, metavar="MM",
                   help="pin only: output/sliding increment [mm] (default 1.0); the solution is the exact "
                        "small-increment limit, so the step only sets the sampling")
    p.add_argument("--track-radius", type=float, default=3.0, metavar="MM",
                   help="wear-track radius [mm] (disc: one increment = one revolution = 2 pi r)")
    p.add_argument("--pressure", choices=("mean", "max"), default=None,
                   help="pin only: pressure in the wear law, mean (eq. 3.4) or Hertz max = 1.5 x mean "
                        "(default mean)")
    p.add_argument("--half-length", choices=("flowchart", "eq311", "area"), default=None,
                   help="disc only: semi contact length along sliding aH (default flowchart, Fig. 3.4; "
                        "see docs/giwm.md)")
    p.add_argument("--sarkar", metavar="A,b,c",
                   help="friction-modified wear (Sarkar): mu(s) = A exp(-s/c) + b with c in metres, "
                        f"or a Table 3.1 preset: {', '.join(SARKAR_PRESETS)}")
    p.add_argument("--every", type=int, default=1, metavar="N",
                   help="output every N-th point (first and last always kept)")
    p.add_argument("--csv", metavar="FILE", help="write the curve as CSV")
    p.add_argument("--plot", metavar="FILE.png", help="write a PNG plot of the curve")
    add_json_flag(p)
    p.set_defaults(func=guarded(handler))


def parse_sarkar(text):
    """'A,b,c' (c in metres) or a preset name -> SarkarFriction; None -> None."""
    from lifepredict.physics.giwm import SARKAR_SI3N4, SarkarFriction

    if text is None:
        return None
    key = str(text).strip().lower()
    if key in SARKAR_PRESETS:
        return SARKAR_SI3N4[SARKAR_PRESETS[key]]
    parts = [t.strip() for t in key.split(",")]
    if len(parts) != 3:
        raise InputError(f"--sarkar must be three numbers A,b,c (c in m) or one of {', '.join(SARKAR_PRESETS)}, "
                         f"got {text!r}")
    try:
        a, b, c = (float(t) for t in parts)
    except ValueError:
        raise InputError(f"--sarkar must be three numbers A,b,c (c in m), got {text!r}") from None
    from lifepredict.schema import SARKAR, check_table

    v = check_table("--sarkar", {"a": a, "b": b, "c_m": c}, SARKAR)
    return SarkarFriction(v["a"], v["b"], v["c_m"])


def compute_curve(args):
    """The WearCurve the arguments ask for (validates the combination of options)."""
    from lifepredict.physics import giwm
    from lifepredict.schema import CASE_RANGES, MAX_CURVE_POINTS

    check_case_args(args)
    check_flags(args, {"--track-radius": CASE_RANGES["track_radius_mm"], "--revolutions": CASE_RANGES["revolutions"],
                       "--step": CASE_RANGES["step_mm"]})
    ec = effective_modulus_from_args(args)
    check_hertz_args(args, ec)
    sarkar = parse_sarkar(args.sarkar)
    if args.every is None or args.every < 1:
        raise InputError(f"--every must be an integer >= 1, got {args.every}")
    for flag, value in (("--csv", args.csv), ("--plot", args.plot)):
        if value is not None:
            from lifepredict.files import check_output_file

            check_output_file(value, flag, PLOT_SUFFIXES if flag == "--plot" else None)
    if args.body == "pin":
        if args.revolutions is not None:
            raise InputError("--revolutions applies to disc wear; give --distance for the pin")
        if args.half_length is not None:
            raise InputError("--half-length applies to disc wear only")
        if args.distance is None:
            raise InputError("pin wear needs --distance MM")
        step = 1.0 if args.step is None else args.step
        if args.step is None and args.distance < step:
            step = args.distance
        if args.distance / step > MAX_CURVE_POINTS:
            raise InputError(f"--distance {args.distance:g} mm / --step {step:g} mm is {args.distance / step:.3g} "
                             f"increments, above the limit of {MAX_CURVE_POINTS:.3g} (~1 GB); give a larger --step")
        curve = giwm.pin_wear(args.load, args.radius, ec, args.kd, args.distance, step_mm=step,
                              pressure=args.pressure or "mean", sarkar=sarkar)
    else:
        if args.step is not None:
            raise InputError("--step applies to pin wear; the disc model advances one revolution per "
                             "increment (use --every to thin the output)")
        if args.pressure is not None:
            raise InputError("--pressure applies to pin wear only")
        if args.revolutions is None and args.distance is None:
            raise InputError("disc wear needs --revolutions N or --distance MM")
        if args.revolutions is not None and args.distance is not None:
            raise InputError("give --revolutions or --distance, not both")
        lap = 2.0 * math.pi * args.track_radius
        revs = args.revolutions if args.revolutions is not None else args.distance / lap
        if revs < 1.0:
            raise InputError(f"--distance {args.distance:g} mm is less than one revolution of the track "
                             f"({lap:.4g} mm at --track-radius {args.track_radius:g} mm): the disc model advances "
                             "one revolution per increment")
        if revs / args.every > MAX_CURVE_POINTS:
            raise InputError(f"{revs:.3g} revolutions sampled --every {args.every} are {revs / args.every:.3g} points, "
                             f"above the limit of {MAX_CURVE_POINTS:.3g} (~1 GB); give --every N")
        curve = giwm.disc_wear(args.load, args.radius, ec, args.kd, revolutions=args.revolutions,
                               distance_mm=args.distance, track_radius_mm=args.track_radius,
                               half_length=args.half_length or "flowchart", sarkar=sarkar, every=args.every)
    return curve, ec, sarkar


def handler(args) -> int:
    from lifepredict.physics.criterion import pi_e, pi_s

    curve, ec, sarkar = compute_curve(args)
    if args.body == "pin" and args.every > 1:
        curve = curve.thinned(args.every)
    s_end = float(curve.distance_mm[-1])
    # The criterion is defined on the pin GIWM (theory §4); for disc wear it is evaluated as the
    # dissertation did for DLC/WC: the same case with pin and disc materials interchanged.
    ps, pe = pi_s(args.load, args.radius, ec, args.kd, s_end), _safe_pi_e(args, ec, s_end)
    if len(curve) > 200_000 and args.json:
        progress(f"giwm: writing {len(curve)} points as JSON (use --every N to thin)")
    write_outputs(args, [(f"{args.body}, {args.load:g} N", curve)])
    payload = dict(body=args.body, load_n=args.load, radius_mm=args.radius, ec_mpa=ec, kd=args.kd,
                   sarkar=None if sarkar is None else dict(a=sarkar.a, b=sarkar.b, c_m=sarkar.c_m),
                   n_points=len(curve), **curve.columns(), final=curve.final(), pi_s=ps, pi_e=pe)
    if args.body == "pin":
        payload.update(pressure=args.pressure or "mean",
                       consistent_initial_radius_mm=curve.params["consistent_initial_radius_mm"])
    else:
        payload.update(track_radius_mm=args.track_radius, half_length=args.half_length or "flowchart")
    emit(args, payload, _text(curve, ec, ps, pe))
    return 0


def _safe_pi_e(args, ec, s_end):
    from lifepredict.physics.criterion import pi_e

    try:
        return pi_e(args.load, args.radius, ec, args.kd, s_end)
    except InputError:  # e.g. the pin tip would be worn through at this distance: Pi_e undefined
        return float("nan")


#: Plot file types matplotlib's Agg canvas writes.
PLOT_SUFFIXES = ("png", "pdf", "svg", "svgz", "eps", "ps", "jpg", "jpeg", "tif", "tiff", "webp")


def write_outputs(args, labelled_curves) -> None:
    """--csv and --plot as a set: both written to temporary files, then both moved in place."""
    from lifepredict.files import staged_files

    csv, plot = getattr(args, "csv", None), getattr(args, "plot", None)
    if csv and len(labelled_curves) != 1:
        raise InputError("--csv writes one curve")
    with staged_files({"--csv": csv, "--plot": plot}) as tmp:
        if csv:
            labelled_curves[0][1].to_frame().to_csv(tmp["--csv"], index=False)
        if plot:
            from lifepredict.report.plots import plot_giwm_curves

            plot_giwm_curves(labelled_curves, tmp["--plot"])
    for path in (csv, plot):
        if path and not args.json:
            progress(f"giwm: wrote {path}")


def _text(curve, ec, ps, pe) -> str:
    f = curve.final()
    lines = [f"GIWM {curve.body} wear, Ec = {ec:.6g} MPa",
             f"{'s [mm]':>14} {'hw [um]':>12} {'a [um]':>10} {'p_mean [MPa]':>13} {'he [um]':>10}"]
    idx = sorted(set(int(round(i)) for i in [k * (len(curve) - 1) / 10 for k in range(11)]))
    for i in idx:
        lines.append(f"{curve.distance_mm[i]:14.6g} {curve.wear_depth_mm[i] * 1e3:12.6g} "
                     f"{curve.contact_radius_mm[i] * 1e3:10.5g} {curve.mean_pressure_mpa[i]:13.5g} "
                     f"{curve.elastic_displacement_mm[i] * 1e3:10.4g}")
    lines.append(f"final: hw = {f['wear_depth_mm'] * 1e3:.6g} um at s = {f['distance_mm']:.6g} mm; "
                 f"Pi_s = {ps:.4g}, Pi_e = {pe:.4g} (see 'lifepredict decide')")
    if not math.isfinite(pe):
        lines.append("Pi_e undefined: the pin GIWM geometry ends before this distance")
    return "\n".join(lines)
