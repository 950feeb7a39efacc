"""``lifepredict fit FILE [FILE ...] | CAMPAIGN.toml``: fit the wear coefficient kD to pin-on-disc wear curves.

Thin layer over :mod:`lifepredict.calibration.readers` (readers), :func:`lifepredict.calibration.fit.fit_kd`
(one test) and :mod:`lifepredict.calibration.campaign` (several tests: per-test and pooled kD, the
dependence test, the united window). ``--out FIT.json`` writes ``WearCalibration.to_dict()`` for
``lifepredict report --calibration``.
"""
from __future__ import annotations

from lifepredict.errors import InputError, require_positive
from lifepredict.cli.common import add_json_flag, add_material_args, check_flags, emit, flag_for, guarded, progress

def flag_warning(text: str, args) -> str:
    """A fit_kd warning about a parameter (``lifepredict.errors.ParamText``: ``load_n = 80 N ...``)
    with the command's flag there (``--load = 80 N ...``); any other warning as it is."""
    flag = flag_for(getattr(text, "param", None), args)
    return text.shown_as(flag) if flag is not None else str(text)


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "fit", help="fit the wear coefficient kD to pin-on-disc test data (CSV or TE67 export)",
        description="Fit kD of the GIWM (spherical pin: --radius + materials; flat pin: --flat-pin-area) "
                    "to a measured wear curve, with a 95 %% CI and the tested pressure/velocity window. "
                    "CSV columns: distance_mm|distance_m, wear_mm|wear_um [, load_n, velocity_mm_s, friction]. "
                    "An explicit --load wins over the load recorded in the file (a warning says so).")
    p.add_argument("file", metavar="FILE", nargs="+",
                   help="test data: lifepredict CSV or TE67 export; several files, or one campaign TOML "
                        "([[test]] tables: file, load_n, velocity_mm_s, pin_radius_mm or flat_area_mm2, "
                        "track_radius_mm, pin_material, disc_material, environment, trim), make a campaign")
    p.add_argument("--format", default=None, metavar="csv|te67", help="file format (default: detect from content)")
    p.add_argument("--load", type=float, metavar="N", help="normal load [N] (default: the load the file records)")
    p.add_argument("--radius", type=float, metavar="MM",
                   help="pin tip radius [mm] (spherical pin; TE67's 'Radius' column is the wear-track radius, "
                        "not this)")
    add_material_args(p, "pin")
    add_material_args(p, "disc")
    p.add_argument("--environment", default="unknown", metavar="TEXT",
                   help="test environment recorded with the calibration, e.g. 'air, 23 C, 50 %% RH' "
                        "(default unknown)")
    p.add_argument("--flat-pin-area", dest="flat_pin_area", type=float, metavar="MM2",
                   help="flat-ended pin of constant contact area [mm^2] (then no radius/materials needed)")
    p.add_argument("--model", default="archard", metavar="archard|sarkar",
                   help="wear law: Archard or Sarkar's friction-modified Archard (default archard)")
    p.add_argument("--sarkar", metavar="A,b,c",
                   help="friction mu(s) = A exp(-s/c) + b (c in m) for --model sarkar "
                        "(default: fitted to the file's friction column)")
    p.add_argument("--velocity", type=float, metavar="MM_S",
                   help="sliding velocity [mm/s] when the file records none (for the tested window)")
    p.add_argument("--velocity-tolerance", dest="velocity_tolerance", type=float, default=None, metavar="F",
                   help="a test covers its recorded speeds v_lo/F..v_hi*F (default 2, or the campaign's "
                        "velocity_tolerance; docs/calibration.md 'Tested window')")
    p.add_argument("--alpha", type=float, default=None, metavar="P",
                   help="campaign: significance level of the kD(p, v) dependence test (default 0.01)")
    p.add_argument("--trim-run-in", dest="trim_run_in", metavar="M|P%",
                   help="drop the run-in: the first M metres, or P %% of the distance; re-zeroes the curve")
    p.add_argument("--ci", default="profile", metavar="profile|bootstrap",
                   help="95 %% CI method (default profile likelihood)")
    p.add_argument("--n-boot", dest="n_boot", type=int, default=200, metavar="N", help="bootstrap resamples")
    p.add_argument("--seed", type=int, default=0, help="bootstrap random seed")
    p.add_argument("--out", metavar="FIT.json", help="write the calibration JSON (read by report --calibration)")
    p.add_argument("--plot", metavar="FIG.png", help="plot data, fit and residuals")
    add_json_flag(p)
    p.set_defaults(func=guarded(handler))


