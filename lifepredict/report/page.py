"""Lifetime report: report.json, report.html (html.py; figures from plots.py), CSV tables.

``REPORT_KEYS`` is the stable top-level JSON key set (the issue's contract plus additions).
``si3n4_calibration`` derives the shipped Si3N4 calibration (theory §3.4) and
``run_demo_report`` runs the shipped planetary example end to end.
"""
from __future__ import annotations

import csv
import json
import math
from dataclasses import replace
from importlib import resources
from pathlib import Path

import numpy as np

from lifepredict.errors import PARAM_SLOT, InputError, OutOfWindowError
from lifepredict.progress import captured_warnings
from lifepredict.versions import library_versions, run_provenance
from lifepredict.gears.geometry import GearScene, load_gear_scene
from lifepredict.gears.life import LifeResult, predict_life
from lifepredict.calibration.window import OperatingWindow, WearCalibration
from lifepredict.report.html import METHOD_WORDS, life_method, render_refusal, render_report
from lifepredict.report.plots import report_figures

#: The CSV tables of a report (page._write_csvs), in the order written.
REPORT_CSVS = ("path_of_contact.csv", "wear_vs_cycles.csv", "wear_profiles.csv", "operating_points.csv", "life.csv")
REPORT_KEYS = frozenset({"life_cycles", "life_hours", "life_days", "limiting", "method", "window", "warnings",
                         "forced", "refused", "kd_quantiles", "scene", "stages", "calibration", "criterion",
                         "assumptions", "files", "cycles_unit", "velocity_window_sensitivity", "surrogate",
                         "versions", "provenance"})

def si3n4_calibration() -> WearCalibration:
    """The shipped Si3N4 calibration rebuilt as ``lifepredict fit lifepredict/data/si3n4_campaign.toml``
    does it (theory §3.4; the campaign, its reconstructed records and why: the TOML's comments and
    benchmarks/build_si3n4_campaign.py)."""
    from lifepredict.calibration.campaign import read_campaign, run_campaign

    path = Path(str(resources.files("lifepredict").joinpath("data/si3n4_campaign.toml")))
    tests, opts = read_campaign(path)
    return run_campaign(tests, velocity_tolerance=opts.get("velocity_tolerance", 2.0), source=opts.get("source", ""),
                        notes=opts.get("notes", ()), campaign="lifepredict/data/si3n4_campaign.toml").calibration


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
        raise InputError(f"{PARAM_SLOT} must look like P_LO:P_HI,V_LO:V_HI (MPa, mm/s), got {text!r}",
                         param="window") from None
    try:
        return OperatingWindow((plo, phi), (vlo, vhi))
    except InputError as exc:   # the window's own words (its bounds): the parameter in front
        raise InputError(f"{PARAM_SLOT} {text}: {exc}", param="window") from None


# ------------------------------------------------------------------ payload
def _stage_summary(sr) -> dict:
    st, g, h = sr.stage, sr.stage.geometry, sr.history
    worn = h.worn_pass   # False: the gear surrogate's history (no worn-profile pass)
    return {"name": st.name, "gear1": st.gear1.name, "gear2": st.gear2.name, "internal": g.internal,
            "contact_ratio": g.contact_ratio, "center_distance_mm": g.center_distance_mm,
            "operating_pressure_angle_deg": math.degrees(g.operating_pressure_angle_rad),
            "base_pitch_mm": g.base_pitch_mm, "load_n_per_mm": st.load_n_mm, "ec_mpa": st.ec_mpa,
            "meshes_per_input_rev": [st.meshes_per_input_rev1, st.meshes_per_input_rev2],
            "p_max_initial_mpa": float(h.first.p_max_mpa.max()),
            "p_max_final_mpa": float(h.last.p_max_mpa.max()) if worn else None,
            "sliding_max_mm_s": float(np.abs(h.first.sliding_mm_s).max()),
            "life_cycles_p50_at_kd": h.life_revolutions, "cycle_jumps": len(h.revolutions) - 1 if worn else None,
            "rejected_jumps": h.n_rejected,
            "max_wear_mm": {st.flank1: float(h.h1[-1].max()), st.flank2: float(h.h2[-1].max())},
            **_fe_resolution(h)}


def _fe_resolution(h) -> dict:
    """{"fe_resolution": ...} for an FE wear history (gears.fe_wear.FEFlankWearHistory), else nothing."""
    r = h.fe_resolution()
    return {} if r is None else {"fe_resolution": r}


