"""``lifepredict report GEAR.toml``: gear flank wear life with the lifetime report.

Calibration: ``--calibration FIT.json`` (written by ``lifepredict fit``) or ``--kd X``
with ``--window P_LO:P_HI,V_LO:V_HI`` (contact pressure in MPa, sliding velocity in mm/s)
and optionally ``--kd-ci LO:HI``. Writes report.html, report.json and CSV tables to
``--out``. Exit 2 with a one-line message when the limiting flank point is outside the
window (a report.json without life figures is still written); ``--force`` computes the
life anyway and marks it EXTRAPOLATED everywhere. The life comes from the FE-trained gear
wear surrogate when the gear set lies inside its envelope (``--direct``: the direct Winkler
simulation; ``--fe``: the direct FE flank wear simulation), and the report says which.
"""
from __future__ import annotations

from pathlib import Path

from lifepredict.errors import InputError
from lifepredict.cli.common import REPORT_FILES, add_json_flag, emit, guarded, progress, summary_warnings


def register(subparsers) -> None:
    p = subparsers.add_parser("report", help="micro-gear flank wear life and lifetime report (HTML/JSON/CSV)",
                              description=__doc__)
    p.add_argument("gear", metavar="GEAR.toml", help="gear scene (see docs/gears.md)")
    p.add_argument("--calibration", metavar="FIT.json", help="wear calibration from 'lifepredict fit'")
    p.add_argument("--kd", type=float, metavar="X", help="wear coefficient kD [mm^3/(N*mm)] (with --window)")
    p.add_argument("--kd-ci", metavar="LO:HI", help="95 %% interval of --kd (default: none, P10 = P50 = P90)")
    p.add_argument("--window", metavar="P_LO:P_HI,V_LO:V_HI",
                   help="calibration window with --kd: pressure MPa range, sliding velocity mm/s range, "
                        "e.g. 1.7:1855,200:800")
    p.add_argument("--out", default="report-out", metavar="DIR", help="output directory (default report-out)")
    p.add_argument("--force", action="store_true",
                   help="compute the life even if the limiting point is outside the window (marked EXTRAPOLATED)")
    p.add_argument("--fe", action="store_true",
                   help="flank wear on plane-strain FE tooth-pair contact of the real involute teeth "
                        "(method.wear = fe; minutes instead of seconds), plus the FE pitch-point Hertz check")
    p.add_argument("--direct", action="store_true",
                   help="simulate the flank wear directly (Winkler path) instead of the gear surrogate, which is "
                        "used by default inside its envelope (method.extrapolation = surrogate)")
    p.add_argument("--allow-material-mismatch", action="store_true",
                   help="use a calibration measured on other materials than the gears' (marked MATERIAL "
                        "MISMATCH in report.json and on the page)")
    p.add_argument("--gear-model", type=Path, metavar="MODEL.skops", default=None,
                   help="a gear surrogate of your own (what `lifepredict surrogate build-gear` writes) instead of "
                        "the shipped one; a stage outside its envelope falls back as with the shipped one")
    p.add_argument("--positions", type=int, metavar="N",
                   help="with --fe: FE mesh positions per base pitch (integer 4..48; default the scene's "
                        "[fe] positions, else 12); more positions resolve a worn contact that moves along the "
                        "flank, at ~3 s of build time each (memory per position: < 0.1 MB)")
    p.add_argument("--target-hours", type=float, metavar="H",
                   help="required life [operating hours]: pass/fail at the scene's [requirements] quantile (default "
                        "P10) and the margins life/target at P10 and P50 (report.json target; default the scene's "
                        "[requirements] life_hours)")
    p.add_argument("--at-hours", type=float, metavar="H",
                   help="the worn state after H operating hours: flank wear profiles, max wear, backlash increase "
                        "and loaded transmission error (fast model's compliance; tooth FE with --fe), plotted "
                        "against hours (report.json at_hours)")
    add_json_flag(p)
    p.set_defaults(func=guarded(_report))


def _report(args) -> int:
    """``handler``; a refusal (exit 2, its one line on stderr) prints its REFUSED report.json on stdout
    with ``--json`` (the life it computed, marked ``refused``)."""
    from lifepredict.errors import OutOfWindowError

    try:
        return handler(args)
    except OutOfWindowError as exc:
        payload = getattr(exc, "payload", None)
        if args.json and payload is not None:
            emit(args, payload)
        raise


def calibration_from_args(args):
    from lifepredict.report.page import parse_window
    from lifepredict.calibration.window import WearCalibration

    if args.calibration and (args.kd is not None or args.window or args.kd_ci):
        raise InputError("give --calibration or --kd/--window, not both")
    if args.calibration:
        return WearCalibration.load(args.calibration)
    if args.kd is None or not args.window:
        raise InputError("a calibration is needed: --calibration FIT.json, or --kd X with --window "
                         "P_LO:P_HI,V_LO:V_HI")
    from lifepredict.schema import CALIBRATION, check_value

    check_value("--kd (kD)", args.kd, CALIBRATION["kd"])
    from lifepredict.calibration.window import parse_kd_ci

    ci = parse_kd_ci(args.kd_ci, args.kd) if args.kd_ci else (args.kd, args.kd)
    return WearCalibration(kd=args.kd, kd_ci95=ci, window=_window(args.window), source="command line")


