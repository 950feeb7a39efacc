"""``lifepredict plan GEAR.toml --calibration FIT.json``: the flank operating points outside the
calibration window and the fewest pin-on-disc tests whose window would cover the limiting ones
(``lifepredict.gears.plan``; docs/calibration.md "Planning tests")."""
from __future__ import annotations

from lifepredict.cli.common import add_json_flag, emit, guarded, progress


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "plan", help="which pin-on-disc tests to run next: the tests whose window covers the gear's limiting points",
        description="Simulate the gear set's flank wear (direct Winkler path), list the flank operating points "
                    "outside the calibration window, and propose the fewest pin-on-disc tests (load, pin radius, "
                    "speed, distance; the GIWM sets load and distance so the pressure decay sweeps what is "
                    "missing) whose window covers every stage's limiting flank point.")
    p.add_argument("gear", metavar="GEAR.toml", help="gear scene (as for lifepredict report)")
    p.add_argument("--calibration", required=True, metavar="FIT.json", help="wear calibration from 'lifepredict fit'")
    p.add_argument("--pin-radius", dest="pin_radius", type=float, metavar="MM",
                   help="pin tip radius of the proposed tests [mm] (default: the calibration's, else 0.794)")
    add_json_flag(p)
    p.set_defaults(func=guarded(handler))


def handler(args) -> int:
    from lifepredict.calibration.window import WearCalibration
    from lifepredict.gears.geometry import load_gear_scene
    from lifepredict.gears.plan import plan_tests
    from lifepredict.schema import CASE_RANGES
    from lifepredict.cli.common import check_flags

    check_flags(args, {"--pin-radius": CASE_RANGES["radius_mm"]})
    plan = plan_tests(load_gear_scene(args.gear), WearCalibration.load(args.calibration),
                      pin_radius_mm=args.pin_radius, progress=None if args.json else progress)
    emit(args, plan.to_dict(), _text(plan))
    return 0


def _text(plan) -> str:
    lines = [f"{len(plan.outside)} of {plan.n_points} flank operating points lie outside the calibration window"]
    for t in plan.targets:
        lines.append(f"  limiting point of {t['stage']} ({t['gear']}, {t['state']} profile): "
                     f"{t['pressure_mpa']:.4g} MPa at {t['velocity_mm_s']:.4g} mm/s")
    if plan.tests:
        lines.append(f"proposed pin-on-disc tests ({plan.pin_material}/{plan.disc_material}, planned with kD "
                     f"{plan.kd:.3g}, velocity tolerance x/ {plan.velocity_tolerance:g}):")
    for i, t in enumerate(plan.tests, 1):
        lines.append(f"  {i}. load {t.load_n * 1e3:.4g} mN, pin radius {t.pin_radius_mm:g} mm, "
                     f"{t.velocity_mm_s:.4g} mm/s, {t.distance_mm / 1e3:.4g} m: sweeps "
                     f"{t.pressure_mpa[0]:.4g}..{t.pressure_mpa[1]:.4g} MPa at {t.velocity_band_mm_s[0]:.4g}.."
                     f"{t.velocity_band_mm_s[1]:.4g} mm/s")
    lines += [f"note: {n}" for n in plan.notes]
    if plan.tests:
        lines.append("run them, add them to the campaign TOML ([[test]]) and refit: lifepredict fit CAMPAIGN.toml")
    return "\n".join(lines)