def velocity_window_sensitivity(res: LifeResult, factors=(1.0, 1.5, 2.0, 4.0, 10.0)) -> dict:
    """Share of operating points inside when the velocity window is v_c x/ factor.

    v_c = sqrt(v_lo v_hi) is the window's geometric centre (400 mm/s for the Si3N4 tests,
    the only speed tested); the pressure window is kept. Shows what the assumed velocity
    window does to the verdict.
    """
    w = res.calibration.window
    vc = math.sqrt(w.velocity_mm_s[0] * w.velocity_mm_s[1])
    pts = res.window.points
    p = np.array([q["pressure_mpa"] for q in pts])
    v = np.array([q["velocity_mm_s"] for q in pts])
    lp = res.window.limiting_point
    out = {}
    from lifepredict.calibration.window import tolerance_band

    for f in factors:
        band = tolerance_band(vc, vc, f)   # the one widening rule of a velocity window
        ww = OperatingWindow(w.pressure_mpa, band)
        out[f"{f:g}"] = {"velocity_mm_s": list(band), "share_inside": float(np.mean(ww.contains(p, v))),
                         "limiting_point_inside": bool(np.all(ww.contains(lp.pressure_mpa, lp.velocity_mm_s)))}
    return {"centre_mm_s": vc, "by_factor": out}


def build_payload(res: LifeResult, method_contact: str = "hertz", fe_check: dict | None = None) -> dict:
    sc = res.scene
    lives = res.life_revolutions
    hours = res.life_hours
    days = None if sc.hours_per_day is None else {k: v / sc.hours_per_day for k, v in hours.items()}
    method = {"criterion": res.criterion.method, "contact": method_contact,
              "wear": res.wear_method, "extrapolation": res.extrapolation}
    win = res.window.to_dict(points=False)
    cal = res.calibration
    return {
        "versions": library_versions(),
        "life_cycles": lives, "life_hours": hours, "life_days": days,
        "cycles_unit": "input shaft revolutions (sun for a planetary stage, pinion for a pair)",
        "limiting": res.limiting.to_dict(), "method": method, "window": win, "warnings": list(res.warnings),
        "forced": res.forced, "refused": res.refused, "kd_quantiles": res.kd_quantiles,
        "scene": {"kind": sc.kind, "source": sc.source, "module_mm": sc.module_mm,
                  "pressure_angle_deg": sc.pressure_angle_deg, "face_width_mm": sc.face_width_mm,
                  "input_torque_n_mm": sc.input_torque_n_mm, "input_speed_rpm": sc.input_speed_rpm,
                  "allowable_wear_mm": sc.allowable_wear_mm, "planets": sc.planets,
                  "teeth": {k: g.teeth for k, g in sc.gears.items()},
                  "profile_shift": {k: g.profile_shift for k, g in sc.gears.items()}},
        "stages": [_stage_summary(sr) for sr in res.stages],
        "calibration": {"kd": cal.kd, "kd_ci95": list(cal.kd_ci95), "window": cal.window.to_dict(),
                        "source": cal.source, "fe_check": fe_check},
        "criterion": res.criterion.to_dict(), "assumptions": list(sc.assumptions), "files": [],
        "velocity_window_sensitivity": velocity_window_sensitivity(res),
        "surrogate": res.surrogate or {"used": False},
    }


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
        worn = sr.history.worn_pass
        for j in range(len(mp.xi_mm)):
            rows.append([sr.stage.name, mp.xi_mm[j], mp.rho1_mm[j], mp.rho2_mm[j], mp.load_n_mm[j], mp.b_mm[j],
                         mp.p_max_mpa[j], sr.history.last.p_max_mpa[j] if worn else "", mp.sliding_mm_s[j]])
    write("path_of_contact.csv", ["stage", "xi_mm", "rho1_mm", "rho2_mm", "load_n_per_mm", "half_width_mm",
                                  "p_max_initial_mpa", "p_max_worn_mpa", "sliding_mm_s"], rows)
    rows = []
    for sr in res.stages:
        h = sr.history
        band = h.revolution_band()
        for k, (n, hm) in enumerate(zip(h.revolutions, h.max_wear_mm)):
            rows.append([sr.stage.name, n, hm, res.forced or res.refused]
                        + ([band[0][k], band[1][k]] if band else ["", ""]))
    # band columns: the gear surrogate's model band in cycles at the same wear (empty: direct simulation)
    write("wear_vs_cycles.csv", ["stage", "input_revolutions", "max_wear_mm", "extrapolated",
                                 "surrogate_band_revolutions_lo", "surrogate_band_revolutions_hi"], rows)
    rows = []
    for sr in res.stages:
        h = sr.history
        for f, hh, name in ((0, h.h1, sr.stage.flank1), (1, h.h2, sr.stage.flank2)):
            for i in range(len(h.grids[f].s_mm)):
                rows.append([name, h.grids[f].radius_mm[i], hh[-1, i]])
    write("wear_profiles.csv", ["flank", "radius_mm", "wear_at_life_mm"], rows)
    rows = [[p["stage"], p["state"], p["xi_mm"], p["pressure_mpa"], p["velocity_mm_s"], p["inside"]]
            for p in res.window.points]
    write("operating_points.csv", ["stage", "state", "xi_mm", "pressure_mpa", "velocity_mm_s", "inside"], rows)
    lv = res.life_revolutions
    write("life.csv", ["quantile", "cycles", "hours", "extrapolated"],
          [[q, lv[q], res.life_hours[q], res.forced or res.refused] for q in ("p10", "p50", "p90")])
    return files