def parse_sarkar(text: str | None):
    if text is None:
        return None
    parts = [x.strip() for x in str(text).split(",")]
    if len(parts) != 3:
        raise InputError(f"--sarkar needs three numbers A,b,c (mu = A exp(-s/c) + b, c in m), got {text!r}")
    try:
        a, b, c = (float(x) for x in parts)
    except ValueError:
        raise InputError(f"--sarkar needs three numbers A,b,c, got {text!r}") from None
    from lifepredict.schema import SARKAR, check_table

    v = check_table("--sarkar", {"a": a, "b": b, "c_m": c}, SARKAR)
    return v["a"], v["b"], v["c_m"]


def _geometry_args(args, warnings: list[str]) -> dict:
    material_given = any(getattr(args, k) is not None for k in
                         ("pin_material", "pin_e", "pin_nu", "disc_material", "disc_e", "disc_nu"))
    if args.flat_pin_area is not None:
        area = args.flat_pin_area
        if args.radius is not None or material_given:
            warnings.append("--flat-pin-area given: --radius and the materials are not used")
        return {"flat_pin_area_mm2": area}
    if args.radius is None:
        raise InputError("give --radius MM and the pin/disc materials for a spherical pin, "
                         "or --flat-pin-area MM2 for a flat-ended pin")
    radius = require_positive("--radius", args.radius, "mm")
    from lifepredict.physics.materials import effective_modulus_mpa
    from lifepredict.cli.common import material_from_args

    pin = material_from_args(args, "pin")
    disc = material_from_args(args, "disc")
    return {"radius_mm": radius, "ec_mpa": effective_modulus_mpa(pin, disc)}


def _tested_materials(args) -> dict:
    """pin_material, disc_material (library name or {e_mpa, nu}; None when not given, as a flat
    pin may be) and environment, as the calibration records them."""
    from lifepredict.calibration.materials import material_record
    from lifepredict.cli.common import material_from_args

    out = {}
    for role in ("pin", "disc"):
        given = any(getattr(args, f"{role}_{k}") is not None for k in ("material", "e", "nu"))
        out[f"{role}_material"] = material_record(material_from_args(args, role)) if given else None
    env = str(args.environment).strip()
    if not env or len(env) > 200 or any(not c.isprintable() for c in env):
        raise InputError(f"--environment must be one line of printable text (<= 200 characters), got {env!r}")
    out["environment"] = env
    return out


def handler(args) -> int:
    from lifepredict.calibration.fit import fit_kd
    from lifepredict.calibration.readers import read_test, trim_run_in

    from lifepredict.files import check_output_file
    from lifepredict.schema import CASE_RANGES

    check_flags(args, {"--flat-pin-area": CASE_RANGES["area_mm2"], "--load": CASE_RANGES["load_n"],
                       "--radius": CASE_RANGES["radius_mm"], "--velocity": CASE_RANGES["velocity_mm_s"]})
    if args.velocity_tolerance is not None and not args.velocity_tolerance >= 1.0:
        raise InputError(f"--velocity-tolerance must be a factor >= 1, got {args.velocity_tolerance:g}")
    if args.alpha is not None and not 0.0 < args.alpha < 1.0:
        raise InputError(f"--alpha must be in (0, 1), got {args.alpha:g}")
    if args.n_boot < 20:
        raise InputError(f"--n-boot must be an integer >= 20 (a 95 % interval from fewer resamples is noise), "
                         f"got {args.n_boot}")
    if args.out:
        check_output_file(args.out, "--out")
    if args.plot:
        check_output_file(args.plot, "--plot", PLOT_SUFFIXES)
    if len(args.file) > 1 or str(args.file[0]).lower().endswith(".toml"):
        return _campaign_handler(args)
    args.file = args.file[0]
    cli_warnings: list[str] = []
    geom = _geometry_args(args, cli_warnings)
    tested = _tested_materials(args)
    sarkar = parse_sarkar(args.sarkar)
    test = _read(args.file, args.format, read_test)
    if args.trim_run_in is not None:
        test = trim_run_in(test, args.trim_run_in)
    test.warnings.extend(cli_warnings)
    _check_data_scale(test, args.file)
    if args.ci == "bootstrap" and not args.json:
        progress(f"fit: bootstrap with {args.n_boot} resamples ...")
    import numpy as np

    from lifepredict.errors import ConvergenceError

    try:
        fit = fit_kd(test, load_n=args.load, model=args.model, sarkar=sarkar, ci=args.ci, n_boot=args.n_boot,
                     seed=args.seed, velocity_mm_s=args.velocity, velocity_tolerance=_tolerance(args, {}), **geom)
    except np.linalg.LinAlgError as exc:
        raise ConvergenceError(f"the least-squares fit of kD did not converge ({exc})") from None
    import dataclasses

    # what this command writes and prints (--out, JSON, text) names its flags, as the user typed them
    fit = dataclasses.replace(fit, calibration=dataclasses.replace(
        fit.calibration, warnings=[flag_warning(w, args) for w in fit.calibration.warnings]))
    cal = fit.calibration
    cal.extra.update(tested)
    from lifepredict.files import staged_files

    # --out and --plot as a set: both to temporary files, then both moved in place
    with staged_files({"--out": args.out, "--plot": args.plot}) as tmp:
        if args.out:
            cal.save(tmp["--out"])
        if args.plot:
            plot_fit(fit, tmp["--plot"])
    payload = cal.to_dict()
    if args.out:
        payload["out"] = args.out
    if args.plot:
        payload["plot"] = args.plot
    emit(args, payload, _text(fit, args))
    return 0


