"""Flank wear of one spur mesh over many cycles (multi time scale).

Fast scale (one mesh): the traversing tooth pair moves along the path of contact
xi_A..xi_E; at every position the engaged pairs (xi + k p_b) share the load through
their mesh stiffness and their worn-profile clearance (``gear_contact.load_sharing``).
The worn gap of a pair along the common tangent x is
  g(x) = x^2 / (2 R) + h1(rho1 + d1 x) + h2(rho2 + d2 x)
(R the involute equivalent radius, h the wear depths, d the flank rates of
``MeshGeometry.flank_rate_mm_per_tangent``). Its minimum gives the pair's clearance
and the contact location shift x*. The pressure on the worn profile comes from an
elastic (Winkler) foundation on g, with the foundation modulus matched to Hertz on
the unworn profile: p_max = p_Hertz(P', R) * d/d0, d the foundation approach on the
worn gap, d0 = b^2/(2R) the unworn one (exact Hertz before wear, Winkler's
conformity correction after). That local p_max is a diagnostic (``p_max_raw_mpa``): the
Hertz approach b^2/(2R) is nanometres, so sub-micron features of the discretised worn profile
(flank grid, traverse sampling) swing it by factors. The worn pressure that feeds the
window check and the report (``p_max_mpa``) is the band pressure of ``band_pressure``
(theory §8.8.1, eqs. 8.27b-8.27c): the wear profile filtered with the Hertz band, and the
Winkler load inside the most loaded band of width 2b, relative to the unworn contact
solved the same way (exact Hertz on the unworn profile; converges under flank grid
refinement, tests/test_gears_wear.py). Local Archard (eq. 2.35) integrated over the
passage of the contact band: each interval of the traverse removes the volume
kD P' |vs| dt per face width from each flank, spread over the arc the contact
centre sweeps on that flank (v_i dt, which gives Flodin & Andersson's kD p_mean s_i).

Slow scale (cycles): explicit Euler cycle jumping dh/dN = rate(h) with an adaptive,
stability-checked jump: after each jump the rates are recomputed on the new profile;
the jump is rejected and shortened when the rates changed by more than ``tol``
(relative, L2 over the flank), and lengthened when they barely changed. The rates
are reused for the next jump, so one mesh pass per accepted jump. Because the wear
law is linear in kD and the elastic model does not age, h(N; kD) = H(kD N): the life
for any other kD follows by scaling (used for the P10/P50/P90 band; tests check it
against independent runs).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from lifepredict.errors import ConvergenceError, InputError, require_positive
from lifepredict.gears.contact import MeshGeometry, friction_torque_factor, hertz_line_arrays, load_sharing, pairs_at


@dataclass
class FlankGrid:
    """Nodes on one flank's active profile, in involute arc length S = rho^2/(2 rb) [mm]."""

    rb_mm: float
    s_mm: np.ndarray

    @property
    def rho_mm(self) -> np.ndarray:
        return np.sqrt(2.0 * self.rb_mm * self.s_mm)

    @property
    def radius_mm(self) -> np.ndarray:
        """Distance of each node from the gear centre."""
        return np.hypot(self.rho_mm, self.rb_mm)

    def at_rho(self, values, rho_mm):
        return np.interp(np.asarray(rho_mm) ** 2 / (2.0 * self.rb_mm), self.s_mm, values)

    def wear_at_rho(self, h, rho_mm):
        """``at_rho`` of a wear profile ``h``; the scalar 0.0 for an unworn (all-zero) profile: the
        interpolant of zeros is 0.0 at every point, and adding 0.0 changes no float, so the gap sums
        that use it are the same numbers without the interpolation (the cost of an unworn pass)."""
        return self.at_rho(h, rho_mm) if np.any(h) else 0.0


def flank_grids(geom: MeshGeometry, n_nodes: int = 241) -> tuple[FlankGrid, FlankGrid]:
    r1 = (geom.xi_start_mm, geom.xi_end_mm)
    r2 = sorted((float(geom.rho2_mm(geom.xi_start_mm)), float(geom.rho2_mm(geom.xi_end_mm))))
    g1 = FlankGrid(geom.rb1_mm, np.linspace(r1[0] ** 2, r1[1] ** 2, n_nodes) / (2 * geom.rb1_mm))
    g2 = FlankGrid(geom.rb2_mm, np.linspace(r2[0] ** 2, r2[1] ** 2, n_nodes) / (2 * geom.rb2_mm))
    return g1, g2


