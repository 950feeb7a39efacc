"""FE flank wear of one spur mesh over cycles (multi time scale, issue 11 item 2; GEARS.md
"Multi time scale FE wear of micro gears").

Fast scale (one mesh): plane-strain tooth-pair FE (fem/tooth_contact.py) at ``n_positions``
positions xi_j of the reference pair spread over ONE base pitch; every engaged pair k of the
model at xi_j is the reference pair at xi_j + k p_b (all teeth wear alike), so the models
sample the whole path of contact. The condensed compliance of each position is built once;
the worn flanks enter every later solve as a GAP OFFSET of each pair: by default (``gap="pair"``)
the worn depth of both flanks at the pair's nominal contact point, h1(rho1) + h2(rho2), uniform over
its contact candidates -- the pair's worn clearance, where its wear is deposited. ``gap="profile"``
(before issue 21's convergence study) offsets every candidate by h1(rho1(t)) + h2(rho2(t)) (t the
tangent coordinate, rho_i(t) = rho_i + s_i (rb_i/rho_i) t the flank point there): the FE then carries
the pair where its worn gap is smallest, R dh/ds off the nominal point, while the nominal deposit puts
its wear at the nominal point; once that offset exceeds half the position spacing the pair loads of
neighbouring positions alternate and the alternation grows with wear and with the position count
(docs/fe_wear.md, "Why the FE must carry a pair where its wear goes"). Gap offset, not worn geometry: the allowable wear (micrometres) is
1e-3..1e-2 of the tooth, so the structural compliance does not change, while the contact
sees the full offset exactly; re-meshing the worn profile would only move nodes by the
wear depth (the worn-vs-offset difference on the FE pin-on-disc was 0.2-0.7 %, docs/fe_wear.md)
and would cost a factorisation per jump. When a worn contact drifts to the edge of its
candidate zone (the wear slope shifts it by R dh/ds), that position is rebuilt with a wider zone.

Local Archard on both flanks: a flank point passes through the FE pressure band of the pair
at the speed v_i relative to the contact and slides |v1 - v2| relative to the mate, so its
wear depth per mesh is kD |vs|/v_i * integral(p dt_band) = kD P_FE |vs| / v_i, with P_FE the
FE load of the pair when its contact centre is at that point (Flodin & Andersson's
single-point observation, exact up to the variation of |vs|/v_i across the band, O(b/rho)).
Zero at the pitch point (vs = 0); the worn volume per face width is
integral(h ds_i) = kD integral(P |vs| dt) per mesh.

Slow scale: the error-controlled explicit cycle jump of ``lifepredict.gears.wear`` (rates on
the profile after the jump compared with the rates before, relative L2 change <= tol).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from lifepredict.errors import InputError, require_positive
from lifepredict.gears.fe import tooth_pair
from lifepredict.gears.wear import MeshPass, WearHistory, flank_grids, jump_to_allowable
from lifepredict.physics import gear_geometry as gg
from lifepredict.schema import FE_POSITIONS_DEFAULT, FE_POSITIONS_MAX


def _load_curve(xi: np.ndarray, load: np.ndarray, geom):
    """P(xi) of the traversing pair from the FE samples: monotone cubic (PCHIP, C1) inside each zone of
    constant pair count, split where a pair enters or leaves (xi_A + k p_b, xi_E - k p_b,
    ``gear_geometry.pair_count_cuts_mm``: the load really steps there). Piecewise-linear interpolation was
    tried first: its slope breaks sit exactly at the sample positions, so every FE solve then met a kink of
    the worn profile right at its contact point (a Hertz approach is ~nm, the kink's slope change far
    larger), which made the worn pressure jump by factors 2-5 from one position to the next."""
    from scipy.interpolate import PchipInterpolator

    cuts = gg.pair_count_cuts_mm(geom.xi_start_mm, geom.xi_end_mm, geom.base_pitch_mm)
    pieces = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        sel = (xi > a) & (xi < b)
        if np.count_nonzero(sel) >= 2:
            pieces.append((a, b, PchipInterpolator(xi[sel], load[sel], extrapolate=True)))
        elif np.count_nonzero(sel) == 1:
            val = float(load[sel][0])
            pieces.append((a, b, lambda x, v=val: np.full(np.shape(x), v)))

    def at(x):
        x = np.asarray(x, dtype=float)
        out = np.interp(x, xi, load)
        for a, b, f in pieces:
            m = (x >= a) & (x <= b)
            if np.any(m):
                out[m] = np.clip(f(x[m]), 0.0, None)
        return out

    return at


#: load-curve roughness (``load_roughness``) above which an FE wear pass is not resolved in mesh positions
ROUGHNESS_LIMIT = 0.2


@dataclass(kw_only=True)
class FEMeshPass(MeshPass):
    """A ``MeshPass`` from the tooth-pair FE (``FEMeshWear.mesh_pass``): also the pair's load curve
    ``load_at(xi) -> P'`` (``_load_curve``) and its ``load_roughness`` (the resolution check)."""

    load_at: Callable[[np.ndarray], np.ndarray]
    load_roughness: float


