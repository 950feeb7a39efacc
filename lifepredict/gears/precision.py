"""What wear does to precision: the flank wear, backlash and loaded transmission error at H hours.

The state at H operating hours comes from a life's stage wear histories (``LifeResult.stages``,
at the calibration's median kD): H hours are N = 60 H n input revolutions at the scene's input
speed n (the mean speed of a duty cycle, ``gears.duty``). A life quantile q belongs to another kD
(``physics.kd_band``), and h(N; kD) = H(kD N), so the wear at quantile q after N revolutions is the
median history at N * n_sim / L_q (n_sim: the limiting stage's simulated life, L_q the life at q).
Between stored states the profiles are interpolated linearly; beyond the last (the life) they are
extrapolated linearly from the last two, and the state is marked ``beyond_life``.

On the line of action, at a mesh position xi, the engaged pairs k (xi + k p_b) have the worn
clearance e_k = h1(rho1_k) + h2(rho2_k) (both flanks' wear depths, normal to the flanks, i.e. along
the line of action). From it:

* backlash increase (normal, along the line of action): unloaded, the stage turns freely until the
  first pair touches, min_k e_k; its largest value over the positions of one base pitch. A reversing
  drive wears the coast flanks too (stage ``NAME (reverse)``): the two sides' increases add.
* loaded transmission error: the approach delta of the driven gear along the line of action under
  the mesh load, i.e. sum_k P_k = P' with P_k the pair loads. Two models, named in every output:
  ``"fast model compliance"``: every pair a linear spring of the scene's mesh stiffness c' (ISO 6336
  single pair stiffness scaled by Ec, ``geometry.mesh_stiffness_for``), P_k = c' max(0, delta - e_k)
  (``contact.load_sharing``); ``"tooth FE"``: the plane-strain tooth-pair FE of ``fem.tooth_contact``
  with the worn clearance as a gap offset at the contact candidates (as ``gears.fe_wear`` does), its
  transmission error (the pinion's rigid rotation times rb1 along e). The reported value is the
  largest delta over the positions of one base pitch (the loaded lag of the output); the
  peak-to-peak over the positions is given beside it. Both grow with every flank point's wear,
  which only grows with the hours (wear rates >= 0): the curves against hours are monotone.
* the output (carrier) backlash increase of a planetary stage (sun input, ring fixed, carrier output),
  ``carrier_backlash``. Rigid sun, planet, ring and carrier; in the carrier frame, where every axis is
  fixed, a rotation theta of a gear moves its involute flanks along the line of action by rb theta (rb
  the base radius: exact for involutes, whatever the working pressure angle). The free play of the
  external sun-planet mesh is an interval of length j_sp in rb_s th_s + rb_p phi, that of the internal
  planet-ring mesh an interval of length j_pr in rb_p phi - rb_r th_r (phi: the planet's rotation on
  the carrier, free). Sun held and ring fixed (the output's play), a carrier turn th_c is th_s = th_r =
  -th_c in the carrier frame; eliminating phi (the difference of the two mesh variables is
  (rb_s + rb_r) th_c) the carrier's free angle spans
      dth_c = (j_sp + j_pr) / (rb_s + rb_r),
  circumferentially a dth_c at the planet centres (a the centre distance). Carrier held, the sun's
  play is (j_sp + j_pr) / rb_s = i dth_c, i = 1 + z_r / z_s the stage ratio: the input play is the
  output play through the ratio, as it must be. Unshifted (working = reference pressure angle alpha,
  a cos alpha = (rb_s + rb_r) / 2) the circumferential play is (j_sp + j_pr) / (2 cos alpha) =
  (j_t,sp + j_t,pr) / 2 with j_t = j_n / cos alpha the transverse backlash of each mesh at its pitch
  circle: the carrier moves half of each mesh's circumferential play (the planet centre lies midway).
  j is each mesh's normal backlash increase (forward and reverse sides added); all N planets wear alike
  (equal load sharing), so each planet gives the same play. The two meshes' increases are their
  largest over one base pitch each: the sum is the largest combined play over any mesh phasing (an
  upper bound where the two maxima do not coincide in phase). Tested against a linear programme of the
  same rigid-body constraints and the ratio relation (tests/test_planetary_backlash.py).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lifepredict.errors import InputError, require_nonnegative
from lifepredict.gears.contact import load_sharing, pairs_at
from lifepredict.physics import gear_geometry as gg

MODEL_FAST = "fast model compliance"
MODEL_FE = "tooth FE"
#: mesh positions per base pitch for backlash and transmission error (offset by half a spacing from
#: the path's start, as ``gears.fe_wear``); the tooth FE builds one model per position
N_POSITIONS_FAST, N_POSITIONS_FE = 48, 6


@dataclass(frozen=True)
class StageState:
    """One stage (and drive side) at H hours: flank profiles (radius [mm], wear [mm]), the deepest
    wear, the backlash increase and the loaded transmission error (max, peak-to-peak) [um]."""

    stage: str
    flanks: tuple              # (flank 1 name, flank 2 name)
    radius_mm: tuple           # (flank 1 radii, flank 2 radii)
    wear_mm: tuple             # (flank 1 wear, flank 2 wear)
    max_wear_um: float
    backlash_increase_um: float
    transmission_error_um: float
    transmission_error_pp_um: float

    def to_dict(self, profiles: bool = True) -> dict:
        out = {"stage": self.stage, "max_wear_um": self.max_wear_um, "backlash_increase_um": self.backlash_increase_um,
               "transmission_error_um": self.transmission_error_um,
               "transmission_error_pp_um": self.transmission_error_pp_um}
        if profiles:
            out["profiles"] = [{"flank": f, "radius_mm": r.tolist(), "wear_um": (1e3 * w).tolist()}
                               for f, r, w in zip(self.flanks, self.radius_mm, self.wear_mm)]
        return out


def revolutions_at(res, hours: float, quantile: str = "p50") -> float:
    """Median-kD input revolutions whose wear equals the wear at ``quantile`` after ``hours`` (module doc)."""
    n = 60.0 * hours * res.scene.input_speed_rpm
    n_sim = min(sr.history.life_revolutions for sr in res.stages)
    return n * n_sim / res.life_revolutions[quantile]


def profiles_at(history, revolutions: float) -> tuple[np.ndarray, np.ndarray, bool]:
    """(h1, h2, beyond the last state) of a wear history at ``revolutions`` (module doc)."""
    n = np.asarray(history.revolutions, dtype=float)
    k = int(np.clip(np.searchsorted(n, revolutions) - 1, 0, len(n) - 2))
    t = (revolutions - n[k]) / (n[k + 1] - n[k])
    h1 = history.h1[k] + t * (history.h1[k + 1] - history.h1[k])
    h2 = history.h2[k] + t * (history.h2[k + 1] - history.h2[k])
    return np.maximum(h1, 0.0), np.maximum(h2, 0.0), bool(revolutions > n[-1] * (1 + 1e-12))


def positions(geom, n: int) -> np.ndarray:
    """``n`` mesh positions over one base pitch (``physics.gear_geometry.mesh_positions_mm``: every zone of
    constant pair count holds one, the single-contact zone where the transmission error peaks too)."""
    return gg.mesh_positions_mm(geom.xi_start_mm, geom.xi_end_mm, geom.base_pitch_mm, n)


def clearances(stage, grids, h1: np.ndarray, h2: np.ndarray, xi: np.ndarray) -> np.ndarray:
    """Worn clearance e_k [mm] of every engaged pair at each position (NaN: not engaged): the minimum of
    the worn gap x^2/(2R) + h1(rho1 + d1 x) + h2(rho2 + d2 x) along the common tangent (the fast model's
    clearance, ``wear._worn_gap_minimum``: a worn contact moves to where the gap closes first)."""
    from lifepredict.gears.wear import _worn_gap_minimum

    geom = stage.geometry
    pos, _ = pairs_at(geom, xi)
    on = ~np.isnan(pos)
    p = np.where(on, pos, geom.xi_pitch_mm)
    d1, d2 = geom.flank_rate_mm_per_tangent(p)
    e, _ = _worn_gap_minimum(geom, stage.load_n_mm, stage.ec_mpa, h1, h2, grids,
                             (p, geom.rho2_mm(p), geom.equivalent_radius_mm(p), d1, d2), 321)
    return np.where(on, e, np.nan)


def fast_transmission_error_mm(stage, e: np.ndarray) -> np.ndarray:
    """Loaded approach delta [mm] at each position: pairs as springs of the stage's c' (module doc)."""
    return load_sharing(e, stage.load_n_mm, stage.mesh_stiffness_n_mm2)[1]


class ToothFETransmission:
    """Tooth-pair FE position models of one stage (built once) and their transmission error on worn flanks."""

    def __init__(self, scene, stage, n_positions: int = N_POSITIONS_FE, mesh_size: float = 0.15, zone: float = 4.0):
        from lifepredict.gears.fe_wear import FEMeshWear

        self.fw = FEMeshWear(scene, stage, n_positions=n_positions, mesh_size=mesh_size, zone=zone)
        self.positions = self.fw.positions

    def te_mm(self, grids, h1: np.ndarray, h2: np.ndarray) -> np.ndarray:
        g1, g2 = self.fw.grids
        a1 = np.interp(g1.s_mm, grids[0].s_mm, h1)
        a2 = np.interp(g2.s_mm, grids[1].s_mm, h2)
        out = []
        for j in range(len(self.positions)):
            zone, size = self.fw.zone, self.fw.mesh_size
            for attempt in range(4):   # a worn contact drifts along the flank: widen the zone (as fe_wear)
                try:
                    out.append(1e-3 * self.fw._solve(j, a1, a2, 0.0).transmission_error_um)
                    break
                except InputError as exc:
                    if "edge of its candidate zone" not in str(exc) or attempt == 3:
                        raise
                    zone, size = zone * 1.7, size * 1.25
                    self.fw.models[j] = self.fw._build(self.positions[j], zone, size)
        return np.array(out)


def stage_state(sr, h1, h2, model: str = MODEL_FAST, fe=None) -> StageState:
    """One stage result's state on the flank wear h1, h2 (``fe``: its ``ToothFETransmission``)."""
    st, g = sr.stage, sr.history.grids
    xi = fe.positions if model == MODEL_FE else positions(st.geometry, N_POSITIONS_FAST)
    e = clearances(st, g, h1, h2, xi)
    backlash = float(np.max(np.nanmin(e, axis=1)))
    te = fe.te_mm(g, h1, h2) if model == MODEL_FE else fast_transmission_error_mm(st, e)
    return StageState(st.name, (st.flank1, st.flank2), (g[0].radius_mm, g[1].radius_mm), (h1, h2),
                      1e3 * float(max(h1.max(), h2.max())), 1e3 * backlash, 1e3 * float(te.max()),
                      1e3 * float(te.max() - te.min()))


