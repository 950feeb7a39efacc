"""Gear life on the gear wear surrogate (``method.extrapolation = "surrogate"``, theory §8.11).

Per stage: one mesh pass on the unworn flanks (the path of contact, the operating points,
the unworn wear rate r0 of each flank; the same first pass as the direct simulation's) and the
surrogate's tau_f(H) of both flanks (``GearWearSurrogate``, eq. 8.32). The stage's life is the
flank that first reaches the allowable wear. The wear history handed to the life and the
report (``SurrogateHistory``) has the surrogate's deepest-wear curve with its band; its flank
profiles have the shape of the unworn wear rates (the Winkler path's profiles, which grow
exactly linearly in cycles) scaled to the surrogate's deepest wear, and are labelled so.
There is no worn-profile mesh pass: the worn state of the window check is the direct
simulation's business (the report says which points it checked).

Outside the surrogate's envelope (any stage), ``OutsideEnvelope`` lists why and the caller
runs the direct simulation instead.

A calibration's kD(p, v) law (``calibration.campaign.kd_law_of``): the surrogate learned FE lives at a
constant kD, so a law enters as the fast model's response to it, per flank (``law_factors``): the unworn
pass's rates are deposited again with the local kD(p, v)/k0 (``wear.law_rates``; on the fast model they
stay linear in time), and each flank's tau curve at k0 is multiplied by c_f = max r_f / max r_f,law, the
fast model's ratio of the lives with the law and at the constant k0. The profiles take the law's rate
shape. What this assumes: the FE correction the surrogate learned (FE life / fast life) does not change
with the law. How far it does was measured with the FE flank wear integrating the law
(``LAW_FACTOR_ERROR``); the model band is widened by it on both sides and the record says so.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import ClassVar

import numpy as np

from lifepredict.errors import InputError
from lifepredict.gears.wear import WearHistory
from lifepredict.physics.kd_band import life_quantiles

#: wear levels (fractions of the allowable) at which the surrogate curve is evaluated
CURVE_LEVELS = np.linspace(0.02, 1.0, 50)

#: relative error of the fast-model law factor c_f against the FE flank wear integrating the law (module
#: doc): |(L_FE,law / L_FE,k0) / (L_fast,law / L_fast,k0) - 1|, measured by benchmarks/bench_kd_law.py on
#: micro Si3N4/ZrO2 pairs inside the envelope: kD ~ p^-0.4 v^0.5: -25 % to -37 % (the FE gives the
#: shorter life: its load peaks at the path ends, where the sliding and so the law's kD are highest;
#: those FE runs stay unresolved in mesh positions at 48, so the figure is itself uncertain);
#: kD ~ p^0.5 v^-0.3: -4 % to +3 % (resolved at 12). The worst, rounded up, widens the band both ways
LAW_FACTOR_ERROR = 0.40

#: the method's words (the surrogate record, design.json)
LAW_METHOD = ("kD(p, v) law on the gear surrogate: each flank's FE-trained life at k0 times the fast "
              "model's life ratio with the law / at k0 (unworn pass, local kD at the band mean pressure and "
              "sliding speed); model band widened by the factor's measured error")


class OutsideEnvelope(InputError):
    """A stage lies outside the gear surrogate's training envelope (``reasons``: one line each)."""

    def __init__(self, reasons: list[str]):
        self.reasons = list(reasons)
        super().__init__("outside the gear surrogate's envelope: " + "; ".join(self.reasons))


@dataclass(frozen=True, kw_only=True)
class SurrogateHistory(WearHistory):
    """A WearHistory (lifepredict.gears.wear) filled from the surrogate.

    ``revolutions``/``max_wear_mm``: the limiting flank's curve (model mean); ``revolutions_lo``
    / ``_hi``: the band's cycles for the same wear (``revolution_band()``); ``h1``/``h2``: profiles
    shaped like the unworn rates (module doc); ``first`` = ``last``: the unworn mesh pass;
    ``worn_pass`` False: no worn-profile mesh pass was made.
    """

    worn_pass: ClassVar[bool] = False

    revolutions_lo: np.ndarray
    revolutions_hi: np.ndarray
    life_band_revolutions: tuple
    limiting_flank: int
    law_factors: tuple = (1.0, 1.0)     # c_f of a kD(p, v) law per flank (``law_factors``); 1: constant kD

    def revolution_band(self) -> tuple[np.ndarray, np.ndarray]:
        return self.revolutions_lo, self.revolutions_hi