@dataclass(frozen=True, kw_only=True)
class FEFlankWearHistory(WearHistory):
    """The ``WearHistory`` of the FE flank wear (``simulate_fe_wear``). ``fe``: the ``FEMeshWear`` that made
    it; ``passes``: (dN, FEMeshPass whose loads made that jump) per accepted jump; ``load_roughness``: the
    roughest load curve of the accepted jumps and the last pass; ``n_positions``: FE positions per pitch."""

    fe: Any
    passes: list
    load_roughness: float
    n_positions: int
    #: adaptive positions (``simulate_fe_wear(adaptive=True)``): the coarser runs this one refined, as
    #: (positions, life revolutions, load roughness), coarsest first; empty when the first run was resolved
    refinement: tuple = ()
    #: the doubling check of the adaptive positions (``doubling_reason``: the deepest wear beyond the FE
    #: samples at a path end, or a contact ratio above 2): None when no reason applied (or no check ran); True
    #: when the life changed by at most ``END_TOL`` at twice the positions; False when it still changed more at
    #: ``FE_POSITIONS_MAX``
    end_converged: bool | None = None
    #: why the doubling check ran (``doubling_reason``); "" when it did not
    doubling_reason: str = ""

    @property
    def resolved(self) -> bool:
        return bool(self.load_roughness <= ROUGHNESS_LIMIT) and self.end_converged is not False

    def fe_resolution(self) -> dict:
        """The resolution in mesh positions (report.json ``stages[].fe_resolution``)."""
        out = {"positions": self.n_positions, "load_roughness": float(self.load_roughness),
               "roughness_limit": ROUGHNESS_LIMIT, "resolved": self.resolved}
        if self.end_converged is not None:
            if PATH_END_REASON in self.doubling_reason:
                out["deepest_wear_beyond_positions"] = True
            out["doubling_reason"] = self.doubling_reason
            out["end_converged"] = bool(self.end_converged)
            out["end_tolerance"] = END_TOL
        if self.refinement:
            out["refined_from"] = [{"positions": n, "life_revolutions": float(life), "load_roughness": float(r)}
                                   for n, life, r in self.refinement]
        return out


#: life change from N to 2N positions within which a run the doubling check applies to (``doubling_reason``)
#: counts as converged: 4x the converged runs' largest change (0.5 %, docs/fe_wear.md)
END_TOL = 0.02
PATH_END_REASON = "the deepest wear lies beyond the outermost FE position, at a path end"


def doubling_reason(h: "FEFlankWearHistory") -> str:
    """Why a history that passes the roughness check must still show its life unchanged at twice the positions
    ("" when nothing says so):

    * its deepest wear lies beyond its outermost FE sample (``end_limited``);
    * the pair count changes more than twice along the path (contact ratio above 2). The load then steps at
      xi_A + 2 p_b and xi_E - 2 p_b too, and a zone of three pairs is as narrow as the fraction of the contact
      ratio: with 12 positions it holds one sample, and the zone of two pairs beside it is extrapolated over
      most of a spacing next to the path end, where the worn load varies most (internal 39/288 at contact ratio
      2.047, friction 0.31: tau 0.535 at 12 positions, 0.883 at 24 and 48; docs/fe_wear.md, "Contact ratios
      above 2"). The roughness check does not see it (0.096)."""
    why = [PATH_END_REASON] if end_limited(h) else []
    g = h.fe.geom
    cuts = gg.pair_count_cuts_mm(g.xi_start_mm, g.xi_end_mm, g.base_pitch_mm)
    if cuts.size > 4:
        why.append(f"the pair count changes {cuts.size - 2} times along the path (contact ratio "
                   f"{(g.xi_end_mm - g.xi_start_mm) / g.base_pitch_mm:.3f} > 2)")
    return "; ".join(why)


