"""The gear wear surrogate as a design ``LifeModel`` (``--method surrogate``, the default).

``SurrogateLifeModel`` gives a design inside the surrogate's envelope the life ``report`` gives
it (``gears.surrogate_life.predict_life_surrogate``, theory §8.11): the same life quantiles,
limiting stage / gear / flank / position and window verdict (tests/test_design_surrogate.py,
1e-9). Outside the envelope (any stage) the design falls back to the Winkler-exact scaled model
(``model.ScaledLifeModel``, what ``report --direct`` gives), and its row says so (``method``
"scaled...", ``surrogate_outside``: the reasons).

Why one mesh pass per tooth geometry serves every variant. The surrogate's inputs per stage are
the groups (``surrogate_doe.stage_groups``: load group, wear group, nu, ...; computed per design)
and the descriptors of the unworn Winkler mesh pass (``flank_descriptors``: rates over the
load, scale-free). That pass is fixed by the tooth geometry in units of the module; every length
in it scales with the module, its rates with the load per face width, its Hertz pressures as
sqrt(q Ec / m) and its sliding speeds as omega m, and kD does not enter it
(``geometry_cache``). So the pass of one member of a scale-free geometry group (teeth, shifts,
pressure angle, planets: ``geometry_cache.scale_free_key``), scaled per design, is the design's
own pass to round-off, whatever its module, face width, torque, speed, materials or kD; only a
new tooth geometry costs a pass (computed in parallel, cached on disk by the digest). The rows
are then computed for all designs at once (``surrogate_rows``: one GP call for every stage and
flank at its allowable wear, the life, band, limiting flank point and window check as
``predict_life_surrogate`` and ``life_from_stages`` give them); tests/test_design_scale_free.py
compares them with ``predict_life_surrogate`` run from scratch on each design (1e-9).

``ReportLifeModel``: what ``report`` runs, per design (the surrogate inside, the direct
simulation outside); ``--verify`` checks the sweep against it.
"""
from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

from lifepredict.errors import ConvergenceError, InputError
from lifepredict.design.model import Design, DesignRow, _cached_direct, _row_from_result, _validate, invalid_row
from lifepredict.design.geometry_cache import ReferenceGeometry, geometry_stored, scale_free_key, scaled_pass
from lifepredict.design.runner import local_or_workers, parallel_map
from lifepredict.design.scaled_model import ScaledLifeModel
from lifepredict.physics.kd_band import life_quantiles
from surrogate.gear_doe import PATH_END_RATE_RATIO, PATH_END_WEAR_OVER_LOAD, in_path_end_zone


#: one process's seconds for a tooth geometry's unworn mesh pass (with its cache entry) and for a
#: design's row (validation, envelope, GP share, life, window), measured on this box: the estimate
#: that decides between this process and local workers (``runner.local_or_workers``)
PASS_S, ROW_S = 0.015, 0.001
#: ... for a design of what ``report`` runs (the surrogate's own pass, or a direct run outside)
REPORT_S = 0.3


def _load_model(model):
    """(model, None), or (None, why the surrogate cannot be used) as ``report`` words it. ``model``: a fitted
    model, a user's model file (``report --gear-model``: loaded, a missing one is an error) or None (shipped)."""
    from lifepredict.gears.surrogate_life import gear_model_or_reason

    if model is not None and not isinstance(model, (str, Path)):
        return model, None
    return gear_model_or_reason(model)


def band_columns(res, calibration, quantile: str) -> dict:
    """The model band of a surrogate life at ``quantile`` (report's ``surrogate.life_band_cycles_at_kd``
    turned to that quantile's kD), an empty ``surrogate_outside`` and the limiting stage's regime with the
    card's misses there (report's ``surrogate.stages[NAME].held_out``): the ``DesignRow`` fields the gear
    surrogate adds to its rows (``dataclasses.replace``)."""
    lo, hi = res.surrogate["life_band_cycles_at_kd"]
    held = res.surrogate["stages"][res.limiting.stage]["held_out"]
    pe = held["path_end"]
    return {"life_cycles_band_lo": life_quantiles(lo, calibration.kd, res.kd_quantiles)[quantile],
            "life_cycles_band_hi": life_quantiles(hi, calibration.kd, res.kd_quantiles)[quantile],
            "surrogate_outside": "", "surrogate_regime": held["regime"],
            "surrogate_regime_misses": sum(bool(d["misses"]) for d in held["draws"]) if held["card"] else None,
            "surrogate_path_end_ratio": pe["rate_ratio"], "surrogate_wear_over_load": pe["wear_over_load"],
            "surrogate_path_end_misses": sum(bool(d["misses"]) for d in pe["draws"]) if pe["in_zone"] and held["card"]
            else None}


