"""Figures shared by the report and the commands.

``plot_giwm_curves`` writes the GIWM pin-wear PNG of ``lifepredict giwm``/``demo`` (matplotlib, Agg);
``report_figures`` draws the lifetime report's five figures as SVG, each with its caption
(``lifepredict.report.svgplot``, no matplotlib); ``png_base64`` serves the design page, which still draws
with matplotlib.
"""
from __future__ import annotations

import base64
import io
import math
from dataclasses import dataclass

import numpy as np

from lifepredict.errors import InputError
from lifepredict.physics.kd_band import life_quantiles
from lifepredict.report.svgplot import COLORS, Panel, figure_svg


def plot_giwm_curves(labelled_curves, path, title: str | None = None) -> None:
    """Wear depth [um] and contact radius [um] against sliding distance [m], one line per curve."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for label, curve in labelled_curves:
        c = curve.thinned(max(1, len(curve) // 2000))     # a plot does not need 5e5 points
        # A Sarkar variant is drawn dashed in the colour of the curve before it (same load).
        variant = "Sarkar" in label and ax1.lines
        kw = dict(linestyle="--", color=ax1.lines[-1].get_color()) if variant else {}
        ax1.plot(c.distance_mm / 1e3, c.wear_depth_mm * 1e3, label=label, **kw)
        ax2.plot(c.distance_mm / 1e3, c.contact_radius_mm * 1e3, label=label, **kw)
    ax1.set_xlabel("sliding distance s [m]")
    ax1.set_ylabel("linear wear hw [um]")
    ax2.set_xlabel("sliding distance s [m]")
    ax2.set_ylabel("contact radius a [um]")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
    ax1.legend(fontsize=8)
    if title:
        fig.suptitle(title)
    save_figure(fig, path)


# ------------------------------------------------------------------ lifetime report figures
@dataclass(frozen=True)
class ReportFigure:
    """One figure of the lifetime report: a key (stable name), a title, the image as base64 (of media type
    ``mime``) and a caption that says what is shown and how to read it (plain text, escaped by the page)."""

    key: str
    title: str
    image_base64: str
    caption: str
    #: the image's media type: the report's figures are SVG (``svg_figure``), the design page's PNG
    mime: str = "image/svg+xml"


def png_base64(fig, dpi: int = 110) -> str:
    """The figure as a base64 PNG for a self-contained page (the figure is closed)."""
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    try:
        fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    finally:
        plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def save_figure(fig, path, what: str = "plot") -> None:
    """Write the figure to a user's path; a bad path or format is one InputError (the figure is closed)."""
    import matplotlib.pyplot as plt

    try:
        fig.savefig(path, dpi=120)
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot write {what} {path}: {exc}") from None
    finally:
        plt.close(fig)


def _pitch_radius_mm(stage, flank: int) -> float:
    """Operating pitch radius of gear ``flank`` (1 or 2) of a mesh stage (the pitch point on its flank)."""
    g = stage.geometry
    grid_rb = g.rb1_mm if flank == 1 else g.rb2_mm
    rho = g.xi_pitch_mm if flank == 1 else float(g.rho2_mm(g.xi_pitch_mm))
    return float(np.hypot(rho, grid_rb))


def report_figures(res) -> list[ReportFigure]:
    """The five figures of the lifetime report of a ``LifeResult`` (gears.life.predict_life), as SVG
    (``lifepredict.report.svgplot``: no matplotlib on the report's path, module doc there)."""
    mark = " (EXTRAPOLATED)" if res.forced else ""
    forced_note = (" The limiting point lies outside the calibration window: every curve is an "
                   "extrapolation of the calibrated kD." if res.forced else "")
    return [figure(res, mark, forced_note) for figure in
            (_figure_wear_vs_cycles, _figure_wear_profiles, _figure_path_of_contact, _figure_pv_window,
             _figure_pi_map)]


def svg_figure(key: str, title: str, svg: str, caption: str) -> ReportFigure:
    """A report figure of an SVG document (``svgplot.figure_svg``), inline as base64."""
    return ReportFigure(key, title, base64.b64encode(svg.encode("utf-8")).decode("ascii"), caption)


