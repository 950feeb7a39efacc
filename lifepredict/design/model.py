"""Life models behind ``lifepredict design``: one interface, the direct simulation, a fast exact path.

``LifeModel``: ``predict(designs) -> rows`` (one ``DesignRow`` per design, its fields the
columns ``ROW_KEYS``; the columns a model has no value for are None). The gear surrogate's model (``--method surrogate``,
the default, with the band columns ``life_cycles_band_lo/hi`` and ``surrogate_outside``) is
``lifepredict.design.surrogate_model``.

``DirectLifeModel``: ``gears.life.predict_life`` on every design (what ``report --direct`` runs,
~1-3 s per design on this box).

``ScaledLifeModel`` (the fast path, one direct simulation per geometry) is
``lifepredict.design.scaled_model``; the cache and the parallel map of design evaluations are
``lifepredict.design.runner``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import TYPE_CHECKING, Protocol

import numpy as np

from lifepredict.errors import ConvergenceError, InputError
from lifepredict.design.runner import cache_load, cache_path, cache_save, parallel_map

if TYPE_CHECKING:
    from lifepredict.gears.life import LimitingFlankPoint

@dataclass(frozen=True, kw_only=True)
class DesignRow:
    """One design's result, what every ``LifeModel`` returns (built complete by the model; amended with
    ``dataclasses.replace``). The field names are the columns of designs.csv / designs.parquet and of
    design.json (a contract); ``to_dict`` is the row as those columns. ``life_cycles_band_lo/hi``,
    ``surrogate_outside`` and ``surrogate_regime(_misses)`` are the gear surrogate's (None from the other models)."""

    design_id: str
    valid: bool
    reason: str
    life_cycles_p10: float | None = None
    life_cycles_p50: float | None = None
    life_cycles_p90: float | None = None
    life_hours_p10: float | None = None
    life_hours_p50: float | None = None
    life_hours_p90: float | None = None
    limiting_stage: str | None = None
    limiting_gear: str | None = None
    limiting_flank: str | None = None
    limiting_position: str | None = None
    limiting_radius_mm: float | None = None
    window_share: float | None = None
    in_window: bool
    limiting_p_initial_mpa: float | None = None
    limiting_p_final_mpa: float | None = None
    limiting_velocity_mm_s: float | None = None
    volume_mm3: float | None = None
    method: str
    pressure_interp_error: float | None = None
    share_interp_error: float | None = None
    window_verdict: str | None = None
    life_cycles_band_lo: float | None = None
    life_cycles_band_hi: float | None = None
    surrogate_outside: str | None = None
    #: the limiting stage's regime in the gear surrogate's card (``surrogate.gear_doe.regime_label``) and how
    #: many of the card's held-out draws missed a target there (``gears.surrogate_card``; None: no card)
    surrogate_regime: str | None = None
    surrogate_regime_misses: int | None = None
    #: the limiting flank's unworn path-end rate over its deepest point's (``surrogate.gear_doe.path_end_rate_ratio``),
    #: the limiting stage's allowable wear over load group, and, in the path-end zone (``in_path_end_zone``), how
    #: many of the card's draws missed a target among its held-out runs there (None outside the zone or no card)
    surrogate_path_end_ratio: float | None = None
    surrogate_wear_over_load: float | None = None
    surrogate_path_end_misses: int | None = None

    def to_dict(self) -> dict:
        """The row as its columns (``ROW_KEYS``, in order)."""
        return {k: getattr(self, k) for k in ROW_KEYS}


ROW_KEYS = tuple(f.name for f in fields(DesignRow))

#: in the cache keys of the cached direct runs and reference runs (they hold a ``DesignRow`` and a
#: ``ReferenceRun``; the dicts of earlier versions are recomputed, not read); not in ``spec.DESIGN_ID_FORMAT``, which is in the design ids
REFERENCE_FORMAT = "reference-run-2"

#: keys whose variation the wear model scales exactly (see the module docstring); the
#: materials (gears.*.material) are scaling keys too. Not the friction coefficient: it sets the pairs'
#: normal loads through the torque balance (``gears.contact.friction_torque_factor``), so the rate
#: shape; its scatter ``friction_std`` enters only the kD band
SCALING_KEYS = ("scene.face_width_mm", "scene.allowable_wear_mm", "scene.mesh_stiffness_n_mm_um",
                "operation.input_torque_n_mm", "operation.input_speed_rpm", "operation.hours_per_day",
                "operation.friction_std")


@dataclass(frozen=True)
class Design:
    """One design: the swept values ``point`` and the full scene dict it gives."""

    point: dict
    scene: dict
    design_id: str


class LifeModel(Protocol):
    method: str
    stats_: dict   # what the last ``predict`` measured ({} if nothing)

    def predict(self, designs: list[Design]) -> list[DesignRow]:
        """One row per design, in order; invalid designs carry their reason."""


