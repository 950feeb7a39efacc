"""Mesh positions that sample every zone of constant pair count (physics.gear_geometry.mesh_positions_mm).

A pair's load steps where a neighbour enters or leaves the path. Over one base pitch the reference pair
sees ceil(eps) pairs on [0, f p_b) and floor(eps) pairs on [f p_b, p_b), with f the fraction of the
contact ratio eps. A zone without an FE sample took its neighbours' load. On a blind held-out design,
internal z 65/145 with eps = 1.96, the single-contact zone is 0.04 p_b wide. It was read at 0.6 of the
load it carries, and the FE life came out 46 % long (frictionless; -32 % against the surrogate at its
friction). With a position in that zone, the lives at 12, 24 and 48 positions agree to 5 digits
(docs/fe_wear.md, "Zones narrower than the position spacing").
"""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from lifepredict.physics.gear_geometry import mesh_positions_mm


def _pairs_engaged(xi, start, end, pb):
    """How many pairs are in contact while the reference pair is at xi: counted directly, pair by pair."""
    k = np.arange(-4, 5)
    pos = np.asarray(xi)[..., None] + k * pb
    return np.count_nonzero((pos >= start) & (pos <= end), axis=-1)


@settings(max_examples=300, deadline=None)
@given(eps=st.floats(1.01, 2.99), n=st.integers(4, 48), start=st.floats(0.0, 5.0), pb=st.floats(0.01, 3.0))
def test_every_zone_of_constant_pair_count_holds_a_position(eps, n, start, pb):
    end = start + eps * pb
    xi = mesh_positions_mm(start, end, pb, n)
    assert xi.shape == (n,) and np.all(np.diff(xi) > 0)
    assert xi[0] > start and xi[-1] < start + pb
    # the traverse of one pair: every position shifted by whole pitches, kept inside the path
    traverse = np.sort(np.concatenate([xi + k * pb for k in range(3)]))
    traverse = traverse[traverse <= end]
    # the zones of the path, found on a fine grid by counting pairs (not from the layout's own rule); a zone's
    # true edges lie within one grid step outside its first and last grid point, so a sample of the zone is a
    # traverse point within that step with the zone's own pair count (the next zone of the same count is a
    # whole zone of the other count away)
    grid = np.linspace(start, end, 20001)[1:-1]
    step = grid[1] - grid[0]
    count = _pairs_engaged(grid, start, end, pb)
    at = _pairs_engaged(traverse, start, end, pb)
    edges = np.flatnonzero(np.diff(count)) + 1
    for zone in np.split(np.arange(grid.size), edges):
        lo, hi, c = grid[zone[0]] - step, grid[zone[-1]] + step, count[zone[0]]
        if hi - lo < 1e-3 * pb:     # a zone the grid itself cannot tell (a few grid steps wide)
            continue
        assert np.any((traverse >= lo) & (traverse <= hi) & (at == c)), (lo, hi, c)


@pytest.mark.parametrize("eps", [1.3, 1.5, 1.9, 2.2, 2.5])
@pytest.mark.parametrize("n", [12, 24, 48])
def test_the_uniform_layout_is_kept_where_it_samples_every_zone(eps, n):
    # the positions half a spacing from the path start: unchanged wherever no zone is empty (so FE runs made
    # before the zone rule keep their results); 1e-12 p_b is the round-off of one multiply-add
    start, pb = 0.37, 0.81
    np.testing.assert_allclose(mesh_positions_mm(start, start + eps * pb, pb, n),
                               start + (np.arange(n) + 0.5) / n * pb, rtol=0, atol=1e-12 * pb)


def test_a_zone_narrower_than_the_spacing_gets_the_nearest_position_at_its_middle():
    start, pb = 1.0, 2.0
    xi = mesh_positions_mm(start, start + 1.959 * pb, pb, 12)
    u = (xi - start) / pb
    assert u[-1] == pytest.approx((0.959 + 1.0) / 2, abs=1e-12)
    np.testing.assert_allclose(u[:-1], (np.arange(11) + 0.5) / 12, atol=1e-12)
    u = (mesh_positions_mm(start, start + 2.02 * pb, pb, 12) - start) / pb
    assert u[0] == pytest.approx(0.01, abs=1e-12) and math.isclose(u[1], 1.5 / 12, abs_tol=1e-12)


def _blind_internal_pair():
    """Held-out draw 104 of the friction draw (seed 65), frictionless: internal z 65/145, eps = 1.959."""
    from lifepredict.gears.surrogate_doe import GearCase

    return GearCase(z1=65, z2=145, x1=-0.3656223066889621, x2=0.5351477151584074, internal=True,
                    load_group=0.00016511275462804254, wear_group=0.052752359782193455, freq_ratio=4.0,
                    nu=0.3304540431819178, module_mm=1.0, e_mpa=200000.0, kd=1e-08,
                    pressure_angle_deg=18.22072172942469, e_ratio=1.4249331337000761, nu_ratio=1.0489098777549322)


def test_fe_single_contact_zone_narrower_than_the_spacing_carries_the_whole_load():
    """Statics, not a fitted value: in the single-contact zone the one pair in contact carries the whole
    normal load P' (frictionless). The blind held-out design, internal z 65/145, eps = 1.96: its zone is
    0.041 p_b wide. With 12 positions spaced evenly, none fell in it, and the FE load curve read 0.59-0.60 P'
    there. The tolerance, 1e-6 P', is the FE contact solve's own load balance (it closes sum P_k = P' to
    round-off)."""
    from lifepredict.gears.fe_wear import FEMeshWear

    scene, stage = _blind_internal_pair().scene_and_stage()
    g = stage.geometry
    pb, s0 = g.base_pitch_mm, g.xi_start_mm
    eps = (g.xi_end_mm - s0) / pb
    f = eps - math.floor(eps)
    assert 0.95 < f < 1.0 and (1 - f) < 1 / 12      # narrower than the spacing of 12 positions
    fw = FEMeshWear(scene, stage, n_positions=12)
    mp = fw.mesh_pass(*(np.zeros(gr.s_mm.size) for gr in fw.grids))
    x = s0 + np.linspace(f + 0.1 * (1 - f), 1 - 0.1 * (1 - f), 5) * pb
    assert np.all(_pairs_engaged(x, s0, g.xi_end_mm, pb) == 1)
    np.testing.assert_allclose(mp.load_at(x), stage.load_n_mm, rtol=1e-6)


@pytest.mark.slow
def test_fe_life_of_that_design_converges_from_12_to_24_positions():
    """The converged finer run as the reference: 12 -> 24 positions within 1 % (the FE flank wear's
    convergence target, N -> 2N at the default N). Measured (benchmarks/bench_gear_fe_positions.py --draw
    friction --frictionless --cases 104): tau 0.18622 at 12, 24 and 48 positions. With the evenly spaced 12
    positions it was 0.27108, +46 %, and the load roughness check passed it (0.039). Both runs without the
    adaptive refinement: one count each (~45 s)."""
    from lifepredict.gears.fe_wear import simulate_fe_wear

    case = _blind_internal_pair()
    scene, stage = case.scene_and_stage()
    lives = []
    for n in (12, 24):
        h = simulate_fe_wear(scene, stage, case.kd, case.allowable_mm, adaptive=False, n_positions=n)
        assert h.resolved
        lives.append(h.life_revolutions)
        del h
    assert lives[0] == pytest.approx(lives[1], rel=0.01)
