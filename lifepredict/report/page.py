"""Lifetime report: report.json, report.html (plots embedded as base64 PNG), CSV tables.

``REPORT_KEYS`` is the stable top-level JSON key set (the issue's contract plus additions).
``si3n4_calibration`` derives the shipped Si3N4 calibration (theory §3.4) and
``run_demo_report`` runs the shipped planetary example end to end.
"""
from __future__ import annotations

import base64
import csv
import html
import io
import json
import math
from importlib import resources
from pathlib import Path

import numpy as np

from lifepredict.errors import InputError, OutOfWindowError
from lifepredict.gears.geometry import GearScene, load_scene
from lifepredict.gears.life import LifeResult, predict_life
from lifepredict.calibration.window import OperatingWindow, WearCalibration

REPORT_KEYS = frozenset({"life_cycles", "life_hours", "life_days", "limiting", "method", "window", "warnings",
                         "forced", "refused", "kd_quantiles", "scene", "stages", "calibration", "criterion",
                         "assumptions", "files", "cycles_unit", "velocity_window_sensitivity"})

#: theory §3.4: Si3N4 pin (RP = 0.794 mm) on Si3N4 disc, 400 mm/s, 500 m, 200/400/800 mN,
#: kD = 13.5e-9 fitted on 200 mN, measured sum of linear wear +- 1 um.
SI3N4_TESTS = {"radius_mm": 0.794, "loads_n": (0.2, 0.4, 0.8), "distance_mm": 500e3, "velocity_mm_s": 400.0,
               "kd": 13.5e-9, "measurement_mm": 1e-3}
#: Velocity window: only 400 mm/s was tested. We assume kD holds within a factor 2 of the
#: tested speed (flash temperature rises ~sqrt(v) for these Peclet numbers, so a factor 2
#: changes it by ~40 %); the report shows how the share of points inside depends on this.
SI3N4_VELOCITY_FACTOR = 2.0


def si3n4_calibration() -> WearCalibration:
    """Si3N4 calibration of theory §3.4 with its pressure window from the GIWM of the tests.

    Pressure window: from the final GIWM mean pressure at 200 mN after 500 m (lowest
    pressure the tests saw) up to the initial Hertz p_max at 800 mN (highest).
    kD interval: the +- 1 um measurement on the 200 mN wear depth hw, through the GIWM
    sensitivity (hw ~ sqrt(kD) once wear dominates: d kD/kD = 2 d hw/hw).
    """
    from lifepredict.physics.giwm import pin_wear
    from lifepredict.physics.hertz import sphere_on_flat
    from lifepredict.physics.materials import effective_modulus_mpa, get_material

    t = SI3N4_TESTS
    m = get_material("si3n4")
    ec = effective_modulus_mpa(m, m)
    p_hi = sphere_on_flat(max(t["loads_n"]), t["radius_mm"], ec).p_max_mpa
    curve = pin_wear(min(t["loads_n"]), t["radius_mm"], ec, t["kd"], t["distance_mm"], step_mm=t["distance_mm"])
    fin = curve.final()
    p_lo = fin["mean_pressure_mpa"]
    rel = 2.0 * t["measurement_mm"] / fin["wear_depth_mm"]
    v = t["velocity_mm_s"]
    window = OperatingWindow((p_lo, p_hi), (v / SI3N4_VELOCITY_FACTOR, v * SI3N4_VELOCITY_FACTOR))
    return WearCalibration(
        kd=t["kd"], kd_ci95=(t["kd"] * (1 - rel), t["kd"] * (1 + rel)), window=window, model="archard",
        n_points=3, ci_method="+-1 um measurement on hw(200 mN, 500 m) via hw ~ sqrt(kD)", load_n=0.2,
        source="theory §3.4 (Herz et al. 2004): Si3N4 pin-on-disc, 400 mm/s, 500 m, 200/400/800 mN",
        warnings=["kD fitted on 200 mN; overestimates the 800 mN wear (theory §3.4): model-form scatter "
                  "is larger than this interval", f"velocity window assumed: tested 400 mm/s x/ "
                  f"{SI3N4_VELOCITY_FACTOR:g}"],
        extra={"derivation": {"pressure_low": "GIWM mean pressure, 200 mN, 500 m", "pressure_low_mpa": p_lo,
                              "pressure_high": "Hertz p_max, 800 mN, unworn", "pressure_high_mpa": p_hi,
                              "wear_depth_200mN_500m_mm": fin["wear_depth_mm"]}})


