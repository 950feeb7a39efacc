"""Life models behind ``lifepredict design``: one interface, the direct simulation, a fast exact path.

``LifeModel``: ``predict(designs) -> rows`` (one dict per design, keys ``ROW_KEYS``; a model
may leave keys out, the table fills None). The gear surrogate's model (``--method surrogate``,
the default, with the band columns ``life_cycles_band_lo/hi`` and ``surrogate_outside``) is
``lifepredict.design.surrogate_model``.

``DirectLifeModel``: ``gears.life.predict_life`` on every design (what ``report --direct`` runs,
~1-3 s per design on this box).

``ScaledLifeModel`` (the fast path). What the wear model makes exact (``gears.wear``):
the local Archard rates of a mesh pass do not depend on the worn profile (the worn load
sharing and the deposit position use only the unworn kinematics), and they are
proportional to the mesh load per face width q = F_n / b and independent of the speed
(|vs| dt = |v1 - v2| dxi / (rb1 omega1) does not contain omega1) and of the elastic
constants (the deposit is at the nominal contact point). So the flank wear grows
linearly, h(N) = N kD q r(xi) with a shape r fixed by the tooth geometry, and
  life = N_ref (q_ref / q) (h_allow / h_allow,ref) (kD_ref / kD)  exactly,
with the same limiting flank point. The wear history's final profile is the
reference's scaled by h_allow / h_allow,ref (the cycle-jump sequence is the same in
units of h_allow / rate). Unworn Hertz pressures scale as sqrt(q Ec) and sliding
speeds as the input speed, exactly. One direct simulation per distinct geometry
(module, pressure angle, teeth, profile shifts, planets) therefore serves every
variant of torque, face width, allowable wear, speed, friction and material.

Not exact: the worn-profile (final) pressure, which decides part of the window
check. The band pressure on the worn gap (``wear.band_pressure``, theory §8.8.1) makes
p_final = Ec sqrt(u) F(u) with u = q / Ec and F depending on the worn shape relative to
the band width, not exactly a power law (0.5 -> 2 N mm on the shipped example, limiting
point: 362.87 -> 725.74 MPa, the Hertz scaling to round-off there; the raw Winkler p_max it replaced
gave 838 -> 1120 MPa against 1675). It is computed
by ``mesh_pass`` on the reference's final profile at every distinct u of a group when
there are at most ``n_nodes`` of them, else at ``n_nodes`` log-spaced u and
interpolated (log-log, per flank point), with the interpolation error measured at the
midpoints by further exact passes and stored per design (``pressure_interp_error``).
"""
from __future__ import annotations

import copy
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

import numpy as np

from lifepredict.errors import ConvergenceError, InputError
from lifepredict.physics.kd_band import kd_quantiles, life_quantiles

if TYPE_CHECKING:
    from lifepredict.gears.life import LimitingFlankPoint

ROW_KEYS = ("design_id", "valid", "reason", "life_cycles_p10", "life_cycles_p50", "life_cycles_p90",
            "life_hours_p10", "life_hours_p50", "life_hours_p90", "limiting_stage", "limiting_gear",
            "limiting_flank", "limiting_position", "limiting_radius_mm", "window_share", "in_window",
            "limiting_p_initial_mpa", "limiting_p_final_mpa", "limiting_velocity_mm_s", "volume_mm3",
            "method", "pressure_interp_error", "share_interp_error", "window_verdict",
            "life_cycles_band_lo", "life_cycles_band_hi", "surrogate_outside")

#: in the cache keys of the cached direct runs and reference runs (they hold a ``ReferenceRun``; the
#: dicts of earlier versions are recomputed, not read); not in ``spec.DESIGN_ID_FORMAT``, which is in the design ids
REFERENCE_FORMAT = "reference-run-1"

#: keys whose variation the wear model scales exactly (see the module docstring); the
#: materials (gears.*.material) are scaling keys too
SCALING_KEYS = ("scene.face_width_mm", "scene.allowable_wear_mm", "scene.mesh_stiffness_n_mm_um",
                "operation.input_torque_n_mm", "operation.input_speed_rpm", "operation.hours_per_day",
                "operation.friction", "operation.friction_std")


