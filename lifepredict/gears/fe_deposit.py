"""Local Archard on the FE contact of a gear mesh: the contact band sweeps the flanks (issue 21, item 1).

Every flank node wears by kD p |vs| while the FE contact band passes over it. At the traverse
position xi (roll distance of the reference pair's nominal contact from T1, as in
``lifepredict.gears.contact``) the band is the FE pressure p(t; xi) in the tangent coordinate t of
the pair (fem/tooth_contact.py, t from the nominal contact point). A flank node of the pinion at
involute arc S_n sits at t = s1 (S_n - S1(xi)), one of the gear at t = s2 (S_n - S2(rho2(xi))),
s_i the orientation of the flank arc along the tangent (``FEMeshWear._flank_map``). Its wear per mesh is

    h_n = integral p(t_n(xi); xi) |vs(xi)| dxi / (rb1 omega1)      (the contact moves at rb1 omega1)

with vs(xi) = omega1 xi - omega2 rho2(xi): the relative tangential velocity of the two surfaces at
every point of the band is that of the current contact (the rigid-body velocity of a gear at
T1 + xi e + t e_t has the tangential component omega1 xi whatever t; O(t^2/rho) from the flank's
curvature), so integrated over the flank the worn volume per mesh is exactly
integral(P |vs| dt), Archard's kD integral(F_n |v1 - v2| dt). A node at the pitch point is only
worn while the band's edge passes it with the slip of a contact off the pitch point:
h_pitch = (2/3) |dvs/dxi| rb1 p0 b^2 / (omega1 rho_pitch^2) for an elliptic band (p0, b) -- zero
in the pointwise limit b -> 0, O(b / path) of the flank's wear otherwise.

Between the FE positions the band is carried in the flank coordinate of the moving contact: the
FE pressure of each sampled pair is stored relative to its own pressure centroid c_j (the FE
contact centre, which on worn, conformal flanks moves off the nominal point by R dh/ds), and at a
traverse position between two samples of the same zone of constant pair count the centre is
interpolated linearly, the profile is the blend of the two centred profiles, scaled to the load
curve P(xi) (``fe_wear._load_curve``). Nothing is deposited at a nominal point. Each traverse slice
is normalised on the flank grid so that it removes exactly P(xi) |vs| dt (the node quadrature of a
band of >= 4 nodes errs by < 1e-3 otherwise; at the path ends part of a band can lie off the
active profile, whose volume stays on it).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BandSamples:
    """FE pressure bands of the sampled pairs, sorted by their position ``xi_mm``.

    ``centre_mm``: pressure centroid in the pair's tangent coordinate; ``u_mm``: common grid of the
    coordinate relative to the centre; ``shape``: (samples, len(u_mm)) pressure [MPa] on it."""

    xi_mm: np.ndarray
    centre_mm: np.ndarray
    u_mm: np.ndarray
    shape: np.ndarray
    half_width_mm: np.ndarray
    signs: tuple = (1.0, 1.0)


def band_samples(xi, t_list, p_list, half_widths, signs=(1.0, 1.0), n_u: int = 257,
                 elliptic: bool = False) -> BandSamples:
    """Centre every sampled pair's FE pressure p(t) on its centroid and resample it on one common grid.

    ``elliptic``: the band of each sample is the elliptic (Hertz) profile of the same centroid and the
    same second moment (half width b_e = 2 sqrt(var)) instead of the FE profile itself: the envelope
    that moves with the contact, without the pressure features a worn flank fixes at its own points
    (``deposit="band"`` of ``FEMeshWear``; docs/fe_wear.md)."""
    xi = np.asarray(xi, dtype=float)
    order = np.argsort(xi)
    cents, spans, widths = [], [], []
    for t, p in zip(t_list, p_list):
        p = np.clip(np.asarray(p, dtype=float), 0.0, None)
        t = np.asarray(t, dtype=float)
        tot = float(p.sum())
        c = float(np.sum(p * t) / tot) if tot > 0 else 0.0
        cents.append(c)
        widths.append(2.0 * float(np.sqrt(np.sum(p * (t - c) ** 2) / tot)) if tot > 0 else 0.0)
        on = p > 0
        spans.append(float(np.max(np.abs(t[on] - c))) if np.any(on) else 0.0)
    half = max(max(spans + (widths if elliptic else [])) * 1.05, 1e-9)
    u = np.linspace(-half, half, n_u)
    # a contact on one FE vertex has no second moment: its band is two steps of the common grid wide (the
    # slice must still deposit its volume, which the sweep's normalisation needs a non-zero profile for)
    floor = 2.0 * (u[1] - u[0])
    shape = np.zeros((len(t_list), n_u))
    for j, (t, p) in enumerate(zip(t_list, p_list)):
        if elliptic:
            shape[j] = np.sqrt(np.clip(1.0 - (u / max(widths[j], floor)) ** 2, 0.0, None)) * float(np.max(p))
        else:
            shape[j] = np.interp(u, np.asarray(t) - cents[j], np.clip(p, 0.0, None), left=0.0, right=0.0)
    return BandSamples(xi[order], np.array(cents)[order], u, shape[order], np.asarray(half_widths)[order],
                       tuple(float(x) for x in signs))


def _brackets(xq: np.ndarray, xs: np.ndarray, cuts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each traverse point: the two samples it is blended from (same zone of constant pair count)
    and the weight of the second; outside a zone's samples the nearest sample of that zone (constant)."""
    zone_q = np.searchsorted(cuts, xq, side="right")
    zone_s = np.searchsorted(cuts, xs, side="right")
    lo = np.zeros(xq.size, dtype=int)
    hi = np.zeros(xq.size, dtype=int)
    w = np.zeros(xq.size)
    for z in np.unique(zone_q):
        mq = zone_q == z
        idx = np.flatnonzero(zone_s == z)
        if idx.size == 0:            # no sample in this zone (very few positions): nearest overall
            near = np.abs(xq[mq, None] - xs[None, :]).argmin(axis=1)
            lo[mq] = hi[mq] = near
            continue
        xz = xs[idx]
        k = np.clip(np.searchsorted(xz, xq[mq]) - 1, 0, max(idx.size - 2, 0))
        if idx.size == 1:
            lo[mq] = hi[mq] = idx[0]
            continue
        a, b = xz[k], xz[k + 1]
        lo[mq], hi[mq] = idx[k], idx[k + 1]
        w[mq] = np.clip((xq[mq] - a) / (b - a), 0.0, 1.0)
    return lo, hi, w