# ------------------------------------------------------------------ shared helpers
def stage_volume_mm3(scene) -> float:
    """Envelope volume of the stage over the face width.

    Planetary: the cylinder of the ring's root circle, d_f = m (z_r + 2 (1.25 + x_r))
    (dedendum 1.25 m, internal gear). Pair: the two tip-circle cylinders (external gear), or
    the ring's root cylinder when the gear is internal.
    """
    m, b = scene.module_mm, scene.face_width_mm
    if scene.kind == "planetary":
        ring = scene.gears["ring"]
        d = m * (ring.teeth + 2.0 * (1.25 + ring.profile_shift))
        return math.pi / 4.0 * d * d * b
    g1, g2 = scene.gears["pinion"], scene.gears["gear"]
    d1 = m * (g1.teeth + 2.0 * (1.0 + g1.profile_shift))
    if g2.internal:
        d2 = m * (g2.teeth + 2.0 * (1.25 + g2.profile_shift))
        return math.pi / 4.0 * d2 * d2 * b
    d2 = m * (g2.teeth + 2.0 * (1.0 + g2.profile_shift))
    return math.pi / 4.0 * (d1 * d1 + d2 * d2) * b


def invalid_row(design_id: str, reason: str, method: str) -> DesignRow:
    return DesignRow(design_id=design_id, valid=False, reason=reason, method=method, in_window=False)


def _validate(design: Design, method: str):
    from lifepredict.gears.geometry import scene_from_dict

    try:
        return scene_from_dict(design.scene, "design"), None
    except InputError as exc:
        return None, invalid_row(design.design_id, str(exc), method)


def _row_from_result(design_id: str, res, method: str = "direct") -> DesignRow:
    lc, lh, lim, w = res.life_revolutions, res.life_hours, res.limiting, res.window
    lp = w.limiting_point
    return DesignRow(
        design_id=design_id, valid=True, reason="",
        life_cycles_p10=float(lc["p10"]), life_cycles_p50=float(lc["p50"]), life_cycles_p90=float(lc["p90"]),
        life_hours_p10=float(lh["p10"]), life_hours_p50=float(lh["p50"]), life_hours_p90=float(lh["p90"]),
        limiting_stage=lim.stage, limiting_gear=lim.gear, limiting_flank=lim.flank,
        limiting_position=lim.position, limiting_radius_mm=float(lim.flank_position_mm),
        window_share=float(w.share_inside), in_window=bool(w.limiting_point_inside),
        limiting_p_initial_mpa=float(lp.pressure_mpa[0]) if lp.pressure_mpa else None,
        limiting_p_final_mpa=float(lp.pressure_mpa[-1]) if lp.pressure_mpa else None,
        limiting_velocity_mm_s=float(lp.velocity_mm_s[0]) if lp.velocity_mm_s else None,
        volume_mm3=stage_volume_mm3(res.scene), method=method, pressure_interp_error=0.0,
        share_interp_error=0.0, window_verdict="exact")


@dataclass(frozen=True)
class ReferenceStage:
    """What the scaled model reuses of one stage of a reference run: the life at the calibrated kD,
    the operating point, the final wear profiles and, along the traverse, which samples are loaded,
    the unworn and worn pressure and the sliding speed."""

    name: str
    life_revolutions: float
    load_n_mm: float
    ec_mpa: float
    omega1_rad_s: float
    h1_final_mm: np.ndarray
    h2_final_mm: np.ndarray
    loaded: np.ndarray
    p_initial_mpa: np.ndarray
    velocity_mm_s: np.ndarray
    p_final_mpa: np.ndarray
    n_positions: int


@dataclass(frozen=True)
class ReferenceRun:
    """One direct run of a geometry group, what ``ScaledLifeModel`` scales (``_reference_from_result``).
    ``i_lim``: index of the limiting stage; ``limiting``: its ``gears.life.LimitingFlankPoint``."""

    stages: tuple
    allowable_wear_mm: float
    input_speed_rpm: float
    kd: float
    i_lim: int
    limiting: LimitingFlankPoint
    kd_law: dict | None = None      # the calibration's kD(p, v) law the run integrated (``kd_law``), None: constant

    @property
    def limiting_loaded(self) -> bool:
        """The limiting traverse sample carries load (its pressures are in the window check)."""
        return bool(self.stages[self.i_lim].loaded[self.limiting.traverse_index])