def regime_warnings(df) -> list[str]:
    """design.json ``warnings``: the designs (rows of ``df``) whose limiting stage lies in a regime, or in the
    path-end zone, where a held-out draw of the gear surrogate's card missed a target
    (``surrogate_regime_misses`` / ``surrogate_path_end_misses`` > 0)."""
    out = []
    if "surrogate_regime_misses" in df.columns:
        missed = df[df["surrogate_regime_misses"].fillna(0).astype(float) > 0]
        if len(missed):
            regimes = ", ".join(sorted(missed["surrogate_regime"].astype(str).unique()))
            out.append(f"{len(missed)} designs lie in a regime where a held-out draw of the gear surrogate's card "
                       f"missed a target ({regimes}): their lives can lie outside their band by more than it says; "
                       "`report --fe` on such a design runs the FE (surrogate_regime, surrogate_regime_misses in "
                       "designs.csv)")
    if "surrogate_path_end_misses" in df.columns:
        n = int((df["surrogate_path_end_misses"].fillna(0).astype(float) > 0).sum())
        if n:
            out.append(f"{n} designs lie in the path-end zone (a path end of the limiting flank wearing, unworn, at "
                       f">= {100 * PATH_END_RATE_RATIO:g} % of the deepest point's rate, under "
                       f"{PATH_END_WEAR_OVER_LOAD:g} load groups) where a held-out draw of the gear "
                       "surrogate's card missed a target: `report` on one says by how much (surrogate_path_end_ratio, "
                       "surrogate_path_end_misses in designs.csv)")
    return out


def _card(model) -> dict | None:
    """The card of the sweep's model (``model`` as ``_load_model`` takes it: None the shipped one, a file, a
    fitted model; ``gears.surrogate_life.model_card_of``); None when it has none."""
    from lifepredict.gears.surrogate_life import model_card_of

    path = model if isinstance(model, (str, Path)) else None
    return model_card_of(None if path is not None else model, path)


def path_end_misses(model) -> int | None:
    """How many of the card's held-out draws of the sweep's model missed a target in the path-end zone
    (``gears.surrogate_card.path_end_scores``); None when it has no card."""
    from lifepredict.gears.surrogate_card import path_end_scores

    card = _card(model)
    return None if card is None else sum(bool(s.misses) for s in path_end_scores(card))


def regime_misses(model) -> dict | None:
    """{regime label: how many of the card's held-out draws missed a target there} of the sweep's model
    (``gears.surrogate_card.misses_by_regime``); None when it has no card."""
    from lifepredict.gears.surrogate_card import misses_by_regime

    card = _card(model)
    return None if card is None else misses_by_regime(card)


def surrogate_row(design_id: str, scene, ref: ReferenceGeometry, model, calibration, quantile: str = "p10") -> DesignRow:
    """One design's row the slow way: ``predict_life_surrogate`` on the design with its geometry's
    reference passes scaled to it (``scaled_pass``) instead of new mesh passes (what
    ``surrogate_rows`` computes for many designs at once)."""
    from lifepredict.gears.surrogate_life import predict_life_surrogate

    passes = [scaled_pass(ref_st, ref_mp, st, ref.module_mm, scene.module_mm)
              for st, (ref_st, ref_mp) in zip(scene.stages, ref.stages)]
    # force: out-of-window designs keep a (marked) life so the maps show them (as the direct model)
    res = predict_life_surrogate(scene, calibration, model, force=True, first_passes=passes)
    return replace(_row_from_result(design_id, res, "surrogate"), **band_columns(res, calibration, quantile))


class _SurrogateSettings:
    """The run settings the surrogate-based models share: the calibration, the parallel run
    (``n_jobs``, ``backend``, ``progress``), the direct-run cache, the band quantile and the model."""

    def __init__(self, calibration, n_jobs: int = 1, backend: str = "local", cache_dir=None, progress: bool = False,
                 quantile: str = "p10", model=None, dask_address: str | None = None):
        self.calibration = calibration
        self.dask_address = dask_address
        self.n_jobs = n_jobs
        self.backend = backend
        self.cache_dir = cache_dir
        self.progress = progress
        self.quantile = quantile
        self.model = model
        self.stats_: dict = {}   # what the last predict measured (design.json stats)


