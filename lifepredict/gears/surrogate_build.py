"""Build the gear wear surrogate: seeded FE and Winkler sweeps -> fit -> held-out check -> save.

One command rebuilds the shipped model: ``lifepredict surrogate build-gear`` (``rebuild`` with
``DEFAULT_BUILD``; ``benchmarks/build_gear_surrogate.py`` is the same call with the held-out table
printed). FE runs run in parallel locally (joblib, ``n_jobs``) or on a running Dask cluster
(``dask_address``); the model card records the build's time and how many FE runs it ran and reused. The sweeps are cached per case
(``surrogate.dataset.run_cached``): a rerun only runs what is missing, an interrupted build
resumes. Held-out FE runs (their own seed, never seen by the fit) measure the life error
and the band's coverage; the figures go into the model card beside the model.

What needs no gear scenes (run lives from a sweep table, the provenance summaries, the card,
``save_build``) is ``surrogate.gear_build``, re-exported here.
"""
from __future__ import annotations

import time
from importlib import resources
from pathlib import Path

from lifepredict.lazy import LazyModule
from lifepredict.versions import library_versions
from lifepredict.gears.surrogate_doe import GearDesignSpace, run_sweep, valid_design
from lifepredict.gears.surrogate_model import GearWearSurrogate, add_descriptors, curve_points, resolved_runs
from surrogate.gear_doe import path_end_rate_ratio, two_materials
# the plumbing that needs no gear scenes lives in the surrogate layer; re-exported here, its old home
from surrogate.gear_build import (GearBuild, failed_summary, holdout_summary, model_card,  # noqa: F401
                                  run_life, save_build, unresolved_summary, winkler_linearity)

pd = LazyModule("pandas")  # imported on first use: a prediction from a loaded model needs none

#: what the shipped model is built with. The design space is the micro-gear regime: allowable wear at
#: least 1000 load groups (h/m >= 1000 P'/(Ec m), i.e. wear far above the tooth deflection), where FE and
#: the fast model agree to a few per cent and the correction is learnable from tens of runs. Where wear is
#: comparable with the deflection (a first design over load groups up to 2e-3, seed 0, 36 runs) the FE
#: life departs from the fast model by up to 60 % with no pattern 46 runs could learn (held-out median
#: error 10 %, max 126 %; docs/gear_surrogate.md), so there the report simulates directly. Training:
#: four seeded LHS blocks of the micro-gear space (seeds 20-23, 24 runs each) plus the runs of that
#: first design that lie inside it (``extra_parts``); held out: seeds 27-30, 10 runs each. FE runs not
#: resolved in mesh positions (surrogate_model.resolved_runs) are neither trained on nor scored.
MICRO_GEAR_SPACE = GearDesignSpace(load_group=(1e-5, 1.2e-4), min_wear_over_load=1000.0)
DEFAULT_BUILD = {"fe_cases": 24, "fe_seed": (20, 21, 22, 23), "holdout_cases": 10, "holdout_seed": (27, 28, 29, 30),
                 "winkler_cases": 40, "winkler_seed": 1, "tol": 0.05, "space": MICRO_GEAR_SPACE,
                 "extra_parts": ((GearDesignSpace(), 36, 0),)}
MODEL_NAME = "gear_surrogate.skops"
CARD_NAME = "gear_surrogate.json"


def shipped_model_path() -> Path:
    return Path(str(resources.files("lifepredict").joinpath(f"data/{MODEL_NAME}")))


def shipped_card_path() -> Path:
    return Path(str(resources.files("lifepredict").joinpath(f"data/{CARD_NAME}")))


def points_with_rates(table: pd.DataFrame) -> pd.DataFrame:
    return add_descriptors(curve_points(table))


def versus_fe(model: GearWearSurrogate, scene, stage, fe_life_tau: float) -> dict:
    """One stage's surrogate life (with its band and limiting flank) against an FE life, and the Winkler
    path's life H / r0 of the faster-wearing flank (exact, theory §8.11)."""
    from lifepredict.gears.surrogate_doe import stage_groups
    from lifepredict.gears.surrogate_model import initial_descriptors

    groups = stage_groups(scene, stage)
    descs = initial_descriptors(scene, stage)
    pred = model.stage_life_tau(groups, descs)
    return {"fe_life_tau": fe_life_tau, "surrogate_life_tau": pred["mean"], "lo": pred["lo"], "hi": pred["hi"],
            "error": pred["mean"] / fe_life_tau - 1.0, "covered": bool(pred["lo"] <= fe_life_tau <= pred["hi"]),
            "surrogate_limiting_flank": pred["flank"],
            "winkler_life_tau": float(min(groups.wear_group / d["r0"] for d in descs)),
            "outside": "; ".join(model.envelope_violations(groups)),
            # the regime of the case (card ``holdout.by_regime``): mesh kind, allowable wear over the load group
            # (allowable / (P'/Ec)), one or two materials
            "internal": bool(groups.internal), "wear_over_load": float(groups.wear_group / groups.load_group),
            "two_materials": two_materials(groups),
            # the limiting flank's path-end rate (card ``holdout.path_end``, surrogate.gear_doe.in_path_end_zone)
            "path_end_rate_ratio": path_end_rate_ratio(descs[pred["flank"] - 1])}


