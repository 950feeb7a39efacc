"""report.html: the lifetime report as one self-contained page (inline CSS, base64 SVG figures, no scripts).

``render_report`` turns the report.json payload (``page.build_payload``) and the figures
(``plots.report_figures``) into the page; ``render_refusal`` the page of a refused run. Both
read only the payload, so the page shows exactly what report.json says.

The page family (report.html, design.html, compare.html) shares one skeleton, in
``lifepredict.report.family`` (re-exported here): ``page_shell(title, heading, subtitle, tag, tag_cls, body, provenance, data_file)``
(CSS, header with the verdict tag, the run card of ``provenance_card``, footer) and the pieces
``card``, ``kv_table``, ``data_table``, ``figure_html``, ``notes_list``, ``fmt``. ``METHOD_WORDS`` /
``method_words`` are the one source of method names for pages and console.
"""
from __future__ import annotations

import math
from pathlib import PurePath

from lifepredict.report.family import (  # noqa: F401 - the family's pieces, re-exported
    CSS, METHOD_WORDS, _kv, _table, _warnings, card, data_table, esc, figure_html, fmt, fmt_range, kv_table,
    life_method, method_words, notes_list, page_shell, pct, provenance_card, verdict_words)


_METHOD_ROWS = (
    ("criterion", "Model choice", "what the Pi_s criterion (theory §4) asks for"),
    ("contact", "Contact pressure", "how the flank pressure is computed"),
    ("wear", "Wear model", "how wear is integrated on the flanks"),
    ("extrapolation", "Extrapolation to life", "how wear is carried forward to the allowable depth"),
)
#: The steps of the method table, per value.
_STEP_WORDS = {"criterion": {"giwm": "GIWM suffices (Pi_s below threshold)", "fe": "FE advised (Pi_s above threshold)"},
               "contact": {"hertz": "Hertz line contact", "fe": "FE contact"},
               "wear": {"giwm": "Winkler path (GIWM on the flanks)", "fe": "tooth-pair FE"},
               "extrapolation": {"giwm": "cycle jumps of the direct simulation",
                                 "surrogate": "gear wear surrogate (FE-trained)"}}


_METHOD_LEGEND = {"giwm": "GIWM = global incremental wear model: Archard wear with the worn geometry "
                          "updated step by step (theory §3; on gear flanks §8.6, §8.8)",
                  "hertz": "Hertz = analytic line contact of the equivalent cylinders (theory §8.3)",
                  "fe": "FE = finite-element contact (scikit-fem)",
                  "surrogate": "surrogate = Gaussian-process surrogate of the FE wear model"}


def _duration(hours: float) -> str:
    """Plain-language duration of an operating time in hours."""
    if hours < 1.0:
        return f"{hours * 60:.3g} operating minutes"
    if hours < 48.0:
        return f"{hours:.3g} operating hours"
    return f"{hours / 24:.3g} days of continuous operation"


def _scene_name(scene: dict) -> str:
    src = (scene or {}).get("source") or ""
    return PurePath(str(src)).name or "(scene given in code)"


def _kind_text(kind) -> str:
    return {"planetary": "planetary gear stage", "pair": "spur gear pair"}.get(kind, str(kind or "gear set"))


def _input_gear(kind) -> str:
    return "sun" if kind == "planetary" else "pinion"


# ------------------------------------------------------------------ the page family's skeleton


def _scene_subtitle(scene: dict) -> str:
    return f"Scene <code>{esc(_scene_name(scene))}</code> &middot; {esc(_kind_text(scene.get('kind')))}"


