"""Gear life: cycles and hours until the deepest flank wear reaches the allowable depth.

Uncertainty. The wear law is linear in kD and nothing else ages, so the wear history
of a flank is h(N; kD) = H(kD N) (``gear_wear``): the life for another kD is
N_life * kD_sim / kD. kD is taken log-normal with median ``calibration.kd`` and the
95 % interval ``kd_ci95`` (sigma_ln = ln(hi/lo) / (2 * 1.96)); a given friction scatter
(mu +- std, normal) multiplies kD by the Sarkar factor sqrt(1 + 3 mu^2)/sqrt(1 + 3 mu0^2)
(eq. 2.36; the calibration already holds the mean friction). P10 life (10 % of
gears fail earlier) belongs to the 90th percentile of kD. Both formulas are
``lifepredict.physics.kd_band`` (``kd_quantiles``: closed form without friction scatter,
sampled with a fixed seed with it; ``life_quantiles``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lifepredict.physics.kd_band import kd_quantiles, life_quantiles
from lifepredict.gears.wear import WearHistory, simulate_wear
from lifepredict.gears.geometry import GearScene, MeshStage
from lifepredict.calibration.window import WearCalibration
from lifepredict.errors import OutOfWindowError

#: What every refusal of a life figure suggests (report, design): the command that proposes the tests.
PLAN_HINT = "`lifepredict plan GEAR.toml --calibration FIT.json` proposes the pin-on-disc tests that would cover it"


@dataclass(frozen=True)
class LimitingFlankPoint:
    """The flank point that limits the life (report.json ``limiting``): the deepest-worn node of the
    stage that reaches the allowable wear first. ``flank_position_mm``: its distance from the gear
    centre; ``position``: which side of the pitch point (``flank_side``); ``traverse_index``: the
    traverse sample that loads it; ``roll_distance_mm``: its involute roll distance rho."""

    gear: str
    flank_position_mm: float
    flank: str
    stage: str
    pitch_radius_mm: float
    position: str
    traverse_index: int
    roll_distance_mm: float

    def to_dict(self) -> dict:
        return {"gear": self.gear, "flank_position_mm": self.flank_position_mm, "flank": self.flank,
                "stage": self.stage, "pitch_radius_mm": self.pitch_radius_mm, "position": self.position,
                "traverse_index": self.traverse_index, "roll_distance_mm": self.roll_distance_mm}


@dataclass(frozen=True)
class LimitingOperatingPoint:
    """The limiting point's operating states on the traverse: initial (and final, for a history with
    a worn-profile pass) pressure and sliding speed."""

    pressure_mpa: list
    velocity_mm_s: list

    def to_dict(self) -> dict:
        return {"pressure_mpa": self.pressure_mpa, "velocity_mm_s": self.velocity_mm_s}


@dataclass(frozen=True)
class WindowCheck:
    """The calibration window check of a life (report.json ``window``, without ``points``).

    ``share_inside``: share of all flank operating points (``points``, dicts of ``operating_points``
    with ``inside``) inside the window; ``pressure_mpa`` / ``velocity_mm_s``: the window's bounds;
    ``violations``: why the limiting point is outside (empty: inside)."""

    share_inside: float
    limiting_point_inside: bool
    pressure_mpa: list
    velocity_mm_s: list
    limiting_point: LimitingOperatingPoint
    points: list
    violations: list

    def to_dict(self, points: bool = True) -> dict:
        out = {"share_inside": self.share_inside, "limiting_point_inside": self.limiting_point_inside,
               "pressure_mpa": self.pressure_mpa, "velocity_mm_s": self.velocity_mm_s,
               "limiting_point": self.limiting_point.to_dict(), "points": self.points,
               "violations": self.violations}
        if not points:
            del out["points"]
        return out


@dataclass(frozen=True)
class LifeCriterion:
    """Pi_s / Pi_e of the limiting contact over its life (``physics.criterion.decide``) and the line-contact
    analogy's inputs (report.json ``criterion``)."""

    method: str
    pi_s: float
    pi_e: float
    threshold: float
    reasons: list
    giwm_valid_from_mm: float
    load_n: float
    radius_mm: float
    distance_mm: float

    def to_dict(self) -> dict:
        return {"method": self.method, "pi_s": self.pi_s, "pi_e": self.pi_e, "threshold": self.threshold,
                "reasons": list(self.reasons), "giwm_valid_from_mm": self.giwm_valid_from_mm,
                "load_n": self.load_n, "radius_mm": self.radius_mm, "distance_mm": self.distance_mm}


@dataclass(frozen=True)
class StageResult:
    stage: MeshStage
    history: WearHistory


