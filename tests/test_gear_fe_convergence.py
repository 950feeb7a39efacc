"""Local Archard on the FE contact (lifepredict/gears/fe_deposit.py) and the profile-controlled cycle jump
(lifepredict/gears/fe_jump.py), issue 21 item 1, on the textbook steel spur pair (cheap: 4-6 positions).

References: Archard's worn volume kD integral(F_n |v1 - v2| dt) by an independent fine quadrature of the
FE pair loads; the wear of the pitch-point node under an elliptic Hertz band swept with a linearly
varying slip (closed form below); the pointwise Flodin-Andersson rate kD P |vs| / v_i away from the
pitch point and the path ends; the nominal-point deposit of before (same volume, same profile away
from the pitch point and the path ends).
"""
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from lifepredict.gears.fe_wear import FEMeshWear, simulate_fe_wear
from lifepredict.gears.geometry import load_scene
from lifepredict.physics.hertz import line_contact

STEEL_PAIR = Path(__file__).parent / "data" / "spur_steel_m1_z20_40.toml"


@pytest.fixture(scope="module")
def fw():
    scene = load_scene(STEEL_PAIR)
    return FEMeshWear(scene, scene.stages[0], n_positions=6, zone=1.6, mesh_size=0.15)


@pytest.fixture(scope="module")
def passes(fw):
    n = fw.grids[0].s_mm.size
    out = {}
    for dep in ("nominal", "contact", "band"):
        fw.deposit = dep
        out[dep] = fw.mesh_pass(np.zeros(n), np.zeros(n))
    fw.deposit = "contact"
    return out


def flank_volume(rate, grid):
    return float(np.sum(0.5 * (rate[1:] + rate[:-1]) * np.diff(grid.s_mm)))


def test_contact_following_volume_is_archard(fw, passes):
    mp = passes["contact"]
    ref = fw.volume_per_mesh(mp)      # integral(P |vs| dt) of the FE load curve, 200001-point trapezoid
    # every traverse slice removes exactly P |vs| dt (normalised on the flank grid); what remains is the
    # traverse quadrature (step <= b/8, cuts and pitch point inserted): measured 2e-5
    for rate, grid in zip((mp.rate1, mp.rate2), fw.grids):
        assert flank_volume(rate, grid) == pytest.approx(ref, rel=0.005)


def test_elliptic_band_keeps_the_volume_and_the_pointwise_rate(fw, passes):
    """``deposit="band"``: the swept band is the elliptic profile of each FE sample's centroid and second
    moment (gears.fe_deposit.band_samples(elliptic=True)). Same volume contract as the FE band (each slice
    normalised: 0.5 %), and in the double-contact zones away from cuts, ends and pitch point the pointwise
    rate kD P |vs| / v1 to O(b/rho) ~ 0.02 (2 %, as the FE band)."""
    mp = passes["band"]
    ref = fw.volume_per_mesh(mp)
    for rate, grid in zip((mp.rate1, mp.rate2), fw.grids):
        assert flank_volume(rate, grid) == pytest.approx(ref, rel=0.005)
    g = fw.geom
    rho = fw.grids[0].rho_mm
    pb = g.base_pitch_mm
    sel = (((rho > g.xi_start_mm + 0.6) & (rho < g.xi_end_mm - pb - 0.5))
           | ((rho > g.xi_start_mm + pb + 0.5) & (rho < g.xi_end_mm - 0.5)))
    np.testing.assert_allclose(mp.rate1[sel], passes["nominal"].rate1[sel], rtol=0.02)


