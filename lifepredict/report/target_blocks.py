"""Report blocks of a designer's questions: the duty cycle, the target and margin, the state at H hours.

``report_extras`` computes report.json's optional blocks (``duty`` with a ``[[duty]]`` scene,
``target`` with ``report --target-hours H`` or a scene ``[requirements] life_hours``, ``at_hours``
with ``report --at-hours H``; lifepredict.gears.duty / precision) and ``render_blocks`` the page's
cards and the figure of wear, backlash and transmission error against hours. The page takes the
report page's style (lifepredict.report.html) as it is.
"""
from __future__ import annotations

from lifepredict.report.html import _kv, _table, esc, fmt

#: report.json keys that appear only when asked for (the stable set is page.REPORT_KEYS)
OPTIONAL_REPORT_KEYS = ("duty", "target", "at_hours")


def target_of(scene, target_hours: float | None) -> tuple[float | None, str]:
    """(target hours, quantile): ``--target-hours`` wins over ``[requirements] life_hours``; the quantile
    is the requirement's (default p10)."""
    req = scene.requirements or {}
    hours = target_hours if target_hours is not None else req.get("life_hours")
    return hours, req.get("quantile", "p10")


def report_extras(res, target_hours: float | None = None, at_hours: float | None = None,
                  fe_precision: bool = False) -> dict:
    """The optional report.json blocks of a ``LifeResult`` (module doc)."""
    from lifepredict.gears import precision

    out = {}
    sc = res.scene
    if sc.duty:
        from lifepredict.gears.duty import duty_summary

        out["duty"] = duty_summary(sc, res.calibration)
    hours, q = target_of(sc, target_hours)
    if hours is not None:
        out["target"] = precision.target_summary(res, hours, q)
    if at_hours is not None:
        model = precision.MODEL_FE if fe_precision else precision.MODEL_FAST
        out["at_hours"] = precision.at_hours_summary(res, at_hours, model)
    return out


def _duty_card(d: dict) -> str:
    rows = [[str(i + 1), fmt(b["input_torque_n_mm"]), fmt(b["input_speed_rpm"]), fmt(b["time_share"]),
             esc(b["direction"]), fmt(b["life_hours_alone_p50"]), esc(b["limiting_flank_alone"])]
            for i, b in enumerate(d["bins"])]
    return ("<div class='card'><h3>Duty cycle</h3>"
            + _table(["bin", "torque [N mm]", "speed [1/min]", "time share", "direction", "life alone P50 [h]",
                      "limiting flank alone"], rows)
            + f"<p class='note'>{esc(d['rule'])}; mean input speed {fmt(d['mean_speed_rpm'])} 1/min.</p></div>")


def _target_card(t: dict) -> str:
    ok = t["pass"]
    verdict = (f"<p class='verdict {'ok' if ok else 'bad'}'><b>{'PASS' if ok else 'FAIL'}</b>: life "
               f"{t['quantile'].upper()} {'&ge;' if ok else '&lt;'} {fmt(t['hours'])} h</p>")
    rows = [("target", f"{fmt(t['hours'])} h at {t['quantile'].upper()}"),
            ("margin at P10", f"{fmt(t['margin_p10'], 3)} (life P10 {fmt(t['life_hours_p10'])} h)"),
            ("margin at P50", f"{fmt(t['margin_p50'], 3)} (life P50 {fmt(t['life_hours_p50'])} h)"),
            ("margin", esc(t["margin_definition"]))]
    return f"<div class='card'><h3>Target</h3>{verdict}{_kv(rows)}</div>"


def _at_hours_card(a: dict) -> str:
    rows = [[q.upper(), fmt(a[q]["max_wear_um"]), fmt(a[q]["backlash_increase_um"]),
             fmt(a[q]["transmission_error_um"])] for q in ("p50", "p10")]
    beyond = ("<p class='verdict bad'>beyond the life: the wear is extrapolated past the allowable depth</p>"
              if a["beyond_life"] else "")
    carrier = ""
    if a["p50"].get("carrier_backlash"):
        c50, c10 = a["p50"]["carrier_backlash"], a["p10"]["carrier_backlash"]
        carrier = (f"<p class='note'>Output (carrier) backlash increase, sun held, ring fixed: "
                   f"{fmt(c50['carrier_angle_arcmin'])} arcmin = {fmt(c50['carrier_circumferential_um'])} um at the "
                   f"planet centres (r = {fmt(c50['radius_mm'])} mm) at P50, {fmt(c10['carrier_angle_arcmin'])} arcmin "
                   f"at P10; from both meshes' normal backlash increases, (j_sp + j_pr) / (rb_sun + rb_ring) "
                   f"(docs/gears.md).</p>")
    return (f"<div class='card'><h3>State after {fmt(a['hours'])} h</h3>{beyond}"
            + _table(["", "max wear [um]", "backlash incr. [um]", "loaded TE [um]"], rows)
            + f"<p class='note'>Max wear: the deepest flank point; backlash increase (unloaded play) and loaded "
              f"transmission error (TE) {esc(a['direction'])}; TE from the {esc(a['model'])}.</p>{carrier}</div>")


def render_blocks(extras: dict) -> str:
    """The cards of ``report_extras`` (empty when there are none): the duty table full width, then the
    target and the state at H hours side by side."""
    duty = _duty_card(extras["duty"]) if "duty" in extras else ""
    pair = [f(extras[k]) for k, f in (("target", _target_card), ("at_hours", _at_hours_card)) if k in extras]
    if not duty and not pair:
        return ""
    return "<h2>Requirements</h2>" + duty + (f"<div class='grid'>{''.join(pair)}</div>" if pair else "")


def precision_figure(at_hours: dict):
    """Max wear, backlash increase and transmission error against hours (a ``ReportFigure``, SVG)."""
    import numpy as np

    from lifepredict.report.plots import svg_figure
    from lifepredict.report.svgplot import Panel, figure_svg

    c = at_hours["curves"]
    ax = Panel("operating hours", "um", "Wear and precision against hours (P50)")
    for key, label in (("max_wear_um", "max flank wear"), ("backlash_increase_um", "backlash increase"),
                       ("transmission_error_um", f"loaded TE ({at_hours['model']})")):
        color = ax.line(c["hours"], c[key], label=label)
        ax.points(c["hours"], c[key], color=color, size=2.5)
    bx = Panel("position on the active flank (0: smallest radius, 1: largest)", "wear depth [um]",
               f"Flank wear profiles after {at_hours['hours']:g} h (P50)", legend="upper right")
    for st in at_hours["p50"]["stages"]:
        for prof in st["profiles"]:
            r = np.asarray(prof["radius_mm"])
            bx.line((r - r[0]) / (r[-1] - r[0]), prof["wear_um"], label=f"{prof['flank']} ({st['stage']})")
    svg = figure_svg([ax, bx], 9.6, 3.4, left_in=0.7, right_in=0.15, bottom_in=0.6, top_in=0.35, gap_in=0.8)
    return svg_figure("precision_vs_hours", "Wear, backlash and transmission error against hours", svg,
                        "Left: deepest flank wear, backlash increase (normal, along the line of action) and loaded "
                        f"transmission error of the worn flanks from 0 to {at_hours['hours']:g} h at the P50 kD. "
                        "Right: the wear profile of every loaded flank at that time along its active profile (radius "
                        "scaled from the smallest to the largest loaded radius; the radii are in report.json).")
