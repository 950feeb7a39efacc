"""``lifepredict decide``: GIWM or FE? The Pi_s / Pi_e criterion (theory §4)."""
from __future__ import annotations

import argparse

from lifepredict.errors import InputError
from lifepredict.cli.common import add_json_flag, check_case_args, check_flags, check_hertz_args, emit, guarded


def register(subparsers) -> None:
    from lifepredict.physics.criterion import DEFAULT_PI_S_THRESHOLD
    from lifepredict.physics.materials import material_names
    from lifepredict.cli.common import add_common_case_args

    p = subparsers.add_parser(
        "decide", help="decide between the global wear model (GIWM) and FE, and say why",
        description="Evaluates Pi_s = sqrt(FN/(Ec^2 RP kD s)) and Pi_e = he/sqrt(hw RP) of the pin GIWM "
                    "(dissertation sec. 3.2.3) and recommends the GIWM (small elastic deformation against "
                    "wear) or the FE Wear-Processor (asymmetric wear expected).",
        epilog=f"built-in materials: {', '.join(material_names())}. Units: N, mm, MPa, kD in mm^3/(N mm).",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    add_common_case_args(p)
    p.add_argument("--threshold", type=float, default=DEFAULT_PI_S_THRESHOLD, metavar="X",
                   help="Pi_s at and above which FE is recommended (between the dissertation's points "
                        "B = 0.009148, GIWM fine, and A = 0.349, FE needed)")
    add_json_flag(p)
    p.set_defaults(func=guarded(handler))


def handler(args) -> int:
    from lifepredict.physics.criterion import decide
    from lifepredict.cli.common import effective_modulus_from_args

    from lifepredict.schema import CASE_RANGES

    check_case_args(args)
    check_flags(args, {"--threshold": CASE_RANGES["threshold"]})
    ec = effective_modulus_from_args(args)
    check_hertz_args(args, ec)
    if args.distance is None:
        raise InputError("decide needs --distance MM (the sliding distance of the case)")
    d = decide(args.load, args.radius, ec, args.kd, args.distance, threshold=args.threshold)
    payload = dict(d.to_dict(), load_n=args.load, radius_mm=args.radius, ec_mpa=ec, kd=args.kd,
                   distance_mm=args.distance)
    text = "\n".join([f"method: {d.method.upper()}  (Pi_s = {d.pi_s:.4g}, Pi_e = {d.pi_e:.4g}, "
                      f"threshold {d.threshold:g})"] + [f"  - {r}" for r in d.reasons])
    emit(args, payload, text)
    return 0
