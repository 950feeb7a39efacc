"""Duty cycles: the flank wear and the life of a stage over the ``[[duty]]`` bins of a scene.

A duty cycle is a set of bins (input torque, input speed, share of the operating time, drive
direction; ``geometry.DutyBin``); without ``[[duty]]`` the scene's ``[operation]`` is the one bin.
The bins alternate much faster than the flanks wear (a bin lasts minutes, the life is hours to
years), so the wear of a flank point after t operating hours is the sum of the bins' Archard wear:

    h(x, t) = t * sum_i share_i * rdot_i(x),     rdot_i = wear per operating hour in bin i alone.

On the fast model (the Winkler path of ``lifepredict.gears.wear`` with the quasi-steady worn load
sharing, ``worn_load_sharing``) rdot_i does not depend on the worn profile: the sharing P_k depends
only on the kinematics and the deposit of each traverse interval on the nominal contact points,
so one unworn mesh pass per bin and stage gives it exactly, and a flank's wear grows linearly in
time. When every bin limits at the same flank point x*, the life is

    L = h_allow / sum_i share_i rdot_i(x*) = 1 / sum_i (share_i / L_i),   L_i = h_allow / rdot_i(x*)

(Miner's rule for wear; tests/test_duty.py checks it against single-bin ``predict_life`` runs).

A calibration's kD(p, v) law (``calibration.campaign.kd_law_of``) enters each bin's rates at that bin's
band mean pressure and sliding speed along its path (``wear.mesh_pass``); those are the unworn kinematics
too, so the rates stay linear in time and the sum above holds per flank point. A power law scales
uniformly along the flank from bin to bin (p ~ sqrt(q), v ~ the input speed), so bins that limit at one
point without the law still do with it (tests/test_duty_law.py).
In general the flank point that limits the mix is the maximum of the summed profile.

Reversing drive: a "reverse" bin turns the stage the other way under load, so every mesh loads
the other flank of each tooth (the coast flank). Its wear accumulates on those flanks, apart from
the forward bins'. A planet is loaded on both flanks already (the sun mesh on one, the ring mesh on
the other); reversed, the sun mesh loads the flank the ring mesh loads forward and vice versa, so a
planet flank sums the wear of both meshes over the radius (each mesh's profile interpolated onto the
other's flank grid). The other gears' coast flanks are their own.

The gear surrogate and the FE flank wear are per bin (``bin_factors``): each bin alone on the model
gives a life per stage; that bin's fast-model wear rates on that stage are scaled to it, then summed
as above (the fast model's profile shapes, the model's magnitudes).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from lifepredict.errors import InputError
from lifepredict.gears.geometry import DutyBin, GearScene, MeshStage
from lifepredict.gears.wear import MeshPass, WearHistory, flank_grids, mesh_pass

#: flank grid nodes and traverse positions of the fast model (``simulate_wear``'s defaults: the
#: single-bin lives it gives are the reference of the accumulation)
N_NODES, N_POSITIONS = 481, 241
#: stored states of a duty wear history (linear in time: two would do; 41 for the plots)
N_STATES = 41


def duty_bins(scene: GearScene) -> tuple[DutyBin, ...]:
    """The scene's ``[[duty]]`` bins, or ``[operation]`` as the one forward bin."""
    return tuple(scene.duty) or (DutyBin(scene.input_torque_n_mm, scene.input_speed_rpm, 1.0, "forward"),)


def mean_speed_rpm(bins) -> float:
    """Time-weighted mean input speed: input revolutions per operating minute of the mix."""
    return float(sum(b.time_share * b.input_speed_rpm for b in bins))


def bin_stage(scene: GearScene, stage: MeshStage, b: DutyBin) -> MeshStage:
    """``stage`` under bin ``b``: loads scale with the input torque, speeds with the input speed
    (the scene's load and kinematics are linear in both, ``geometry``)."""
    return replace(stage, load_n_mm=stage.load_n_mm * b.input_torque_n_mm / scene.input_torque_n_mm,
                   omega1_rad_s=stage.omega1_rad_s * b.input_speed_rpm / scene.input_speed_rpm)