def test_pitch_point_wear_is_the_swept_band(fw, passes):
    """The pitch node is worn only while the band's edges pass it, with the slip of a contact off the
    pitch point: vs = vs' (xi - xi_p), the node at |t| = (rho/rb)|xi - xi_p| of the contact, dt_time =
    dxi/(rb1 omega1), so h_p = |vs'|/(rb1 omega1) (rb/rho)^2 integral(p |t| dt) and for the elliptic band
    integral(p |t| dt) = (2/3) p0 b^2 (p0, b: Hertz at the pitch point's FE load). Zero only as b -> 0."""
    mp, g, st = passes["contact"], fw.geom, fw.stage
    xp = g.xi_pitch_mm
    load = float(mp.load_at(np.array([xp]))[0])
    hz = line_contact(load, float(g.equivalent_radius_mm(xp)), st.ec_mpa)
    slope = 1.0 + g.rb1_mm / g.rb2_mm          # dvs/dxi / omega1 of an external pair
    band = (2.0 / 3.0) * hz.p_max_mpa * hz.b_mm ** 2
    rho2 = float(g.rho2_mm(xp))
    expect1 = slope / g.rb1_mm * (g.rb1_mm / xp) ** 2 * band
    expect2 = slope / g.rb1_mm * (g.rb2_mm / rho2) ** 2 * band
    h1 = np.interp(xp, fw.grids[0].rho_mm, mp.rate1)
    h2 = np.interp(rho2, fw.grids[1].rho_mm, mp.rate2)
    # the FE band is Hertz to a few % (mesh 0.15 b) and the slip is linear over +-b to O(b/rho): 10 %
    assert h1 == pytest.approx(expect1, rel=0.10)
    assert h2 == pytest.approx(expect2, rel=0.10)
    # the pointwise limit (nominal deposit, b -> 0) is zero there
    assert np.interp(xp, fw.grids[0].rho_mm, passes["nominal"].rate1) < 1e-3 * passes["nominal"].rate1.max()


def test_contact_following_matches_pointwise_rate_away_from_pitch(fw, passes):
    """Where |vs| and P are smooth over the band (inside the zones of double contact, away from the zone
    cuts, the path ends and the pitch point) the swept band gives the pointwise kD P |vs| / v1 of the
    nominal deposit (error O(b/rho) from the variation of |vs|/v1 across the band, b/rho ~ 0.02 here;
    measured 0.5-1.3 %): 2 %."""
    g = fw.geom
    rho = fw.grids[0].rho_mm
    pb = g.base_pitch_mm
    # margins of 0.5 mm in rho (> 3 b along the flank, b <= 0.07 mm) from the cuts and ends
    sel = (((rho > g.xi_start_mm + 0.6) & (rho < g.xi_end_mm - pb - 0.5))
           | ((rho > g.xi_start_mm + pb + 0.5) & (rho < g.xi_end_mm - 0.5)))
    assert np.count_nonzero(sel) > 20
    np.testing.assert_allclose(passes["contact"].rate1[sel], passes["nominal"].rate1[sel], rtol=0.02)


def test_adaptive_positions_refine_until_resolved(monkeypatch):
    """Adaptive positions (simulate_fe_wear): a history failing the resolution check is run again at twice
    the positions until it passes (or the maximum); the finest is returned with the coarser runs in
    fe_resolution()["refined_from"] and the life change in a warning. The FE runs are stood in for by
    histories whose roughness halves with each doubling (the control loop only; physics above)."""
    import lifepredict.gears.fe_wear as few

    calls = []
    # the path the doubling check reads (fe_wear.doubling_reason): contact ratio 1.5, so only roughness refines
    fe = SimpleNamespace(geom=SimpleNamespace(xi_start_mm=0.0, xi_end_mm=1.5, base_pitch_mm=1.0))

    def fake(scene, stage, kd, allowable_mm, tol, max_jumps, progress, model, controller, **options):
        n = options.get("n_positions", 12)
        calls.append(n)
        grids = (None, None)
        z = np.zeros((2, 3))
        return few.FEFlankWearHistory(kd, allowable_mm, grids, np.array([0.0, 1.0]), z, z, 1000.0 * (1 + 12 / n),
                                      None, None, 0, [], fe=fe, passes=[], load_roughness=0.7 * 12 / n,
                                      n_positions=n)

    monkeypatch.setattr(few, "_simulate_fe_wear", fake)
    h = few.simulate_fe_wear(None, type("S", (), {"name": "s"})(), 1e-8, 0.01, n_positions=12)
    assert calls == [12, 24, 48]              # 0.7 -> 0.35 -> 0.175 (<= limit 0.2: resolved at 48)
    res = h.fe_resolution()
    assert res["positions"] == 48 and res["resolved"] is True
    assert [r["positions"] for r in res["refined_from"]] == [12, 24]
    assert any("adaptive positions: refined 12 -> 24 -> 48" in w for w in h.warnings)
    calls.clear()
    h = few.simulate_fe_wear(None, type("S", (), {"name": "s"})(), 1e-8, 0.01, n_positions=12, adaptive=False)
    assert calls == [12] and not h.resolved and "refined_from" not in h.fe_resolution()