def end_limited(h: "FEFlankWearHistory") -> bool:
    """Does the deepest wear of the limiting flank at life lie beyond the outermost FE sample of the pair on
    that flank? The positions sit half a spacing inside the path ends, so the load that wears the last half
    spacing of a flank is extrapolated from samples that do not see that end's own wear: where the deepest
    wear grows there, the life moves with the position count (internal 12/79, E1/E2 = 7: +16 % from 12 to 24
    positions, +13 % from 24 to 48, with a smooth load curve; docs/fe_wear.md, "Path ends")."""
    mp = h.passes[-1][1] if h.passes else None
    if mp is None:
        return False
    flank = 0 if h.h1[-1].max() >= h.h2[-1].max() else 1
    grid, worn = h.grids[flank], (h.h1, h.h2)[flank][-1]
    rho = grid.rho_mm[int(np.argmax(worn))]
    sampled = np.asarray(mp.rho1_mm if flank == 0 else mp.rho2_mm, dtype=float)
    return bool(rho < sampled.min() or rho > sampled.max())


def load_roughness(xi: np.ndarray, load: np.ndarray, geom) -> float:
    """How much the pair load oscillates from one FE position to the next (a resolution check).

    Within each zone of constant pair count (the cuts of ``_load_curve``) the RMS second difference
    of the sampled pair loads over their mean; the largest zone's value. A smooth load curve sampled
    at spacing d gives ~ P'' d^2 / P (unworn: 2e-3..1e-2); a load that alternates between positions
    gives ~ 4 x its relative amplitude (1.4 and 2.0 on the worn internal mesh of docs/fe_wear.md,
    "Resolution in mesh positions"). Above ``ROUGHNESS_LIMIT`` the worn contact has moved along the
    flank by more than the position spacing (the FE sees the pressure at the worn contact, the wear is
    deposited at the nominal point), and the life may change with ``n_positions`` (held-out internal
    mesh 4: -9.5 % from 12 to 24 positions, -4.5 % from 24 to 48). Finer positions do not cure it:
    the shift stays, the spacing shrinks (external mesh 18: roughness 0.010 at 12, 0.23 at 24
    positions, life -1.8 %)."""
    cuts = gg.pair_count_cuts_mm(geom.xi_start_mm, geom.xi_end_mm, geom.base_pitch_mm)
    out = 0.0
    for a, b in zip(cuts[:-1], cuts[1:]):
        p = np.asarray(load, dtype=float)[(xi > a) & (xi < b)]
        if p.size >= 3 and np.mean(np.abs(p)) > 0:
            d2 = p[2:] - 2.0 * p[1:-1] + p[:-2]
            out = max(out, float(np.sqrt(np.mean(d2 ** 2)) / np.mean(np.abs(p))))
    return out


def _band_average(rate: np.ndarray, grid, b_mm: np.ndarray) -> np.ndarray:
    """Rate averaged over the contact band: convolution with the elliptic (Hertz) weight of half width b.

    The pointwise form kD P |vs|/v_i assumes the pair load constant while the band (2 b) passes a flank
    point; where the load steps (a pair enters or leaves) or |vs| kinks (pitch point), the point is
    really worn by the band's pressure over +-b, i.e. the pointwise rate smeared with the band's
    pressure profile. Volume preserving (normalised weights, interior), O((b/rho)^2) elsewhere."""
    s = grid.s_mm
    ds = s[1] - s[0]
    out = np.empty_like(rate)
    half = int(np.ceil(np.max(b_mm) / ds))
    if half < 1:
        return rate
    offs = np.arange(-half, half + 1)
    idx = np.clip(np.arange(s.size)[:, None] + offs[None, :], 0, s.size - 1)
    d = offs[None, :] * ds / b_mm[:, None]
    w = np.sqrt(np.clip(1.0 - d * d, 0.0, None))
    w[:, half] = np.maximum(w[:, half], 1e-12)
    # scatter form (each node spreads its own rate over its band) keeps the volume exactly
    w = w / w.sum(axis=1, keepdims=True)
    out = np.zeros_like(rate)
    np.add.at(out, idx.ravel(), (w * rate[:, None]).ravel())
    return out