def bin_scene(scene: GearScene, b: DutyBin) -> GearScene:
    """The scene run at bin ``b`` alone (no duty cycle): what ``[operation]`` = the bin gives."""
    return replace(scene, stages=tuple(bin_stage(scene, st, b) for st in scene.stages),
                   input_torque_n_mm=b.input_torque_n_mm, input_speed_rpm=b.input_speed_rpm, duty=())


def reverse_flank_names(scene: GearScene) -> dict:
    """{forward flank name: the flank a reversed drive loads instead}: a planet's two loaded flanks
    swap; any other flank's coast side is ``NAME (reverse flank)``."""
    by_gear: dict = {}
    for st in scene.stages:
        by_gear.setdefault(st.gear1.name, []).append(st.flank1)
        by_gear.setdefault(st.gear2.name, []).append(st.flank2)
    out = {}
    for names in by_gear.values():
        two = len(set(names)) == 2
        for n in names:
            out[n] = [m for m in names if m != n][0] if two else f"{n} (reverse flank)"
    return out


@dataclass(frozen=True)
class BinPass:
    """One bin on one stage: the unworn mesh pass and the wear rates per operating hour in that bin."""

    bin: DutyBin
    stage: MeshStage           # the bin's stage (load and speed of the bin)
    mesh: MeshPass
    rate1_mm_h: np.ndarray     # gear 1 flank grid
    rate2_mm_h: np.ndarray


def bin_pass(scene: GearScene, stage: MeshStage, b: DutyBin, kd: float, grids, kd_law=None) -> BinPass:
    """The fast model's unworn mesh pass of ``stage`` in bin ``b`` and its wear rates [mm/h]. ``kd_law``: a
    calibration's kD(p, v)/k0 (``PowerLaw.factor``; ``kd`` is then k0), evaluated along the bin's own path
    (its band pressure and sliding speed: the fast model's rates stay independent of the worn profile)."""
    st = bin_stage(scene, stage, b)
    zero = np.zeros(len(grids[0].s_mm))
    mp = mesh_pass(st.geometry, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2, zero, zero,
                   grids, N_POSITIONS, sharing="worn",
                   meshes_per_rev=(st.meshes_per_input_rev1, st.meshes_per_input_rev2), pressure=True,
                   kd_law=kd_law, friction=st.friction)
    rev_h = 60.0 * b.input_speed_rpm
    return BinPass(b, st, mp, kd * st.meshes_per_input_rev1 * mp.rate1 * rev_h,
                   kd * st.meshes_per_input_rev2 * mp.rate2 * rev_h)


@dataclass(frozen=True)
class FlankRate:
    """A contribution to one physical flank: wear per operating hour of the mix on a radius grid."""

    radius_mm: np.ndarray
    rate_mm_h: np.ndarray


def flank_rates(scene: GearScene, passes: dict, bins, factors: dict | None = None) -> dict:
    """{physical flank name: [FlankRate]} of the mix: every bin's rates times its time share (and its
    surrogate factor, ``surrogate_factors``), on the flank the bin's direction loads
    (``reverse_flank_names``). ``passes``: {(stage, bin index): BinPass}."""
    rev = reverse_flank_names(scene)
    factors = factors or {}
    out: dict = {}
    for st in scene.stages:
        g1, g2 = passes[(st.name, 0)].grids
        for i, b in enumerate(bins):
            bp = passes[(st.name, i)].bin_pass
            for name, grid, rate in ((st.flank1, g1, bp.rate1_mm_h), (st.flank2, g2, bp.rate2_mm_h)):
                flank = name if b.direction == "forward" else rev[name]
                f = factors.get((st.name, i), 1.0)
                out.setdefault(flank, []).append(FlankRate(grid.radius_mm, b.time_share * f * rate))
    return out