def holdout_check(model: GearWearSurrogate, fe_table: pd.DataFrame) -> pd.DataFrame:
    """Surrogate life vs each held-out FE run's life: error, band, limiting flank."""
    from lifepredict.gears.surrogate_doe import case_of

    rows = []
    for _, lr in run_life(fe_table).iterrows():
        first = fe_table[fe_table["case_id"] == lr["case_id"]].iloc[0]
        rows.append({"case_id": int(lr["case_id"]), "fe_limiting_flank": int(lr["limiting_flank"]),
                     "fe_load_roughness": float(lr["load_roughness"]),
                     "fe_end_converged": float(lr.get("end_converged", float("nan"))),
                     **versus_fe(model, *case_of(first).scene_and_stage(), float(lr["life_tau"]))})
    return pd.DataFrame(rows)


def named_check(model: GearWearSurrogate, work, scenes, **kw) -> list[dict]:
    """Surrogate vs the FE flank wear life of each stage of real scenes (e.g. the shipped planetary),
    each run as its design point on the 1 mm reference pair (same groups, same tau)."""
    from lifepredict.gears.geometry import load_scene
    from lifepredict.gears.surrogate_doe import case_from_stage, design_row

    items = []
    for path in scenes:
        sc = load_scene(path)
        for st in sc.stages:
            items.append((Path(path).name, sc, st, case_from_stage(sc, st)))
    if not items:
        return []
    table = run_sweep(work / "fe", pd.DataFrame([design_row(c) for *_, c in items]), "fe", **kw)
    lives = run_life(table).set_index("case_id")
    return [{"scene": name, "stage": st.name,
             "fe_load_roughness": float(lives.loc[i, "load_roughness"]) if i in lives.index else float("nan"),
             **versus_fe(model, sc, st, float(lives.loc[i, "life_tau"]) if i in lives.index else float("nan"))}
            for i, (name, sc, st, _) in enumerate(items)]


def _blocks(space, n_cases, seeds):
    """Stacked seeded LHS blocks of ``space`` (one per seed; ``seeds`` an int or a sequence)."""
    seeds = (seeds,) if isinstance(seeds, int) else tuple(seeds)
    designs, rejected, parts = [], [], []
    for seed in seeds:
        d, rej = valid_design(space, n_cases, seed)
        designs.append(d)
        rejected += rej
        parts.append({"design_space": space.to_dict(), "n_cases": int(n_cases), "seed": int(seed),
                      "kept": int(n_cases)})
    return pd.concat(designs, ignore_index=True), rejected, parts


def design_from_parts(parts) -> pd.DataFrame:
    """The design table of recorded parts (a card's ``provenance.holdout_parts``), rebuilt from their seeds."""
    return pd.concat([valid_design(GearDesignSpace.from_dict(p["design_space"]), p["n_cases"], p["seed"])[0]
                      for p in parts], ignore_index=True)