def _calibration_rows(cal: dict, kd_q: dict | None) -> list:
    rows = [("wear coefficient kD", f"{fmt(cal['kd'])} mm³/(N·mm)")]
    if cal.get("kd_ci95"):
        lo, hi = cal["kd_ci95"]
        rows.append(("95 % interval of kD", "none given (P10 = P50 = P90)" if lo == hi else
                     f"{fmt(lo)} to {fmt(hi)}"))
    if kd_q:
        rows.append(("effective kD P10 / P50 / P90<br><small>(interval and friction scatter)</small>",
                     f"{fmt(kd_q['p10'])} / {fmt(kd_q['p50'])} / {fmt(kd_q['p90'])}"))
    w = cal.get("window") or {}
    if w:
        rows.append(("tested pressure window", fmt_range(w["pressure_mpa"], "MPa")))
        rows.append(("tested sliding velocity window", fmt_range(w["velocity_mm_s"], "mm/s")))
    if cal.get("source"):
        rows.append(("source", esc(cal["source"])))
    return rows


def _assumptions(items) -> str:
    li = "".join(f"<li>{esc(a)}</li>" for a in items or [])
    return f"<h2>Assumptions</h2><div class='card'><ul class='plain'>{li or '<li>none recorded</li>'}</ul></div>"


# ------------------------------------------------------------------ the report
def render_report(payload: dict, figures) -> str:
    """The report page of a computed life (``payload`` as written to report.json)."""
    p = payload
    sc, win, cal = p["scene"], p["window"], p["calibration"]
    inside = bool(win["limiting_point_inside"])
    forced = bool(p["forced"])
    refused = bool(p.get("refused"))
    gear_in = _input_gear(sc.get("kind"))
    partial = inside and win.get("share_inside") is not None and win["share_inside"] < 1.0
    tag = "REFUSED" if refused else ("EXTRAPOLATED" if forced else (
        ("LIMITING POINT INSIDE WINDOW" if partial else "INSIDE TESTED WINDOW") if inside else "OUTSIDE WINDOW"))
    tag_cls = "bad" if refused or forced or not inside else ("warn" if partial else "ok")
    parts = []
    if refused:
        parts.append("<div class='banner bad'><b>REFUSED &mdash; not valid for use.</b> The limiting flank point "
                     "lies outside the window in which the wear coefficient was measured. The life below was "
                     "computed and is shown for diagnosis only: it is an extrapolation, not a calibrated "
                     "prediction. Widen the calibration window, change the design, or rerun with "
                     "<code>--force</code> (the stored wear histories are reused) for a report marked "
                     "EXTRAPOLATED.</div>")
    if forced:
        parts.append("<div class='banner bad'><b>EXTRAPOLATED.</b> The limiting flank point lies outside the "
                     "window in which the wear coefficient was measured; the life below was computed anyway "
                     "(forced) and is an extrapolation, not a calibrated prediction.</div>")
    # --- summary: life, limiting point, verdict
    parts.append(f"<div class='grid summary'>{_life_card(p, gear_in)}{_limiting_card(p['limiting'], sc)}"
                 f"{_verdict_card(win)}</div>")
    # --- method, calibration, scene
    crit = p["criterion"] or {}
    calib = "<div class='card'><h3>Calibration</h3>" + _kv(_calibration_rows(cal, p["kd_quantiles"])) + "</div>"
    parts.append(f"<div class='grid'>{_method_card(p, crit)}{calib}</div>")
    parts.append(_surrogate_card(p.get("surrogate") or {}))
    if cal.get("fe_check"):
        rows = [[esc(k), fmt(v["p_max_fe_mpa"]), fmt(v["p_max_hertz_mpa"]), pct(v["relative_difference"])]
                for k, v in cal["fe_check"].items()]
        parts.append("<div class='card'><h3>FE check of the contact pressure at the pitch point</h3>"
                     + _table(["stage", "p_max FE [MPa]", "p_max Hertz [MPa]", "FE / Hertz &minus; 1"], rows)
                     + "</div>")
    # --- scene and stages
    parts.append("<h2>Gear set</h2>")
    parts.append(_scene_cards(sc, gear_in))
    parts.append(_stages(p["stages"]))
    # --- velocity window sensitivity
    parts.append(_velocity_sensitivity(p["velocity_window_sensitivity"], cal, win["limiting_point"]))
    # --- warnings, criterion
    parts.append(_warnings(p["warnings"]))
    if crit.get("reasons"):
        li = "".join(f"<li>{esc(r)}</li>" for r in crit["reasons"])
        parts.append(f"<h2>Model choice (Pi_s criterion)</h2><div class='card'><ul class='plain'>{li}</ul></div>")
    # --- figures
    parts += _figures(figures)
    parts.append(_assumptions(p["assumptions"]))
    parts += _files_note(p)
    title = f"Gear life report: {_scene_name(sc)}" + (" (REFUSED)" if refused else
                                                       " (EXTRAPOLATED)" if forced else "")
    return page_shell(title, "Gear wear life report", _scene_subtitle(sc), tag, tag_cls, "".join(parts),
                      p.get("provenance"), "report.json")