def base_stage(name: str) -> str:
    return name[:-len(" (reverse)")] if name.endswith(" (reverse)") else name


def carrier_backlash(scene, by_mesh_um: dict) -> dict | None:
    """The output (carrier) backlash increase of a planetary stage from its meshes' normal backlash
    increases ``by_mesh_um`` ({"sun-planet": j_sp, "planet-ring": j_pr} [um], module doc); None for a pair.
    {"carrier_angle_arcmin", "carrier_circumferential_um" (at the planet centres), "radius_mm" (a),
    "input_angle_arcmin" (the sun's play, carrier held), "from_meshes_um"}."""
    if scene.kind != "planetary":
        return None
    sp = next(st for st in scene.stages if st.name == "sun-planet")
    pr = next(st for st in scene.stages if st.name == "planet-ring")
    j_mm = 1e-3 * (by_mesh_um["sun-planet"] + by_mesh_um["planet-ring"])
    rb_sun, rb_ring = sp.geometry.rb1_mm, pr.geometry.rb2_mm
    theta = j_mm / (rb_sun + rb_ring)
    arcmin = 60.0 * 180.0 / np.pi
    return {"carrier_angle_arcmin": theta * arcmin,
            "carrier_circumferential_um": 1e3 * sp.geometry.center_distance_mm * theta,
            "radius_mm": sp.geometry.center_distance_mm, "input_angle_arcmin": j_mm / rb_sun * arcmin,
            "from_meshes_um": {"sun-planet": by_mesh_um["sun-planet"], "planet-ring": by_mesh_um["planet-ring"]},
            "definition": "free angle of the carrier with the sun held and the ring fixed, rigid bodies: "
                          "(j_sp + j_pr) / (rb_sun + rb_ring), j the meshes' normal backlash increases"}


