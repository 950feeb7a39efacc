"""design.html: self-contained page (plots as base64 PNG) of a design sweep, in the page family of
report.html (``lifepredict.report.html.page_shell``: the same style, header, run card and footer).

Life maps over every pair of numeric varied keys (life in operating hours at the chosen quantile,
log colour scale; the target as a black contour line; invalid designs hatched '//' in grey, out-of-window '\\\\' in red;
the recommended design as a star). On a grid the other keys sit at the recommended
design's values (a slice); for LHS samples the map is the nearest sample's value
(a projection: the other keys vary). Further: the feasible set, the torque-capacity
curve, life per category, the sensitivity table and the verification table.
"""
from __future__ import annotations

import itertools
import math

import numpy as np

MAX_MAPS = 6


def _png(fig) -> str:
    from lifepredict.report.plots import png_base64

    return png_base64(fig, dpi=80)


def _plain_log_labels(axis) -> None:
    """Log-axis tick labels as plain numbers ("2", "30", "0.5"; matplotlib's default writes
    2 x 10^0 in mathtext, whose parse was a third of a life map's drawing time), the same ticks."""
    from matplotlib.ticker import LogFormatter

    axis.set_major_formatter(LogFormatter())
    axis.set_minor_formatter(LogFormatter(labelOnlyBase=False))


def _reference_index(df, payload):
    if payload["best"] is not None:
        return payload["best"]["index"]
    valid = df[df["valid"]]
    return int(valid.index[0]) if len(valid) else int(df.index[0])


def _map_arrays(df, ka, kb, ref, axes, grid: bool, col: str, target_col: str | None):
    """(xs, ys, life (ny, nx), target-column values, invalid mask, out-of-window mask)."""
    if grid:
        sel = np.ones(len(df), dtype=bool)
        for a in axes:
            if a.key not in (ka, kb):
                sel &= (df[a.key] == df.at[ref, a.key]).to_numpy()
        sub = df[sel]
        xs = sorted(sub[ka].unique())
        ys = sorted(sub[kb].unique())
        shape = (len(ys), len(xs))
        life, tval = np.full(shape, np.nan), np.full(shape, np.nan)
        inval, oow = np.zeros(shape, bool), np.zeros(shape, bool)
        for _, r in sub.iterrows():
            i, j = ys.index(r[kb]), xs.index(r[ka])
            life[i, j] = r[col]
            tval[i, j] = r[target_col] if target_col else np.nan
            inval[i, j] = not r["valid"]
            oow[i, j] = bool(r["valid"] and not r["in_window"])
        return np.array(xs, float), np.array(ys, float), life, tval, inval, oow
    x, y = df[ka].to_numpy(float), df[kb].to_numpy(float)
    xs, ys = np.linspace(x.min(), x.max(), 40), np.linspace(y.min(), y.max(), 40)
    gx, gy = np.meshgrid(xs, ys)
    # scale both keys to [0, 1] so "nearest" is not dominated by the key with larger numbers
    sx, sy = (x.max() - x.min()) or 1.0, (y.max() - y.min()) or 1.0
    pts = np.column_stack([(x - x.min()) / sx, (y - y.min()) / sy])
    q = (np.column_stack([(gx.ravel() - x.min()) / sx, (gy.ravel() - y.min()) / sy]))
    near = nearest_sample(pts, q)

    def nn(v):
        return np.asarray(v, float)[near].reshape(gx.shape)

    life = nn(df[col].fillna(np.nan))
    tval = nn(df[target_col]) if target_col else np.full(gx.shape, np.nan)
    inval = nn(~df["valid"]) > 0.5
    oow = nn(df["valid"] & ~df["in_window"]) > 0.5
    return xs, ys, life, tval, inval, oow


def nearest_sample(points: np.ndarray, query: np.ndarray) -> np.ndarray:
    """Index of the nearest of ``points`` to each ``query`` point (Euclidean): the k-d tree query of
    ``scipy.interpolate.griddata(..., method="nearest")`` (``NearestNDInterpolator``), once for every
    field of a map and without importing scipy.interpolate (~1 s here)."""
    from scipy.spatial import cKDTree

    return cKDTree(points).query(query)[1]