def shipped_calibration_path() -> Path:
    return Path(str(resources.files("lifepredict").joinpath("data/si3n4_calibration.json")))


def shipped_scene_path() -> Path:
    return Path(str(resources.files("lifepredict").joinpath("data/planetary_si3n4.toml")))


def parse_window(text: str) -> OperatingWindow:
    """'P_LO:P_HI,V_LO:V_HI' in MPa and mm/s."""
    try:
        p, v = str(text).split(",")
        plo, phi = (float(x) for x in p.split(":"))
        vlo, vhi = (float(x) for x in v.split(":"))
    except ValueError:
        raise InputError(f"--window must look like P_LO:P_HI,V_LO:V_HI (MPa, mm/s), got {text!r}") from None
    return OperatingWindow((plo, phi), (vlo, vhi))


# ------------------------------------------------------------------ payload
def _stage_summary(sr) -> dict:
    st, g, h = sr.stage, sr.stage.geometry, sr.history
    return {"name": st.name, "gear1": st.gear1.name, "gear2": st.gear2.name, "internal": g.internal,
            "contact_ratio": g.contact_ratio, "center_distance_mm": g.center_distance_mm,
            "operating_pressure_angle_deg": math.degrees(g.operating_pressure_angle_rad),
            "base_pitch_mm": g.base_pitch_mm, "load_n_per_mm": st.load_n_mm, "ec_mpa": st.ec_mpa,
            "meshes_per_input_rev": [st.meshes_per_input_rev1, st.meshes_per_input_rev2],
            "p_max_initial_mpa": float(h.first.p_max_mpa.max()), "p_max_final_mpa": float(h.last.p_max_mpa.max()),
            "sliding_max_mm_s": float(np.abs(h.first.sliding_mm_s).max()),
            "life_cycles_p50_at_kd": h.life_revolutions, "cycle_jumps": len(h.revolutions) - 1,
            "rejected_jumps": h.n_rejected,
            "max_wear_mm": {st.flank1: float(h.h1[-1].max()), st.flank2: float(h.h2[-1].max())}}


def velocity_window_sensitivity(res: LifeResult, factors=(1.0, 1.5, 2.0, 4.0, 10.0)) -> dict:
    """Share of operating points inside when the velocity window is v_c x/ factor.

    v_c = sqrt(v_lo v_hi) is the window's geometric centre (400 mm/s for the Si3N4 tests,
    the only speed tested); the pressure window is kept. Shows what the assumed velocity
    window does to the verdict.
    """
    w = res.calibration.window
    vc = math.sqrt(w.velocity_mm_s[0] * w.velocity_mm_s[1])
    pts = res.window["points"]
    p = np.array([q["pressure_mpa"] for q in pts])
    v = np.array([q["velocity_mm_s"] for q in pts])
    lp = res.window["limiting_point"]
    out = {}
    for f in factors:
        ww = OperatingWindow(w.pressure_mpa, (vc / f, vc * f))
        out[f"{f:g}"] = {"velocity_mm_s": [vc / f, vc * f], "share_inside": float(np.mean(ww.contains(p, v))),
                         "limiting_point_inside": bool(np.all(ww.contains(lp["pressure_mpa"], lp["velocity_mm_s"])))}
    return {"centre_mm_s": vc, "by_factor": out}