def _life_card(p: dict, gear_in: str) -> str:
    """The summary card of the life: P50 in hours, the P10/P50/P90 table in cycles, hours and days."""
    sc, lc, lh, ld = p["scene"], p["life_cycles"], p["life_hours"], p["life_days"]
    hpd = (lh["p50"] / ld["p50"]) if ld else None
    life_rows = [[q.upper(), fmt(lc[q]), fmt(lh[q]), fmt(ld[q]) if ld else "&mdash;"] for q in ("p10", "p50", "p90")]
    day_head = f"days ({fmt(hpd, 3)} h/day)" if hpd else "days"
    void = ("<p class='verdict bad'><b>REFUSED: not valid for use</b> (the limiting point is outside the "
            "calibration window)</p>") if p.get("refused") else ""
    return (f"<div class='card'><h3>Life to the allowable wear</h3>{void}"
            f"<div class='life-main'>{fmt(lh['p50'], 3)} h <small>P50</small></div>"
            f"<p class='note' style='margin-top:0'>{esc(_duration(lh['p50']))}; "
            f"P10&ndash;P90: {fmt(lh['p10'], 3, True)}&ndash;{fmt(lh['p90'], 3, True)} h</p>"
            + _table(["", "cycles", "hours", esc(day_head)], life_rows, row_class=lambda r: "current" if r == 1
                     else "")
            + ("" if ld else "<p class='note'>Days: the scene gives no operating hours per day "
                             "(operation.hours_per_day).</p>")
            + f"<p class='note'>1 cycle = one revolution of the input shaft (the {gear_in}) at "
              f"{fmt(sc['input_speed_rpm'])} 1/min. P10/P50/P90: quantiles of the life from the scatter of "
              f"kD; 10 % of gear sets are expected to reach the allowable wear before P10.</p></div>")


def _limiting_card(lim: dict, sc: dict) -> str:
    """The summary card of the limiting flank point (report.json ``limiting``)."""
    flank = lim["flank"]
    flank_txt = esc(lim["gear"]) + ("" if flank == lim["gear"] else f" &ndash; flank {esc(flank)}")
    side = esc(lim["position"]).replace(" of the pitch point", "")
    return ("<div class='card'><h3>Limiting point</h3>"
            f"<div class='life-main' style='font-size:24px'>{flank_txt}</div>"
            f"<p class='note' style='margin-top:0'>flank radius {fmt(lim['flank_position_mm'], 3)} mm, "
            f"{side}</p>"
            + _kv([("mesh stage", esc(lim["stage"])),
                   ("flank radius", f"{fmt(lim['flank_position_mm'], zeros=True)} mm"),
                   ("side", f"{side} of the pitch point<br>(pitch radius "
                            f"{fmt(lim['pitch_radius_mm'], zeros=True)} mm)"),
                   ("roll distance", f"{fmt(lim['roll_distance_mm'], zeros=True)} mm"),
                   ("allowable wear", f"{fmt(sc['allowable_wear_mm'] * 1e3)} µm")])
            + "<p class='note'>The flank point that first reaches the allowable wear depth; the roll distance "
              "is measured along the line of action from the base circle.</p></div>")


