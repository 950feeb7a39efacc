"""Stepping of local Archard wear, tested on a STAND-IN compliance (not an FE model).

``AxisymmetricHalfSpaceStandIn`` is a rigid-ring Boussinesq influence matrix for a sphere on a
flat (Johnson 1985, sec. 3.4: uniform pressure on a disc, elliptic integrals) with a small
force-controlled active-set solve. It exists only so the stepping strategies, the
Archard bookkeeping and the checkpointing can be tested fast and independently of the
scikit-fem contact core (which is tested in its own files); it is never used by the product.
"""
import numpy as np
import pytest
from scipy.special import ellipe, ellipk

from fem.remesh import RemeshPolicy
from fem.stepping import StepControl, explicit_stability_limit_mm
from fem.wear import (WearBody, WearProcessor, argatov_contact_radius_mm,
                      contact_radius_from_pressure)
from lifepredict.physics.hertz import sphere_on_flat
from lifepredict.physics.materials import effective_modulus_mpa, get_material

R_MM, F_N, KD = 0.794, 0.2, 13.5e-9          # theory §6.2 Si3N4 pin
EC = effective_modulus_mpa(get_material("si3n4"), get_material("si3n4"))
HERTZ = sphere_on_flat(F_N, R_MM, EC)


def _disc_displacement(r, c, ec):
    """Surface displacement at r from unit pressure on a disc of radius c (Johnson eq. 3.33/3.34)."""
    r = np.asarray(r, float)
    out = np.empty_like(r)
    ins = r <= c
    out[ins] = 4 * c / (np.pi * ec) * ellipe((r[ins] / c) ** 2)
    ro = r[~ins]
    m = (c / ro) ** 2
    out[~ins] = 4 * ro / (np.pi * ec) * (ellipe(m) - (1 - m) * ellipk(m))
    return out


class AxisymmetricHalfSpaceStandIn:
    """STAND-IN compliance for stepping tests only: n rings of uniform pressure out to outer_mm."""

    def __init__(self, radius_mm, load_n, ec_mpa, outer_mm, n):
        edges = np.linspace(0, outer_mm, n + 1)
        self.coords_mm = self.radial_mm = 0.5 * (edges[1:] + edges[:-1])
        self.area_mm2 = np.pi * (edges[1:] ** 2 - edges[:-1] ** 2)
        cum = np.column_stack([_disc_displacement(self.radial_mm, c, ec_mpa) for c in edges[1:]])
        self.compliance = np.diff(np.column_stack([np.zeros(n), cum]), axis=1)
        self.initial_gap_mm = self.radial_mm**2 / (2 * radius_mm)
        self.element_height_mm = np.full(n, edges[1])
        self.refined_radius_mm = outer_mm
        self.load_n = load_n
        self._active = None

    def solve(self, offset, extra):
        g = self.initial_gap_mm + offset
        k = self.compliance + np.diag(extra)
        n = len(g)
        act = self._active.copy() if self._active is not None else g <= g.min()
        for _ in range(10 * n):
            idx = np.flatnonzero(act)
            m = len(idx)
            a = np.zeros((m + 1, m + 1))
            a[:m, :m] = k[np.ix_(idx, idx)]
            a[:m, m] = -1.0
            a[m, :m] = self.area_mm2[idx]
            sol = np.linalg.solve(a, np.concatenate([-g[idx], [self.load_n]]))
            if np.any(sol[:m] < 0):
                act[idx[sol[:m] < 0]] = False
                continue
            p = np.zeros(n)
            p[idx] = sol[:m]
            viol = ~act & (k @ p + g - sol[m] < -1e-12 * abs(sol[m]))
            if np.any(viol):
                act |= viol
                continue
            self._active = act
            return p
        raise RuntimeError("stand-in active set did not converge")

    def contact_radius_mm(self, p):
        return contact_radius_from_pressure(self.radial_mm, p)


