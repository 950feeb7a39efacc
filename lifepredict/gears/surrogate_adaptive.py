"""Seeded adaptive design of experiments of the gear wear surrogate (issue 22 item 2): learn where it is hard.

1. A space-filling start block: a seeded Latin hypercube of the design space (``valid_design``).
2. Held-out designs drawn another way: uniform in the physical parameters (``surrogate_wide.
   physical_holdout``), a quota per regime (mesh kind, decade of allowable wear over load group, one or
   two materials). They are never trained on.
3. Rounds: fit the multi-fidelity GP (log tau_FE = log(H / r0) + c_FE, ``GearWearSurrogate``) on the
   resolved FE runs so far, score the held-out runs per regime (``holdout_by_regime``); stop when every
   regime meets the targets (median |life error| <= 3 %, max <= 10 %, band coverage >= 90 %, with at
   least ``min_regime_runs`` held-out runs) or the run budget is spent; else add the ``batch`` candidates of
   a fresh seeded pool whose band at their life is widest (``surrogate.gear_adaptive.widest_batch``: greedy,
   each pick conditioning the GP so a batch spreads) and run them; with ``pick="mixed"`` half of them are
   instead the candidates beside the training runs left out worst (``hardest_batch``, ``round_picks``).

Everything is seeded and every FE run is cached by content hash (``run_sweep``): rerunning the same call
replays the same rounds from the cache (the picks depend only on the runs), so an interrupted campaign
resumes and can be continued with a larger budget. The held-out scores steer only the stopping, never the
fit or the picks. The band is calibrated by leave-one-run-out with the GP's hyper-parameters fixed
(``GearWearSurrogate(cv_refit=False)``, closed form): one refitting fold per run costs a GP fit each,
too much for a fit per round.

Layer: ``gears`` (surrogate_doe, surrogate_model, surrogate_build, surrogate_wide; surrogate.*).
"""
from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pandas as pd

from lifepredict.versions import library_versions
from surrogate.dataset import code_version
from surrogate.gear_adaptive import widest_batch
# the held-out targets of issue 22 live with the card that reports them (re-exported here, their old home)
from lifepredict.gears.surrogate_card import TARGETS, missed_targets  # noqa: F401


def regime_meets(r: dict, min_runs: int, targets=TARGETS) -> bool:
    """One regime's row of ``holdout_by_regime``: scored with >= ``min_runs`` held-out runs and inside the targets."""
    return r["n"] >= min_runs and not missed_targets(r, targets)


def regimes_meet(by_regime: list[dict], n_regimes: int, min_runs: int, targets=TARGETS) -> bool:
    """Every one of ``n_regimes`` regimes meets the targets (``regime_meets``)."""
    return sum(regime_meets(r, min_runs, targets) for r in by_regime) >= n_regimes


