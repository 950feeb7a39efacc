"""``lifepredict.gears.wear.equal_share_rates``: the unworn flanks' wear rates under the elastic load sharing (the
stiffness split of ``contact.load_sharing`` at zero clearance), the rates the transient low fidelity of the gear
surrogate compares with the quasi-steady sharing's (``surrogate.gear_transient``).

References: ``mesh_pass(..., sharing="elastic")`` on unworn flanks (the definition, with its worn-gap search), and two
closed-form facts of the sharings: where one pair is engaged, both sharings give it the whole load, so a flank node
swept only in single contact wears alike under both; and with zero clearances the stiffness cancels, so the rates
are linear in the load (scale-free, as the surrogate's descriptors must be)."""
from __future__ import annotations

import numpy as np
import pytest

from lifepredict.gears.contact import pairs_at
from lifepredict.gears.geometry import load_scene
from lifepredict.gears.wear import equal_share_rates, flank_grids, mesh_pass

#: the shipped planetary: its sun-planet mesh (external) and its planet-ring mesh (internal)
SCENE = "lifepredict/data/planetary_si3n4.toml"
OMEGA = 100.0


def _geometries():
    return [st.geometry for st in load_scene(SCENE).stages]


@pytest.mark.parametrize("friction", [0.0, 0.4])
@pytest.mark.parametrize("which", [0, 1])
def test_equal_share_rates_are_the_elastic_mesh_pass_on_unworn_flanks(which, friction):
    g = _geometries()[which]
    grids = flank_grids(g, 481)
    z = np.zeros(481)
    mp = mesh_pass(g, OMEGA, 5.0, 2e5, 1.4e4, z, z, grids, 241, sharing="elastic", pressure=False, friction=friction)
    r1, r2 = equal_share_rates(g, OMEGA, 5.0, grids, 241, friction)
    # the same loads (the gap search finds clearance 0 on unworn teeth, to round-off) through the same deposit:
    # 1e-12 of the largest rate is ~1e4 units of round-off, and far below any change of sharing (tens of %)
    assert np.max(np.abs(r1 - mp.rate1)) <= 1e-12 * mp.rate1.max()
    assert np.max(np.abs(r2 - mp.rate2)) <= 1e-12 * mp.rate2.max()


def test_single_contact_wears_alike_under_both_sharings_and_the_rates_scale_with_the_load():
    g = _geometries()[0]
    grids = flank_grids(g, 481)
    z = np.zeros(481)
    worn = mesh_pass(g, OMEGA, 5.0, 2e5, 1.4e4, z, z, grids, 241, sharing="worn", pressure=False)
    r1, _ = equal_share_rates(g, OMEGA, 5.0, grids, 241)
    xi = np.linspace(g.xi_start_mm, g.xi_end_mm, 241)
    single = np.count_nonzero(~np.isnan(pairs_at(g, xi)[0]), axis=1) == 1
    assert single.any() and not single.all()          # the premise: the path has both zones
    # the pinion flank's nodes (arc s = rho^2 / (2 rb), rho1 = xi on the reference pair) swept only by traverse
    # intervals inside the single-contact zone, two intervals clear of its ends (a cell may straddle an interval)
    s_of = xi ** 2 / (2 * g.rb1_mm)
    lo, hi = s_of[single].min(), s_of[single].max()
    ds = np.max(np.diff(s_of))
    inner = (grids[0].s_mm > lo + 2 * ds) & (grids[0].s_mm < hi - 2 * ds)
    assert inner.sum() > 20
    np.testing.assert_allclose(r1[inner], worn.rate1[inner], rtol=1e-12)
    # in double contact the stiffness split gives the reference pair less than the whole load: somewhere the rates part
    assert np.max(np.abs(r1 - worn.rate1)) > 0.05 * worn.rate1.max()
    # linear in the load (the stiffness cancels at zero clearance): rates per load are scale-free
    r1b, _ = equal_share_rates(g, OMEGA, 12.5, grids, 241)
    np.testing.assert_allclose(r1b, 2.5 * r1, rtol=1e-12, atol=1e-300)