class SurrogateLifeModel(_SurrogateSettings):
    """The gear surrogate inside its envelope, the scaled model outside (module docstring).

    ``quantile``: the life quantile of the band columns ``life_cycles_band_lo/hi`` (the model band
    of the life at that quantile; at p10 the lower end is report's ``surrogate.life_band_cycles.p10_lo``).
    ``model``: default the shipped gear surrogate. The other arguments go to the fallback
    ``ScaledLifeModel``.
    """

    method = "surrogate"

    def __init__(self, calibration, n_jobs: int = 1, backend: str = "local", cache_dir=None, progress: bool = False,
                 quantile: str = "p10", model=None, exact_window_if=None, dask_address: str | None = None):
        super().__init__(calibration, n_jobs, backend, cache_dir, progress, quantile, model, dask_address)
        self.exact_window_if = exact_window_if
        if isinstance(model, (str, Path)):   # a user's model file: a missing one refused now, not in a worker
            _load_model(model)

    def predict(self, designs: list[Design]) -> list[DesignRow]:
        t0 = time.perf_counter()
        keys = [scale_free_key(d.scene) for d in designs]
        by_key: dict[str, list[int]] = {}
        for i, k in enumerate(keys):
            by_key.setdefault(k, []).append(i)
        # whole tooth geometries per chunk (each pass made once), the chunks balanced in designs: the
        # validation, the passes and the rows of a chunk run in one worker (joblib or Dask)
        # a sweep of a few seconds' work (the sensitivities, the torque-capacity steps, a cold 1 000-design
        # sweep) stays in this process when the workers are local processes (they cost more than they
        # save); a Dask cluster asked for is used whatever the size
        new = sum(not geometry_stored(k, self.cache_dir) for k in by_key)
        n_jobs, backend, address = local_or_workers(new * PASS_S + len(designs) * ROW_S, self.n_jobs, self.backend,
                                                    self.dask_address)
        chunks = balanced_chunks(list(by_key.values()), max(8, n_jobs) if address else n_jobs)
        tasks = [([designs[i] for i in idx], [keys[i] for i in idx], self.calibration, self.quantile, self.model,
                  self.cache_dir) for idx in chunks]
        done = parallel_map(_surrogate_chunk, tasks, n_jobs, backend,
                            "gear surrogate: designs (one unworn mesh pass per tooth geometry)", self.progress,
                            address)
        rows: list[DesignRow | None] = [None] * len(designs)
        outside: dict[int, str] = {}
        stats = {"surrogate_geometries": 0, "mesh_passes": 0, "inside_envelope": 0}
        for idx, (chunk_rows, chunk_outside, chunk_stats) in zip(chunks, done):
            for j, r in enumerate(chunk_rows):
                rows[idx[j]] = r
            outside.update({idx[j]: why for j, why in chunk_outside.items()})
            for k in stats:
                stats[k] += chunk_stats[k]
        misses, pe_misses = regime_misses(self.model), path_end_misses(self.model)
        rows = [r if r is None or r.surrogate_regime is None else
                replace(r, surrogate_regime_misses=None if misses is None else misses.get(r.surrogate_regime, 0),
                        surrogate_path_end_misses=pe_misses if r.surrogate_path_end_ratio is not None
                        and in_path_end_zone(r.surrogate_path_end_ratio, r.surrogate_wear_over_load) else None)
                for r in rows]
        fb_stats = {}
        if outside:
            idx = list(outside)
            fallback = ScaledLifeModel(self.calibration, self.n_jobs, self.backend, self.cache_dir, self.progress,
                                       exact_window_if=self.exact_window_if, dask_address=self.dask_address)
            for i, r in zip(idx, fallback.predict([designs[i] for i in idx])):
                rows[i] = replace(r, surrogate_outside=outside[i])
            fb_stats = fallback.stats_
        self.stats_ = {"seconds": time.perf_counter() - t0, **stats,
                       "geometries": stats["surrogate_geometries"] + fb_stats.get("geometries", 0),
                       "outside_envelope": len(outside),
                       "borderline_exact": fb_stats.get("borderline_exact", 0),
                       "borderline_unresolved": fb_stats.get("borderline_unresolved", 0),
                       **_law_stats(self.calibration, fb_stats)}
        return rows


def _law_stats(calibration, fb_stats: dict) -> dict:
    """design.json ``method.kd_law`` of a calibration with a kD(p, v) law: how each path carries it."""
    from lifepredict.calibration.campaign import kd_law_of
    from lifepredict.gears.surrogate_life import LAW_FACTOR_ERROR, LAW_METHOD

    if kd_law_of(calibration) is None:
        return {}
    return {"kd_law": {"method": LAW_METHOD, "factor_error": LAW_FACTOR_ERROR,
                       "outside_envelope": "scaled exactly (a power law is scale-free)",
                       "direct_limiting_stage_moved": fb_stats.get("kd_law", {}).get("direct_limiting_stage_moved", 0)}}


