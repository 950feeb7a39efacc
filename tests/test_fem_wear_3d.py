"""3D frictional pin-on-disc wear (issue 4, theory §5 and 6.2): the 3D half model with Coulomb friction.

Point B of theory §4 / 6.2 (Si3N4 pin on Si3N4 disc, 200 mN, RP 0.794 mm, kD 13.5e-9 on both, track
radius 3 mm, s = 8.6 mm) with mu = 0.5. Identical materials have Dundurs beta = 0: in the
half-space setting friction does not couple with the normal problem (Johnson 1985 sec. 7.2), so
the frictional 3D run must reproduce the frictionless axisymmetric one up to discretisation.
"""
import json
import math

import numpy as np
import pytest

from fem.streamlines import StreamlineTrack
from fem.wear_scenes import build_wear_run, load_scene
from lifepredict.cli import main
from lifepredict.physics.giwm import pin_wear

# zone 2 (refined zone / Hertz radius): the contact grows 1.3x to 8.6 mm, no re-mesh is needed
POINT_B = dict(friction=0.5, distance_mm=8.6, tolerance=0.05, zone=2.0)


@pytest.fixture(scope="module")
def b3d():
    sc = load_scene("pin-on-disc", **POINT_B)
    run = build_wear_run(sc)
    return sc, run, run.processor.run(sc.distance_mm, n_out=3)


@pytest.fixture(scope="module")
def b_axi():
    sc = load_scene("pin-on-disc", distance_mm=POINT_B["distance_mm"])
    run = build_wear_run(sc)
    return sc, run, run.processor.run(sc.distance_mm, n_out=3)


def test_friction_selects_the_3d_model_and_logs_it(b3d):
    sc, run, hist = b3d
    assert run.model_kind == "3d"
    assert any("friction 0.5 > 0 -> 3D half model" in d for d in run.decisions)
    assert any("once per revolution" in d for d in run.decisions)
    assert any("3D half model" in line for line in hist.log)
    # the frictionless spherical pin keeps the cheaper axisymmetric model
    assert build_wear_run(load_scene("pin-on-disc", distance_mm=1.0)).model_kind == "axisymmetric"


def test_archard_volume_per_body_3d(b3d):
    # Global Archard (eq. 2.34): worn volume of each body == kD F s within 0.5 % (issue 4).
    # Pin: each implicit step puts kD ds p_i A_i on node i and the solve balances sum(p_i A_i) = F;
    # disc: the streamline field is scaled to carry the nodal force (fem.streamlines).
    sc, _, hist = b3d
    s = np.array(hist.distance_mm[1:])
    for body, kd in (("pin", sc.kd_pin), ("disc", sc.kd_disc)):
        np.testing.assert_allclose(hist.volume_mm3[body][1:], kd * sc.load_n * s, rtol=0.005)


def test_pin_wear_matches_frictionless_axisymmetric_and_giwm(b3d, b_axi):
    sc, _, hist = b3d
    _, _, ref = b_axi
    fe3 = np.array(hist.max_wear_mm["pin"][1:])
    axi = np.array(ref.max_wear_mm["pin"][1:])
    # beta = 0: same normal problem as mu = 0. 4 %: the coarse 3D mesh (Hex2, element a0/2) has
    # its Hertz peak 1.5 % high (measured), and the wear depth integrates the peak pressure.
    np.testing.assert_allclose(fe3, axi, rtol=0.04)
    np.testing.assert_allclose(hist.max_wear_mm["disc"][1:], ref.max_wear_mm["disc"][1:], rtol=0.05)
    # and it is symmetric front/back to round-off (beta = 0; see tests/test_fem_asymmetry.py)
    from fem.asymmetry import run_asymmetry

    assert abs(run_asymmetry(b3d[1], hist).index) < 1e-9
    # theory §6.2 / Fig. 5.12: FE faster than the GIWM early on (Hertz peak vs GIWM mean pressure),
    # by "tens of nm" (dissertation ~25 nm at 71 mm)
    g = pin_wear(sc.load_n, sc.pin_radius_mm, sc.ec_mpa, sc.kd_pin, sc.distance_mm, step_mm=sc.distance_mm / 2000)
    diff = fe3 - np.interp(hist.distance_mm[1:], g.distance_mm, g.wear_depth_mm)
    assert np.all(diff > 0) and np.all(diff < 50e-6)


