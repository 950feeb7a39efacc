"""Coulomb friction in gross sliding: normal-tangential coupling and the leading-edge shift.

Reference (independent closed form): 2D sliding contact of dissimilar elastic cylinders,
Johnson, Contact Mechanics (1985) sec. 7.2. With q = mu*p the gap condition is
  (1/pi) PV int p(s)/(x-s) ds - mu*beta*p(x) = E* x / (2R),
beta the Dundurs parameter (body 1 = disc, body 2 = pin sliding in +x). Its bounded solution is
  p = A (1+t)^(1/2-g) (1-t)^(1/2+g),  t = (x-e)/c,  tan(pi g) = mu*beta,
  c = b_H / sqrt(1-4g^2),  e = -2 g c,  A = E* c cos(pi g) / (2R)
(b_H the Hertz half width; the identity H[w] - tan(pi g) w = (t-2g)/cos(pi g) for this w is the
classical finite-Hilbert result; for g = 0 it reduces to Hertz).
"""
import math

import numpy as np
import pytest
from scipy.integrate import quad

from fem.scenes import build_cylinder_2d, build_pin_on_disc_3d
from lifepredict.physics.materials import Material, effective_modulus_mpa, get_material

STEEL = get_material("steel")
PTFE = get_material("ptfe")
WC = get_material("wc")
# a compressible compliant disc (nu = 0.1) against WC makes |beta| ~ 0.43: a large, clear shift
SOFT = Material("soft-compressible", 10e3, 0.1)


def dundurs_beta(disc: Material, pin: Material) -> float:
    g = lambda m: m.e_mpa / (2 * (1 + m.nu))  # noqa: E731
    num = (1 - 2 * disc.nu) / g(disc) - (1 - 2 * pin.nu) / g(pin)
    den = (1 - pin.nu) / g(pin) + (1 - disc.nu) / g(disc)
    return 0.5 * num / den


def sliding_solution(load, radius, pin, disc, mu):
    ec = effective_modulus_mpa(pin, disc)
    gam = math.atan(mu * dundurs_beta(disc, pin)) / math.pi
    b_h = math.sqrt(4 * load * radius / (math.pi * ec))
    c = b_h / math.sqrt(1 - 4 * gam**2)
    e = -2 * gam * c
    amp = ec * c * math.cos(math.pi * gam) / (2 * radius)

    def p(x):
        t = np.clip((np.asarray(x, float) - e) / c, -1, 1)
        return amp * (1 + t) ** (0.5 - gam) * (1 - t) ** (0.5 + gam)

    centroid = quad(lambda s: s * p(s), e - c, e + c)[0] / quad(p, e - c, e + c)[0]
    return gam, c, e, p, centroid


def test_closed_form_balances_the_load():
    """The reference itself: integral of p equals the load (guards the constants above)."""
    gam, c, e, p, _ = sliding_solution(1.0, 5.0, WC, SOFT, 0.5)
    assert quad(p, e - c, e + c)[0] == pytest.approx(1.0, rel=1e-6)
    assert gam > 0.05


@pytest.mark.parametrize("pin,disc", [(WC, SOFT), (SOFT, WC), (PTFE, STEEL)])
def test_dissimilar_sliding_matches_johnson(pin, disc):
    load, radius, mu = 1.0, 5.0, 0.5
    sc = build_cylinder_2d(load, radius, pin, disc, mesh_size=0.05, friction=mu)
    res = sc.model.solve(load)
    gam, c, e, p, centroid = sliding_solution(load, radius, pin, disc, mu)
    x = sc.model.lateral_mm[:, 0]
    fe_centroid = float(np.sum(x * res.nodal_force_n) / np.sum(res.nodal_force_n))
    print(f"\n{pin.name} on {disc.name}, mu {mu}: beta {dundurs_beta(disc, pin):+.4f}, gamma {gam:+.4f}; "
          f"centre of pressure / b_H: FE {fe_centroid / sc.hertz.b_mm:+.5f}, Johnson {centroid / sc.hertz.b_mm:+.5f}; "
          f"edges / b_H: FE ({res.contact_edges_mm[0] / sc.hertz.b_mm:+.4f}, {res.contact_edges_mm[1] / sc.hertz.b_mm:+.4f})"
          f", Johnson ({(e - c) / sc.hertz.b_mm:+.4f}, {(e + c) / sc.hertz.b_mm:+.4f})")
    # centre of pressure: FE vs closed form within 2 % of the shift + 0.002 c (measured 0.6 %
    # for WC/soft, from the 100 b clamped block); the sign is the physics: a soft pin shifts the
    # pressure forward (+x, leading edge), a soft disc backward.
    assert np.sign(fe_centroid) == np.sign(centroid)
    assert fe_centroid == pytest.approx(centroid, rel=0.02, abs=0.002 * c)
    left, right = res.contact_edges_mm
    # contact edges within half a node spacing (h/2 = 0.025 b) of e -/+ c
    assert left == pytest.approx(e - c, abs=0.025 * c)
    assert right == pytest.approx(e + c, abs=0.025 * c)
    # pressure inside (|t| < 0.8, away from the square-root edges) within 1 % of p_max
    t = (res.profile_x_mm - e) / c
    inside = np.abs(t) < 0.8
    err = np.max(np.abs(res.profile_pressure_mpa[inside] - p(res.profile_x_mm[inside])))
    assert err < 0.01 * p(e + c * (-2 * gam))