class FEMeshWear:
    """FE position models of one stage and the wear rates on given worn flanks.

    ``n_positions`` positions over one base pitch; ``mesh_size`` and ``zone`` as in
    ``fem.tooth_contact.ToothContactModel`` (zone: candidate half length / Hertz half width;
    a wider zone than for a single solve, because wear moves the contact along the flank).
    """

    def __init__(self, scene, stage, n_positions: int = FE_POSITIONS_DEFAULT, mesh_size: float = 0.15, zone: float = 4.0,
                 friction: float = 0.0, n_nodes: int | None = None, band_smoothing: bool = False,
                 deposit: str = "nominal", progress=None, condensed: bool = True, h_fillet_rel: float | None = None,
                 kd_law=None, gap: str = "pair"):
        from fem.tooth_contact import ToothContactModel

        self.scene, self.stage = scene, stage
        # a calibration's kD(p, v)/k0 (``calibration.campaign.PowerLaw.factor``, vectorised; the rates are then
        # per unit k0): evaluated per flank node at its contact's FE pair load and sliding speed (``_law_at``)
        self.kd_law = kd_law
        self.pair = tooth_pair(scene, stage)
        self.geom = stage.geometry
        self.friction = friction
        self.mesh_size, self.zone = mesh_size, zone
        self.band_smoothing = band_smoothing
        # keep each position's contact operator only (fem/tooth_condensed.py: ~0.2 MB instead of ~0.3 GB a
        # position); False keeps the full models (their root stress, VTU), for comparison
        self.condensed = condensed
        from fem.tooth_condensed import WEAR_FILLET_REL

        self.h_fillet_rel = WEAR_FILLET_REL if h_fillet_rel is None else h_fillet_rel
        if deposit not in ("contact", "band", "nominal", "centroid"):
            raise InputError(f"deposit must be 'contact', 'band', 'nominal' or 'centroid', got {deposit!r}")
        self.deposit = deposit
        if gap not in ("pair", "profile"):
            raise InputError(f"gap must be 'pair' or 'profile', got {gap!r}")
        # "pair": each pair's worn clearance at its nominal contact point (where the deposit puts its wear);
        # "profile": the worn profile point by point across the candidates (the contact follows the worn gap)
        self.gap = gap
        if n_nodes is None:
            # flank grid fine enough to resolve the contact band: spacing <= b/4 (b at the pitch point load)
            from lifepredict.physics.hertz import line_contact

            g = self.geom
            b = line_contact(stage.load_n_mm, float(g.equivalent_radius_mm(g.xi_pitch_mm)), stage.ec_mpa).b_mm
            arc = (g.xi_end_mm ** 2 - g.xi_start_mm ** 2) / (2 * g.rb1_mm)
            n_nodes = int(np.clip(4 * arc / b, 481, 6001))
        self.grids = flank_grids(self.geom, n_nodes)
        g = self.geom
        pb = g.base_pitch_mm
        # positions over one base pitch, offset so no pair sits exactly on a path end (tip edge); every zone of
        # constant pair count holds at least one (a zone without an FE sample took its neighbours' load)
        self.positions = gg.mesh_positions_mm(g.xi_start_mm, g.xi_end_mm, pb, n_positions)
        self._cls = ToothContactModel
        t0 = time.perf_counter()
        from fem.tooth_condensed import build_positions

        self.models = build_positions(lambda xi: self._build(xi, zone, mesh_size), self.positions,
                                      threads=None if condensed else 1, progress=progress and (
                                          lambda j: progress(f"FE wear {stage.name}: position model {j + 1}/"
                                                             f"{n_positions} built")))
        self.build_s = time.perf_counter() - t0
        self.n_solves = 0

    def _build(self, xi, zone, mesh_size):
        model = self._cls(self.pair, xi, self.stage.load_n_mm, mesh_size=mesh_size, zone=zone,
                          h_fillet_rel=self.h_fillet_rel)
        if self.condensed:
            model = model.condensed()
        model._flank_map = self._flank_map(model)
        return model

    def _flank_map(self, model):
        """Per pair: (rho1 at the vertices, rho2 at the vertices) from the exact involutes' orientation."""
        from fem.tooth_contact import _flank_curve

        out = []
        pair = self.pair
        for ip, (k, x, p, b, rho1, rho2) in enumerate(model.points):
            tv = model.t_v[model.pair_slices_v[ip]]
            du = 1e-4
            c1 = _flank_curve(model.c1, pair.rb1, model.tau0_1 + 2 * math.pi * k / pair.pinion.teeth,
                              np.array([x / pair.rb1, x / pair.rb1 + du]))
            k2 = k if pair.internal else -k
            c2 = _flank_curve(model.c2, pair.rb2, model.tau0_2 + 2 * math.pi * k2 / pair.gear.teeth,
                              np.array([rho2 / pair.rb2, rho2 / pair.rb2 + du]))
            s1 = np.sign((c1[:, 1] - c1[:, 0]) @ model.et)
            s2 = np.sign((c2[:, 1] - c2[:, 0]) @ model.et)
            # the flank point at tangent coordinate t: involute arc S = rho^2/(2 rb) moved by s t (the
            # inverse of the contact-following deposit's t = s (S - S_contact), gears.fe_deposit)
            out.append((np.sqrt(np.clip(x * x + 2.0 * pair.rb1 * s1 * tv, 0.0, None)),
                        np.sqrt(np.clip(rho2 * rho2 + 2.0 * pair.rb2 * s2 * tv, 0.0, None))))
            self.flank_signs = (float(s1), float(s2))
        return out

    def wear_per_load(self, xi):
        """Gap growth per unit pair load and per input revolution at contact position xi, kD = 1:
        |vs| (n1/v1 + n2/v2) (both flanks' local Archard at the contact point) [mm/(N/mm) per rev]."""
        g, st = self.geom, self.stage
        v1 = st.omega1_rad_s * xi
        v2 = st.omega1_rad_s * g.speed_ratio * g.rho2_mm(xi)
        return np.abs(v1 - v2) * (st.meshes_per_input_rev1 / v1 + st.meshes_per_input_rev2 / v2)

    def _vs(self, xi):
        """|v1 - v2| at contact position xi [mm/s]."""
        g, w = self.geom, self.stage.omega1_rad_s
        return np.abs(w * xi - w * g.speed_ratio * g.rho2_mm(xi))

    def _law(self, p_mpa, v_mm_s):
        """kD(p, v)/k0 of ``kd_law`` (1 without a law; unloaded points, p or v zero, get 1: their rate is 0)."""
        if self.kd_law is None:
            return 1.0
        p, v = np.asarray(p_mpa, float), np.asarray(v_mm_s, float)
        ok = (p > 0) & (v > 0)
        return np.where(ok, self.kd_law(np.where(ok, p, 1.0), np.where(ok, v, 1.0)), 1.0)

    def _law_at(self, xi, load_n_mm, vs_mm_s):
        """kD(p, v)/k0 at contact positions xi carrying the FE pair load ``load_n_mm``: p the band mean pressure
        P/(2 b) on the Hertz half width of that load on the unworn flanks (the fast model's, ``gears.wear``; the
        worn FE contact width is no use here: a worn pair's FE band can collapse to a node, b_FE = 0)."""
        from lifepredict.gears.contact import hertz_line_arrays

        b, _ = hertz_line_arrays(load_n_mm, self.geom.equivalent_radius_mm(xi), self.stage.ec_mpa)
        return self._law(np.where(b > 0, load_n_mm / (2.0 * np.where(b > 0, b, 1.0)), 0.0), vs_mm_s)

    def _solve(self, j, h1, h2, implicit):
        model = self.models[j]
        g1, g2 = self.grids
        off = np.zeros(model.t_v.size)
        for ip, (r1, r2) in enumerate(model._flank_map):
            if self.gap == "pair":    # the flank points at t = 0: rho1 = x, rho2 (``_flank_map``)
                _, x, _, _, _, rho2 = model.points[ip]
                r1, r2 = np.array([x]), np.array([rho2])
            off[model.pair_slices_v[ip]] = g1.at_rho(h1, r1) + g2.at_rho(h2, r2)
        comp = None
        if implicit:
            comp = [implicit * float(self.wear_per_load(x)) * self._law(self.stage.load_n_mm / (2.0 * b), self._vs(x))
                    for _, x, _, b, *_ in model.points]
        self.n_solves += 1
        return model.solve(self.stage.load_n_mm, friction=self.friction, gap_offset_mm=off,
                           pair_compliance_mm_per_n=comp)

    def mesh_pass(self, h1, h2, implicit: float = 0.0) -> FEMeshPass:
        """FE at every position on the worn flanks h1, h2 [mm]; wear per mesh (kD = 1) on both flank grids.

        ``implicit`` = kD * dN: the loads are those at the end of a cycle jump of dN revolutions, the gap of
        each pair growing by kD dN |vs| (n1/v1 + n2/v2) P_k with its own load (backward Euler in the load
        sharing). The sharing between simultaneous pairs is a stiff fast mode -- a clearance difference
        of F'/c' (~0.02 um on the micro planetary) moves the whole load -- which limits explicit jumps to
        that much wear; implicitly it relaxes within the jump and the jumps follow the slow profile change.
        """
        samples, bands = [], []
        for j in range(len(self.models)):
            zone, size = self.zone, self.mesh_size
            for attempt in range(4):
                try:
                    res = self._solve(j, h1, h2, implicit)
                    break
                except InputError as exc:
                    if "edge of its candidate zone" not in str(exc) or attempt == 3:
                        raise
                    zone, size = zone * 1.7, size * 1.25   # the worn contact drifted: widen the zone
                    self.models[j] = self._build(self.positions[j], zone, size)
            for q in res.pairs:
                centroid = float(np.sum(q.pressure_mpa * q.t_mm) / max(np.sum(q.pressure_mpa), 1e-300))
                samples.append((q.xi_mm, q.load_n_mm, q.max_pressure_mpa, q.half_width_mm, centroid))
                bands.append((q.xi_mm, q.t_mm, q.pressure_mpa, q.half_width_mm))
        samples.sort()
        s = np.array(samples)
        xi, load = s[:, 0], s[:, 1]
        g = self.geom
        omega = self.stage.omega1_rad_s

        load_at = _load_curve(xi, load, g)

        g1, g2 = self.grids
        # flank 1 point rho1 is loaded when the reference pair's contact is at xi = rho1
        x1 = g1.rho_mm
        v1 = omega * x1
        vs1 = v1 - omega * g.speed_ratio * g.rho2_mm(x1)
        rate1 = load_at(x1) * np.abs(vs1) / v1
        # flank 2 point rho2: xi from rho2 = L - xi (external) or xi + L (ring)
        x2 = (g2.rho_mm - g.line_length_mm) if g.internal else (g.line_length_mm - g2.rho_mm)
        v2 = omega * g.speed_ratio * g2.rho_mm
        vs2 = omega * x2 - v2
        rate2 = load_at(x2) * np.abs(vs2) / v2
        r1s = xi
        r2s = g.rho2_mm(xi)
        vs = omega * xi - omega * g.speed_ratio * r2s
        if self.deposit in ("contact", "band", "centroid"):
            from lifepredict.gears.fe_deposit import band_samples, centroid_point_rates, contact_following_rates

            bs = band_samples([x for x, *_ in bands], [t for _, t, _, _ in bands], [p for _, _, p, _ in bands],
                              [b for *_, b in bands], signs=self.flank_signs, elliptic=self.deposit == "band")
            follow = centroid_point_rates if self.deposit == "centroid" else contact_following_rates
            rate1, rate2 = follow(g, omega, self.grids, bs, load_at)
        elif self.band_smoothing:
            b_at = lambda x: np.interp(x, xi, np.maximum(s[:, 3], 1e-12))   # noqa: E731  FE half width
            rate1 = _band_average(rate1, g1, b_at(x1))
            rate2 = _band_average(rate2, g2, b_at(x2))
        if self.kd_law is not None:     # the local kD(p, v)/k0 at each node's contact (``_law_at``)
            rate1 = rate1 * self._law_at(x1, load_at(x1), np.abs(vs1))
            rate2 = rate2 * self._law_at(x2, load_at(x2), np.abs(vs2))
        return FEMeshPass(rate1, rate2, xi, load, s[:, 2], s[:, 3], vs, s[:, 4], r1s, np.asarray(r2s),
                          load_at=load_at, load_roughness=load_roughness(xi, load, g))

    def volume_per_mesh(self, mp: MeshPass) -> float:
        """kD = 1 reference: integral(P |v1 - v2| dt) over one mesh [mm^3/mm per mm^2/N], P piecewise linear."""
        g = self.geom
        x = np.linspace(g.xi_start_mm, g.xi_end_mm, 200001)
        p = mp.load_at(x) if isinstance(mp, FEMeshPass) else np.interp(x, mp.xi_mm, mp.load_n_mm)
        vs = np.abs(self.stage.omega1_rad_s * (x - g.speed_ratio * g.rho2_mm(x)))
        dt = 1.0 / (g.rb1_mm * self.stage.omega1_rad_s)
        f = p * vs
        return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(x)) * dt)


