"""A campaign's kD(p, v) law in the gear life on the fast model (issue 20 item 1): the local kD along
the flank, against a hand integration of one mesh on one flank, and through predict_life."""
import dataclasses

import numpy as np
import pytest

from lifepredict.calibration.campaign import PowerLaw, kd_law_of
from lifepredict.calibration.window import OperatingWindow, WearCalibration
from lifepredict.gears.geometry import load_gear_scene
from lifepredict.gears.life import predict_life
from lifepredict.gears.wear import flank_grids, mesh_pass

SCENE = "tests/data/spur_steel_m1_z20_40.toml"
LAW = PowerLaw(k0=1.0, a=-0.4, b=0.5, p0_mpa=300.0, v0_mm_s=500.0)


def _cell_widths(grid):
    ds = grid.s_mm[1] - grid.s_mm[0]
    w = np.full(grid.s_mm.size, ds)
    w[0] = w[-1] = 0.5 * ds          # the end nodes own half cells (wear._deposit)
    return w


def test_local_kd_law_against_a_hand_integration_of_one_mesh_on_one_flank():
    st = load_gear_scene(SCENE).stages[0]
    g = st.geometry
    grids = flank_grids(g, 241)
    zero = np.zeros(241)
    args = (g, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2, zero, zero, grids, 121)
    const = mesh_pass(*args, sharing="worn", pressure=False)
    law = mesh_pass(*args, sharing="worn", pressure=False, kd_law=LAW.factor)
    # hand: volume per face width worn off flank 1 in one mesh, int kD(p, v) q |vs| dt (eq. 2.35 with
    # p = q/(2 b), the band mean of eq. 8.22; dt = d xi / (rb1 omega1)), trapezoid on the samples
    q, b, vs = const.load_n_mm, const.b_mm, np.abs(const.sliding_mm_s)
    dt = (const.xi_mm[1] - const.xi_mm[0]) / (g.rb1_mm * st.omega1_rad_s)
    on = (q > 0) & (vs > 0)
    p_mean = np.where(on, q / (2 * np.where(b > 0, b, 1)), 1.0)
    kd = np.where(on, (p_mean / 300.0) ** -0.4 * (np.where(on, vs, 1.0) / 500.0) ** 0.5, 0.0)
    f = kd * q * vs
    hand = float(np.sum(0.5 * (f[1:] + f[:-1])) * dt)
    w = _cell_widths(grids[0])
    got = float(np.sum(law.rate1 * w))
    # the deposit conserves volume exactly; what is left is summation order (1e-12) and the traverse
    # ends falling on the grid ends (1e-9 of a cell): 1e-6 is far above both
    assert got == pytest.approx(hand, rel=1e-6)
    # the constant-kD mesh is the same sum with kD = 1: checks the hand integration itself
    assert float(np.sum(const.rate1 * w)) == pytest.approx(float(np.sum(0.5 * ((q * vs)[1:] + (q * vs)[:-1])) * dt),
                                                           rel=1e-6)
    # and the law changes the wear where p and v differ from p0, v0 (not a constant factor)
    ratio = law.rate1[const.rate1 > 1e-3 * const.rate1.max()] / const.rate1[const.rate1 > 1e-3 * const.rate1.max()]
    assert np.ptp(ratio) > 0.1


def test_predict_life_uses_the_calibrations_law():
    scene = load_gear_scene(SCENE)
    wide = OperatingWindow((1e-3, 1e5), (1e-3, 1e6))
    const = WearCalibration(1e-8, (0.9e-8, 1.1e-8), wide)
    assert kd_law_of(const) is None
    # a law with a = b = 0 and k0 = 2 kd: the local kD is 2 kd everywhere, so the life halves
    # (eq. 8.26: h(N; kD) = H(kD N); the cycle jumps scale alike, round-off only)
    doubled = dataclasses.replace(const, extra={"law": "power", "kd_law": {"k0": 2e-8, "a": 0.0, "b": 0.0,
                                                                             "p0_mpa": 1.0, "v0_mm_s": 1.0}})
    a, b = predict_life(scene, const), predict_life(scene, doubled)
    assert b.life_revolutions["p50"] == pytest.approx(0.5 * a.life_revolutions["p50"], rel=1e-6)


def test_report_with_a_law_carries_it_on_the_gear_surrogate(tmp_path):
    """The demo stage lies inside the gear surrogate's envelope: with a law the report stays on the
    surrogate, which carries it (gears.surrogate_life: the fast model's law factor per flank, the band
    widened; tests/test_design_kd_law.py checks the factors) and says so on the page."""
    from lifepredict.gears.surrogate_life import LAW_FACTOR_ERROR
    from lifepredict.report.page import run_report

    wide = OperatingWindow((1e-3, 1e5), (1e-3, 1e6))
    cal = WearCalibration(1e-8, (0.9e-8, 1.1e-8), wide, extra={
        "law": "power", "kd_law": {"k0": 1e-8, "a": 0.0, "b": 0.5, "p0_mpa": 300.0, "v0_mm_s": 500.0}})
    p = run_report("lifepredict/data/planetary_si3n4.toml", cal, tmp_path / "r")
    assert p["method"]["extrapolation"] == "surrogate" and p["surrogate"]["used"]
    assert p["surrogate"]["kd_law"]["factor_error"] == LAW_FACTOR_ERROR
    assert "kD(p, v) law on the gear surrogate" in (tmp_path / "r" / "report.html").read_text()


def test_require_constant_kd_refuses_a_law_in_one_line():
    """The guard kept for any path that still integrates a constant kD only: one InputError naming the path
    for a calibration with a law; a constant calibration passes."""
    from lifepredict.calibration.campaign import require_constant_kd
    from lifepredict.errors import InputError

    wide = OperatingWindow((1e-3, 1e5), (1e-3, 1e6))
    law = WearCalibration(1e-8, (0.9e-8, 1.1e-8), wide, extra={
        "law": "power", "kd_law": {"k0": 1e-8, "a": 0.0, "b": 0.5, "p0_mpa": 300.0, "v0_mm_s": 500.0}})
    with pytest.raises(InputError, match=r"some path integrates a constant kD.*kD\(p, v\) law"):
        require_constant_kd(law, "some path")
    require_constant_kd(WearCalibration(1e-8, (0.9e-8, 1.1e-8), wide), "some path")