@dataclass(frozen=True)
class LifeResult:
    """Life of a scene. ``life_revolutions``/``life_hours``: {p10, p50, p90}. ``refused``: the limiting
    point is outside the calibration window and the run was not forced; the figures are computed but
    not valid for use (the ``OutOfWindowError`` of ``life_from_stages`` carries this result)."""

    scene: GearScene
    calibration: WearCalibration
    stages: list
    life_revolutions: dict | None
    life_hours: dict | None
    kd_quantiles: dict
    limiting: LimitingFlankPoint
    window: WindowCheck
    criterion: LifeCriterion
    forced: bool
    warnings: list = field(default_factory=list)
    wear_method: str = "giwm"   # "giwm": Winkler path (lifepredict.gears.wear); "fe": tooth-pair FE (fe_wear)
    extrapolation: str = "giwm"  # "giwm": the cycle-jump simulation; "surrogate": the gear wear surrogate
    surrogate: dict | None = None  # what the gear surrogate said (model, band, envelope), if it was used
    refused: bool = False  # the limiting point is outside the window and not forced: figures REFUSED (not valid)


def operating_points(stage_results) -> list[dict]:
    """Every loaded flank operating point (initial and final profile) of every mesh; initial only for a
    history without a worn-profile mesh pass (the gear surrogate's, ``worn_pass`` False)."""
    pts = []
    for sr in stage_results:
        states = (("initial", sr.history.first), ("final", sr.history.last))
        for state, mp in states if sr.history.worn_pass else states[:1]:
            for j in np.nonzero(mp.load_n_mm > 0)[0]:
                pts.append({"stage": sr.stage.name, "state": state, "xi_mm": float(mp.xi_mm[j]),
                            "pressure_mpa": float(mp.p_max_mpa[j]), "velocity_mm_s": float(abs(mp.sliding_mm_s[j])),
                            "j": int(j)})
    return pts


def _limiting(stage_results) -> tuple[int, LimitingFlankPoint]:
    lives = [sr.history.life_revolutions for sr in stage_results]
    i = int(np.argmin(lives))
    sr = stage_results[i]
    h = sr.history
    g1, g2 = h.grids
    k1, k2 = int(np.argmax(h.h1[-1])), int(np.argmax(h.h2[-1]))
    if h.h1[-1, k1] >= h.h2[-1, k2]:
        grid, node, gear, flank, rho_path = g1, k1, sr.stage.gear1.name, sr.stage.flank1, h.last.rho1_mm
    else:
        grid, node, gear, flank, rho_path = g2, k2, sr.stage.gear2.name, sr.stage.flank2, h.last.rho2_mm
    rho = float(grid.rho_mm[node])
    j = int(np.argmin(np.abs(rho_path - rho)))  # traverse sample that loads this flank point
    pitch_r = float(np.hypot(sr.stage.geometry.xi_pitch_mm if grid is g1 else
                             sr.stage.geometry.rho2_mm(sr.stage.geometry.xi_pitch_mm), grid.rb_mm))
    internal = grid is g2 and sr.stage.gear2.internal
    return i, LimitingFlankPoint(gear=gear, flank_position_mm=float(grid.radius_mm[node]), flank=flank,
                                 stage=sr.stage.name, pitch_radius_mm=pitch_r,
                                 position=flank_side(float(grid.radius_mm[node]), pitch_r, internal),
                                 traverse_index=j, roll_distance_mm=rho)


def flank_side(radius_mm: float, pitch_radius_mm: float, internal: bool) -> str:
    """Which side of the pitch point a flank point lies on.

    An external gear's tip lies outside its pitch circle; an internal gear's (a ring's) teeth
    point inwards, so its tip side lies INSIDE the pitch circle.
    """
    outside = radius_mm > pitch_radius_mm
    return "tip side of the pitch point" if outside != internal else "root side of the pitch point"


