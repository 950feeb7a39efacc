"""The gear surrogate's design rows for many designs at once (``SurrogateLifeModel``'s fast path).

Per design and stage, what ``gears.surrogate_life.predict_life_surrogate`` computes and
``gears.life.life_from_stages`` reads, without building a wear history per design:

* the stage's groups (``surrogate_doe.stage_groups``) and its geometry's flank descriptors
  (``flank_descriptors`` of the reference pass: rates over the load, scale-free);
* tau of both flanks at the allowable wear H = h/m (the last level of the surrogate's curve,
  ``CURVE_LEVELS[-1]`` = 1), all designs in one GP call (``GearWearSurrogate.predict_tau_rows``);
  the limiting flank is the one with the smaller tau (``surrogate_stage_history``), the stage's
  life tau m / (kD P' n1) and its band the same of the band ends;
* the limiting stage (smallest life), its deepest node (the largest unworn rate: the surrogate's
  profiles are the rate shape scaled), the traverse sample that loads it and the window check of
  the unworn operating points (the reference pass scaled: ``geometry_cache.scale_factors``).

A calibration's kD(p, v) law: each flank's tau times the fast model's law factor c_f of the design
(``gears.surrogate_life.law_factors``, the band widened by ``LAW_FACTOR_ERROR``), the life at the law's
k0, and the limiting node the deepest of the law's rate shape. A power law is scale-free: the band mean
pressure of a design's pass is the reference's times f_p = sqrt(fq fe / s) and its sliding speed times
f_v (``geometry_cache.scale_factors``), so its local kD is the reference's times f_p^a f_v^b at every
point: c_f = c_f,ref / (f_p^a f_v^b) and the law's rate shape is the reference's (one deposit per
geometry; tests/test_design_kd_law.py against ``predict_life_surrogate`` on each design, 1e-9).

The other flank's depth at the life is below the allowable (its tau there is larger and tau grows
with H), so the limiting flank of ``life_from_stages`` is the surrogate's; the figures agree with
``predict_life_surrogate`` on each design to round-off (tests/test_design_scale_free.py, 1e-9).
"""
from __future__ import annotations

import numpy as np

from lifepredict.design.model import DesignRow, stage_volume_mm3
from lifepredict.physics.kd_band import kd_quantiles, life_quantiles
from surrogate.gear_doe import group_values, path_end_rate_ratio, regime_label, regime_of


def stage_descriptors(ref) -> list[tuple[dict, dict]]:
    """Per stage of a ``ReferenceGeometry``: the two flanks' descriptors of its unworn pass."""
    from lifepredict.gears.surrogate_model import flank_descriptors

    return [flank_descriptors(st, mp) for st, mp in ref.stages]


def _gp_table(items, descs_of) -> tuple[dict, list]:
    """The GP's rows (dict of arrays) of every (design, stage, flank) at the allowable wear, and per
    row its (item, stage, flank)."""
    from lifepredict.gears.surrogate_model import DESCRIPTORS, GROUPS, WIDE_GROUPS

    cols = {k: [] for k in GROUPS + DESCRIPTORS + tuple(WIDE_GROUPS) + ("internal", "wear", "flank")}
    where = []
    for n, (_, scene, ref, gkey, groups) in enumerate(items):
        for s, g in enumerate(groups):
            for f in (1, 2):
                d = descs_of[gkey][s][f - 1]
                for k in GROUPS:
                    cols[k].append(float(g[k]))
                for k in DESCRIPTORS:
                    cols[k].append(float(d[k]))
                for k, v in WIDE_GROUPS.items():   # read by a model of a wide design space only
                    cols[k].append(float(g.get(k, v)))
                cols["internal"].append(float(bool(g["internal"])))
                cols["wear"].append(scene.allowable_wear_mm / scene.module_mm)
                cols["flank"].append(float(f))
                where.append((n, s, f))
    return {k: np.asarray(v, dtype=float) for k, v in cols.items()}, where