def _verdict_card(win: dict) -> str:
    """The summary card of the window verdict of the limiting point (report.json ``window``)."""
    inside = bool(win["limiting_point_inside"])
    lp = win["limiting_point"]
    verdict_cls, verdict_txt = verdict_words(inside, win.get("share_inside"))
    viol = "".join(f"<li>{esc(v)}</li>" for v in win.get("violations") or [])
    return (f"<div class='card'><h3>Verdict</h3><div class='verdict {verdict_cls}'>{verdict_txt}</div>"
            + _kv([("", "<b>limiting point</b>"),
                   _limiting_pressure_row(lp["pressure_mpa"]),
                   ("sliding velocity", fmt_range(lp["velocity_mm_s"], "mm/s")),
                   ("", "<b>tested window</b>"),
                   ("pressure", fmt_range(win["pressure_mpa"], "MPa")),
                   ("sliding velocity", fmt_range(win["velocity_mm_s"], "mm/s")),
                   ("points inside", pct(win["share_inside"]) + " of all flank points")])
            + (f"<ul class='plain note'>{viol}</ul>" if viol else "") + "</div>")


def _method_card(p: dict, crit: dict) -> str:
    """The card of the methods used (criterion, contact, wear, extrapolation) and what each decides."""
    cal = p["calibration"]
    mrows = []
    for key, label, what in _METHOD_ROWS:
        val = p["method"][key]
        detail = esc(what)
        if key == "criterion" and crit:
            detail += (f": Pi_s = {fmt(crit['pi_s'])} {'&lt;' if crit['pi_s'] < crit['threshold'] else '&ge;'} "
                       f"threshold {fmt(crit['threshold'])}")
        if key == "contact" and cal.get("fe_check"):
            detail = ("Hertz along the path of contact; plane-strain FE contact at each pitch point "
                      "checks it (table below)")
        words = _STEP_WORDS.get(key, {}).get(val, str(val))
        if key == "wear" and val == "fe" and p["method"].get("extrapolation") == "surrogate":
            words = "tooth-pair FE, as learned by the gear surrogate from its FE training runs"
        mrows.append(f"<tr><th>{esc(label)}</th><td><b>{esc(words)}</b></td><td>{detail}</td></tr>")
    legend = "; ".join(esc(_METHOD_LEGEND[v]) for v in dict.fromkeys(p["method"].values()) if v in _METHOD_LEGEND)
    return ("<div class='card'><h3>Method used</h3>"
            f"<div class='verdict ok' style='font-weight:500'>Life from: <b>{esc(life_method(p['method']))}</b></div>"
            "<table><thead><tr><th>step</th><th>method</th><th>what it "
            f"decides</th></tr></thead><tbody>{''.join(mrows)}</tbody></table>"
            f"<p class='note'>{legend}.</p></div>")


def _scene_cards(sc: dict, gear_in: str) -> str:
    """The scene and gears cards of the gear set section."""
    scene_rows = [("scene file", f"<code>{esc(_scene_name(sc))}</code>"), ("kind", esc(_kind_text(sc["kind"]))),
                  ("module", f"{fmt(sc['module_mm'])} mm"),
                  ("reference pressure angle", f"{fmt(sc['pressure_angle_deg'])}°"),
                  ("face width", f"{fmt(sc['face_width_mm'])} mm"),
                  ("input torque", f"{fmt(sc['input_torque_n_mm'])} N·mm on the {gear_in}"),
                  ("input speed", f"{fmt(sc['input_speed_rpm'])} 1/min"),
                  ("allowable wear depth", f"{fmt(sc['allowable_wear_mm'] * 1e3)} µm")]
    if sc.get("planets"):
        scene_rows.append(("planets", fmt(int(sc["planets"]))))
    gears = list(sc["teeth"])
    gear_table = _table(["gear", "teeth", "profile shift x"],
                        [[esc(g), fmt(int(sc["teeth"][g])), fmt(sc["profile_shift"][g])] for g in gears])
    return (f"<div class='grid'><div class='card'><h3>Scene</h3>{_kv(scene_rows)}</div>"
            f"<div class='card'><h3>Gears</h3>{gear_table}</div></div>")


