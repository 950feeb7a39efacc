"""``design --verify K``: the K best feasible designs re-run on a model of higher fidelity, re-ranked.

The fidelity chain (``FIDELITY``), lowest first::

    scaled < surrogate < direct < fe

* ``scaled``: one direct Winkler simulation per geometry, exact scaling for the rest (exact for
  the life of the Winkler path, interpolated for the worn-profile window check);
* ``surrogate``: the FE-trained gear wear surrogate (theory §8.11), what ``report`` runs inside
  its envelope;
* ``direct``: the Winkler-path simulation of every design (``report --direct``);
* ``fe``: the tooth-pair FE flank wear of ``report --fe`` (minutes per design).

A sweep is verified one step up the chain (``reference_for``): scaled -> what ``report`` runs (the
surrogate inside its envelope; outside it the direct simulation, which the scaled model reproduces
exactly: such a row is marked ``independent`` false), surrogate -> direct, direct -> fe;
``--verify-fe`` verifies every sweep on ``fe``, the top of the chain (the issue's "FE where the
sweep used the surrogate or the scaled model", opt-in because it costs minutes per design).

The candidates are the K best feasible designs in the sweep's order (the recommended one, then
``requirements.feasible_order``: objective, then volume, then life); with fewer than K feasible, none are added (a longest-lived design that
misses the window is not a candidate). Each is re-judged on the reference: its life at the
quantile against the target and its limiting point against the window. ``verified_ranking``
re-ranks on those values; a candidate that misses on the reference is flagged
(``misses_target``) and a warning names it; ``verified_best`` is the first candidate that stays
feasible on the reference.
"""
from __future__ import annotations

FIDELITY = ("scaled", "surrogate", "direct", "fe")
#: what each reference is, in words (design.json ``verification.reference``)
REFERENCE_TEXT = {"report": "report: gear surrogate inside its envelope, direct simulation outside",
                  "direct": "direct simulation (report --direct)",
                  "fe": "tooth-pair FE flank wear (report --fe)"}


def reference_for(method: str, fe: bool) -> str:
    """The verification model of a sweep on ``method``: one step up ``FIDELITY`` ("report" is the
    surrogate step: report's own path); ``fe``: the FE flank wear."""
    if fe or method == "direct":
        return "fe"
    return "report" if method == "scaled" else "direct"


def candidates(df, ranked: list[int], k: int) -> list[int]:
    """The first ``k`` feasible designs of ``ranked`` (the sweep's order, the recommended one first)."""
    feas = set(df.index[df["feasible"]])
    return [i for i in ranked if i in feas][:k]


def verified_ranking(entries: list[dict], target_value, target_kind: str) -> dict:
    """Re-rank verified candidates (in the sweep's order) on their reference values.

    An entry needs ``life_reference_cycles``, ``life_reference_hours`` and ``in_window_reference``;
    gets ``meets_target_verified``, ``feasible_verified``, ``misses_target`` (feasible in the sweep,
    not on the reference) set. Returns {"order": sweep indices, feasible on the reference first (in
    the sweep's order), then the rest by reference life; "verified_best": first feasible or None;
    "misses": the indices flagged}."""
    for e in entries:
        life = e["life_reference_hours"] if target_kind == "hours" else e["life_reference_cycles"]
        meets = life is not None and (target_value is None or life >= target_value)
        e["meets_target_verified"] = bool(meets)
        e["feasible_verified"] = bool(meets and e["in_window_reference"])
        e["misses_target"] = not e["feasible_verified"]
    ok = [e["index"] for e in entries if e["feasible_verified"]]
    rest = sorted((e for e in entries if not e["feasible_verified"]),
                  key=lambda e: -(e["life_reference_cycles"] or 0.0))
    return {"order": ok + [e["index"] for e in rest], "verified_best": ok[0] if ok else None,
            "misses": [e["index"] for e in entries if e["misses_target"]]}


def _reference_rows(ref: str, picked, calibration, jobs, backend, cache_dir, progress, quantile):
    """[(row, fe_check or None)] of the reference model on the picked designs."""
    from lifepredict.design.model import DirectLifeModel
    from lifepredict.design.surrogate_model import ReportLifeModel

    if ref == "report":
        rows = ReportLifeModel(calibration, jobs, backend, cache_dir, progress, quantile).predict(picked)
        return [(r, None) for r in rows]
    full = DirectLifeModel(calibration, jobs, backend, cache_dir, progress, ref == "fe").predict_full(picked)
    return [(r, f) for r, _, f in full]


