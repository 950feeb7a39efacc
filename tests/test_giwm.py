"""GIWM pin and disc wear (theory §3) against independent references.

References used: the dissertation's explicit Euler loop at fine steps (converged, Richardson),
closed-form limits (Kauzlarich & Williams eq. 3.14, constant elastic area, large-wear disc law),
the geometry of the worn pin (spherical cap volume), brentq inversion of the closed form, scipy
quadrature, Johnson's line-contact half width (hertz.line_contact), and the dissertation's
published claims (Fig. 3.7, Sarkar match of sec. 3.2.5). The Hertz initial state itself is in
tests/test_materials_hertz.py.
"""
import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from lifepredict.physics import giwm
from lifepredict.errors import InputError
from lifepredict.physics.hertz import line_contact, sphere_on_flat
from lifepredict.physics.materials import effective_modulus_mpa, get_material

SI = get_material("si3n4")
EC_SI = effective_modulus_mpa(SI, SI)
R_SI = 0.794
EC_DLC = effective_modulus_mpa(get_material("wc"), get_material("dlc"))


@pytest.fixture(scope="module")
def si_200():
    """The 200 mN Si3N4 case, kD = 13.5e-9, 500 m at 1 mm (the fit of Fig. 3.2)."""
    return giwm.pin_wear(0.2, R_SI, EC_SI, 13.5e-9, 500e3, 1.0)


def test_initial_entry_is_the_dissertation_hertz_state(si_200):
    h = sphere_on_flat(0.2, R_SI, EC_SI)
    assert si_200.distance_mm[0] == 0.0 and si_200.wear_depth_mm[0] == 0.0
    assert si_200.contact_radius_mm[0] == pytest.approx(h.a_mm, rel=1e-12)
    assert si_200.elastic_displacement_mm[0] == pytest.approx(0.2 / (2 * EC_SI * h.a_mm), rel=1e-12)
    assert si_200.mean_pressure_mpa[0] == pytest.approx(h.p_mean_mpa, rel=1e-12)
    # For s > 0 the state satisfies the coupled eqs. 3.3 + 3.6a/b exactly:
    a, hw, he = si_200.contact_radius_mm[1:], si_200.wear_depth_mm[1:], si_200.elastic_displacement_mm[1:]
    h = hw + he
    assert np.allclose(a, np.sqrt(2 * R_SI * h - h * h), rtol=1e-9)
    assert np.allclose(he, 0.2 / (2 * EC_SI * a), rtol=1e-12)
    assert np.all(np.diff(hw) > 0) and np.all(np.diff(a[1:]) > 0)


def test_pin_matches_converged_fine_step_euler(si_200):
    # The dissertation's explicit loop (eq. 3.5) is first order in ds: halving ds halves its
    # error, so 2 E(ds/2) - E(ds) (Richardson) is a second-order reference. The closed form must
    # agree with it to a small fraction of the remaining first-order difference E(ds) - E(ds/2).
    e1 = giwm.pin_wear_euler(0.2, R_SI, EC_SI, 13.5e-9, 500e3, 1.0).final()
    e2 = giwm.pin_wear_euler(0.2, R_SI, EC_SI, 13.5e-9, 500e3, 0.5).final()
    exact = si_200.final()
    for key in ("wear_depth_mm", "contact_radius_mm"):
        rich = 2 * e2[key] - e1[key]
        first_order = abs(e1[key] - e2[key])
        assert abs(exact[key] - rich) < 0.1 * first_order, key
        # and the Euler error really is first order (ratio 2 within 10 %)
        assert (e1[key] - exact[key]) / (e2[key] - exact[key]) == pytest.approx(2.0, rel=0.1)
    # 500 m of wear of the 200 mN fit: tens of micrometres (Fig. 3.2, hw axis 0..50 um)
    assert 10e-3 < exact["wear_depth_mm"] < 40e-3