def make_plots(df, axes, payload, target, quantile: str, grid: bool) -> dict[str, str]:
    """The design page's figures (title -> PNG base64): life maps over pairs of numeric keys, the life
    along a single numeric key, the feasible set and the torque capacity."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = {}
    col = f"life_hours_{quantile}"     # the maps and curves are in operating hours (the target's unit)
    tcol = target.column(quantile) if target.given else None
    ref = _reference_index(df, payload)
    numeric = [a for a in axes if a.numeric]
    best = payload["best"]
    # no valid design has a life (every design invalid): a log axis of nothing cannot be drawn,
    # and a map of nothing says nothing; the page says so instead (page_html)
    has_life = bool((df["valid"] & (df[col] > 0)).any())
    for a, b in list(itertools.combinations(numeric, 2))[:MAX_MAPS] if has_life else []:
        out[f"life_map {a.key} x {b.key}"] = _life_map(plt, df, a, b, ref, axes, grid, col, tcol, target, quantile,
                                                      best)
    if len(numeric) == 1 or (len(numeric) >= 1 and any(not a.numeric for a in axes)):
        a = numeric[0] if numeric else None
        cats = [c for c in axes if not c.numeric]
        if a is not None and has_life:
            out[f"life vs {a.key}"] = _life_along_key(plt, df, a, cats, col, tcol, target, quantile)
    # feasible set
    if numeric:
        out["feasible set"] = _feasible_set(plt, df, numeric, col, best, has_life)
    tc = payload.get("torque_capacity")
    if tc and tc["values"]:
        out["torque capacity"] = _torque_capacity(plt, tc)
    return out


def _life_map(plt, df, a, b, ref, axes, grid: bool, col: str, tcol, target, quantile: str, best) -> str:
    """Life map over the numeric keys a x b (slice at the recommended design, or nearest LHS sample)."""
    from matplotlib.patches import Patch

    xs, ys, life, tval, inval, oow = _map_arrays(df, a.key, b.key, ref, axes, grid, col, tcol)
    from matplotlib.colors import LogNorm

    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    z = np.where(life > 0, life, np.nan)
    if np.isfinite(z).any():
        lo, hi = np.nanmin(z), np.nanmax(z)
        m = ax.pcolormesh(xs, ys, np.ma.masked_invalid(z), shading="nearest", cmap="viridis",
                          norm=LogNorm(vmin=lo, vmax=hi if hi > lo else lo * 1.001))
        _plain_log_labels(fig.colorbar(m, ax=ax, label=f"life {quantile.upper()} [operating hours]").ax.yaxis)
    if tcol and np.isfinite(tval).sum() >= 4 and len(xs) > 1 and len(ys) > 1:
        tv = np.where(np.isfinite(tval), tval, np.nanmin(tval))
        if tv.min() < target.value < tv.max():
            ax.contour(xs, ys, tv, levels=[target.value], colors="k", linewidths=2)
    for mask, hatch, color in ((inval, "//", "0.4"), (oow, "\\\\", "red")):
        if mask.any() and len(xs) > 1 and len(ys) > 1:
            ax.contourf(xs, ys, mask.astype(float), levels=[0.5, 1.5], colors="none", hatches=[hatch])
        if mask.any() and grid:
            # contourf only hatches between cell centres: mark the grid cells as well
            gx, gy = np.meshgrid(xs, ys)
            if hatch == "//":
                ax.scatter(gx[mask], gy[mask], s=12, marker="x", c=color, linewidths=0.8)
            else:
                ax.scatter(gx[mask], gy[mask], s=14, marker="o", facecolors="none", edgecolors=color,
                           linewidths=0.8)
    if best is not None:
        ax.scatter([best[a.key]], [best[b.key]], marker="*", s=220, c="gold", edgecolors="k", zorder=5)
    handles = [Patch(facecolor="none", hatch="//", edgecolor="0.4", label="invalid geometry"),
               Patch(facecolor="none", hatch="\\\\", edgecolor="red", label="outside calibration window")]
    if tcol:
        handles.append(plt.Line2D([], [], color="k", lw=2, label=f"target {target.value:g} "
                                  f"{'h' if target.hours is not None else 'rev'}"))
    handles.append(plt.Line2D([], [], marker="*", color="gold", mec="k", ls="", ms=12, label="recommended"))
    ax.legend(handles=handles, fontsize=7, loc="best")
    ax.set_xlabel(a.key)
    ax.set_ylabel(b.key)
    kind = "slice at recommended design" if grid else "LHS, nearest sample"
    ax.set_title(f"Life map {quantile.upper()} ({kind})",
                 fontsize=9)
    return _png(fig)


def _life_along_key(plt, df, a, cats, col: str, tcol, target, quantile: str) -> str:
    """Life along the one numeric key (a line per value of the first categorical key)."""
    fig, ax = plt.subplots(figsize=(6.4, 4))
    groups = [(None, df)] if not cats else list(df.groupby(cats[0].key))
    for name, g in groups:
        g = g[g["valid"]].sort_values(a.key)
        ax.plot(g[a.key], g[col], "o-", ms=3, label=str(name) if name is not None else col)
        oo = g[~g["in_window"]]
        ax.scatter(oo[a.key], oo[col], marker="o", s=40, facecolors="none", edgecolors="red")
    if tcol and target.hours is not None:
        ax.axhline(target.hours, color="k", lw=2, label=f"target {target.hours:g} h")
    ax.set_yscale("log")
    _plain_log_labels(ax.yaxis)
    ax.set_xlabel(a.key)
    ax.set_ylabel(f"life {quantile.upper()} [operating hours]")
    ax.set_title("Life along the varied key (red rings: outside window)", fontsize=9)
    ax.legend(fontsize=7)
    return _png(fig)


def _feasible_set(plt, df, numeric, col: str, best, has_life: bool) -> str:
    """Every design over the first numeric key (and the second, or the life), by verdict."""
    ka = numeric[0].key
    kb = numeric[1].key if len(numeric) > 1 else col
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    yv = df[kb]
    cats = [("invalid", ~df["valid"], "0.6", "x"),
            ("valid, outside window", df["valid"] & ~df["in_window"], "red", "o"),
            ("in window, misses target", df["valid"] & df["in_window"] & ~df["meets_target"], "tab:blue", "o"),
            ("feasible", df["feasible"], "tab:green", "o")]
    for label, m, c, mk in cats:
        if m.any():
            ax.scatter(df.loc[m, ka], yv[m], s=14, c=c, marker=mk, label=f"{label} ({int(m.sum())})")
    if best is not None:
        ax.scatter([best[ka]], [df.at[best["index"], kb]], marker="*", s=240, c="gold", edgecolors="k",
                   label="recommended", zorder=5)
    if kb == col and has_life:
        ax.set_yscale("log")
        _plain_log_labels(ax.yaxis)
    ax.set_xlabel(ka)
    ax.set_ylabel(kb)
    ax.set_title("Feasible set (all designs)", fontsize=9)
    ax.legend(fontsize=7)
    return _png(fig)


def _torque_capacity(plt, tc: dict) -> str:
    """Max input torque for the target life along the swept key (payload ``torque_capacity``)."""
    fig, ax = plt.subplots(figsize=(6.4, 4))
    ok = np.array(tc["in_window_at_design_torque"])
    xv, tv = np.array(tc["values"]), np.array(tc["max_torque_n_mm"])
    if tc.get("grid", True):
        ax.plot(xv, tv, "-", color="tab:blue")
    ax.scatter(xv[ok], tv[ok], c="tab:blue", s=20, label="in window at the design torque")
    ax.scatter(xv[~ok], tv[~ok], facecolors="none", edgecolors="red", s=30, label="outside window")
    ax.set_xlabel(tc["key"])
    ax.set_ylabel("max input torque for the target life [N mm]")
    ax.set_title("Torque capacity (" + ("other keys at the recommended design" if tc.get("grid", True)
                                         else "LHS: best sample per value") + ")", fontsize=9)
    ax.legend(fontsize=7)
    return _png(fig)


def _table(rows: list[list], header: list[str], row_class=None) -> str:
    """A table in the family's style (``report.html`` CSS): numbers right-aligned, text wraps."""
    from lifepredict.report.html import esc

    def is_num(v):
        return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)

    kinds = [any(is_num(r[j]) for r in rows if j < len(r)) for j in range(len(header))]
    th = "".join(f"<th class='num'>{esc(h)}</th>" if kinds[j] else f"<th>{esc(h)}</th>"
                 for j, h in enumerate(header))
    body = []
    for n, r in enumerate(rows):
        cls = row_class(n) if row_class else ""
        cells = "".join(f"<td class='num'>{_cell(c)}</td>" if is_num(c) else f"<td>{_cell(c)}</td>" for c in r)
        body.append(f"<tr class='{cls}'>{cells}</tr>" if cls else f"<tr>{cells}</tr>")
    return f"<div class='scroll'><table><thead><tr>{th}</tr></thead><tbody>{''.join(body)}</tbody></table></div>"


