"""The page family's skeleton and pieces, shared by report.html, design.html and compare.html:
``page_shell(title, heading, subtitle, tag, tag_cls, body, provenance, data_file)`` (CSS, header with
the verdict tag, the run card of ``provenance_card``, footer), ``card``, ``kv_table``, ``data_table``,
``figure_html``, ``notes_list``, ``fmt``, and ``METHOD_WORDS`` / ``method_words``, the one source of
method names for pages and console. ``lifepredict.report.html`` re-exports them.
"""
from __future__ import annotations

import html as _html
import math


#: Print-friendly, no web fonts, no external resources.
CSS = """
:root { --ink:#1d2733; --muted:#5b6775; --line:#d9dee5; --bg:#f4f6f9; --card:#fff; --accent:#1f4e79;
        --ok:#1e7b34; --ok-bg:#e7f5ea; --bad:#b3261e; --bad-bg:#fdecea; --warn:#8a5300; --warn-bg:#fff4e0; }
* { box-sizing: border-box; }
html { background: var(--bg); }
body { margin: 0; color: var(--ink); font: 15px/1.45 system-ui, -apple-system, "Segoe UI", Roboto,
       "Helvetica Neue", Arial, sans-serif; }
main { max-width: 1120px; margin: 0 auto; padding: 24px 28px 40px; }
header.top { display: flex; justify-content: space-between; align-items: flex-end; gap: 16px;
             border-bottom: 3px solid var(--accent); padding-bottom: 10px; margin-bottom: 16px; }
h1 { margin: 0; font-size: 26px; letter-spacing: -0.01em; }
.sub { margin: 4px 0 0; color: var(--muted); }
h2 { font-size: 19px; margin: 28px 0 10px; color: var(--accent); border-bottom: 1px solid var(--line);
     padding-bottom: 4px; }
h3 { font-size: 14px; margin: 0 0 8px; text-transform: uppercase; letter-spacing: .04em; color: var(--muted); }
.card { background: var(--card); border: 1px solid var(--line); border-radius: 8px; padding: 16px 18px;
        margin: 0 0 14px; box-shadow: 0 1px 2px rgba(0,0,0,.04); }
.grid { display: grid; grid-template-columns: repeat(auto-fit, minmax(300px, 1fr)); gap: 14px; }
.grid { margin: 0 0 14px; }
.grid > .card { margin: 0; }
.grid.summary { grid-template-columns: 1.3fr 1fr 1fr; }
@media (max-width: 980px) { .grid.summary { grid-template-columns: 1fr; } }
.banner { border-radius: 8px; padding: 12px 16px; margin: 0 0 14px; font-weight: 500; }
.banner.bad { background: var(--bad-bg); color: var(--bad); border: 2px solid var(--bad); }
.banner.ok { background: var(--ok-bg); color: var(--ok); border: 1px solid var(--ok); }
.tag { display: inline-block; border-radius: 4px; padding: 2px 9px; font-size: 13px; font-weight: 700;
       letter-spacing: .05em; }
.tag.bad { background: var(--bad); color: #fff; }
.tag.ok { background: var(--ok); color: #fff; }
.life-main { font-size: 34px; font-weight: 700; line-height: 1.1; margin: 2px 0 2px; }
.life-main small { font-size: 15px; font-weight: 400; color: var(--muted); }
.note { color: var(--muted); font-size: 13px; margin: 6px 0 0; }
.verdict { border-radius: 6px; padding: 10px 12px; font-weight: 600; margin: 0 0 8px; }
.verdict.ok { background: var(--ok-bg); color: var(--ok); }
.verdict.bad { background: var(--bad-bg); color: var(--bad); }
.verdict.warn { background: var(--warn-bg); color: var(--warn); }
.tag.warn { background: var(--warn); color: #fff; }
.banner.warn { background: var(--warn-bg); color: var(--warn); border: 1px solid var(--warn); }
code.hash { word-break: break-all; font-size: 11px; }
table { border-collapse: collapse; width: 100%; font-size: 14px; }
th, td { text-align: left; padding: 5px 8px; border-bottom: 1px solid var(--line); vertical-align: top; }
thead th { background: #eef2f7; font-weight: 600; border-bottom: 2px solid var(--line); }
tbody th { font-weight: 500; color: var(--muted); white-space: nowrap; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
tr.current td, tr.current th { background: #fff8d6; }
tr.group th { color: var(--accent); font-weight: 600; padding-top: 12px; border-bottom: 1px solid var(--accent); }
table.kv th { width: 40%; white-space: normal; }
.summary table.kv th { width: 1%; white-space: nowrap; padding-right: 14px; }
.nw { white-space: nowrap; }
.scroll { overflow-x: auto; }
ul.plain { margin: 0; padding-left: 20px; }
ul.plain li { margin: 3px 0; }
ul.warnings li { margin: 5px 0; padding: 6px 10px; list-style: none; background: var(--warn-bg);
                 border-left: 4px solid #e0a030; border-radius: 3px; }
ul.warnings li.x { background: var(--bad-bg); border-left-color: var(--bad); }
ul.warnings { padding: 0; margin: 0; }
figure { background: var(--card); border: 1px solid var(--line); border-radius: 8px; margin: 0 0 16px;
         padding: 12px; }
figure img { display: block; max-width: 100%; height: auto; margin: 0 auto; }
figcaption { color: var(--ink); font-size: 14px; margin-top: 8px; border-top: 1px solid var(--line);
             padding-top: 8px; }
figcaption b { color: var(--accent); }
code { font-family: ui-monospace, SFMono-Regular, Menlo, Consolas, monospace; font-size: 13px;
       background: #eef2f7; padding: 0 4px; border-radius: 3px; }
footer { color: var(--muted); font-size: 12px; margin-top: 28px; border-top: 1px solid var(--line);
         padding-top: 8px; }
@media print {
  html, body { background: #fff; font-size: 10pt; }
  main { max-width: none; padding: 0; }
  .card, figure { box-shadow: none; break-inside: avoid; page-break-inside: avoid; }
  h2 { break-after: avoid; page-break-after: avoid; }
  .banner, .verdict, .tag, tr.current td, thead th, ul.warnings li { -webkit-print-color-adjust: exact;
                                                                      print-color-adjust: exact; }
  .scroll { overflow: visible; }
  .grid { grid-template-columns: 1fr; }
  .grid.summary { grid-template-columns: 1fr 1fr; }
  .grid.summary > .card:last-child { grid-column: 1 / -1; }
  @page { margin: 14mm; }
}
"""