_MODEL_CACHE: dict = {}


def shipped_model():
    """The shipped gear surrogate (loaded once per process)."""
    from lifepredict.gears.surrogate_build import shipped_model_path
    from surrogate.persist import load_estimator

    p = shipped_model_path()
    if p not in _MODEL_CACHE:
        from lifepredict.gears.surrogate_model import GearWearSurrogate

        _MODEL_CACHE[p] = load_estimator(p, GearWearSurrogate)
    return _MODEL_CACHE[p]


def load_gear_model(path=None):
    """The gear surrogate a report or a design sweep uses: the shipped one (``path`` None) or a user's file
    (what ``lifepredict surrogate build-gear`` writes), loaded once per content (keyed by its sha256)."""
    if path is None:
        return shipped_model()
    import hashlib

    from surrogate.persist import load_estimator

    p = Path(path)
    if not p.is_file():
        raise InputError(f"gear surrogate model {p}: no such file (`lifepredict surrogate build-gear` writes one)",
                         param="gear_model")
    key = ("file", hashlib.sha256(p.read_bytes()).hexdigest())
    if key not in _MODEL_CACHE:
        from lifepredict.gears.surrogate_model import GearWearSurrogate

        _MODEL_CACHE[key] = load_estimator(p, GearWearSurrogate)
    return _MODEL_CACHE[key]


def model_card_of(model=None, model_path=None) -> dict | None:
    """The card of a gear surrogate (``gears.surrogate_card``): the one beside its file ``model_path``; the
    shipped card for the shipped model (``model`` None or the loaded shipped one; nothing is loaded to tell);
    else None (a model object with no file: nothing says how it scored)."""
    from lifepredict.gears.surrogate_card import card_path_of, read_card

    if model_path is not None:
        return read_card(card_path_of(model_path))
    from lifepredict.gears.surrogate_build import shipped_card_path, shipped_model_path

    shipped = model is None or model is _MODEL_CACHE.get(shipped_model_path())
    return read_card(shipped_card_path()) if shipped else None


def gear_model_or_reason(path=None):
    """(model, None), or (None, why there is no gear surrogate) for a report or a sweep to fall back on. A
    user's model file (``path``) that is missing or broken is an error (InputError), not a fallback."""
    try:
        return load_gear_model(path), None
    except InputError as exc:
        if path is not None:
            raise
        return None, f"no gear surrogate model ({exc})"


def envelope_groups(scene) -> list[dict]:
    """Per stage of ``scene``: its groups (``surrogate_doe.stage_groups``, as a flat dict) with the allowable
    wear and the tooth deflection P'/c' (``allowable_mm``, ``deflection_mm``), so that an envelope
    message on their ratio computes it (``surrogate.gear_doe.wear_over_deflection_text``)."""
    from dataclasses import fields

    from lifepredict.gears.surrogate_doe import stage_groups

    out = []
    for st in scene.stages:
        g = stage_groups(scene, st)
        out.append({**{f.name: getattr(g, f.name) for f in fields(g)}, "allowable_mm": scene.allowable_wear_mm,
                    "deflection_mm": st.load_n_mm / st.mesh_stiffness_n_mm2})
    return out


def envelope_reasons(scene, model, groups: list[dict] | None = None) -> list[str]:
    """Every reason a stage of ``scene`` lies outside ``model``'s envelope (stage-prefixed); ``groups``:
    the scene's ``envelope_groups`` if the caller has them."""
    out = []
    for st, g in zip(scene.stages, groups or envelope_groups(scene)):
        out += [f"{st.name}: {r}" for r in model.envelope_violations(g)]
    return out


def law_factors(stage, first, grids, kd_law) -> tuple[tuple, tuple]:
    """((c1, c2), (rate1, rate2) with the law): the fast model's life ratio with kD(p, v)/k0 = ``kd_law`` /
    at k0 on each flank (max r_f / max r_f,law of the unworn pass ``first``; module doc) and the law's
    rates (the profile shape)."""
    from lifepredict.gears.wear import law_rates

    r = law_rates(stage.geometry, stage.omega1_rad_s, first, grids, kd_law)
    return (float(first.rate1.max() / r[0].max()), float(first.rate2.max() / r[1].max())), r


