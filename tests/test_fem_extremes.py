"""Valid but extreme inputs of the FE processor: a correct result (exit 0, checked against the
closed form the scene carries) or one stderr line with exit 2 naming the input; no traceback.

* ``fe contact`` at tiny and large loads (docs/fe_contact.md, "Extreme loads"): the ring-on-ring
  scene crashed below ~1e4 N (pairing bins and scikit-fem's inverse map at absolute tolerances),
  the cylinder at 1e-9 N/mm gave p_max 68 % off (cancellation in the sphere profile).
* ``fe wear --stepping explicit-delta`` (docs/fe_wear.md): the seed's step rule ignored the
  forward-Euler stability limit; the pressure rang and the reported pin wear fell twice.
"""
import json

import numpy as np
import pytest

from lifepredict.cli import main

SI = ["--pin-material", "si3n4", "--disc-material", "si3n4"]


def _contact(capsys, *argv):
    code = main(["fe", "contact", *map(str, argv), "--json"])
    out = capsys.readouterr()
    assert "Traceback" not in out.err
    return code, out


# tolerances: those of the existing tests of each scene at that mesh size (tests/test_fem_cli.py,
# tests/test_fem_core.py): sphere-axi 0.5 % p_max / 1 % a at mesh 0.1, cylinder 1 % p_max at 0.2;
# ring-on-ring 3 % p_max / 5 % b (its reference is the line contact, b/R = 0.31 at the default
# load: at the small loads here b/R < 1e-5 and the FE is within 0.02 %)
HERTZ_CASES = [
    (["--scene", "sphere-axi", "--load", 1e-9, "--radius", 0.794, *SI, "--mesh-size", 0.1], 0.005, 0.01),
    (["--scene", "cylinder-2d", "--load", 1e-9, "--radius", 0.794, *SI, "--mesh-size", 0.2], 0.01, 0.02),
    (["--scene", "ring-on-ring", "--load", 1e-6, "--mesh-size", 0.2], 0.03, 0.05),
    (["--scene", "ring-on-ring", "--load", 1.0, "--mesh-size", 0.2], 0.03, 0.05),
    (["--scene", "ring-on-ring", "--load", 1e6, "--mesh-size", 0.2], 0.03, 0.05),
]


@pytest.mark.parametrize("argv,rel_p,rel_a", HERTZ_CASES, ids=lambda v: " ".join(map(str, v[1:4]))
                         if isinstance(v, list) else None)
def test_extreme_load_matches_hertz(capsys, argv, rel_p, rel_a):
    code, out = _contact(capsys, *argv)
    assert code == 0, out.err
    d = json.loads(out.out)
    assert d["max_pressure_mpa"] == pytest.approx(d["hertz"]["max_pressure_mpa"], rel=rel_p)
    assert d["contact_radius_mm"] == pytest.approx(d["hertz"]["contact_radius_mm"], rel=rel_a)
    assert d["total_force_n"] == pytest.approx(float(argv[3]), rel=1e-9)


@pytest.mark.parametrize("argv,words", [
    # below the line-contact range per mm of circumference (1 nN/mm x 62.8 mm)
    (["--scene", "ring-on-ring", "--load", "5e-8"], ["--load 5e-08 N", "6.28e-08 N"]),
    # 1 nN: in range, but the node step of a stiff tiny section is round-off 15 mm off the axis
    (["--scene", "ring-on-ring", "--load", "1e-7", "--radius", "1e-4", "--pin-E", "1.5e6", "--pin-nu", "0.2",
      "--disc-E", "1.5e6", "--disc-nu", "0.2", "--mesh-size", "0.02"], ["--load 1e-07 N", "--load >="]),
    (["--scene", "sphere-axi", "--load", "1e6", "--radius", "0.794", *SI], ["--load 1e+06 N", "<= 0.2"]),
    (["--scene", "cylinder-2d", "--load", "1e6", "--radius", "0.794", *SI], ["load 1e+06", "> 0.2"]),
    (["--scene", "sphere-axi", "--load", "1e-10", "--radius", "0.794", *SI], ["load", ">= 1e-09"]),
])
def test_extreme_load_refused_in_one_line(capsys, argv, words):
    code, out = _contact(capsys, *argv)
    assert code == 2
    assert len(out.err.strip().splitlines()) == 1, out.err
    for w in words:
        assert w in out.err


# ------------------------------------------------------------------ explicit wear stepping
def _pin_wear_run(stepping, distance_mm=30.0, n_out=9):
    """The pin-on-disc preset over its first 30 mm (two re-meshes; the explicit-delta run without
    the step cap fell by 1.3e-5 mm at its 7th output, rang to 2.4 x the Hertz peak and ended 16 %
    above the implicit run)."""
    from fem.wear_scenes import build_wear_run, load_scene

    sc = load_scene("pin-on-disc", distance_mm=distance_mm)
    hist = build_wear_run(sc, stepping=stepping).processor.run(distance_mm, n_out=n_out)
    return np.array(hist.max_wear_mm["pin"]), hist


@pytest.fixture(scope="module")
def runs():
    return {st: _pin_wear_run(st) for st in ("implicit", "explicit-delta")}


def test_explicit_delta_pin_wear_never_decreases(runs):
    w, hist = runs["explicit-delta"]
    # On one mesh a step adds kD ds p >= 0 to every node (p clipped at 0), so the max cannot fall,
    # not even by round-off (a sum of non-negatives rounds up or stays); tol: 4 ulps of the wear.
    # A re-mesh keeps the axis node, but its volume-conserving rescale moves the max by up to
    # 0.55 % (docs/fe_wear.md); the outputs here are 10^3 x that apart, so only a ringing scheme
    # (the seed's step 76 x the limit) can make the series fall.
    tol = 4 * np.finfo(float).eps * float(np.max(w))
    assert np.all(np.diff(w) >= -tol), np.diff(w)
    assert any("step capped" in line for line in hist.log)
    # the pressure relaxes: no ringing above the initial Hertz peak (the bug reached 3.2 x it)
    assert max(hist.max_pressure_mpa[1:]) <= hist.max_pressure_mpa[0]


def test_explicit_delta_agrees_with_implicit(runs):
    w_exp, _ = runs["explicit-delta"]
    w_imp, _ = runs["implicit"]
    # implicit: tolerance 0.01 bounds its relative wear error (fem.stepping); forward Euler at
    # ds <= 1/lambda_max errs by ~ds/2 x the rate's relative change per mm, 1.6 % at the first
    # output (measured 1.56 % there against implicit) and falling as the rate flattens. The two
    # errors have opposite signs at first order, so |difference| <= 0.01 + 0.016 at s = 30 mm.
    assert w_exp[-1] == pytest.approx(w_imp[-1], rel=0.026)
