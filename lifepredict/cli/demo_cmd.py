"""``lifepredict demo``: the built-in example, end to end, with plots.

1. The lifetime report of the shipped micro planetary stage in Si3N4 with the Si3N4
   calibration of theory §3.4 (``lifepredict.report.page.run_demo_report``): report.html/json, CSVs.
2. The GIWM pin wear of the silicon nitride pin-on-disc case the calibration comes from
   (Herz et al. 2004; theory §3.4) and the GIWM-or-FE decision for it (``run_giwm_demo``).
The JSON has the report's keys at the top level (life_cycles, life_hours, limiting, method,
window, warnings, ...) and the pin-on-disc part under ``giwm``.
"""
from __future__ import annotations

import argparse
from pathlib import Path

from lifepredict.errors import InputError
from lifepredict.cli.common import REPORT_FILES, add_json_flag, emit, guarded, progress

#: The silicon nitride case of theory §3.4: pin diameter 1.588 mm, Si3N4 on Si3N4, 500 m.
SI3N4_CASE = dict(radius_mm=0.794, material="si3n4", loads_n=(0.2, 0.4, 0.8), kd=13.5e-9,
                  kd_sarkar=10.2e-9, distance_mm=500e3, step_mm=1.0)


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "demo", help="run the built-in example: micro planetary gear lifetime report + Si3N4 GIWM curves",
        description="Lifetime report of the shipped micro planetary stage in Si3N4 (lifepredict/data/"
                    "planetary_si3n4.toml) with the Si3N4 calibration of theory §3.4, then the GIWM pin wear of the silicon nitride pin-on-disc case (RP = 0.794 mm, Si3N4/Si3N4, "
                    "200/400/800 mN, kD = 13.5e-9 mm^3/(N mm), 500 m; dashed: Sarkar's friction law with "
                    "kD = 10.2e-9 and Table 3.1), the decision GIWM or FE, and a PNG plot.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--out", default="lifepredict-demo", metavar="DIR", help="output directory")
    add_json_flag(p)
    p.set_defaults(func=guarded(handler))


def run_giwm_demo(out_dir) -> dict:
    """Compute the Si3N4 GIWM curves, the decision, and write a PNG + CSV into ``out_dir``."""
    from lifepredict.physics.criterion import decide
    from lifepredict.physics.giwm import SARKAR_SI3N4, pin_wear
    from lifepredict.physics.materials import effective_modulus_mpa, get_material
    from lifepredict.report.plots import plot_giwm_curves

    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create output directory {out}: {exc.strerror or exc}") from None
    c = SI3N4_CASE
    si = get_material(c["material"])
    ec = effective_modulus_mpa(si, si)
    labelled, rows, decisions = [], [], []
    for load in c["loads_n"]:
        progress(f"demo: GIWM pin, {load * 1e3:g} mN, {c['distance_mm'] / 1e3:g} m")
        plain = pin_wear(load, c["radius_mm"], ec, c["kd"], c["distance_mm"], c["step_mm"])
        sark = pin_wear(load, c["radius_mm"], ec, c["kd_sarkar"], c["distance_mm"], c["step_mm"],
                        sarkar=SARKAR_SI3N4[load])
        labelled += [(f"{load * 1e3:g} mN, kD = {c['kd']:.3g}", plain),
                     (f"{load * 1e3:g} mN, Sarkar kD = {c['kd_sarkar']:.3g}", sark)]
        d = decide(load, c["radius_mm"], ec, c["kd"], c["distance_mm"])
        decisions.append(dict(load_n=load, **d.to_dict()))
        rows.append(dict(load_n=load, final=plain.final(), final_sarkar=sark.final()))
    # The decision at the dissertation's point B (200 mN after 8.6 mm), the early, most elastic stage.
    point_b = decide(0.2, c["radius_mm"], ec, c["kd"], 8.6).to_dict()
    plot_path = out / "giwm_si3n4.png"
    plot_giwm_curves(labelled, plot_path, title="GIWM pin wear, Si3N4 on Si3N4, RP = 0.794 mm")
    csv_path = out / "giwm_si3n4.csv"
    _write_csv(labelled, csv_path, every=1000)
    progress(f"demo: wrote {plot_path.name} and {csv_path.name}")
    return dict(case=dict(c, ec_mpa=ec), curves=rows, decisions=decisions, point_b=point_b,
                plot=str(plot_path), csv=str(csv_path))


def _write_csv(labelled, path, every):
    import pandas as pd

    frames = []
    for label, curve in labelled:
        df = curve.thinned(every).to_frame()
        df.insert(0, "curve", label)
        frames.append(df)
    try:
        pd.concat(frames).to_csv(path, index=False)
    except OSError as exc:
        raise InputError(f"cannot write {path}: {exc.strerror or exc}") from None


def handler(args) -> int:
    from lifepredict.cli.common import flag_message
    from lifepredict.report.page import run_demo_report

    from lifepredict.files import staged_output

    # --out checked and locked before any work; the report and the GIWM files appear as one set
    with staged_output(args.out, "--out", owned=REPORT_FILES + ("giwm_si3n4.png", "giwm_si3n4.csv")) as stage:
        for name in REPORT_FILES:
            if (Path(args.out) / name).is_dir():
                raise InputError(f"--out {args.out}: {name} is a folder; the demo writes a file there")
        progress("demo: lifetime report of the shipped Si3N4 micro planetary stage")
        report = run_demo_report(stage, describe=flag_message)
        result = run_giwm_demo(stage)
    result.update(plot=str(Path(args.out) / "giwm_si3n4.png"), csv=str(Path(args.out) / "giwm_si3n4.csv"))
    lc, lh, lim = report["life_cycles"], report["life_hours"], report["limiting"]
    lines = ["Micro planetary stage, Si3N4 (lifepredict/data/planetary_si3n4.toml):"]
    if lc and lc.get("p50") is not None:
        lines.append(f"  life P10/P50/P90 = {lc['p10']:.3g} / {lc['p50']:.3g} / {lc['p90']:.3g} "
                     f"{report.get('cycles_unit', 'cycles')}; {lh['p10']:.3g} / {lh['p50']:.3g} / {lh['p90']:.3g} h")
        lines.append(f"  limited by {lim.get('gear')} at flank radius {lim.get('flank_position_mm'):.4g} mm ({lim.get('position', '')})")
    for w in report["warnings"][:4]:
        lines.append(f"  ! {w}")
    lines.append(f"  report: {Path(args.out) / 'report.html'}")
    lines.append("")
    lines.append("GIWM pin wear, Si3N4 on Si3N4 (RP 0.794 mm), 500 m:")
    for row, dec in zip(result["curves"], result["decisions"]):
        lines.append(f"  {row['load_n'] * 1e3:5g} mN: hw = {row['final']['wear_depth_mm'] * 1e3:7.3f} um "
                     f"(Sarkar: {row['final_sarkar']['wear_depth_mm'] * 1e3:7.3f} um), "
                     f"a = {row['final']['contact_radius_mm'] * 1e3:6.1f} um; decision {dec['method'].upper()} "
                     f"(Pi_s = {dec['pi_s']:.3g})")
    b = result["point_b"]
    lines.append(f"  point B (200 mN, 8.6 mm): {b['method'].upper()}, Pi_s = {b['pi_s']:.4g}, Pi_e = {b['pi_e']:.4g}")
    lines.append(f"  plot: {result['plot']}\n  data: {result['csv']}")
    emit(args, dict(report, giwm=result), "\n".join(lines))
    return 0