def test_inverse_is_exact_against_brentq(si_200):
    # a(s) comes from a Hermite interpolant of the inverse of the closed form; compare with a
    # root solve of the closed form at random points. 1e-9 relative is 4 orders below any use.
    model = giwm._PinModel(0.2, R_SI, EC_SI)
    idx = np.random.default_rng(1).integers(1, len(si_200), 200)
    for i in idx:
        target = 13.5e-9 * 0.2 * si_200.distance_mm[i] / math.pi
        a = brentq(lambda x: model.work(x) - target, model.a_c, R_SI, xtol=1e-16, rtol=1e-15)
        assert si_200.contact_radius_mm[i] == pytest.approx(a, rel=1e-9)


def test_pin_worn_volume_is_archard_volume(si_200):
    # The worn pin is a sphere with a flat at depth hw: the removed cap has volume
    # V = pi hw^2 (3 RP - hw)/3. Archard: V = kD FN s. The GIWM spreads the load over the contact
    # radius a, which exceeds the worn flat radius by the elastic approach, so V falls short by
    # int pi (a^2 - a_w^2) dhw ~ 4 he/hw * V (first order in he/hw; derivation in docs/giwm.md).
    f = si_200.final()
    hw, he = f["wear_depth_mm"], f["elastic_displacement_mm"]
    v_cap = math.pi * hw**2 * (3 * R_SI - hw) / 3
    v_archard = 13.5e-9 * 0.2 * 500e3
    deficit = 1 - v_cap / v_archard
    assert deficit == pytest.approx(4 * he / hw, rel=0.2)          # first-order estimate
    assert abs(deficit) < 1e-3
    # Exact identity of the model: int pi a^2 dhw = kD FN ds along the curve (trapezoid error
    # on 5e5 increments ~1e-9; the first increment leaves the Hertz state, so start at index 1).
    a, w = si_200.contact_radius_mm[1:], si_200.wear_depth_mm[1:]
    work = np.sum(0.5 * math.pi * (a[1:] ** 2 + a[:-1] ** 2) * np.diff(w))
    assert work == pytest.approx(13.5e-9 * 0.2 * (500e3 - si_200.distance_mm[1]), rel=1e-6)


def test_kauzlarich_williams_fig_3_7():
    # Fig. 3.7: FN = 20 N, Ec = 109.18 GPa, RP = 1.5 mm, s up to 500 mm.
    s_end = 500.0
    big = giwm.pin_wear(20.0, 1.5, 109.18e3, 2e-6, s_end, 0.5)
    kw = giwm.kauzlarich_williams(20.0, 1.5, 2e-6, big.distance_mm)
    f = big.final()
    # Large kD: wear dominates; eq. 3.14 neglects he (relative size he/hw) and h^2 in eq. 3.6b
    # (relative size hw/2RP); the difference must stay below the sum of these two terms.
    bound = f["elastic_displacement_mm"] / f["wear_depth_mm"] + f["wear_depth_mm"] / (2 * 1.5)
    assert abs(f["wear_depth_mm"] / kw[-1] - 1) < bound
    assert abs(f["wear_depth_mm"] / kw[-1] - 1) < 0.01
    # Tiny kD: the elastic contact area dominates; K&W overestimates by two decades (Fig. 3.7,
    # 1e-5 mm against 1e-7 mm), and the GIWM tends to wear on the constant elastic area
    # pi a_c^2: hw = kD FN s/(pi a_c^2) to first order in hw/he (~1e-4 here).
    tiny = giwm.pin_wear(20.0, 1.5, 109.18e3, 2e-13, s_end, 0.5)
    kw_tiny = giwm.kauzlarich_williams(20.0, 1.5, 2e-13, [s_end])[0]
    hw = tiny.final()["wear_depth_mm"]
    assert kw_tiny / hw > 50
    a_c = tiny.params["consistent_initial_radius_mm"]
    assert hw == pytest.approx(2e-13 * 20 * s_end / (math.pi * a_c**2), rel=1e-3)


def test_consistent_start_radius_is_the_gimw_own_fixed_point():
    # At hw = 0 the GIWM relations give RP - sqrt(RP^2 - a^2) = FN/(2 Ec a), i.e.
    # a_c ~ (FN RP/Ec)^(1/3) = (4/3)^(1/3) a0 for a << RP (documented initial-state reading).
    c = giwm.pin_wear(0.2, R_SI, EC_SI, 13.5e-9, 1.0, 1.0)
    a0 = sphere_on_flat(0.2, R_SI, EC_SI).a_mm
    assert c.params["consistent_initial_radius_mm"] == pytest.approx((4 / 3) ** (1 / 3) * a0, rel=1e-3)