@dataclass
class MeshPass:
    """Result of one mesh traverse on the current profiles.

    ``rate1``/``rate2``: wear depth per mesh on the flank nodes [mm] for kD = 1
    (multiply by kD). Along the traverse (arrays over ``xi_mm``): the load this pair
    carries ``load_n_mm``, worn-profile pressure ``p_max_mpa`` (the band pressure of
    ``band_pressure``, theory §8.8.1; Hertz p_max on the unworn profile), Hertz half width
    ``b_mm``, sliding speed ``sliding_mm_s`` (signed), worn-profile pressure centroid shift
    ``shift_mm`` along the common tangent (diagnostic), ``p_max_raw_mpa``: the local Winkler
    p_max on the unfiltered worn gap (diagnostic, not converged under grid refinement;
    None where not computed, e.g. the FE path). ``window_clipped``: a worn contact of the band
    pressure reached the edge of its window somewhere (p_max an upper estimate there).
    """

    rate1: np.ndarray
    rate2: np.ndarray
    xi_mm: np.ndarray
    load_n_mm: np.ndarray
    p_max_mpa: np.ndarray
    b_mm: np.ndarray
    sliding_mm_s: np.ndarray
    shift_mm: np.ndarray
    rho1_mm: np.ndarray
    rho2_mm: np.ndarray
    window_clipped: bool = False
    p_max_raw_mpa: np.ndarray | None = None


def _deposit(centres_s: np.ndarray, volume: np.ndarray, grid: FlankGrid) -> np.ndarray:
    """Depth on flank nodes from interval volumes spread uniformly over the swept arc.

    ``centres_s``: arc position of the contact centre at the J traverse samples;
    ``volume``: volume per face width removed in each of the J-1 intervals.
    """
    a = np.minimum(centres_s[:-1], centres_s[1:])
    b = np.maximum(centres_s[:-1], centres_s[1:])
    ds = grid.s_mm[1] - grid.s_mm[0]
    lo = grid.s_mm - 0.5 * ds
    hi = grid.s_mm + 0.5 * ds
    # the end nodes own half cells (the traverse starts and ends exactly on them)
    lo[0] = grid.s_mm[0]
    hi[-1] = grid.s_mm[-1]
    length = np.maximum(b - a, 1e-12 * ds)
    overlap = np.clip(np.minimum(b[:, None], hi[None, :]) - np.maximum(a[:, None], lo[None, :]), 0.0, None)
    # degenerate (zero-length) intervals: put the whole volume in the cell that holds them
    point = (b - a) < 1e-9 * ds
    if np.any(point):
        inside = (a[point, None] >= lo[None, :]) & (a[point, None] < hi[None, :])
        overlap[point] = inside * length[point, None]
    width = hi - lo
    return (volume[:, None] / length[:, None] * overlap).sum(axis=0) / width


def worn_load_sharing(geom: MeshGeometry, omega1_rad_s: float, pos: np.ndarray, load_n_mm: float,
                      meshes_per_rev: tuple[float, float], friction: float = 0.0) -> np.ndarray:
    """Quasi-steady load sharing between simultaneous pairs on worn teeth.

    Elastic sharing (stiffness c' and clearances) is a stiff fast mode: a clearance
    difference of only F'/c' (~0.02 um for the micro-gears here) moves the whole load
    from one pair to the other, and the more loaded pair then wears faster. Wear
    therefore drives the pairs to equal clearance growth; once the wear exceeds the
    tooth deflection the sharing is the one that keeps it so:
      d e_k / dN = kD P_k A_k equal for all engaged pairs k,
      A_k = |vs_k| (n1 / v1_k + n2 / v2_k)    (wear of both flanks per load, per revolution)
    so P_k = P' (1/A_k) / sum(f_i/A_i) with f_i the pair's factor in the torque balance of the
    input torque with the tooth friction (``contact.friction_torque_factor``; 1 without friction);
    a pair through the pitch point (A = 0) takes the whole load. Eliminating the fast mode this way
    is what lets the cycle jumps be large.
    """
    n1, n2 = meshes_per_rev
    on = ~np.isnan(pos)
    p = np.where(on, pos, geom.xi_pitch_mm)
    v1 = omega1_rad_s * p
    v2 = omega1_rad_s * geom.speed_ratio * geom.rho2_mm(p)
    a = np.abs(v1 - v2) * (n1 / v1 + n2 / v2)
    a_ref = np.max(np.where(on, a, 0.0))
    w = np.where(on, 1.0 / (a + 1e-9 * a_ref), 0.0)
    return load_n_mm * w / (w * friction_torque_factor(geom, pos, friction)).sum(axis=1, keepdims=True)