def summed_rate(contribs: list, radius_mm: np.ndarray) -> np.ndarray:
    """The mix's wear per hour on ``radius_mm`` (a flank grid): every contribution interpolated in
    radius (zero outside the radii its mesh loads)."""
    return sum(np.interp(radius_mm, c.radius_mm, c.rate_mm_h, left=0.0, right=0.0) for c in contribs)


@dataclass(frozen=True)
class _Grids:
    grids: tuple
    bin_pass: BinPass


def duty_passes(scene: GearScene, kd: float, bins=None, kd_law=None) -> dict:
    """{(stage name, bin index): _Grids} with every bin's unworn pass on every stage (one pass each);
    ``kd_law``: as ``bin_pass``."""
    bins = bins or duty_bins(scene)
    out = {}
    for st in scene.stages:
        grids = flank_grids(st.geometry, N_NODES)
        for i, b in enumerate(bins):
            out[(st.name, i)] = _Grids(grids, bin_pass(scene, st, b, kd, grids, kd_law))
    return out


def duty_stage_results(scene: GearScene, kd: float, allowable_mm: float, passes: dict | None = None,
                       factors: dict | None = None):
    """(stage results of the mix, window stage results, mean speed [1/min]) of the fast model.

    Stage results: one per stage and drive side used (``NAME (reverse)``: the coast flanks), each
    with a ``WearHistory`` that is linear in input revolutions (``N_STATES`` states up to its own
    life at the mean speed); ``first`` is the pass of the bin that wears most, ``last`` that bin's
    pass on the final profile. Window stage results: every bin's unworn and final passes (the window
    check covers the operating points of every bin)."""
    from lifepredict.gears.life import StageResult

    bins = duty_bins(scene)
    passes = passes or duty_passes(scene, kd, bins)
    rates = flank_rates(scene, passes, bins, factors)
    rpm = mean_speed_rpm(bins)
    rev = reverse_flank_names(scene)
    results, window = [], []
    for direction in ("forward", "reverse"):
        idx = [i for i, b in enumerate(bins) if b.direction == direction]
        if not idx:
            continue
        for st in scene.stages:
            g = passes[(st.name, 0)].grids
            variant = st if direction == "forward" else replace(st, name=f"{st.name} (reverse)",
                                                                flank1=rev[st.flank1], flank2=rev[st.flank2])
            r1 = summed_rate(rates[variant.flank1], g[0].radius_mm) / (60.0 * rpm)    # mm per input rev
            r2 = summed_rate(rates[variant.flank2], g[1].radius_mm) / (60.0 * rpm)
            peak = max(r1.max(), r2.max())
            if not peak > 0:
                raise InputError(f"duty cycle: the {variant.name} mesh produces no wear")
            life = allowable_mm / peak
            revs = np.linspace(0.0, life, N_STATES)
            h1, h2 = revs[:, None] * r1, revs[:, None] * r2
            # the bin that wears this side most gives the stage's operating state (first / last pass)
            top = max(idx, key=lambda i: b_wear(passes[(st.name, i)].bin_pass))
            hist_passes = {}
            for i in idx:
                bp = passes[(st.name, i)].bin_pass
                last = _final_pass(bp, h1[-1], h2[-1], g)
                hist_passes[i] = last
                window.append(StageResult(variant, WearHistory(kd, allowable_mm, g, revs, h1, h2, life, bp.mesh,
                                                               last)))
            top_pass = passes[(st.name, top)].bin_pass
            results.append(StageResult(variant, WearHistory(kd, allowable_mm, g, revs, h1, h2, life, top_pass.mesh,
                                                            hist_passes[top])))
    return results, window, rpm


def b_wear(bp: BinPass) -> float:
    """How much a bin wears (its time share times its peak wear per hour): picks the stage's state."""
    return bp.bin.time_share * max(bp.rate1_mm_h.max(), bp.rate2_mm_h.max())