@dataclass(frozen=True)
class Design:
    """One design: the swept values ``point`` and the full scene dict it gives."""

    point: dict
    scene: dict
    design_id: str


class LifeModel(Protocol):
    method: str
    stats_: dict   # what the last ``predict`` measured ({} if nothing)

    def predict(self, designs: list[Design]) -> list[dict]:
        """One row (``ROW_KEYS``) per design, in order; invalid designs carry their reason."""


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


def invalid_row(design_id: str, reason: str, method: str) -> dict:
    row = {k: None for k in ROW_KEYS}
    row.update({"design_id": design_id, "valid": False, "reason": reason, "method": method,
                "in_window": False})
    return row


def _validate(design: Design, method: str):
    from lifepredict.gears.geometry import scene_from_dict

    try:
        return scene_from_dict(design.scene, "design"), None
    except InputError as exc:
        return None, invalid_row(design.design_id, str(exc), method)


def _row_from_result(design_id: str, res, method: str = "direct") -> dict:
    lc, lh, lim, w = res.life_revolutions, res.life_hours, res.limiting, res.window
    lp = w.limiting_point
    return {"design_id": design_id, "valid": True, "reason": "",
            **{f"life_cycles_{q}": float(lc[q]) for q in ("p10", "p50", "p90")},
            **{f"life_hours_{q}": float(lh[q]) for q in ("p10", "p50", "p90")},
            "limiting_stage": lim.stage, "limiting_gear": lim.gear, "limiting_flank": lim.flank,
            "limiting_position": lim.position, "limiting_radius_mm": float(lim.flank_position_mm),
            "window_share": float(w.share_inside), "in_window": bool(w.limiting_point_inside),
            "limiting_p_initial_mpa": float(lp.pressure_mpa[0]) if lp.pressure_mpa else None,
            "limiting_p_final_mpa": float(lp.pressure_mpa[-1]) if lp.pressure_mpa else None,
            "limiting_velocity_mm_s": float(lp.velocity_mm_s[0]) if lp.velocity_mm_s else None,
            "volume_mm3": stage_volume_mm3(res.scene), "method": method, "pressure_interp_error": 0.0,
            "share_interp_error": 0.0, "window_verdict": "exact"}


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
                        limiting=res.limiting)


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


# ------------------------------------------------------------------ parallel map with cache
def _cache_path(cache_dir, name: str) -> Path | None:
    return None if cache_dir is None else Path(cache_dir) / name


def _cache_load(path: Path | None):
    if path is None or not path.exists():
        return None
    import joblib

    try:
        return joblib.load(path)
    except Exception:  # noqa: BLE001 - a damaged cache entry is recomputed, never fatal
        return None


def _cache_save(path: Path | None, value) -> None:
    if path is None:
        return
    import joblib

    from lifepredict.files import atomic_write

    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, lambda tmp: joblib.dump(value, tmp))


def parallel_map(fn, tasks: list, n_jobs: int = 1, backend: str = "local", desc: str = "", progress: bool = False):
    """``[fn(*t) for t in tasks]`` with joblib (local processes) or Dask; a progress bar on stderr
    when ``progress`` and the one switch (``lifepredict.progress``) are on."""
    if not tasks:
        return []
    from lifepredict.progress import progress_bar, progress_enabled

    bar = progress_bar(len(tasks), desc=desc, enabled=progress and progress_enabled(), leave=False)
    try:
        if n_jobs == 1 and backend == "local":
            out = []
            for t in tasks:
                out.append(fn(*t))
                bar.update(1)
            return out
        import joblib

        if backend == "dask":
            try:
                from dask.distributed import Client, LocalCluster
            except ImportError:
                raise InputError("--backend dask needs the dask extra: pip install 'lifepredict[dask]'") from None
            with LocalCluster(n_workers=max(n_jobs, 1), threads_per_worker=1, processes=True) as cluster, \
                    Client(cluster), joblib.parallel_config(backend="dask"):
                out = []
                for r in joblib.Parallel(return_as="generator")(joblib.delayed(fn)(*t) for t in tasks):
                    out.append(r)
                    bar.update(1)
                return out
        out = []
        for r in joblib.Parallel(n_jobs=n_jobs, return_as="generator")(joblib.delayed(fn)(*t) for t in tasks):
            out.append(r)
            bar.update(1)
        return out
    finally:
        bar.close()


