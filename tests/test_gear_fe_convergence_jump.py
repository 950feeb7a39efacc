"""The profile-controlled cycle jump of the FE flank wear (lifepredict/gears/fe_jump.py, issue 21 item 1):
the accepted jumps do not depend on the number of FE positions (textbook steel pair, coarse FE mesh).
Own module so that no other position models are alive meanwhile (memory)."""
from pathlib import Path

import numpy as np
import pytest

from lifepredict.gears.fe_wear import FEMeshWear, simulate_fe_wear
from lifepredict.gears.geometry import load_scene

STEEL_PAIR = Path(__file__).parent / "data" / "spur_steel_m1_z20_40.toml"


def test_jumps_are_the_same_whatever_the_position_count():
    """The profile-controlled jump (gears.fe_jump) accepts the same jumps at 4 and 8 positions (the worn
    profile converges, its sampling does not enter the error), and the life agrees."""
    scene = load_scene(STEEL_PAIR)
    st = scene.stages[0]
    runs = {}
    for n in (4, 8):
        m = FEMeshWear(scene, st, n_positions=n, zone=4.0, mesh_size=0.3)
        h = simulate_fe_wear(scene, st, 1e-8, 0.001, model=m)
        runs[n] = (np.array([d for d, _ in h.passes]), h.life_revolutions)
        del m, h            # one set of position models at a time (memory)
    (dn_a, life_a), (dn_b, life_b) = runs[4], runs[8]
    assert dn_a.size == dn_b.size
    # jumps within 10 % of each other (the peak rate that caps them is the worn profile's, converged to ~%)
    np.testing.assert_allclose(dn_a, dn_b, rtol=0.10)
    assert life_a == pytest.approx(life_b, rel=0.05)