def surrogate_stage_history(scene, stage, kd: float, model, check_envelope: bool = True,
                            first=None, kd_law=None) -> SurrogateHistory:
    """One stage's SurrogateHistory (module doc); OutsideEnvelope if the stage is outside the envelope
    (``check_envelope=False``: the caller has checked every stage already). ``first``: the stage's
    unworn mesh pass if the caller has it (e.g. design's scaled copy of its geometry's pass), else made here.
    ``kd_law``: a calibration's kD(p, v)/k0 (``PowerLaw.factor``; ``kd`` is then k0): ``law_factors``."""
    from lifepredict.gears.surrogate_doe import stage_groups
    from lifepredict.gears.wear import flank_grids, mesh_pass

    groups = stage_groups(scene, stage)
    if check_envelope:
        bad = model.envelope_violations(groups)
        if bad:
            raise OutsideEnvelope([f"{stage.name}: {r}" for r in bad])
    g = stage.geometry
    grids = flank_grids(g, 481)
    zero = np.zeros(481)
    n1, n2 = stage.meshes_per_input_rev1, stage.meshes_per_input_rev2
    if first is None:
        first = mesh_pass(g, stage.omega1_rad_s, stage.load_n_mm, stage.ec_mpa, stage.mesh_stiffness_n_mm2, zero,
                          zero, grids, 241, sharing="worn", meshes_per_rev=(n1, n2), friction=stage.friction)
    from lifepredict.gears.surrogate_model import flank_descriptors

    descs = flank_descriptors(stage, first)     # r0 (eq. 8.32) and the rate profile of each flank
    shapes, cf, widen = (first.rate1, first.rate2), (1.0, 1.0), 1.0
    if kd_law is not None:
        cf, shapes = law_factors(stage, first, grids, kd_law)
        widen = 1.0 + LAW_FACTOR_ERROR
    m = scene.module_mm
    H_allow = scene.allowable_wear_mm / m
    to_rev = m / (kd * stage.load_n_mm * n1)           # eq. 8.29: N = tau m / (kD P' n1)
    H = CURVE_LEVELS * H_allow
    curves = []
    for f in (1, 2):
        mean, lo, hi = model.predict_tau(groups, H, f, descs[f - 1])
        c = cf[f - 1]
        curves.append((mean * c, lo * c / widen, hi * c * widen))
    lim = 1 if curves[0][0][-1] <= curves[1][0][-1] else 2
    mean, lo, hi = (c * to_rev for c in curves[lim - 1])
    # each flank's deepest wear at the limiting flank's cycles (tau monotone in H)
    depth = []
    for f in (1, 2):
        tau_f = curves[f - 1][0] * to_rev
        # wear starts at 0 at N = 0 (the rigid estimate's line below the first curve point)
        depth.append(np.interp(mean, np.concatenate([[0.0], tau_f]), np.concatenate([[0.0], H * m]), right=np.nan))
    # the other flank's depth beyond its curve (it never reached the allowable): linear in cycles
    other = 2 - lim
    d = depth[other]
    beyond = np.isnan(d)
    if beyond.any():
        tau_o = curves[other][0] * to_rev
        d[beyond] = mean[beyond] * (H[-1] * m / tau_o[-1])
    rev = np.concatenate([[0.0], mean])
    profiles = []
    for f in (1, 2):
        shape = shapes[f - 1] / shapes[f - 1].max()
        profiles.append(np.concatenate([[0.0], depth[f - 1]])[:, None] * shape[None, :])
    return SurrogateHistory(kd, scene.allowable_wear_mm, grids, rev, profiles[0], profiles[1], float(mean[-1]),
                            first, first, revolutions_lo=np.concatenate([[0.0], lo]),
                            revolutions_hi=np.concatenate([[0.0], hi]),
                            life_band_revolutions=(float(lo[-1]), float(hi[-1])), limiting_flank=lim,
                            law_factors=cf)