def build_payload(res: LifeResult, method_contact: str = "hertz", fe_check: dict | None = None) -> dict:
    sc = res.scene
    lives = res.life_revolutions
    hours = res.life_hours
    days = None if sc.hours_per_day is None else {k: v / sc.hours_per_day for k, v in hours.items()}
    method = {"criterion": res.criterion["method"], "contact": method_contact, "wear": "giwm",
              "extrapolation": "giwm"}
    win = {k: v for k, v in res.window.items() if k != "points"}
    cal = res.calibration
    return {
        "life_cycles": lives, "life_hours": hours, "life_days": days,
        "cycles_unit": "input shaft revolutions (sun for a planetary stage, pinion for a pair)",
        "limiting": res.limiting, "method": method, "window": win, "warnings": list(res.warnings),
        "forced": res.forced, "refused": False, "kd_quantiles": res.kd_quantiles,
        "scene": {"kind": sc.kind, "source": sc.source, "module_mm": sc.module_mm,
                  "pressure_angle_deg": sc.pressure_angle_deg, "face_width_mm": sc.face_width_mm,
                  "input_torque_n_mm": sc.input_torque_n_mm, "input_speed_rpm": sc.input_speed_rpm,
                  "allowable_wear_mm": sc.allowable_wear_mm, "planets": sc.planets,
                  "teeth": {k: g.teeth for k, g in sc.gears.items()},
                  "profile_shift": {k: g.profile_shift for k, g in sc.gears.items()}},
        "stages": [_stage_summary(sr) for sr in res.stages],
        "calibration": {"kd": cal.kd, "kd_ci95": list(cal.kd_ci95), "window": cal.window.to_dict(),
                        "source": cal.source, "fe_check": fe_check},
        "criterion": res.criterion, "assumptions": list(sc.assumptions), "files": [],
        "velocity_window_sensitivity": velocity_window_sensitivity(res),
    }


