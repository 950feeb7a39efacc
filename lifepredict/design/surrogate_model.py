"""The gear wear surrogate as a design ``LifeModel`` (``--method surrogate``, the default).

``SurrogateLifeModel`` gives a design inside the surrogate's envelope the life ``report`` gives
it (``gears.surrogate_life.predict_life_surrogate``, theory §8.11): the same life quantiles,
limiting stage / gear / flank / position and window verdict (tests/test_design_surrogate.py,
1e-9). Outside the envelope (any stage) the design falls back to the Winkler-exact scaled model
(``model.ScaledLifeModel``, what ``report --direct`` gives), and its row says so (``method``
"scaled...", ``surrogate_outside``: the reasons).

Why one mesh pass per geometry serves every variant. The surrogate's inputs per stage are the
groups (``surrogate_doe.stage_groups``: load group, wear group, nu, ...; computed per design)
and the descriptors of the unworn Winkler mesh pass (``descriptors_from_pass``). That pass's
rates are proportional to the load per face width q and contain neither the speed nor the
elastic constants (``model`` module docstring), its Hertz pressures scale as sqrt(q Ec) and its
sliding speeds as the input speed. So the pass of one member of a geometry group (module,
pressure angle, teeth, shifts, planets: ``model.geometry_key``), scaled per design, is the
design's own pass to round-off, and only the GP (``GearWearSurrogate.predict_tau``) is evaluated
per design: the row is ``predict_life_surrogate`` given those passes (``first_passes``), so life,
band, limiting flank point and window are report's own; the test compares them with
``predict_life_surrogate`` run from scratch on each design.

``ReportLifeModel``: what ``report`` runs, per design (the surrogate inside, the direct
simulation outside); ``--verify`` checks the sweep against it.
"""
from __future__ import annotations

import math
import time
from dataclasses import replace


from lifepredict.errors import ConvergenceError, InputError
from lifepredict.design.model import Design, DesignRow, _cached_direct, _row_from_result, _validate, invalid_row
from lifepredict.design.runner import parallel_map
from lifepredict.design.scaled_model import ScaledLifeModel, geometry_key
from lifepredict.physics.kd_band import life_quantiles


def _load_model(model):
    """(model, None), or (None, why the surrogate cannot be used) as ``report`` words it."""
    if model is not None:
        return model, None
    from lifepredict.gears.surrogate_life import shipped_model

    try:
        return shipped_model(), None
    except InputError as exc:
        return None, f"no gear surrogate model ({exc})"


def reference_passes(scene_dict: dict, kd: float, model) -> list[tuple]:
    """Per stage of the scene: (stage, unworn MeshPass, flank grids) of ``surrogate_stage_history``
    (the very pass ``report`` makes; envelope not checked: only the pass is used)."""
    from lifepredict.gears.geometry import scene_from_dict
    from lifepredict.gears.surrogate_life import surrogate_stage_history

    model = _load_model(model)[0]
    scene = scene_from_dict(scene_dict, "design")
    out = []
    for st in scene.stages:
        h = surrogate_stage_history(scene, st, kd, model, check_envelope=False)
        out.append((st, h.first, h.grids))
    return out


def scaled_pass(ref_stage, ref_pass, stage):
    """The unworn mesh pass of ``stage`` from its geometry's reference pass (module doc): rates and
    loads ~ q, Hertz p_max ~ sqrt(q Ec), half width ~ sqrt(q / Ec), sliding ~ input speed.
    ``shift_mm`` (a diagnostic, not used by the life or the window) is the reference's."""
    fq = stage.load_n_mm / ref_stage.load_n_mm
    fp = math.sqrt(stage.load_n_mm * stage.ec_mpa / (ref_stage.load_n_mm * ref_stage.ec_mpa))
    fb = math.sqrt(stage.load_n_mm * ref_stage.ec_mpa / (ref_stage.load_n_mm * stage.ec_mpa))
    fv = stage.omega1_rad_s / ref_stage.omega1_rad_s
    raw = ref_pass.p_max_raw_mpa
    return replace(ref_pass, rate1=ref_pass.rate1 * fq, rate2=ref_pass.rate2 * fq, load_n_mm=ref_pass.load_n_mm * fq,
                   p_max_mpa=ref_pass.p_max_mpa * fp, b_mm=ref_pass.b_mm * fb,
                   sliding_mm_s=ref_pass.sliding_mm_s * fv, p_max_raw_mpa=None if raw is None else raw * fp)