def _figure_wear_vs_cycles(res, mark: str, forced_note: str) -> ReportFigure:
    """Report figure: wear depth vs cycles with band and limit."""
    sc, kd = res.scene, res.calibration.kd
    unit = "sun" if sc.kind == "planetary" else "pinion"
    ax = Panel(f"cycles [revolutions of the input shaft ({unit})]", "deepest flank wear [µm]",
               "Wear depth vs cycles" + mark, legend="lower right")
    for sr in res.stages:
        h = sr.history
        n = h.revolutions
        color = ax.line(n, h.max_wear_mm * 1e3, label=f"{sr.stage.name}: calibrated kD")
        # Wear scales with kD n (the life's own scaling, physics.kd_band.life_quantiles): with kD_q
        # the same depth is reached after n kD / kD_q cycles, so the band spans those counts at each depth.
        band = life_quantiles(n, kd, res.kd_quantiles)
        ax.band(band["p10"], band["p90"], h.max_wear_mm * 1e3, color, label=f"{sr.stage.name}: P10-P90 of kD")
        surrogate_band = h.revolution_band()
        if surrogate_band is not None:   # the gear surrogate's own band
            ax.line(surrogate_band[0], h.max_wear_mm * 1e3, ls="--", lw=0.8, color=color,
                    label=f"{sr.stage.name}: surrogate band")
            ax.line(surrogate_band[1], h.max_wear_mm * 1e3, ls="--", lw=0.8, color=color)
    ax.hline(sc.allowable_wear_mm * 1e3, color="#000", ls="--", lw=1, label="allowable wear")
    return svg_figure(
        "wear_vs_cycles", "Wear depth against cycles", figure_svg([ax], 6.4, 3.8),
        f"Deepest wear on any flank of each mesh stage against input revolutions. Solid line: the calibrated "
        f"kD; shaded band: the same wear reached sooner or later with the P90 and P10 of kD. The life "
        f"is where a curve first reaches the dashed allowable wear ({sc.allowable_wear_mm * 1e3:.3g} µm); "
        f"the stage that gets there first limits the gear set."
        + (" Dashed: the gear surrogate's model band (FE-trained, theory §8.11) at the calibrated kD."
           if res.extrapolation == "surrogate" else "") + forced_note)


def _figure_wear_profiles(res, mark: str, forced_note: str) -> ReportFigure:
    """Report figure: wear profiles along each flank."""
    lim = res.limiting
    internal = [sr.stage.gear2.name for sr in res.stages if sr.stage.geometry.internal]
    internal_note = (f" (on the internal {', '.join(internal)} the other way round: its teeth point inwards)"
                     if internal else "")
    flanks = [(sr, f) for sr in res.stages for f in (1, 2)]     # stage by stage: both flanks of a mesh
    panels = []
    for i, (sr, f) in enumerate(flanks):
        h = sr.history
        grid = h.grids[f - 1]
        hh = h.h1 if f == 1 else h.h2
        name = sr.stage.flank1 if f == 1 else sr.stage.flank2
        ax = Panel("radius on gear [mm]", "wear depth [µm]" if i == 0 else "", f"{name}\n({sr.stage.name} mesh)",
                   legend="upper right" if i == 0 else None)
        for idx in np.unique(np.linspace(0, len(hh) - 1, 5).astype(int)):
            ax.line(grid.radius_mm, hh[idx] * 1e3, label=f"N = {h.revolutions[idx]:.3g}")
        ax.vline(_pitch_radius_mm(sr.stage, f), color="#808080", ls=":", lw=1)
        if sr.stage.name == lim.stage and name == lim.flank:
            k = int(np.argmax(hh[-1]))
            ax.points([grid.radius_mm[k]], [hh[-1, k] * 1e3], color="#000", size=8, marker="*",
                      label="limiting point")
        panels.append(ax)
    svg = figure_svg(panels, 3.0 * len(flanks), 3.4, "Wear profile along each flank" + mark, left_in=0.7,
                     right_in=0.15, bottom_in=0.55, top_in=0.8, gap_in=0.45)
    return svg_figure(
        "wear_profiles", "Wear profile along each flank", svg,
        "Wear depth over the active flank of every gear, one panel per flank and the two flanks of a mesh "
        "side by side, drawn at five cycle counts from new (N = 0) to the end of life. Left of the dotted "
        "pitch radius is the root side, right the tip side" + internal_note + "; wear vanishes near the "
        "pitch point, where the flanks roll without sliding. The star marks the limiting point."
        + (" Life from the gear surrogate: the profiles have the shape of the unworn wear rates (the fast "
           "model's, which grow linearly in cycles), scaled to the surrogate's deepest wear; the FE profile "
           "shape is not part of the surrogate." if res.extrapolation == "surrogate" else "") + forced_note)


