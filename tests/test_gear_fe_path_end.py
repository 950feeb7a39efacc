"""FE flank wear whose deepest wear lies at a path end must show convergence in positions before it counts
(issue 22: the reference of the wide gear surrogate; docs/fe_wear.md, "Path ends").

The FE positions sit half a spacing inside the path of contact, so the load that wears the last half
spacing of a flank is extrapolated from samples that do not see that end's own wear. Where the deepest wear
grows there, the life moves with the position count even though the load curve is smooth (roughness 0.008
to 0.017, far below the limit 0.2): an internal 12/79 pair with E1/E2 = 7 at 13 load groups gave +16 % from
12 to 24 and +13 % from 24 to 48 positions. ``fe_wear.end_limited`` detects such a run from where its
deepest wear lies against the outermost sample; ``simulate_fe_wear`` then doubles the positions until two
lives agree within ``END_TOL`` and otherwise marks the run not resolved, so the surrogate neither trains on
it nor scores with it (``surrogate_model.resolved_runs``).
"""
from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd

from lifepredict.gears.fe_wear import END_TOL, FEMeshWear, _converge_end, end_limited, simulate_fe_wear
from lifepredict.gears.geometry import load_scene
from lifepredict.gears.surrogate_model import resolved_runs
from lifepredict.gears.wear import FlankGrid

STEEL_PAIR = Path(__file__).parent / "data" / "spur_steel_m1_z20_40.toml"


def _history(worn1, worn2, rho1_samples, rho2_samples):
    """The parts of an FE history ``end_limited`` reads: the flank grids (rho 1..2 mm), the worn profiles
    at life and the sampled contact points of the last pass."""
    rho = np.linspace(1.0, 2.0, len(worn1))
    grid = FlankGrid(1.0, rho ** 2 / 2.0)
    mp = SimpleNamespace(rho1_mm=np.asarray(rho1_samples), rho2_mm=np.asarray(rho2_samples))
    return SimpleNamespace(grids=(grid, grid), h1=np.array([worn1]), h2=np.array([worn2]), passes=[(1.0, mp)])


def test_end_limited_looks_at_the_limiting_flank_against_its_outermost_samples():
    peak_start = np.r_[5.0, np.linspace(3.0, 1.0, 10)]      # deepest at rho = 1.0 mm, the path end
    peak_mid = np.r_[1.0, 2.0, 3.0, 5.0, np.full(7, 2.0)]  # deepest at rho = 1.3 mm
    low = np.full(11, 0.1)
    samples = [1.05, 1.5, 1.95]
    assert end_limited(_history(peak_start, low, samples, samples))
    assert not end_limited(_history(peak_mid, low, samples, samples))
    # a sample at the very end sees it
    assert not end_limited(_history(peak_start, low, [1.0, 1.5, 1.95], samples))
    # flank 2 limits: its own samples decide (flank 1's deepest point at its end does not matter)
    assert not end_limited(_history(low + peak_start * 0.01, peak_mid, samples, samples))
    assert end_limited(_history(low, peak_start, [1.0, 1.5, 2.0], samples))


def _fake(n, life, roughness=0.01):
    return SimpleNamespace(n_positions=n, life_revolutions=life, load_roughness=roughness)


def test_the_end_refinement_stops_when_two_lives_agree_and_fails_at_the_maximum():
    # lives by positions: 12 -> 24 moves 10 %, 24 -> 48 moves 1 %: converged at 48
    lives = {24: 1.10, 48: 1.111}
    steps = []
    h, ok = _converge_end(_fake(12, 1.0), steps, lambda n: _fake(n, lives[n]), SimpleNamespace(name="s"), None, "why")
    assert ok is True and h.n_positions == 48 and [s[0] for s in steps] == [12, 24]
    # 12 -> 24 within the tolerance: one doubling
    steps = []
    h, ok = _converge_end(_fake(12, 1.0), steps, lambda n: _fake(n, 1.0 + 0.5 * END_TOL),
                          SimpleNamespace(name="s"), None, "why")
    assert ok is True and h.n_positions == 24 and len(steps) == 1
    # the case of the docstring: +16 % and +13 %: not converged at the maximum 48
    lives = {24: 1.16, 48: 1.16 * 1.13}
    h, ok = _converge_end(_fake(12, 1.0), [], lambda n: _fake(n, lives[n]), SimpleNamespace(name="s"), None, "why")
    assert ok is False and h.n_positions == 48
    # two lives that agree but a finer load curve that alternates is no convergence
    h, ok = _converge_end(_fake(24, 1.0), [], lambda n: _fake(n, 1.0, roughness=0.5), SimpleNamespace(name="s"),
                          None, "why")
    assert ok is False


def test_a_run_not_converged_at_its_path_end_is_neither_trained_on_nor_scored():
    rows = pd.DataFrame({"case_id": [0, 0, 1, 1, 2, 2], "load_roughness": [0.01] * 6,
                         "end_converged": [np.nan, np.nan, 1.0, 1.0, 0.0, 0.0], "failed": [""] * 6})
    ok, bad = resolved_runs(rows)
    assert sorted(ok["case_id"].unique()) == [0, 1] and sorted(bad["case_id"].unique()) == [2]


def test_the_steel_pair_at_4_positions_refines_to_a_life_a_finer_run_confirms():
    """The steel pair of tests/test_gear_fe_wear.py (1 um allowable wear) at a start of 4 positions: its
    deepest wear lies beyond the outermost of 4 positions, so the run is refined until two lives agree
    within END_TOL. The independent reference is a run at 12 positions, the default (not part of that
    refinement, which stops at 8): the refined life is within 2 END_TOL of it (a converged sequence's
    further changes are below the last accepted one, END_TOL, in sum at most about as much again)."""
    scene = load_scene(STEEL_PAIR)
    st = scene.stages[0]
    kd, allowable = 1e-8, 0.001
    h = simulate_fe_wear(scene, st, kd, allowable, n_positions=4)
    assert h.refinement and h.refinement[0][0] == 4
    assert h.end_converged is True and h.resolved
    assert h.fe_resolution()["deepest_wear_beyond_positions"] is True
    fine = simulate_fe_wear(scene, st, kd, allowable, model=FEMeshWear(scene, st, n_positions=12))
    assert abs(h.life_revolutions / fine.life_revolutions - 1.0) <= 2 * END_TOL
    # the unrefined 4-position life is what the check guards against: it is further from the finer run
    assert abs(h.refinement[0][1] / fine.life_revolutions - 1.0) > abs(h.life_revolutions / fine.life_revolutions - 1.0)
