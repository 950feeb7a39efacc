"""Asymmetric pin wear (theory §6.4, dissertation sec. 5.3 / Fig. 5.14) on the 3D frictional model.

Point A: PTFE pin on steel, FN 200 mN, RP 0.794 mm, kD 92e-8, s 0.55 mm (Pi_s = 0.349), mu 0.5
(the theory §6.2 mean; the dissertation gives none for A). The asymmetry comes from the
normal-tangential coupling of dissimilar materials (Dundurs beta = 0.07 for PTFE/steel, Johnson
1985 sec. 7.2): a compliant pin sliding in +x has its pressure shifted to its front.
Tolerances rest on symmetry: at mu = 0 the model (symmetric grid about x = 0, symmetric
compliance) must give an index that is round-off (< 1e-9), so anything of order 1e-3 and above is
a physical asymmetry, not noise.
"""
import numpy as np
import pytest

from fem.asymmetry import elastic_asymmetry, run_asymmetry, wear_asymmetry
from fem.wear_scenes import build_wear_run, load_scene
from lifepredict.physics.criterion import distance_for_pi_s, pi_s
from lifepredict.errors import InputError

POINT_A = dict(pin_material="ptfe", disc_material="steel", kd_pin=92e-8, kd_disc=0.0, distance_mm=0.55,
               model="3d", tolerance=0.05)


def _run(**kw):
    sc = load_scene("pin-on-disc", **{**POINT_A, **kw})
    run = build_wear_run(sc)
    el = elastic_asymmetry(run)
    hist = run.processor.run(sc.distance_mm, n_out=2)
    return sc, el, run_asymmetry(run, hist)


@pytest.fixture(scope="module")
def point_a():
    return _run(friction=0.5)


def test_index_on_closed_form_profiles():
    # symmetric cap -> 0; a cap shifted by d -> centroid d/a exactly (uniform grid, unit areas)
    x, y = np.meshgrid(np.linspace(-1, 1, 41), np.linspace(0, 1, 21))
    c = np.column_stack([x.ravel(), y.ravel()])
    area = np.ones(len(c))
    cap = np.clip(0.5 - (c[:, 0] ** 2 + c[:, 1] ** 2) / 2, 0, None)
    sym = wear_asymmetry(c, cap, area, 1.0)
    assert abs(sym.index) < 1e-14 and abs(sym.front_back) < 1e-14 and abs(sym.centerline) < 1e-14
    shifted = np.clip(0.3 - ((c[:, 0] - 0.1) ** 2 + c[:, 1] ** 2) / 2, 0, None)
    s = wear_asymmetry(c, shifted, area, 0.5)
    assert s.index == pytest.approx(0.1 / 0.5, rel=1e-3)   # cap inside the grid: exact up to quadrature
    assert s.front_back > 0 and s.centerline > 0
    with pytest.raises(InputError):
        wear_asymmetry(c[:, :1], cap, area, 1.0)
    with pytest.raises(InputError):
        wear_asymmetry(c, np.zeros(len(c)), area, 1.0)


def test_point_a_wears_more_at_the_front(point_a):
    sc, el, asy = point_a
    assert pi_s(sc.load_n, sc.pin_radius_mm, sc.ec_mpa, sc.kd_pin, sc.distance_mm) == pytest.approx(0.349, rel=0.01)
    # front (+x, leading) side worn more: all three measures positive and far above round-off
    assert asy.index > 5e-3 and asy.front_back > 1e-2
    # Fig. 5.14: the centre-line difference at mirror points is several % of the maximum wear
    assert asy.centerline > 0.03
    # At Pi_s = 0.349 the elastic deformation dominates: the worn profile keeps (within 25 %) the
    # asymmetry of the unworn pressure (the Pi_s -> infinity limit, an independent solve)
    assert asy.index == pytest.approx(el.index, rel=0.25)


def test_point_a_without_friction_is_symmetric(point_a):
    _, _, asy0 = _run(friction=0.0)
    assert abs(asy0.index) < 1e-9 and abs(asy0.centerline) < 1e-9
    assert abs(asy0.index) < 1e-6 * point_a[2].index


def test_point_b_pi_s_is_symmetric_within_tolerance(point_a):
    # The same PTFE/steel pair at point B's Pi_s (0.009148): wear dominates, the worn cap is flat
    # and symmetric; less than 15 % of point A's asymmetry survives (calibration: ~6 %). Point B's
    # own pair (Si3N4/Si3N4, beta = 0) is symmetric to round-off: tests/test_fem_wear_3d.py.
    sc_a, _, asy_a = point_a
    s_b = distance_for_pi_s(sc_a.load_n, sc_a.pin_radius_mm, sc_a.ec_mpa, sc_a.kd_pin, 0.009148)
    sc, _, asy = _run(friction=0.5, distance_mm=s_b)
    assert pi_s(sc.load_n, sc.pin_radius_mm, sc.ec_mpa, sc.kd_pin, sc.distance_mm) == pytest.approx(0.009148)
    assert 0.0 < asy.index < 0.15 * asy_a.index
    assert abs(asy.centerline) < 0.01
