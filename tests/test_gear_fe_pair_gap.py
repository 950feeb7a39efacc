"""The FE flank wear converges in mesh positions on internal and wear-dominated meshes once the FE carries
each pair where its wear is deposited (issue 21, target "Convergence"; ``FEMeshWear(gap="pair")``, the
default, docs/fe_wear.md "Why the FE must carry a pair where its wear goes").

References: the same FE history at twice the positions (a converged finer run) and, where wear far exceeds
the tooth deflection, the independent direct (Winkler) simulation (``gears.wear.simulate_wear``, whose load
sharing is the quasi-steady wear sharing P_k ~ 1/A_k that the FE must reach when elasticity no longer
matters). Scenes: both stages of the shipped planetary (the planet-ring is the issue's internal mesh,
z_planet / z_ring = 18/54 = 0.33 >= 0.3), the 12-tooth pinion with x = 0.5. The textbook steel pair is
tests/test_gear_fe_positions_converge.py. Measured (docs/performance.md, "FE flank wear: positions"):
12 -> 24 positions sun-planet 0.00 %, planet-ring +0.01 %, pinion -0.62 %; planet-ring FE / direct -0.09 %.
The test that the cure bites: the worn-profile gap offset (``gap="profile"``, the default before) on the
planet-ring at 24 positions is flagged and 23 % short of the converged life (it was -19 % from 12 to 24).
Own module so that no other position models are alive meanwhile (memory); slow (~90 s).
"""
from pathlib import Path

import numpy as np
import pytest

from lifepredict.gears.fe_wear import FEMeshWear, simulate_fe_wear
from lifepredict.gears.geometry import load_scene
from lifepredict.gears.wear import simulate_wear
from lifepredict.schema import FE_POSITIONS_DEFAULT

DATA = Path(__file__).parent / "data"
PLANETARY = Path(__file__).resolve().parents[1] / "lifepredict" / "data" / "planetary_si3n4.toml"
PINION12 = DATA / "fe_convergence" / "pinion12_shifted_si3n4.toml"
KD = 1e-8      # mm^2/N; the life scales as 1/kD (h(N; kD) = H(kD N)), so the convergence does not depend on it


def _life(scene, st, n, **opts):
    fw = FEMeshWear(scene, st, n_positions=n, **opts)
    h = simulate_fe_wear(scene, st, KD, scene.allowable_wear_mm, model=fw)
    # the largest offset of an FE pair's pressure centroid from its nominal contact point over the history,
    # in position spacings along the line of action (p_b / n): the shift delta / Delta of docs/fe_wear.md
    shift = max(float(abs(mp.shift_mm).max()) for _, mp in h.passes) / (st.geometry.base_pitch_mm / n)
    out = (h.life_revolutions, h.resolved, h.load_roughness, shift, np.array([dn for dn, _ in h.passes]))
    del fw, h            # one set of position models at a time
    return out


@pytest.fixture(scope="module")
def planet_ring():
    scene = load_scene(PLANETARY)
    return scene, scene.stages[1]


@pytest.mark.slow
@pytest.mark.parametrize("scene_path, stage", [(PLANETARY, 0), (PLANETARY, 1), (PINION12, 0)],
                         ids=["sun-planet", "planet-ring", "pinion-12"])
def test_life_changes_at_most_one_percent_from_n_to_2n(scene_path, stage):
    scene = load_scene(scene_path)
    st = scene.stages[stage]
    n = FE_POSITIONS_DEFAULT
    life_n, ok_n, _, _, dn_n = _life(scene, st, n)
    life_2n, ok_2n, _, _, dn_2n = _life(scene, st, 2 * n)
    assert ok_n and ok_2n                      # the resolution check passes at both counts
    # the target: <= 1 % from N to 2N at the default N (measured 0.00 %, +0.01 %, -0.62 %)
    assert life_2n == pytest.approx(life_n, rel=0.01)
    # the jump sequence does not depend on the position count in number (measured 36 / 36, 42 / 41, 23 / 23;
    # +-1: the last jump stops at the allowable). Their sizes do, with the rate-controlled jump, by up to
    # 39 % on the planet-ring (18.7 % with controller="profile"; docs/fe_wear.md), and the life not
    assert abs(dn_n.size - dn_2n.size) <= 1


@pytest.mark.slow
def test_internal_mesh_agrees_with_the_direct_simulation_and_the_profile_gap_does_not(planet_ring):
    scene, st = planet_ring
    # wear sets the sharing: the allowable wear is ~250 x the tooth deflection P'/c'
    assert scene.allowable_wear_mm > 100 * st.load_n_mm / st.mesh_stiffness_n_mm2
    direct = simulate_wear(st.geometry, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2, KD,
                           (st.meshes_per_input_rev1, st.meshes_per_input_rev2), scene.allowable_wear_mm)
    life_pair, ok_pair, _, shift_pair, _ = _life(scene, st, 2 * FE_POSITIONS_DEFAULT)
    assert ok_pair
    # the 3 % (measured -0.09 %): where wear, not elasticity, sets the sharing the converged FE
    # must give the direct simulation's life
    assert life_pair == pytest.approx(direct.life_revolutions, rel=0.03)
    # the cure bites: the FE contact following the worn gap while the wear goes to the nominal point
    # alternates the pair loads (roughness 3.4 against the limit 0.2) and loses a fifth of the life
    # (measured -23 %); 10 % is far outside the converged runs' < 1 % and far inside the measured loss
    life_prof, ok_prof, rough_prof, shift_prof, _ = _life(scene, st, 2 * FE_POSITIONS_DEFAULT, gap="profile")
    assert not ok_prof and rough_prof > 1.0
    assert life_prof < 0.9 * life_pair
    # and for the reason docs/fe_wear.md gives: the load/deposit shift's odd-even gain 1 - 2 delta/Delta turns
    # negative beyond half a spacing. Worn-profile gap: the FE contact moved 2.4 spacings off the deposit
    # point (measured 29 um at 12.3 um spacing); pair gap: only the FE's elastic offset (0.05 spacings)
    assert shift_prof > 0.5
    assert shift_pair < 0.25
