"""The FE flank wear's worn pressure is the band pressure (issue 21 item 3, lifepredict/gears/fe_band.py).

Stage: the planet-ring mesh of the shipped Si3N4 planetary, where the allowable wear (5 um) is ~250 x
the tooth deflection F'/c' (0.02 um): wear, not elasticity, sets the load sharing, so the FE and the
direct (Winkler) simulation wear the same profile and their band pressures must agree. References:
the direct simulation (``lifepredict.gears.wear.simulate_wear``), and the FE itself on a finer flank
grid and at twice the positions.
"""
import copy
from pathlib import Path

import numpy as np
import pytest

from fem.tooth_condensed import WEAR_FILLET_COARSE_REL
from lifepredict.gears.fe_wear import FEMeshWear, simulate_fe_wear
from lifepredict.gears.geometry import load_scene
from lifepredict.gears.life import StageResult, operating_points
from lifepredict.gears.wear import flank_grids, simulate_wear

PLANETARY = Path(__file__).resolve().parents[1] / "lifepredict" / "data" / "planetary_si3n4.toml"
KD = 13.5e-9   # mm^2/N, the shipped Si3N4 calibration's


@pytest.fixture(scope="module")
def runs():
    scene = load_scene(PLANETARY)
    st = scene.stages[1]
    assert scene.allowable_wear_mm > 100 * st.load_n_mm / st.mesh_stiffness_n_mm2    # wear >> deflection
    direct = simulate_wear(st.geometry, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2, KD,
                           (st.meshes_per_input_rev1, st.meshes_per_input_rev2), scene.allowable_wear_mm)
    # contact mesh 0.3 b (default 0.15) and root fillet m/10 (default m/20): the band pressure is set by the
    # worn profile and the pair loads, which wear governs here; the contact mesh only refines the FE
    # pressure under the band, the fillet the root stress (load shares within 3e-4: test_gear_fe_memory)
    opts = dict(mesh_size=0.3, h_fillet_rel=WEAR_FILLET_COARSE_REL)
    fw6 = FEMeshWear(scene, st, n_positions=6, **opts)
    fe6 = simulate_fe_wear(scene, st, KD, scene.allowable_wear_mm, model=fw6)
    fine = copy.copy(fw6)                    # the same position models on a flank grid twice as fine
    fine.grids = flank_grids(fw6.geom, 2 * fw6.grids[0].s_mm.size - 1)
    fe6_fine = simulate_fe_wear(scene, st, KD, scene.allowable_wear_mm, model=fine)
    fe12 = simulate_fe_wear(scene, st, KD, scene.allowable_wear_mm, model=FEMeshWear(scene, st, n_positions=12, **opts))
    return st, direct, fe6, fe6_fine, fe12


def test_window_check_reads_the_band_pressure(runs):
    st, direct, fe6, *_ = runs
    pts = [p for p in operating_points([StageResult(st, fe6)]) if p["state"] == "final"]
    assert [p["pressure_mpa"] for p in pts] == pytest.approx(fe6.last.p_max_mpa[fe6.last.load_n_mm > 0].tolist())
    # the raw FE per-node maximum is kept as the diagnostic beside it
    assert fe6.last.p_max_raw_mpa is not None and fe6.last.p_max_raw_mpa.shape == fe6.last.p_max_mpa.shape


@pytest.mark.parametrize("positions", [6, 12])
def test_fe_band_pressure_matches_the_direct_simulation(runs, positions):
    st, direct, fe6, _, fe12 = runs
    h = fe6 if positions == 6 else fe12
    # the limiting pressure (the largest along the worn traverse) within 15 % (the contract): both
    # wear the same profile; measured 1 % at 6 and 4 % at 12 positions, the rest is where the FE samples
    # the single-contact peak
    assert h.last.p_max_mpa.max() == pytest.approx(direct.last.p_max_mpa.max(), rel=0.15)
    # pointwise, wherever the pair carries at least half the load (not the ramps where a pair enters)
    xi = h.last.xi_mm
    ref = np.interp(xi, direct.last.xi_mm, direct.last.p_max_mpa)
    loaded = h.last.load_n_mm >= 0.5 * st.load_n_mm
    assert np.count_nonzero(loaded) >= 3
    assert np.max(np.abs(h.last.p_max_mpa[loaded] / ref[loaded] - 1)) < 0.15


def test_fe_band_pressure_converges(runs):
    st, direct, fe6, fe6_fine, fe12 = runs
    # flank grid x2: the band filter (Hertz band, ~8 grid spacings wide) averages the grid away
    assert fe6_fine.last.p_max_mpa.max() == pytest.approx(fe6.last.p_max_mpa.max(), rel=0.01)
    # positions 6 -> 12: the maximum is sampled at the positions, so it may move by the band pressure's
    # change over one position spacing where it is steepest in single contact (from the direct curve)
    xs, ps = direct.last.xi_mm, direct.last.p_max_mpa
    on = direct.last.load_n_mm > 0.999 * st.load_n_mm         # single contact (the steps excluded)
    slope = np.max(np.abs(np.diff(ps[on]) / np.diff(xs[on])))
    spacing = st.geometry.base_pitch_mm / 6
    tol = slope * spacing / ps.max()
    assert 0.0 < tol < 0.15
    assert fe12.last.p_max_mpa.max() == pytest.approx(fe6.last.p_max_mpa.max(), rel=tol)
    # (the raw per-node FE maximum is not such a check: with the default pair gap offset the FE contact keeps
    # the unworn curvature, so it is the FE pressure of the pair load on the unworn flanks, not the worn band's;
    # with gap="profile" it was 3-5 x the band pressure on this flank, docs/fe_wear.md)
