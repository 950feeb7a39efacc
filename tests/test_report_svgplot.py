"""The report's SVG plots (lifepredict.report.svgplot): ticks, the data-to-pixel map, and the document.

The figures are read back from the SVG itself: each polyline's points, inverted through the axes box (its
clip rectangle) and the panel's limits, must give the data again. Points are written to 0.01 px, so the
data come back within 0.005 px / box size (in px) of the axis range; the tests allow 0.0051 px for the
float round-off of the map itself (1e-13 px on these boxes).
"""
from __future__ import annotations

import math
from xml.etree import ElementTree

import numpy as np
import pytest

from lifepredict.report.svgplot import Panel, figure_svg, log_ticks, nice_ticks, tick_label

SVG = "{http://www.w3.org/2000/svg}"


@pytest.mark.parametrize("lo, hi", [(0.0, 1.0), (-3.2, 7.9), (0.851, 1.003), (0.0, 8.4e6), (1e-7, 3.3e-7),
                                    (-750.0, 620.0), (2.64, 2.83)])
def test_nice_ticks_cover_the_range_in_round_steps(lo, hi):
    t = nice_ticks(lo, hi)
    step = np.diff(t)
    assert np.allclose(step, step[0], rtol=1e-9)                       # evenly spaced
    mant = step[0] / 10.0 ** math.floor(math.log10(step[0]))
    assert any(math.isclose(mant, m, rel_tol=1e-9) for m in (1.0, 2.0, 5.0))
    assert t[0] <= lo + 1e-12 and t[-1] >= hi - 1e-12                  # cover the data
    assert 3 <= len(t) - 1 <= 10                                       # about five intervals
    assert np.allclose(t / step[0], np.round(t / step[0]), atol=1e-9)  # multiples of the step


def test_log_ticks_are_decades_and_within_two_decades_also_2_and_5():
    assert np.allclose(log_ticks(3e-6, 2.0), 10.0 ** np.arange(-6, 2))   # the decades around the range
    t = log_ticks(150.0, 900.0)
    assert np.allclose(t, [200.0, 500.0])
    assert tick_label(1e-3, True) == "10<tspan dy='-4' font-size='70%'>-3</tspan>"
    assert tick_label(2.5e6, False, 6) == "2.5" and tick_label(-0.5, False) == "\u22120.5"


def _boxes_and_lines(svg: str):
    root = ElementTree.fromstring(svg)
    clips = [c.find(SVG + "rect") for c in root.iter(SVG + "clipPath")]
    boxes = [tuple(float(r.get(k)) for k in ("x", "y", "width", "height")) for r in clips]
    groups = [g for g in root.iter(SVG + "g") if g.get("clip-path")]
    lines = [[np.array([[float(v) for v in p.split(",")] for p in pl.get("points").split()])
              for pl in g.iter(SVG + "polyline")] for g in groups]
    return root, boxes, lines


@pytest.mark.parametrize("xlog, ylog", [(False, False), (True, True), (False, True)])
def test_a_line_reads_back_from_the_svg(xlog, ylog):
    x = np.logspace(-2, 3, 40) if xlog else np.linspace(-4.0, 9.0, 40)
    y = np.exp(0.3 * np.arange(40)) if ylog else np.sin(np.arange(40) / 5.0)
    a, b = Panel("x", "y", xlog=xlog, ylog=ylog), Panel("x2", "y2")
    a.line(x, y, label="curve")
    b.line([0.0, 1.0], [0.0, 2.0])
    root, boxes, lines = _boxes_and_lines(figure_svg([a, b], 9.0, 3.4, "two panels", gap_in=0.9))
    assert len(boxes) == 2 and boxes[0][0] + boxes[0][2] < boxes[1][0]   # side by side, apart
    (left, top, w, h), pts = boxes[0], lines[0][0]

    def back(u, lim, log):
        lo, hi = (math.log10(lim[0]), math.log10(lim[1])) if log else lim
        v = lo + u * (hi - lo)
        return 10.0 ** v if log else v, hi - lo

    xb, xr = back((pts[:, 0] - left) / w, a.limits("x"), xlog)
    yb, yr = back(1.0 - (pts[:, 1] - top) / h, a.limits("y"), ylog)
    fx = np.log10(xb) - np.log10(x) if xlog else xb - x
    assert np.max(np.abs(fx)) <= 0.0051 / w * xr
    assert np.max(np.abs((np.log10(yb) - np.log10(y)) if ylog else (yb - y))) <= 0.0051 / h * yr
    texts = ["".join(t.itertext()) for t in root.iter(SVG + "text")]
    assert "two panels" in texts and "curve" in texts and "x2" in texts


def test_nan_breaks_a_line_and_a_log_axis_drops_what_it_cannot_show():
    a = Panel("x", "y", ylog=True)
    a.line([1.0, 2.0, 3.0, 4.0, 5.0, 6.0], [1.0, 2.0, np.nan, 3.0, -1.0, 5.0])
    _, _, lines = _boxes_and_lines(figure_svg([a], 6.0, 3.8))
    assert [len(p) for p in lines[0]] == [2]   # 1-2 drawn; 3 and 5 are single points between gaps: no segment
    b = Panel("x", "y")
    b.line([0.0, 1.0, 2.0, 3.0, 4.0], [0.0, 1.0, np.nan, 3.0, 4.0])
    _, _, lines = _boxes_and_lines(figure_svg([b], 6.0, 3.8))
    assert [len(p) for p in lines[0]] == [2, 2]


def test_a_large_axis_factors_out_its_power_of_ten():
    a = Panel("cycles", "wear")
    a.line([0.0, 8.4e6], [0.0, 5.0])
    root = ElementTree.fromstring(figure_svg([a], 6.4, 3.8))
    texts = ["".join(t.itertext()) for t in root.iter(SVG + "text")]
    assert "cycles (\u00d7106)" in texts            # "x 10^6" (the exponent a superscript tspan)
    assert {"0", "2", "4", "6", "8"} <= set(texts)