def band_columns(res, calibration, quantile: str) -> dict:
    """The model band of a surrogate life at ``quantile`` (report's ``surrogate.life_band_cycles_at_kd``
    turned to that quantile's kD), and an empty ``surrogate_outside``: the ``DesignRow`` fields the gear
    surrogate adds to its rows (``dataclasses.replace``)."""
    lo, hi = res.surrogate["life_band_cycles_at_kd"]
    return {"life_cycles_band_lo": life_quantiles(lo, calibration.kd, res.kd_quantiles)[quantile],
            "life_cycles_band_hi": life_quantiles(hi, calibration.kd, res.kd_quantiles)[quantile],
            "surrogate_outside": ""}


def surrogate_row(design_id: str, scene, refs, model, calibration, quantile: str = "p10") -> DesignRow:
    """The row of a design inside the envelope: ``predict_life_surrogate`` on the design
    with its geometry's reference passes scaled to it (``scaled_pass``) instead of new mesh passes."""
    from lifepredict.gears.surrogate_life import predict_life_surrogate

    passes = [scaled_pass(ref_st, ref_mp, st) for st, (ref_st, ref_mp, _) in zip(scene.stages, refs)]
    # force: out-of-window designs keep a (marked) life so the maps show them (as the direct model)
    res = predict_life_surrogate(scene, calibration, model, force=True, first_passes=passes)
    return replace(_row_from_result(design_id, res, "surrogate"), **band_columns(res, calibration, quantile))


class _SurrogateSettings:
    """The run settings the surrogate-based models share: the calibration, the parallel run
    (``n_jobs``, ``backend``, ``progress``), the direct-run cache, the band quantile and the model."""

    def __init__(self, calibration, n_jobs: int = 1, backend: str = "local", cache_dir=None, progress: bool = False,
                 quantile: str = "p10", model=None):
        self.calibration = calibration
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
                 quantile: str = "p10", model=None, exact_window_if=None):
        super().__init__(calibration, n_jobs, backend, cache_dir, progress, quantile, model)
        self.exact_window_if = exact_window_if

    def predict(self, designs: list[Design]) -> list[DesignRow]:
        from lifepredict.gears.surrogate_life import envelope_reasons

        t0 = time.perf_counter()
        model, why_not = _load_model(self.model)
        rows: list[DesignRow | None] = [None] * len(designs)
        scenes, outside, groups = {}, {}, {}
        for i, d in enumerate(designs):
            scene, bad = _validate(d, self.method)
            if bad is not None:
                rows[i] = bad
                continue
            reasons = [why_not] if model is None else envelope_reasons(scene, model)
            if reasons:
                outside[i] = "; ".join(reasons)
            else:
                scenes[i] = scene
                groups.setdefault(geometry_key(d.scene), []).append(i)
        keys = list(groups)
        cal = self.calibration
        refs = parallel_map(_reference_task, [(designs[groups[k][0]].scene, cal.kd, self.model) for k in keys],
                            self.n_jobs, self.backend, "gear surrogate: unworn mesh passes (one per geometry)",
                            self.progress)
        for k, ref in zip(keys, refs):
            for i in groups[k]:
                if isinstance(ref, str):
                    rows[i] = invalid_row(designs[i].design_id, ref, self.method)
                else:
                    rows[i] = surrogate_row(designs[i].design_id, scenes[i], ref, model, cal, self.quantile)
        fb_stats = {}
        if outside:
            idx = list(outside)
            fallback = ScaledLifeModel(cal, self.n_jobs, self.backend, self.cache_dir, self.progress,
                                       exact_window_if=self.exact_window_if)
            for i, r in zip(idx, fallback.predict([designs[i] for i in idx])):
                rows[i] = replace(r, surrogate_outside=outside[i])
            fb_stats = fallback.stats_
        self.stats_ = {"seconds": time.perf_counter() - t0,
                       "geometries": len(keys) + fb_stats.get("geometries", 0), "surrogate_geometries": len(keys),
                       "inside_envelope": sum(len(v) for v in groups.values()), "outside_envelope": len(outside),
                       "borderline_exact": fb_stats.get("borderline_exact", 0),
                       "borderline_unresolved": fb_stats.get("borderline_unresolved", 0)}
        return rows


def _reference_task(scene_dict, kd, model):
    try:
        return reference_passes(scene_dict, kd, model)
    except (InputError, ConvergenceError, ArithmeticError) as exc:
        return f"simulation: {exc}"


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
        return parallel_map(evaluate_report, [(d, cal, self.quantile, self.model, self.cache_dir) for d in designs],
                            self.n_jobs, self.backend, "report path (surrogate / direct)", self.progress)
