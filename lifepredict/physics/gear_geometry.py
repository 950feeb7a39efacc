"""Involute spur geometry, pure (numbers in, numbers out; docs/gears.md, theory §8.1).

The one copy of the involute relations, used by fem's tooth meshes and tooth-pair contact
(fem/gear_mesh.py, fem/tooth_contact.py) and by lifepredict.gears (scenes, path of contact).
Module m, reference pressure angle alpha [rad], teeth z, profile shift coefficient x
(KHK sign convention for a ring: its addendum is (1 - x) m):
  inv(a) = tan(a) - a,  r = m z / 2,  rb = r cos(alpha),  p_b = pi m cos(alpha),
  tooth thickness (external) / space width (ring) at r:  s = m (pi/2 + 2 x tan(alpha)),
  half angular tooth thickness at R >= rb:  psi(R) = s/(2 r) + inv(alpha) - inv(alpha_R),
  alpha_R = acos(rb/R) (ring tooth: pi/z - psi(R)),
  external pair: inv(alpha_w) = inv(alpha) + 2 tan(alpha) (x1 + x2)/(z1 + z2),
                 a_w = m (z1 + z2) cos(alpha) / (2 cos(alpha_w)),
  internal pair: the same with z2 - z1 and x2 - x1.
Path of contact (coordinate xi along the line of action from T1, the tangent point on the
base circle of the external gear 1): T1T2 = a_w sin(alpha_w), rho1 = xi,
rho2 = T1T2 - xi (external) or xi + T1T2 (ring), 1/R = 1/rho1 +- 1/rho2.

Scalars go through ``math`` (as the gear scenes always did), arrays through numpy.
"""
from __future__ import annotations

import math

import numpy as np

from lifepredict.errors import InputError


def involute(angle_rad):
    """inv(a) = tan(a) - a (a float or an array)."""
    if isinstance(angle_rad, (int, float)) and not isinstance(angle_rad, np.generic):
        return math.tan(angle_rad) - angle_rad
    return np.tan(angle_rad) - angle_rad


def inverse_involute(value: float) -> float:
    """alpha with inv(alpha) = value (Newton from a cube-root start, converges in a few steps)."""
    if value < 0:
        raise InputError(f"operating pressure angle does not exist (inv alpha_w = {value:.3g} < 0): "
                         "reduce the negative profile shift")
    a = (3.0 * value) ** (1.0 / 3.0) if value > 0 else 0.0
    for _ in range(50):
        f = math.tan(a) - a - value
        da = f / math.tan(a) ** 2 if a > 0 else 0.0
        a -= da
        if abs(da) < 1e-15:
            break
    return a


def pitch_radius_mm(module_mm: float, teeth: int) -> float:
    """r = m z / 2."""
    return module_mm * teeth / 2.0


def base_radius_mm(module_mm: float, teeth: int, alpha_rad: float) -> float:
    """rb = r cos(alpha)."""
    return pitch_radius_mm(module_mm, teeth) * math.cos(alpha_rad)


def base_pitch_mm(module_mm: float, alpha_rad: float) -> float:
    """p_b = pi m cos(alpha)."""
    return math.pi * module_mm * math.cos(alpha_rad)


def tip_radius_mm(module_mm: float, teeth: int, profile_shift: float, internal: bool = False) -> float:
    """ra = r + m (1 + x) (external), r - m (1 - x) (ring; no tip shortening)."""
    r = pitch_radius_mm(module_mm, teeth)
    m, x = module_mm, profile_shift
    return r - m * (1.0 - x) if internal else r + m * (1.0 + x)


def undercut_min_shift(teeth: int, alpha_rad: float) -> float:
    """Smallest profile shift without undercut by the generating rack: x >= 1 - z sin^2(alpha)/2."""
    return 1.0 - teeth * math.sin(alpha_rad) ** 2 / 2.0


def reference_thickness_mm(module_mm: float, profile_shift: float, alpha_rad: float) -> float:
    """Tooth thickness (external) or space width (ring) at the reference circle: m (pi/2 + 2 x tan(alpha))."""
    return module_mm * (math.pi / 2.0 + 2.0 * profile_shift * math.tan(alpha_rad))


def half_tooth_angle(radius_mm, module_mm: float, teeth: int, profile_shift: float, alpha_rad: float,
                     internal: bool = False):
    """Half angular tooth thickness psi(R) on the involute at radius R (R >= rb; array in, array out)."""
    r_ref = pitch_radius_mm(module_mm, teeth)
    rb = base_radius_mm(module_mm, teeth, alpha_rad)
    r = np.asarray(radius_mm, dtype=float)
    a_r = np.arccos(np.clip(rb / r, -1.0, 1.0))
    psi_s = (reference_thickness_mm(module_mm, profile_shift, alpha_rad) / (2.0 * r_ref)
             + involute(alpha_rad) - involute(a_r))
    return math.pi / teeth - psi_s if internal else psi_s


def operating_mesh(module_mm: float, z1: int, z2: int, x1: float, x2: float, alpha_rad: float,
                   internal: bool = False) -> tuple[float, float]:
    """(alpha_w [rad], a_w [mm]): operating pressure angle and centre distance of the pair."""
    dz, sx = (z2 - z1, x2 - x1) if internal else (z1 + z2, x1 + x2)
    inv_w = involute(alpha_rad) + 2.0 * math.tan(alpha_rad) * sx / dz
    alpha_w = inverse_involute(inv_w)
    return alpha_w, module_mm * dz * math.cos(alpha_rad) / (2.0 * math.cos(alpha_w))