# ------------------------------------------------------------------ plots
def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    import matplotlib.pyplot as plt

    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def make_plots(res: LifeResult) -> dict[str, str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    mark = " (EXTRAPOLATED)" if res.forced else ""
    sc, kd = res.scene, res.calibration.kd
    out = {}
    # 1 wear depth vs cycles with band and limit
    fig, ax = plt.subplots(figsize=(6.4, 4))
    for sr in res.stages:
        h = sr.history
        n = h.revolutions
        ax.plot(n, h.max_wear_mm * 1e3, label=f"{sr.stage.name} P50")
        lo = np.interp(n * res.kd_quantiles["p10"] / kd, n, h.max_wear_mm) * 1e3
        hi = np.interp(n * res.kd_quantiles["p90"] / kd, n, h.max_wear_mm, right=np.nan) * 1e3
        ax.fill_between(n, lo, hi, alpha=0.25, label=f"{sr.stage.name} P10-P90")
    ax.axhline(sc.allowable_wear_mm * 1e3, color="k", ls="--", label="allowable")
    ax.set_xlabel("input revolutions")
    ax.set_ylabel("max flank wear [um]")
    ax.set_title("Wear depth vs cycles" + mark)
    ax.legend(fontsize=7)
    out["wear_vs_cycles"] = _png(fig)
    # 2 wear profiles along each flank
    flanks = [(sr, 1) for sr in res.stages] + [(sr, 2) for sr in res.stages]
    fig, axes = plt.subplots(1, len(flanks), figsize=(3.2 * len(flanks), 3.4), squeeze=False)
    for ax, (sr, f) in zip(axes[0], flanks):
        h = sr.history
        grid = h.grids[f - 1]
        hh = h.h1 if f == 1 else h.h2
        for idx in np.unique(np.linspace(0, len(hh) - 1, 5).astype(int)):
            ax.plot(grid.radius_mm, hh[idx] * 1e3, label=f"N = {h.revolutions[idx]:.3g}")
        ax.set_title(sr.stage.flank1 if f == 1 else sr.stage.flank2, fontsize=9)
        ax.set_xlabel("radius on gear [mm]")
    axes[0][0].set_ylabel("wear depth [um]")
    axes[0][0].legend(fontsize=6)
    fig.suptitle("Wear profile along each flank" + mark)
    out["wear_profiles"] = _png(fig)
    # 3 pressure and sliding velocity along the path of contact
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.6))
    for sr in res.stages:
        h = sr.history
        a1.plot(h.first.xi_mm, h.first.p_max_mpa, label=f"{sr.stage.name} initial")
        a1.plot(h.last.xi_mm, h.last.p_max_mpa, ls=":", label=f"{sr.stage.name} worn")
        a2.plot(h.first.xi_mm, h.first.sliding_mm_s, label=sr.stage.name)
    a1.set_xlabel("position on line of action from T1 [mm]")
    a1.set_ylabel("p_max [MPa]")
    a1.legend(fontsize=7)
    a2.axhline(0, color="k", lw=0.5)
    a2.set_xlabel("position on line of action from T1 [mm]")
    a2.set_ylabel("sliding velocity v1 - v2 [mm/s]")
    a2.legend(fontsize=7)
    fig.suptitle("Along the path of contact")
    out["path_of_contact"] = _png(fig)
    # 4 p-v window map
    fig, ax = plt.subplots(figsize=(6, 4))
    w = res.calibration.window
    ax.add_patch(plt.Rectangle((w.velocity_mm_s[0], w.pressure_mpa[0]), w.velocity_mm_s[1] - w.velocity_mm_s[0],
                               w.pressure_mpa[1] - w.pressure_mpa[0], fill=False, ec="g", lw=2,
                               label="calibration window"))
    pts = res.window["points"]
    v = np.array([p["velocity_mm_s"] for p in pts])
    p = np.array([p["pressure_mpa"] for p in pts])
    ins = np.array([q["inside"] for q in pts], dtype=bool)
    ax.scatter(np.maximum(v[ins], 1e-3), p[ins], s=6, c="b", label="inside")
    ax.scatter(np.maximum(v[~ins], 1e-3), p[~ins], s=6, c="r", label="outside")
    lp = res.window["limiting_point"]
    ax.scatter(np.maximum(lp["velocity_mm_s"], 1e-3), lp["pressure_mpa"], s=80, marker="*", c="k",
               label="limiting point")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("sliding velocity [mm/s]")
    ax.set_ylabel("contact pressure p_max [MPa]")
    ax.set_title("p-v window map" + mark)
    ax.legend(fontsize=7)
    out["pv_window"] = _png(fig)
    # 5 Pi_e / Pi_s map
    from lifepredict.physics.criterion import REFERENCE_POINTS

    fig, ax = plt.subplots(figsize=(6, 4))
    s = np.logspace(-5, 0, 50)
    ax.plot(s, math.sqrt(math.pi) / 2 * s, "k-", label="Pi_e = sqrt(pi)/2 Pi_s (eq. 3.15b)")
    ax.axvline(res.criterion["threshold"], color="gray", ls="--", label="GIWM/FE threshold")
    for label, ps, verdict in REFERENCE_POINTS:
        ax.scatter([ps], [math.sqrt(math.pi) / 2 * ps], marker="o", label=label)
    ax.scatter([res.criterion["pi_s"]], [res.criterion["pi_e"]], marker="*", s=150, c="r", label="this gear")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("Pi_s")
    ax.set_ylabel("Pi_e")
    ax.set_title("When is FE needed (Pi_e / Pi_s)")
    ax.legend(fontsize=7)
    out["pi_map"] = _png(fig)
    return out


