"""Line, band and scatter plots written straight to SVG for the lifetime report's figures.

Why not matplotlib here: a report on the gear surrogate has 2 s (issue 22), and importing matplotlib's
figure module and drawing the five figures took 1.5-2.5 s of it (benchmarks/bench_report_surrogate.py),
most of it measuring text the browser sets anyway. These figures need little: linear and log axes with
nice ticks, polylines, a band between two curves, markers, reference lines, a legend. The SVG keeps text
as text. The design page and the GIWM plot stay on matplotlib (PNG).

``Panel`` collects what one axes box shows; ``figure_svg(panels, ...)`` lays the panels out in a row at
fixed margins and returns the SVG document. Coordinates: data -> pixels by ``Panel.scale`` (log10 on a
log axis); values a log axis cannot show (<= 0) and NaN are left out (a polyline breaks there).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from html import escape

import numpy as np

#: matplotlib's default colour cycle (tab10), so the figures look like the rest of the product's
COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22",
          "#17becf")
DASHES = {"-": None, "--": "6 3", ":": "1.5 2.5", "-.": "6 2 1.5 2"}
FONT = "font-family='DejaVu Sans, Arial, Helvetica, sans-serif'"


def nice_ticks(lo: float, hi: float, target: int = 5) -> np.ndarray:
    """Ticks at multiples of 1, 2 or 5 x 10^k covering [lo, hi] with about ``target`` intervals."""
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo:
        return np.array([lo])
    raw = (hi - lo) / target
    mag = 10.0 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1.0, 2.0, 5.0, 10.0) if m * mag >= raw * (1 - 1e-9))
    k0, k1 = math.floor(lo / step + 1e-9), math.ceil(hi / step - 1e-9)
    return np.arange(k0, k1 + 1) * step


def log_ticks(lo: float, hi: float) -> np.ndarray:
    """Decades 10^k covering [lo, hi] (lo > 0); within less than two decades, 2 and 5 x 10^k too."""
    k0, k1 = math.floor(math.log10(lo) + 1e-9), math.ceil(math.log10(hi) - 1e-9)
    if k1 - k0 >= 2:
        step = max(1, math.ceil((k1 - k0) / 8))
        return 10.0 ** np.arange(k0, k1 + 1, step)
    t = np.array([m * 10.0 ** k for k in range(k0, k1 + 1) for m in (1, 2, 5)])
    return t[(t >= lo * (1 - 1e-9)) & (t <= hi * (1 + 1e-9))]


def tick_label(v: float, log: bool, scale_exp: int = 0) -> str:
    """A tick's text (SVG): 10 with a superscript on a log decade, else the shortest round figure of
    v / 10^scale_exp."""
    if log:
        k = math.log10(v)
        if abs(k - round(k)) < 1e-9:
            return f"10<tspan dy='-4' font-size='70%'>{int(round(k))}</tspan>"
    s = f"{v / 10.0 ** scale_exp:.6g}"
    return "0" if s in ("-0", "0") else s.replace("-", "\u2212")


@dataclass
class Panel:
    """One axes box: its labels and scales, and what is drawn in it (``line``, ``band``, ``points``,
    ``hline``, ``vline``, ``rect``), in order; ``legend`` is a corner ("upper left", "lower right", ...)
    or None."""

    xlabel: str
    ylabel: str
    title: str = ""
    xlog: bool = False
    ylog: bool = False
    legend: str | None = "upper left"
    items: list = field(default_factory=list)

    def _next_color(self) -> str:
        return COLORS[sum(1 for it in self.items if it.get("cycle")) % len(COLORS)]

    def line(self, x, y, label=None, color=None, ls="-", lw=1.5) -> str:
        c = color or self._next_color()
        self.items.append({"kind": "line", "x": np.asarray(x, float), "y": np.asarray(y, float), "label": label,
                           "color": c, "ls": ls, "lw": lw, "cycle": color is None})
        return c

    def band(self, x_lo, x_hi, y, color, alpha=0.25, label=None) -> None:
        """The region between two curves x_lo(y) and x_hi(y) (matplotlib's fill_betweenx)."""
        self.items.append({"kind": "band", "x": np.asarray(x_lo, float), "x2": np.asarray(x_hi, float),
                           "y": np.asarray(y, float), "color": color, "alpha": alpha, "label": label})

    def points(self, x, y, label=None, color=None, size=2.5, marker="o") -> str:
        c = color or self._next_color()
        self.items.append({"kind": "points", "x": np.atleast_1d(np.asarray(x, float)),
                           "y": np.atleast_1d(np.asarray(y, float)), "label": label, "color": c, "size": size,
                           "marker": marker, "cycle": color is None})
        return c

    def hline(self, y, color="#000", ls="--", lw=1.0, label=None) -> None:
        self.items.append({"kind": "hline", "v": float(y), "color": color, "ls": ls, "lw": lw, "label": label})

    def vline(self, x, color="#808080", ls="--", lw=1.0, label=None) -> None:
        self.items.append({"kind": "vline", "v": float(x), "color": color, "ls": ls, "lw": lw, "label": label})

    def rect(self, x0, x1, y0, y1, color="g", lw=2.0, label=None) -> None:
        self.items.append({"kind": "rect", "x": np.array([x0, x1], float), "y": np.array([y0, y1], float),
                           "color": color, "lw": lw, "label": label})

    # ---- scales -------------------------------------------------------------------------------------
    def _values(self, axis: str) -> np.ndarray:
        keys = ("x", "x2") if axis == "x" else ("y",)
        vals = [np.ravel(it[k]) for it in self.items for k in keys if k in it]
        vals += [[it["v"]] for it in self.items if it["kind"] == ("vline" if axis == "x" else "hline")]
        v = np.concatenate(vals) if vals else np.array([0.0, 1.0])
        v = v[np.isfinite(v)]
        return v[v > 0] if (self.xlog if axis == "x" else self.ylog) else v

    def limits(self, axis: str) -> tuple[float, float]:
        """Data limits of an axis with a 5 % margin (of decades on a log axis)."""
        v, log = self._values(axis), self.xlog if axis == "x" else self.ylog
        if v.size == 0:
            return (1.0, 10.0) if log else (0.0, 1.0)
        lo, hi = (np.log10(v.min()), np.log10(v.max())) if log else (float(v.min()), float(v.max()))
        pad = 0.05 * (hi - lo) if hi > lo else (0.5 if log else max(abs(lo), 1.0) * 0.05)
        lo, hi = lo - pad, hi + pad
        return (10.0 ** lo, 10.0 ** hi) if log else (lo, hi)


class _Frame:
    """Data -> pixel transform of a panel placed at (left, top, width, height) pixels."""

    def __init__(self, panel: Panel, left, top, width, height):
        self.p, self.box = panel, (left, top, width, height)
        self.xl, self.yl = panel.limits("x"), panel.limits("y")

    def _t(self, v, lim, log):
        v = np.asarray(v, float)
        if log:
            with np.errstate(divide="ignore", invalid="ignore"):
                v = np.where(v > 0, np.log10(v), np.nan)
            lim = (math.log10(lim[0]), math.log10(lim[1]))
        return (v - lim[0]) / (lim[1] - lim[0])

    def px(self, x):
        left, _, w, _ = self.box
        return left + w * self._t(x, self.xl, self.p.xlog)

    def py(self, y):
        _, top, _, h = self.box
        return top + h * (1.0 - self._t(y, self.yl, self.p.ylog))


def _dash(ls: str) -> str:
    d = DASHES.get(ls)
    return f" stroke-dasharray='{d}'" if d else ""


def _polyline(xs, ys, color, ls, lw) -> str:
    ok = np.isfinite(xs) & np.isfinite(ys)
    out = []
    for seg in np.split(np.arange(xs.size), np.flatnonzero(~ok)):
        seg = seg[ok[seg]]
        if seg.size >= 2:
            pts = " ".join(f"{a:.2f},{b:.2f}" for a, b in zip(xs[seg], ys[seg]))
            out.append(f"<polyline points='{pts}' fill='none' stroke='{color}' stroke-width='{lw}'"
                       f" stroke-linejoin='round'{_dash(ls)}/>")
    return "".join(out)


def _marker(x, y, color, size, marker) -> str:
    if marker == "*":
        ang = np.pi / 2 + np.arange(10) * np.pi / 5
        r = np.where(np.arange(10) % 2 == 0, size, size * 0.42)
        pts = " ".join(f"{x + a:.2f},{y - b:.2f}" for a, b in zip(r * np.cos(ang), r * np.sin(ang)))
        return f"<polygon points='{pts}' fill='{color}'/>"
    return f"<circle cx='{x:.2f}' cy='{y:.2f}' r='{size:.2f}' fill='{color}'/>"


def _items_svg(f: _Frame) -> list[str]:
    left, top, w, h = f.box
    out = []
    for it in f.p.items:
        k, c = it["kind"], it["color"]
        if k == "line":
            out.append(_polyline(f.px(it["x"]), f.py(it["y"]), c, it["ls"], it["lw"]))
        elif k == "band":
            xa, xb, yy = f.px(it["x"]), f.px(it["x2"]), f.py(it["y"])
            ok = np.isfinite(xa) & np.isfinite(xb) & np.isfinite(yy)
            if ok.sum() >= 2:
                pts = np.concatenate([np.c_[xa[ok], yy[ok]], np.c_[xb[ok], yy[ok]][::-1]])
                out.append(f"<polygon points='{' '.join(f'{a:.2f},{b:.2f}' for a, b in pts)}' fill='{c}'"
                           f" fill-opacity='{it['alpha']}' stroke='none'/>")
        elif k == "points":
            xs, ys = f.px(it["x"]), f.py(it["y"])
            ok = np.isfinite(xs) & np.isfinite(ys)
            out.append("".join(_marker(a, b, c, it["size"], it["marker"]) for a, b in zip(xs[ok], ys[ok])))
        elif k in ("hline", "vline"):
            if k == "hline":
                y = float(f.py(it["v"]))
                seg = (left, y, left + w, y) if math.isfinite(y) else None
            else:
                x = float(f.px(it["v"]))
                seg = (x, top, x, top + h) if math.isfinite(x) else None
            if seg:
                out.append(f"<line x1='{seg[0]:.2f}' y1='{seg[1]:.2f}' x2='{seg[2]:.2f}' y2='{seg[3]:.2f}'"
                           f" stroke='{c}' stroke-width='{it['lw']}'{_dash(it['ls'])}/>")
        elif k == "rect":
            xs, ys = f.px(it["x"]), f.py(it["y"])
            out.append(f"<rect x='{min(xs):.2f}' y='{min(ys):.2f}' width='{abs(xs[1] - xs[0]):.2f}'"
                       f" height='{abs(ys[1] - ys[0]):.2f}' fill='none' stroke='{c}' stroke-width='{it['lw']}'/>")
    return out


def _axis_svg(f: _Frame, fs: float) -> list[str]:
    """Frame, grid, ticks with labels and the axis labels of a panel."""
    left, top, w, h = f.box
    out = [f"<rect x='{left}' y='{top}' width='{w}' height='{h}' fill='none' stroke='#333' stroke-width='0.8'/>"]
    for axis in ("x", "y"):
        log, lim = (f.p.xlog, f.xl) if axis == "x" else (f.p.ylog, f.yl)
        ticks = log_ticks(*lim) if log else nice_ticks(*lim)
        ticks = ticks[(ticks >= lim[0] - 1e-12 * abs(lim[0])) & (ticks <= lim[1] + 1e-12 * abs(lim[1]))]
        big = max((abs(t) for t in ticks), default=0.0)
        exp = 0 if log or big == 0 or 1e-3 <= big < 1e4 else int(math.floor(math.log10(big)))
        for t in ticks:
            if axis == "x":
                x = float(f.px(t))
                out.append(f"<line x1='{x:.2f}' y1='{top}' x2='{x:.2f}' y2='{top + h}' stroke='#000' "
                           f"stroke-opacity='0.12'/><text x='{x:.2f}' y='{top + h + fs + 3}' "
                           f"text-anchor='middle'>{tick_label(t, log, exp)}</text>")
            else:
                y = float(f.py(t))
                out.append(f"<line x1='{left}' y1='{y:.2f}' x2='{left + w}' y2='{y:.2f}' stroke='#000' "
                           f"stroke-opacity='0.12'/><text x='{left - 4}' y='{y + fs * 0.35:.2f}' "
                           f"text-anchor='end'>{tick_label(t, log, exp)}</text>")
        suffix = f" (\u00d710<tspan dy='-4' font-size='70%'>{exp}</tspan><tspan dy='4'>)</tspan>" if exp else ""
        label = escape(f.p.xlabel if axis == "x" else f.p.ylabel) + suffix
        if not label:
            continue
        if axis == "x":
            out.append(f"<text x='{left + w / 2:.2f}' y='{top + h + 2.4 * fs + 6:.2f}' text-anchor='middle'>"
                       f"{label}</text>")
        else:
            x, y = left - 3.9 * fs - 6, top + h / 2
            out.append(f"<text transform='translate({x:.2f},{y:.2f}) rotate(-90)' text-anchor='middle'>"
                       f"{label}</text>")
    if f.p.title:
        for i, line in enumerate(f.p.title.split("\n")):
            n = f.p.title.count("\n")
            out.append(f"<text x='{left + w / 2:.2f}' y='{top - 6 - (n - i) * 1.2 * fs:.2f}' text-anchor='middle' "
                       f"font-size='{fs * 1.1:.1f}'>{escape(line)}</text>")
    return out


def _legend_svg(f: _Frame, fs: float) -> list[str]:
    entries = [it for it in f.p.items if it.get("label")]
    if not entries or not f.p.legend:
        return []
    left, top, w, h = f.box
    lf = fs * 0.8
    row, width = lf * 1.45, 26 + 0.56 * lf * max(len(it["label"]) for it in entries)
    bw, bh = width + 8, row * len(entries) + 6
    x0 = left + 6 if "left" in f.p.legend else left + w - bw - 6
    y0 = top + 6 if "upper" in f.p.legend else top + h - bh - 6
    out = [f"<rect x='{x0:.2f}' y='{y0:.2f}' width='{bw:.2f}' height='{bh:.2f}' fill='#fff' fill-opacity='0.85' "
           f"stroke='#ccc'/>"]
    for i, it in enumerate(entries):
        y = y0 + 3 + row * (i + 0.5)
        x = x0 + 4
        k, c = it["kind"], it["color"]
        if k in ("line", "hline", "vline", "rect"):
            ls = it.get("ls", "-")
            out.append(f"<line x1='{x:.2f}' y1='{y:.2f}' x2='{x + 20:.2f}' y2='{y:.2f}' stroke='{c}' "
                       f"stroke-width='{min(it['lw'], 2.0)}'{_dash(ls)}/>")
        elif k == "band":
            out.append(f"<rect x='{x:.2f}' y='{y - 3:.2f}' width='20' height='6' fill='{c}' "
                       f"fill-opacity='{it['alpha']}'/>")
        else:
            out.append(_marker(x + 10, y, c, min(it["size"], 5.0), it["marker"]))
        out.append(f"<text x='{x + 25:.2f}' y='{y + lf * 0.35:.2f}' font-size='{lf:.1f}'>{escape(it['label'])}</text>")
    return out


def figure_svg(panels: list[Panel], width_in: float, height_in: float, title: str = "", *, left_in=0.8,
               right_in=0.2, bottom_in=0.6, top_in=0.35, gap_in=0.0, font_px: float = 11.0) -> str:
    """An SVG document of ``panels`` side by side at fixed margins (inches, 96 px each), ``title`` above."""
    dpi = 96.0
    W, H = width_in * dpi, height_in * dpi
    n = len(panels)
    pw = (W - (left_in + right_in + (n - 1) * gap_in) * dpi) / n
    ph = H - (top_in + bottom_in) * dpi
    body = []
    for i, p in enumerate(panels):
        f = _Frame(p, left_in * dpi + i * (pw + gap_in * dpi), top_in * dpi, pw, ph)
        clip = f"c{i}"
        body.append(f"<clipPath id='{clip}'><rect x='{f.box[0]}' y='{f.box[1]}' width='{pw}' height='{ph}'/>"
                    f"</clipPath>")
        body += _axis_svg(f, font_px)
        body.append(f"<g clip-path='url(#{clip})'>" + "".join(_items_svg(f)) + "</g>")
        body += _legend_svg(f, font_px)
    if title:
        body.append(f"<text x='{W / 2:.2f}' y='{font_px * 1.5:.2f}' text-anchor='middle' font-size='{font_px * 1.25:.1f}'>"
                    f"{escape(title)}</text>")
    return (f"<?xml version='1.0' encoding='utf-8'?>\n<svg xmlns='http://www.w3.org/2000/svg' width='{W:.0f}' "
            f"height='{H:.0f}' viewBox='0 0 {W:.0f} {H:.0f}' {FONT} font-size='{font_px}' fill='#1d2733'>"
            f"<rect width='100%' height='100%' fill='#fff'/>" + "".join(body) + "</svg>")