def report_inputs(scene_path, calibration: WearCalibration, calibration_path=None) -> dict:
    """The inputs a report's provenance hashes: the scene file, the calibration file (or, given as
    values, its JSON)."""
    scene = Path(scene_path) if scene_path and Path(scene_path).is_file() else None
    return {"scene": scene, "calibration": calibration_path if calibration_path else calibration.to_dict()}


def library_notes(caught) -> list[str]:
    """The captured warnings of a run (``progress.captured_warnings``) as its notes."""
    return [f"library warning: {w}" for w in caught]


def write_report(res: LifeResult, out_dir, method_contact: str = "hertz", fe_check: dict | None = None,
                 notes: list[str] = (), extra_files: list[str] = (), material_mismatch: bool = False,
                 inputs: dict | None = None, extras: dict | None = None) -> dict:
    """report.json, report.html and the CSV tables of a computed life; ``notes`` go first in the warnings
    (after the REFUSED line of a refused life). ``extra_files``: files the caller wrote to ``out_dir``
    (report.json ``files``). ``material_mismatch``: the calibration was allowed on another material
    pair (``calibration.material_mismatch`` true; its note is among ``notes``)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    payload = build_payload(res, method_contact, fe_check)
    at = 1 if res.refused else 0
    payload["warnings"][at:at] = list(notes)
    if material_mismatch:
        payload["calibration"]["material_mismatch"] = True
    payload["provenance"] = run_provenance(inputs if inputs is not None else
                                           report_inputs(res.scene.source, res.calibration),
                                           [life_method(payload["method"])])
    files = _write_csvs(res, out)
    payload["files"] = files + list(extra_files) + ["report.html", "report.json"]
    from lifepredict.report.target_blocks import precision_figure, render_blocks

    extras = extras or {}
    payload.update(extras)      # duty / target / at_hours: only when there (target_blocks.OPTIONAL_REPORT_KEYS)
    figures = report_figures(res) + ([precision_figure(extras["at_hours"])] if "at_hours" in extras else [])
    html = render_report(payload, figures)
    blocks = render_blocks(extras)
    if blocks:
        at = html.find("<h2>Gear set</h2>")
        html = html[:at] + blocks + html[at:] if at >= 0 else html
    (out / "report.html").write_text(html, encoding="utf-8")
    from lifepredict.files import to_jsonable

    (out / "report.json").write_text(json.dumps(to_jsonable(payload), indent=2, allow_nan=False), encoding="utf-8")
    return payload


def write_refusal(out_dir, scene: GearScene, calibration: WearCalibration, message: str,
                  calibration_path=None) -> dict:
    """report.json without a life figure and a report.html that says why, when the limiting point is
    outside the window. The CSV tables of an earlier run in ``out_dir`` are removed (they would
    show a life this run refused)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    payload = {k: None for k in REPORT_KEYS}
    payload.update({"refused": True, "forced": False, "warnings": [f"REFUSED: {message}"],
                    "scene": {"kind": scene.kind, "source": scene.source},
                    "calibration": {"kd": calibration.kd, "window": calibration.window.to_dict()},
                    "assumptions": list(scene.assumptions), "files": ["report.html", "report.json"],
                    "versions": library_versions(),
                    "provenance": run_provenance(report_inputs(scene.source, calibration, calibration_path),
                                                  ["none (refused)"])})
    # The folder must not go on showing an earlier run's life: its tables go, the page is replaced.
    for name in REPORT_CSVS:
        (out / name).unlink(missing_ok=True)
    page = render_refusal(dict(payload, calibration={**payload["calibration"],
                                                      "kd_ci95": list(calibration.kd_ci95),
                                                      "source": calibration.source}), message)
    (out / "report.html").write_text(page, encoding="utf-8")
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
               progress=None, notes: list[str] = (), surrogate: bool = True, positions: int | None = None,
               reuse_from=None, material_mismatch: bool = False, calibration_path=None,
               target_hours: float | None = None, at_hours: float | None = None, gear_model=None) -> dict:
    """Scene file + calibration -> report files in ``out_dir``; returns the JSON payload.

    The life comes from the gear wear surrogate (FE-trained, ``method.extrapolation`` =
    "surrogate") when every stage lies inside its envelope, else from the direct simulation
    (the Winkler path), and the report says why; ``gear_model``: a gear surrogate file of the user's (``surrogate
    build-gear``) instead of the shipped one. ``fe``: the direct FE flank wear simulation
    (no surrogate); ``surrogate=False``: the direct Winkler simulation. ``positions``: FE mesh
    positions per base pitch (``report --positions N``; default the scene's ``[fe] positions``).

    When the limiting point is outside the window and ``force`` is not set, the computed life is
    written marked REFUSED (report.json ``refused`` true, the CSVs, the page) and
    ``OutOfWindowError`` is raised with that payload as ``exc.payload``. A direct simulation's
    stage histories go with it to ``HISTORY_FILE`` (``gears.history_store``, keyed by its inputs and
    code); a run whose ``reuse_from`` folder (the output folder of the earlier run) holds a store
    under the same key loads them instead of simulating again.
    """
    with captured_warnings() as caught:
        res, notes, store, refusal, why = _compute_life(scene_path, calibration, out_dir, force, fe, progress,
                                                        list(notes), surrogate, positions, reuse_from,
                                                        calibration_path, gear_model)
        fe_check = None
        contact = "hertz"
        if fe or res.criterion.method == "fe":
            fe_check = fe_pitch_check(res)
            contact = "fe"
        from lifepredict.report.target_blocks import report_extras

        extras = report_extras(res, target_hours, at_hours, fe_precision=fe)
    notes += library_notes(caught)
    extra = []
    if refusal is not None and store is not None:
        from lifepredict.gears.history_store import HISTORY_FILE, save_histories

        Path(out_dir).mkdir(parents=True, exist_ok=True)
        save_histories(Path(out_dir) / HISTORY_FILE, store[0], {sr.stage.name: sr.history for sr in res.stages})
        extra = [HISTORY_FILE]
    payload = write_report(res, out_dir, contact, fe_check, notes=notes, extra_files=extra,
                           material_mismatch=material_mismatch,
                           inputs=report_inputs(scene_path, calibration, calibration_path), extras=extras)
    if refusal is not None:
        refusal.payload = payload
        raise refusal
    return payload