def test_max_pressure_variant_is_faster_wear():
    # With p = 1.5 p_mean in eq. 3.5 the model is the mean-pressure model at 1.5 s (the
    # pressure factor only rescales the distance): exact identity.
    mx = giwm.pin_wear(0.2, R_SI, EC_SI, 13.5e-9, 1000.0, 1.0, pressure="max")
    mean = giwm.pin_wear(0.2, R_SI, EC_SI, 13.5e-9, 1500.0, 1.5)
    assert np.allclose(mx.wear_depth_mm[1:], mean.wear_depth_mm[1:], rtol=1e-9)


def test_sarkar_10_2_matches_plain_13_5():
    # Sec. 3.2.5: Sarkar's law with Table 3.1 mu(s) (200 mN) and kD = 10.2e-9 gives curves "in
    # exact agreement" with the plain 13.5e-9 fit -- on a plot of 0..50 um whose data carry
    # +-1 um measurement accuracy (theory §3.4). So: the two curves must agree to better than 1 um
    # everywhere on 0..500 m, and to 1 % at 500 m (the fit target). Measured: max 0.37 um near
    # 40 m (the early mu(s) transient), 0.48 % at 500 m.
    plain = giwm.pin_wear(0.2, R_SI, EC_SI, 13.5e-9, 500e3, 10.0)
    sark = giwm.pin_wear(0.2, R_SI, EC_SI, 10.2e-9, 500e3, 10.0, sarkar=giwm.SARKAR_SI3N4[0.2])
    assert np.max(np.abs(sark.wear_depth_mm - plain.wear_depth_mm)) < 1e-3
    assert sark.final()["wear_depth_mm"] == pytest.approx(plain.final()["wear_depth_mm"], rel=0.01)
    # The factor is mu ~ 0.45..0.72 => 1.25..1.6: 10.2e-9 * 1.32 (mu -> b = 0.496) ~ 13.5e-9.
    assert 10.2e-9 * float(giwm.SARKAR_SI3N4[0.2].factor(1e9)) == pytest.approx(13.5e-9, rel=0.01)


def test_sarkar_effective_distance_against_quad():
    fr = giwm.SARKAR_SI3N4[0.4]
    s = np.array([0.0, 1.0, 1234.5, 250e3, 500e3, 5e7])
    sig = fr.effective_distance(s)
    for si, gi in zip(s, sig):
        ref = quad(lambda x: float(fr.factor(x)), 0.0, si, limit=200)[0] if si > 0 else 0.0
        assert gi == pytest.approx(ref, rel=1e-7, abs=1e-9)
    assert fr.mu(0.0) == pytest.approx(0.244 + 0.396)


def test_flat_pin_wear_is_linear():
    s = np.linspace(0, 1e4, 11)
    h = giwm.flat_pin_wear(0.5, 0.01, 1e-8, s)
    assert np.allclose(h, 1e-8 * 0.5 * s / 0.01, rtol=1e-14)


# --------------------------------------------------------------------------------- disc
def test_disc_matches_literal_per_revolution_loop():
    # The flow chart of Fig. 3.4 run literally, one revolution per increment, against the
    # closed form. The per-revolution Euler increment 2 kD FN/(pi a) is ~1e-5 of hw after a few
    # hundred revolutions and its effect on hw decays like 1/N afterwards; the Hertz start of
    # the loop adds a transient of the same order. Agreement to 1e-4 at 1e5 revolutions.
    n = 100_000
    ref = giwm.disc_wear_per_revolution(20.0, 3.175, EC_DLC, 21e-11, n, track_radius_mm=3.0)
    c = giwm.disc_wear(20.0, 3.175, EC_DLC, 21e-11, revolutions=n, track_radius_mm=3.0)
    for key in ("wear_depth_mm", "contact_radius_mm", "elastic_displacement_mm", "contact_half_length_mm"):
        assert c.final()[key] == pytest.approx(ref.final()[key], rel=1e-4), key
    assert np.allclose(c.wear_depth_mm[1000:], ref.wear_depth_mm[1000:], rtol=1e-3)
    assert c.revolutions[-1] == n and c.distance_mm[-1] == pytest.approx(n * 2 * math.pi * 3.0)