def _velocity_sensitivity(vs: dict, cal: dict, lp: dict) -> str:
    """The section of how the verdict depends on the velocity window (``page.velocity_window_sensitivity``)."""
    cur = tuple(cal["window"]["velocity_mm_s"])
    keys = list(vs["by_factor"])
    rows = [[f"&times;/&divide; {esc(k)}", fmt_range(d["velocity_mm_s"], "mm/s"), pct(d["share_inside"]),
             fmt(bool(d["limiting_point_inside"]))] for k, d in vs["by_factor"].items()]
    current = {i for i, k in enumerate(keys) if all(math.isclose(a, b, rel_tol=1e-9) for a, b in
                                                    zip(vs["by_factor"][k]["velocity_mm_s"], cur))}
    return ("<h2>How much the verdict depends on the velocity window</h2><div class='card'>"
            f"<p style='margin-top:0'>The wear coefficient is trusted in a velocity window v<sub>c</sub> "
            f"&times;/&divide; factor around v<sub>c</sub> = {fmt(vs['centre_mm_s'])} mm/s (pressure window "
            f"kept). Highlighted: the window of this calibration. {_first_inside(vs, lp)}</p>"
            + _table(["factor", "velocity window", "flank points inside", "limiting point inside"], rows,
                     row_class=lambda r: "current" if r in current else "") + "</div>")


def _figures(figures) -> list[str]:
    """The figures section: each figure with its number, title and caption."""
    parts = ["<h2>Figures</h2>"]
    for i, f in enumerate(figures, 1):
        parts.append(figure_html(i, f.key, f.title, f.image_base64, f.caption, f.mime))
    return parts


def _files_note(p: dict) -> list[str]:
    """The note that links the data files next to the page (none: nothing)."""
    files = [f for f in p.get("files") or [] if f != "report.html"]
    if not files:
        return []
    return ["<p class='note'>Data next to this page: "
            + ", ".join(f"<a href='{esc(f)}'><code>{esc(f)}</code></a>" for f in files) + ".</p>"]


def _first_inside(vs: dict, lp: dict) -> str:
    """One sentence: from which factor on the limiting point would be inside."""
    first = next((k for k, d in vs["by_factor"].items() if d["limiting_point_inside"]), None)
    v = fmt_range(lp["velocity_mm_s"], "mm/s")
    if first is None:
        return f"The limiting point (sliding at {v}) is outside for every factor shown."
    return f"The limiting point (sliding at {v}) is inside from factor {esc(first)} on."


def _limiting_pressure_row(values) -> tuple:
    if len(values) == 1:
        return ("pressure", fmt_range(values, "MPa") + "<br>(new flanks; no worn-profile pass)")
    return ("pressure", fmt_range(values, "MPa") + "<br>(new &ndash; worn)")


def _surrogate_card(sur: dict) -> str:
    """What the gear surrogate did: its life band per stage and how well it met held-out FE runs,
    or why the direct simulation was used instead."""
    if not sur.get("used"):
        why = sur.get("reason")
        return ("<div class='card'><h3>Gear surrogate</h3><p class='note'>Not used"
                + (f": {esc(why)}" if why else "") + ".</p></div>") if why else ""
    rows = [[esc(name), fmt(st["life_cycles_at_kd"]), fmt(st["band_cycles_at_kd"][0]),
             fmt(st["band_cycles_at_kd"][1]), esc(st["limiting_flank"])] for name, st in sur["stages"].items()]
    ho = sur.get("holdout") or {}
    held = (f" Against {ho['n']} held-out FE runs (those resolved in mesh positions): median life error "
            f"{pct(ho['median_abs_life_error'])}, max {pct(ho['max_abs_life_error'])}, band covers "
            f"{pct(ho['coverage'])}." if ho else "")
    by_mesh = sur.get("band_scale_by_mesh") or {}
    scale = (" / ".join(f"{fmt(v, 3)} ({esc(k)})" for k, v in by_mesh.items()) if by_mesh
             else fmt(sur["band_scale"], 3))
    zone = (sur.get("band_scale_by_zone") or {}).get("path_end")
    scale += f", at least {fmt(zone, 3)} in the path-end zone" if zone is not None else ""
    by_regime = sur.get("band_scale_by_regime") or {}
    # the regimes whose factor can widen the band: above the narrowest mesh kind's (1 on a model that never
    # narrows, band_narrow); "at least" holds for each named one whichever mesh kind it is of
    floor = min(by_mesh.values()) if by_mesh else float(sur["band_scale"])
    wider = {k: v for k, v in by_regime.items() if v > floor}
    scale += (", at least " + ", ".join(f"{fmt(v, 3)} ({esc(k)})" for k, v in wider.items())
              if wider else "")
    return ("<div class='card'><h3>Gear surrogate</h3>"
            + _table(["stage", "life at kD [cycles]", "band low", "band high", "limiting flank"], rows)
            + f"<p class='note'>Trained on {esc(sur['trained_on'])} (theory §8.11); low fidelity: "
              f"{esc((sur.get('low_fidelity') or {}).get('words', 'the fast model (Winkler path, H / r0)'))}; band: "
              f"{fmt(sur['band_sigma'])} x {scale} GP standard deviations.{held} Not computed "
              f"on this path: {esc(sur['not_computed'])}.</p>" + _held_out_table(sur["stages"])
            + _law_note(sur.get("kd_law")) + "</div>")