def predict_life(scene: GearScene, calibration: WearCalibration, force: bool = False, tol: float = 0.05,
                 progress=None, wear: str = "giwm", positions: int | None = None,
                 histories: dict | None = None) -> LifeResult:
    """Simulate every mesh, check the window, and give the life with its band.

    ``wear``: "giwm" (Winkler foundation on the worn gap) or "fe" (plane-strain tooth-pair FE on the
    worn flanks, ``lifepredict.gears.fe_wear``). ``positions``: FE mesh positions per base pitch
    (default: the scene's ``[fe] positions``, else ``schema.FE_POSITIONS_DEFAULT``). ``histories``:
    {stage name: WearHistory} already computed for these inputs (``gears.history_store``, the
    stored work of a refused run): those stages are not simulated again.

    Raises ``OutOfWindowError`` when the limiting operating point lies outside the
    calibration window, unless ``force`` (then the result is marked extrapolated).
    """
    stages = []
    stored = histories or {}
    for st in scene.stages:
        hist = stored.get(st.name)
        if hist is not None:
            if progress:
                progress(f"wear simulation: {st.name}: stored history reused")
        elif wear == "fe":
            if progress:
                progress(f"wear simulation: {st.name}")
            from lifepredict.calibration.campaign import kd_law_of
            from lifepredict.gears.fe_wear import simulate_fe_wear

            law = kd_law_of(calibration)    # the local kD(p, v) per flank node (FE band mean pressure)
            hist = simulate_fe_wear(scene, st, law.k0 if law else calibration.kd, scene.allowable_wear_mm, tol=tol,
                                    progress=progress, n_positions=fe_positions(scene, positions),
                                    friction=st.friction, **({"kd_law": law.factor} if law else {}))
        else:
            if progress:
                progress(f"wear simulation: {st.name}")
            from lifepredict.calibration.campaign import kd_law_of

            law = kd_law_of(calibration)    # a campaign's kD(p, v): local kD along the flank (k0 * factor)
            hist = simulate_wear(st.geometry, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2,
                                 law.k0 if law else calibration.kd, (st.meshes_per_input_rev1, st.meshes_per_input_rev2),
                                 scene.allowable_wear_mm, tol=tol, kd_law=law.factor if law else None,
                                 friction=st.friction)
        stages.append(StageResult(st, hist))
    return life_from_stages(scene, calibration, stages, force, wear_method="fe" if wear == "fe" else "giwm")


def fe_positions(scene: GearScene, positions: int | None = None) -> int:
    """FE mesh positions per base pitch: ``positions`` (``report --positions N``, checked), else the
    scene's ``[fe] positions``, else ``schema.FE_POSITIONS_DEFAULT``."""
    from lifepredict.schema import FE_POSITIONS_DEFAULT, GEAR_SCENE, check_value

    if positions is not None:
        return int(check_value("positions", positions, GEAR_SCENE["fe"]["positions"], param="positions"))
    return int(scene.fe_positions or FE_POSITIONS_DEFAULT)


def life_from_stages(scene: GearScene, calibration: WearCalibration, stages: list, force: bool = False,
                     wear_method: str = "giwm", extrapolation: str = "giwm", window_stages: list | None = None) -> LifeResult:
    """The life, its band, the window check and the criterion from the stages' wear histories
    (the direct simulation's, or the gear surrogate's: lifepredict.gears.surrogate_life).
    ``window_stages``: the stage results whose operating points the window checks (default
    ``stages``; a duty cycle's: every bin's, lifepredict.gears.duty)."""
    i_lim, limiting = _limiting(stages)
    warnings = [w for sr in stages for w in sr.history.warnings]
    win = calibration.window
    pts = operating_points(window_stages or stages)
    inside = win.contains([p["pressure_mpa"] for p in pts], [p["velocity_mm_s"] for p in pts])
    for p, ok in zip(pts, inside):
        p["inside"] = bool(ok)
    lim_pts = [p for p in pts if p["stage"] == limiting.stage and p["j"] == limiting.traverse_index]
    lim_p = [p["pressure_mpa"] for p in lim_pts]
    lim_v = [p["velocity_mm_s"] for p in lim_pts]
    violations = win.violations(lim_p, lim_v)
    lim_inside = not violations
    window = WindowCheck(share_inside=float(np.mean(inside)), limiting_point_inside=lim_inside,
                         pressure_mpa=list(win.pressure_mpa), velocity_mm_s=list(win.velocity_mm_s),
                         limiting_point=LimitingOperatingPoint(lim_p, lim_v), points=pts, violations=violations)
    if any(sr.history.last.window_clipped for sr in stages):
        warnings.append("worn-profile pressure: the contact reached the edge of its local window at some "
                        "positions (edge contact); p_max there is an upper estimate")
    kq = kd_quantiles(calibration.kd, calibration.kd_ci95, scene.friction, scene.friction_std)
    n_sim = stages[i_lim].history.life_revolutions
    lives = life_quantiles(n_sim, calibration.kd, kq)
    criterion = _criterion(stages[i_lim], limiting, calibration.kd, n_sim, scene)
    refused = not lim_inside
    tail = []   # warnings after the window verdict's
    if window.share_inside < 1.0:
        tail.append(f"{100 * (1 - window.share_inside):.1f} % of the flank operating points lie outside "
                    "the calibration window (wear there uses an untested kD)")
    if calibration.kd_ci95[0] == calibration.kd_ci95[1] and not scene.friction_std:
        tail.append("no kD interval given: P10 = P50 = P90")
    if scene.friction:
        tail.append(FRICTION_NOTE.format(mu=scene.friction))
    hours = {k: scene.hours_for_revolutions(v) for k, v in lives.items()}

    def result(forced: bool, refused_: bool, ws: list) -> LifeResult:
        return LifeResult(scene, calibration, stages, lives, hours, kq, limiting, window, criterion, forced, ws,
                          wear_method=wear_method, extrapolation=extrapolation, refused=refused_)

    # The life is computed; now the verdict. The one window guard (OperatingWindow.check) raises
    # unless forced, else gives the flags. A refusal carries the computed, REFUSED-marked result
    # (``exc.result``): the report writes it (life, limiting point, profiles, warnings) marked so.
    try:
        flags = win.check(lim_p, lim_v, allow_extrapolation=force, subject="limiting flank point",
                          refusal=f"refusing a life figure; {PLAN_HINT}, or pass {{param}}", param="force")
    except OutOfWindowError as exc:
        # the REFUSED line goes onto the report page: it names the command line's switch (--force)
        exc.result = result(False, True, [f"REFUSED: {exc.shown_as('--force')}; the life figures below are "
                                          "outside the calibration "
                                          "window and not valid for use"] + warnings + tail)
        raise
    if refused:
        warnings.append("EXTRAPOLATED: the limiting flank point lies outside the calibration window; "
                        "the life figures are extrapolations (forced)")
        warnings += flags
    return result(refused and force, False, warnings + tail)