# ------------------------------------------------------------------ files
def _write_csvs(res: LifeResult, out: Path) -> list[str]:
    files = []

    def write(name, header, rows):
        with open(out / name, "w", newline="", encoding="utf-8") as fh:
            wr = csv.writer(fh)
            wr.writerow(header)
            wr.writerows(rows)
        files.append(name)

    rows = []
    for sr in res.stages:
        mp = sr.history.first
        for j in range(len(mp.xi_mm)):
            rows.append([sr.stage.name, mp.xi_mm[j], mp.rho1_mm[j], mp.rho2_mm[j], mp.load_n_mm[j], mp.b_mm[j],
                         mp.p_max_mpa[j], sr.history.last.p_max_mpa[j], mp.sliding_mm_s[j]])
    write("path_of_contact.csv", ["stage", "xi_mm", "rho1_mm", "rho2_mm", "load_n_per_mm", "half_width_mm",
                                  "p_max_initial_mpa", "p_max_worn_mpa", "sliding_mm_s"], rows)
    rows = [[sr.stage.name, n, hm, res.forced] for sr in res.stages
            for n, hm in zip(sr.history.revolutions, sr.history.max_wear_mm)]
    write("wear_vs_cycles.csv", ["stage", "input_revolutions", "max_wear_mm", "extrapolated"], rows)
    rows = []
    for sr in res.stages:
        h = sr.history
        for f, hh, name in ((0, h.h1, sr.stage.flank1), (1, h.h2, sr.stage.flank2)):
            for i in range(len(h.grids[f].s_mm)):
                rows.append([name, h.grids[f].radius_mm[i], hh[-1, i]])
    write("wear_profiles.csv", ["flank", "radius_mm", "wear_at_life_mm"], rows)
    rows = [[p["stage"], p["state"], p["xi_mm"], p["pressure_mpa"], p["velocity_mm_s"], p["inside"]]
            for p in res.window["points"]]
    write("operating_points.csv", ["stage", "state", "xi_mm", "pressure_mpa", "velocity_mm_s", "inside"], rows)
    lv = res.life_revolutions
    write("life.csv", ["quantile", "cycles", "hours", "extrapolated"],
          [[q, lv[q], res.life_hours[q], res.forced] for q in ("p10", "p50", "p90")])
    return files


def _html(payload: dict, plots: dict[str, str]) -> str:
    e = html.escape
    lc, lh = payload["life_cycles"], payload["life_hours"]
    banner = ("<p style='background:#fdd;padding:8px'><b>EXTRAPOLATED</b>: the limiting point lies outside the "
              "calibration window; life figures forced.</p>" if payload["forced"] else "")
    rows = "".join(f"<tr><td>{q.upper()}</td><td>{lc[q]:.4g}</td><td>{lh[q]:.4g}</td></tr>"
                   for q in ("p10", "p50", "p90"))
    lim = payload["limiting"]
    warn = "".join(f"<li>{e(w)}</li>" for w in payload["warnings"]) or "<li>none</li>"
    assum = "".join(f"<li>{e(a)}</li>" for a in payload["assumptions"])
    imgs = "".join(f"<h3>{e(k.replace('_', ' '))}</h3><img alt='{e(k)}' src='data:image/png;base64,{v}'/>"
                   for k, v in plots.items())
    win = payload["window"]
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>lifepredict gear life report</title>"
            f"</head><body><h1>Gear life report</h1>{banner}"
            f"<p>Scene: {e(str(payload['scene']['source']))} ({e(payload['scene']['kind'])})</p>"
            f"<table border='1'><tr><th>quantile</th><th>cycles ({e(payload['cycles_unit'])})</th>"
            f"<th>hours</th></tr>{rows}</table>"
            f"<p>Limiting: {e(lim['gear'])}, {e(lim['flank'])}, radius {lim['flank_position_mm']:.4g} mm "
            f"({e(lim['position'])})</p>"
            f"<p>Window: {100 * win['share_inside']:.1f} % of flank operating points inside; limiting point "
            f"inside: {win['limiting_point_inside']}</p>"
            f"<p>Method: {e(json.dumps(payload['method']))}</p>"
            f"<p>Velocity window sensitivity (share inside, window v_c x/ factor): "
            f"{e(json.dumps(payload['velocity_window_sensitivity']))}</p>"
            f"<h2>Warnings</h2><ul>{warn}</ul><h2>Assumptions</h2><ul>{assum}</ul><h2>Plots</h2>{imgs}"
            f"</body></html>")