#: the page's name of each held-out draw of a model card (``gears.surrogate_card``)
HELD_OUT_DRAWS = {"stop": "stop rule's", "reported": "blind", "friction": "blind, friction", "held-out": "held-out"}


def _held_out_table(stages: dict) -> str:
    """Per stage, the model card's held-out figures in the stage's regime, draw by draw
    (``gears.surrogate_card.stage_held_out``), and in the path-end zone when the stage lies in it, with the
    targets each draw missed."""
    rows = []
    for name, st in stages.items():
        rec = st.get("held_out") or {}
        pe = rec.get("path_end") or {}
        zone = (f"path-end zone (path end at {100 * pe['rate_ratio']:.0f} % of the deepest rate, "
                f"{pe['wear_over_load']:.3g} load groups)") if pe.get("in_zone") else ""
        for where, draws in ((rec.get("regime", ""), rec.get("draws", [])), (zone, pe.get("draws", []))):
            for d in draws:
                seed = f" (seed {d['seed']})" if d.get("seed") is not None else ""
                missed = ", ".join(m.split(" ")[0].replace("band", "coverage") for m in d["misses"])
                rows.append([esc(name), esc(where), esc(HELD_OUT_DRAWS.get(d["draw"], d["draw"]) + seed),
                             str(d["n_runs"]), pct(d["median_abs_life_error"]), pct(d["max_abs_life_error"]),
                             pct(d["coverage"]), f"<b>{esc(missed)}</b>" if missed else "none"])
    if not rows:
        return ""
    t = next(st["held_out"]["targets"] for st in stages.values() if (st.get("held_out") or {}).get("targets"))
    return ("<p class='note'>Held-out converged FE runs the model never saw, in the regime of each stage "
            f"(targets: median &le; {pct(t['median_abs_life_error'])}, max &le; {pct(t['max_abs_life_error'])}, "
            f"band coverage &ge; {pct(t['coverage'])}; blind: a draw no rule of the build read):</p>"
            + _table(["stage", "regime", "draw", "runs", "median", "max", "covered", "missed"], rows))


def _law_note(law) -> str:
    """The gear surrogate's kD(p, v) law method, its factors and the band widening (a calibration with a law)."""
    if not law:
        return ""
    f = "; ".join(f"{esc(fl)} {fmt(c, 3)}" for st in law["factors"].values() for fl, c in st.items())
    return (f"<p class='note'>{esc(law['method'])} (x/ {fmt(1 + law['factor_error'], 3)}). Law factors "
            f"(life with the law / at k0, fast model): {f}.</p>")