def predict_life_surrogate(scene, calibration, model=None, force: bool = False, progress=None, first_passes=None,
                           model_path=None):
    """The life of ``scene`` on the gear surrogate (``model``: default the shipped one; ``model_path``: the
    file it came from, named in the record, default the shipped file).

    Same LifeResult as ``lifepredict.gears.life.predict_life`` (same kD band, window guard and
    criterion, through ``life_from_stages``), with ``wear_method`` "fe" (what the surrogate
    learned), ``extrapolation`` "surrogate" and ``surrogate``: the model's band of each
    stage's life at the calibrated kD, its training and held-out figures. Raises
    ``OutsideEnvelope`` if any stage lies outside the model's envelope. ``first_passes``: per stage its
    unworn mesh pass, if the caller has them (``surrogate_stage_history``'s ``first``).
    """
    from lifepredict.gears.life import StageResult, life_from_stages

    from lifepredict.calibration.campaign import kd_law_of

    model = shipped_model() if model is None else model
    groups = envelope_groups(scene)     # the envelope's and the held-out record's (``_with_surrogate``)
    reasons = envelope_reasons(scene, model, groups)
    if reasons:
        raise OutsideEnvelope(reasons)
    law = kd_law_of(calibration)
    stages = []
    for i, st in enumerate(scene.stages):
        if progress:
            progress(f"gear surrogate: {st.name}")
        first = None if first_passes is None else first_passes[i]
        stages.append(StageResult(st, surrogate_stage_history(scene, st, law.k0 if law else calibration.kd, model,
                                                              check_envelope=False, first=first,
                                                              kd_law=law.factor if law else None)))
    from lifepredict.errors import OutOfWindowError

    try:
        res = life_from_stages(scene, calibration, stages, force, wear_method="fe", extrapolation="surrogate")
    except OutOfWindowError as exc:
        # refused: the computed life goes with the refusal, with what the surrogate said (REFUSED-marked)
        if getattr(exc, "result", None) is not None:
            exc.result = _with_surrogate(exc.result, stages, calibration, model, model_path, groups)
        raise
    return _with_surrogate(res, stages, calibration, model, model_path, groups)


def _law_record(stages, calibration) -> dict:
    """The ``kd_law`` entry of the surrogate record (a calibration with a law), else nothing."""
    from lifepredict.calibration.campaign import kd_law_of

    if kd_law_of(calibration) is None:
        return {}
    return {"kd_law": {"method": LAW_METHOD, "factor_error": LAW_FACTOR_ERROR,
                       "factors": {sr.stage.name: {sr.stage.flank1: sr.history.law_factors[0],
                                                   sr.stage.flank2: sr.history.law_factors[1]} for sr in stages}}}


def _adaptive_words(rounds: int) -> str:
    """How an adaptive build's training runs were chosen (report.json ``surrogate.trained_on``)."""
    if rounds == 0:
        return "seeded adaptive design: a Latin hypercube start block; the held-out targets held after it"
    return (f"seeded adaptive design: a Latin hypercube start block, then {rounds} round{'s' if rounds > 1 else ''} "
            "of runs the model picked (where its band was widest, or beside its largest left-out errors)")


def low_fidelity_record(model) -> dict:
    """The model's low fidelity (report.json ``surrogate.low_fidelity``): the fast model's H / r0 alone, or shortened
    by the transient of the elastic sharing with its fitted coefficients (``GearWearSurrogate(transient=True)``,
    theory §8.11 eq. 8.32a) and how they were fitted (``transient_fit``); a model saved before the option has none."""
    if not getattr(model, "transient", False):
        return {"transient": False, "words": "the fast model (Winkler path, H / r0)"}
    b1, b2 = (float(v) for v in model.transient_coef_)
    fit = getattr(model, "transient_fit", "lstsq")     # a model of before: least squares
    how = "least squares" if fit == "lstsq" else "Huber's loss"
    return {"transient": True, "transient_coef": [b1, b2], "transient_fit": fit,
            "words": "the fast model shortened by the transient of the elastic sharing while the wear is comparable "
                     f"with the tooth deflection (eq. 8.32a, b = {b1:.3g}, {b2:.3g} by {how})"}


