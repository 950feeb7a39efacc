"""The wide gear surrogate's envelope leaves out contact ratios near 2 (issue 22; docs/gear_surrogate.md,
"The wide model on the converged FE").

Within 0.025 of an integer contact ratio n >= 2 the number of tooth pairs in contact changes for a moment
of the mesh cycle; the converged FE life departed there from the fast model's by -16 % .. +21 % on the
held-out physical draws (by <= 5.8 % everywhere else). A stage carries its transverse contact ratio in its
groups, checked here against the closed form of ISO 21771 (the path of contact over the base pitch, with
the operating pressure angle from the involute function), and textbook 20/40 at 20 deg: 1.64; the wide
envelope refuses a stage in the band and says which ratio, the narrow one never looks.
"""
from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import pytest

from lifepredict.gears.geometry import load_scene
from lifepredict.gears.surrogate_doe import stage_groups
from lifepredict.physics.gear_geometry import inverse_involute, involute
from surrogate.gear_doe import GearDesignSpace, contact_ratio_violation
from surrogate.gear_doe_wide import WIDE_SPACE

STEEL_PAIR = Path(__file__).parent / "data" / "spur_steel_m1_z20_40.toml"


def _iso_21771_contact_ratio(m, z1, z2, x1, x2, alpha_deg):
    a = math.radians(alpha_deg)
    aw = inverse_involute(involute(a) + 2.0 * math.tan(a) * (x1 + x2) / (z1 + z2))
    centre = m * (z1 + z2) * math.cos(a) / (2.0 * math.cos(aw))
    rb1, rb2 = m * z1 * math.cos(a) / 2.0, m * z2 * math.cos(a) / 2.0
    ra1, ra2 = m * z1 / 2.0 + m * (1.0 + x1), m * z2 / 2.0 + m * (1.0 + x2)
    path = math.sqrt(ra1**2 - rb1**2) + math.sqrt(ra2**2 - rb2**2) - centre * math.sin(aw)
    return path / (math.pi * m * math.cos(a))


def test_a_stage_carries_its_contact_ratio():
    sc = load_scene(STEEL_PAIR)
    g = stage_groups(sc, sc.stages[0])
    # same closed form, written out independently: round-off only
    assert g.contact_ratio == pytest.approx(_iso_21771_contact_ratio(1.0, 20, 40, 0.0, 0.0, 20.0), rel=1e-12)
    assert g.contact_ratio == pytest.approx(1.64, abs=0.005)      # textbook value of 20/40, 20 deg, unshifted
    assert g.to_dict()["contact_ratio"] == g.contact_ratio


@pytest.mark.parametrize("eps, refused", [(2.0, True), (1.99, True), (2.024, True), (1.974, False),
                                          (2.026, False), (1.64, False), (1.02, False), (2.99, True)])
def test_the_band_is_within_the_gap_of_an_integer_from_two_up(eps, refused):
    why = contact_ratio_violation(eps, 0.025)
    assert bool(why) is refused
    if refused:
        assert f"contact ratio = {eps:.4g} is within 0.025 of {round(eps)}" in why


def test_the_wide_envelope_refuses_the_band_and_the_narrow_one_does_not_look():
    sc = load_scene(STEEL_PAIR)
    g = stage_groups(sc, sc.stages[0])
    assert WIDE_SPACE.violations(g) == []
    why = WIDE_SPACE.violations(replace(g, contact_ratio=2.01))
    assert why == [contact_ratio_violation(2.01, WIDE_SPACE.contact_ratio_gap)]
    narrow = GearDesignSpace()
    assert narrow.violations(replace(g, contact_ratio=2.01)) == narrow.violations(g)
    # a table row without the column (a design table of before) is not refused for it
    assert contact_ratio_violation(None, 0.025) == ""