def _direct_path(design: Design, cal_dict: dict, fe: bool, cache_dir):
    from lifepredict.design.spec import cache_key

    key = cache_key("direct", REFERENCE_FORMAT, design.scene, cal_dict, fe)
    return _cache_path(cache_dir, f"direct-{key}.pkl")


def _cached_direct(design: Design, cal_dict: dict, cache_dir, fe: bool):
    path = _direct_path(design, cal_dict, fe, cache_dir)
    hit = _cache_load(path)
    if hit is not None:
        row, base, fe_check = hit
        return {**row, "design_id": design.design_id}, base, fe_check
    out = evaluate_direct(design, cal_dict, True, fe)
    _cache_save(path, out)
    return out


class DirectLifeModel:
    """The direct simulation on every design (``gears.life.predict_life``, as ``report``)."""

    method = "direct"

    def __init__(self, calibration, n_jobs: int = 1, backend: str = "local", cache_dir=None,
                 progress: bool = False, fe: bool = False):
        self.calibration = calibration
        self.n_jobs = n_jobs
        self.backend = backend
        self.cache_dir = cache_dir
        self.progress = progress
        self.fe = fe
        self.stats_: dict = {}   # what the last predict measured (design.json stats)

    def predict_full(self, designs: list[Design]) -> list[tuple]:
        cal = self.calibration.to_dict()
        return parallel_map(_cached_direct, [(d, cal, self.cache_dir, self.fe) for d in designs],
                            self.n_jobs, self.backend, "direct simulation", self.progress)

    def predict(self, designs: list[Design]) -> list[dict]:
        return [r[0] for r in self.predict_full(designs)]


# ------------------------------------------------------------------ scaled (fast) model
def geometry_key(scene_dict: dict) -> str:
    """Content hash of what the scaled model cannot scale: everything but ``SCALING_KEYS`` and materials."""
    from lifepredict.design.spec import design_id

    d = copy.deepcopy(scene_dict)
    for key in SCALING_KEYS:
        sec, name = key.split(".")
        if isinstance(d.get(sec), dict):
            d[sec].pop(name, None)
    for g in d.get("gears", {}).values():
        if isinstance(g, dict):
            g.pop("material", None)
    return design_id("geometry", d)