def _compute_life(scene_path, calibration, out_dir, force, fe, progress, notes, surrogate, positions, reuse_from,
                  calibration_path, gear_model=None):
    """(LifeResult, notes, history store or None, the refusal or None, why not the surrogate) of ``run_report``."""
    scene = load_gear_scene(scene_path)
    fallback = None
    store = None    # (key, histories or None) of a direct simulation
    refusal = None
    why = None
    try:
        res = None
        if scene.duty:      # a duty cycle: the fast model, every bin (lifepredict.gears.duty)
            res, why = _duty_life(scene, calibration, force, surrogate, fe, positions, progress, gear_model)
            if why is not None:
                notes.append(f"gear surrogate not used: {why}")
        if res is None and surrogate and not fe:
            res, fallback = _surrogate_life(scene, calibration, force, progress, gear_model)
            if fallback:
                notes.append(f"gear surrogate not used: {fallback}; life from the {METHOD_WORDS['giwm']}")
        if res is None:
            from lifepredict.gears.history_store import HISTORY_FILE, history_key, load_histories
            from lifepredict.gears.life import fe_positions
            from lifepredict.schema import load_toml

            n_pos = fe_positions(scene, positions) if fe else None
            law = {"kd_law": calibration.extra["kd_law"]} if calibration.extra.get("law") == "power" else {}
            key = history_key(load_toml(Path(scene_path), "gear file"), calibration.kd, "fe" if fe else "giwm",
                              {"positions": n_pos, "tol": 0.05, **law})
            stored = load_histories(Path(reuse_from) / HISTORY_FILE, key) if reuse_from is not None else None
            store = (key, stored)
            why = fallback or ("--fe: direct FE flank wear simulation" if fe else "direct simulation asked for")
            res = predict_life(scene, calibration, force=force, progress=progress, wear="fe" if fe else "giwm",
                               positions=n_pos, histories=stored)
            res = replace(res, surrogate={"used": False, "reason": why})
    except OutOfWindowError as exc:
        res = getattr(exc, "result", None)
        if res is None:     # refused before a life was computed
            write_refusal(out_dir, scene, calibration, str(exc), calibration_path)
            raise
        if why is not None:
            res = replace(res, surrogate={"used": False, "reason": why})
        refusal = exc
    return res, notes, store, refusal, why