def _stages(stages) -> str:
    if not stages:
        return ""
    names = [esc(s["name"]) for s in stages]

    def row(label, fn):
        return [label] + [fn(s) for s in stages]

    rows = [
        "Geometry",
        row("gears", lambda s: f"{esc(s['gear1'])} / {esc(s['gear2'])}" + (" (internal)" if s["internal"] else "")),
        row("contact ratio", lambda s: fmt(s["contact_ratio"])),
        row("centre distance [mm]", lambda s: fmt(s["center_distance_mm"])),
        row("operating pressure angle [°]", lambda s: fmt(s["operating_pressure_angle_deg"])),
        row("base pitch [mm]", lambda s: fmt(s["base_pitch_mm"])),
        "Loads and contact",
        row("line load [N/mm]", lambda s: fmt(s["load_n_per_mm"])),
        row("effective modulus E<sub>c</sub> [MPa]", lambda s: fmt(s["ec_mpa"])),
        row("meshes per input revolution", lambda s: " / ".join(fmt(m) for m in s["meshes_per_input_rev"])),
        row("peak pressure, new [MPa]", lambda s: fmt(s["p_max_initial_mpa"])),
        row("peak pressure, worn [MPa]", lambda s: fmt(s["p_max_final_mpa"])),
        row("max sliding velocity [mm/s]", lambda s: fmt(s["sliding_max_mm_s"])),
        "Wear",
        row("life at the calibrated kD [cycles]", lambda s: fmt(s["life_cycles_p50_at_kd"])),
        row("cycle jumps (rejected)", lambda s: "&mdash; (gear surrogate)" if s["cycle_jumps"] is None
            else f"{fmt(int(s['cycle_jumps']))} ({fmt(int(s['rejected_jumps']))})"),
        row("max wear at life [µm]", lambda s: "<br>".join(f"{esc(k)}: {fmt(v * 1e3)}"
                                                           for k, v in s["max_wear_mm"].items())),
    ]
    if any("fe_resolution" in s for s in stages):
        # FE flank wear: is it resolved in mesh positions (gears.fe_wear.load_roughness)?
        def resolution(s):
            r = s.get("fe_resolution")
            if not r:
                return "&mdash;"
            verdict = "resolved" if r["resolved"] else "<b>not resolved</b>"
            return f"{verdict}: roughness {fmt(r['load_roughness'], 3)} (limit {fmt(r['roughness_limit'])}), " \
                   f"{int(r['positions'])} positions"
        rows.append(row("FE resolution in mesh positions", resolution))
    return ("<div class='card'><h3>Mesh stages</h3>" + _table(["quantity"] + names, rows) + "</div>")


# ------------------------------------------------------------------ the refusal
def render_refusal(payload: dict, message: str) -> str:
    """The page of a refused run: why there is no life figure, what was given, what would help."""
    sc, cal = payload["scene"] or {}, payload["calibration"] or {}
    scene_rows = [("scene file", f"<code>{esc(_scene_name(sc))}</code>"), ("kind", esc(_kind_text(sc.get("kind"))))]
    parts = ["<div class='banner bad'><b>No life figure.</b> The flank point that limits the life lies "
             "outside the window in which the wear coefficient was measured, so a life computed from it "
             "would be an extrapolation. The report refuses rather than print an untested number.</div>",
             "<div class='grid'>"
             f"<div class='card'><h3>Why</h3><div class='verdict bad'>{esc(message)}</div>"
             + _kv(scene_rows) +
             "<p class='note'>Options: measure kD at the operating pressure and sliding speed of this gear "
             "(a wider calibration window: <code>lifepredict plan GEAR.toml --calibration FIT.json</code> "
             "proposes the pin-on-disc tests), change the design so the limiting point moves into the window, "
             "or rerun with <code>--force</code> to obtain a life figure marked EXTRAPOLATED everywhere.</p></div>",
             "<div class='card'><h3>Calibration</h3>" + _kv(_calibration_rows(cal, None)) + "</div>",
             "</div>",
             _warnings(payload["warnings"]), _assumptions(payload["assumptions"])]
    return page_shell(f"Gear life report: {_scene_name(sc)} (REFUSED)", "Gear wear life report", _scene_subtitle(sc),
                      "REFUSED", "bad", "".join(parts), payload.get("provenance"), "report.json")