def _final_pass(bp: BinPass, h1: np.ndarray, h2: np.ndarray, grids) -> MeshPass:
    """The bin's mesh pass on the mix's final profile (worn band pressure for the window check)."""
    st = bp.stage
    return mesh_pass(st.geometry, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2, h1, h2, grids,
                     N_POSITIONS, sharing="worn", meshes_per_rev=(st.meshes_per_input_rev1, st.meshes_per_input_rev2),
                     pressure=True, friction=st.friction)


def kd_and_law(calibration) -> tuple:
    """(kD the rates are multiplied by, kD(p, v)/k0 or None): a calibration's constant kD, or its law's k0
    and ``PowerLaw.factor`` (``calibration.campaign.kd_law_of``; as ``gears.life.predict_life``)."""
    from lifepredict.calibration.campaign import kd_law_of

    law = kd_law_of(calibration)
    return (law.k0, law.factor) if law else (calibration.kd, None)


def duty_scene(scene: GearScene) -> GearScene:
    """The scene as the life of its mix reports it: input speed = the mean speed (so input revolutions
    and operating hours convert as for one bin), the assumptions naming the duty cycle."""
    bins = duty_bins(scene)
    notes = [f"duty cycle of {len(bins)} bins; Archard wear summed over the bins by time share (linear in "
             "each bin's wear rate); input speed = the time-weighted mean"]
    assumptions = tuple(a for a in scene.assumptions if "unidirectional" not in a or
                        not any(b.direction == "reverse" for b in bins))
    if any(b.direction == "reverse" for b in bins):
        notes.append("reversing bins load the other flank of every tooth (a planet: its other loaded flank)")
    return replace(scene, input_speed_rpm=mean_speed_rpm(bins), assumptions=assumptions + tuple(notes))


def predict_duty_life(scene: GearScene, calibration, force: bool = False, surrogate=None, fe: bool = False,
                      positions: int | None = None, progress=None):
    """The life of the scene's duty cycle (a ``LifeResult`` with the duty's stage results; the window
    check covers every bin's operating points): on the fast model, or with ``surrogate`` (a gear
    surrogate model, or True for the shipped one) every bin's wear rates corrected per stage by the
    surrogate (``surrogate_factors``; ``OutsideEnvelope`` when a bin lies outside it), or with ``fe``
    by the FE flank wear of each bin (``fe_factors``, ``positions`` per base pitch; minutes per bin)."""
    from lifepredict.errors import OutOfWindowError
    from lifepredict.gears.life import life_from_stages

    bins = duty_bins(scene)
    kd, law = kd_and_law(calibration)
    passes = duty_passes(scene, kd, bins, law)
    factors, record, how = None, None, {}
    if fe:
        factors, record = fe_factors(scene, calibration, passes, positions, progress)
        how = {"wear_method": "fe"}
    elif surrogate:
        factors, record = surrogate_factors(scene, calibration, passes, None if surrogate is True else surrogate)
        how = {"wear_method": "fe", "extrapolation": "surrogate"}
    stages, window, _ = duty_stage_results(scene, kd, scene.allowable_wear_mm, passes, factors)
    try:
        res = life_from_stages(duty_scene(scene), calibration, stages, force, window_stages=window, **how)
    except OutOfWindowError as exc:
        if record is not None and getattr(exc, "result", None) is not None:
            exc.result = replace(exc.result, surrogate=record)
        raise
    return res if record is None else replace(res, surrogate=record)


