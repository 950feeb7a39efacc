"""A contact off the involute (the mate's tip meeting the pinion's root fillet, below its form circle) is
refused by the tooth-pair FE with the geometric reason, not "reduce the mesh size" (9 of 74 internal design
points of the gear surrogate's build failed with that misleading advice; no mesh size helps them).

Case: a design point of the build (internal 18/54, module 1, x 0.117 / 0.286): the path of contact starts
at roll 0.2524 mm on the pinion, radius 8.4610 mm, while the rack-generated involute of the pinion begins at
its form circle 8.4715 mm (``fem.gear_mesh.tooth_outline``, the generating rack's fillet: the independent
reference). The first FE position (roll 0.3754 mm) puts its contact zone on the fillet."""
import math

import pytest

from fem.gear_mesh import tooth_outline
from fem.tooth_contact import ToothContactModel
from lifepredict.errors import InputError
from lifepredict.gears.fe import tooth_pair
from lifepredict.gears.surrogate_doe import case_of

ROW = {"z1": 18, "z2": 54, "x1": 0.11662346214026802, "x2": 0.2862395555222378, "internal": True,
       "load_group": 1.2241224865873228e-05, "wear_group": 0.031004144217646655,
       "freq_ratio": 0.5547323059868097, "nu": 0.23663520153300374, "module_mm": 1.0, "e_mpa": 200000.0,
       "kd": 1e-08}


def test_contact_below_the_form_circle_is_refused_with_its_reason():
    scene, st = case_of(ROW).scene_and_stage()
    pair, g = tooth_pair(scene, st), st.geometry
    r_start = math.hypot(pair.rb1, g.xi_start_mm)
    r_form = tooth_outline(pair.pinion).form_radius_mm
    assert r_start < r_form                  # the geometry: the path starts on the pinion's fillet
    xi = g.xi_start_mm + 0.5 / 12 * g.base_pitch_mm     # FEMeshWear's first position
    with pytest.raises(InputError) as exc:
        ToothContactModel(pair, xi, st.load_n_mm, mesh_size=0.05)
    msg = str(exc.value)
    assert "below its form circle" in msg and "a finer mesh does not help" in msg
    assert f"{r_form:.5g}" in msg


def test_a_position_on_the_involute_builds():
    """The same mesh one position further (roll 0.62 mm, radius above the form circle) builds: the refusal is
    the contact's place on the flank, not the design as a whole."""
    scene, st = case_of(ROW).scene_and_stage()
    pair, g = tooth_pair(scene, st), st.geometry
    xi = g.xi_start_mm + 1.5 / 12 * g.base_pitch_mm
    assert math.hypot(pair.rb1, xi) > tooth_outline(pair.pinion).form_radius_mm
    model = ToothContactModel(pair, xi, st.load_n_mm)
    assert len(model.points) >= 1