#: THE words of each life method (report.json ``method``, design rows ``method``): every page and the
#: console print these, never a second spelling.
METHOD_WORDS = {"surrogate": "gear wear surrogate (FE-trained, theory §8.11)",
                "giwm": "direct simulation (Winkler path)", "direct": "direct simulation (Winkler path)",
                "fe": "direct FE flank wear simulation (tooth-pair FE)",
                "scaled": "scaled Winkler model (one direct simulation per geometry, exact scaling)",
                "report": "what report runs (gear wear surrogate inside its envelope, direct simulation outside)"}


def method_words(method: str) -> str:
    """The words of a method key (``METHOD_WORDS``); a fallback model's ``scaled (...)`` keeps its detail."""
    key = str(method).split(" ", 1)[0]
    rest = str(method)[len(key):]
    return METHOD_WORDS.get(key, str(method)) + (rest if key in METHOD_WORDS else "")


def life_method(method: dict) -> str:
    """The words of the method a report's life comes from (report.json ``method``)."""
    if method.get("extrapolation") == "surrogate":
        return METHOD_WORDS["surrogate"]
    return METHOD_WORDS["fe" if method.get("wear") == "fe" else "giwm"]


def esc(x) -> str:
    return _html.escape(str(x), quote=True)


def fmt(x, sig: int = 4, zeros: bool = False) -> str:
    """A number for people: ``sig`` significant digits, thin-space thousands, 10^n when tiny/huge.

    Returns HTML (the exponent is a <sup>); None -> an em dash, bools -> yes/no. ``zeros``
    keeps trailing zeros (0.810, not 0.81) where numbers stand side by side.
    """
    if x is None:
        return "&mdash;"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return f"{x:,}".replace(",", "&#8239;")
    x = float(x)
    if not math.isfinite(x):
        return esc(x)
    if x == 0.0:
        return "0"
    ax = abs(x)
    if 1e-3 <= ax < 10 ** sig:
        return f"{x:#.{sig}g}".rstrip(".") if zeros else f"{x:.{sig}g}"
    if 10 ** sig <= ax < 1e7:     # round to sig digits, keep it an integer people can read
        return f"{float(f'{x:.{sig}g}'):,.0f}".replace(",", "&#8239;")
    mant, exp = f"{x:.{sig - 1}e}".split("e")
    mant = mant.rstrip("0").rstrip(".")
    return f"<span class='nw'>{mant}&#8239;&times;&#8239;10<sup>{int(exp)}</sup></span>"


def fmt_range(pair, unit: str = "", sig: int = 4) -> str:
    """lo-hi of a range (a one-value sequence is that value: a limiting point on new flanks only)."""
    v = list(pair)
    lo, hi = v[0], v[-1]
    u = f"&nbsp;{unit}" if unit else ""
    if lo == hi:
        return f"<span class='nw'>{fmt(lo, sig)}{u}</span>"
    return f"<span class='nw'>{fmt(lo, sig)}&ndash;{fmt(hi, sig)}{u}</span>"


def pct(x) -> str:
    return f"{100 * x:.1f}&nbsp;%"


def _kv(rows) -> str:
    body = "".join(f"<tr><th>{k}</th><td>{v}</td></tr>" for k, v in rows)
    return f"<table class='kv'><tbody>{body}</tbody></table>"