#: the profile-controlled jump's tolerance per unit of the rate tolerance ``tol`` (``gears.fe_jump``): the
#: local error 0.5 dN ||s - r|| against the worn profile <= 0.2 tol (0.01 at the default tol 0.05, the
#: step tolerance of fem/stepping's wear processor); the first jump (profile = increment) then allows the
#: same 10 % rate change as the rate-controlled jump of 0.05
PROFILE_TOL_PER_TOL = 0.2


def simulate_fe_wear(scene, stage, kd: float, allowable_mm: float, tol: float = 0.05, max_jumps: int = 200,
                     progress=None, model: FEMeshWear | None = None, controller: str = "rates",
                     adaptive: bool = True, **options) -> FEFlankWearHistory:
    """Cycle-jumping FE wear of one stage (``_simulate_fe_wear``) with adaptive positions.

    * A history that fails the resolution check (``load_roughness`` > ``ROUGHNESS_LIMIT``) is run again at
      twice the positions (up to ``FE_POSITIONS_MAX``) until it passes.
    * A resolved history whose deepest wear lies beyond its outermost FE sample, or on a path of contact
      ratio above 2 (``doubling_reason``), is run again at twice the positions until two runs' lives agree
      within ``END_TOL`` (``end_converged``); still apart at ``FE_POSITIONS_MAX``: not resolved.

    The finest run is returned, with the coarser ones in ``refinement`` (report.json
    ``fe_resolution.refined_from``) and the life change in a warning. ``adaptive=False`` or a given
    ``model``: one run."""
    def run(n=None):
        opts = options if n is None else {**options, "n_positions": n}
        return _simulate_fe_wear(scene, stage, kd, allowable_mm, tol, max_jumps, progress, None, controller, **opts)

    if model is not None or not adaptive:
        return _simulate_fe_wear(scene, stage, kd, allowable_mm, tol, max_jumps, progress, model, controller,
                                 **options)
    h, steps = run(), []
    while not h.resolved and 2 * h.n_positions <= FE_POSITIONS_MAX:
        steps.append((h.n_positions, h.life_revolutions, h.load_roughness))
        if progress:
            progress(f"FE wear {stage.name}: not resolved at {h.n_positions} positions, refining to "
                     f"{2 * h.n_positions}")
        n, h = 2 * h.n_positions, None     # release the coarser position models before the finer ones are built
        h = run(n)
    end, why = None, (doubling_reason(h) if h.resolved else "")
    if why:
        h, end = _converge_end(h, steps, run, stage, progress, why)
    if not steps:
        return h
    n0, life0, _ = steps[-1]
    change = 100.0 * (h.life_revolutions / life0 - 1.0)
    resolved = h.resolved and end is not False
    note = (f"FE wear {stage.name}: adaptive positions: refined {' -> '.join(str(n) for n, *_ in steps)} -> "
            f"{h.n_positions} positions (life {change:+.1f} % against {n0}"
            + (f"; {why}" if end is not None else "")
            + "); " + ("resolved" if resolved else f"still not resolved at the maximum {FE_POSITIONS_MAX}; the start "
                       "count is --positions N (report) or [fe] positions = N (scene TOML)"))
    return FEFlankWearHistory(h.kd, h.allowable_mm, h.grids, h.revolutions, h.h1, h.h2, h.life_revolutions, h.first,
                              h.last, h.n_rejected, h.warnings + [note], fe=h.fe, passes=h.passes,
                              load_roughness=h.load_roughness, n_positions=h.n_positions, refinement=tuple(steps),
                              end_converged=end, doubling_reason=why)