def build_gear_surrogate(work_dir, *, fe_cases=36, fe_seed=0, holdout_cases=10, holdout_seed=7, winkler_cases=40,
                         winkler_seed=1, tol=0.05, n_jobs=1, backend="loky", dask_address=None, on_case=None,
                         space: GearDesignSpace = GearDesignSpace(), named_scenes=(), extra_parts=()) -> GearBuild:
    """Run (or reuse) the four sweeps in ``work_dir`` and fit; nothing is saved here (``save_build``).
    ``named_scenes``: scene files whose stages are also run by FE and compared (``named_check``).
    ``extra_parts``: (space, n, seed) of other seeded designs whose points inside ``space`` join the
    training set (their FE runs are cached, so they cost nothing twice)."""
    from lifepredict.gears.surrogate_doe import case_of, stage_groups
    from surrogate.dataset import code_version

    work = Path(work_dir)
    t0 = time.perf_counter()
    fe_design, fe_rej, parts = _blocks(space, fe_cases, fe_seed)
    for sp, n, seed in extra_parts:
        d, _ = valid_design(sp, n, seed)
        inside = [not space.violations(stage_groups(*case_of(r).scene_and_stage())) for _, r in d.iterrows()]
        d = d[inside]
        parts.append({"design_space": sp.to_dict(), "n_cases": int(n), "seed": int(seed), "kept": int(len(d))})
        fe_design = pd.concat([fe_design, d], ignore_index=True)
    ho_design, ho_rej, ho_parts = _blocks(space, holdout_cases, holdout_seed)
    lf_design, lf_rej = valid_design(space, winkler_cases, winkler_seed)
    kw = dict(tol=tol, n_jobs=n_jobs, backend=backend, dask_address=dask_address, on_case=on_case)
    fe_counts = fe_run_counts(work / "fe", [fe_design, ho_design], tol)
    fe = run_sweep(work / "fe", fe_design, "fe", **kw)
    ho = run_sweep(work / "fe", ho_design, "fe", **kw)
    lf = run_sweep(work / "winkler", lf_design, "winkler", **kw)
    sweep_s = time.perf_counter() - t0
    t1 = time.perf_counter()
    # FE runs not resolved in mesh positions are no reference: neither trained on nor scored (resolved_runs)
    (fe_ok, fe_bad), (ho_ok, ho_bad) = resolved_runs(fe), resolved_runs(ho)
    fe_pts, lf_pts = points_with_rates(fe_ok), points_with_rates(lf)
    # The Winkler path's wear grows exactly linearly in cycles (its rates do not change with
    # wear, docs/gears.md): tau_W = H / r0. The Winkler sweep checks that over the design space.
    provenance = {"design_space": space.to_dict(), "code_version": code_version(), "versions": library_versions(),
                  "build": {k: v for k, v in locals().items() if k in ("fe_cases", "fe_seed", "holdout_cases",
                                                                        "holdout_seed", "winkler_cases",
                                                                        "winkler_seed", "tol")},
                  "design_parts": parts, "holdout_parts": ho_parts,
                  "fe_case_hashes": sorted(fe["case_hash"].unique()),
                  "rejected_designs": {"fe": len(fe_rej), "holdout": len(ho_rej), "winkler": len(lf_rej)},
                  "winkler_max_abs_log_tau_r0_over_h": winkler_linearity(lf_pts),
                  "failed_runs": failed_summary({"fe": fe, "holdout": ho, "winkler": lf})}
    from lifepredict.gears.fe_wear import ROUGHNESS_LIMIT

    provenance["unresolved_runs"] = unresolved_summary(ROUGHNESS_LIMIT, {"fe": fe_ok, "holdout": ho_ok},
                                                       {"fe": fe_bad, "holdout": ho_bad})
    model = GearWearSurrogate(n_jobs=n_jobs).fit(fe_pts, space.to_dict(), provenance=provenance)
    fit_s = time.perf_counter() - t1
    hold = holdout_check(model, ho_ok)
    model.provenance_["holdout"] = holdout_summary(hold)
    card = model_card(model, MODEL_NAME, provenance=provenance, winkler_runs=lf["case_id"].nunique(), hold=hold,
                      unresolved_hold=holdout_check(model, ho_bad) if len(ho_bad) else None,
                      named_cases=named_check(model, work, named_scenes, **kw),
                      timing_s={"sweeps": sweep_s, "fit": fit_s})
    card["fe_run_count"] = fe_counts
    return GearBuild(model, hold, card)


def fe_run_counts(fe_dir, designs, tol: float) -> dict:
    """FE runs of the training and held-out designs: how many the sweep finds cached in ``fe_dir``
    (``surrogate.dataset``'s one parquet per finished case, by content hash) and so reuses, and how
    many it runs now; distinct design points (a point in both designs is one run)."""
    from lifepredict.gears.surrogate_doe import case_key, case_of

    keys = {case_key(case_of(r), "fe", tol) for d in designs for _, r in d.iterrows()}
    cached = sum(1 for k in keys if (Path(fe_dir) / "cases" / f"{k}.parquet").exists())
    return {"total": len(keys), "reused": cached, "run": len(keys) - cached}


def rebuild(work_dir, model_path, *, n_jobs: int = 1, backend: str = "loky", dask_address: str | None = None,
            on_case=None, named_scenes=(), command: str = "", **build) -> tuple[GearBuild, Path]:
    """``build_gear_surrogate`` (``DEFAULT_BUILD`` updated by ``build``) in ``work_dir``, saved to
    ``model_path`` with its card beside it; the card's ``build`` records the command, the wall time
    and the FE runs run and reused (``fe_run_count``): ``lifepredict surrogate build-gear``."""
    t0 = time.perf_counter()
    options = {**DEFAULT_BUILD, **build}
    b = build_gear_surrogate(work_dir, n_jobs=n_jobs, backend=backend, dask_address=dask_address, on_case=on_case,
                             named_scenes=named_scenes, **options)
    b.card["build"] = {"command": command, "wall_s": time.perf_counter() - t0, "n_jobs": int(n_jobs),
                       "backend": "dask" if dask_address else backend, "dask_scheduler": dask_address,
                       "fe_runs": b.card["fe_run_count"]["total"], "fe_runs_run": b.card["fe_run_count"]["run"],
                       "fe_runs_reused": b.card["fe_run_count"]["reused"],
                       "options": {k: (v.to_dict() if hasattr(v, "to_dict") else v) for k, v in options.items()
                                   if k != "extra_parts"}}
    return b, save_build(b, model_path)
