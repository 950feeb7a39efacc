"""compare.html: designs side by side in the report page's style (lifepredict.report.html as it is).

The payload is compare.json (``lifepredict.design.compare.run_compare``); this module only renders.
"""
from __future__ import annotations

from lifepredict.report.family import notes_list
from lifepredict.report.html import _table, esc, fmt, page_shell


def _cell(v, sig: int = 4) -> str:
    return "&mdash;" if v is None else fmt(v, sig)


def _carrier_cell(c: dict | None) -> str:
    """A planetary's carrier backlash increase (``gears.precision.carrier_backlash``): the angle, and the
    arc at the planet centres; a dash for a pair (no carrier)."""
    if not c:
        return "&mdash;"
    return f"{fmt(c['carrier_angle_arcmin'], 3)} ({fmt(c['carrier_circumferential_um'], 3)} um at the planets)"


def _column(d: dict) -> list:
    """One design's cells, in the order of ``ROWS``."""
    t, a, lim = d["target"] or {}, d["at_target"] or {}, d["limiting"]
    lh = d["life_hours"]
    verdict = "&mdash;" if not t else (f"<b>{'PASS' if t['pass'] else 'FAIL'}</b> ({fmt(t['hours'])} h at "
                                       f"{t['quantile'].upper()})")
    return [f"{fmt(lh['p10'], 3)} / {fmt(lh['p50'], 3)} / {fmt(lh['p90'], 3)}", verdict,
            _cell(t.get("margin_p10"), 3), _cell(t.get("margin_p50"), 3),
            esc(f"{lim['flank']}, r = {lim['flank_position_mm']:.4g} mm"),
            f"{100 * d['window_share_inside']:.1f} %" + (" (EXTRAPOLATED)" if d["extrapolated"] else ""),
            esc(d["method"]["words"]), _cell(d["volume_mm3"]), _cell(a.get("max_wear_um")),
            _cell(a.get("backlash_increase_um")), _carrier_cell(a.get("carrier_backlash")),
            _cell(a.get("transmission_error_um")),
            "MATERIAL MISMATCH" if d.get("material_mismatch") else "&mdash;"]


ROWS = ("life P10 / P50 / P90 [h]", "target", "margin P10", "margin P50", "limiting point", "window share inside",
        "method", "stage volume [mm^3]", "max wear at target [um]", "backlash increase at target [um]",
        "output (carrier) backlash increase at target [arcmin]", "loaded TE at target [um]", "calibration material")


def render_compare(payload: dict) -> str:
    """compare.html: one column per design, one row per quantity."""
    cols = [_column(d) for d in payload["designs"]]
    rows = [[esc(name)] + [c[k] for c in cols] for k, name in enumerate(ROWS)]
    head = [""] + [esc(d["name"]) for d in payload["designs"]]
    cal = payload["calibration"]
    body = ("<div class='card'><h3>Comparison</h3>" + _table(head, rows) +
            "<p class='note'>Margin = life / target (&ge; 1 meets it). Wear, backlash increase (normal, along the "
            "line of action) and loaded transmission error at the target hours, P50, from the fast model's "
            "compliance. EXTRAPOLATED: the limiting point lies outside the calibration window (life forced). "
            f"Calibration kD = {fmt(cal['kd'])} mm^3/(N mm) ({esc(cal['source'])}).</p></div>"
            + (notes_list(payload["warnings"]) if payload.get("warnings") else ""))
    fails = [d["name"] for d in payload["designs"] if (d["target"] or {}).get("pass") is False]
    tag, cls = (f"{len(fails)} MISS THE TARGET", "bad") if fails else ("SIDE BY SIDE", "ok")
    sub = f"{len(payload['designs'])} designs &middot; one column each"
    return page_shell("Designs side by side", "Designs side by side", sub, tag, cls, body,
                      payload.get("provenance"), "compare.json")
