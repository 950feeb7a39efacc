"""The FE flank wear above a contact ratio of 2 (docs/fe_wear.md, "Contact ratios above 2").

* ``gear_geometry.pair_count_cuts_mm`` puts a cut exactly where the number of engaged pairs changes. The
  reference counts the pairs on a fine grid from their definition (pair k of the mesh is at xi + k p_b, and
  engaged while on the path [xi_A, xi_E]), not from the formula of the cuts.
* At or below 2 it gives the two cuts the FE used before, as the same floats: those runs are unchanged.
* Above 2, the FE run doubles its positions until two lives agree (``fe_wear.doubling_reason``). On the
  design that showed the limit, the life it returns agrees with an independent run: one whose contact mesh
  is 1.5x finer.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from lifepredict.gears.fe_wear import END_TOL, FEMeshWear, simulate_fe_wear
from lifepredict.gears.surrogate_doe import GearCase
from lifepredict.physics import gear_geometry as gg


def _pairs_engaged(x, start, end, pb):
    """How many pairs are on the path while the reference pair is at x: every k with start <= x + k pb <= end."""
    k = np.arange(-4, 5)
    pos = np.asarray(x, float)[..., None] + k * pb
    return np.count_nonzero((pos >= start) & (pos <= end), axis=-1)


@settings(max_examples=300, deadline=None)
@given(start=st.floats(0.05, 5.0), pb=st.floats(0.1, 3.0), eps=st.floats(1.05, 2.95))
def test_the_cuts_lie_where_the_pair_count_changes_and_only_there(start, pb, eps):
    assume(abs(eps - 2.0) > 1e-5)      # within ZONE_MIN_PITCH of 2 the third pair's zones are round-off
    end = start + eps * pb
    cuts = gg.pair_count_cuts_mm(start, end, pb)
    assert cuts[0] == start and cuts[-1] == end and np.all(np.diff(cuts) > 0)
    # the count is constant inside each zone: sampled away from its ends by 1e-9 of a pitch (round-off of x + k pb)
    gap = 1e-9 * pb
    for a, b in zip(cuts[:-1], cuts[1:]):
        x = np.linspace(a + gap, b - gap, 64)
        n = _pairs_engaged(x, start, end, pb)
        assert np.all(n == n[0]), (a, b)
    # and it changes at every inner cut
    for c in cuts[1:-1]:
        assert _pairs_engaged(c - gap, start, end, pb) != _pairs_engaged(c + gap, start, end, pb)
    # a neighbour enters and one leaves per whole pitch of the path
    assert cuts.size - 2 == 2 * math.floor(eps)


@settings(max_examples=300, deadline=None)
@given(start=st.floats(0.05, 5.0), pb=st.floats(0.1, 3.0), eps=st.floats(1.05, 1.999))
def test_at_or_below_2_the_cuts_are_the_two_the_fe_used_before_as_the_same_floats(start, pb, eps):
    end = start + eps * pb
    before = np.sort(np.array([start, end - pb, start + pb, end]))
    # exact, on any install: both sides are the same IEEE-754 additions (k * pb with k = 1 is pb exactly) and a
    # sort; no library routine with build-dependent rounding. Exactness is the claim: the FE cache reuses the
    # runs at or below 2 because their cuts are these very floats.
    assert np.array_equal(gg.pair_count_cuts_mm(start, end, pb), before)


#: internal 39/288 at 17 deg, contact ratio 2.047, friction 0.31 (the seed-65 held-out draw 70): its three-pair
#: zones are 0.047 p_b wide. Before, the FE cut only at xi_A + p_b and xi_E - p_b.
CASE = GearCase(z1=39, z2=288, x1=-0.009607208409889767, x2=0.6262162698762392, internal=True,
                load_group=0.011286884906304072, wear_group=0.12064720446552314, freq_ratio=5.0,
                nu=0.25247178853550395, module_mm=1.0, e_mpa=200000.0, kd=1e-8,
                pressure_angle_deg=17.00856054622733, friction=0.3134667177670816)


@pytest.mark.slow
def test_above_2_the_fe_doubles_its_positions_to_a_life_a_finer_contact_mesh_confirms():
    """Measured: life tau 0.535 at 12 positions, 0.883 at 24 and 48 (the roughness check passed the 12: 0.096).
    The adaptive run must not return the 12-position life. The reference runs at 24 positions on a contact
    mesh 1.5x finer: a different discretisation of the same contact. The tolerance is 2 END_TOL: the adaptive
    life is within END_TOL of its own previous doubling, and the reference's position error is of the same
    order (24 positions; 24 and 48 differed by 0.04 % here); a mesh 1.5x finer moved a converged gear FE
    life by 0.1 % (docs/gear_surrogate.md)."""
    scene, stage = CASE.scene_and_stage()
    g = stage.geometry
    assert g.contact_ratio > 2.0
    h = simulate_fe_wear(scene, stage, CASE.kd, CASE.allowable_mm, friction=CASE.friction)
    assert h.resolved and h.end_converged is True
    assert f"contact ratio {g.contact_ratio:.3f} > 2" in h.doubling_reason
    res = h.fe_resolution()
    assert res["doubling_reason"] == h.doubling_reason and "deepest_wear_beyond_positions" not in res
    assert h.refinement[0][0] == 12 and h.n_positions >= 24
    fine = FEMeshWear(scene, stage, n_positions=24, mesh_size=0.1, friction=CASE.friction)
    ref = simulate_fe_wear(scene, stage, CASE.kd, CASE.allowable_mm, model=fine)
    assert abs(h.life_revolutions / ref.life_revolutions - 1.0) <= 2 * END_TOL
    # what the check guards against: the 12-position life is far further from the reference
    assert abs(h.refinement[0][1] / ref.life_revolutions - 1.0) > 0.2
