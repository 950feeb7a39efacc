"""Friction across the pitch point on the tooth-pair FE (issue 21 item 6; fem/tooth_friction.py).

Each flank node's friction follows its own sliding sign(u1 - u2), hat-averaged on the mortar vertices,
so a band that straddles the pitch point carries friction of both signs. References: mu = 0 (at the
pitch point the friction resultant vanishes by the antisymmetry of the sliding about it); the torque
balance in gross sliding, sum P (1 + mu xi / rb1) = P', away from it; an independent quadrature of the
hat-averaged sign.
"""
import math
from pathlib import Path

import numpy as np
import pytest

from fem.tooth_contact import ToothContactModel
from fem.tooth_friction import mortar_signs
from lifepredict.gears.fe import position_from, tooth_pair
from lifepredict.gears.geometry import load_scene
from lifepredict.physics.hertz import line_contact

STEEL = Path(__file__).parent / "data" / "spur_steel_m1_z20_40.toml"
MU = 0.3
# roll distance steps through the pitch point, in Hertz half widths b: b/8 is about one element of the
# contact zone (mesh size 0.1 b), the finest step at which two positions of the discretised band differ
STEPS = (-0.25, -0.125, 0.0, 0.125, 0.25)


@pytest.fixture(scope="module")
def sweep():
    scene = load_scene(STEEL)
    st = scene.stages[0]
    g = st.geometry
    pair = tooth_pair(scene, st)
    b = line_contact(st.load_n_mm, float(g.equivalent_radius_mm(g.xi_pitch_mm)), st.ec_mpa).b_mm
    # the pitch point as the issue gives it: roll angle 20.854 deg (1e-4 b from the exact one)
    xi0 = position_from(st, roll_angle_deg=20.854)
    assert abs(xi0 - g.xi_pitch_mm) < 1e-3 * b
    out = []
    for s in STEPS:
        m = ToothContactModel(pair, xi0 + s * b, st.load_n_mm)
        out.append((s, m.solve(st.load_n_mm), m.solve(st.load_n_mm, friction=MU)))
    return st, pair, b, out


def quantities(res):
    return {"normal load": sum(q.load_n_mm for q in res.pairs), "p_max": res.max_pressure_mpa,
            "root pinion": res.root_stress_mpa["pinion"], "root gear": res.root_stress_mpa["gear"]}


def test_pitch_point_friction_is_neutral(sweep):
    *_, out = sweep
    s, dry, wet = out[STEPS.index(0.0)]
    # the friction traction is antisymmetric about the pitch point, its resultant zero up to the band's
    # asymmetry (flank curvature changes across it, O(b/rho) = 3 %) times the friction's own effect
    # (5 % on p_max, 25 % on the root stress in gross sliding): well inside the 1 %
    for name, ref in quantities(dry).items():
        assert quantities(wet)[name] == pytest.approx(ref, rel=0.01), name


def test_friction_is_continuous_through_the_pitch_point(sweep):
    *_, out = sweep
    q = [quantities(wet) for _, _, wet in out]
    # between neighbouring roll angles (b/8 apart) within 2 % (the contract); with one sign per
    # pair the root stress stepped by ~25 % here (-mu to +mu between two neighbouring roll angles)
    for a, b_ in zip(q[:-1], q[1:]):
        for name in a:
            assert b_[name] == pytest.approx(a[name], rel=0.02), name
    # and it does turn over: the pinion root stress rises monotonically through the pitch point (the
    # friction on the pinion flank turns from towards its root to towards its tip)
    root = [x["root pinion"] for x in q]
    assert np.all(np.diff(root) > 0)


def test_gross_sliding_away_from_the_pitch_point(sweep):
    st, pair, b, _ = sweep
    # 4 b past the pitch point the zero of u1 - u2 lies beyond the band (at t = -0.36 d for this pair):
    # every loaded vertex slides one way, and the torque balance gives the normal load in closed form
    xi = st.geometry.xi_pitch_mm + 4 * b
    m = ToothContactModel(pair, xi, st.load_n_mm)
    res = m.solve(st.load_n_mm, friction=MU)
    loaded = res.bodies["pressure"] > 0
    assert np.all(np.abs(m.sign_v[loaded]) == 1.0)
    sign = float(np.sign(m.sign_v[loaded][0]))
    total = sum(q.load_n_mm for q in res.pairs)
    # the LCP solves the weighted balance to round-off; 1e-9 for the sum of ~50 forces
    assert total == pytest.approx(st.load_n_mm / (1 + MU * sign * xi / pair.rb1), rel=1e-9)


def test_mortar_sign_is_the_hat_average_of_the_sign():
    # a straight chain of 5 quadratic edges along x, sliding linear with its zero inside the third edge
    x = np.linspace(0.0, 1.0, 11)
    pts = np.vstack([x, np.zeros_like(x)])
    x0 = 0.537
    slip = 2.0 * (x - x0)
    vertices = np.arange(0, 11, 2)
    s = mortar_signs(pts, slip, vertices, [np.arange(11)])
    # independent: midpoint quadrature of N_a sign(x - x0) / integral N_a on 2e5 cells (error ~1e-5)
    xs = (np.arange(200_000) + 0.5) / 200_000
    for j, a in enumerate(vertices):
        hat = np.clip(1.0 - np.abs(xs - x[a]) / 0.2, 0.0, None)
        ref = np.sum(hat * np.sign(xs - x0)) / np.sum(hat)
        assert s[j] == pytest.approx(ref, abs=1e-4)
    assert s[0] == -1.0 and s[-1] == 1.0
    assert -1.0 < s[2] < 0.0 < s[3] < 1.0   # the vertices of the edge holding the pitch point (0.4, 0.6)
    assert math.isclose(float(np.max(np.abs(s))), 1.0)


def test_load_share_is_continuous_through_the_pitch_point_in_double_contact(tmp_path):
    # the textbook pair with profile shifts +0.5 / -0.5 (same centre distance): its pitch point lies in
    # double contact (the second pair near the pinion tip, in full sliding), so the load share is a
    # function of the roll angle there and the friction of the band at the pitch point turns over in it
    text = STEEL.read_text(encoding="utf-8")
    text = text.replace("profile_shift = 0.0", "profile_shift = 0.5", 1).replace("profile_shift = 0.0",
                                                                                "profile_shift = -0.5", 1)
    (tmp_path / "shifted.toml").write_text(text, encoding="utf-8")
    scene = load_scene(tmp_path / "shifted.toml")
    st = scene.stages[0]
    g = st.geometry
    pair = tooth_pair(scene, st)
    assert len(pair.engaged(g.xi_pitch_mm)) == 2
    b = line_contact(st.load_n_mm, float(g.equivalent_radius_mm(g.xi_pitch_mm)), st.ec_mpa).b_mm
    rows = []
    for s in (-0.125, 0.0, 0.125):
        res = ToothContactModel(pair, g.xi_pitch_mm + s * b, st.load_n_mm).solve(st.load_n_mm, friction=MU)
        rows.append({"share": res.load_share[0], **quantities(res)})
    # neighbouring roll angles (b/8) within 2 %, the load share included (measured 0.3 % per step)
    for a, b_ in zip(rows[:-1], rows[1:]):
        for name in a:
            assert b_[name] == pytest.approx(a[name], rel=0.02), name