def _tolerance(args, opts: dict) -> float:
    from lifepredict.calibration.window import DEFAULT_VELOCITY_TOLERANCE

    if args.velocity_tolerance is not None:
        return args.velocity_tolerance
    return float(opts.get("velocity_tolerance", DEFAULT_VELOCITY_TOLERANCE))


def _campaign_tests(args) -> tuple[list, dict, str]:
    """(CampaignTest list, options, source) of a campaign TOML, or of several files with this
    command's flags for every one of them."""
    from lifepredict.calibration.campaign import CampaignTest, read_campaign

    if len(args.file) == 1:
        tests, opts = read_campaign(args.file[0])
        return tests, opts, opts.get("source", str(args.file[0]))
    if any(str(f).lower().endswith(".toml") for f in args.file):
        raise InputError("give one campaign TOML, or several data files, not both")
    tested = _tested_materials(args)
    common = dict(load_n=args.load, velocity_mm_s=args.velocity, pin_radius_mm=args.radius,
                  flat_area_mm2=args.flat_pin_area, pin_material=tested["pin_material"],
                  disc_material=tested["disc_material"], environment=tested["environment"], trim=args.trim_run_in,
                  format=args.format)
    from pathlib import Path

    return [CampaignTest(file=str(f), label=Path(f).name, **common) for f in args.file], {}, ", ".join(args.file)


def _campaign_handler(args) -> int:
    """Several tests: per-test fits, pooled kD, the dependence test, the united window."""
    from lifepredict.calibration.campaign import DEFAULT_ALPHA, run_campaign
    from lifepredict.files import atomic_write, check_output_file

    if args.plot:
        raise InputError("--plot draws one test; fit each file on its own for its plot")
    if args.out:
        check_output_file(args.out, "--out")
    tests, opts, source = _campaign_tests(args)
    alpha = args.alpha if args.alpha is not None else float(opts.get("alpha", DEFAULT_ALPHA))
    camp = run_campaign(tests, velocity_tolerance=_tolerance(args, opts), alpha=alpha, source=source,
                        notes=opts.get("notes", ()), campaign=" ".join(map(str, args.file)),
                        model=args.model, sarkar=parse_sarkar(args.sarkar), ci=args.ci, n_boot=args.n_boot,
                        seed=args.seed)
    cal = camp.calibration
    if args.out:
        atomic_write(args.out, cal.save)
    payload = cal.to_dict()
    if args.out:
        payload["out"] = args.out
    emit(args, payload, _campaign_text(camp, args))
    return 0


def _campaign_text(camp, args) -> str:
    cal = camp.calibration
    lines = [f"campaign of {len(camp.fits)} tests ({cal.source})"]
    for t in cal.extra["tests"]:
        lines.append(f"  {t['label']}: {t['load_n']:g} N, {t['velocity_mm_s']:.4g} mm/s, p {t['test_pressure_mpa']:.4g} MPa: "
                     f"kD = {t['kd']:.4g} [{t['kd_ci95'][0]:.4g}, {t['kd_ci95'][1]:.4g}]")
    lines.append(f"pooled kD = {cal.kd:.4g} mm^3/(N mm)   95 % CI [{cal.kd_ci95[0]:.4g}, {cal.kd_ci95[1]:.4g}]")
    dep = cal.extra["dependence_test"]
    if dep["p_value"] is None:
        lines.append(f"kD(p, v): {dep.get('note', 'not tested')}")
    else:
        lines.append(f"kD(p, v) = k0 (p/p0)^a (v/v0)^b vs constant: likelihood ratio {dep['statistic']:.4g} on "
                     f"{dep['df']} df, p = {dep['p_value']:.3g}: law {cal.extra['law']}")
    (plo, phi), (vlo, vhi) = cal.window.pressure_mpa, cal.window.velocity_mm_s
    lines.append(f"tested window: pressure {plo:.4g}..{phi:.4g} MPa, velocity {vlo:.4g}..{vhi:.4g} mm/s"
                 + (f" ({len(cal.window.boxes)} test boxes)" if cal.window.boxes else "")
                 + f", velocity tolerance x/ {cal.extra['velocity_tolerance']:g}")
    lines += [f"warning: {w}" for w in cal.warnings]
    if args.out:
        lines.append(f"calibration written to {args.out}")
    return "\n".join(lines)