def state_at(res, hours: float, quantile: str = "p50", model: str = MODEL_FAST, fe_models: dict | None = None) -> dict:
    """The state at ``hours`` at a life quantile (report.json ``at_hours`` entry): per stage, the deepest
    wear, backlash increase (forward and reverse sides added per mesh) and transmission error."""
    require_nonnegative("hours", hours, "h")
    if model not in (MODEL_FAST, MODEL_FE):
        raise InputError(f"precision model must be {MODEL_FAST!r} or {MODEL_FE!r}, got {model!r}")
    fe_models = fe_models if fe_models is not None else {}
    n = revolutions_at(res, hours, quantile)
    states, beyond = [], False
    for sr in res.stages:
        h1, h2, past = profiles_at(sr.history, n)
        beyond |= past
        fe = None
        if model == MODEL_FE:
            fe = fe_models.get(sr.stage.name) or fe_models.setdefault(sr.stage.name,
                                                                      ToothFETransmission(res.scene, sr.stage))
        states.append(stage_state(sr, h1, h2, model, fe))
    backlash: dict = {}
    for s in states:
        backlash[base_stage(s.stage)] = backlash.get(base_stage(s.stage), 0.0) + s.backlash_increase_um
    return {"hours": hours, "quantile": quantile, "model": model, "beyond_life": beyond, "stages": states,
            "max_wear_um": max(s.max_wear_um for s in states),
            "backlash_increase_um": max(backlash.values()), "backlash_increase_by_mesh_um": backlash,
            "carrier_backlash": carrier_backlash(res.scene, backlash),
            "transmission_error_um": max(s.transmission_error_um for s in states)}


