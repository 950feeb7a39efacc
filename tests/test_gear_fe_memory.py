"""Bounded memory of the FE flank wear (issue 21 item 5): each position keeps its condensed contact
operator only (fem/tooth_condensed.py), and the wear passes on it are those of the full models.

Reference: the full position models (``FEMeshWear(..., condensed=False)``, the path before this
change) on the textbook steel pair, on unworn and on worn flanks with an implicit cycle jump.
"""
import gc
from pathlib import Path

import numpy as np
import pytest

from fem.ordering import SchurFactor
from fem.tooth_condensed import CondensedToothContact
from fem.tooth_contact import ToothContactModel
from lifepredict.gears.fe_wear import FEMeshWear
from lifepredict.gears.geometry import load_scene

STEEL_PAIR = Path(__file__).parent / "data" / "spur_steel_m1_z20_40.toml"


def live_factors() -> int:
    gc.collect()
    return sum(isinstance(o, SchurFactor) for o in gc.get_objects())


@pytest.fixture(scope="module")
def pair_of_models():
    scene = load_scene(STEEL_PAIR)
    st = scene.stages[0]
    before = live_factors()
    condensed = FEMeshWear(scene, st, n_positions=4, zone=1.6, mesh_size=0.15)
    after = live_factors()
    full = FEMeshWear(scene, st, n_positions=4, zone=1.6, mesh_size=0.15, condensed=False)
    return condensed, full, after - before


def test_no_factorisation_is_kept(pair_of_models):
    condensed, full, new_factors = pair_of_models
    assert new_factors == 0
    assert all(isinstance(m, CondensedToothContact) for m in condensed.models)
    assert all(isinstance(m, ToothContactModel) for m in full.models)
    # the operator of a position: dense mortar blocks of ~100 flank vertices (a few 0.1 MB), against the
    # full model's two sector factorisations (tens of MB on this pair, ~0.3 GB on the planetary)
    assert max(m.nbytes for m in condensed.models) < 2e6


def worn_flanks(fw):
    """A smooth worn profile, 0.3 um deep at the flank ends and zero at the pitch point (the shape wear
    takes), small enough that every contact stays inside its unworn candidate zone (zone 1.6 b)."""
    g = fw.geom
    out = []
    for grid, pitch in zip(fw.grids, (g.xi_pitch_mm, float(g.rho2_mm(g.xi_pitch_mm)))):
        u = (grid.rho_mm - pitch) / np.ptp(grid.rho_mm)
        out.append(0.3e-3 * u ** 2 / np.max(u ** 2))
    return out


@pytest.mark.parametrize("worn", [False, True])
def test_condensed_passes_equal_the_full_models(pair_of_models, worn):
    condensed, full, _ = pair_of_models
    n = condensed.grids[0].s_mm.size
    h1, h2 = worn_flanks(condensed) if worn else (np.zeros(n), np.zeros(n))
    implicit = 1e-6 * 2e3 if worn else 0.0        # kD dN of a cycle jump: the rank-one pair compliances
    a = condensed.mesh_pass(h1, h2, implicit=implicit)
    b = full.mesh_pass(h1, h2, implicit=implicit)
    # the same arrays (copies of the full model's mortar compliance, gap, signs) enter the same active-set
    # LCP, so the results agree to round-off of that dense solve: a copy can change the memory layout and
    # so the BLAS summation order, 1e-16 relative on compliances of condition ~1e3..1e5, hence 1e-10
    for name in ("load_n_mm", "p_max_mpa", "b_mm", "shift_mm", "rate1", "rate2"):
        x, y = getattr(a, name), getattr(b, name)
        assert np.allclose(x, y, rtol=1e-10, atol=1e-10 * np.max(np.abs(y))), name
    assert a.load_roughness == pytest.approx(b.load_roughness, rel=1e-8, abs=1e-12)


def test_condensed_solve_has_no_root_stress_but_the_same_contact(pair_of_models):
    condensed, full, _ = pair_of_models
    load = condensed.stage.load_n_mm
    rc, rf = condensed.models[1].solve(load), full.models[1].solve(load)
    assert rc.root_stress_mpa == {}
    assert set(rf.root_stress_mpa) == {"pinion", "gear"}
    assert rc.transmission_error_um == pytest.approx(rf.transmission_error_um, rel=1e-10)
    assert rc.load_share == pytest.approx(rf.load_share, rel=1e-10)


def test_a_coarser_fillet_keeps_the_life(pair_of_models):
    from fem.tooth_condensed import WEAR_FILLET_COARSE_REL, WEAR_FILLET_REL
    from lifepredict.gears.fe_wear import simulate_fe_wear

    fine, _, _ = pair_of_models
    assert fine.h_fillet_rel == WEAR_FILLET_REL == 1 / 20
    coarse = FEMeshWear(fine.scene, fine.stage, n_positions=4, zone=1.6, mesh_size=0.15,
                        h_fillet_rel=WEAR_FILLET_COARSE_REL)
    kd, allowable = 1e-6, 0.002
    a = simulate_fe_wear(fine.scene, fine.stage, kd, allowable, model=coarse)
    b = simulate_fe_wear(fine.scene, fine.stage, kd, allowable, model=fine)
    condensed = fine
    # reference: the root stress's fillet mesh (m/20). On this pair the wear (2 um) is below the tooth
    # deflection (~11 um), so the tooth compliance shares the load and a fillet discretisation error would
    # show; the shares move <= 3e-4 (measured), so the life within 0.5 % (measured -0.08 % at 6 positions)
    assert a.life_revolutions == pytest.approx(b.life_revolutions, rel=0.005)
    assert np.allclose(a.last.load_n_mm, b.last.load_n_mm, rtol=0.005, atol=0.005 * condensed.stage.load_n_mm)