def _window(text):
    from lifepredict.report.page import parse_window

    return parse_window(text)      # its errors name the parameter (guarded shows --window)


def staged_report(out_dir, write):
    """Run ``write(stage)`` into a staging folder and put its files into ``out_dir`` as a set
    (``lifepredict.files.staged_run``: the report files and those the previous report.json lists).

    A refusal (``OutOfWindowError`` after the refusal report.json was written) is a run's
    result too: its set (report.json alone) replaces the earlier report, then it is raised.
    """
    from lifepredict.errors import OutOfWindowError
    from lifepredict.files import staged_run

    refusal = None
    with staged_run(out_dir, REPORT_FILES, "report.json") as stage:
        try:
            result = write(stage)
        except OutOfWindowError as exc:
            refusal = exc
    if refusal is not None:
        raise refusal
    return result


def handler(args) -> int:
    from functools import partial

    from lifepredict.report import page

    if args.positions is not None:
        if not args.fe:
            raise InputError("--positions sets the FE mesh positions: give it with --fe")
        from lifepredict.schema import GEAR_SCENE, check_value

        check_value("positions", args.positions, GEAR_SCENE["fe"]["positions"], param="positions")
    # --positions to the FE wear; a rerun into --out reuses the stage histories a refusal stored there
    run_report = partial(page.run_report, positions=args.positions, reuse_from=args.out)

    from lifepredict.errors import require_nonnegative, require_positive

    if args.target_hours is not None:
        require_positive("target hours", args.target_hours, "h", param="target_hours")
    if args.at_hours is not None:
        require_nonnegative("hours", args.at_hours, "h", param="at_hours")
    run_report = partial(run_report, target_hours=args.target_hours, at_hours=args.at_hours,
                         gear_model=args.gear_model)
    cal = calibration_from_args(args)
    if args.fe and args.direct:
        raise InputError("give --fe (direct FE flank wear) or --direct (direct Winkler path), not both")
    if args.gear_model is not None and (args.fe or args.direct):
        raise InputError("--gear-model names the gear surrogate to use; --fe and --direct use none: give one or the "
                         "other")
    from lifepredict.report.materials import report_check

    material_notes, mismatch = report_check(args, cal)
    payload = staged_report(args.out, lambda stage: run_report(args.gear, cal, stage, force=args.force, fe=args.fe,
                                                               progress=None if args.json else progress,
                                                               surrogate=not args.direct, notes=material_notes,
                                                               material_mismatch=mismatch,
                                                               calibration_path=args.calibration))
    lc, lh = payload["life_cycles"], payload["life_hours"]
    lim = payload["limiting"]
    from lifepredict.report.html import life_method

    text = (f"method: {life_method(payload['method'])}\n"f"life (input revolutions) P10 {lc['p10']:.4g}  P50 {lc['p50']:.4g}  P90 {lc['p90']:.4g}\n"
            f"life (hours)             P10 {lh['p10']:.4g}  P50 {lh['p50']:.4g}  P90 {lh['p90']:.4g}\n"
            f"limiting: {lim['gear']} ({lim['flank']}) at radius {lim['flank_position_mm']:.4g} mm, "
            f"{lim['position']}\n"
            f"window: {100 * payload['window']['share_inside']:.1f} % of points inside, limiting point inside: "
            f"{payload['window']['limiting_point_inside']}\n"
            + _requirement_lines(payload)
            + "".join(f"{w}\n" for w in summary_warnings(payload["warnings"], "report.html"))
            + f"report written to {args.out}/report.html")
    emit(args, payload, text)
    return 0


def _requirement_lines(payload: dict) -> str:
    """Console lines of the target and the state at H hours (when asked for)."""
    out = ""
    t = payload.get("target")
    if t:
        out += (f"target {t['hours']:.4g} h at {t['quantile'].upper()}: {'PASS' if t['pass'] else 'FAIL'}; margin "
                f"(life/target) P10 {t['margin_p10']:.3g}, P50 {t['margin_p50']:.3g}\n")
    a = payload.get("at_hours")
    if a:
        s = a["p50"]
        out += (f"after {a['hours']:.4g} h (P50): max wear {s['max_wear_um']:.4g} um, backlash increase "
                f"{s['backlash_increase_um']:.4g} um, loaded TE {s['transmission_error_um']:.4g} um ({a['model']})"
                + (" [beyond the life: extrapolated]" if a["beyond_life"] else "") + "\n")
    return out