def _with_surrogate(res, stages, calibration, model, model_path, groups):
    """``res`` with the gear surrogate's record (``surrogate``) and warnings (``groups``: the scene's
    ``envelope_groups``, one per stage)."""
    from lifepredict.gears.surrogate_card import held_out_warning, path_end_warning, stage_held_out
    from lifepredict.gears.surrogate_model import flank_descriptors

    lim = next(sr for sr in stages if sr.stage.name == res.limiting.stage)
    lo, hi = lim.history.life_band_revolutions
    card = model_card_of(model, model_path)
    # the limiting flank's unworn descriptors (its path-end rate), from the pass the life was predicted on
    held = {sr.stage.name: stage_held_out(card, g, flank_descriptors(sr.stage, sr.history.first)
                                          [sr.history.limiting_flank - 1]) for sr, g in zip(stages, groups)}
    kq = res.kd_quantiles
    # fitted attributes of models built before they were recorded (surrogate.persist loads those too)
    prov = getattr(model, "provenance_", {}) or {}
    surrogate = {
        "used": True, "model": "lifepredict/data/gear_surrogate.skops" if model_path is None else str(model_path),
        "trained_on": f"{model.n_fe_runs_} FE flank wear runs resolved in mesh positions ("
                      + (_adaptive_words(int(prov["adaptive_round"])) if "adaptive_round" in prov
                         else "seeded Latin hypercube in gear groups") + ")",
        "low_fidelity": low_fidelity_record(model),
        "band_sigma": model.band_sigma, "band_scale": model.band_scale_,
        "band_scale_by_mesh": dict(getattr(model, "band_scale_by_mesh_", None) or {}),
        "band_scale_by_zone": dict(getattr(model, "band_scale_by_zone_", None) or {}),
        "band_scale_by_regime": dict(getattr(model, "band_scale_by_regime_", None) or {}),
        "life_band_cycles_at_kd": [lo, hi],
        # the band ends scale with kD as the life does: the lower end at the P10 life, the upper at the P90
        "life_band_cycles": {"p10_lo": life_quantiles(lo, calibration.kd, kq)["p10"],
                             "p90_hi": life_quantiles(hi, calibration.kd, kq)["p90"]},
        "stages": {sr.stage.name: {"life_cycles_at_kd": sr.history.life_revolutions,
                                   "band_cycles_at_kd": list(sr.history.life_band_revolutions),
                                   "limiting_flank": sr.stage.flank1 if sr.history.limiting_flank == 1
                                   else sr.stage.flank2,
                                   # the card's held-out figures in the stage's regime (gears.surrogate_card)
                                   "held_out": held[sr.stage.name]} for sr in stages},
        "holdout": prov.get("holdout"),
        **_law_record(stages, calibration),
        "not_computed": "worn-profile mesh pass (worn pressures, the worn state of the window check); flank "
                        "profiles drawn with the shape of the unworn wear rates",
    }
    warnings = list(res.warnings)
    by_mesh = (prov.get("unresolved_runs") or {}).get("by_mesh", {}).get("internal", {})
    if lim.stage.geometry.internal and by_mesh.get("unresolved"):
        warnings.append(
            f"{lim.stage.name} is an internal mesh: the FE flank wear this model learned from was not resolved in "
            f"mesh positions on {by_mesh['unresolved']} of {by_mesh['runs']} sampled internal meshes (left out of "
            "the fit: their FE life moved with the position count, by up to ~20 % per doubling, where the worn "
            "contact moved along the flank by more than the position spacing or the deepest wear sat at a path "
            "end, docs/fe_wear.md): this life is less certain than its band")
    warnings += [w for name, rec in held.items() for w in (held_out_warning(name, rec), path_end_warning(name, rec))
                 if w]
    if card is None and model_path is not None:
        warnings.append(f"no model card beside {model_path} ({Path(model_path).with_suffix('.json').name}, written by "
                        "`surrogate build-gear`): how this model scored on held-out FE runs is unknown")
    from lifepredict.gears.fe import tooth_mesh_refusal

    for sr in stages:
        why = tooth_mesh_refusal(res.scene, sr.stage)
        if why:
            warnings.append(f"{sr.stage.name}: the FE flank wear cannot mesh these teeth ({why}): no FE run trained "
                            "or checked the surrogate on this tooth form, so its life here is the fast model's with "
                            "a correction learned on other teeth")
    if surrogate.get("kd_law"):
        warnings.append(f"{LAW_METHOD} (x/ {1 + LAW_FACTOR_ERROR:g}: the FE flank wear with a kD ~ p^-0.4 v^0.5 law "
                        "gave up to 37 % shorter lives than this factor, benchmarks/bench_kd_law.py)")
    warnings.append(
        f"life from the gear surrogate (FE-trained, theory §8.11): model band of the limiting stage's life "
        f"{lo:.4g}..{hi:.4g} cycles at the calibrated kD; the window check uses the unworn operating points "
        "(no worn-profile pass); run with direct simulation for the worn state")
    return replace(res, surrogate=surrogate, warnings=warnings)