def test_disc_large_wear_closed_form_and_volume():
    # With he << hw and a^2 ~ 2 RP hw, eq. 3.7 gives dhw/dN = 2 kD FN/(pi sqrt(2 RP hw)), so
    # hw = (3 kD FN N/(pi sqrt(2 RP)))^(2/3). A large pin (RP = 50 mm) keeps hw/2RP and he/hw
    # at the per-mille level; tolerance 1 %.
    n, kd, r = 1e6, 2e-8, 50.0
    c = giwm.disc_wear(20.0, r, EC_DLC, kd, revolutions=n, every=1000)
    f = c.final()
    assert f["elastic_displacement_mm"] / f["wear_depth_mm"] < 0.01
    ref = (3 * kd * 20.0 * n / (math.pi * math.sqrt(2 * r))) ** (2 / 3)
    assert f["wear_depth_mm"] == pytest.approx(ref, rel=0.01)
    # Volume: the GIWM deepens the track centre by the centre-line sliding 2 aH of an elliptic
    # footprint, so the circular groove it implies holds 4/pi x Archard's kD FN s (theory §3.2
    # model property, see docs/giwm.md). Groove cross-section: circular segment of depth hw.
    hw = f["wear_depth_mm"]
    seg = r * r * math.acos((r - hw) / r) - (r - hw) * math.sqrt(2 * r * hw - hw * hw)
    v_groove = seg * 2 * math.pi * 3.0
    assert v_groove / (kd * 20.0 * f["distance_mm"]) == pytest.approx(4 / math.pi, rel=0.01)


def test_disc_half_length_default_is_textbook_line_contact():
    c = giwm.disc_wear(20.0, 3.175, EC_DLC, 21e-11, revolutions=1000)
    a, a_h = c.contact_radius_mm[-1], c.contact_half_length_mm[-1]
    # Fig. 3.4 = Johnson's b = sqrt(4 P' R/(pi Ec)) with P' = FN/(pi a) (docstring of disc_wear)
    assert a_h == pytest.approx(line_contact(20.0 / (math.pi * a), 3.175, EC_DLC).b_mm, rel=1e-12)
    e = giwm.disc_wear(20.0, 3.175, EC_DLC, 21e-11, revolutions=1000, half_length="eq311")
    assert e.contact_half_length_mm[-1] == pytest.approx(
        math.sqrt(20.0 * 3.175 / (math.pi * e.contact_radius_mm[-1] * math.pi * EC_DLC)), rel=1e-12)
    # aH only enters he: the wear per revolution does not depend on it, so a smaller aH (larger
    # he, wider elastic track) gives *less* wear depth.
    assert e.final()["wear_depth_mm"] < c.final()["wear_depth_mm"]
    # entry 0: the dissertation's initial state aH0 = a0
    a0 = sphere_on_flat(20.0, 3.175, EC_DLC).a_mm
    assert c.contact_radius_mm[0] == c.contact_half_length_mm[0] == pytest.approx(a0)


def test_disc_distance_and_sarkar():
    lap = 2 * math.pi * 3.0
    c = giwm.disc_wear(20.0, 3.175, EC_DLC, 21e-11, distance_mm=1000.5 * lap)
    assert c.revolutions[-1] == pytest.approx(1000.5) and c.revolutions[-2] == 1000
    fr = giwm.SarkarFriction(0.0, 0.5, 10.0)          # constant mu = 0.5 => factor sqrt(1.75)
    s = giwm.disc_wear(20.0, 3.175, EC_DLC, 21e-11, revolutions=1000, sarkar=fr)
    p = giwm.disc_wear(20.0, 3.175, EC_DLC, 21e-11 * math.sqrt(1.75), revolutions=1000)
    assert np.allclose(s.wear_depth_mm, p.wear_depth_mm, rtol=1e-9)