def final_pressures(scene_dict: dict, base: ReferenceRun, allow_mm: float, u_by_stage: list[np.ndarray],
                    n_nodes: int, window=None, stages=None) -> list[dict | None]:
    """Worn-profile p_max / Ec along each stage's traverse at nodes in u = q / Ec.

    Returns per stage {"u": nodes, "g": (n_nodes, J) p_final/Ec, "error": measured max
    relative interpolation error of the limiting point's pressure at the node midpoints and
    at the interior nodes left out (a sample of the error, not a bound),
    "share_error": the largest change of the window share (this stage's final points,
    as a share of all points) the interpolation caused there; both 0 when every u is a node}.
    ``stages``: indices of the stages to compute (default all; the others give None).
    """
    from lifepredict.gears.geometry import scene_from_dict
    from lifepredict.gears.wear import flank_grids, mesh_pass

    scene = scene_from_dict(scene_dict, "design")
    scale_h = allow_mm / base.allowable_wear_mm
    n_points = 2 * sum(int(np.sum(b.loaded)) for b in base.stages)
    out = []
    for s, (st, b, us) in enumerate(zip(scene.stages, base.stages, u_by_stage)):
        if stages is not None and s not in stages:
            out.append(None)
            continue
        us = np.unique(np.asarray(us, dtype=float))
        grids = flank_grids(st.geometry, len(b.h1_final_mm))
        h1, h2 = b.h1_final_mm * scale_h, b.h2_final_mm * scale_h

        def p_over_ec(u):
            mp = mesh_pass(st.geometry, st.omega1_rad_s, u * st.ec_mpa, st.ec_mpa, st.mesh_stiffness_n_mm2, h1, h2,
                           grids, b.n_positions, sharing="worn",
                           meshes_per_rev=(st.meshes_per_input_rev1, st.meshes_per_input_rev2))
            return mp.p_max_mpa / st.ec_mpa

        if len(us) <= n_nodes:
            nodes, checks = us, np.array([])
        else:
            nodes = np.geomspace(us[0], us[-1], n_nodes)
            checks = np.sqrt(nodes[:-1] * nodes[1:])  # worst place of a piecewise-linear interpolant
        g = np.array([p_over_ec(u) for u in nodes])
        err = share_err = 0.0
        loaded = b.loaded
        j = base.limiting.traverse_index
        # error samples: the midpoints (extra exact passes) and, free, every interior node left
        # out of the interpolation (over two intervals, so it if anything overstates the error)
        samples = [(p_over_ec(u), interp_g(nodes, g, np.array([u]))[0]) for u in checks]
        if len(checks):
            samples += [(g[k], interp_g(np.delete(nodes, k), np.delete(g, k, axis=0), nodes[k:k + 1])[0])
                        for k in range(1, len(nodes) - 1)]
        for exact, approx in samples:
            if s == base.i_lim and loaded[j]:
                err = max(err, abs(approx[j] / exact[j] - 1.0))
            if window is not None:
                # velocities do not change the verdict difference: take them inside
                v = np.full(int(np.sum(loaded)), math.sqrt(window.velocity_mm_s[0] * window.velocity_mm_s[1]))
                a = window.contains(approx[loaded] * st.ec_mpa, v)
                e = window.contains(exact[loaded] * st.ec_mpa, v)
                share_err = max(share_err, float(np.sum(a != e)) / n_points)
        out.append({"u": nodes, "g": g, "error": float(err), "share_error": share_err})
    return out


