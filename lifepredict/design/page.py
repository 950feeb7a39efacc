"""design.html: self-contained page (plots as base64 PNG) of a design sweep.

Life maps over every pair of numeric varied keys (log10 life at the chosen quantile; the
target as a black line; invalid designs hatched '//' in grey, out-of-window '\\\\' in red;
the recommended design as a star). On a grid the other keys sit at the recommended
design's values (a slice); for LHS samples the map is the nearest sample's value
(a projection: the other keys vary). Further: the feasible set, the torque-capacity
curve, life per category, the sensitivity table and the verification table.
"""
from __future__ import annotations

import html
import itertools
import json
import math

import numpy as np

MAX_MAPS = 6


def _png(fig) -> str:
    from lifepredict.report.plots import png_base64

    return png_base64(fig, dpi=80)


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
    from scipy.interpolate import griddata

    x, y = df[ka].to_numpy(float), df[kb].to_numpy(float)
    xs, ys = np.linspace(x.min(), x.max(), 40), np.linspace(y.min(), y.max(), 40)
    gx, gy = np.meshgrid(xs, ys)
    # scale both keys to [0, 1] so "nearest" is not dominated by the key with larger numbers
    sx, sy = (x.max() - x.min()) or 1.0, (y.max() - y.min()) or 1.0
    pts = np.column_stack([(x - x.min()) / sx, (y - y.min()) / sy])
    q = (np.column_stack([(gx.ravel() - x.min()) / sx, (gy.ravel() - y.min()) / sy]))

    def nn(v):
        return griddata(pts, np.asarray(v, float), q, method="nearest").reshape(gx.shape)

    life = nn(df[col].fillna(np.nan))
    tval = nn(df[target_col]) if target_col else np.full(gx.shape, np.nan)
    inval = nn(~df["valid"]) > 0.5
    oow = nn(df["valid"] & ~df["in_window"]) > 0.5
    return xs, ys, life, tval, inval, oow


