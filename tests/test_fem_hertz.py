"""FE contact against the Hertz closed forms (theory §2, eq. 3.2; Johnson eq. 4.45), with convergence.

Each case runs two mesh sizes; the finer one must be closer to Hertz, and both must be within a
tolerance set from the discretisation error measured when the solver was built (stated per case).
Force balance is checked on the FE fields: the support reactions of the disc carry the load.
"""
import math

import numpy as np
import pytest

from fem.scenes import build_cylinder_2d, build_pin_on_disc_3d, build_sphere_axi
from lifepredict.physics.materials import get_material

SI = get_material("si3n4")
STEEL = get_material("steel")


def _errors(scene, res, approach=True):
    hz = scene.hertz
    a_ref = getattr(hz, "a_mm", None) or hz.b_mm
    out = {"p": res.max_pressure_mpa / hz.p_max_mpa - 1.0, "a": res.contact_radius_mm / a_ref - 1.0}
    if approach:
        out["d"] = res.approach_mm / hz.approach_mm - 1.0
    return out


@pytest.fixture(scope="module")
def axi_runs():
    runs = {}
    for h in (0.1, 0.05):
        sc = build_sphere_axi(0.2, 0.794, SI, SI, mesh_size=h)
        runs[h] = (sc, sc.model.solve(0.2))
    return runs


def test_axisymmetric_sphere_converges_to_hertz(axi_runs):
    coarse = _errors(*axi_runs[0.1])
    fine = _errors(*axi_runs[0.05])
    # Q2 elements, node spacing h/2: p_max error ~0.2 % at h = a/10, ~0.05 % at a/20 (measured);
    # the half-space far field (Boussinesq on the truncated boundary) makes the approach exact to 1e-5.
    assert abs(fine["p"]) < 0.001 and abs(coarse["p"]) < 0.003
    assert abs(fine["a"]) < 0.001 and abs(coarse["a"]) < 0.002
    assert abs(fine["d"]) < 2e-4 and abs(coarse["d"]) < 2e-4
    assert abs(fine["p"]) < abs(coarse["p"])
    assert abs(fine["a"]) < abs(coarse["a"])


@pytest.mark.parametrize("blocks", [dict(), dict(domain=8.0, growth=2.0)])
def test_one_fine_layer_in_depth_converges_to_hertz(blocks):
    # depth_zone = mesh_size: one layer of fine elements under the face, then graded (half the nodes
    # of the default zone/2 deep refined zone). Same tolerances as the default mesh above. Measured:
    # 40 a / 1.25 blocks p -0.155 / -0.037 %, a +0.056 / +0.028 % (the default mesh's to 0.001 %);
    # the 8 a / 2 blocks of the peer benchmark p -0.09 / +0.02 %, a +0.03 / +0.01 %, approach
    # -0.07 % (coarse outer elements of the truncated blocks: bound 1e-3 there).
    errs = {}
    for h in (0.1, 0.05):
        sc = build_sphere_axi(0.2, 0.794, SI, SI, mesh_size=h, depth_zone=h, cache=None, **blocks)
        errs[h] = _errors(sc, sc.model.solve(0.2))
    coarse, fine = errs[0.1], errs[0.05]
    assert abs(fine["p"]) < 0.001 and abs(coarse["p"]) < 0.003
    assert abs(fine["a"]) < 0.001 and abs(coarse["a"]) < 0.002
    d_tol = 1e-3 if blocks else 2e-4
    assert abs(fine["d"]) < d_tol and abs(coarse["d"]) < d_tol
    assert abs(fine["p"]) < abs(coarse["p"]) and abs(fine["a"]) < abs(coarse["a"])


def test_axisymmetric_force_balance(axi_runs):
    sc, res = axi_runs[0.05]
    assert res.total_force_n == pytest.approx(0.2, rel=1e-12)
    # reactions of the disc's constrained dofs (far-field boundary) balance the contact force
    assert sc.model.reaction_force_n(res, "disc")[1] == pytest.approx(0.2, rel=1e-8)
    assert sc.model.reaction_force_n(res, "pin")[1] == pytest.approx(-0.2, rel=1e-8)


def test_clamped_block_approach_is_off_by_truncation():
    """Without the half-space far field the approach of a clamped 0.36 mm block is ~1 % short
    (the a/L truncation error the Boussinesq boundary values remove); pressure is unaffected."""
    sc = build_sphere_axi(0.2, 0.794, SI, SI, mesh_size=0.1, far_field="clamped")
    e = _errors(sc, sc.model.solve(0.2))
    assert abs(e["p"]) < 0.003
    assert -0.02 < e["d"] < -0.005


def test_3d_sphere_converges_to_hertz():
    errs = {}
    for h in (0.25, 0.15):
        sc = build_pin_on_disc_3d(0.2, 0.794, SI, SI, mesh_size=h, friction=0.5)
        res = sc.model.solve(0.2)
        errs[h] = _errors(sc, res)
        assert res.total_force_n == pytest.approx(0.2, rel=1e-12)
        # half model: the disc supports carry half the load, and the friction force mu*F/2
        reac = sc.model.reaction_force_n(res, "disc")
        assert reac[2] == pytest.approx(0.1, rel=1e-8)
        assert reac[0] == pytest.approx(-0.5 * 0.1, rel=1e-8)
        # identical materials on mirror-image half-space blocks: friction does not shift the pressure
        # (Dundurs beta = 0), to round-off
        centroid = np.sum(sc.model.lateral_mm[:, 0] * res.nodal_force_n) / np.sum(res.nodal_force_n)
        assert abs(centroid) < 1e-6 * sc.hertz.a_mm
    # Hex1, node spacing h: contact radius error is O(h) (1.6 % at a/4, 0.8 % at a/6.7, measured),
    # p_max 0.2 % -> 0.07 %; approach within 0.3 % (limited by the 5a half-space block, not h).
    assert abs(errs[0.15]["p"]) < 0.005 and abs(errs[0.25]["p"]) < 0.005
    assert abs(errs[0.15]["a"]) < 0.01 and abs(errs[0.25]["a"]) < 0.02
    assert abs(errs[0.15]["d"]) < 0.005 and abs(errs[0.25]["d"]) < 0.005
    assert abs(errs[0.15]["p"]) < abs(errs[0.25]["p"])
    assert abs(errs[0.15]["a"]) < abs(errs[0.25]["a"])


def test_plane_strain_cylinder_converges_to_hertz():
    errs = {}
    for h in (0.1, 0.05):
        sc = build_cylinder_2d(10.0, 5.0, STEEL, STEEL, mesh_size=h)
        res = sc.model.solve(10.0)
        errs[h] = _errors(sc, res, approach=False)
        assert sc.model.reaction_force_n(res, "disc")[1] == pytest.approx(10.0, rel=1e-8)
        left, right = res.contact_edges_mm
        assert left == pytest.approx(-right, rel=1e-6)  # frictionless, identical: symmetric
    # Q2 on a 100 b clamped block: p_max 0.06 % -> 0.02 %, half width 0.08 % -> 0.03 % (measured)
    assert abs(errs[0.05]["p"]) < 0.001 and abs(errs[0.1]["p"]) < 0.002
    assert abs(errs[0.05]["a"]) < 0.001 and abs(errs[0.1]["a"]) < 0.002
    assert abs(errs[0.05]["p"]) < abs(errs[0.1]["p"])
    assert abs(errs[0.05]["a"]) < abs(errs[0.1]["a"])
    assert math.isfinite(res.approach_mm) and res.approach_mm > 0
