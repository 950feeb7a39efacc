"""``lifepredict compare A.toml B.toml [...] --out DIR [--json]``: designs side by side.

For each gear scene: the life band over its duty cycle (fast model), the target's pass/fail and
margins (``--target-hours`` or the scene's ``[requirements] life_hours``), the limiting point, the
window share, the method, the stage volume, and backlash / transmission error at the target.
Writes compare.html and compare.json to ``--out``. Calibration as for ``report``.
"""
from __future__ import annotations

from lifepredict.cli.common import add_json_flag, emit, guarded, summary_warnings


def register(subparsers) -> None:
    p = subparsers.add_parser("compare", help="gear designs side by side (life, margin, backlash, TE)",
                              description=__doc__)
    p.add_argument("gears", nargs="+", metavar="GEAR.toml", help="gear scenes (see docs/gears.md)")
    p.add_argument("--target-hours", type=float, metavar="H", help="required life [operating hours] for every design")
    p.add_argument("--calibration", metavar="FIT.json", help="wear calibration from 'lifepredict fit'")
    p.add_argument("--kd", type=float, metavar="X", help="wear coefficient kD [mm^3/(N*mm)] (with --window)")
    p.add_argument("--kd-ci", metavar="LO:HI", help="95 %% interval of --kd")
    p.add_argument("--window", metavar="P_LO:P_HI,V_LO:V_HI", help="calibration window with --kd (MPa, mm/s)")
    p.add_argument("--allow-material-mismatch", action="store_true",
                   help="use a calibration measured on other materials than a design's gears (marked per design)")
    p.add_argument("--out", default="compare-out", metavar="DIR", help="output directory (default compare-out)")
    add_json_flag(p)
    p.set_defaults(func=guarded(handler))


def handler(args) -> int:
    from lifepredict.design.compare import run_compare
    from lifepredict.design.sweep import calibration_from_options
    from lifepredict.errors import require_positive

    if args.target_hours is not None:
        require_positive("target hours", args.target_hours, "h", param="target_hours")
    cal = calibration_from_options(args.calibration, args.kd, args.window, args.kd_ci)
    payload = run_compare(args.gears, cal, args.out, args.target_hours, args.allow_material_mismatch)
    lines = []
    for d in payload["designs"]:
        t = d["target"]
        lines.append(f"{d['name']}: life P10 {d['life_hours']['p10']:.4g} h, P50 {d['life_hours']['p50']:.4g} h"
                     + (f"; target {t['hours']:.4g} h {'PASS' if t['pass'] else 'FAIL'} (margin P10 "
                        f"{t['margin_p10']:.3g})" if t else "") + f"; volume {d['volume_mm3']:.4g} mm^3"
                     + "".join(f"\n  note: {n}" for n in d["notes"]))
    # the run's warnings beyond the designs' material notes (printed above): one line each, library ones counted
    design_notes = {f"{d['name']}: {n}" for d in payload["designs"] for n in d["notes"]}
    lines += summary_warnings([w for w in payload["warnings"] if w not in design_notes], "compare.html")
    lines.append(f"written to {args.out}/compare.html")
    emit(args, payload, "\n".join(lines))
    return 0