def _read(path, fmt, read_test):
    """The reader, with the numpy warnings of its slope checks held back: the scale check
    below names what is wrong with such data in one line instead."""
    import warnings

    import numpy as np

    import os
    import sys

    # LAPACK's own complaint about such values (xerbla) is printed by Fortran on file
    # descriptor 1, past Python: nothing may reach --json stdout while the file is read
    sys.stdout.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            try:
                return read_test(path, fmt)
            except np.linalg.LinAlgError:
                raise InputError(f"{path}: the wear curve cannot be analysed (least squares failed on its values): "
                                 "check the units and the scale of the distance and wear columns") from None
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


def _check_data_scale(test, path) -> None:
    """The data's scale and the file's load in the shared validity ranges (lifepredict.schema)."""
    from lifepredict.schema import CASE_RANGES, check_number, check_wear_data

    check_wear_data(test.distance_mm, test.wear_mm, str(path))
    if test.load_n is not None:
        check_number(f"{path}: load_n", test.load_n, CASE_RANGES["load_n"])


def _text(fit, args) -> str:
    cal = fit.calibration
    g = fit.geometry
    geo = (f"flat pin, A = {g.area_mm2:g} mm^2" if g.kind == "flat"
           else f"spherical pin, R = {g.radius_mm:g} mm, Ec = {g.ec_mpa:.6g} MPa")
    (plo, phi), (vlo, vhi) = cal.window.pressure_mpa, cal.window.velocity_mm_s
    lines = [
        f"kD = {cal.kd:.4g} mm^3/(N mm)   95 % CI [{cal.kd_ci95[0]:.4g}, {cal.kd_ci95[1]:.4g}]  ({cal.ci_method})",
        f"model {cal.model}, {geo}, load {cal.load_n:g} N, {cal.n_points} points",
        f"rmse {cal.rmse_mm * 1e3:.4g} um, R^2 {fit.r2:.4f}",
        f"tested window: pressure {plo:.4g}..{phi:.4g} MPa, velocity {vlo:.4g}..{vhi:.4g} mm/s",
    ]
    if cal.sarkar:
        s = cal.sarkar
        lines.append(f"friction mu(s) = {s['a']:.4g} exp(-s/{s['c_m']:.4g} m) + {s['b']:.4g}")
    for w in cal.warnings:
        lines.append(f"warning: {w}")
    if args.out:
        lines.append(f"calibration written to {args.out}")
    if args.plot:
        lines.append(f"plot written to {args.plot}")
    return "\n".join(lines)


#: Plot file types matplotlib's Agg canvas writes.
PLOT_SUFFIXES = ("png", "pdf", "svg", "svgz", "eps", "ps", "jpg", "jpeg", "tif", "tiff", "webp")


def plot_fit(fit, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cal = fit.calibration
    s_m = fit.distance_mm / 1e3
    fig, (ax, axr) = plt.subplots(2, 1, figsize=(7, 6), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    ax.plot(s_m, fit.wear_mm * 1e3, ".", ms=2, color="0.5", label="measured")
    ax.plot(s_m, fit.fitted_mm * 1e3, "-", color="C0",
            label=f"GIWM {cal.model}, kD = {cal.kd:.3g} [{cal.kd_ci95[0]:.3g}, {cal.kd_ci95[1]:.3g}]")
    for k, style in ((cal.kd_ci95[0], ":"), (cal.kd_ci95[1], ":")):
        ax.plot(s_m, fit.predict(fit.load_n, fit.distance_mm, kd=k) * 1e3, style, color="C0", lw=1)
    ax.set_ylabel("linear wear [um]")
    ax.set_title(f"{cal.source or 'test'}: {cal.load_n:g} N", fontsize=9)
    ax.legend(fontsize=8)
    axr.plot(s_m, (fit.wear_mm - fit.fitted_mm) * 1e3, ".", ms=2, color="C3")
    axr.axhline(0, color="k", lw=0.5)
    axr.set_xlabel("sliding distance [m]")
    axr.set_ylabel("residual [um]")
    fig.tight_layout()
    from lifepredict.report.plots import save_figure

    save_figure(fig, path, "--plot")