#: what friction does and does not do in a gear life (theory §8.4.1, docs/gear_surrogate.md "Friction")
FRICTION_NOTE = ("operation.friction = {mu:g} enters the life twice: in the tooth pairs' normal loads (the input "
                 "torque balances them with the friction moments, theory §8.4.1: less load where the pinion's flank "
                 "outruns the mate's, more where it lags) and in the effective kD (Sarkar factor); friction_std only "
                 "in the kD band. The friction's change of the tooth deflection is the FE's alone (report --fe)")


def _criterion(sr: StageResult, limiting: LimitingFlankPoint, kd: float, life_revs: float,
               scene: GearScene) -> LifeCriterion:
    """Pi_s / Pi_e of the limiting contact over its life (theory §4) with ``criterion.decide``."""
    from lifepredict.physics.criterion import decide

    st, j, mp = sr.stage, limiting.traverse_index, sr.history.first
    geom = st.geometry
    xi = mp.xi_mm[j]
    q = max(float(mp.load_n_mm[j]), st.load_n_mm / 2)
    r_eq = float(geom.equivalent_radius_mm(xi))
    on1 = limiting.gear == st.gear1.name
    v1 = st.omega1_rad_s * xi
    v2 = st.omega1_rad_s * geom.speed_ratio * float(geom.rho2_mm(xi))
    vs = abs(v1 - v2)
    per_mesh = 2.0 * float(mp.b_mm[j]) * vs / (v1 if on1 else v2)
    meshes = st.meshes_per_input_rev1 if on1 else st.meshes_per_input_rev2
    distance = max(life_revs * meshes * per_mesh, 1e-9)
    # Pi for a line contact: the pin-on-disc parameters with FN = P' * face width and R the
    # equivalent radius (an analogy; the Pi map was built for sphere-on-flat).
    d = decide(q * geom.face_width_mm, r_eq, st.ec_mpa, kd, distance)
    return LifeCriterion(**dict(d.to_dict(), reasons=_gear_reasons(d, distance)), load_n=q * geom.face_width_mm,
                         radius_mm=r_eq, distance_mm=distance)


def _gear_reasons(d, distance_mm: float) -> list[str]:
    """``decide``'s reasons in a gear's words (its own are a pin's: "wear stays axisymmetric")."""
    thr, ps = d.threshold, d.pi_s
    analogy = "at the limiting contact (line-contact analogy: FN = P' b, R = equivalent radius of curvature)"
    if d.method == "giwm":
        out = [f"Pi_s = {ps:.4g} < {thr:g} {analogy}: elastic deformation is small against the wear depth; "
               "the Winkler path (GIWM on the flanks) suffices"]
    else:
        out = [f"Pi_s = {ps:.4g} >= {thr:g} {analogy}: elastic deformation is large against the wear depth; "
               "the worn flank may depart from the Winkler path's: check with the tooth-pair FE (report --fe)",
               f"Pi_s falls below {thr:g} after s = {d.giwm_valid_from_mm:.4g} mm of sliding: the Winkler path "
               "holds for the later, wear-dominated stage"]
    out.append(f"Pi_e = he/sqrt(hw R) = {d.pi_e:.4g} over the sliding distance of the limiting flank point "
               f"(s = {distance_mm:.4g} mm)")
    out.append("threshold from the reference points A (Pi_s = 0.349, FE required) and B (Pi_s = 0.009148, GIWM "
               "sufficient), theory §4")
    return out