def _cell(v) -> str:
    from lifepredict.report.html import esc, fmt

    if isinstance(v, bool) or v is None:
        return fmt(v)
    if isinstance(v, (int, float, np.integer, np.floating)):
        return fmt(v.item() if hasattr(v, "item") else v)
    return esc(v)


def _fmt(v) -> str:
    if isinstance(v, float):
        return "n/a" if not math.isfinite(v) else f"{v:.4g}"
    if v is None:
        return "n/a"
    return str(v)


def ranked_table(df, payload, n: int = 10) -> str:
    """The first ``n`` feasible designs by the objective (ties: longer life)."""
    from lifepredict.report.html import method_words

    feas = df[df["feasible"]]
    if feas.empty:
        return "<p class='note'>none</p>"
    obj = payload["objective"]
    key = obj.lstrip("-")
    col = f"life_cycles_{payload['quantile']}"
    sign = -1.0 if obj.startswith("-") else 1.0
    vol = 0.0 if key == "volume_mm3" else 1.0
    order = sorted(feas.index, key=lambda i: (sign * feas.at[i, key], vol * feas.at[i, "volume_mm3"],
                                              -feas.at[i, col]))[:n]
    keys = [v["key"] for v in payload["varied"]]
    hcol = f"life_hours_{payload['quantile']}"
    rows = [[*(feas.at[i, k] for k in keys), feas.at[i, hcol], feas.at[i, col], feas.at[i, "volume_mm3"],
             feas.at[i, "window_share"], method_words(feas.at[i, "method"])] for i in order]
    q = payload["quantile"].upper()
    head = [*keys, f"life {q} [h]", f"life {q} [rev]", "volume [mm³]", "window share", "method"]
    if "life_cycles_band_lo" in feas and feas["life_cycles_band_lo"].notna().any():
        for r, i in zip(rows, order):
            r.append(f"{_fmt(feas.at[i, 'life_cycles_band_lo'])} .. {_fmt(feas.at[i, 'life_cycles_band_hi'])}")
        head.append("surrogate band [rev]")
    best = payload["best"]["index"] if payload["best"] else None
    return _table(rows, head, row_class=lambda r: "current" if order[r] == best else "")