def _reference_from_result(res) -> ReferenceRun:
    """What the scaled model reuses from one direct run (per stage: life, loads, profiles)."""
    stages = []
    for sr in res.stages:
        h, st = sr.history, sr.stage
        stages.append(ReferenceStage(
            name=st.name, life_revolutions=float(h.life_revolutions), load_n_mm=st.load_n_mm, ec_mpa=st.ec_mpa,
            omega1_rad_s=st.omega1_rad_s, h1_final_mm=h.h1[-1].copy(), h2_final_mm=h.h2[-1].copy(),
            loaded=h.first.load_n_mm > 0, p_initial_mpa=h.first.p_max_mpa.copy(),
            velocity_mm_s=np.abs(h.first.sliding_mm_s), p_final_mpa=h.last.p_max_mpa.copy(),
            n_positions=len(h.first.xi_mm)))
    i_lim = [s.name for s in stages].index(res.limiting.stage)
    return ReferenceRun(stages=tuple(stages), allowable_wear_mm=res.scene.allowable_wear_mm,
                        input_speed_rpm=res.scene.input_speed_rpm, kd=res.calibration.kd, i_lim=i_lim,
                        limiting=res.limiting, kd_law=law_key(res.calibration.to_dict()))


def law_key(cal_dict: dict) -> dict | None:
    """A calibration's kD(p, v) law as it enters a cached result (``kd_law`` when ``law`` is "power")."""
    return cal_dict.get("kd_law") if cal_dict.get("law") == "power" else None


def evaluate_direct(design: Design, cal_dict: dict, want_base: bool = False, fe: bool = False):
    """Direct simulation of one design -> (row, base or None, fe check or None). Never raises
    for a bad design: geometry errors and failed simulations become the row's reason."""
    from lifepredict.calibration.window import WearCalibration
    from lifepredict.gears.life import predict_life

    scene, bad = _validate(design, "direct")
    if bad is not None:
        return bad, None, None
    cal = WearCalibration.from_dict(cal_dict)
    try:
        # force: out-of-window designs keep a (marked) life so the maps show them
        if scene.duty:      # a [[duty]] cycle: every bin, wear summed by time share (as report --direct)
            from lifepredict.gears.duty import predict_duty_life

            res = predict_duty_life(scene, cal, force=True)
        else:
            res = predict_life(scene, cal, force=True)
    except (InputError, ConvergenceError, ArithmeticError) as exc:
        return invalid_row(design.design_id, f"simulation: {exc}", "direct"), None, None
    fe_check = None
    if fe:
        # FE verification: the FE flank wear of report --fe (gears.fe_wear, minutes per design)
        # and the plane-strain FE contact at the pitch points against Hertz
        from lifepredict.report.page import fe_pitch_check

        fe_check = {"pitch_contact": fe_pitch_check(res)}
        try:
            rfe = predict_life(scene, cal, force=True, wear="fe")
            fe_check.update({"life_cycles": dict(rfe.life_revolutions),
                             "in_window": bool(rfe.window.limiting_point_inside)})
        except (InputError, ConvergenceError, ArithmeticError) as exc:
            fe_check["error"] = f"FE wear: {exc}"
    return _row_from_result(design.design_id, res), (_reference_from_result(res) if want_base else None), fe_check


def _direct_path(design: Design, cal_dict: dict, fe: bool, cache_dir):
    from lifepredict.design.spec import cache_key

    key = cache_key("direct", REFERENCE_FORMAT, design.scene, cal_dict, fe)
    return cache_path(cache_dir, f"direct-{key}.pkl")


def _cached_direct(design: Design, cal_dict: dict, cache_dir, fe: bool):
    path = _direct_path(design, cal_dict, fe, cache_dir)
    hit = cache_load(path)
    if hit is not None:
        row, base, fe_check = hit
        return replace(row, design_id=design.design_id), base, fe_check
    out = evaluate_direct(design, cal_dict, True, fe)
    cache_save(path, out)
    return out


class DirectLifeModel:
    """The direct simulation on every design (``gears.life.predict_life``, as ``report``)."""

    method = "direct"

    def __init__(self, calibration, n_jobs: int = 1, backend: str = "local", cache_dir=None,
                 progress: bool = False, fe: bool = False, dask_address: str | None = None):
        self.calibration = calibration
        self.dask_address = dask_address   # a running Dask scheduler (runner.parallel_map)
        self.n_jobs = n_jobs
        self.backend = backend
        self.cache_dir = cache_dir
        self.progress = progress
        self.fe = fe
        self.stats_: dict = {}   # what the last predict measured (design.json stats)

    def predict_full(self, designs: list[Design]) -> list[tuple]:
        from lifepredict.design.runner import local_or_workers

        cal = self.calibration.to_dict()
        # a few direct runs (the verification of the best 3: ~0.5 s each) stay in this process; FE: minutes each
        n_jobs, backend, address = local_or_workers(len(designs) * (60.0 if self.fe else 0.5), self.n_jobs,
                                                    self.backend, self.dask_address)
        return parallel_map(_cached_direct, [(d, cal, self.cache_dir, self.fe) for d in designs],
                            n_jobs, backend, "direct simulation", self.progress, address)

    def predict(self, designs: list[Design]) -> list[DesignRow]:
        return [r[0] for r in self.predict_full(designs)]