def _duty_life(scene, calibration, force, surrogate: bool, fe: bool = False, positions=None, progress=None,
               gear_model=None):
    """(LifeResult of a [[duty]] scene, why the surrogate was not used or None): every bin on the FE flank
    wear with ``fe``, else on the gear surrogate when each lies inside its envelope, else on the fast model
    (lifepredict.gears.duty)."""
    from lifepredict.gears.duty import predict_duty_life
    from lifepredict.gears.life import fe_positions
    from lifepredict.gears.surrogate_life import OutsideEnvelope, gear_model_or_reason

    fast = "duty cycle on the fast model (Winkler path), every bin, wear summed by time share"
    if fe:
        return predict_duty_life(scene, calibration, force, fe=True, positions=fe_positions(scene, positions),
                                 progress=progress), "--fe: every duty bin on the FE flank wear"
    if not surrogate:
        why = f"direct simulation asked for; {fast}"
    else:
        model, none = gear_model_or_reason(gear_model)
        why = none and f"{none}; {fast}"
        if model is not None:
            try:
                return predict_duty_life(scene, calibration, force, surrogate=model), None
            except OutsideEnvelope as exc:
                why = "a duty bin lies outside its envelope (" + "; ".join(exc.reasons) + f"); {fast}"
    try:
        res = predict_duty_life(scene, calibration, force)
    except OutOfWindowError as exc:
        exc.result = replace(exc.result, surrogate={"used": False, "reason": why})
        raise
    return replace(res, surrogate={"used": False, "reason": why}), why


def _surrogate_life(scene, calibration, force, progress, gear_model=None):
    """(LifeResult on the gear surrogate, None), or (None, why it cannot be used). ``gear_model``: a user's
    model file (a missing or broken one is an error, not a fallback), default the shipped model."""
    from lifepredict.gears.surrogate_life import OutsideEnvelope, gear_model_or_reason, predict_life_surrogate

    model, none = gear_model_or_reason(gear_model)
    if model is None:
        return None, none
    try:
        return predict_life_surrogate(scene, calibration, model, force=force, progress=progress,
                                      model_path=gear_model), None
    except OutsideEnvelope as exc:
        return None, "outside its envelope (" + "; ".join(exc.reasons) + ")"


def run_demo_report(out_dir, describe=str) -> dict:
    """The shipped Si3N4 planetary example with the shipped Si3N4 calibration, end to end.

    ``describe`` words the unforced run's refusal in the page's note (the CLI passes its
    flag wording; the library's own names the ``force`` parameter).
    """
    cal = WearCalibration.load(shipped_calibration_path())
    try:
        return run_report(shipped_scene_path(), cal, out_dir)
    except OutOfWindowError as exc:
        # The shipped example runs where the Si3N4 tests were run (its scene's comments): this
        # happens only for a calibration whose window misses its limiting point. The demo then
        # shows that verdict and the forced, marked report; velocity_window_sensitivity in the
        # JSON shows which window would include it.
        return run_report(shipped_scene_path(), cal, out_dir, force=True,
                          notes=[f"demo: the unforced run refused a life figure ({describe(exc)}); shown forced"])