def _against_report(ver: dict) -> bool:
    """Whether the verification's reference is plain report (the gear surrogate's)."""
    return str(ver.get("reference", "")).startswith("report")


def _recommended(payload: dict, keys: list[str]) -> str:
    from lifepredict.report.html import method_words

    best = payload["best"]
    if payload["valid"] == 0:
        return ("<p><b>No valid design</b> in this sweep: every design failed the geometry checks (see the "
                "reasons below and designs.csv), so there are no lives and no life maps.</p>")
    if best is None:
        return "<p><b>No feasible design</b> in this sweep (see the reasons below and designs.csv).</p>"
    lim = best["limiting"]
    rows = [[k, best[k]] for k in keys] + [
        [f"life {q.upper()} [h]", best["life_hours"][q]] for q in ("p10", "p50", "p90")] + [
        [f"life {q.upper()} [rev]", best["life_cycles"][q]] for q in ("p10", "p50", "p90")] + [
        ["stage volume [mm³]", best["volume_mm3"]],
        ["limiting", f"{lim['gear']} ({lim['flank']}), {lim['position']}"],
        ["method", method_words(best["method"])], ["scene file", best["toml"]]]
    band = best.get("life_cycles_band") or {}
    if band.get("lo") is not None:
        rows.insert(-2, [f"gear surrogate band of life {best['quantile'].upper()} [rev]",
                         f"{_fmt(band['lo'])} .. {_fmt(band['hi'])}"])
    if best.get("surrogate_regime_misses"):
        rows.insert(-2, ["gear surrogate's held-out score in its regime",
                         f"{best['surrogate_regime']}: {best['surrogate_regime_misses']} of the card's draws missed a "
                         "target there (check it with report --fe)"])
    if best.get("surrogate_path_end_misses"):
        rows.insert(-2, ["gear surrogate's held-out score at a path end",
                         f"{best['surrogate_path_end_misses']} of the card's draws missed a target in the path-end "
                         "zone this design lies in (check it with report --fe)"])
    if best.get("surrogate_outside"):
        rows.insert(-2, ["outside the gear surrogate's envelope", best["surrogate_outside"]])
    from lifepredict.report.html import kv_table

    return kv_table([(esc_k, _cell(v)) for esc_k, v in ((_cell(k), v) for k, v in rows)])