def candidate_features(model, design: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
    """(Z, band scale) of each candidate design point at its life: the GP features of the flank the model
    expects to reach the allowable wear first, and the band's calibration factor there (``row_band_scale``)."""
    from lifepredict.gears.surrogate_doe import case_of, stage_groups
    from lifepredict.gears.surrogate_model import DESCRIPTORS, GROUPS, WIDE_GROUPS, features, initial_descriptors

    rows = []
    for _, r in design.iterrows():
        scene, st = case_of(r).scene_and_stage()
        g, descs = stage_groups(scene, st).to_dict(), initial_descriptors(scene, st)
        life = model.stage_life_tau(g, descs)
        d = descs[life["flank"] - 1]
        rows.append({**{k: g[k] for k in GROUPS}, **{k: g[k] for k in WIDE_GROUPS}, **{k: d[k] for k in DESCRIPTORS},
                     "internal": float(g["internal"]), "wear": g["wear_group"], "flank": float(life["flank"])})
    t = pd.DataFrame(rows)
    Z = features(t, model.feature_names)
    return Z, model.row_band_scale(Z, t["internal"].to_numpy(float) > 0.5)


#: the FE life's own scatter the correction may not fit closer than (``GearWearSurrogate(fe_noise=...)``): the
#: converged FE flank wear's life moves by <= 0.62 % from 12 to 24 mesh positions (docs/performance.md)
FE_NOISE = 0.005


def _fit(fe_ok, space, provenance, n_jobs, fe_noise, shrinkage, band_narrow=False, transient=False,
         transient_fit="lstsq"):
    """The round's model. With ``shrinkage`` the leave-one-run-out folds refit the GP (``cv_refit``): with the
    hyper-parameters of the fit to every run, the left-out means inherit length scales chosen on the left-out
    run too, and on runs whose departure is a scatter no feature explains they still predicted it (weights 0.85,
    1, 1, 1 on four seeded synthetic sets of 24 runs where refitted folds gave 0.21, 0.11, 0.10, 0;
    tests/test_gear_surrogate_shrinkage.py).
    Without it, the closed form (``cv_refit=False``), as before. ``band_narrow``, ``transient``, ``transient_fit``:
    ``GearWearSurrogate``'s."""
    from lifepredict.gears.surrogate_build import points_with_rates
    from lifepredict.gears.surrogate_model import GearWearSurrogate

    model = GearWearSurrogate(n_jobs=n_jobs, cv_refit=shrinkage is not None, fe_noise=fe_noise, shrinkage=shrinkage,
                              band_narrow=band_narrow, transient=transient,
                              transient_fit=transient_fit)
    return model.fit(points_with_rates(fe_ok), space.to_dict(), provenance=provenance)


def _kept(model, keep_rounds, k: int):
    """``model``, saved first as ``keep_rounds/round-K.skops`` when ``keep_rounds`` is a folder (not None): the model
    of a smaller budget is the round's of a larger one (same runs, same fit), so one build scores both."""
    if keep_rounds is not None:
        from surrogate.persist import save_estimator

        Path(keep_rounds).mkdir(parents=True, exist_ok=True)
        save_estimator(model, Path(keep_rounds) / f"round-{k}.skops")
    return model


def _holdout_runs(work, space, ho_design, tally, per_regime, seed, kw, rounds: int = 4, physical=None):
    """(FE table, design, tally) of the held-out draws with ``per_regime`` RESOLVED runs in every regime: a
    draw whose FE run failed (e.g. the mate's tip on the root fillet: ``fem.tooth_contact``) or did not pass
    the resolution check (``resolved_runs``: no reference, so it scores nothing) is replaced by
    the next draw of its regime (``physical_holdout(extra=...)``), up to ``rounds`` times; the failed ones
    stay in the table (the card counts them) and the tally records how many were replaced. ``physical``: the
    draw's ``PhysicalSpace`` (None: the default, frictionless)."""
    from lifepredict.gears.surrogate_doe import run_sweep
    from lifepredict.gears.surrogate_model import resolved_runs
    from lifepredict.gears.surrogate_wide import PhysicalSpace, physical_holdout

    physical = PhysicalSpace() if physical is None else physical
    extra: dict = {}
    for _ in range(rounds):
        ho = run_sweep(work / "fe", ho_design, "fe", **kw)
        # case_id is the row's position in ho_design (run_sweep)
        resolved = pd.Series(np.arange(len(ho_design))).isin(resolved_runs(ho)[0]["case_id"]).to_numpy()
        short = {r: per_regime - int(n) for r, n in pd.Series(resolved).groupby(ho_design["regime"].to_numpy()).sum()
                 .items() if n < per_regime}
        if not short:
            break
        for r, n in short.items():
            extra[r] = extra.get(r, 0) + n
        ho_design, tally = physical_holdout(space, per_regime, seed, physical, extra=extra)
    tally["replaced_fe_failures"] = dict(extra)
    return ho, ho_design, tally


def adaptive_build(work_dir, space, *, start_cases: int = 24, start_seed: int = 60, batch: int = 8,
                   budget: int = 80, pool: int = 160, pool_seed: int = 61, holdout_per_regime: int = 10,
                   holdout_seed: int = 62, report_seed: int | None = None, band_target: float | None = None,
                   friction_seed: int | None = None, min_regime_runs: int = 10, tol: float = 0.05, n_jobs: int = 1,
                   fe_noise: float | None = FE_NOISE, shrinkage: str | None = "loo", named_scenes=(),
                   model_name: str = "gear_surrogate_wide.skops", pick: str = "band", band_narrow: bool = False,
                   keep_rounds=None, transient: bool = False, backend: str = "loky", dask_address=None, on_case=None,
                   on_round=None, transient_fit: str = "lstsq"):
    """The adaptive campaign (module doc) in ``work_dir``; a ``GearBuild`` whose card has ``adaptive``: the
    rounds (training runs, held-out per regime, the picks), the held-out draw's tally and the stop reason.
    ``budget``: most FE training runs (start block included); ``on_round(dict)``: progress per round;
    ``shrinkage``: of the FE correction (``GearWearSurrogate(shrinkage=...)``; "loo" by default);
    ``report_seed``: a second held-out draw (same sampler, quota) scored once, by the final model: the card's
    ``holdout``. The stop rule reads only the ``holdout_seed`` draw (``adaptive.stop_holdout``);
    ``band_target``: stop only when also the widest band half-width (log life, calibrated) over the round's
    candidate pool is at most this: the model's own claim that no design it admits is off by more;
    ``friction_seed``: with a ``space`` admitting friction (``space.friction``), the seed of a held-out draw with
    friction uniform over it (same sampler, quota), scored once by the final model: the card's ``friction_holdout``;
    ``pick``: its rule (``round_picks``); ``band_narrow``, ``transient``, ``transient_fit``: ``GearWearSurrogate``'s;
    ``keep_rounds``: ``_kept``."""
    from lifepredict.gears.surrogate_build import holdout_check, named_check, run_life
    from lifepredict.gears.surrogate_doe import run_sweep, valid_design
    from lifepredict.gears.surrogate_model import resolved_runs
    from surrogate.gear_build import GearBuild, holdout_by_regime, holdout_summary

    work, t0 = Path(work_dir), time.perf_counter()
    kw = dict(tol=tol, n_jobs=n_jobs, backend=backend, dask_address=dask_address, on_case=on_case)
    _check_options(space, friction_seed, pick, keep_rounds, transient_fit)
    train, _ = valid_design(space, min(start_cases, budget), start_seed)
    (ho, tally), (rep, rep_tally) = _draws(work, space, train, holdout_per_regime, holdout_seed, report_seed, kw)
    ho_ok, ho_bad = resolved_runs(ho)
    rep_ok, rep_bad = resolved_runs(rep) if rep is not None else (ho_ok, ho_bad)
    rounds, k = [], 0
    while True:
        fe = run_sweep(work / "fe", train, "fe", **kw)
        fe_ok, fe_bad = resolved_runs(fe)
        provenance = _round_provenance(space, k, fe, ho, (fe_ok, fe_bad), (rep_ok, rep_bad))
        model = _kept(_fit(fe_ok, space, provenance, n_jobs, fe_noise, shrinkage, band_narrow, transient,
                           transient_fit), keep_rounds, k)
        hold = holdout_check(model, ho_ok)
        regimes = holdout_by_regime(hold)
        done = regimes_meet(regimes, len(tally["per_regime"]), min_regime_runs)
        info = {"round": k, "training_runs": int(len(train)), "resolved_training_runs": int(run_life(fe_ok).shape[0]),
                "holdout": holdout_summary(hold), "by_regime": regimes, "correction_weight": model.correction_weight_,
                "wall_s": time.perf_counter() - t0}
        rounds.append(info)
        if on_round:
            on_round(info)
        cands, _ = valid_design(space, pool, pool_seed + 1000 * k)
        Z, scale = candidate_features(model, cands)
        halfwidth = band_halfwidths(model, Z, scale)
        if band_target is not None:
            info["widest_band_halfwidth"] = float(halfwidth.max())
            done = done and info["widest_band_halfwidth"] <= band_target
        if done or len(train) >= budget:
            stop = _stop_reason(done, band_target, budget)
            break
        picked, info["picked_by"] = round_picks(model, Z, scale, min(batch, budget - len(train)), pick)
        info["picked_band_halfwidth"] = [float(halfwidth[i]) for i in picked]
        train = pd.concat([train, cands.iloc[picked]], ignore_index=True)
        k += 1
    stop_holdout = _draw_record(holdout_seed, hold, regimes)
    if rep is not None:  # the reported draw, scored once, by the final model
        hold = holdout_check(model, rep_ok)
    card = _scored_card(model, model_name, provenance, hold, rep_bad, named_check(model, work, named_scenes, **kw), t0)
    if space.friction[1] > 0:
        card["friction_holdout"] = _friction_holdout(model, work, space, holdout_per_regime, friction_seed, kw)
    settings = {"start_cases": start_cases, "start_seed": start_seed, "batch": batch, "budget": budget, "pool": pool,
                "pool_seed": pool_seed, "holdout_per_regime": holdout_per_regime, "holdout_seed": holdout_seed,
                "report_seed": report_seed, "band_target": band_target, "friction_seed": friction_seed,
                "min_regime_runs": min_regime_runs, "tol": tol, "fe_noise": fe_noise, "shrinkage": shrinkage,
                "pick": pick, "band_narrow": bool(band_narrow), "transient": bool(transient),
                "transient_fit": transient_fit}
    reported = {"seed": holdout_seed if rep is None else report_seed, "read_by_stop_rule": rep is None,
                "draws": tally if rep is None else rep_tally}
    card["adaptive"] = {"stop": stop, "rounds": rounds, "holdout_draws": tally, "targets": dict(TARGETS),
                        "stop_holdout": stop_holdout, "reported_holdout": reported, "settings": settings,
                        "failed_runs": _failed_count(fe)}
    return GearBuild(model, hold, card)


def _round_provenance(space, k: int, fe, ho, fe_split, rep_split) -> dict:
    """The provenance a round's model is fitted with (``fit``'s): the space, the code, the round, its FE runs, the
    failed ones (training and held-out) and the unresolved ones (``fe_split``, ``rep_split``: resolved_runs's)."""
    from lifepredict.gears.fe_wear import ROUGHNESS_LIMIT
    from surrogate.gear_build import failed_summary, unresolved_summary

    (fe_ok, fe_bad), (rep_ok, rep_bad) = fe_split, rep_split
    return {"design_space": space.to_dict(), "code_version": code_version(), "versions": library_versions(),
            "adaptive_round": k, "fe_case_hashes": sorted(fe["case_hash"].unique()),
            "failed_runs": failed_summary({"fe": fe, "holdout": ho}),
            "unresolved_runs": unresolved_summary(ROUGHNESS_LIMIT, {"fe": fe_ok, "holdout": rep_ok},
                                                  {"fe": fe_bad, "holdout": rep_bad})}


def _draw_record(seed, hold, regimes) -> dict:
    """The card's record of the stop rule's held-out draw (``adaptive.stop_holdout``) scored by the final round."""
    from surrogate.gear_build import holdout_path_end, holdout_summary

    return {"seed": seed, "holdout": holdout_summary(hold), "by_regime": regimes, "path_end": holdout_path_end(hold),
            "cases": hold.to_dict(orient="records")}


#: how a round of the adaptive campaign picks its batch (``round_picks``)
PICK_RULES = ("band", "mixed")


def round_picks(model, Z, scale, k: int, rule: str = "band") -> tuple[list[int], list[str]]:
    """(candidate rows, what picked each: "band" or "loo") of a round's batch of ``k`` from the candidates' features
    Z: "band", all by the widest calibrated band (``widest_batch``); "mixed", ceil(k/2) so and the rest beside the
    training runs of the largest left-out life error (``hardest_batch`` on the model's ``cv_features_`` /
    ``cv_residuals_``), never a candidate twice; a model without left-out runs picks all by the band."""
    from surrogate.gear_adaptive import hardest_batch

    hard_X, hard_err = getattr(model, "cv_features_", None), getattr(model, "cv_residuals_", None)
    n_band = k if rule == "band" or hard_X is None or len(hard_X) == 0 else math.ceil(k / 2)
    picked = widest_batch(model.gp_, Z, n_band, scale)
    near = hardest_batch(model.gp_, Z, hard_X, hard_err, k - n_band, exclude=picked) if n_band < k else []
    return picked + near, ["band"] * len(picked) + ["loo"] * len(near)


def _check_options(space, friction_seed, pick, keep_rounds=None, transient_fit: str = "lstsq") -> None:
    """A space admitting friction (``space.friction``) is scored by a held-out draw with friction: its seed is
    needed; ``pick`` is one of ``PICK_RULES``; ``keep_rounds`` is a folder or nothing yet; ``transient_fit`` one of
    ``TRANSIENT_FITS`` (checked before any work, not after the first round's fit)."""
    from lifepredict.errors import InputError
    from surrogate.gear_transient import TRANSIENT_FITS

    if transient_fit not in TRANSIENT_FITS:
        raise InputError(f"transient_fit must be one of {', '.join(TRANSIENT_FITS)}, got {transient_fit!r}")

    if keep_rounds is not None and Path(keep_rounds).exists() and not Path(keep_rounds).is_dir():
        raise InputError(f"keep_rounds: {keep_rounds} exists and is not a folder")
    if pick not in PICK_RULES:
        raise InputError(f"pick must be one of {', '.join(PICK_RULES)}, got {pick!r}")
    if space.friction[1] > 0 and friction_seed is None:
        raise InputError(f"a design space that admits friction up to {space.friction[1]:g} needs a held-out draw with "
                         "friction to score it (friction_seed)")


def _stop_reason(done: bool, band_target, budget: int) -> str:
    if not done:
        return f"run budget {budget} spent"
    return "targets met in every regime" + (" and every band within the band target" if band_target is not None else "")


def _scored_card(model, model_name, provenance, hold, bad, named_cases, t0):
    """The card of the final model scored on the reported draw: ``hold``, its resolved runs as scored; ``bad``,
    its unresolved runs, with the model against them anyway."""
    from lifepredict.gears.surrogate_build import holdout_check, model_card
    from surrogate.gear_build import holdout_summary

    model.provenance_["holdout"] = holdout_summary(hold)
    return model_card(model, model_name, provenance=provenance, winkler_runs=0, hold=hold,
                      unresolved_hold=holdout_check(model, bad) if len(bad) else None,
                      named_cases=named_cases, timing_s={"total": time.perf_counter() - t0})


def _draws(work, space, train, per_regime, holdout_seed, report_seed, kw):
    """((FE table, tally) of the stop rule's held-out draw, (the same, or (None, None), of the reported draw of
    ``report_seed``)): the start block and the stop draw run in one sweep (one pool of workers for both), then
    each from the cache with its failed and unresolved draws replaced (``_holdout_runs``)."""
    from lifepredict.gears.surrogate_doe import run_sweep
    from lifepredict.gears.surrogate_wide import physical_holdout

    ho_design, tally = physical_holdout(space, per_regime, holdout_seed)
    run_sweep(work / "fe", pd.concat([train, ho_design[train.columns.intersection(ho_design.columns)]],
                                     ignore_index=True), "fe", **kw)
    ho, _, tally = _holdout_runs(work, space, ho_design, tally, per_regime, holdout_seed, kw)
    if report_seed is None:
        return (ho, tally), (None, None)
    rep_design, rep_tally = physical_holdout(space, per_regime, report_seed)
    rep, _, rep_tally = _holdout_runs(work, space, rep_design, rep_tally, per_regime, report_seed, kw)
    return (ho, tally), (rep, rep_tally)


def _friction_holdout(model, work, space, per_regime, seed, kw) -> dict:
    """The held-out draw with friction (``adaptive_build(friction_seed=...)``), scored by the final model: its seed,
    friction range, summary, per-regime table, cases (``case_id`` indexes ``holdout_design(card, "friction")``)
    and the draw's tally; its unresolved runs are counted, not scored."""
    from lifepredict.gears.surrogate_build import holdout_check
    from lifepredict.gears.surrogate_model import resolved_runs
    from lifepredict.gears.surrogate_wide import PhysicalSpace, physical_holdout
    from surrogate.gear_build import holdout_by_regime, holdout_path_end, holdout_summary

    physical = PhysicalSpace(friction=tuple(space.friction))
    design, tally = physical_holdout(space, per_regime, seed, physical)
    runs, _, tally = _holdout_runs(work, space, design, tally, per_regime, seed, kw, physical=physical)
    ok, bad = resolved_runs(runs)
    hold = holdout_check(model, ok)
    return {"seed": int(seed), "friction": [float(v) for v in space.friction], "holdout": holdout_summary(hold),
            "by_regime": holdout_by_regime(hold), "path_end": holdout_path_end(hold),
            "unresolved_runs": int(bad["case_id"].nunique()) if len(bad) else 0,
            "draws": tally, "cases": hold.to_dict(orient="records")}


def _failed_count(fe: pd.DataFrame) -> int:
    """How many training runs failed (``simulate`` marks their rows ``failed``)."""
    return int((fe.get("failed", pd.Series("", index=fe.index)).fillna("") != "").groupby(fe["case_id"]).any().sum())


def band_halfwidths(model, Z, scale) -> np.ndarray:
    """The calibrated band half-width (log life) of each candidate row of Z (``candidate_features``): the band
    the model would give there (``band_sigma`` x mesh-kind scale x GP standard deviation); one GP call per
    round serves the band target (its max) and the record of the picks."""
    return model.band_sigma * np.asarray(scale, dtype=float) * model.gp_.predict(Z)[1]


def rebuild_adaptive(work_dir, model_path, *, command: str = "", **options):
    """``adaptive_build`` saved to ``model_path`` with its card beside it (``save_build``), the card's
    ``build`` recording the command and the wall time: ``lifepredict surrogate build-gear --adaptive``."""
    from surrogate.gear_build import save_build

    t0 = time.perf_counter()
    b = adaptive_build(work_dir, model_name=Path(model_path).name, **options)
    b.card["build"] = {"command": command, "wall_s": time.perf_counter() - t0,
                       "n_jobs": int(options.get("n_jobs", 1)), "dask_scheduler": options.get("dask_address"),
                       "fe_runs": int(b.card["adaptive"]["rounds"][-1]["training_runs"] + b.card["holdout"]["n"]
                                      + (b.card["adaptive"]["stop_holdout"]["holdout"]["n"]
                                         if not b.card["adaptive"]["reported_holdout"]["read_by_stop_rule"] else 0)
                                      + b.card.get("friction_holdout", {}).get("holdout", {}).get("n", 0))}
    return b, save_build(b, model_path)


def holdout_design(card: dict, which: str = "reported") -> pd.DataFrame:
    """The design table whose rows the ``case_id`` of a card's held-out cases index: the physical draws of an
    adaptive build (``physical_holdout`` with the card's quota, seed and replacements), the recorded seeded
    blocks of the default build (``surrogate_build.design_from_parts``). ``which``: "reported", the card's
    ``holdout``; "stop", the draw the stop rule read (``adaptive.stop_holdout``; the same one when the build
    had no ``report_seed``); "friction", the held-out draw with friction (the card's ``friction_holdout``)."""
    from lifepredict.gears.surrogate_build import design_from_parts
    from lifepredict.gears.surrogate_wide import PhysicalSpace, physical_holdout
    from surrogate.gear_doe import GearDesignSpace

    if which == "friction":
        fr = card["friction_holdout"]
        return physical_holdout(GearDesignSpace.from_dict(card["design_space"]),
                                int(card["adaptive"]["settings"]["holdout_per_regime"]), int(fr["seed"]),
                                PhysicalSpace(friction=tuple(fr["friction"])),
                                extra=fr["draws"].get("replaced_fe_failures") or None)[0]
    if "adaptive" not in card:
        return design_from_parts(card["provenance"]["holdout_parts"])
    ad = card["adaptive"]
    s, draws = ad["settings"], ad["holdout_draws"]
    seed = int(s["holdout_seed"])
    if which not in ("reported", "stop"):
        raise ValueError(f"which must be 'reported', 'stop' or 'friction', got {which!r}")
    if which == "reported" and "reported_holdout" in ad:  # the stop rule's draw, or the one it never read
        seed, draws = int(ad["reported_holdout"]["seed"]), ad["reported_holdout"]["draws"]
    return physical_holdout(GearDesignSpace.from_dict(card["design_space"]), int(s["holdout_per_regime"]),
                            seed, extra=draws.get("replaced_fe_failures") or None)[0]
