"""The FE flank wear life's measure -- the deepest nodal wear reaching the allowable -- is a converged
quantity of the default (pointwise, nominal-point) deposit, also where the deepest point is the path end
(issue 21; docs/fe_wear.md, "Gear flank wear: the life's measure and the default deposit").

On the textbook steel pair the deepest wear is the pinion's first active node (start of active profile,
where the gear's tip corner meets it). The pointwise deposit wears a flank point by kD P |vs| / v_i: P the
pair load at that contact (finite), |vs| / v1 finite at the SAP (v1 = omega1 rho1 > 0), so the wear is a
smooth function of rho up to the end and its maximum converges under flank-grid refinement at first order
(the end node owns half a cell). Reference: the same history on a grid twice as fine. Fast: 6 positions.
"""
from pathlib import Path

import numpy as np
import pytest

from lifepredict.gears.fe_wear import FEMeshWear, simulate_fe_wear
from lifepredict.gears.geometry import load_scene
from lifepredict.gears.wear import flank_grids

STEEL_PAIR = Path(__file__).parent / "data" / "spur_steel_m1_z20_40.toml"


def test_life_at_the_tip_corner_converges_in_the_flank_grid():
    scene = load_scene(STEEL_PAIR)
    st = scene.stages[0]
    fw = FEMeshWear(scene, st, n_positions=6)
    lives = []
    for n_nodes in (481, 961):
        fw.grids = flank_grids(fw.geom, n_nodes)   # same position models, finer flank grid
        h = simulate_fe_wear(scene, st, 1e-8, 0.01, model=fw)
        assert int(np.argmax(h.h1[-1])) == 0          # deepest at the first pinion node (the tip corner)
        lives.append(h.life_revolutions)
    # first order in the node spacing (half a cell at the end node, ds = 3.5 um of a 5 mm arc): measured
    # -0.01 % here (6 positions), +0.47 % at 12 positions, from 481 to 961 nodes; 1 %
    assert lives[1] == pytest.approx(lives[0], rel=0.01)
