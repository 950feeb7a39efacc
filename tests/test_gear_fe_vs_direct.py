"""FE flank wear against the direct (Winkler) simulation where wear, not elasticity, sets the load sharing
(issue 21: >= 1000 load groups, FE life within 3 % of the direct; FE worn band pressure within 15 %).

Scene: tests/data/fe_convergence/spur_si3n4_z20_50_light.toml (allowable / deflection = 1125). Reference:
``gears.wear.simulate_wear``, the independent direct model (its load sharing is the quasi-steady wear
sharing P_k ~ 1/A_k, its pressure the Winkler band pressure; the FE's are the FE contact's and the same
band-pressure function on the FE loads, gears/fe_band.py). At the default 12 positions; measured with the
default pair gap offset: life -0.01 % (-0.02 % at 24, +0.00 % at 48 positions: converged; with the worn-profile
gap offset of before, -2.8 % at 24 and -19 % at 48, docs/fe_wear.md). Fast (~15 s).
"""
from pathlib import Path

import numpy as np
import pytest

from lifepredict.gears.fe_wear import simulate_fe_wear
from lifepredict.gears.geometry import load_scene
from lifepredict.gears.wear import simulate_wear

SCENE = Path(__file__).parent / "data" / "fe_convergence" / "spur_si3n4_z20_50_light.toml"


@pytest.fixture(scope="module")
def runs():
    sc = load_scene(SCENE)
    st = sc.stages[0]
    assert sc.allowable_wear_mm / (st.load_n_mm / st.mesh_stiffness_n_mm2) >= 1000   # the regime of the target
    fe = simulate_fe_wear(sc, st, 1e-8, sc.allowable_wear_mm, adaptive=False)
    direct = simulate_wear(st.geometry, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2, 1e-8,
                           (st.meshes_per_input_rev1, st.meshes_per_input_rev2), sc.allowable_wear_mm)
    return fe, direct


def test_fe_life_agrees_with_the_direct_simulation(runs):
    fe, direct = runs
    assert fe.resolved
    # issue 21's target: 3 %
    assert fe.life_revolutions == pytest.approx(direct.life_revolutions, rel=0.03)


def test_fe_worn_band_pressure_agrees_with_the_direct_simulation(runs):
    """The worn band pressure of the last pass (at the allowable wear) where the reference pair carries at
    least half the load (single contact and the loaded part of double contact: where the sharing of both
    models is the same physics), interpolated onto the direct traverse; issue 21's 15 % (measured -6.8 % to
    +4.4 % pointwise, maximum 149.8 against 151.6 MPa)."""
    fe, direct = runs
    xd, pd, qd = direct.last.xi_mm, direct.last.p_max_mpa, direct.last.load_n_mm
    pf = np.interp(xd, fe.last.xi_mm, fe.last.p_max_mpa)
    sel = qd >= 0.5 * qd.max()
    assert np.count_nonzero(sel) > 20
    np.testing.assert_allclose(pf[sel], pd[sel], rtol=0.15)
    assert float(np.max(fe.last.p_max_mpa)) == pytest.approx(float(np.max(pd)), rel=0.15)