def write_report(res: LifeResult, out_dir, method_contact: str = "hertz", fe_check: dict | None = None) -> dict:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    payload = build_payload(res, method_contact, fe_check)
    files = _write_csvs(res, out)
    plots = make_plots(res)
    (out / "report.html").write_text(_html(payload, plots), encoding="utf-8")
    payload["files"] = files + ["report.html", "report.json"]
    from lifepredict.files import to_jsonable

    (out / "report.json").write_text(json.dumps(to_jsonable(payload), indent=2, allow_nan=False), encoding="utf-8")
    return payload


def write_refusal(out_dir, scene: GearScene, calibration: WearCalibration, message: str) -> dict:
    """report.json without a life figure when the limiting point is outside the window."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    payload = {k: None for k in REPORT_KEYS}
    payload.update({"refused": True, "forced": False, "warnings": [f"REFUSED: {message}"],
                    "scene": {"kind": scene.kind, "source": scene.source},
                    "calibration": {"kd": calibration.kd, "window": calibration.window.to_dict()},
                    "assumptions": list(scene.assumptions), "files": ["report.json"]})
    (out / "report.json").write_text(json.dumps(payload, indent=2), encoding="utf-8")
    return payload


def fe_pitch_check(res: LifeResult) -> dict:
    """FE plane-strain contact at the pitch point of every mesh against Hertz."""
    from lifepredict.gears.fe import EquivalentCylinders, fe_contact_at_mesh

    out = {}
    for sr in res.stages:
        st, g = sr.stage, sr.stage.geometry
        xp = g.xi_pitch_mm
        r2 = float(g.rho2_mm(xp))
        pair = EquivalentCylinders(xp, -r2 if g.internal else r2, st.load_n_mm, st.gear1.material,
                                   st.gear2.material)
        fe = fe_contact_at_mesh(pair)
        out[st.name] = {"p_max_fe_mpa": fe.p_max_fe_mpa, "p_max_hertz_mpa": fe.p_max_hertz_mpa,
                        "relative_difference": fe.p_max_fe_mpa / fe.p_max_hertz_mpa - 1.0}
    return out


def run_report(scene_path, calibration: WearCalibration, out_dir, force: bool = False, fe: bool = False,
               progress=None) -> dict:
    """Scene file + calibration -> report files in ``out_dir``; returns the JSON payload.

    Raises ``OutOfWindowError`` (after writing a refusal report.json) when the limiting
    point is outside the window and ``force`` is not set.
    """
    scene = load_scene(scene_path)
    try:
        res = predict_life(scene, calibration, force=force, progress=progress)
    except OutOfWindowError as exc:
        write_refusal(out_dir, scene, calibration, str(exc))
        raise
    fe_check = None
    contact = "hertz"
    if fe or res.criterion["method"] == "fe":
        fe_check = fe_pitch_check(res)
        contact = "fe"
    return write_report(res, out_dir, contact, fe_check)


def run_demo_report(out_dir) -> dict:
    """The shipped Si3N4 planetary example with the shipped Si3N4 calibration, end to end."""
    cal = WearCalibration.load(shipped_calibration_path())
    try:
        return run_report(shipped_scene_path(), cal, out_dir)
    except OutOfWindowError as exc:
        # Only 400 mm/s was tested: with the assumed x/2 velocity window the limiting point
        # (lowest point of single tooth contact on the sun, ~140 mm/s) is outside, so the
        # plain run refuses. The demo shows that verdict and then the forced, marked report;
        # velocity_window_sensitivity in the JSON shows which window would include it.
        payload = run_report(shipped_scene_path(), cal, out_dir, force=True)
        payload["warnings"].insert(0, f"demo: the unforced run refused a life figure ({exc}); shown forced")
        path = Path(out_dir) / "report.json"
        saved = json.loads(path.read_text(encoding="utf-8"))
        saved["warnings"] = payload["warnings"]
        path.write_text(json.dumps(saved, indent=2), encoding="utf-8")
        return payload
