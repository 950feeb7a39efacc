"""The tooth friction in the pairs' normal loads (``gears.contact.friction_torque_factor``): the torque
balance of the driving pinion, sum_k P_k (1 + mu s_k rho1_k / rb1) = T1 / rb1, in the fast model's two
load sharings and its wear life.

References: the FE tooth pair (fem/tooth_contact.py), which closes its contact problem with its own
torque balance, its sliding signs taken from the exact involute flank curves and its pair loads from the
coupled compliance, on an external and an internal mesh in single and double contact; the water-filling
closed form's own conditions (each pair a spring c'(delta - gap)); the worn sharing's equal clearance
growth. Away from the pitch point the FE's balance and ours are the same algebra on the same geometry:
the FE's direct LCP solve holds it to round-off (~1e-16 measured), so 1e-9 leaves room for any BLAS.
Within about a Hertz half width of the pitch point the FE's friction turns over continuously across its
band (fem/tooth_friction.py) where ours takes the sign at the nominal point, so those positions are left out.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from lifepredict.errors import InputError
from lifepredict.gears.contact import friction_torque_factor, load_sharing
from lifepredict.gears.geometry import load_scene
from lifepredict.gears.wear import worn_load_sharing
from lifepredict.physics.hertz import line_contact

DATA = Path(__file__).parent / "data"
STEEL = DATA / "spur_steel_m1_z20_40.toml"
PLANETARY = Path(__file__).parents[1] / "lifepredict" / "data" / "planetary_si3n4.toml"
MU = 0.3


def _stage(path, name):
    scene = load_scene(path)
    return scene, next(s for s in scene.stages if s.name == name)


@pytest.mark.parametrize("path,name", [(STEEL, "pinion-gear"), (PLANETARY, "planet-ring")])
def test_the_torque_balance_is_the_fe_tooth_pairs(path, name):
    from fem.tooth_contact import ToothContactModel
    from lifepredict.gears.fe import tooth_pair

    scene, st = _stage(path, name)
    g = st.geometry
    pair = tooth_pair(scene, st)
    b = line_contact(st.load_n_mm, float(g.equivalent_radius_mm(g.xi_pitch_mm)), st.ec_mpa).b_mm
    singles = 0
    for frac in (0.05, 0.3, 0.45, 0.7, 0.95):
        xi = g.xi_start_mm + frac * (g.xi_end_mm - g.xi_start_mm)
        res = ToothContactModel(pair, xi, st.load_n_mm).solve(st.load_n_mm, friction=MU)
        xs = np.array([p.xi_mm for p in res.pairs])
        if np.min(np.abs(xs - g.xi_pitch_mm)) < 3 * b:
            continue
        loads = np.array([p.load_n_mm for p in res.pairs])
        f = friction_torque_factor(g, xs, MU)
        assert np.sum(f * loads) == pytest.approx(st.load_n_mm, rel=1e-9)
        # the recess side (the pinion's flank outruns the mate's) carries less than P', the approach more
        assert np.all(np.sign(f - 1.0) == np.sign([p.sliding_sign for p in res.pairs]))
        if len(loads) == 1:
            singles += 1
            assert loads[0] == pytest.approx(st.load_n_mm / f[0], rel=1e-9)
    assert singles >= 1


def test_the_elastic_sharing_with_friction_is_the_water_filling_of_the_torque_balance():
    rng = np.random.default_rng(7)
    c, load = 2.0e4, 3.0
    for _ in range(200):
        n = int(rng.integers(1, 5))
        gap = np.full(7, np.nan)
        gap[:n] = rng.uniform(0.0, 2e-4, n)
        f = np.where(np.isnan(gap), 1.0, rng.uniform(0.6, 1.4, 7))
        share, delta = load_sharing(gap, load, c, f)
        share, delta = share[0], float(delta[0])
        assert np.sum(f * share) == pytest.approx(load, rel=1e-12)
        on = ~np.isnan(gap)
        # each engaged pair is a spring from its gap: loaded ones at c (delta - gap), the others open
        loaded = share[on] > 0
        assert np.allclose(share[on][loaded], c * (delta - gap[on][loaded]), rtol=1e-12, atol=1e-15)
        assert np.all(gap[on][~loaded] >= delta - 1e-15)
    # without friction (factors 1) the sharing is the frictionless one
    gap = np.array([[0.0, 1e-5, np.nan, 3e-5]])
    assert np.allclose(load_sharing(gap, load, c, np.ones(4))[0], load_sharing(gap, load, c)[0], rtol=1e-14)


def test_the_worn_sharing_keeps_equal_clearance_growth_under_friction():
    scene, st = _stage(STEEL, "pinion-gear")
    g = st.geometry
    from lifepredict.gears.contact import pairs_at

    pos, _ = pairs_at(g, np.linspace(g.xi_start_mm, g.xi_end_mm, 41))
    n = (st.meshes_per_input_rev1, st.meshes_per_input_rev2)
    dry = worn_load_sharing(g, st.omega1_rad_s, pos, st.load_n_mm, n)
    wet = worn_load_sharing(g, st.omega1_rad_s, pos, st.load_n_mm, n, MU)
    f = friction_torque_factor(g, pos, MU)
    assert np.allclose(np.sum(f * wet, axis=1), st.load_n_mm, rtol=1e-12)
    # the pairs keep the frictionless proportions (d e_k / dN equal): one common factor per position
    ratio = np.where(dry > 0, wet / np.where(dry > 0, dry, 1.0), np.nan)
    assert np.allclose(np.nanmax(ratio, axis=1), np.nanmin(ratio, axis=1), rtol=1e-12)


def test_friction_that_would_lock_the_mesh_is_refused():
    scene, st = _stage(STEEL, "pinion-gear")
    g = st.geometry
    xi = np.array([0.5 * (g.xi_start_mm + g.xi_pitch_mm)])      # approach: s = -1
    u1 = float(xi[0] / g.rb1_mm)
    assert friction_torque_factor(g, xi, 0.9 / u1)[0] == pytest.approx(0.1, rel=1e-12)
    with pytest.raises(InputError, match="locks the mesh"):
        friction_torque_factor(g, xi, 1.1 / u1)
    with pytest.raises(InputError, match="friction"):
        friction_torque_factor(g, xi, -0.1)