def surrogate_rows(items, model, calibration, quantile: str = "p10") -> list[DesignRow]:
    """Rows of ``items``: (design_id, scene, ReferenceGeometry, its scale-free key, the scene's
    ``surrogate_life.envelope_groups``) of designs inside the envelope (module doc)."""
    if not items:
        return []
    descs_of = {}
    for _, _, ref, gkey, _ in items:
        if gkey not in descs_of:
            descs_of[gkey] = stage_descriptors(ref)
    table, where = _gp_table(items, descs_of)
    mean, lo, hi = model.predict_tau_rows(table)
    tau = {}
    for r, key in enumerate(where):
        tau[key] = (mean[r], lo[r], hi[r])
    kq_cache: dict = {}
    from lifepredict.calibration.campaign import kd_law_of

    law = kd_law_of(calibration)
    law_refs = {gkey: _law_reference(ref, law) for _, _, ref, gkey, _ in items} if law else {}
    return [_row(design_id, scene, ref, [(tau[(n, s, 1)], tau[(n, s, 2)]) for s in range(len(scene.stages))],
                 calibration, quantile, kq_cache, law, law_refs.get(gkey), sg, descs_of[gkey])
            for n, (design_id, scene, ref, gkey, sg) in enumerate(items)]


def _law_reference(ref, law) -> list[tuple]:
    """Per stage of a ``ReferenceGeometry``: ((c1, c2) at the reference, (rate1, rate2) with the law)."""
    from lifepredict.gears.surrogate_life import law_factors
    from lifepredict.gears.wear import flank_grids

    return [law_factors(st, mp, flank_grids(st.geometry, 481), law.factor) for st, mp in ref.stages]


def _law_taus(scene, ref, taus, law, law_ref) -> tuple[list, list]:
    """(taus times each design flank's c_f with the band widened, per stage the law's rates): module doc."""
    from lifepredict.design.geometry_cache import scale_factors
    from lifepredict.gears.surrogate_life import LAW_FACTOR_ERROR

    out, w = [], 1.0 + LAW_FACTOR_ERROR
    for st, (ref_st, _), (t1, t2), (cf, _) in zip(scene.stages, ref.stages, taus, law_ref):
        f = scale_factors(ref_st, st, ref.module_mm, scene.module_mm)
        k = 1.0 / (f["p"] ** law.a * f["v"] ** law.b)
        out.append(tuple((t[0] * c * k, t[1] * c * k / w, t[2] * c * k * w) for t, c in zip((t1, t2), cf)))
    return out, [r for _, r in law_ref]


def _stage_lives(scene, taus, kd: float) -> list[tuple]:
    """Per stage: (life [input rev], band (lo, hi) [input rev], limiting flank 1/2) from the flanks' tau."""
    out = []
    m = scene.module_mm
    for st, (t1, t2) in zip(scene.stages, taus):
        lim = 1 if t1[0] <= t2[0] else 2
        to_rev = m / (kd * st.load_n_mm * st.meshes_per_input_rev1)   # eq. 8.29
        t = t1 if lim == 1 else t2
        out.append((t[0] * to_rev, (t[1] * to_rev, t[2] * to_rev), lim))
    return out


def _node_rho_mm(geom, flank: int, node: int, n_nodes: int = 481) -> tuple[float, float]:
    """(roll distance, base radius) of node ``node`` of the design's flank grid (``gears.wear.flank_grids``:
    nodes equally spaced in involute arc length S = rho^2 / (2 rb) between the ends of the active profile)."""
    if flank == 1:
        r, rb = (geom.xi_start_mm, geom.xi_end_mm), geom.rb1_mm
    else:
        r, rb = sorted((float(geom.rho2_mm(geom.xi_start_mm)), float(geom.rho2_mm(geom.xi_end_mm)))), geom.rb2_mm
    s = np.linspace(r[0] ** 2, r[1] ** 2, n_nodes)[node] / (2 * rb)
    return float(np.sqrt(2.0 * rb * s)), float(rb)


def _limiting_point(scene, ref, i_lim: int, lim_flank: int, rates=None) -> dict:
    """The limiting flank point of ``gears.life._limiting`` on the design's grids: gear, flank, node
    radius, side of the pitch point, and the traverse sample that loads it. ``rates``: per stage the
    profile shape's (rate1, rate2) if not the reference pass's (a kD(p, v) law's)."""
    from lifepredict.gears.life import flank_side

    st = scene.stages[i_lim]
    ref_st, ref_mp = ref.stages[i_lim]
    s = scene.module_mm / ref.module_mm
    geom = st.geometry
    shape = (ref_mp.rate1, ref_mp.rate2) if rates is None else rates[i_lim]
    if lim_flank == 1:
        rate, gear, flank, path = shape[0], st.gear1.name, st.flank1, ref_mp.rho1_mm * s
    else:
        rate, gear, flank, path = shape[1], st.gear2.name, st.flank2, ref_mp.rho2_mm * s
    rho, rb = _node_rho_mm(geom, lim_flank, int(np.argmax(rate)))
    radius = float(np.hypot(rho, rb))
    pitch_r = float(np.hypot(geom.xi_pitch_mm if lim_flank == 1 else geom.rho2_mm(geom.xi_pitch_mm), rb))
    internal = lim_flank == 2 and st.gear2.internal
    return {"stage": st.name, "gear": gear, "flank": flank, "radius_mm": radius,
            "position": flank_side(radius, pitch_r, internal), "j": int(np.argmin(np.abs(path - rho)))}