def _table(header, rows, num_from: int = 1, row_class=None) -> str:
    """Rows: first cell a row label, the rest values (right-aligned from column ``num_from``)."""
    th = "".join(f"<th class='num'>{h}</th>" if i >= num_from else f"<th>{h}</th>" for i, h in enumerate(header))
    out = []
    for r, row in enumerate(rows):
        if isinstance(row, str):      # a group heading across the table
            out.append(f"<tr class='group'><th colspan='{len(header)}'>{row}</th></tr>")
            continue
        cls = f" class='{row_class(r)}'" if row_class and row_class(r) else ""
        cells = "".join((f"<td class='num'>{c}</td>" if i >= num_from else f"<th>{c}</th>") for i, c in
                        enumerate(row))
        out.append(f"<tr{cls}>{cells}</tr>")
    return f"<div class='scroll'><table><thead><tr>{th}</tr></thead><tbody>{''.join(out)}</tbody></table></div>"


def card(title: str, inner: str) -> str:
    """A titled card (``title`` plain text, ``inner`` HTML)."""
    return f"<div class='card'><h3>{esc(title)}</h3>{inner}</div>"


def kv_table(rows) -> str:
    """A two-column table of (label HTML, value HTML)."""
    return _kv(rows)


def data_table(header, rows, num_from: int = 1, row_class=None) -> str:
    """A table with a header (HTML cells), rows of HTML cells (a str row: a group heading)."""
    return _table(header, rows, num_from, row_class)


def notes_list(lines, title: str = "Warnings") -> str:
    """The warnings section: one item each (EXTRAPOLATED / REFUSED lines in red)."""
    return _warnings(lines).replace("<h2>Warnings</h2>", f"<h2>{esc(title)}</h2>", 1)


def figure_html(number: int, key: str, title: str, image_base64: str, caption: str, mime: str = "image/png") -> str:
    """One numbered figure with its caption (the image inline, of media type ``mime``)."""
    return (f"<figure id='{esc(key)}'><img alt='{esc(title)}' src='data:{mime};base64,{image_base64}'>"
            f"<figcaption><b>Figure {number}. {esc(title)}.</b> {esc(caption)}</figcaption></figure>")


def provenance_card(prov: dict | None) -> str:
    """The run card: lifepredict version, date, sha256 of every input, the methods in words
    (``lifepredict.versions.run_provenance``)."""
    if not prov:
        return ""
    rows = [("lifepredict", esc(prov.get("lifepredict"))), ("date (UTC)", esc(prov.get("date")))]
    for inp in prov.get("inputs") or []:
        rows.append((f"{esc(inp['role'])}", f"<code>{esc(inp['name'])}</code><br>sha256 "
                                            f"<code class='hash'>{esc(inp['sha256'])}</code>"))
    for i, m in enumerate(prov.get("methods") or []):
        rows.append(("method" if i == 0 else "", esc(m)))
    return card("Run", _kv(rows))


def page_shell(title: str, heading: str, subtitle: str, tag: str, tag_cls: str, body: str,
               provenance: dict | None = None, data_file: str = "report.json") -> str:
    """THE page skeleton of the family: header (``heading``, ``subtitle`` HTML, the verdict tag),
    ``body``, the run card (``provenance_card``) and the footer naming ``data_file``."""
    header = (f"<header class='top'><div><h1>{esc(heading)}</h1><p class='sub'>{subtitle}</p></div>"
              f"<span class='tag {tag_cls}'>{esc(tag)}</span></header>")
    run = f"<h2>Run</h2>{provenance_card(provenance)}" if provenance else ""
    return ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            "<meta name='viewport' content='width=device-width, initial-scale=1'>"
            f"<title>{esc(title)}</title><style>{CSS}</style></head><body><main>{header}{body}{run}"
            "<footer>Written by lifepredict (dry-sliding wear life of micro-gears). Equation and section "
            "numbers refer to docs/theory.md of the lifepredict repository. The numbers on this page are "
            f"those of {esc(data_file)} next to it.</footer></main></body></html>")


def verdict_words(inside: bool, share_inside: float | None) -> tuple[str, str]:
    """(css class, sentence) of the window verdict, consistent with the share of flank points inside:
    a limiting point inside with flank points outside is said so, never "rests on measured behaviour"."""
    if not inside:
        return "bad", ("Outside the tested window: the wear coefficient was not measured at the limiting "
                       "point's pressure/sliding speed.")
    if share_inside is None or share_inside >= 1.0:
        return "ok", "Inside the tested window: every flank point, the limiting one too, lies where kD was measured."
    return "warn", (f"Limiting point inside the tested window, but {100 * (1 - share_inside):.1f} % of the flank "
                    "points lie outside it: the life rests on measured wear behaviour at the limiting point; "
                    "the wear computed elsewhere on the flanks is an extrapolation.")


def _warnings(warnings) -> str:
    if not warnings:
        return "<h2>Warnings</h2><div class='card'>none</div>"
    li = "".join(f"<li class='{'x' if w.startswith(('EXTRAPOLATED', 'REFUSED')) else ''}'>{esc(w)}</li>"
                 for w in warnings)
    return f"<h2>Warnings</h2><ul class='warnings'>{li}</ul>"