def _winkler_approach(gap: np.ndarray, dx: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Approach d of a Winkler foundation on each row of ``gap`` with sum(max(0, d - gap)) dx = target.

    The load f(d) = dx sum(max(0, d - g_i)) is piecewise linear and increasing in d, with knots at the
    gaps: sorted, f(g_(m)) = dx (m g_(m) - sum_{i<=m} g_(i)); the root lies on the segment of the last
    knot with f <= target, where d = (target / dx + sum_{i<=m} g_(i)) / m exactly (was 60 bisection
    steps to 2^-60 of the bracket: the same d to round-off, ~1e-16). Gaps of inf (beyond the flank)
    never carry load."""
    g = np.sort(gap, axis=1)
    c = np.cumsum(g, axis=1)
    k = np.arange(1, g.shape[1] + 1)
    with np.errstate(invalid="ignore"):          # inf - inf beyond the flank: nan, never <= target
        f = dx[:, None] * (k * g - c)
    m = np.maximum(np.sum(f <= target[:, None], axis=1), 1)
    return (target / dx + c[np.arange(len(g)), m - 1]) / m


def band_pressure(geom: MeshGeometry, ec_mpa: float, load_n_mm: np.ndarray, rho1_mm: np.ndarray, h1: np.ndarray,
                  h2: np.ndarray, grids: tuple[FlankGrid, FlankGrid], n_search: int = 321, search: float = 12.0,
                  window: float = 16.0, n_local: int = 513, n_filter: int = 24) -> tuple[np.ndarray, bool]:
    """Worn-profile contact pressure at the scale of the contact band (theory §8.8.1, eqs. 8.27b-8.27c).

    For the reference pair at ``rho1_mm`` (on the line of action) carrying ``load_n_mm`` per face
    width: the wear of both flanks is averaged over the Hertz band with the elliptic weight
    (eq. 8.27b: what one pass of a band of half width b removes; shorter features are not in a
    continuum Archard profile), a Hertz-matched Winkler foundation is solved on that gap within
    +-``window`` b of its minimum (searched within +-``search`` b), and the pressure is
      p = p_Hertz(P', R) * F_worn / F_unworn,
    F the largest share of the foundation load inside one band of width 2 b (eq. 8.27c), F_unworn
    the same solve on the unworn gap (so the unworn profile gives p_Hertz exactly, with the
    same discretisation in numerator and denominator). Zero where unloaded. Returns (p [MPa], clipped):
    ``clipped`` when a worn contact reached the edge of its window (a contact wider than
    2 ``window`` b; F, and so p, is an upper estimate there).
    """
    g1, g2 = grids
    q = np.asarray(load_n_mm, dtype=float)
    out = np.zeros_like(q)
    jj = np.nonzero(q > 0)[0]
    if not len(jj):
        return out, False
    r1 = np.asarray(rho1_mm, dtype=float)[jj]
    r2 = geom.rho2_mm(r1)
    r0 = geom.equivalent_radius_mm(r1)
    d1, d2 = geom.flank_rate_mm_per_tangent(r1)
    b, p_hertz = hertz_line_arrays(q[jj], r0, ec_mpa)
    rho2_tip = float(geom.rho2_mm(geom.xi_start_mm))
    # elliptic weight sqrt(1 - t^2) on [-1, 1]: Gauss-Chebyshev nodes of the second kind
    k = np.arange(1, n_filter + 1)
    tk = np.cos(k * np.pi / (n_filter + 1))
    wk = np.sin(k * np.pi / (n_filter + 1)) ** 2
    wk /= wk.sum()

    def filtered_wear(x):
        acc = np.zeros_like(x)
        for t, w in zip(tk, wk):
            xs = x + t * b[:, None]
            acc += w * (g1.at_rho(h1, r1[:, None] + d1[:, None] * xs) + g2.at_rho(h2, r2[:, None] + d2[:, None] * xs))
        return acc

    def band_share(worn: bool) -> tuple[np.ndarray, bool]:
        x = (search * b)[:, None] * np.linspace(-1.0, 1.0, n_search)
        gap = x**2 / (2.0 * r0[:, None]) + (filtered_wear(x) if worn else 0.0)
        x0 = x[np.arange(len(jj)), np.argmin(gap, axis=1)]
        xl = x0[:, None] + (window * b)[:, None] * np.linspace(-1.0, 1.0, n_local)
        gl = xl**2 / (2.0 * r0[:, None]) + (filtered_wear(xl) if worn else 0.0)
        q1 = r1[:, None] + d1[:, None] * xl
        q2 = r2[:, None] + d2[:, None] * xl
        beyond = (q1 > geom.xi_end_mm) | (np.sign(d2)[:, None] * (q2 - rho2_tip) < 0) | (q1 <= 0) | (q2 <= 0)
        gl = np.where(beyond, np.inf, gl)
        gl = gl - np.min(gl, axis=1, keepdims=True)
        dx = xl[:, 1] - xl[:, 0]
        d = _winkler_approach(gl, dx, (2.0 / 3.0) * b**3 / r0)
        pw = np.clip(d[:, None] - gl, 0.0, None)
        nb = max(1, int(round(2.0 / (2.0 * window / (n_local - 1)))))  # nodes in one band width 2 b
        c = np.concatenate([np.zeros((len(jj), 1)), np.cumsum(pw, axis=1)], axis=1)
        clipped = bool(np.any(pw[:, 0] > 0) | np.any(pw[:, -1] > 0))
        return np.max(c[:, nb:] - c[:, :-nb], axis=1) / c[:, -1], clipped

    f_worn, clipped = band_share(True)
    out[jj] = p_hertz * f_worn / band_share(False)[0]
    return out, clipped


def _worn_gap_minimum(geom: MeshGeometry, load_n_mm: float, ec_mpa: float, h1: np.ndarray, h2: np.ndarray,
                      grids: tuple[FlankGrid, FlankGrid], pairs: tuple, n_gap: int) -> tuple[np.ndarray, np.ndarray]:
    """Clearance e and contact shift x* (the worn gap's minimum along the common tangent) of the pairs
    (``pairs``: rho1, rho2, equivalent radius, flank rates d1, d2; positions x pairs), searched within the
    Hertz band plus the shift a wear slope can cause."""
    g1, g2 = grids
    rho1, rho2, r_eq, d1, d2 = pairs
    rho2_tip = float(geom.rho2_mm(geom.xi_start_mm))
    b_full, _ = hertz_line_arrays(np.full(rho1.shape, load_n_mm), r_eq, ec_mpa)
    # search window along the tangent: the Hertz band plus the shift a wear slope can cause
    slope1 = np.max(np.abs(np.gradient(h1, g1.rho_mm))) if np.any(h1) else 0.0
    slope2 = np.max(np.abs(np.gradient(h2, g2.rho_mm))) if np.any(h2) else 0.0
    slope = slope1 * np.abs(d1) + slope2 * np.abs(d2)
    half = np.minimum(6.0 * b_full + 1.5 * r_eq * slope, 0.5 * geom.path_length_mm)
    t = np.linspace(-1.0, 1.0, n_gap)
    x = half[..., None] * t
    q1 = rho1[..., None] + d1[..., None] * x
    q2 = rho2[..., None] + d2[..., None] * x
    gap = x**2 / (2.0 * r_eq[..., None]) + g1.wear_at_rho(h1, q1) + g2.wear_at_rho(h2, q2)
    beyond = (q1 > geom.xi_end_mm) | (np.sign(d2)[..., None] * (q2 - rho2_tip) < 0) | (q1 <= 0) | (q2 <= 0)
    gap = np.where(beyond, np.inf, gap)
    i_min = np.argmin(gap, axis=-1)
    e = np.take_along_axis(gap, i_min[..., None], axis=-1)[..., 0]
    x_star = np.take_along_axis(x, i_min[..., None], axis=-1)[..., 0]
    return e, x_star


def _winkler_worn_contact(geom: MeshGeometry, q: np.ndarray, b: np.ndarray, r0: np.ndarray, x0: np.ndarray,
                          pair: tuple, h1: np.ndarray, h2: np.ndarray, grids: tuple[FlankGrid, FlankGrid],
                          n_local: int) -> tuple[np.ndarray, np.ndarray, bool]:
    """Local Winkler contact of the reference pair on the worn gap (``p_max_raw_mpa``, diagnostic):
    (approach ratio d/d0 to the unworn Hertz approach, pressure centroid shift, clipped) along the traverse;
    ``q``/``b``/``r0``/``x0``: the pair's load, Hertz half width, radius and gap minimum; ``pair``: its
    rho1, rho2, d1, d2 along the traverse."""
    g1, g2 = grids
    rho1, rho2, d1, d2 = pair
    rho2_tip = float(geom.rho2_mm(geom.xi_start_mm))
    # Winkler on the worn gap, foundation matched to Hertz: find approach d with
    # integral max(0, d - G) dx = (2/3) b^3 / R  (the unworn parabola gives d0 = b^2/(2R))
    loaded = q > 0
    ratio = np.ones_like(q)
    xbar = x0.copy()
    clipped = False
    if np.any(loaded):
        jj = np.nonzero(loaded)[0]
        w = 4.0 * b[jj]
        xl = x0[jj, None] + w[:, None] * np.linspace(-1.0, 1.0, n_local)
        ql1 = rho1[jj, None] + d1[jj, None] * xl
        ql2 = rho2[jj, None] + d2[jj, None] * xl
        gl = xl**2 / (2.0 * r0[jj, None]) + g1.wear_at_rho(h1, ql1) + g2.wear_at_rho(h2, ql2)
        bey = (ql1 > geom.xi_end_mm) | (np.sign(d2[jj])[:, None] * (ql2 - rho2_tip) < 0)
        gl = np.where(bey, np.inf, gl)
        gl = gl - np.min(gl, axis=1, keepdims=True)
        dx = xl[:, 1] - xl[:, 0]
        target = (2.0 / 3.0) * b[jj] ** 3 / r0[jj]
        d = _winkler_approach(gl, dx, target)
        pw = np.clip(d[:, None] - gl, 0.0, None)
        clipped = bool(np.any(pw[:, 0] > 0) | np.any(pw[:, -1] > 0))
        d0 = b[jj] ** 2 / (2.0 * r0[jj])
        ratio[jj] = d / d0
        xbar[jj] = np.sum(pw * xl, axis=1) / np.sum(pw, axis=1)
    return ratio, xbar, clipped


def _traverse_wear_rates(geom: MeshGeometry, omega1_rad_s: float, xi: np.ndarray, q: np.ndarray, r1: np.ndarray,
                         r2: np.ndarray, grids: tuple[FlankGrid, FlankGrid], kd_law=None,
                         b_mm: np.ndarray | None = None) -> tuple[np.ndarray, ...]:
    """Wear per mesh (kD = 1) on both flank grids from the reference pair's load ``q`` at roll distances r1, r2
    along the traverse ``xi`` (local Archard over the passage of the band); also the signed sliding speed.
    ``kd_law``: kD(p, v)/k0 of a calibration's law (``calibration.campaign.PowerLaw.factor``) at the band
    mean pressure q/(2 b) (eq. 8.22, ``b_mm`` the Hertz half widths) and the sliding speed |vs|."""
    g1, g2 = grids
    omega2 = omega1_rad_s * geom.speed_ratio
    v1, v2 = omega1_rad_s * r1, omega2 * r2
    vs = v1 - v2
    dt = (xi[1] - xi[0]) / (geom.rb1_mm * omega1_rad_s)  # contact moves at the base circle speed
    flux = q * np.abs(vs)
    if kd_law is not None:      # the local kD(p, v) along the path (zero flux stays zero)
        loaded = (flux > 0) & (b_mm > 0)
        p_mean = np.where(loaded, q / (2.0 * np.where(b_mm > 0, b_mm, 1.0)), 1.0)
        flux = np.where(loaded, flux * kd_law(p_mean, np.where(loaded, np.abs(vs), 1.0)), 0.0)
    vol = 0.5 * (flux[:-1] + flux[1:]) * dt  # volume per face width per interval, kD = 1
    # Wear is deposited at the nominal (line of action) contact point. Depositing it at the
    # worn-profile pressure centroid xbar instead was tried and roughens the profile
    # (argmin of a nearly flat worn gap jumps by microns between positions and feeds back),
    # the artificial denting theory §5 warns of; xbar is reported, not used for wear.
    s1 = r1**2 / (2 * geom.rb1_mm)
    s2 = r2**2 / (2 * geom.rb2_mm)
    rate1 = _deposit(s1, vol, g1)
    rate2 = _deposit(s2, vol, g2)
    return rate1, rate2, vs


def law_rates(geom: MeshGeometry, omega1_rad_s: float, mp: MeshPass, grids: tuple[FlankGrid, FlankGrid],
              kd_law) -> tuple[np.ndarray, np.ndarray]:
    """(rate1, rate2) of the mesh pass ``mp`` with the local kD(p, v)/k0 = ``kd_law`` along its path: the
    deposit of ``mesh_pass(..., kd_law=kd_law)`` from what the pass stores (load, half widths, roll distances),
    without a new traverse (a gear surrogate's or design's copy of a pass, ``gears.surrogate_life``)."""
    r1, r2, _ = _traverse_wear_rates(geom, omega1_rad_s, mp.xi_mm, mp.load_n_mm, mp.rho1_mm, mp.rho2_mm, grids,
                                     kd_law, mp.b_mm)
    return r1, r2


def mesh_pass(geom: MeshGeometry, omega1_rad_s: float, load_n_mm: float, ec_mpa: float,
              stiffness_n_mm2: float, h1: np.ndarray, h2: np.ndarray, grids: tuple[FlankGrid, FlankGrid],
              n_positions: int = 121, n_gap: int = 321, n_local: int = 64, sharing: str = "worn",
              meshes_per_rev: tuple[float, float] = (1.0, 1.0), pressure: bool = True, kd_law=None,
              friction: float = 0.0) -> MeshPass:
    """One traverse of the path of contact on the worn profiles h1, h2 [mm].

    ``sharing``: "elastic" shares the load by mesh stiffness and worn clearance (the
    unworn state and the first ~F'/c' of wear); "worn" is the quasi-steady sharing of
    ``worn_load_sharing`` that holds once wear exceeds the tooth deflection.
    ``pressure``: compute the band pressure ``p_max_mpa`` (``band_pressure``); False leaves it
    NaN (the cycle jumps need only the rates; ``simulate_wear`` computes it on the first and
    last profile). ``friction``: the tooth pair's Coulomb friction in the torque balance that sets the
    pairs' normal loads (``contact.friction_torque_factor``); ``load_n_mm`` is the input torque / rb1.
    """
    xi = np.linspace(geom.xi_start_mm, geom.xi_end_mm, n_positions)
    pos, k = pairs_at(geom, xi)
    on = ~np.isnan(pos)
    p = np.where(on, pos, geom.xi_pitch_mm)  # dummy position where not engaged
    rho1, rho2 = p, geom.rho2_mm(p)
    r_eq = geom.equivalent_radius_mm(p)
    d1, d2 = geom.flank_rate_mm_per_tangent(p)
    col = list(k).index(0)
    pairs = (rho1, rho2, r_eq, d1, d2)
    if sharing == "elastic":
        e, x_star = _worn_gap_minimum(geom, load_n_mm, ec_mpa, h1, h2, grids, pairs, n_gap)
        share, _ = load_sharing(np.where(on & np.isfinite(e), e, np.nan), load_n_mm, stiffness_n_mm2,
                                friction_torque_factor(geom, pos, friction))
        x0 = x_star[:, col]
    elif sharing == "worn":
        share = worn_load_sharing(geom, omega1_rad_s, pos, load_n_mm, meshes_per_rev, friction)
        # the worn sharing reads no clearance: the gap minimum of the reference pair alone (the same
        # numbers as its column of all the pairs': the search is elementwise per pair and position)
        x0 = _worn_gap_minimum(geom, load_n_mm, ec_mpa, h1, h2, grids, tuple(a[:, col:col + 1] for a in pairs),
                               n_gap)[1][:, 0]
    else:
        raise InputError(f"sharing must be 'elastic' or 'worn', got {sharing!r}")
    q = share[:, col]
    r0 = r_eq[:, col]
    b, p_hertz = hertz_line_arrays(q, r0, ec_mpa)
    ratio, xbar, clipped = _winkler_worn_contact(geom, q, b, r0, x0, (rho1[:, col], rho2[:, col], d1[:, col],
                                                                      d2[:, col]), h1, h2, grids, n_local)
    p_raw = p_hertz * ratio
    if pressure and not (np.any(h1) or np.any(h2)):
        # unworn flanks: the band pressure is Hertz exactly (F_worn = F_unworn in eq. 8.27c)
        p_max, clipped = np.where(q > 0, hertz_line_arrays(q, geom.equivalent_radius_mm(rho1[:, col]), ec_mpa)[1],
                                  0.0), False
    elif pressure:
        p_max, clipped = band_pressure(geom, ec_mpa, q, rho1[:, col], h1, h2, grids)
    else:
        p_max, clipped = np.full_like(q, np.nan), False
    r1, r2 = rho1[:, col], rho2[:, col]
    rate1, rate2, vs = _traverse_wear_rates(geom, omega1_rad_s, xi, q, r1, r2, grids, kd_law, b)
    return MeshPass(rate1, rate2, xi, q, p_max, b, vs, xbar, r1, r2, clipped, p_raw)


def equal_share_rates(geom: MeshGeometry, omega1_rad_s: float, load_n_mm: float, grids: tuple[FlankGrid, FlankGrid],
                      n_positions: int = 241, friction: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Wear per mesh (kD = 1) on both unworn flank grids when the engaged pairs share the load by their mesh
    stiffness alone: the elastic sharing (``contact.load_sharing``) at zero clearance, i.e. before any wear (the
    load split equally, weighted by the pairs' torque-balance factors; the stiffness cancels). The same rates as
    ``mesh_pass(..., sharing="elastic")`` on unworn flanks (tests/test_gears_equal_share.py), without its worn-gap
    search: the rates the tooth deflection imposes until the wear has outgrown it (theory §8.11, the transient)."""
    xi = np.linspace(geom.xi_start_mm, geom.xi_end_mm, n_positions)
    pos, k = pairs_at(geom, xi)
    on = ~np.isnan(pos)
    p = np.where(on, pos, geom.xi_pitch_mm)
    share, _ = load_sharing(np.where(on, 0.0, np.nan), load_n_mm, 1.0, friction_torque_factor(geom, pos, friction))
    col = list(k).index(0)
    r1, r2 = p[:, col], geom.rho2_mm(p)[:, col]
    rate1, rate2, _ = _traverse_wear_rates(geom, omega1_rad_s, xi, share[:, col], r1, r2, grids)
    return rate1, rate2


@dataclass(frozen=True)
class WearHistory:
    """Wear of the two flanks of one mesh against input revolutions (kD as simulated).

    ``revolutions``: input shaft revolutions at the stored states; ``h1``/``h2``: (n, nodes)
    wear depths [mm]; ``max_wear_mm``: max over both flanks; ``life_revolutions``: where it
    reaches ``allowable_mm`` (linear interpolation between states); ``first``/``last``: the
    mesh passes on the unworn and the final profile.

    Variants are subclasses, constructed complete: ``lifepredict.gears.fe_wear.FEFlankWearHistory``
    (FE flank wear, with its resolution in mesh positions) and
    ``lifepredict.gears.surrogate_life.SurrogateHistory`` (the gear surrogate's, with its band and
    no worn-profile pass). Readers ask the type: ``worn_pass``, ``fe_resolution()``, ``revolution_band()``.
    """

    #: a mesh pass on the final (worn) profile was made (``last`` is it); False: ``last`` is ``first``
    worn_pass: ClassVar[bool] = True

    kd: float
    allowable_mm: float
    grids: tuple
    revolutions: np.ndarray
    h1: np.ndarray
    h2: np.ndarray
    life_revolutions: float
    first: MeshPass
    last: MeshPass
    n_rejected: int = 0
    warnings: list = field(default_factory=list)

    @property
    def max_wear_mm(self) -> np.ndarray:
        return np.maximum(self.h1.max(axis=1), self.h2.max(axis=1))

    def fe_resolution(self) -> dict | None:
        """The FE flank wear's resolution in mesh positions (``FEFlankWearHistory``); None here."""
        return None

    def revolution_band(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(lo, hi) revolutions of a model band at the stored wear levels (``SurrogateHistory``); None here."""
        return None


def jump_start(rates, n1: int, n2: int, allowable_mm: float) -> tuple:
    """The start of a cycle-jump controller (``jump_to_allowable``, ``gears.fe_jump.jump_on_profile``):
    unworn profiles, their rates and pass, the peak rate, the first jump (2 % of the allowable at the
    peak rate) and the floor of the jump (1e-6 of the allowable): (h1, h2, r1, r2, first, peak, dn, dn_min)."""
    h1, h2 = np.zeros(n1), np.zeros(n2)
    r1, r2, first = rates(h1, h2, 0.0)
    peak = max(r1.max(), r2.max())
    if not peak > 0:
        raise InputError("the mesh produces no wear (no sliding or no load)")
    return h1, h2, r1, r2, first, peak, 0.02 * allowable_mm / peak, 1e-6 * allowable_mm / peak


class JumpRecord:
    """The accepted jumps of a cycle-jump controller (``jump_to_allowable``, ``gears.fe_jump.
    jump_on_profile``): revolutions and both flanks' profiles from the unworn start."""

    def __init__(self, h1: np.ndarray, h2: np.ndarray, allowable_mm: float, on_accept=None):
        self.revs, self.hist1, self.hist2 = [0.0], [h1.copy()], [h2.copy()]
        self.n_rev, self.allowable_mm, self.on_accept = 0.0, allowable_mm, on_accept

    def accept(self, dn: float, start, h1: np.ndarray, h2: np.ndarray) -> bool:
        """Record an accepted jump of ``dn`` revolutions from ``start`` (the pass it began on), call
        ``on_accept(dn, start, n_rev, h1, h2)``; True once the deepest wear reaches the allowable."""
        self.n_rev += dn
        self.revs.append(self.n_rev)
        self.hist1.append(h1.copy())
        self.hist2.append(h2.copy())
        if self.on_accept is not None:
            self.on_accept(dn, start, self.n_rev, h1, h2)
        return max(h1.max(), h2.max()) >= self.allowable_mm

    def not_reached(self, label: str, max_jumps: int) -> ConvergenceError:
        return ConvergenceError(f"{label} did not reach {self.allowable_mm:g} mm within {max_jumps} cycle jumps",
                                [f"N = {r:.4g}" for r in self.revs[-5:]])

    def history(self) -> tuple:
        """(revolutions, h1 history, h2 history, life): the accepted jumps as arrays and the revolutions
        at which the deepest wear reaches the allowable (linear between the jumps)."""
        revs = np.array(self.revs)
        hh1, hh2 = np.array(self.hist1), np.array(self.hist2)
        hmax = np.maximum(hh1.max(axis=1), hh2.max(axis=1))
        return revs, hh1, hh2, float(np.interp(self.allowable_mm, hmax, revs))


def jump_to_allowable(rates, n_nodes: int, allowable_mm: float, tol: float, max_jumps: int, *,
                      implicit: bool = False, label: str = "wear", on_accept=None) -> tuple:
    """Error-controlled cycle jumping of both flanks until the deepest wear reaches ``allowable_mm``.

    ``rates(h1, h2, dn) -> (rate1, rate2, MeshPass)``: wear per input revolution [mm/rev] on the
    two flank grids for the worn depths h1, h2 (``dn``: the jump being tried, for rates that
    are implicit over it; 0 for the unworn start). A jump dn is tried from the current profile
    and the rates are re-evaluated on the jumped profile; it is accepted when the two rate
    fields differ by <= ``tol`` (relative L2), else shortened (never below 1e-6 of the first
    jump, where it is taken with a warning). Jumps are capped so the wear curve has >= 20
    points up to the limit and grow by up to 2x after an easy step. ``implicit``: the start
    rates depend on dn (re-evaluated for each trial); otherwise an accepted jump's end rates
    are the next start rates. ``on_accept(dn, start_pass, n_rev, h1, h2)`` after each jump.

    Returns (revolutions, h1 history, h2 history, life, first pass, last pass, rejected, warnings).
    """
    h1, h2, r1, r2, first, peak, dn, dn_min = jump_start(rates, n_nodes, n_nodes, allowable_mm)
    record = JumpRecord(h1, h2, allowable_mm, on_accept)
    rejected, warnings, last, rmax = 0, [], first, peak
    for _ in range(max_jumps):
        dn = min(dn, 0.05 * allowable_mm / rmax)
        start = last
        if implicit:
            r1, r2, start = rates(h1, h2, dn)
        t1, t2 = h1 + dn * r1, h2 + dn * r2
        s1, s2, mp = rates(t1, t2, dn)
        norm = math.sqrt(np.sum(r1**2) + np.sum(r2**2))
        err = math.sqrt(np.sum((s1 - r1) ** 2) + np.sum((s2 - r2) ** 2)) / norm
        if err > tol and dn > dn_min:
            dn = max(dn * max(0.2, 0.9 * tol / err), dn_min)
            rejected += 1
            continue
        if err > tol:
            warnings.append(f"{label} jump at its floor with rate change {err:.2g} > tol {tol:g}")
        h1, h2, last = t1, t2, mp
        if not implicit:
            r1, r2 = s1, s2
        rmax = max(s1.max(), s2.max())
        if record.accept(dn, start, h1, h2):
            break
        dn *= min(2.0, 0.9 * tol / max(err, 1e-12)) if err > 0 else 2.0
    else:
        raise record.not_reached(label, max_jumps)
    return (*record.history(), first, last, rejected, warnings)


def simulate_wear(geom: MeshGeometry, omega1_rad_s: float, load_n_mm: float, ec_mpa: float,
                  stiffness_n_mm2: float, kd: float, meshes_per_rev: tuple[float, float], allowable_mm: float,
                  tol: float = 0.05, n_nodes: int = 481, n_positions: int = 241,
                  max_jumps: int = 400, progress=None, kd_law=None, friction: float = 0.0) -> WearHistory:
    """Cycle-jumping wear simulation until the deepest flank wear reaches ``allowable_mm``.

    ``meshes_per_rev``: meshes per input revolution seen by one flank of gear 1 / gear 2.
    ``kd_law``: the local kD(p, v) = kd * kd_law(p, v) (``kd`` is then the law's k0); None: constant.
    ``friction``: the tooth pair's Coulomb friction in the pairs' torque balance (``mesh_pass``).
    """
    kd = require_positive("kD", kd, "mm^2/N")
    allowable_mm = require_positive("allowable wear", allowable_mm, "mm")
    require_positive("tol", tol)
    grids = flank_grids(geom, n_nodes)
    n1, n2 = meshes_per_rev

    def rates(a, b, dn, pressure=False):
        mp = mesh_pass(geom, omega1_rad_s, load_n_mm, ec_mpa, stiffness_n_mm2, a, b, grids, n_positions,
                       sharing="worn", meshes_per_rev=meshes_per_rev, pressure=pressure, kd_law=kd_law,
                       friction=friction)
        return kd * n1 * mp.rate1, kd * n2 * mp.rate2, mp

    def report(dn, start, n_rev, h1, h2):
        if progress:
            progress(n_rev, max(h1.max(), h2.max()))

    # The rates of a pass on the worn sharing read no profile (the load share, the roll distances,
    # the Hertz half width of the kD law and the deposit are the unworn kinematics; ``mesh_pass``):
    # every trial jump of the controller would recompute the unworn rates to the last bit (rate
    # change 0, every jump accepted). So the jumps run on the unworn rates, without their passes,
    # and the final pass (computed anyway, for the band pressure) checks the claim: should its
    # rates differ (a profile-dependent rate), the history is redone with a pass per trial jump.
    r1, r2, unworn = rates(np.zeros(n_nodes), np.zeros(n_nodes), 0.0)
    history = jump_to_allowable(lambda a, b, dn: (r1, r2, unworn), n_nodes, allowable_mm, tol, max_jumps,
                                on_accept=report)
    last = rates(history[1][-1], history[2][-1], 0.0, pressure=True)[2]
    if not (np.array_equal(last.rate1, unworn.rate1) and np.array_equal(last.rate2, unworn.rate2)):
        history = jump_to_allowable(rates, n_nodes, allowable_mm, tol, max_jumps, on_accept=report)
        last = rates(history[1][-1], history[2][-1], 0.0, pressure=True)[2]
    revs, hh1, hh2, life, _, _, rejected, warnings = history
    # the band pressure (window check, report) on the unworn and the final profile only: the
    # same deterministic passes again, so every other field is unchanged
    first = rates(hh1[0], hh2[0], 0.0, pressure=True)[2]
    return WearHistory(kd, allowable_mm, grids, revs, hh1, hh2, life, first, last, rejected, warnings)