def line_of_action_mm(center_distance_mm: float, alpha_w_rad: float) -> float:
    """T1T2 = a_w sin(alpha_w)."""
    return center_distance_mm * math.sin(alpha_w_rad)


def pitch_point_xi_mm(rb1_mm: float, alpha_w_rad: float) -> float:
    """Pitch point C: rho1 = rb1 tan(alpha_w)."""
    return rb1_mm * math.tan(alpha_w_rad)


def contact_start_xi_mm(ra2_mm: float, rb2_mm: float, line_length_mm: float, internal: bool = False) -> float:
    """Start of active contact A (tip of gear 2 meets flank 1), from T1."""
    rho2_tip = math.sqrt(max(ra2_mm**2 - rb2_mm**2, 0.0))
    return rho2_tip - line_length_mm if internal else line_length_mm - rho2_tip


def contact_end_xi_mm(ra1_mm: float, rb1_mm: float) -> float:
    """End of active contact E (tip of gear 1 leaves flank 2), from T1."""
    return math.sqrt(max(ra1_mm**2 - rb1_mm**2, 0.0))


#: narrowest zone of constant pair count that ``mesh_positions_mm`` gives a position of its own, per base pitch
#: (1e-6 p_b: far below any contact band, far above the 1e-12 path length the pair engagement allows)
ZONE_MIN_PITCH = 1e-6


def pair_count_cuts_mm(xi_start_mm: float, xi_end_mm: float, base_pitch_mm: float) -> np.ndarray:
    """Traverse positions of one pair where the number of engaged pairs changes, with the path ends, sorted.

    While the pair's contact is at xi, the pair k pitches ahead is at xi + k p_b and the one behind at
    xi - k p_b: a neighbour enters at xi_A + k p_b and leaves at xi_E - k p_b, for every k >= 1 inside the path
    (k = 1 only below a contact ratio of 2; 1 and 2 up to 3). Between two cuts the count is constant. A cut
    within ``ZONE_MIN_PITCH`` p_b of a path end is the round-off of a whole contact ratio, not a zone."""
    pb = base_pitch_mm
    k = np.arange(1, int(math.floor((xi_end_mm - xi_start_mm) / pb)) + 1)
    inner = np.concatenate([xi_start_mm + k * pb, xi_end_mm - k * pb])
    keep = (inner > xi_start_mm + ZONE_MIN_PITCH * pb) & (inner < xi_end_mm - ZONE_MIN_PITCH * pb)
    return np.unique(np.concatenate([[xi_start_mm, xi_end_mm], inner[keep]]))


def mesh_positions_mm(xi_start_mm: float, xi_end_mm: float, base_pitch_mm: float, n: int) -> np.ndarray:
    """``n`` mesh positions over one base pitch, at xi_A + (j + 1/2) p_b / n, with every zone of constant pair
    count sampled.

    Over one base pitch from xi_A the reference pair sees ceil(eps) pairs on [0, f p_b) and floor(eps) on
    [f p_b, p_b) (eps the contact ratio, f its fraction): every zone of the path between two changes of the pair
    count (``pair_count_cuts_mm``) is one of these two shifted by whole pitches, and holds the positions of
    its copy. A copy narrower than the spacing can hold none: its zone would then have no FE sample and take
    the load of its neighbours, whose pair count differs (a single-contact zone of 0.04 p_b at eps = 1.96 read
    at 0.6 of its load). The position nearest to such a copy moves to its middle. A copy narrower than ``ZONE_MIN_PITCH`` p_b is the round-off of a whole
    contact ratio, not a zone: a position there would sit on a path end (a tooth tip edge)."""
    u = (np.arange(n) + 0.5) / n
    eps = (xi_end_mm - xi_start_mm) / base_pitch_mm
    f = eps - math.floor(eps)
    if ZONE_MIN_PITCH <= f <= 1.0 - ZONE_MIN_PITCH:
        for lo, hi in ((0.0, f), (f, 1.0)):
            if not np.any((u >= lo) & (u < hi)):
                u[int(np.argmin(np.maximum(lo - u, u - hi)))] = 0.5 * (lo + hi)
    return xi_start_mm + u * base_pitch_mm


def mating_radius_mm(xi_mm, line_length_mm: float, internal: bool = False):
    """rho2 at line-of-action position xi: T1T2 - xi (external), xi + T1T2 (ring, concave)."""
    return xi_mm + line_length_mm if internal else line_length_mm - xi_mm


def equivalent_radius_mm(rho1_mm, rho2_mm, internal: bool = False):
    """1/R = 1/rho1 + 1/rho2 (external) or 1/rho1 - 1/rho2 (internal, concave ring flank)."""
    return rho1_mm * rho2_mm / (rho2_mm - rho1_mm) if internal else rho1_mm * rho2_mm / (rho1_mm + rho2_mm)


def involute_points(center, rb_mm: float, tau0_rad: float, roll):
    """Points (2 x N) of the involute of the base circle (centre ``center``, radius rb) unwound along the
    counter-clockwise tangent: at roll parameter u the tangent point is at polar angle tau0 - u and the
    point lies rb u further along the tangent (radius of curvature rb u)."""
    tau = tau0_rad - roll
    return center[:, None] + rb_mm * np.array([np.cos(tau) - roll * np.sin(tau), np.sin(tau) + roll * np.cos(tau)])