def balanced_chunks(groups: list[list[int]], n: int) -> list[list[int]]:
    """``groups`` (lists of indices) dealt into at most ``n`` non-empty chunks, largest first onto the
    smallest chunk (each group whole); each chunk's indices in order."""
    bins: list[list[int]] = [[] for _ in range(max(1, min(n, len(groups))))]
    for g in sorted(groups, key=len, reverse=True):
        min(bins, key=len).extend(g)
    return [sorted(b) for b in bins if b]


def _surrogate_chunk(designs: list[Design], keys: list[str], calibration, quantile: str, model, cache_dir):
    """One worker's share of a sweep (whole tooth geometries): (rows, None where outside the envelope;
    {index: why} of those; stats). Validation as ``report``'s, the envelope, one unworn mesh pass per
    tooth geometry (``geometry_cache``, from ``cache_dir`` when stored) and the rows (``surrogate_rows``)."""
    from lifepredict.design.surrogate_rows import surrogate_rows
    from lifepredict.gears.surrogate_life import envelope_groups, envelope_reasons

    model, why_not = _load_model(model)
    rows: list[DesignRow | None] = [None] * len(designs)
    outside, groups, items, where = {}, {}, [], []
    for i, d in enumerate(designs):
        scene, bad = _validate(d, SurrogateLifeModel.method)
        if bad is not None:
            rows[i] = bad
            continue
        sg = envelope_groups(scene)
        reasons = [why_not] if model is None else envelope_reasons(scene, model, sg)
        if reasons:
            outside[i] = "; ".join(reasons)
        else:
            groups.setdefault(keys[i], []).append((i, scene, sg))
    n_passes = 0
    for k, members in groups.items():
        ref, n = _geometry_task(designs[members[0][0]].scene, cache_dir, k)
        n_passes += n
        for i, scene, sg in members:
            if isinstance(ref, str):
                rows[i] = invalid_row(designs[i].design_id, ref, SurrogateLifeModel.method)
            else:
                items.append((designs[i].design_id, scene, ref, k, sg))
                where.append(i)
    for i, row in zip(where, surrogate_rows(items, model, calibration, quantile)):
        rows[i] = row
    return rows, outside, {"surrogate_geometries": len(groups), "mesh_passes": n_passes,
                           "inside_envelope": sum(len(v) for v in groups.values())}


def _geometry_task(scene_dict, cache_dir, key):
    """(ReferenceGeometry or why it failed, unworn mesh passes computed for it here: 0 from the cache)."""
    from lifepredict.design.geometry_cache import reference_geometry

    try:
        return reference_geometry(scene_dict, cache_dir, key)
    except (InputError, ConvergenceError, ArithmeticError) as exc:
        return f"simulation: {exc}", 0


def evaluate_report(design: Design, cal_dict: dict, quantile: str = "p10", model=None, cache_dir=None) -> DesignRow:
    """The row of what ``report`` runs on the design: ``predict_life_surrogate`` inside the envelope,
    the direct simulation outside (``surrogate_outside``: why). Never raises for a bad design."""
    from lifepredict.calibration.window import WearCalibration
    from lifepredict.gears.surrogate_life import OutsideEnvelope, predict_life_surrogate

    scene, bad = _validate(design, "surrogate")
    if bad is not None:
        return bad
    model, why_not = _load_model(model)
    cal = WearCalibration.from_dict(cal_dict)
    if model is not None:
        try:
            res = predict_life_surrogate(scene, cal, model, force=True)
        except OutsideEnvelope as exc:
            why_not = "; ".join(exc.reasons)
        except (InputError, ConvergenceError, ArithmeticError) as exc:
            return invalid_row(design.design_id, f"simulation: {exc}", "surrogate")
        else:
            return replace(_row_from_result(design.design_id, res, "surrogate"), **band_columns(res, cal, quantile))
    return replace(_cached_direct(design, cal_dict, cache_dir, False)[0], surrogate_outside=why_not)


class ReportLifeModel(_SurrogateSettings):
    """Per design what ``report`` runs (``evaluate_report``): the reference of ``--verify`` for the surrogate."""

    method = "report"

    def predict(self, designs: list[Design]) -> list[DesignRow]:
        cal = self.calibration.to_dict()
        n_jobs, backend, address = local_or_workers(len(designs) * REPORT_S, self.n_jobs, self.backend,
                                                    self.dask_address)
        return parallel_map(evaluate_report, [(d, cal, self.quantile, self.model, self.cache_dir) for d in designs],
                            n_jobs, backend, "report path (surrogate / direct)", self.progress, address)
