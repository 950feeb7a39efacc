"""A campaign's kD(p, v) law in the FE flank wear (issue 20): the nominal deposit's rate of each flank node
times kD(p, v)/k0 at its contact, p the band mean pressure P/(2 b) of the FE pair load P on its Hertz half
width b (the fast model's definition), v the sliding speed.

On the textbook steel pair with 6 positions (the FE fixture of test_gear_fe_wear.py):
* a law with a = b = 0 is the constant kD: the rates equal the law-free pass to 1e-12 (a factor that is
  1.0 exactly; 1e-12 leaves room for nothing but a different summation);
* a law with a, b != 0 against the hand integration of Archard's volume on one flank,
  integral kD(p, v)/k0 P |v1 - v2| dt over the traverse with the FE pass's own load curve (b from
  Johnson's line contact, b = sqrt(4 P R / (pi Ec)), written out here), by a fine trapezoid in xi
  (200 001 points), independent of the flank grid the FE deposits on.
"""
from __future__ import annotations

import numpy as np
import pytest

from lifepredict.calibration.campaign import PowerLaw
from lifepredict.gears.fe_wear import FEMeshWear
from lifepredict.gears.geometry import load_scene
from tests.test_gear_fe_wear import STEEL_PAIR, flank_volume

ZERO = PowerLaw(k0=1.0, a=0.0, b=0.0, p0_mpa=700.0, v0_mm_s=300.0)
LAW = PowerLaw(k0=1.0, a=-0.4, b=0.5, p0_mpa=700.0, v0_mm_s=300.0)


@pytest.fixture(scope="module")
def fw():
    scene = load_scene(STEEL_PAIR)
    return FEMeshWear(scene, scene.stages[0], n_positions=6, zone=1.6, mesh_size=0.15, deposit="nominal")


@pytest.fixture(scope="module")
def passes(fw):
    n = fw.grids[0].s_mm.size
    z = np.zeros(n)
    out = {}
    for name, law in (("const", None), ("zero", ZERO.factor), ("law", LAW.factor)):
        fw.kd_law = law
        out[name] = fw.mesh_pass(z, z)
    fw.kd_law = None
    return out


def test_a_law_with_zero_exponents_is_the_constant_kd(passes):
    for f in ("rate1", "rate2"):
        a, b = getattr(passes["zero"], f), getattr(passes["const"], f)
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * np.max(b))


def test_law_volume_on_one_flank_against_the_hand_integration(fw, passes):
    mp, g, st = passes["law"], fw.geom, fw.stage
    x = np.linspace(g.xi_start_mm, g.xi_end_mm, 200001)
    load = mp.load_at(x)
    b = np.sqrt(4.0 * load * g.equivalent_radius_mm(x) / (np.pi * st.ec_mpa))     # Johnson eq. 4.45
    vs = np.abs(st.omega1_rad_s * (x - g.speed_ratio * g.rho2_mm(x)))
    on = (load > 0) & (vs > 0) & (b > 0)
    k = np.where(on, LAW.factor(np.where(on, load / (2 * b), 1.0), np.where(on, vs, 1.0)), 0.0)
    f = k * load * vs
    hand = float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(x))) / (g.rb1_mm * st.omega1_rad_s)
    got = flank_volume(mp.rate1, fw.grids[0])
    # 1e-3: the flank grid's trapezoid across the load steps where a pair enters or leaves is off by at most
    # a cell's share of the step (1/480 of the flank, the 481-node grid), and the piecewise-linear load curve
    # resolves the steps to a fraction of a cell (measured: 7e-5 with the law, 1.9e-4 at constant kD
    # against volume_per_mesh)
    assert got == pytest.approx(hand, rel=1e-3)
    # and the law is not a constant factor: the node ratio law / constant spreads along the flank
    c = passes["const"].rate1
    r = mp.rate1[c > 1e-3 * c.max()] / c[c > 1e-3 * c.max()]
    assert np.ptp(r) > 0.1


def test_fe_life_with_a_zero_exponent_law_at_twice_the_kd_is_half(fw):
    """Through the FE cycle jumps (simulate_fe_wear): a law kD = 2 kd (a = b = 0) halves the life. Eq. 8.26:
    h(N; kD) = H(kD N), and the jumps see kD only as kD dN (the implicit load sharing's kD dN, the first jump
    2 % of the allowable at the peak rate), so the jump sequence in kD N is the same and a factor 2 is exact
    in binary: round-off only (1e-9)."""
    from lifepredict.gears.fe_wear import simulate_fe_wear

    scene, st, kd = fw.scene, fw.stage, 1e-6
    fw.kd_law = None
    const = simulate_fe_wear(scene, st, kd, 0.002, model=fw)
    fw.kd_law = ZERO.factor
    try:
        law = simulate_fe_wear(scene, st, 2 * kd, 0.002, model=fw)
    finally:
        fw.kd_law = None
    assert law.life_revolutions == pytest.approx(0.5 * const.life_revolutions, rel=1e-9)
