"""FE flank wear over cycles (lifepredict/gears/fe_wear.py) on the textbook steel spur pair.

References: zero sliding at the pitch point; Archard's worn volume kD * integral(F_n |v1 - v2| dt)
(computed here by an independent fine quadrature of the FE pair loads); VDI 2736 mean flank wear
W_m = T 2 pi N H_V k_W / (b z l_Fl) with the tooth loss factor H_V from GEARS.md.
"""
import math
from pathlib import Path

import numpy as np
import pytest

from lifepredict.gears.fe_wear import FEMeshWear, simulate_fe_wear
from lifepredict.gears.geometry import load_scene

STEEL_PAIR = Path(__file__).parent / "data" / "spur_steel_m1_z20_40.toml"


@pytest.fixture(scope="module")
def fw():
    scene = load_scene(STEEL_PAIR)
    st = scene.stages[0]
    # 6 positions over one base pitch sample the path at 10 points; unworn contact: zone 1.6 b
    return FEMeshWear(scene, st, n_positions=6, zone=1.6, mesh_size=0.15, deposit="contact")


@pytest.fixture(scope="module")
def unworn(fw):
    n = fw.grids[0].s_mm.size
    return fw.mesh_pass(np.zeros(n), np.zeros(n))


def flank_volume(rate, grid):
    return float(np.sum(0.5 * (rate[1:] + rate[:-1]) * np.diff(grid.s_mm)))


def test_zero_wear_at_pitch_point(fw, unworn):
    g = fw.geom
    r1 = np.interp(g.xi_pitch_mm, fw.grids[0].rho_mm, unworn.rate1)
    r2 = np.interp(float(g.rho2_mm(g.xi_pitch_mm)), fw.grids[1].rho_mm, unworn.rate2)
    # local Archard on the FE band (gears.fe_deposit): the pitch node is worn only while the band's edges
    # pass it with the slip of a contact off the pitch point, O(b/path) of the maximum (closed form:
    # tests/test_gear_fe_convergence.py::test_pitch_point_wear_is_the_swept_band; measured 2.6 % / 5.9 %
    # here, b = 0.07 mm); the pointwise limit (b -> 0) is zero. It is the flank's minimum near the pitch.
    assert r1 < 0.05 * unworn.rate1.max()
    assert r2 < 0.10 * unworn.rate2.max()
    rho = fw.grids[0].rho_mm
    near = np.abs(rho - g.xi_pitch_mm) < 0.5
    assert np.interp(g.xi_pitch_mm, rho, unworn.rate1) <= 1.05 * unworn.rate1[near].min()


def test_worn_volume_is_archard(fw, unworn):
    ref = fw.volume_per_mesh(unworn)       # integral(P |vs| dt), P the FE pair loads
    for rate, grid in zip((unworn.rate1, unworn.rate2), fw.grids):
        assert flank_volume(rate, grid) == pytest.approx(ref, rel=0.005)


def test_vdi_2736_mean_flank_wear(fw, unworn):
    scene, g = fw.scene, fw.geom
    z1, z2, u = 20, 40, 2.0
    a = math.radians(20.0)
    pb = math.pi * math.cos(a)
    e1 = (math.sqrt(11 ** 2 - g.rb1_mm ** 2) - 10 * math.sin(a)) / pb
    e2 = (math.sqrt(21 ** 2 - g.rb2_mm ** 2) - 20 * math.sin(a)) / pb
    eps = e1 + e2
    hv = math.pi * (u + 1) / (z1 * u) * (1 - eps + e1 ** 2 + e2 ** 2)
    t1, b = scene.input_torque_n_mm, scene.face_width_mm
    for rate, grid, z, meshes in ((unworn.rate1, fw.grids[0], z1, 1.0), (unworn.rate2, fw.grids[1], z2, z1 / z2)):
        l_fl = grid.s_mm[-1] - grid.s_mm[0]
        # one pinion revolution: T1 N1 = T2 N2 for both gears; k_W = 1
        wm_vdi = t1 * 2 * math.pi * hv / (b * z * l_fl)
        wm_fe = meshes * flank_volume(rate, grid) / l_fl
        # VDI idealises the sharing (1/2 - 1/2 in the double zones); FE shares ~0.64/0.36 with ramps:
        # FE/VDI = 0.96 on both flanks (the swept-band deposit keeps the volume, so the mean, to 2e-5)
        assert wm_fe == pytest.approx(wm_vdi, rel=0.10)


