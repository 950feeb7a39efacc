"""Build plumbing of the gear wear surrogate that needs no gear scenes (theory §8.11): each
run's life from a sweep table, the provenance summaries of failed and unresolved runs, the
held-out figures, the model card and saving the model beside it.

The build itself (seeded designs realised as spur meshes, the FE and Winkler sweeps, the
held-out and named-scene checks) needs gear scenes and the gear wear simulation and lives
above this layer: ``lifepredict.gears.surrogate_build`` (which re-exports every name here).

Layer: ``surrogate`` (lifepredict.files, surrogate.persist, surrogate.gear_model).
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lifepredict.lazy import LazyModule
from surrogate.gear_doe import regime_label, wear_decade
from surrogate.gear_model import GearWearSurrogate, finished_runs

pd = LazyModule("pandas")  # imported on first use: a prediction from a loaded model needs none


def run_life(table: pd.DataFrame) -> pd.DataFrame:
    """Per run: its life tau (the run's own interpolation to its allowable wear) and which flank limits."""
    rows = []
    for cid, f in finished_runs(table).groupby("case_id", sort=True):
        last = f[f["state"] == f["state"].max()]
        lim = int(last.loc[last["wear"].idxmax(), "flank"])
        rows.append({"case_id": cid, "life_tau": float(f["life_tau"].iloc[0]), "limiting_flank": lim,
                     "load_roughness": float(f["load_roughness"].iloc[0]) if "load_roughness" in f else float("nan"),
                     # the path-end check (lifepredict.gears.fe_wear.end_limited): 1, 0 or NaN (not needed)
                     "end_converged": float(f["end_converged"].iloc[0]) if "end_converged" in f else float("nan")})
    return pd.DataFrame(rows)


def winkler_linearity(points: pd.DataFrame) -> float:
    """max |log(tau r0 / H)| over Winkler curve points: 0 where the Winkler path's wear grows exactly
    linearly in cycles (its rates do not change with wear, docs/gears.md: tau_W = H / r0)."""
    return float(np.max(np.abs(np.log(points["tau"] * points["r0"] / points["wear"]))))


def failed_summary(tables: dict) -> dict:
    """Per sweep name: the runs the simulator refused or could not finish (``failed`` reason)."""
    return {name: [{"case_hash": str(k), "reason": str(r)} for k, r in
                   t.loc[t.get("failed", pd.Series("", index=t.index)).fillna("") != "", ["case_hash", "failed"]]
                   .drop_duplicates().itertuples(index=False)]
            for name, t in tables.items()}


def unresolved_summary(limit: float, resolved: dict, unresolved: dict) -> dict:
    """The FE runs not resolved in mesh positions (load roughness above ``limit``, or the life still moving at
    a path end or above a contact ratio of 2: ``end_converged`` False) per sweep name, and per mesh kind how many of the finished runs (all
    sweeps) were not resolved.
    ``resolved`` / ``unresolved``: sweep name -> rows (``lifepredict.gears.surrogate_model.resolved_runs``)."""
    finished = pd.concat([*resolved.values(), *unresolved.values()]).drop_duplicates("case_hash")
    bad = set().union(*(set(t["case_hash"]) for t in unresolved.values()))
    is_bad = finished["case_hash"].isin(bad)
    return {
        "roughness_limit": limit,
        **{name: [_unresolved_entry(r) for r in t.drop_duplicates("case_hash").itertuples(index=False)]
           for name, t in unresolved.items()},
        # per mesh kind: how many finished FE runs (training + held-out) were not resolved
        "by_mesh": {kind: {"runs": int((finished["internal"] == flag).sum()),
                           "unresolved": int((is_bad & (finished["internal"] == flag)).sum())}
                    for kind, flag in (("external", False), ("internal", True))}}


def _unresolved_entry(row) -> dict:
    out = {"case_hash": str(row.case_hash), "load_roughness": float(row.load_roughness)}
    end = float(getattr(row, "end_converged", float("nan")))
    if not math.isnan(end):      # the path-end check ran
        out["end_converged"] = bool(end)
    return out


def holdout_summary(hold: pd.DataFrame) -> dict:
    """Held-out life error (median, max of |error|) and band coverage of a holdout table; with the fast
    model's life beside the FE's (``winkler_life_tau``), the fast model's own error too (``fast_...``): what
    the correction has to beat."""
    err = hold["error"].abs()
    out = {"n": int(len(hold)), "median_abs_life_error": float(err.median()),
           "max_abs_life_error": float(err.max()), "coverage": float(hold["covered"].mean())}
    if {"winkler_life_tau", "fe_life_tau"} <= set(hold.columns) and len(hold):
        fast = (hold["winkler_life_tau"] / hold["fe_life_tau"] - 1.0).abs()
        out.update(fast_median_abs_life_error=float(fast.median()), fast_max_abs_life_error=float(fast.max()))
    return out


def holdout_by_regime(hold: pd.DataFrame) -> list[dict]:
    """``holdout_summary`` per regime of the held-out runs: mesh kind (external / internal), decade of the
    allowable wear over the load group (10^k .. 10^(k+1)), one or two materials. Rows without the regime
    columns (a card of before) give one regime "all"."""
    if not {"internal", "wear_over_load", "two_materials"} <= set(hold.columns) or hold.empty:
        return [{"regime": "all", **holdout_summary(hold)}] if len(hold) else []
    decade = wear_decade(hold["wear_over_load"].to_numpy(float))
    keys = pd.DataFrame({"mesh": np.where(hold["internal"].astype(bool), "internal", "external"),
                         "decade": decade, "materials": np.where(hold["two_materials"].astype(bool), 2, 1)})
    out = []
    for (mesh, dec, mat), idx in keys.groupby(["mesh", "decade", "materials"], sort=True).groups.items():
        out.append({"regime": regime_label((str(mesh), int(dec), int(mat))),
                    "mesh": str(mesh), "wear_over_load_decade": [10.0 ** dec, 10.0 ** (dec + 1)],
                    "materials": int(mat), **holdout_summary(hold.loc[idx])})
    return out


def holdout_path_end(hold: pd.DataFrame) -> dict:
    """``holdout_summary`` of the held-out runs in the path-end zone (``surrogate.gear_doe.in_path_end_zone``, by
    each case's ``path_end_rate_ratio`` and ``wear_over_load``), with the zone's bounds; ``n`` 0 and no figures
    when none is, or the cases do not carry the ratio (a card of before)."""
    from surrogate.gear_doe import PATH_END_RATE_RATIO, PATH_END_WEAR_OVER_LOAD, in_path_end_zone

    out = {"rate_ratio_at_least": PATH_END_RATE_RATIO, "wear_over_load_below": PATH_END_WEAR_OVER_LOAD, "n": 0}
    if hold.empty or not {"path_end_rate_ratio", "wear_over_load"} <= set(hold.columns):
        return out
    zone = [in_path_end_zone(r, w) for r, w in zip(hold["path_end_rate_ratio"], hold["wear_over_load"])]
    return {**out, **holdout_summary(hold[np.asarray(zone, dtype=bool)])} if any(zone) else out


def model_card(model: GearWearSurrogate, model_name: str, *, provenance: dict, winkler_runs: int,
               hold: pd.DataFrame, unresolved_hold: pd.DataFrame | None, named_cases: list, timing_s: dict) -> dict:
    """The model card written beside the model: what it was trained on (``provenance``: the build's,
    as given to ``fit``), its band, the held-out figures."""
    return {"model_file": model_name, "fe_runs": model.n_fe_runs_, "winkler_runs": int(winkler_runs),
            "design_space": model.design_space_, "band_sigma": model.band_sigma,
            "band_scale": model.band_scale_, "band_scale_by_mesh": dict(model.band_scale_by_mesh_),
            "band_scale_by_zone": dict(getattr(model, "band_scale_by_zone_", None) or {}),
            "band_scale_by_regime": dict(getattr(model, "band_scale_by_regime_", None) or {}),
            "correction_weight": float(model.correction_weight_),
            "provenance": provenance,
            "holdout": {**holdout_summary(hold), "by_regime": holdout_by_regime(hold),
                        "path_end": holdout_path_end(hold),
                        "limiting_flank_agrees": float((hold["fe_limiting_flank"]
                                                        == hold["surrogate_limiting_flank"]).mean()),
                        "cases": hold.to_dict(orient="records"),
                        # held-out FE runs that are no converged reference, with the model against them anyway
                        "unresolved_cases": [] if unresolved_hold is None
                        else unresolved_hold.to_dict(orient="records")},
            "named_cases": named_cases, "timing_s": dict(timing_s)}


@dataclass
class GearBuild:
    model: GearWearSurrogate
    holdout: pd.DataFrame
    card: dict


def save_build(build: GearBuild, model_path, card_path=None) -> Path:
    """The model (skops, ``surrogate.persist.save_estimator``) and its card (JSON, beside it by default)."""
    from lifepredict.files import to_jsonable
    from surrogate.persist import save_estimator

    p = save_estimator(build.model, model_path)
    card = dict(build.card, size_bytes=p.stat().st_size)
    Path(card_path or p.with_suffix(".json")).write_text(json.dumps(to_jsonable(card), indent=2) + "\n",
                                                         encoding="utf-8")
    return p
