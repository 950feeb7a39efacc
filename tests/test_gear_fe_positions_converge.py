"""The FE flank wear life converges in mesh positions at the default count (issue 21, target "Convergence"),
textbook steel spur pair (tests/data/spur_steel_m1_z20_40.toml), the default deposit and jump control.

Reference: the same FE history at twice the positions (a converged finer run). Measured (docs/performance.md,
"FE flank wear: positions"): 12 -> 24 positions -0.05 % (to 10 um, kD 1e-8), resolved at both (roughness
0.011 / 0.003; with the worn-profile gap offset of before +0.29 %, 0.026 / 0.009). Own module so that no other position models are alive meanwhile (memory), slow (~40 s).
"""
from pathlib import Path

import pytest

from lifepredict.gears.fe_wear import FEMeshWear, simulate_fe_wear
from lifepredict.gears.geometry import load_scene
from lifepredict.schema import FE_POSITIONS_DEFAULT

STEEL_PAIR = Path(__file__).parent / "data" / "spur_steel_m1_z20_40.toml"


@pytest.mark.slow
def test_steel_pair_life_changes_at_most_one_percent_from_n_to_2n():
    scene = load_scene(STEEL_PAIR)
    st = scene.stages[0]
    runs = {}
    for n in (FE_POSITIONS_DEFAULT, 2 * FE_POSITIONS_DEFAULT):
        fw = FEMeshWear(scene, st, n_positions=n)
        h = simulate_fe_wear(scene, st, 1e-8, 0.01, model=fw)
        runs[n] = (h.life_revolutions, h.resolved)
        del fw, h            # one set of position models at a time
    (life_n, ok_n), (life_2n, ok_2n) = runs.values()
    assert ok_n and ok_2n                      # the resolution check passes at both counts
    # the target: <= 1 % from N to 2N at the default N (measured -0.05 %)
    assert life_2n == pytest.approx(life_n, rel=0.01)