# ---------------------------------------------------------------------- curve + validation
def test_curve_frame_final_thinned(si_200):
    df = si_200.to_frame()
    assert list(df.columns) == ["distance_mm", "wear_depth_mm", "contact_radius_mm", "mean_pressure_mpa",
                                "elastic_displacement_mm"]
    assert si_200.final()["wear_depth_mm"] == df["wear_depth_mm"].iloc[-1]
    t = si_200.thinned(7)
    assert t.distance_mm[0] == 0 and t.distance_mm[-1] == 500e3 and len(t) == len(si_200) // 7 + 2
    g = giwm.pin_wear(0.2, R_SI, EC_SI, 13.5e-9, 10.5, 1.0)
    assert g.distance_mm[-1] == 10.5 and g.distance_mm[-2] == 10.0


@pytest.mark.parametrize("kwargs", [
    dict(kd=0.0), dict(kd=-1e-9), dict(kd=float("nan")), dict(load_n=0.0), dict(load_n=-0.2),
    dict(load_n=float("nan")), dict(radius_mm=0.0), dict(radius_mm=float("inf")), dict(ec_mpa=-1.0),
    dict(distance_mm=0.0), dict(step_mm=0.0), dict(step_mm=2.0, distance_mm=1.0), dict(pressure="peak"),
    dict(step_mm=1e-9, distance_mm=1e3),                 # too many points
    dict(kd=1e-3),                                       # spherical tip worn through
    dict(load_n=1e7),                                    # elastic contact wider than the pin
    dict(sarkar=(0.2, 0.4, 30.0)),                       # not a SarkarFriction
])
def test_pin_rejects_bad_input(kwargs):
    args = dict(load_n=0.2, radius_mm=R_SI, ec_mpa=EC_SI, kd=13.5e-9, distance_mm=500e3, step_mm=1.0)
    args.update(kwargs)
    with pytest.raises(InputError):
        giwm.pin_wear(**args)


@pytest.mark.parametrize("kwargs", [dict(), dict(revolutions=10, distance_mm=10.0), dict(revolutions=-1),
                                    dict(revolutions=10, half_length="ellipse"), dict(revolutions=10, kd=0),
                                    dict(revolutions=10, track_radius_mm=0), dict(revolutions=1e9, kd=1e-4)])
def test_disc_rejects_bad_input(kwargs):
    with pytest.raises(InputError):
        giwm.disc_wear(20.0, 3.175, EC_DLC, kwargs.pop("kd", 21e-11), **kwargs)


@pytest.mark.parametrize("abc", [(0.2, -0.1, 30.0), (-0.6, 0.5, 30.0), (0.2, 0.4, 0.0), (float("nan"), 0.4, 1.0)])
def test_sarkar_rejects_bad_parameters(abc):
    with pytest.raises(InputError):
        giwm.SarkarFriction(*abc)


def test_disc_wear_far_below_the_state_size_is_archard_linear():
    # A wear increment many orders below the elastic approach (kD 1e-12, soft Ec = 1 MPa, one
    # to three revolutions) left the inverse of work(a) flat to round-off (it used to raise
    # scipy's "x must be strictly increasing"). In that limit the contact does not change, so
    # the depth is linear in revolutions (Archard with a frozen contact): 3 revolutions = 3 x 1.
    from lifepredict.physics.giwm import disc_wear

    one = disc_wear(0.01, 1.0, 1.0, 1e-12, revolutions=1).final()
    three = disc_wear(0.01, 1.0, 1.0, 1e-12, revolutions=3).final()
    assert one["wear_depth_mm"] > 0
    assert three["wear_depth_mm"] == pytest.approx(3 * one["wear_depth_mm"], rel=1e-6)
    assert three["contact_radius_mm"] == pytest.approx(one["contact_radius_mm"], rel=1e-9)
    # 10 nN, 60 revolutions (found by the property tests: the wear depth fell at revolution 2
    # when the work(a) inverse was interpolated through round-off noise): monotone and linear.
    h = disc_wear(1.02e-08, 1.0, 1000.0, 1e-12, revolutions=60.0, track_radius_mm=1.0).wear_depth_mm
    assert np.all(np.diff(h) > 0)
    assert h[-1] == pytest.approx(60 * h[1], rel=1e-6)