def _verification(payload: dict) -> str:
    """The verification section: the K best feasible designs on the reference model, re-ranked, misses flagged."""
    from lifepredict.report.html import esc, fmt, method_words

    ver = payload["verification"]
    if not ver.get("k"):
        return ("<h2>Verification</h2><div class='card'><p class='note'>No design verified (--verify 0, or no "
                "feasible design).</p></div>")
    rank = {i: n for n, i in enumerate(ver.get("ranking") or [], 1)}
    q = payload["quantile"]
    vrows = [[rank.get(r["index"]), ", ".join(f"{k} = {_fmt(v)}" for k, v in r["point"].items()), method_words(r["method"]),
              r.get("reference_model", r["reference"]), r["life_fast"], r.get("life_reference_cycles"),
              r.get("life_reference_hours"), r.get("in_window_reference"), r.get("independent"),
              "MISSES" if r.get("misses_target") else "meets"] for r in ver["rows"]]
    vtab = _table(vrows, ["verified rank", "design", "sweep method", "reference", f"life {q} sweep [rev]",
                          f"life {q} reference [rev]", f"life {q} reference [h]", "in window (reference)",
                          "independent model", "target"],
                  row_class=lambda r: "current" if ver["rows"][r].get("misses_target") else "")
    misses = ver.get("misses") or []
    best = payload["best"]
    flag = ""
    if best is not None and best["index"] in misses:
        vb = ver.get("verified_best")
        flag = ("<div class='banner bad'><b>The recommended design misses on the reference model.</b> "
                + (f"The best design that stays feasible there is #{vb}." if vb is not None else
                   "None of the verified designs stays feasible there.") + "</div>")
    elif misses:
        flag = f"<div class='banner warn'>{len(misses)} verified design(s) miss on the reference model.</div>"
    chain = " &lt; ".join(esc(m) for m in ver.get("fidelity_chain") or [])
    return (f"<h2>Verification ({esc(ver.get('reference') or 'direct simulation')})</h2>{flag}<div class='card'>"
            f"<p style='margin-top:0'>The {ver['k']} best feasible designs of the sweep, re-run on a model of higher "
            f"fidelity (chain: {chain}) and re-ranked on its values; max life difference "
            f"{fmt(ver.get('max_life_error'))}, window verdicts agree: {fmt(ver.get('window_verdicts_agree'))}.</p>"
            f"{vtab}</div>")


def _model_text(m: dict) -> str:
    from lifepredict.report.html import method_words

    n_direct = m["geometries"] if m.get("surrogate_geometries") is None else m["geometries"] - m["surrogate_geometries"]
    winkler = (f"{n_direct} distinct geometries simulated directly; worn-profile pressure interpolation "
               f"error at the limiting point up to {_fmt(m['max_pressure_interp_error'])}, window share up to "
               f"{_fmt(m['max_share_interp_error'])}; {m['borderline_exact']} borderline designs computed exactly, "
               f"{m.get('borderline_unresolved')} borderline designs that miss the target left interpolated "
               "(window_verdict in designs.csv)")
    if m.get("inside_envelope") is not None:
        return (f"{method_words('surrogate')}, what report runs: {m['inside_envelope']} designs inside its envelope, "
                f"one unworn mesh pass per geometry ({m.get('surrogate_geometries')}); the window check on the unworn "
                f"operating points, as report's; the band is the model's at the quantile. {m['outside_envelope']} "
                f"designs outside it, on the {method_words('scaled')} (surrogate_outside in designs.csv)"
                + (f": {winkler}" if m["outside_envelope"] else ""))
    return f"{method_words(m['model'])} ({winkler})"