def test_streamline_integral_against_hertz(b3d):
    # eq. 4.10 on the 3D half-model nodes: for the Hertz field p0 sqrt(1 - rho^2/a^2) the integral
    # along the streamline at offset y is p0 (pi/2) (a^2 - y^2)/a (closed form). The streamline
    # points interpolate the nodal values linearly (eqs. 4.11-4.13); with a = 1.5 a0 the radius
    # spans ~7 node spacings (a0/4) and the linear interpolant of the square-root edge is off by
    # ~h/a ~ 3 % in the line integral (measured 2.8 %), hence 4 % for |y| < 0.7 a.
    _, run, _ = b3d
    model = run.processor.model
    track = run.processor.tracks["disc"]
    a = 0.75 * model.refined_radius_mm  # a Hertz field inside the zone (refined radius 2 a0)
    p0 = 1000.0
    rho = np.hypot(*model.coords_mm.T)
    p = p0 * np.sqrt(np.clip(1 - (rho / a) ** 2, 0, None))
    line = track.revolution_integral(p)
    ref = p0 * 0.5 * math.pi * np.clip(a * a - track.y_mm**2, 0, None) / a
    inner = track.y_mm < 0.7 * a
    np.testing.assert_allclose(line[inner], ref[inner], rtol=0.04)
    # the force it carries is the nodal force (both halves): integral over y of the line integral
    y, full = track._full(line)
    assert np.trapezoid(full, y) == pytest.approx(np.sum(p * model.area_mm2), rel=1e-12)


def test_disc_wears_once_per_revolution(b3d):
    # Each disc point passes under the pin once per revolution: after s the track at y = 0 is
    # kD * (s / 2 pi R_wt) revolutions * integral p dx along the centre streamline. The pressure
    # flattens monotonically as the pin wears (the centre integral 3F/(4a) for Hertz falls as a
    # grows), so the depth lies between the first- and last-pressure values.
    sc, run, hist = b3d
    assert hist.remeshes == 0
    track = run.processor.tracks["disc"]
    revs = np.array(hist.distance_mm) / (2 * math.pi * sc.track_radius_mm)
    lines = [track.revolution_integral(prof["pressure_mpa"])[0] for prof in hist.profiles]
    assert lines[0] > lines[1] > lines[2]
    depth = hist.max_wear_mm["disc"][-1]
    assert sc.kd_disc * revs[-1] * lines[-1] < depth < sc.kd_disc * revs[-1] * lines[0]
    # the disc track is ~2a/(2 pi R_wt) of the pin's depth: negligible (theory §6.2)
    assert depth < 2e-3 * hist.max_wear_mm["pin"][-1]
    assert isinstance(track, StreamlineTrack) and track.half_model


def test_cli_runs_pin_on_disc_with_friction(tmp_path, capsys):
    scene = tmp_path / "scene.toml"
    # zone 2 as in POINT_B: the same mesh, so the cached factorisation is reused when run after it
    scene.write_text('scene = "pin-on-disc"\nfriction = 0.5\ndistance_mm = 1.0\nn_out = 2\ntolerance = 0.05\n'
                     'zone = 2.0\n', encoding="utf-8")
    code = main(["fe", "wear", "--scene", "pin-on-disc", str(scene), "--json", "--no-progress"])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["model"] == "3d"
    assert any("3D half model" in d for d in out["decisions"])
    for body in ("pin", "disc"):
        assert out["worn_volume_mm3"][body] == pytest.approx(out["archard_volume_mm3"][body], rel=0.005)
    assert main(["fe", "wear", "--scene", "pin-on-disc", "--json"] + [str(_bad(tmp_path))]) == 2


def _bad(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('model = "axisymmetric"\nfriction = 0.5\n', encoding="utf-8")
    return path