def _window(scene, ref, calibration, i_lim: int, j: int) -> dict:
    """The window check of the unworn operating points (``life_from_stages`` on a history without a
    worn-profile pass): share inside, limiting point inside, its pressure and sliding speed."""
    from lifepredict.design.geometry_cache import scale_factors

    win = calibration.window
    ps, vs = [], []
    lim_p, lim_v = [], []
    for s, (st, (ref_st, ref_mp)) in enumerate(zip(scene.stages, ref.stages)):
        f = scale_factors(ref_st, st, ref.module_mm, scene.module_mm)
        loaded = ref_mp.load_n_mm > 0
        p = ref_mp.p_max_mpa * f["p"]
        v = np.abs(ref_mp.sliding_mm_s * f["v"])
        ps.append(p[loaded])
        vs.append(v[loaded])
        if s == i_lim and loaded[j]:
            lim_p, lim_v = [float(p[j])], [float(v[j])]
    inside = win.contains(np.concatenate(ps), np.concatenate(vs))
    # the limiting point inside: no violation (life_from_stages), i.e. every one of its points contained
    return {"share": float(np.mean(inside)), "inside": bool(np.all(win.contains(lim_p, lim_v))), "p": lim_p,
            "v": lim_v}


def _row(design_id: str, scene, ref, taus, calibration, quantile: str, kq_cache: dict, law=None,
         law_ref=None, groups=None, descs=None) -> DesignRow:
    cal = calibration
    rates = None
    if law is not None:
        taus, rates = _law_taus(scene, ref, taus, law, law_ref)
    lives = _stage_lives(scene, taus, law.k0 if law is not None else cal.kd)
    i_lim = int(np.argmin([life for life, _, _ in lives]))
    n_sim, (band_lo, band_hi), lim_flank = lives[i_lim]
    qkey = (scene.friction, scene.friction_std)
    if qkey not in kq_cache:
        kq_cache[qkey] = kd_quantiles(cal.kd, cal.kd_ci95, scene.friction, scene.friction_std)
    kq = kq_cache[qkey]
    lc = life_quantiles(n_sim, cal.kd, kq)
    pt = _limiting_point(scene, ref, i_lim, lim_flank, rates)
    w = _window(scene, ref, cal, i_lim, pt["j"])
    return DesignRow(
        design_id=design_id, valid=True, reason="",
        **{f"life_cycles_{q}": float(v) for q, v in lc.items()},
        **{f"life_hours_{q}": float(scene.hours_for_revolutions(v)) for q, v in lc.items()},
        limiting_stage=pt["stage"], limiting_gear=pt["gear"], limiting_flank=pt["flank"],
        limiting_position=pt["position"], limiting_radius_mm=pt["radius_mm"], window_share=w["share"],
        in_window=bool(w["inside"]), limiting_p_initial_mpa=w["p"][0] if w["p"] else None,
        limiting_p_final_mpa=w["p"][-1] if w["p"] else None, limiting_velocity_mm_s=w["v"][0] if w["v"] else None,
        volume_mm3=stage_volume_mm3(scene), method="surrogate", pressure_interp_error=0.0, share_interp_error=0.0,
        window_verdict="exact", life_cycles_band_lo=float(life_quantiles(band_lo, cal.kd, kq)[quantile]),
        life_cycles_band_hi=float(life_quantiles(band_hi, cal.kd, kq)[quantile]), surrogate_outside="",
        # the card's misses there are filled in by the caller, which holds the card (design.surrogate_model)
        surrogate_regime=None if groups is None else regime_label(regime_of(groups[i_lim])),
        surrogate_path_end_ratio=None if descs is None else path_end_rate_ratio(descs[i_lim][lim_flank - 1]),
        surrogate_wear_over_load=None if groups is None else float(group_values(groups[i_lim])["wear_group"]
                                                                   / group_values(groups[i_lim])["load_group"]))