def test_identical_materials_no_shift_in_half_space():
    """beta = 0: no coupling. With flat mirror-image blocks the FE shift vanishes to round-off."""
    sc = build_cylinder_2d(1.0, 5.0, STEEL, STEEL, mesh_size=0.1, friction=1.0)
    res = sc.model.solve(1.0)
    x = sc.model.lateral_mm[:, 0]
    shift = float(np.sum(x * res.nodal_force_n) / np.sum(res.nodal_force_n))
    assert abs(shift) < 1e-6 * sc.hertz.b_mm


def test_seed_steel_case_leading_edge():
    """theory §6.3: steel on steel (207 GPa, 0.29), RP = 1.5 mm, FN = 4.5 N, mu = 0.5, 0.75, 1 on the
    3D test rig (pin tip 0.675 mm wide and high, top parallel and held; disc slice 1 mm thick,
    bottom fixed), compared with the seed's +60 % (leading) / -80 % (trailing edge) at mu = 1.

    Reference: identical elastic half-spaces have no normal-tangential coupling (Dundurs beta = 0;
    the mirror-image half-space models give exactly zero shift, test above and in test_fem_hertz), so
    any deviation here is a finite-body effect and must be small: bounded by 1 % of p0_max. Friction
    enters the contact system linearly (g = b - delta + (C_nn + mu C_nt) f), so to first order the
    deviation is proportional to mu and odd in x; both are asserted. Measured: ~0.23 % of p0_max at
    x = +-0.75 a for mu = 1 (relative to the local frictionless pressure: +-0.3 %), pressure moving
    toward the leading edge (+x) as in the seed, but two orders of magnitude smaller than its
    +60 % / -80 % (docs/fe_contact.md discusses why)."""
    sc = build_pin_on_disc_3d(4.5, 1.5, STEEL, STEEL, far_field="clamped", mesh_size=0.25)
    a = sc.hertz.a_mm
    p0 = sc.model.solve(4.5, friction=0.0)
    assert p0.max_pressure_mpa == pytest.approx(sc.hertz.p_max_mpa, rel=0.01)
    x = p0.profile_x_mm / a
    lead, trail = np.argmin(np.abs(x - 0.75)), np.argmin(np.abs(x + 0.75))
    print(f"\ntheory §6.3 steel/steel rig, deviation from frictionless (seed at mu = 1: +60 % leading, -80 % trailing)")
    print(f"{'mu':>5} {'lead x/a':>8} {'dp/p0(x)':>9} {'dp/p0max':>9} {'trail x/a':>9} {'dp/p0(x)':>9} "
          f"{'dp/p0max':>9} {'centroid/a':>10}")
    per_mu = []
    for mu in (0.5, 0.75, 1.0):
        r = sc.model.solve(4.5, friction=mu)
        assert r.total_force_n == pytest.approx(4.5, rel=1e-12)
        dp = r.profile_pressure_mpa - p0.profile_pressure_mpa
        dev = dp / p0.max_pressure_mpa
        centroid = float(np.sum(sc.model.lateral_mm[:, 0] * r.nodal_force_n) / np.sum(r.nodal_force_n)) / a
        print(f"{mu:5.2f} {x[lead]:8.2f} {dp[lead] / p0.profile_pressure_mpa[lead]:+9.4f} {dev[lead]:+9.4f} "
              f"{x[trail]:9.2f} {dp[trail] / p0.profile_pressure_mpa[trail]:+9.4f} {dev[trail]:+9.4f} "
              f"{centroid:+10.2e}")
        inside = np.abs(x) < 1.0
        assert np.max(np.abs(dev[inside])) < 0.01
        # odd in x (first order in mu): the trailing change mirrors the leading one
        assert dev[trail] == pytest.approx(-dev[lead], rel=0.1)
        per_mu.append(dev[inside] / mu)
    # proportional to mu: the deviation per unit mu is the same for the three coefficients
    scale = np.max(np.abs(per_mu[-1]))
    assert scale > 0
    for d in per_mu[:-1]:
        assert np.max(np.abs(d - per_mu[-1])) < 0.05 * scale