def test_cycle_jumping_keeps_archard_volume(fw):
    scene, st = fw.scene, fw.stage
    kd = 1e-6
    h = simulate_fe_wear(scene, st, kd, 0.002, model=fw)
    assert h.h1[-1].max() >= 0.002 or h.h2[-1].max() >= 0.002
    assert len(h.revolutions) >= 5
    # volume removed from the pinion flank = kD sum_j dN_j n1 integral(P_j |vs| dt), P_j the FE loads that
    # made jump j (implicit in the load sharing, see FEMeshWear.mesh_pass), by the independent quadrature
    assert len(h.passes) == len(h.revolutions) - 1
    expected = sum(kd * st.meshes_per_input_rev1 * dn * fw.volume_per_mesh(mp) for dn, mp in h.passes)
    assert sum(dn for dn, _ in h.passes) == pytest.approx(h.revolutions[-1], rel=1e-12)
    assert flank_volume(h.h1[-1], fw.grids[0]) == pytest.approx(expected, rel=0.005)
    # the steel pair's worn load curve stays resolved: no resolution warning
    from lifepredict.gears.fe_wear import ROUGHNESS_LIMIT

    assert h.load_roughness < ROUGHNESS_LIMIT
    assert not any("not resolved in mesh positions" in w for w in h.warnings)
    # zero wear stays at the pitch point on the worn flanks
    g = fw.geom
    # (the swept band's edge wear, O(b/path): see test_zero_wear_at_pitch_point; measured ~4 %)
    assert np.interp(g.xi_pitch_mm, fw.grids[0].rho_mm, h.h1[-1]) < 0.08 * h.h1[-1].max()


def test_load_roughness_closed_forms(fw):
    """The resolution check (fe_wear.load_roughness) on loads with known second differences: a linear
    load curve has none; a load alternating +-a around P between positions has |d2| = 4 a P at every
    sample, so the check returns 4 a; a quadratic P (1 + c x^2) sampled at spacing d has d2 = 2 c d^2 P."""
    from lifepredict.gears.fe_wear import ROUGHNESS_LIMIT, load_roughness

    g = fw.geom
    pb = g.base_pitch_mm
    x = np.linspace(g.xi_start_mm + 1e-3, g.xi_start_mm + pb - 1e-3, 40)   # inside the first zones
    assert load_roughness(x, 2.0 + 0.3 * x, g) == pytest.approx(0.0, abs=1e-12)
    a = 0.25
    alt = 2.0 * (1.0 + a * (-1.0) ** np.arange(x.size))
    assert load_roughness(x, alt, g) == pytest.approx(4 * a, rel=0.15)   # 4 a / mean over a zone's samples
    assert load_roughness(x, alt, g) > ROUGHNESS_LIMIT
    c, d = 0.05, x[1] - x[0]
    cuts = np.sort([g.xi_start_mm, g.xi_end_mm - pb, g.xi_start_mm + pb, g.xi_end_mm])
    sel = (x > cuts[0]) & (x < cuts[1])
    quad = 1.0 + c * x ** 2
    expected = 2 * c * d ** 2 / np.mean(quad[sel])
    assert load_roughness(x, quad, g) == pytest.approx(expected, rel=0.1)


def test_unworn_fe_load_curve_is_resolved(fw, unworn):
    """The unworn FE pair loads are a smooth curve of the position (stiffness sharing): far below the
    resolution limit at 6 positions per base pitch."""
    from lifepredict.gears.fe_wear import ROUGHNESS_LIMIT

    assert unworn.load_roughness < 0.1 * ROUGHNESS_LIMIT


def test_report_fe_runs_the_life_on_fe(tmp_path):
    """`report --fe`: the life comes from the FE wear (method.wear = fe) and equals its own history."""
    import json as _json

    from lifepredict.calibration.window import OperatingWindow, WearCalibration
    from lifepredict.report.page import run_report

    # 4 positions per base pitch (the setting's lower limit, report --positions) instead of the
    # default 12 keep this contract test at seconds (physics: tests above)
    toml = STEEL_PAIR.read_text(encoding="utf-8").replace("allowable_wear_mm = 0.1", "allowable_wear_mm = 0.001")
    scene_file = tmp_path / "steel.toml"
    scene_file.write_text(toml, encoding="utf-8")
    cal = WearCalibration(kd=1e-8, kd_ci95=(1e-8, 1e-8),
                          window=OperatingWindow((1.0, 5000.0), (1.0, 1e5)), source="test")
    payload = run_report(scene_file, cal, tmp_path / "out", force=True, fe=True, positions=4)
    assert payload["method"]["wear"] == "fe"
    saved = _json.loads((tmp_path / "out" / "report.json").read_text(encoding="utf-8"))
    assert saved["method"]["wear"] == "fe"
    res = saved["stages"][0]["fe_resolution"]     # the resolution check in mesh positions (fe_wear)
    # the run starts at 4; where its deepest wear lies beyond the outermost of 4 positions (fe_wear.end_limited)
    # it is refined until two lives agree within END_TOL, and resolved either way
    start = res.get("refined_from", [{"positions": res["positions"]}])[0]["positions"]
    assert start == 4 and res["resolved"] is True
    assert 0.0 <= res["load_roughness"] <= res["roughness_limit"]
    html = (tmp_path / "out" / "report.html").read_text(encoding="utf-8")
    assert "FE resolution in mesh positions" in html and "resolved: roughness" in html
    # ~1 um of pinion wear at ~2 pinion flank-micrometres per 330 revolutions (FE steel run, docs/gears.md):
    # the life is of the order of 1e2 revolutions, not the Winkler path's ~1e3 (elastic sharing kept)
    assert 50 < saved["life_cycles"]["p50"] < 400
