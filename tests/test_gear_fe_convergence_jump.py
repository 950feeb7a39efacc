"""The profile-controlled cycle jump of the FE flank wear (lifepredict/gears/fe_jump.py, issue 21 item 1):
the accepted jumps do not depend on the number of FE positions (textbook steel pair, coarse FE mesh).
Own module so that no other position models are alive meanwhile (memory)."""
from pathlib import Path

import numpy as np
import pytest

from lifepredict.gears.fe_wear import FEMeshWear, simulate_fe_wear
from lifepredict.gears.geometry import load_scene

STEEL_PAIR = Path(__file__).parent / "data" / "spur_steel_m1_z20_40.toml"


@pytest.mark.slow
def test_jumps_are_the_same_whatever_the_position_count():
    """The profile-controlled jump (gears.fe_jump) accepts the same jumps at 4 and 8 positions (the worn
    profile converges, its sampling does not enter the error), and the life agrees."""
    scene = load_scene(STEEL_PAIR)
    st = scene.stages[0]
    runs = {}
    for n in (4, 8):
        # the contact-following deposit on the worn gap (gap="profile"): the case whose moving contact made the
        # rate-controlled jump stall (docs/fe_wear.md); the profile control must carry it alike at 4 and 8
        m = FEMeshWear(scene, st, n_positions=n, zone=4.0, mesh_size=0.3, deposit="contact", gap="profile")
        h = simulate_fe_wear(scene, st, 1e-8, 0.001, model=m, controller="profile")
        runs[n] = (np.array([d for d, _ in h.passes]), h.life_revolutions)
        del m, h            # one set of position models at a time (memory)
    (dn_a, life_a), (dn_b, life_b) = runs[4], runs[8]
    # the same number of jumps up to the last one (which stops at the allowable: +-1) and the same jumps,
    # within 10 % (the jumps are capped at 5 % of the allowable over the peak rate, which is the worn
    # profile's and converges with the positions; measured 21 / 22 jumps, 1-6 % apart)
    assert abs(dn_a.size - dn_b.size) <= 1
    k = min(dn_a.size, dn_b.size) - 1
    np.testing.assert_allclose(dn_a[:k], dn_b[:k], rtol=0.10)
    assert life_a == pytest.approx(life_b, rel=0.05)