def _converge_end(h, steps, run, stage, progress, why):
    """Double the positions of a history with a ``doubling_reason`` (``why``) until two lives agree within
    ``END_TOL``; (finest history, converged?). Appends the coarser runs to ``steps``."""
    while 2 * h.n_positions <= FE_POSITIONS_MAX:
        steps.append((h.n_positions, h.life_revolutions, h.load_roughness))
        if progress:
            progress(f"FE wear {stage.name}: {why}: refining {h.n_positions} to {2 * h.n_positions} positions")
        life0, n = h.life_revolutions, 2 * h.n_positions
        h = None
        h = run(n)
        if abs(h.life_revolutions / life0 - 1.0) <= END_TOL and h.load_roughness <= ROUGHNESS_LIMIT:
            return h, True
    return h, False


def _simulate_fe_wear(scene, stage, kd: float, allowable_mm: float, tol: float = 0.05, max_jumps: int = 200,
                      progress=None, model: FEMeshWear | None = None, controller: str = "rates",
                      **options) -> FEFlankWearHistory:
    """Cycle-jumping FE wear of one stage until the deepest flank wear reaches ``allowable_mm``.

    Same history as ``lifepredict.gears.wear.simulate_wear`` (the Winkler path), with the rates from
    ``FEMeshWear.mesh_pass``; the jumps are controlled on the change of the worn profile
    (``controller="profile"``, ``gears.fe_jump``) or, as before issue 21, on the change of the rates
    (``"rates"``, ``gears.wear.jump_to_allowable``). ``options`` go to ``FEMeshWear``.
    """
    kd = require_positive("kD", kd, "mm^2/N")
    allowable_mm = require_positive("allowable wear", allowable_mm, "mm")
    fw = model if model is not None else FEMeshWear(scene, stage, progress=progress, **options)
    n1, n2 = stage.meshes_per_input_rev1, stage.meshes_per_input_rev2
    passes = []

    def rates(a, b, dn):
        # loads implicit at the end of the jump dn (see FEMeshWear.mesh_pass)
        mp = fw.mesh_pass(a, b, implicit=kd * dn)
        return kd * n1 * mp.rate1, kd * n2 * mp.rate2, mp

    def accepted(dn, start, n_rev, h1, h2):
        passes.append((dn, start))
        if progress:
            progress(f"FE wear {stage.name}: N = {n_rev:.4g} rev, max wear {1e3 * max(h1.max(), h2.max()):.4g} um")

    if controller == "profile":
        from lifepredict.gears.fe_jump import jump_on_profile

        revs, hh1, hh2, life, first, last, rejected, warnings = jump_on_profile(
            rates, fw.grids, allowable_mm, PROFILE_TOL_PER_TOL * tol, max_jumps, label="FE wear", on_accept=accepted)
    elif controller == "rates":
        revs, hh1, hh2, life, first, last, rejected, warnings = jump_to_allowable(
            rates, fw.grids[0].s_mm.size, allowable_mm, tol, max_jumps, implicit=True, label="FE wear",
            on_accept=accepted)
    else:
        raise InputError(f"controller must be 'profile' or 'rates', got {controller!r}")
    # the window check and the report read the band pressure of the FE state, not the per-node FE maximum
    from lifepredict.gears.fe_band import with_band_pressure

    first, last = with_band_pressure(fw, first, hh1[0], hh2[0]), with_band_pressure(fw, last, hh1[-1], hh2[-1])
    # resolution in mesh positions: the roughest load curve of the accepted jumps (load_roughness)
    roughness = max([last.load_roughness] + [mp.load_roughness for _, mp in passes])
    n_positions = len(fw.positions)
    if roughness > ROUGHNESS_LIMIT:
        warnings.append(
            f"FE wear {stage.name}: not resolved in mesh positions: the worn pair load alternates from one of the "
            f"{n_positions} FE positions to the next (roughness {roughness:.2f} > {ROUGHNESS_LIMIT}); "
            "the worn contact moves along the flank by more than the position spacing and the life may change "
            "with the position count: rerun with --positions N (report) or [fe] positions = N (scene TOML), e.g. "
            f"{min(2 * n_positions, FE_POSITIONS_MAX)} (docs/fe_wear.md, 'Resolution in mesh positions')")
    return FEFlankWearHistory(kd, allowable_mm, fw.grids, revs, hh1, hh2, life, first, last, rejected, warnings,
                              fe=fw, passes=passes, load_roughness=roughness, n_positions=n_positions)
