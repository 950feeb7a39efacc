"""Involute spur mesh: path of contact kinematics, load sharing and Hertz loads.

The application builds a ``MeshGeometry`` from a gear scene (``lifepredict.gears.geometry``)
and hands it here. The geometry formulas are those of ``lifepredict.physics.gear_geometry``
(shared with fem's tooth meshes), the Hertz half width is ``physics.hertz.line_half_width_mm``.

Coordinates. ``xi_mm`` is the position along the line of action measured from T1,
the tangent point of the line of action on the base circle of gear 1 (the
pinion / sun / planet: always the external gear of the pair). The radius of
curvature of flank 1 at the contact is rho1 = xi; of flank 2 it is
rho2 = T1T2 - xi for an external mesh and rho2 = xi + T1T2 for an internal one
(ring: the concave flank's curvature centre T2 lies behind T1), with
T1T2 = a_w sin(alpha_w).

Kinematics in the frame where both gear axes are fixed (for a planetary stage:
the carrier frame, which leaves sliding and rolling velocities unchanged because
both bodies share the same frame velocity at the contact point):
  v1 = omega1 * rho1, v2 = omega2 * rho2, omega2 = omega1 * rb1/rb2
  (rolling velocities of each flank relative to the moving contact point),
  sliding velocity vs = v1 - v2, zero at the pitch point (rho1/rho2 = rb1/rb2).
Flodin & Andersson (1997): a flank point passes through the Hertz band of width
2 b_H at speed v_i and slides s_i = 2 b_H |v1 - v2| / v_i on the mating flank per
mesh. Local Archard (eq. 2.35 / 3.5) integrated across the band gives a wear
depth per mesh of kD * integral(p dx) * |vs| / v_i = kD * P' * |vs| / v_i, i.e.
kD * p_mean * s_i with p_mean = P'/(2 b_H) (exact for the elliptic Hertz
distribution; using p_max instead would overstate wear by 4/pi).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lifepredict.errors import InputError, require_positive
from lifepredict.physics import gear_geometry as gg
from lifepredict.physics.hertz import line_half_width_mm


@dataclass(frozen=True)
class MeshGeometry:
    """Operating geometry of one spur mesh (lengths in mm, angles in rad).

    Gear 1 is always external; ``internal`` marks gear 2 as an internal (ring) gear.
    ``ra2_mm`` is the tip radius of gear 2 (for a ring: the radius of its tooth tips,
    which is smaller than its pitch radius).
    """

    rb1_mm: float
    rb2_mm: float
    ra1_mm: float
    ra2_mm: float
    center_distance_mm: float
    operating_pressure_angle_rad: float
    base_pitch_mm: float
    face_width_mm: float
    internal: bool = False

    def __post_init__(self):
        for name in ("rb1_mm", "rb2_mm", "ra1_mm", "ra2_mm", "center_distance_mm", "base_pitch_mm",
                     "face_width_mm"):
            require_positive(name, getattr(self, name), "mm")

    @property
    def line_length_mm(self) -> float:
        """T1T2 = a_w sin(alpha_w)."""
        return gg.line_of_action_mm(self.center_distance_mm, self.operating_pressure_angle_rad)

    @property
    def xi_pitch_mm(self) -> float:
        """Pitch point C: rho1 = rb1 tan(alpha_w)."""
        return gg.pitch_point_xi_mm(self.rb1_mm, self.operating_pressure_angle_rad)

    @property
    def xi_start_mm(self) -> float:
        """Start of active contact A: tip of gear 2 meets flank 1."""
        return gg.contact_start_xi_mm(self.ra2_mm, self.rb2_mm, self.line_length_mm, self.internal)

    @property
    def xi_end_mm(self) -> float:
        """End of active contact E: tip of gear 1 leaves flank 2."""
        return gg.contact_end_xi_mm(self.ra1_mm, self.rb1_mm)

    @property
    def path_length_mm(self) -> float:
        return self.xi_end_mm - self.xi_start_mm

    @property
    def contact_ratio(self) -> float:
        """Transverse contact ratio eps_alpha = g_alpha / p_b."""
        return self.path_length_mm / self.base_pitch_mm

    @property
    def speed_ratio(self) -> float:
        """|omega2/omega1| = rb1/rb2."""
        return self.rb1_mm / self.rb2_mm

    def rho2_mm(self, xi_mm):
        """Radius of curvature of flank 2 at line-of-action position xi (concave for a ring)."""
        return gg.mating_radius_mm(np.asarray(xi_mm, dtype=float), self.line_length_mm, self.internal)

    def equivalent_radius_mm(self, xi_mm):
        """1/R = 1/rho1 + 1/rho2 (external) or 1/rho1 - 1/rho2 (internal, concave ring flank)."""
        rho1 = np.asarray(xi_mm, dtype=float)
        return gg.equivalent_radius_mm(rho1, self.rho2_mm(rho1), self.internal)

    def flank_rate_mm_per_tangent(self, xi_mm):
        """d(rho_i)/dx for a shift x along the common tangent (toward tip of flank 1).

        Involute arc length s = rho^2/(2 rb) so d rho = rb dx / rho. Moving toward the
        tip of flank 1 moves toward the root of flank 2: rho2 decreases on an external
        gear and increases on a ring (its root is at the larger radius).
        """
        rho1 = np.asarray(xi_mm, dtype=float)
        rho2 = self.rho2_mm(rho1)
        d1 = self.rb1_mm / rho1
        d2 = self.rb2_mm / rho2
        return d1, (d2 if self.internal else -d2)


def friction_torque_factor(geom: MeshGeometry, xi_mm, friction: float) -> np.ndarray:
    """1 + mu s u1 of pairs at roll distances ``xi_mm`` (NaN: not engaged, factor 1): what a pair's normal
    load P_k counts for in the torque balance of the driving pinion, sum_k P_k (1 + mu s_k u1_k) = T1/rb1 = P'.

    The Coulomb friction mu P_k on the pinion flank acts along the flank tangent (normal to the line of
    action) through the contact, whose distance from the pinion axis is the roll distance rho1 = xi; it
    opposes the sliding v1 - v2 = omega1 rb1 (u1 - u2), u1 = rho1/rb1, u2 = rho2/rb2, s = sign(u1 - u2)
    (0 at the pitch point). Where the pinion's flank outruns the mate's (s = +1: its recess) friction
    takes part of the input torque and the normal load drops; where the mate's outruns it (s = -1) the
    normal load rises. The same balance closes the FE tooth pair's contact problem (fem/tooth_contact.py),
    whose pair loads tests/test_gear_friction_load.py checks this against."""
    mu = float(friction)
    if not (math.isfinite(mu) and mu >= 0.0):
        raise InputError(f"friction must be a finite number >= 0, got {friction}")
    xi = np.asarray(xi_mm, dtype=float)
    on = ~np.isnan(xi)
    p = np.where(on, xi, geom.xi_pitch_mm)
    u1, u2 = p / geom.rb1_mm, geom.rho2_mm(p) / geom.rb2_mm
    f = np.where(on, 1.0 + mu * np.sign(u1 - u2) * u1, 1.0)
    if np.any(f <= 0.0):
        raise InputError(f"friction {mu:g} locks the mesh: on its approach the friction moment mu rho1 exceeds the "
                         f"normal force's rb1 (largest roll {float(np.nanmax(u1)):.3g}); no torque is transmitted")
    return f


def load_sharing(gap_mm: np.ndarray, total_load_n_mm, stiffness_n_mm2: float,
                 factor: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Share a load per face width between simultaneous tooth pairs.

    Each pair k is a linear spring of mesh stiffness c' [N/mm per mm of face width]
    that starts to carry load once the common approach delta exceeds its initial
    separation gap_k (worn-profile clearance, NaN = pair not in contact):
    P_k = c' max(0, delta - gap_k), sum_k f_k P_k = P' with f_k the pair's factor in the torque
    balance (``friction_torque_factor``; 1 without friction). Solved in closed form by
    "water filling" over the sorted gaps; vectorised over rows.
    Returns (P_k [N/mm], delta [mm]) with P_k = 0 where gap is NaN.
    """
    g = np.atleast_2d(np.asarray(gap_mm, dtype=float))
    load = np.broadcast_to(np.asarray(total_load_n_mm, dtype=float), g.shape[:1])
    c = require_positive("mesh stiffness", stiffness_n_mm2, "N/mm^2")
    fk = np.ones_like(g) if factor is None else np.broadcast_to(np.asarray(factor, dtype=float), g.shape)
    order = np.argsort(np.where(np.isnan(g), np.inf, g), axis=1, kind="stable")
    gs = np.take_along_axis(np.where(np.isnan(g), np.inf, g), order, axis=1)
    fs = np.take_along_axis(fk, order, axis=1)
    n_active = np.sum(np.isfinite(gs), axis=1)
    if np.any(n_active == 0):
        raise InputError("load sharing: a mesh position has no tooth pair in contact (contact ratio < 1?)")
    fin = np.isfinite(gs)
    csum = np.cumsum(np.where(fin, fs * gs, 0.0), axis=1)
    m = np.cumsum(np.where(fin, fs, 0.0), axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        delta_m = (load[:, None] / c + csum) / m
    nxt = np.concatenate([gs[:, 1:], np.full((g.shape[0], 1), np.inf)], axis=1)
    j = np.arange(1, g.shape[1] + 1)
    ok = (j[None, :] <= n_active[:, None]) & (delta_m > gs) & (delta_m <= nxt)
    # exactly one m satisfies the water-filling condition per row; take the first valid one
    first = np.argmax(ok, axis=1)
    delta = delta_m[np.arange(g.shape[0]), first]
    share = c * np.clip(delta[:, None] - np.where(np.isnan(g), np.inf, g), 0.0, None)
    share = np.where(np.isnan(g), 0.0, share)
    return share, delta


@dataclass
class ContactPath:
    """Unworn mesh quantities along the path of contact for ONE tooth pair's traverse.

    Arrays share the shape of ``xi_mm``. Velocities in mm/s, pressure in MPa,
    ``load_n_mm`` is the load per unit face width this pair carries,
    ``sliding_per_mesh1_mm``/``2`` the Flodin-Andersson sliding distance per mesh
    seen by a point of flank 1 / flank 2, ``wear_per_mesh1_mm`` etc. the Archard wear
    depth per mesh divided by kD [mm per (mm^2/N)], i.e. multiply by kD.
    """

    xi_mm: np.ndarray
    rho1_mm: np.ndarray
    rho2_mm: np.ndarray
    radius1_mm: np.ndarray
    radius2_mm: np.ndarray
    equivalent_radius_mm: np.ndarray
    pairs_in_contact: np.ndarray
    load_n_mm: np.ndarray
    half_width_mm: np.ndarray
    p_max_mpa: np.ndarray
    v1_mm_s: np.ndarray
    v2_mm_s: np.ndarray
    sliding_mm_s: np.ndarray
    sliding_per_mesh1_mm: np.ndarray
    sliding_per_mesh2_mm: np.ndarray
    wear_per_mesh1_per_kd: np.ndarray
    wear_per_mesh2_per_kd: np.ndarray


def pairs_at(geom: MeshGeometry, xi_mm) -> tuple[np.ndarray, np.ndarray]:
    """Positions of all simultaneously engaged pairs: xi + k p_b for k in -3..3 (NaN if not engaged).

    Returns (positions (J, 7), offsets k). Column 3 (k = 0) is the traversing pair itself.
    """
    xi = np.atleast_1d(np.asarray(xi_mm, dtype=float))
    k = np.arange(-3, 4)
    pos = xi[:, None] + k[None, :] * geom.base_pitch_mm
    tol = 1e-12 * geom.path_length_mm
    engaged = (pos >= geom.xi_start_mm - tol) & (pos <= geom.xi_end_mm + tol)
    return np.where(engaged, pos, np.nan), k


def path_of_contact(geom: MeshGeometry, omega1_rad_s: float, load_n_mm: float, ec_mpa: float,
                    n_points: int = 201, mesh_stiffness_n_mm2: float = 2.0e4, friction: float = 0.0) -> ContactPath:
    """Unworn profiles: radii, load sharing, Hertz pressure, velocities and sliding per mesh.

    ``load_n_mm`` is the total normal load of the mesh per face width (along the line
    of action, = input torque / rb1); identical unworn pairs share it equally in the multiple
    contact zones, the torque balance with the tooth friction ``friction`` (``friction_torque_factor``).
    """
    require_positive("angular speed of gear 1", omega1_rad_s, "rad/s")
    require_positive("normal load per face width", load_n_mm, "N/mm")
    require_positive("effective modulus", ec_mpa, "MPa")
    if geom.contact_ratio <= 1.0:
        raise InputError(f"contact ratio {geom.contact_ratio:.3f} <= 1: the mesh does not transmit motion continuously")
    xi = np.linspace(geom.xi_start_mm, geom.xi_end_mm, int(n_points))
    pos, k = pairs_at(geom, xi)
    share, _ = load_sharing(np.where(np.isnan(pos), np.nan, 0.0), load_n_mm, mesh_stiffness_n_mm2,
                            friction_torque_factor(geom, pos, friction))
    q = share[:, list(k).index(0)]
    rho1 = xi
    rho2 = geom.rho2_mm(xi)
    r_eq = geom.equivalent_radius_mm(xi)
    b, p_max = hertz_line_arrays(q, r_eq, ec_mpa)
    omega2 = omega1_rad_s * geom.speed_ratio
    v1 = omega1_rad_s * rho1
    v2 = omega2 * rho2
    vs = v1 - v2
    s1 = 2.0 * b * np.abs(vs) / v1
    s2 = 2.0 * b * np.abs(vs) / v2
    w1 = q * np.abs(vs) / v1  # = p_mean * s1 ; times kD gives depth per mesh
    w2 = q * np.abs(vs) / v2
    return ContactPath(xi, rho1, rho2, np.hypot(rho1, geom.rb1_mm), np.hypot(rho2, geom.rb2_mm), r_eq,
                       np.sum(~np.isnan(pos), axis=1), q, b, p_max, v1, v2, vs, s1, s2, w1, w2)


def hertz_line_arrays(load_n_mm, radius_mm, ec_mpa: float) -> tuple[np.ndarray, np.ndarray]:
    """Vectorised ``hertz.line_contact``: half width b [mm] and p_max [MPa]; zero where unloaded.

    Same closed form (Johnson eq. 4.45, b = sqrt(4 P' R / (pi Ec)), p_max = 2 P'/(pi b));
    tests check it against ``line_contact`` point by point.
    """
    q = np.asarray(load_n_mm, dtype=float)
    r = np.asarray(radius_mm, dtype=float)
    b = line_half_width_mm(np.clip(q, 0.0, None), r, ec_mpa)
    with np.errstate(invalid="ignore", divide="ignore"):
        p = np.where(b > 0, 2.0 * q / (math.pi * np.where(b > 0, b, 1.0)), 0.0)
    return b, p