def _figure_path_of_contact(res, mark: str, forced_note: str) -> ReportFigure:
    """Report figure: pressure and sliding velocity along the path of contact."""
    a1 = Panel("position on the line of action from T1 [mm]", "peak contact pressure p_max [MPa]")
    a2 = Panel("position on the line of action from T1 [mm]", "sliding velocity v1 - v2 [mm/s]")
    a2.hline(0.0, color="#000", ls="-", lw=0.5)
    for sr in res.stages:
        h = sr.history
        color = a1.line(h.first.xi_mm, h.first.p_max_mpa, label=f"{sr.stage.name}, new")
        if h.worn_pass:
            a1.line(h.last.xi_mm, h.last.p_max_mpa, ls=":", color=color, label=f"{sr.stage.name}, worn")
        a2.line(h.first.xi_mm, h.first.sliding_mm_s, label=sr.stage.name, color=color)
    svg = figure_svg([a1, a2], 9.0, 3.4, "Along the path of contact", left_in=0.8, right_in=0.15, bottom_in=0.6,
                     top_in=0.4, gap_in=0.95)
    return svg_figure(
        "path_of_contact", "Pressure and sliding along the path of contact", svg,
        "Left: peak Hertz pressure as a tooth pair travels along the line of action, on new flanks (solid) "
        "and on the worn flanks at the end of life (dotted); steps are where one or two tooth pairs share "
        "the load. The worn curve is the pressure over one contact band width (theory §8.8.1): the worn "
        "contact is nanometres deep, so the local peak of the computed worn profile follows sub-micron "
        "features that change with the numerical grid and are worn away within a few hundred meshes; the "
        "band pressure converges and is what the window check uses. Right: sliding velocity between the "
        "flanks; it changes sign at the pitch point, where it is zero."
        + (" Life from the gear surrogate: no worn-profile pass was made, so only the new-flank curve is "
           "drawn." if res.extrapolation == "surrogate" else ""))


def _figure_pv_window(res, mark: str, forced_note: str) -> ReportFigure:
    """Report figure: p-v window map."""
    ax = Panel("sliding velocity [mm/s]", "contact pressure p_max [MPa]", "p-v window map" + mark, xlog=True,
               ylog=True)
    w = res.calibration.window
    ax.rect(*w.velocity_mm_s, *w.pressure_mpa, color="#2a9d3a", lw=2, label="calibration window")
    pts = res.window.points
    v = np.array([p["velocity_mm_s"] for p in pts])
    p = np.array([p["pressure_mpa"] for p in pts])
    ins = np.array([q["inside"] for q in pts], dtype=bool)
    ax.points(np.maximum(v[ins], 1e-3), p[ins], size=1.6, color=COLORS[0], label="inside")
    ax.points(np.maximum(v[~ins], 1e-3), p[~ins], size=1.6, color=COLORS[3], label="outside")
    lp = res.window.limiting_point
    ax.points(np.maximum(lp.velocity_mm_s, 1e-3), lp.pressure_mpa, size=7, marker="*", color="#000",
              label="limiting point")
    return svg_figure(
        "pv_window", "Operating points against the calibration window", figure_svg([ax], 6.0, 3.8),
        "Every flank operating point (sliding velocity, peak pressure; new and worn) against the "
        "pressure-velocity window in which kD was measured (green box). Blue points are inside, red "
        "outside; the stars are the limiting point (its pressure when new and worn). The life figure is "
        "trusted only when the stars are inside the box. Velocities near zero (the pitch point) are drawn "
        "at 0.001 mm/s.")


def _figure_pi_map(res, mark: str, forced_note: str) -> ReportFigure:
    """Report figure: Pi_e / Pi_s map."""
    from lifepredict.physics.criterion import REFERENCE_POINTS

    ax = Panel("Pi_s = sqrt(FN / (Ec² RP kD s))  (system parameter, eq. 3.15b)", "Pi_e = he / sqrt(hw RP)",
               "When is FE needed (Pi_e / Pi_s)", xlog=True, ylog=True)
    s = np.logspace(-5, 0, 50)
    ax.line(s, math.sqrt(math.pi) / 2 * s, color="#000", lw=1, label="Pi_e = sqrt(pi)/2 Pi_s (eq. 3.15b)")
    ax.vline(res.criterion.threshold, color="#808080", ls="--", label="GIWM/FE threshold")
    for i, (label, ps, _verdict) in enumerate(REFERENCE_POINTS):
        ax.points([ps], [math.sqrt(math.pi) / 2 * ps], size=4, color=COLORS[i % len(COLORS)], label=label)
    ax.points([res.criterion.pi_s], [res.criterion.pi_e], marker="*", size=9, color="#d62728", label="this gear")
    return svg_figure(
        "pi_map", "Is the global wear model enough? (Pi_s criterion)", figure_svg([ax], 6.0, 3.8),
        f"The dimensionless criterion of theory §4 for the limiting contact (red star) against the "
        f"reference points of the dissertation. Left of the dashed threshold (Pi_s = "
        f"{res.criterion.threshold:.3g}) elastic deformation is small against the wear depth and the "
        f"global wear model (GIWM) is sufficient; right of it an FE wear simulation is required.")