def precision_curves(res, hours: float, n: int = 11, quantile: str = "p50", model: str = MODEL_FAST) -> dict:
    """Max wear, backlash increase and transmission error [um] at ``n`` times from 0 to ``hours``."""
    fe_models: dict = {}
    ts = np.linspace(0.0, hours, n)
    rows = [state_at(res, float(t), quantile, model, fe_models) for t in ts]
    return {"hours": ts.tolist(), "quantile": quantile, "model": model,
            "max_wear_um": [r["max_wear_um"] for r in rows],
            "backlash_increase_um": [r["backlash_increase_um"] for r in rows],
            "transmission_error_um": [r["transmission_error_um"] for r in rows]}


def at_hours_summary(res, hours: float, model: str = MODEL_FAST, n_curve: int = 11) -> dict:
    """report.json ``at_hours``: the state at ``hours`` at P50 and P10 (profiles at P50) and the curves."""
    fe_models: dict = {}
    p50 = state_at(res, hours, "p50", model, fe_models)
    p10 = state_at(res, hours, "p10", model, fe_models)
    curves = precision_curves(res, hours, n_curve, "p50", model)
    out = {"hours": hours, "model": model, "beyond_life": p50["beyond_life"] or p10["beyond_life"],
           "direction": "normal to the flanks, along the line of action",
           "curves": curves}
    for q, s in (("p50", p50), ("p10", p10)):
        out[q] = {"max_wear_um": s["max_wear_um"], "backlash_increase_um": s["backlash_increase_um"],
                  "backlash_increase_by_mesh_um": s["backlash_increase_by_mesh_um"],
                  "carrier_backlash": s["carrier_backlash"],
                  "transmission_error_um": s["transmission_error_um"],
                  "stages": [st.to_dict(profiles=q == "p50") for st in s["stages"]]}
    return out


def target_summary(res, hours: float, quantile: str = "p10") -> dict:
    """report.json ``target``: pass/fail of the life at ``quantile`` against ``hours`` and the margins
    (margin = life / target: >= 1 meets it) at P10 and P50."""
    h = res.life_hours
    return {"hours": hours, "quantile": quantile, "pass": bool(h[quantile] >= hours),
            "margin_p10": float(h["p10"] / hours), "margin_p50": float(h["p50"] / hours),
            "life_hours_p10": float(h["p10"]), "life_hours_p50": float(h["p50"]),
            "margin_definition": "life / target (>= 1 meets the target)"}