def _entry(i, design, a, row, fe_check, ref: str, quantile: str) -> dict:
    """One verified candidate: the sweep's row ``a`` against the reference (``row``, or its FE check)."""
    col, hcol = f"life_cycles_{quantile}", f"life_hours_{quantile}"
    la, lr = getattr(a, col), getattr(row, col)
    lr_h, in_ref, ref_method = getattr(row, hcol), row.in_window, row.method
    entry = {"index": int(i), "design_id": a.design_id, "point": design.point, "method": a.method,
             "reference": row.method, "life_fast": la, "life_direct": lr,
             "life_error": (la / lr - 1.0) if (la and lr) else None,
             "in_window_fast": a.in_window, "in_window_direct": row.in_window,
             "window_share_fast": a.window_share, "window_share_direct": row.window_share,
             "limiting_p_final_error": (a.limiting_p_final_mpa / row.limiting_p_final_mpa - 1.0)
             if (a.limiting_p_final_mpa and row.limiting_p_final_mpa) else None,
             "limiting_gear_agrees": a.limiting_gear == row.limiting_gear}
    if row.surrogate_outside:
        entry["surrogate_outside"] = row.surrogate_outside
    if fe_check is not None:
        entry["fe_check"] = fe_check
        life_fe = (fe_check.get("life_cycles") or {}).get(quantile)
        entry["life_fe"] = life_fe
        entry["life_fe_error"] = (la / life_fe - 1.0) if (la and life_fe) else None
        if ref == "fe":   # the FE wear is the reference: its life, hours at the design's own speed
            lr, ref_method = life_fe, "fe"
            lr_h = life_fe * (getattr(a, hcol) / la) if (life_fe and la) else None
            in_ref = bool(fe_check.get("in_window", False))
    entry.update({"reference_model": ref_method, "life_reference_cycles": lr, "life_reference_hours": lr_h,
                  "in_window_reference": bool(in_ref),
                  "independent": ref_method.split(" ")[0] != str(a.method).split(" ")[0]
                  and not (ref_method == "direct" and str(a.method).startswith("scaled"))})
    return entry


def verify_designs(designs, rows, df, ranked, k: int, calibration, jobs: int, backend: str, cache_dir,
                   progress: bool, fe: bool, quantile: str, method: str, target) -> dict:
    """design.json ``verification`` (module docstring): the K best feasible designs on the reference."""
    if k <= 0:
        return {"k": 0, "rows": [], "max_life_error": None}
    ref = reference_for(method, fe)
    order = candidates(df, ranked, k)
    picked = [designs[i] for i in order]
    refs = _reference_rows(ref, picked, calibration, jobs, backend, cache_dir, progress, quantile)
    out = [_entry(i, designs[i], rows[i], r, f, ref, quantile) for i, (r, f) in zip(order, refs)]
    kind = "hours" if target.hours is not None else "cycles"
    ranking = verified_ranking(out, target.value, kind)
    errs = [abs(e["life_reference_cycles"] / e["life_fast"] - 1.0) for e in out
            if e["life_reference_cycles"] and e["life_fast"]]
    perr = [abs(e["limiting_p_final_error"]) for e in out if e["limiting_p_final_error"] is not None]
    return {"k": len(out), "rows": out, "reference": REFERENCE_TEXT[ref], "reference_model": ref,
            "fidelity_chain": list(FIDELITY), "max_life_error": max(errs) if errs else None,
            "max_limiting_p_final_error": max(perr) if perr else None,
            "window_verdicts_agree": all(e["in_window_fast"] == e["in_window_reference"] for e in out),
            "ranking": ranking["order"], "verified_best": ranking["verified_best"], "misses": ranking["misses"]}


def miss_warnings(ver: dict, target, quantile: str) -> list[str]:
    """One warning per verified candidate that misses on the reference (the recommended one first)."""
    out = []
    unit = "h" if target.hours is not None else "rev"
    for e in ver.get("rows") or []:
        if not e.get("misses_target"):
            continue
        life = e["life_reference_hours"] if unit == "h" else e["life_reference_cycles"]
        why = (f"life {quantile.upper()} {life:.4g} {unit} < target {target.value:g} {unit}"
               if life is not None and target.value is not None and life < target.value
               else "limiting point outside the calibration window" if not e["in_window_reference"]
               else "no life on the reference")
        out.append(f"VERIFICATION: design #{e['index']} ({e['design_id']}) misses on the {e['reference_model']} "
                   f"reference: {why}; sweep said {e['life_fast']:.4g} rev")
    return out