def interp_g(nodes: np.ndarray, g: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Piecewise-linear interpolation of log g in log u, per flank point; (len(u), J)."""
    if len(nodes) == 1:
        return np.repeat(g[:1], len(u), axis=0)
    lg = np.log(np.where(g > 0, g, 1.0))
    x = np.log(nodes)
    t = np.clip(np.log(u), x[0], x[-1])
    k = np.clip(np.searchsorted(x, t, side="right") - 1, 0, len(x) - 2)
    w = ((t - x[k]) / (x[k + 1] - x[k]))[:, None]
    out = np.exp((1 - w) * lg[k] + w * lg[k + 1])
    return np.where(g[0] > 0, out, 0.0)


def _cached_base(design: Design, cal_dict: dict, cache_dir, gkey: str):
    """The reference run of a geometry group, cached by the group (any member serves: that is
    the scaling claim), so a later sweep over other torques / widths / materials reuses it."""
    from lifepredict.design.spec import cache_key

    # what the base holds (lives, worn profiles, pressures) depends on kD, not on the window or the CI
    key = cache_key("base", REFERENCE_FORMAT, gkey, float(cal_dict["kd"]))
    path = _cache_path(cache_dir, f"base-{key}.pkl")
    hit = _cache_load(path)
    if hit is not None:
        return hit
    row, base, _ = evaluate_direct(design, cal_dict, True, False)
    _cache_save(path, (row, base))
    # the same run is this design's direct result: a later verification of it reads it back
    _cache_save(_direct_path(design, cal_dict, False, cache_dir), (row, base, None))
    return row, base


def _cached_nodes(scene_dict, base, allow, us, n_nodes, cache_dir, window=None, gkey: str = ""):
    from lifepredict.design.spec import cache_key

    # keyed by the geometry group (p_final / Ec is a function of u = q / Ec there, whichever
    # member's scene carries the mesh passes)
    key = cache_key("nodes", gkey or scene_dict, base.allowable_wear_mm, base.kd, allow,
                       [list(map(float, np.unique(u))) for u in us], n_nodes,
                       None if window is None else window.to_dict())
    path = _cache_path(cache_dir, f"nodes-{key}.pkl")
    hit = _cache_load(path)
    if hit is not None:
        return hit
    out = final_pressures(scene_dict, base, allow, us, n_nodes, window)
    _cache_save(path, out)
    return out


def _cached_final_pressures(scene_dict, base, allow, us, n_nodes, window, stages, cache_dir, gkey):
    """``final_pressures`` of borderline designs, cached so an interrupted sweep resumes."""
    from lifepredict.design.spec import cache_key

    key = cache_key("exact", gkey, base.allowable_wear_mm, base.kd, allow, [list(map(float, u)) for u in us], stages)
    path = _cache_path(cache_dir, f"exact-{key}.pkl")
    hit = _cache_load(path)
    if hit is not None:
        return hit
    out = final_pressures(scene_dict, base, allow, us, n_nodes, window, stages)
    _cache_save(path, out)
    return out


class ScaledLifeModel:
    """One direct simulation per distinct geometry, exact scaling for the rest (module docstring)."""

    method = "scaled"

    def __init__(self, calibration, n_jobs: int = 1, backend: str = "local", cache_dir=None,
                 progress: bool = False, n_nodes: int = 9, exact_window_if=None):
        self.calibration = calibration
        # exact_window_if(life_cycles, life_hours) -> bool: which borderline designs get the exact
        # worn-profile pass (e.g. only those meeting the target: the others cannot become
        # feasible, their verdict stays interpolated and is flagged); None: all of them
        self.exact_window_if = exact_window_if
        self.n_jobs = n_jobs
        self.backend = backend
        self.cache_dir = cache_dir
        self.progress = progress
        self.n_nodes = n_nodes
        self.stats_: dict = {}   # what the last predict measured (design.json stats)

    def _lives(self, sc, base: ReferenceRun, kq_cache: dict) -> tuple[dict, dict]:
        """Life quantiles (input revolutions, hours) of a design by exact scaling of its group's run."""
        cal = self.calibration
        i_lim = base.i_lim
        st_lim, b_lim = sc.stages[i_lim], base.stages[i_lim]
        n_sim = (b_lim.life_revolutions * (b_lim.load_n_mm / st_lim.load_n_mm)
                 * (sc.allowable_wear_mm / base.allowable_wear_mm))
        qkey = (sc.friction, sc.friction_std)
        if qkey not in kq_cache:
            kq_cache[qkey] = kd_quantiles(cal.kd, cal.kd_ci95, sc.friction, sc.friction_std)
        kq = kq_cache[qkey]
        # kD of the reference run is the calibration's (the base cache is keyed by it), as in predict_life
        lives = life_quantiles(n_sim, cal.kd, kq)
        return lives, {q: sc.hours_for_revolutions(v) for q, v in lives.items()}

    def predict(self, designs: list[Design]) -> list[dict]:
        t0 = time.perf_counter()
        cal = self.calibration
        cal_dict = cal.to_dict()
        self.n_borderline_ = 0
        rows, scenes, groups = self._validated_groups(designs)
        keys = list(groups)
        bases = parallel_map(_cached_base, [(designs[groups[k][0]], cal_dict, self.cache_dir, k) for k in keys],
                             self.n_jobs, self.backend, "direct runs (one per geometry)", self.progress)
        # final-profile pressure nodes per (geometry, allowable wear)
        node_tasks, node_index = [], []
        for k, (brow, base) in zip(keys, bases):
            if base is None:
                for i in groups[k]:
                    rows[i] = {**brow, "design_id": designs[i].design_id, "method": self.method}
                continue
            by_allow: dict[float, list[int]] = {}
            for i in groups[k]:
                by_allow.setdefault(scenes[i].allowable_wear_mm, []).append(i)
            for allow, idx in by_allow.items():
                us = [np.array([scenes[i].stages[s].load_n_mm / scenes[i].stages[s].ec_mpa for i in idx])
                      for s in range(len(base.stages))]
                node_tasks.append((designs[groups[k][0]].scene, base, allow, us, self.n_nodes, self.cache_dir,
                                   cal.window, k))
                node_index.append((base, idx, k))
        node_results = parallel_map(_cached_nodes, node_tasks, self.n_jobs, self.backend,
                                    "worn-profile pressures", self.progress)
        kq_cache: dict = {}
        # 1) interpolate the worn-profile pressures; find the borderline designs
        subgroups, exact_tasks, exact_index = [], [], []
        n_unresolved = 0
        for (base, idx, gkey), nodes in zip(node_index, node_results):
            sub, tasks = self._interpolated_group(designs, scenes, base, idx, gkey, nodes, kq_cache)
            n_unresolved += int(sub[-1].sum())
            subgroups.append(sub)
            exact_tasks += tasks
            exact_index += [len(subgroups) - 1] * len(tasks)
        exact = parallel_map(_cached_final_pressures, exact_tasks, self.n_jobs, self.backend,
                             "borderline designs (exact worn-profile pressure)", self.progress)
        exact_by_group: dict[int, list] = {}
        for k, res in zip(exact_index, exact):
            exact_by_group.setdefault(k, []).append(res[subgroups[k][0].i_lim])
        # 2) rows
        for k, sub in enumerate(subgroups):
            self._group_rows(rows, designs, scenes, sub, exact_by_group.get(k), kq_cache)
        self.stats_ = {"seconds": time.perf_counter() - t0, "geometries": len(keys),
                       "borderline_exact": self.n_borderline_, "borderline_unresolved": n_unresolved}
        return rows

    def _validated_groups(self, designs: list[Design]) -> tuple[list, list, dict[str, list[int]]]:
        """(rows with the invalid designs' filled in, scenes of the valid ones, design indices per geometry)."""
        rows: list[dict | None] = [None] * len(designs)
        scenes = [None] * len(designs)
        groups: dict[str, list[int]] = {}
        for i, d in enumerate(designs):
            scene, bad = _validate(d, self.method)
            if bad is not None:
                rows[i] = bad
                continue
            scenes[i] = scene
            groups.setdefault(geometry_key(d.scene), []).append(i)
        return rows, scenes, groups

    def _interpolated_group(self, designs, scenes, base: ReferenceRun, idx: list[int], gkey: str, nodes: list,
                            kq_cache: dict) -> tuple[tuple, list]:
        """The interpolated worn-profile pressures of one (geometry, allowable wear) group and its borderline
        designs: ((base, idx, nodes, err, g_all, border, unresolved), exact-pass tasks of the borderline)."""
        p_lo, p_hi = self.calibration.window.pressure_mpa
        i_lim, j_lim = base.i_lim, base.limiting.traverse_index
        err = max(n["error"] for n in nodes)
        u_all = [np.array([scenes[i].stages[s].load_n_mm / scenes[i].stages[s].ec_mpa for i in idx])
                 for s in range(len(nodes))]
        g_all = [interp_g(n["u"], n["g"], u) for n, u in zip(nodes, u_all)]
        border = np.zeros(len(idx), dtype=bool)
        unresolved = np.zeros(len(idx), dtype=bool)
        if err > 0.0 and base.limiting_loaded:
            # Within the sampled interpolation error of a bound the verdict could flip, so the
            # limiting stage is computed exactly there. With the band pressure (wear.band_pressure,
            # theory §8.8.1) p_final / Ec is a power law in u wherever the worn gap is locally
            # quadratic on the band scale (the shipped example: error ~1e-16, the band a few
            # ulps wide); features of the worn gap on the band scale (or a path end within the
            # solve window) make F depend on u, and the error and the band grow.
            p_lim = g_all[i_lim][:, j_lim] * np.array([scenes[i].stages[i_lim].ec_mpa for i in idx])
            for bound in (p_lo, p_hi):
                border |= (p_lim >= bound / (1 + err)) & (p_lim <= bound * (1 + err))
            if self.exact_window_if is not None:
                for r in np.nonzero(border)[0]:
                    lc, lh = self._lives(scenes[idx[r]], base, kq_cache)
                    if not self.exact_window_if(lc, lh):
                        border[r], unresolved[r] = False, True
        ub = np.unique(u_all[i_lim][border])
        allow = scenes[idx[0]].allowable_wear_mm
        tasks = []
        for chunk in np.array_split(ub, max(1, min(len(ub), 4 * self.n_jobs))) if len(ub) else []:
            us = [chunk if s == i_lim else [] for s in range(len(nodes))]
            tasks.append((designs[idx[0]].scene, base, allow, us, len(chunk), None, [i_lim], self.cache_dir, gkey))
        return (base, idx, nodes, err, g_all, border, unresolved), tasks

    def _group_rows(self, rows: list, designs, scenes, sub: tuple, exact: list | None, kq_cache: dict) -> None:
        """The rows of one group's designs (``sub`` from ``_interpolated_group``; ``exact``: the exact
        worn-profile passes of its borderline designs)."""
        base, idx, nodes, err, g_all, border, unresolved = sub
        i_lim = base.i_lim
        method = self.method if err == 0.0 else "scaled+interp"
        share_err = max(n["share_error"] for n in nodes)
        if border.any():
            u_ex = np.concatenate([e["u"] for e in exact])
            g_ex = np.concatenate([e["g"] for e in exact])
            order = np.argsort(u_ex)
            u_ex, g_ex = u_ex[order], g_ex[order]
        for r, i in enumerate(idx):
            sc = scenes[i]
            row_method, row_err, row_share_err = method, err, share_err
            verdict = "exact" if err == 0.0 else (
                "unresolved (borderline, misses the target)" if unresolved[r] else "interpolated")
            if border[r]:
                verdict = "exact"
                u = sc.stages[i_lim].load_n_mm / sc.stages[i_lim].ec_mpa
                g_all[i_lim][r] = g_ex[np.searchsorted(u_ex, u)]
                row_method, row_err = "scaled+interp (limiting point exact)", 0.0
                self.n_borderline_ += 1
            rows[i] = {"design_id": designs[i].design_id, "valid": True, "reason": "",
                       **self._scaled_life_and_window(sc, base, [g[r] for g in g_all], kq_cache),
                       "volume_mm3": stage_volume_mm3(sc), "method": row_method,
                       "pressure_interp_error": row_err, "share_interp_error": row_share_err,
                       "window_verdict": verdict}

    def _scaled_life_and_window(self, sc, base: ReferenceRun, g_final: list, kq_cache: dict) -> dict:
        """A design's row columns of the life, the limiting point and the window check, by exact scaling of
        the reference run (``g_final``: per stage the worn-profile p / Ec along its traverse)."""
        win = self.calibration.window
        lim = base.limiting
        i_lim, j_lim = base.i_lim, lim.traverse_index
        lives, hours = self._lives(sc, base, kq_cache)
        vr = sc.input_speed_rpm / base.input_speed_rpm
        ps, vs, lim_p, lim_v = [], [], [], []
        for s, (st, b) in enumerate(zip(sc.stages, base.stages)):
            f = math.sqrt(st.load_n_mm * st.ec_mpa / (b.load_n_mm * b.ec_mpa))
            loaded = b.loaded
            p0 = b.p_initial_mpa[loaded] * f
            p1 = (g_final[s] * st.ec_mpa)[loaded]
            v = b.velocity_mm_s[loaded] * vr
            ps += [p0, p1]
            vs += [v, v]
            if s == i_lim and loaded[j_lim]:
                lim_p = [b.p_initial_mpa[j_lim] * f, g_final[s][j_lim] * st.ec_mpa]
                lim_v = [b.velocity_mm_s[j_lim] * vr] * 2
        inside = win.contains(np.concatenate(ps), np.concatenate(vs))
        return {**{f"life_cycles_{q}": float(v) for q, v in lives.items()},
                **{f"life_hours_{q}": float(v) for q, v in hours.items()},
                "limiting_stage": lim.stage, "limiting_gear": lim.gear,
                "limiting_flank": lim.flank, "limiting_position": lim.position,
                "limiting_radius_mm": float(lim.flank_position_mm),
                "window_share": float(np.mean(inside)),
                "in_window": bool(np.all(win.contains(lim_p, lim_v))),
                "limiting_p_initial_mpa": float(lim_p[0]) if lim_p else None,
                "limiting_p_final_mpa": float(lim_p[1]) if lim_p else None,
                "limiting_velocity_mm_s": float(lim_v[0]) if lim_v else None}