def _processor(n=120, zone=2.0, **control):
    factory = lambda radius: AxisymmetricHalfSpaceStandIn(R_MM, F_N, EC, radius, n)  # noqa: E731
    remesh = control.pop("remesh", RemeshPolicy(height_fraction=1e9))
    return WearProcessor(factory, [WearBody("pin", KD), WearBody("disc", 0.0)], StepControl(**control),
                         remesh, refined_radius_mm=zone * HERTZ.a_mm)


def test_standin_reproduces_hertz():
    # Guard for the stand-in itself: Hertz radius and peak within 1 % at 120 rings.
    m = AxisymmetricHalfSpaceStandIn(R_MM, F_N, EC, 3 * HERTZ.a_mm, 120)
    p = m.solve(np.zeros(120), np.zeros(120))
    assert m.contact_radius_mm(p) == pytest.approx(HERTZ.a_mm, rel=0.01)
    assert p.max() == pytest.approx(HERTZ.p_max_mpa, rel=0.01)


def test_argatov_radius_and_archard_volume_implicit():
    # Argatov a^4 = a0^4 + 4 kD F s R / pi, over a range where a grows 3x (s = 196 mm).
    # 2 %: the tolerance; the discrete radius estimate at 120 rings scatters ~1 %.
    hist = _processor(tolerance=0.01).run(196.0, n_out=11)
    s = np.array(hist.distance_mm)
    a = np.array(hist.contact_radius_mm)
    ref = argatov_contact_radius_mm(HERTZ.a_mm, KD, F_N, s, R_MM)
    assert ref[-1] / ref[0] >= 3.0
    np.testing.assert_allclose(a, ref, rtol=0.02)
    # Worn volume == kD F s: force balance holds in every solve, so only round-off (0.5 % asked).
    vol = np.array(hist.volume_mm3["pin"])
    np.testing.assert_allclose(vol[1:], KD * F_N * s[1:], rtol=0.005)
    assert hist.max_wear_mm["disc"] == [0.0] * len(s)          # kD = 0: not tracked
    assert any("not tracked" in line for line in hist.log)
    assert hist.remeshes >= 1                                  # the contact outgrew the zone


def test_step_tolerance_converges():
    # Error vs a converged reference (tol 1e-4) shrinks with the tolerance and stays below it
    # (tol bounds the relative error of the wear depth, see fem.stepping).
    ref = _processor(tolerance=1e-4).run(50.0, n_out=2)
    for tol in (0.1, 0.01):
        h = _processor(tolerance=tol).run(50.0, n_out=2)
        err = abs(h.max_wear_mm["pin"][-1] / ref.max_wear_mm["pin"][-1] - 1)
        assert err < tol


def _profile_quality(hist):
    prof = hist.profiles[-1]
    shape = prof["initial_gap_mm"] + prof["wear_mm"]["pin"]
    dent = max(0.0, -float(np.min(np.diff(shape)))) / float(np.max(shape))
    p = prof["pressure_mpa"]
    dp = np.diff(p[p > 0])
    dp = dp[np.abs(dp) > 1e-9 * p.max()]
    sign_changes = int(np.sum(np.diff(np.sign(dp)) != 0))
    return dent, sign_changes, float(np.min(p))