def duty_summary(scene: GearScene, calibration) -> dict:
    """report.json ``duty``: the bins with each bin's own life (P50 at the calibration's kD, hours, on the
    fast model: the bin alone at share 1), the mean speed and the rule."""
    bins = duty_bins(scene)
    kd, law = kd_and_law(calibration)
    passes = duty_passes(scene, kd, bins, law)
    rev = reverse_flank_names(scene)
    rows = []
    for i, b in enumerate(bins):
        peak = {}
        for st in scene.stages:
            bp = passes[(st.name, i)].bin_pass
            for name, r in ((st.flank1, bp.rate1_mm_h), (st.flank2, bp.rate2_mm_h)):
                flank = name if b.direction == "forward" else rev[name]
                peak[flank] = max(peak.get(flank, 0.0), float(r.max()))
        flank = max(peak, key=peak.get)
        rows.append({"input_torque_n_mm": b.input_torque_n_mm, "input_speed_rpm": b.input_speed_rpm,
                     "time_share": b.time_share, "direction": b.direction,
                     "life_hours_alone_p50": scene.allowable_wear_mm / peak[flank], "limiting_flank_alone": flank})
    return {"bins": rows, "mean_speed_rpm": mean_speed_rpm(bins), "from_operation": not scene.duty,
            "rule": "h(t) = t * sum_i share_i * wear rate_i (Archard, linear in each bin's rate); "
                    "L = 1 / sum_i(share_i / L_i) where the bins limit at one flank point"}


def bin_factors(scene: GearScene, passes: dict, life_of_bin) -> tuple[dict, dict]:
    """({(stage, bin index): L_fast / L_model}, {bin index: the model's LifeResult}) of a per-bin model.

    Each bin alone (``bin_scene``) on the model (``life_of_bin(scene) -> LifeResult``: the gear surrogate,
    the FE flank wear) gives a life per stage; the factor scales that bin's fast-model wear rates on that
    stage so that the bin alone has the model's stage life. Summed by time share as the fast model's."""
    factors, results = {}, {}
    for i, b in enumerate(duty_bins(scene)):
        res = results[i] = life_of_bin(bin_scene(scene, b))
        for sr in res.stages:
            bp = passes[(sr.stage.name, i)].bin_pass
            fast_rev = scene.allowable_wear_mm / max(bp.rate1_mm_h.max(), bp.rate2_mm_h.max()) * 60 * b.input_speed_rpm
            factors[(sr.stage.name, i)] = fast_rev / sr.history.life_revolutions
    return factors, results


def _most_wearing_bin(scene: GearScene, passes: dict) -> int:
    bins = duty_bins(scene)
    return max(range(len(bins)), key=lambda i: max(b_wear(passes[(st.name, i)].bin_pass) for st in scene.stages))


def surrogate_factors(scene: GearScene, calibration, passes: dict, model=None) -> tuple[dict, dict]:
    """Per bin on the gear surrogate (``bin_factors``): (factors, the surrogate record of the bin that wears
    most, with the factors as ``duty_factors``; the surrogate is an FE-trained correction, theory §8.11)."""
    from lifepredict.gears.surrogate_life import predict_life_surrogate

    factors, results = bin_factors(scene, passes, lambda s: predict_life_surrogate(s, calibration, model, force=True))
    top = results[_most_wearing_bin(scene, passes)]
    record = dict(top.surrogate, duty_factors={f"{k[0]} / bin {k[1] + 1}": v for k, v in factors.items()},
                  duty_note="per bin on the gear surrogate: each bin's fast-model wear rates on each stage scaled by "
                            "L_fast / L_surrogate of the bin alone; the stage table and band are those of the bin "
                            "that wears most")
    return factors, record


def fe_factors(scene: GearScene, calibration, passes: dict, positions: int | None = None,
               progress=None) -> tuple[dict, dict]:
    """Per bin on the FE flank wear (``report --fe``, ``bin_factors``): (factors, a record of them)."""
    from lifepredict.gears.life import predict_life

    factors, _ = bin_factors(scene, passes, lambda s: predict_life(s, calibration, force=True, wear="fe",
                                                                   positions=positions, progress=progress))
    return factors, {"used": False, "reason": "--fe: every duty bin on the FE flank wear, its rates summed by time "
                                              "share", "duty_factors": {f"{k[0]} / bin {k[1] + 1}": v
                                                                        for k, v in factors.items()}}