def traverse_grid(geom, step_mm: float) -> tuple[np.ndarray, np.ndarray]:
    """Traverse points (uniform at <= ``step_mm``, plus the zone cuts and the pitch point, where the
    load steps or |vs| kinks) and their trapezoid weights in xi."""
    n = int(np.ceil(geom.path_length_mm / step_mm)) + 1
    pb = geom.base_pitch_mm
    extra = [geom.xi_end_mm - pb, geom.xi_start_mm + pb, geom.xi_pitch_mm]
    x = np.linspace(geom.xi_start_mm, geom.xi_end_mm, n)
    x = np.unique(np.concatenate([x, [e for e in extra if geom.xi_start_mm < e < geom.xi_end_mm]]))
    return x, trapezoid_weights(x)


def trapezoid_weights(s: np.ndarray) -> np.ndarray:
    """Trapezoid-rule weights of the sorted points ``s``: sum(w f) = integral of the linear interpolant."""
    w = np.zeros_like(s)
    d = np.diff(s)
    w[:-1] += 0.5 * d
    w[1:] += 0.5 * d
    return w


def _sweep(node_s: np.ndarray, centre_s: np.ndarray, sign: float, bands: BandSamples, lo, hi, w,
           flux: np.ndarray, chunk: int = 256) -> np.ndarray:
    """Depth per mesh on one flank grid: sum over traverse slices q of the slice's band at the
    nodes (t_n - c_q), normalised to remove ``flux[q]`` = P_q |vs_q| dt_q from the flank."""
    u = bands.u_mm
    du = u[1] - u[0]
    wn = trapezoid_weights(node_s)
    out = np.zeros(node_s.size)
    for q0 in range(0, flux.size, chunk):
        sl = slice(q0, q0 + chunk)
        f = flux[sl]
        if not np.any(f > 0):
            continue
        c = (1.0 - w[sl]) * bands.centre_mm[lo[sl]] + w[sl] * bands.centre_mm[hi[sl]]
        shape = (1.0 - w[sl, None]) * bands.shape[lo[sl]] + w[sl, None] * bands.shape[hi[sl]]
        # node n relative to the slice's contact centre, in units of the common grid
        rel = (sign * (node_s[None, :] - centre_s[sl, None]) - c[:, None] - u[0]) / du
        i = np.floor(rel).astype(int)
        frac = rel - i
        inside = (i >= 0) & (i < u.size - 1)
        ic = np.clip(i, 0, u.size - 2)
        rows = np.arange(f.size)[:, None]
        val = np.where(inside, (1.0 - frac) * shape[rows, ic] + frac * shape[rows, ic + 1], 0.0)
        integ = val @ wn
        scale = np.where(integ > 0, f / np.where(integ > 0, integ, 1.0), 0.0)
        out += scale @ val
    return out