def test_stability_stress_implicit_vs_explicit():
    """Steps of 1..100x the explicit limit 2/(kD*lambda_max(K)) (fem.stepping docstring)."""
    n = 120
    m = AxisymmetricHalfSpaceStandIn(R_MM, F_N, EC, 6 * HERTZ.a_mm, n)
    p0 = m.solve(np.zeros(n), np.zeros(n))
    act = np.flatnonzero(p0 > 0)
    lam = np.max(np.linalg.eigvals(np.linalg.inv(m.compliance[np.ix_(act, act)])).real)
    limit = explicit_stability_limit_mm(lam, KD)
    for mult in (2.5, 10.0, 100.0):
        for strategy in ("implicit", "explicit-delta", "explicit-eps"):
            proc = _processor(n=n, zone=6.0, strategy=strategy, fixed_step_mm=mult * limit,
                              remesh=RemeshPolicy(enabled=False))
            dent, changes, pmin = _profile_quality(proc.run(10 * mult * limit, n_out=2))
            if strategy == "implicit":
                # A worn sphere has at most one off-centre pressure maximum: <= 2 sign changes.
                assert dent == 0.0 and changes <= 2 and pmin >= 0.0, (mult, dent, changes)
            else:
                # Beyond the limit explicit Euler grows the grid-scale ripple: a dent (a
                # non-monotone worn profile) or a pressure checkerboard.
                assert dent > 1e-3 or changes > 4, (strategy, mult, dent, changes)
    # Below the limit explicit Euler is fine: the limit is the real one.
    proc = _processor(n=n, zone=6.0, strategy="explicit-delta", fixed_step_mm=0.5 * limit,
                      remesh=RemeshPolicy(enabled=False))
    dent, changes, _ = _profile_quality(proc.run(10 * 0.5 * limit, n_out=2))
    assert dent == 0.0 and changes <= 2


def test_resume_reproduces_uninterrupted(tmp_path):
    full = _processor(tolerance=0.02).run(60.0, n_out=7)
    ck = tmp_path / "wear.ckpt.npz"
    _processor(tolerance=0.02).run(60.0, n_out=7, checkpoint=ck, stop_after_steps=9)
    resumed = _processor(tolerance=0.02).run(60.0, n_out=7, checkpoint=ck, resume=True)
    assert resumed.distance_mm == full.distance_mm
    np.testing.assert_array_equal(resumed.max_wear_mm["pin"], full.max_wear_mm["pin"])
    np.testing.assert_array_equal(resumed.contact_radius_mm, full.contact_radius_mm)
    assert resumed.contact_solves == full.contact_solves
    assert resumed.remeshes == full.remeshes


def _hertz_line(spacing_rel, offset_rel):
    """Hertz pressure and loaded gap (Johnson 1985 eqs. 3.39, 3.41b) on nodes spacing*a apart."""
    a = HERTZ.a_mm
    r = (np.arange(0, 80) + offset_rel) * spacing_rel * a
    p0 = 2 * a * EC / (np.pi * R_MM)
    p = np.where(r < a, p0 * np.sqrt(np.clip(1 - (r / a) ** 2, 0, None)), 0.0)
    ro = np.maximum(r, a)
    u = p0 / (2 * a * EC) * ((2 * a * a - ro * ro) * np.arcsin(a / ro) + a * np.sqrt(ro * ro - a * a))
    gap = np.where(r < a, 0.0, r * r / (2 * R_MM) - a * a / R_MM + u)
    return r, p, gap


@pytest.mark.parametrize("offset", [0.1, 0.5, 0.9])
def test_contact_radius_between_nodes(offset):
    # Smooth (Hertz) edge: from the loaded gap (g ~ d^1.5) and from p^2 alone, the radius is
    # located inside the node interval to a small part of the node spacing (0.05 a here).
    r, p, gap = _hertz_line(0.05, offset)
    a, h = HERTZ.a_mm, 0.05 * HERTZ.a_mm
    assert abs(contact_radius_from_pressure(r, p, gap) - a) < 0.1 * h
    assert abs(contact_radius_from_pressure(r, p) - a) < 0.1 * h
    # Worn (rigid-like) edge: uniform pressure up to the last contact node, the gap opening with
    # the slope jump of the sphere against the worn flat, (r^2 - c^2)/(2R): the pressure carries
    # no edge information, the gap locates it.
    c = 1.013 * a
    worn_p = np.where(r < c, 80.0, 0.0)
    worn_gap = np.where(r < c, 0.0, (r * r - c * c) / (2 * R_MM))
    assert abs(contact_radius_from_pressure(r, worn_p, worn_gap) - c) < 0.1 * h