def make_plots(df, axes, payload, target, quantile: str, grid: bool) -> dict[str, str]:
    """The design page's figures (title -> PNG base64): life maps over pairs of numeric keys, the life
    along a single numeric key, the feasible set and the torque capacity."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = {}
    col = f"life_cycles_{quantile}"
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
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.log10(np.where(life > 0, life, np.nan))
    if np.isfinite(z).any():
        m = ax.pcolormesh(xs, ys, np.ma.masked_invalid(z), shading="nearest", cmap="viridis")
        fig.colorbar(m, ax=ax, label=f"log10 life {quantile.upper()} [input revolutions]")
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
    if tcol and target.cycles is not None:
        ax.axhline(target.cycles, color="k", lw=2, label="target")
    ax.set_yscale("log")
    ax.set_xlabel(a.key)
    ax.set_ylabel(f"life {quantile.upper()} [input revolutions]")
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


def _table(rows: list[list], header: list[str]) -> str:
    e = html.escape
    head = "".join(f"<th>{e(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{e(_fmt(c))}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table border='1' cellspacing='0' cellpadding='3'><tr>{head}</tr>{body}</table>"


def _fmt(v) -> str:
    if isinstance(v, float):
        return "n/a" if not math.isfinite(v) else f"{v:.4g}"
    if v is None:
        return "n/a"
    return str(v)


def ranked_table(df, payload, n: int = 10) -> str:
    """The first ``n`` feasible designs by the objective (ties: longer life)."""
    feas = df[df["feasible"]]
    if feas.empty:
        return "<p>none</p>"
    obj = payload["objective"]
    key = obj.lstrip("-")
    col = f"life_cycles_{payload['quantile']}"
    sign = -1.0 if obj.startswith("-") else 1.0
    vol = 0.0 if key == "volume_mm3" else 1.0
    order = sorted(feas.index, key=lambda i: (sign * feas.at[i, key], vol * feas.at[i, "volume_mm3"],
                                              -feas.at[i, col]))[:n]
    keys = [v["key"] for v in payload["varied"]]
    hcol = f"life_hours_{payload['quantile']}"
    rows = [[*(feas.at[i, k] for k in keys), feas.at[i, col], feas.at[i, hcol], feas.at[i, "volume_mm3"],
             feas.at[i, "window_share"], feas.at[i, "method"]] for i in order]
    head = [*keys, f"life {payload['quantile']} [rev]", "[h]", "volume [mm^3]", "window share", "method"]
    if "life_cycles_band_lo" in feas and feas["life_cycles_band_lo"].notna().any():
        for r, i in zip(rows, order):
            r.append(f"{_fmt(feas.at[i, 'life_cycles_band_lo'])} .. {_fmt(feas.at[i, 'life_cycles_band_hi'])}")
        head.append("surrogate band [rev]")
    return _table(rows, head)


def _against_report(ver: dict) -> bool:
    """Whether the verification's reference is plain report (the gear surrogate's)."""
    return str(ver.get("reference", "")).startswith("report")


def page_html(payload: dict, plots: dict[str, str], ranked: str = "") -> str:
    e = html.escape
    best = payload["best"]
    keys = [v["key"] for v in payload["varied"]]
    if payload["valid"] == 0:
        rec = ("<p><b>No valid design</b> in this sweep: every design failed the geometry checks (see the "
               "reasons below and designs.csv), so there are no lives and no life maps.</p>")
    elif best is None:
        rec = "<p><b>No feasible design</b> in this sweep (see the reasons below and designs.csv).</p>"
    else:
        lim = best["limiting"]
        rows = [[k, best[k]] for k in keys] + [
            [f"life {q.upper()} [rev]", best["life_cycles"][q]] for q in ("p10", "p50", "p90")] + [
            [f"life {q.upper()} [h]", best["life_hours"][q]] for q in ("p10", "p50", "p90")] + [
            ["stage volume [mm^3]", best["volume_mm3"]],
            ["limiting", f"{lim['gear']} ({lim['flank']}), {lim['position']}"],
            ["method", best["method"]], ["scene file", best["toml"]]]
        band = best.get("life_cycles_band") or {}
        if band.get("lo") is not None:
            rows.insert(-2, [f"gear surrogate band of life {best['quantile'].upper()} [rev]",
                             f"{_fmt(band['lo'])} .. {_fmt(band['hi'])}"])
        if best.get("surrogate_outside"):
            rows.insert(-2, ["outside the gear surrogate's envelope", best["surrogate_outside"]])
        rec = _table(rows, ["recommended design", "value"])
    sens = _table([[s["key"], s["value"], s["dlnlife_dlnkey"], s["note"]] for s in payload["sensitivity"]],
                  ["key", "value", "d ln life / d ln key", "note"])
    ver = payload["verification"]
    vrows = [[json.dumps(r["point"]), r["method"], r["life_fast"], r["life_direct"], r["life_error"],
              r["in_window_fast"], r["in_window_direct"], r["window_share_fast"], r["window_share_direct"],
              r["limiting_p_final_error"], r.get("life_fe"), r.get("life_fe_error"),
              json.dumps(r["fe_check"].get("pitch_contact")) if r.get("fe_check") else ""]
             for r in ver["rows"]]
    ref = "report" if _against_report(ver) else "direct"
    vtab = _table(vrows, ["design", "method", f"life {payload['quantile']} fast", f"life {ref}", "rel. error",
                          "in window (fast)", f"in window ({ref})", "share (fast)", f"share ({ref})",
                          "limiting p_final rel. error", "life FE wear", "fast vs FE wear",
                          "FE pitch contact vs Hertz"])
    reasons = _table([[k, v] for k, v in payload["invalid_reasons"].items()], ["invalid: reason", "designs"])
    m = payload["method"]
    n_direct = m["geometries"] if m.get("surrogate_geometries") is None else m["geometries"] - m["surrogate_geometries"]
    winkler = (f"{n_direct} distinct geometries simulated directly; worn-profile pressure interpolation "
               f"error at the limiting point up to {_fmt(m['max_pressure_interp_error'])}, window share up to "
               f"{_fmt(m['max_share_interp_error'])}; {m['borderline_exact']} borderline designs computed exactly, "
               f"{m.get('borderline_unresolved')} borderline designs that miss the target left interpolated "
               "(window_verdict in designs.csv)")
    if m.get("inside_envelope") is not None:
        model = (f"gear wear surrogate (FE-trained, theory §8.11; what report runs): {m['inside_envelope']} designs "
                 f"inside its envelope, one unworn mesh pass per geometry ({m.get('surrogate_geometries')}); the "
                 "window check on the unworn operating points, as report's; the band is the model's at the quantile. "
                 f"{m['outside_envelope']} designs outside it, on the scaled Winkler model (surrogate_outside in "
                 "designs.csv)" + (f": {winkler}" if m["outside_envelope"] else ""))
    else:
        model = f"{m['model']} ({winkler})"
    imgs = "".join(f"<h3>{e(k)}</h3><img alt='{e(k)}' src='data:image/png;base64,{v}'/>" for k, v in plots.items())
    tgt = payload["target"]
    target = (f"{tgt['hours']:g} h" if tgt["hours"] is not None else
              f"{tgt['cycles']:g} input revolutions" if tgt["cycles"] is not None else "none (longest life)")
    warn = "".join(f"<li>{e(w)}</li>" for w in payload["warnings"]) or "<li>none</li>"
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>lifepredict design sweep</title></head>"
            f"<body><h1>Design sweep</h1>"
            f"<p>{payload['designs']} designs, {payload['valid']} valid, {payload['out_of_window']} of them outside "
            f"the calibration window, {payload['feasible']} feasible. Target: {e(target)} at "
            f"{e(payload['quantile'].upper())}; objective: {e(payload['objective'])}.</p>"
            f"<p>Model: {e(model)}. Calibration: kD {payload['calibration']['kd']:.4g}, "
            f"{e(str(payload['calibration']['source']))}.</p>"
            f"<h2>Recommended design</h2>{rec}<h2>Best feasible designs by {e(payload['objective'])}</h2>{ranked}"
            f"<h2>Sensitivity at the recommended design</h2>{sens}"
            f"<h2>Verification ({e(ver.get('reference') or 'direct simulation')})</h2>"
            f"<p>max life error {_fmt(ver.get('max_life_error'))}, "
            f"window verdicts agree: {ver.get('window_verdicts_agree')}</p>{vtab}"
            f"<h2>Invalid designs</h2>{reasons}<h2>Warnings</h2><ul>{warn}</ul><h2>Plots</h2>{imgs}</body></html>")


def write_html(path, df, axes, payload, target, quantile: str, grid: bool) -> None:
    from lifepredict.files import atomic_write

    plots = make_plots(df, axes, payload, target, quantile, grid)
    text = page_html(payload, plots, ranked_table(df, payload))
    atomic_write(path, lambda p: p.write_text(text, encoding="utf-8"))