_CAPTIONS = {"life_map": "Life at the quantile in operating hours (log colour scale) over two varied keys; black "
                         "line: the target; grey '//' and crosses: invalid geometry; red '\\\\' and rings: limiting "
                         "point outside the calibration window (never feasible); star: the recommended design.",
             "life vs": "Life along the varied key in operating hours; red rings: outside the calibration window; "
                        "black line: the target.",
             "feasible set": "Every design by verdict: invalid, outside the window, inside but short of the target, "
                             "feasible; star: the recommended design.",
             "torque capacity": "The largest input torque that still meets the target life along the swept key "
                                "(a capacity curve; the torque is a requirement, not a design variable)."}


def page_html(payload: dict, plots: dict[str, str], ranked: str = "") -> str:
    from lifepredict.report.html import card, esc, figure_html, fmt, kv_table, notes_list, page_shell

    keys = [v["key"] for v in payload["varied"]]
    tgt = payload["target"]
    target = (f"{tgt['hours']:g} h" if tgt["hours"] is not None else
              f"{tgt['cycles']:g} input revolutions" if tgt["cycles"] is not None else "none (longest life)")
    misses = payload["verification"].get("misses") or []
    best = payload["best"]
    if best is None:
        tag, cls = "NO FEASIBLE DESIGN", "bad"
    elif best["index"] in misses:
        tag, cls = "RECOMMENDED DESIGN MISSES ON VERIFICATION", "bad"
    else:
        tag, cls = "FEASIBLE DESIGN FOUND", "ok"
    sweep = kv_table([("designs", fmt(payload["designs"])), ("valid", fmt(payload["valid"])),
                      ("outside the calibration window", fmt(payload["out_of_window"])),
                      ("feasible", fmt(payload["feasible"])),
                      ("target", f"{esc(target)} at {esc(payload['quantile'].upper())}"),
                      ("objective", f"<code>{esc(payload['objective'])}</code> (minimised; -KEY maximises)"),
                      ("calibration", f"kD {fmt(payload['calibration']['kd'])}, "
                                      f"{esc(str(payload['calibration']['source']))}")])
    figs = [figure_html(i, k.replace(" ", "-"), k, v, next((c for p, c in _CAPTIONS.items() if k.startswith(p)), ""))
            for i, (k, v) in enumerate(plots.items(), 1)]
    sens = _table([[s["key"], s["value"], s["dlnlife_dlnkey"], s["note"]] for s in payload["sensitivity"]],
                  ["key", "value", "d ln life / d ln key", "note"])
    reasons = _table([[k, v] for k, v in payload["invalid_reasons"].items()], ["invalid: reason", "designs"])
    body = (f"<div class='grid'>{card('Recommended design', _recommended(payload, keys))}"
            f"{card('Sweep', sweep)}</div>"
            + card("Model", f"<p style='margin-top:0'>{esc(_model_text(payload['method']))}</p>")
            + f"<h2>Best feasible designs by {esc(payload['objective'])}</h2><div class='card'>{ranked}</div>"
            + _verification(payload)
            + f"<h2>Sensitivity at the recommended design</h2><div class='card'>{sens}</div>"
            + f"<h2>Invalid designs</h2><div class='card'>{reasons}</div>"
            + notes_list(payload["warnings"])
            + ("<h2>Figures</h2>" + "".join(figs) if figs else ""))
    sub = (f"Base scene varied over {esc(', '.join(keys))} &middot; {payload['designs']} designs")
    return page_shell("lifepredict design sweep", "Gear design sweep", sub, tag, cls, body,
                      payload.get("provenance"), "design.json")


def write_html(path, df, axes, payload, target, quantile: str, grid: bool) -> None:
    from lifepredict.files import atomic_write

    plots = make_plots(df, axes, payload, target, quantile, grid)
    text = page_html(payload, plots, ranked_table(df, payload))
    atomic_write(path, lambda p: p.write_text(text, encoding="utf-8"))