def contact_following_rates(geom, omega1_rad_s: float, grids, bands: BandSamples, load_at,
                            step_mm: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Wear depth per mesh (kD = 1) on both flank grids from the FE bands swept along the path.

    ``load_at(xi)``: the pair load curve P(xi) [N/mm]; ``step_mm``: traverse step (default: the
    contact moves <= 1/8 of the narrowest sampled FE half width along either flank per step)."""
    g1, g2 = grids
    signs = bands.signs
    if step_mm is None:
        # the narrowest band of a pair that carries load (a pair just touching at an entry has b -> 0, which
        # would refine the traverse without bound): half widths below 1/10 of the median are not resolved
        hw = bands.half_width_mm[bands.half_width_mm > 0]
        hw = hw[hw >= 0.1 * np.median(hw)] if hw.size else hw
        b_min = float(np.min(hw)) if hw.size else geom.path_length_mm / 400
        rate_max = max(geom.xi_end_mm / geom.rb1_mm,
                       float(np.max(geom.rho2_mm(np.array([geom.xi_start_mm, geom.xi_end_mm])))) / geom.rb2_mm)
        step_mm = min(b_min / 8.0 / rate_max, geom.path_length_mm / 200)
    xq, wq = traverse_grid(geom, step_mm)
    pb = geom.base_pitch_mm
    cuts = np.sort(np.array([geom.xi_start_mm, geom.xi_end_mm - pb, geom.xi_start_mm + pb, geom.xi_end_mm]))
    lo, hi, w = _brackets(xq, bands.xi_mm, cuts)
    rho2 = np.asarray(geom.rho2_mm(xq), dtype=float)
    vs = omega1_rad_s * (xq - geom.speed_ratio * rho2)
    flux = np.clip(load_at(xq), 0.0, None) * np.abs(vs) * wq / (geom.rb1_mm * omega1_rad_s)
    s1c = xq ** 2 / (2.0 * geom.rb1_mm)
    s2c = rho2 ** 2 / (2.0 * geom.rb2_mm)
    rate1 = _sweep(g1.s_mm, s1c, signs[0], bands, lo, hi, w, flux)
    rate2 = _sweep(g2.s_mm, s2c, signs[1], bands, lo, hi, w, flux)
    return rate1, rate2


def archard_volume_per_mesh(geom, omega1_rad_s: float, load_at, n: int = 200001) -> float:
    """kD = 1 reference: integral(P |v1 - v2| dt) over one mesh by a fine trapezoid [N/mm * mm]."""
    x = np.linspace(geom.xi_start_mm, geom.xi_end_mm, n)
    vs = np.abs(omega1_rad_s * (x - geom.speed_ratio * geom.rho2_mm(x)))
    f = load_at(x) * vs
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(x)) / (geom.rb1_mm * omega1_rad_s))


def centroid_point_rates(geom, omega1_rad_s: float, grids, bands: BandSamples, load_at,
                         n_traverse: int = 2001) -> tuple[np.ndarray, np.ndarray]:
    """The first contact-following deposit (kept for the comparison in docs/fe_wear.md): each traverse
    interval's volume P |vs| dt spread over the arc its FE pressure CENTROID sweeps (a point deposit at
    the moving contact centre, interpolated linearly between the samples), not the band."""
    from lifepredict.gears.wear import _deposit

    g1, g2 = grids
    xq = np.linspace(geom.xi_start_mm, geom.xi_end_mm, n_traverse)
    c = np.interp(xq, bands.xi_mm, bands.centre_mm)
    rho2 = np.asarray(geom.rho2_mm(xq), dtype=float)
    flux = np.clip(load_at(xq), 0.0, None) * np.abs(omega1_rad_s * (xq - geom.speed_ratio * rho2))
    vol = 0.5 * (flux[:-1] + flux[1:]) * np.diff(xq) / (geom.rb1_mm * omega1_rad_s)
    s1 = xq ** 2 / (2.0 * geom.rb1_mm) + bands.signs[0] * c
    s2 = rho2 ** 2 / (2.0 * geom.rb2_mm) + bands.signs[1] * c
    return _deposit(s1, vol, g1), _deposit(s2, vol, g2)
