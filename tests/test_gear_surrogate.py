"""Gear wear surrogate (issue 11 item 3): the dimensional analysis it rests on, the Winkler path's
exact linearity (its low fidelity), the shipped model against held-out FE flank wear runs, its
envelope, and save = load. References: the groups' scale invariance on the simulators
themselves, FE runs the fit never saw (their lives in the model card are re-run here for one
case), and the direct simulation."""
from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from lifepredict.gears.geometry import load_scene
from lifepredict.gears.surrogate_doe import (GearDesignSpace, case_of, simulate, stage_groups, valid_design)
from pathlib import Path

STEEL_PAIR = Path(__file__).parent / "data" / "spur_steel_m1_z20_40.toml"
PLANETARY = Path(__file__).parents[1] / "lifepredict" / "data" / "planetary_si3n4.toml"

SPACE = GearDesignSpace()


@pytest.fixture(scope="module")
def design():
    d, _ = valid_design(SPACE, 6, seed=11)
    return d


def test_winkler_flank_wear_grows_exactly_linearly_in_cycles(design):
    """The Winkler path's rates do not change with wear (quasi-steady sharing), so every flank node's
    wear is rate x N: tau r0 / H = 1 for the deepest point, the low fidelity of eq. 8.32."""
    from lifepredict.gears.surrogate_model import add_descriptors, curve_points

    for i in range(3):
        c = case_of(design.iloc[i])
        rows = simulate(c, f"k{i}", i, method="winkler")
        pts = add_descriptors(curve_points(rows))
        ratio = pts["tau"] * pts["r0"] / pts["wear"]
        assert len(pts) >= 6
        assert np.max(np.abs(ratio - 1.0)) < 1e-12


def test_wear_time_and_groups_are_scale_free(design):
    """Eq. 8.29-8.31: the same groups on a 0.1 mm module, another modulus and kD give the same
    (tau, H) curve (Winkler path, to round-off) and the same tooth-pair FE load sharing and
    p/Ec at a mesh position (FE, to the mesher's round-off)."""
    for i in range(2):
        c = case_of(design.iloc[i])
        a = simulate(c, "a", 0, method="winkler")
        b = simulate(replace(c, module_mm=0.1, e_mpa=304_000.0, kd=3e-7), "b", 0, method="winkler")
        assert np.allclose(a["tau"], b["tau"], rtol=1e-10, atol=0)
        assert np.allclose(a["wear"], b["wear"], rtol=1e-10, atol=1e-15)
    from fem.tooth_contact import ToothContactModel
    from lifepredict.gears.fe import tooth_pair

    c = case_of(design.iloc[0])
    out = []
    for cc in (c, replace(c, module_mm=0.1, e_mpa=304_000.0)):
        scene, st = cc.scene_and_stage()
        g = st.geometry
        xi = g.xi_start_mm + 0.3 * (g.xi_end_mm - g.xi_start_mm)
        res = ToothContactModel(tooth_pair(scene, st), xi, st.load_n_mm).solve(st.load_n_mm)
        out.append((np.array([q.load_n_mm for q in res.pairs]) / st.load_n_mm,
                    np.array([q.max_pressure_mpa for q in res.pairs]) / st.ec_mpa))
    assert np.allclose(out[0][0], out[1][0], rtol=1e-6, atol=1e-9)
    assert np.allclose(out[0][1], out[1][1], rtol=1e-6)


def test_stage_groups_of_the_shipped_planetary():
    """q = n2 z2 / (n1 z1): 1/N on the sun mesh, N on the ring mesh (a ring tooth meets every planet)."""
    sc = load_scene(PLANETARY)
    sp, pr = (stage_groups(sc, st) for st in sc.stages)
    assert sp.freq_ratio == pytest.approx(1 / 3, rel=1e-12)
    assert pr.freq_ratio == pytest.approx(3.0, rel=1e-12)
    st = sc.stages[0]
    assert sp.load_group == pytest.approx(st.load_n_mm / (st.ec_mpa * sc.module_mm), rel=1e-15)
    # its friction 0.5 is all a frictionless space refuses it for; a space admitting friction takes it
    assert sp.friction == pr.friction == 0.5
    assert SPACE.violations(sp) == SPACE.violations(pr) == [
        "friction = 0.5: this model admits frictionless scenes only (no held-out FE runs with friction scored it)"]
    admits = replace(SPACE, friction=(0.0, 0.8))
    assert admits.violations(sp) == [] and admits.violations(pr) == []
    pair = load_scene(STEEL_PAIR)
    assert SPACE.violations(stage_groups(pair, pair.stages[0])) == []


def test_envelope_names_what_is_outside():
    sc = load_scene(STEEL_PAIR)
    g = stage_groups(sc, sc.stages[0])
    assert any("pressure angle" in r for r in SPACE.violations(replace(g, pressure_angle_deg=25.0)))
    assert any(r.startswith("load_group") for r in SPACE.violations(replace(g, load_group=1e-2)))
    assert any("Young's moduli" in r for r in SPACE.violations(replace(g, e_ratio=1.5)))
    assert any(r.startswith("x1") for r in SPACE.violations(replace(g, x1=0.8)))
    assert replace(SPACE, friction=(0.0, 0.8)).violations(replace(g, friction=0.9)) == [
        "friction = 0.9 is outside [0, 0.8], the range its held-out FE runs with friction covered"]

# ----------------------------------------------------------------------------- shipped model
@pytest.fixture(scope="module")
def shipped():
    from lifepredict.gears.surrogate_build import shipped_card_path
    from lifepredict.gears.surrogate_life import shipped_model

    return shipped_model(), json.loads(shipped_card_path().read_text(encoding="utf-8"))


def _held_out_lives(shipped, which: str = "reported"):
    """(relative life errors, band covers the FE life, regime) of a held-out draw of the card, predicted here by
    the loaded model (the FE lives are those of the runs: test_a_held_out_fe_life_... re-runs one). ``which``:
    "stop", the draw the adaptive build's stop rule read (``adaptive.stop_holdout``); "reported", the card's
    ``holdout``, a second draw (another seed) that only the final model was scored on; "friction", the draw
    with the tooth friction uniform over the envelope's range (``friction_holdout``). The held-out designs
    are rebuilt from the card (``holdout_design``: the physical draws, their seed, quota and replacements)."""
    from lifepredict.gears.surrogate_adaptive import holdout_design
    from lifepredict.gears.surrogate_model import initial_descriptors

    model, card = shipped
    cases = {"reported": lambda: card["holdout"]["cases"], "stop": lambda: card["adaptive"]["stop_holdout"]["cases"],
             "friction": lambda: card["friction_holdout"]["cases"]}[which]()
    d = holdout_design(card, which)
    errors, covered, regimes = [], [], []
    for c in cases:
        scene, st = case_of(d.iloc[c["case_id"]]).scene_and_stage()
        pred = model.stage_life_tau(stage_groups(scene, st), initial_descriptors(scene, st))
        errors.append(pred["mean"] / c["fe_life_tau"] - 1.0)
        covered.append(pred["lo"] <= c["fe_life_tau"] <= pred["hi"])
        regimes.append(d.iloc[c["case_id"]]["regime"])
    return np.abs(errors), np.array(covered), np.array(regimes)


def _assert_card_figures(by_regime, errors, regimes):
    # the card says the same: its figures are these predictions from the same stored GP arrays and the same
    # deterministic unworn mesh pass, so a newer BLAS moves each life by summation order only (~1e-12 relative,
    # test_score_is_sklearns_r2_...), hence each |error| by ~1e-12 absolute. Every regime's max is >= 1 % and
    # its median >= 0.3 % on both shipped draws, so rel 1e-9 allows >= 3e-12 absolute: above that shift, and
    # far below any change of the model (the smallest error digit printed in the docs is 1e-4)
    for row in by_regime:
        e = errors[regimes == row["regime"]]
        assert row["max_abs_life_error"] == pytest.approx(float(np.max(e)), rel=1e-9)
        assert row["median_abs_life_error"] == pytest.approx(float(np.median(e)), rel=1e-9, abs=1e-12)


def test_shipped_model_vs_held_out_fe_runs(shipped):
    """Issue 22's targets, literally, in every regime separately (mesh kind x decade of allowable wear over
    load group x one or two materials: 12 regimes): >= 10 held-out converged FE runs the model never saw,
    drawn uniformly in the physical parameters (not in the gear groups the training runs were drawn in);
    life error median <= 3 %, max <= 10 %, the band covering the FE life in >= 90 %. Scored are the FE runs
    that are a reference (test_unresolved_fe_runs_are_neither_trained_on_nor_scored). The lives are
    predicted here by the loaded model, not read from the card. This is the card's ``holdout`` (seed 63), the
    draw that neither the fit, the picks nor the stop rule read, scored once by the final model; the draw the
    stop rule read is the next test."""
    errors, covered, regimes = _held_out_lives(shipped, "reported")
    _, card = shipped
    assert card["adaptive"]["reported_holdout"]["read_by_stop_rule"] is False
    assert len(set(regimes)) == 12 == len(card["holdout"]["by_regime"])
    for r in sorted(set(regimes)):
        e, c = errors[regimes == r], covered[regimes == r]
        assert len(e) >= 10, r
        assert np.median(e) <= 0.03, (r, e)
        assert np.max(e) <= 0.10, (r, e)
        assert np.mean(c) >= 0.90, (r, c)
    _assert_card_figures(card["holdout"]["by_regime"], errors, regimes)
    assert card["holdout"]["coverage"] == pytest.approx(float(np.mean(covered)), abs=1e-12)


def test_the_shipped_band_is_the_narrowest_that_covers_its_left_out_runs(shipped):
    """The shipped model was built with ``--band-narrow``: its factors are the conformal rank of its own stored
    left-out z-scores, unclipped (``band_factor``), and below 1 for both mesh kinds (the GP's sd is pessimistic
    there: docs/gear_surrogate.md, "A band that may narrow"). Exact: the same stored floats through the same one
    division. The held-out coverage this keeps, per regime and draw, is what the tests above and below assert."""
    from surrogate.gear_loo import band_factor

    model, card = shipped
    assert model.band_narrow is True and card["adaptive"]["settings"]["band_narrow"] is True
    assert "--band-narrow" in card["build"]["command"]
    kind = np.asarray(model.cv_internal_, bool)
    assert model.band_scale_ == band_factor(model.cv_z_, model.band_sigma, narrow=True) < 1.0
    for name, flag in (("external", False), ("internal", True)):
        want = band_factor(model.cv_z_[kind == flag], model.band_sigma, narrow=True)
        assert model.band_scale_by_mesh_[name] == want < 1.0
        assert card["band_scale_by_mesh"][name] == pytest.approx(want, rel=1e-12)


def test_the_card_reports_a_draw_no_rule_read(shipped):
    """The card's ``holdout`` (the test above) is a second physical draw (another seed, the same quota of 10
    resolved runs per regime) beside the one the stop rule read (``adaptive.stop_holdout``, seed 62); the two share
    no design. The stop rule's draw's figures are what the loaded model gives (to 1e-9), whatever they are:
    docs/gear_surrogate.md states them (the targets held in 11 of 12 regimes; the miss is a single design whose
    life the model puts 18 % short, inside its band)."""
    errors, covered, regimes = _held_out_lives(shipped, "stop")
    _, card = shipped
    ad = card["adaptive"]
    assert ad["reported_holdout"]["read_by_stop_rule"] is False
    assert ad["reported_holdout"]["seed"] != ad["stop_holdout"]["seed"]
    assert len(set(regimes)) == 12 == len(ad["stop_holdout"]["by_regime"])
    assert all((regimes == r).sum() >= 10 for r in set(regimes))
    _assert_card_figures(ad["stop_holdout"]["by_regime"], errors, regimes)
    from lifepredict.gears.surrogate_adaptive import holdout_design

    a, b = holdout_design(card, "reported"), holdout_design(card, "stop")
    keys = ["phys_module_mm", "phys_z1", "phys_z2", "phys_torque_n_mm"]
    assert not set(map(tuple, a[keys].to_numpy())) & set(map(tuple, b[keys].to_numpy()))


def test_held_out_fe_runs_with_friction(shipped):
    """The envelope admits tooth friction 0..0.8 (``design_space.friction``) although every training run is
    frictionless: friction enters the life through the pairs' torque balance, in the fast model (the GP's base)
    as in the FE. The card's ``friction_holdout`` scores that: a physical draw (its own seed, 10 resolved runs per
    regime) with mu uniform over the range, FE runs WITH friction, which no fit, pick or stop rule read. Its
    figures are what the loaded model gives (1e-9, as above); over the whole draw the issue's targets for the
    median and the coverage hold, and the median in every regime. The max per regime is stated in
    docs/gear_surrogate.md as it is: one regime at 10-100 load groups, the hard decade, misses it."""
    model, card = shipped
    fr = card["friction_holdout"]
    assert card["design_space"]["friction"] == fr["friction"] == [0.0, 0.8]
    errors, covered, regimes = _held_out_lives(shipped, "friction")
    from lifepredict.gears.surrogate_adaptive import holdout_design

    d = holdout_design(card, "friction")
    mu = d["friction"].to_numpy()[[c["case_id"] for c in fr["cases"]]]
    # the draw spans the range (uniform: 120 draws leave no gap wider than ~0.1 at this seed)
    assert mu.min() < 0.05 and mu.max() > 0.75 and np.max(np.diff(np.sort(mu))) < 0.1
    assert len(set(regimes)) == 12 and all((regimes == r).sum() >= 10 for r in set(regimes))
    _assert_card_figures(fr["by_regime"], errors, regimes)
    assert np.median(errors) <= 0.03 and np.mean(covered) >= 0.90
    for r in sorted(set(regimes)):
        assert np.median(errors[regimes == r]) <= 0.03, r
    # each run is its own FE case, not the frictionless twin's (the friction is in the FE cache key)
    from lifepredict.gears.surrogate_doe import case_key

    c = case_of(d.iloc[fr["cases"][0]["case_id"]])
    assert c.friction > 0 and case_key(c, "fe", 0.05) != case_key(replace(c, friction=0.0), "fe", 0.05)


def test_unresolved_fe_runs_are_neither_trained_on_nor_scored(shipped):
    """FE runs whose worn pair load alternates between mesh positions (fe_wear.load_roughness above
    ROUGHNESS_LIMIT) are no reference: the scored held-out runs are all resolved, the left-out ones all
    above the limit, and the training hashes of the fit exclude them."""
    from lifepredict.gears.fe_wear import ROUGHNESS_LIMIT

    model, card = shipped

    def unresolved(roughness, end_converged):
        # above the roughness limit, or still moving with the positions at a path end (fe_wear.end_limited)
        return roughness > ROUGHNESS_LIMIT or end_converged is False or end_converged == 0.0

    assert all(not unresolved(c["fe_load_roughness"], c.get("fe_end_converged")) for c in card["holdout"]["cases"])
    assert all(unresolved(c["fe_load_roughness"], c.get("fe_end_converged")) for c in card["holdout"]["unresolved_cases"])
    un = card["provenance"]["unresolved_runs"]
    assert un["roughness_limit"] == ROUGHNESS_LIMIT
    left_out = {r["case_hash"] for r in un["fe"]}
    assert all(unresolved(r["load_roughness"], r.get("end_converged")) for r in un["fe"])
    # the build met some: held-out draws left out and replaced (each with the model against it anyway)
    assert card["holdout"]["unresolved_cases"] and un["holdout"]
    assert model.n_fe_runs_ == card["fe_runs"]
    # every FE case the build ran is either trained on, left out (unresolved) or failed
    failed = {r["case_hash"] for r in card["provenance"]["failed_runs"]["fe"]}
    assert not left_out & failed


@pytest.mark.slow
def test_a_held_out_fe_life_in_the_card_is_reproduced(shipped):
    """The card's held-out FE lives are FE results: one is re-run here (the fastest) and must match."""
    model, card = shipped
    from lifepredict.gears.surrogate_adaptive import holdout_design

    d = holdout_design(card)
    c = min(card["holdout"]["cases"], key=lambda c: d.iloc[c["case_id"]]["z1"] + d.iloc[c["case_id"]]["z2"])
    rows = simulate(case_of(d.iloc[c["case_id"]]), "check", c["case_id"], method="fe",
                    tol=card["adaptive"]["settings"]["tol"])
    assert float(rows["life_tau"].iloc[0]) == pytest.approx(c["fe_life_tau"], rel=1e-6)
    # and its resolution check: a scored held-out run is a resolved FE run (fe_wear.load_roughness)
    from lifepredict.gears.fe_wear import ROUGHNESS_LIMIT

    assert c["fe_load_roughness"] <= ROUGHNESS_LIMIT
    assert float(rows["load_roughness"].iloc[0]) == pytest.approx(c["fe_load_roughness"], rel=1e-6)


def test_saved_model_predicts_as_loaded(shipped, tmp_path):
    from lifepredict.gears.surrogate_model import GearWearSurrogate, initial_descriptors
    from surrogate.persist import load_estimator, save_estimator

    model, _ = shipped
    p = save_estimator(model, tmp_path / "g.skops")
    again = load_estimator(p, GearWearSurrogate)
    sc = load_scene(PLANETARY)
    for st in sc.stages:
        g, descs = stage_groups(sc, st), initial_descriptors(sc, st)
        H = np.linspace(0.005, 0.05, 7)
        for f in (1, 2):
            a, b = model.predict_tau(g, H, f, descs[f - 1]), again.predict_tau(g, H, f, descs[f - 1])
            for x, y in zip(a, b):
                assert np.array_equal(x, y)


def test_model_refuses_outside_its_envelope(shipped):
    """The shipped planetary and the steel pair (56 load groups: wear comparable with its deflection) lie
    inside the wide envelope (docs/gear_surrogate.md); a pressure angle of 28 deg (trained 14.5-25), an
    allowable wear above 10^4 load groups, a transverse contact ratio within 0.025 of 2 and friction above 0.8
    do not."""
    from surrogate.gear_doe_wide import WIDE_SPACE

    model, _ = shipped
    # the envelope is the wide space itself (whose coverage tests/test_gear_surrogate_wide.py measures) with
    # friction up to 0.8 (scored by the card's friction_holdout: test_held_out_fe_runs_with_friction)
    assert GearDesignSpace.from_dict(model.design_space_) == replace(WIDE_SPACE, friction=(0.0, 0.8))
    sc = load_scene(PLANETARY)
    for st in sc.stages:
        assert model.envelope_violations(stage_groups(sc, st)) == []
    pair = load_scene(STEEL_PAIR)
    assert model.envelope_violations(stage_groups(pair, pair.stages[0])) == []
    g = stage_groups(sc, sc.stages[0])
    assert any("pressure_angle_deg = 28 is outside the trained range [14.5, 25]" in r
               for r in model.envelope_violations(replace(g, pressure_angle_deg=28.0)))
    assert any("above the trained 10000" in r
               for r in model.envelope_violations(replace(g, load_group=g.wear_group / 2e4)))
    assert any("contact ratio" in r for r in model.envelope_violations(replace(g, contact_ratio=2.01)))
    assert any(r.startswith("friction = 0.85 is outside [0, 0.8]")
               for r in model.envelope_violations(replace(g, friction=0.85)))


# ----------------------------------------------------------------------------- report
def _calibration():
    from lifepredict.calibration.window import WearCalibration

    return WearCalibration.load(Path(__file__).parents[1] / "lifepredict" / "data" / "si3n4_calibration.json")


def test_report_uses_the_surrogate_inside_its_envelope(tmp_path, shipped):
    """Plain report on the shipped planetary: the life is the surrogate's (method.extrapolation =
    surrogate), equal to the model's own stage life scaled by the kD quantiles (eq. 8.26), and the
    report names the model band."""
    from lifepredict.gears.surrogate_model import initial_descriptors
    from lifepredict.report.page import run_report

    model, _ = shipped
    cal = _calibration()
    p = run_report(PLANETARY, cal, tmp_path / "rep", force=True)
    assert p["method"]["extrapolation"] == "surrogate" and p["method"]["wear"] == "fe"
    assert p["surrogate"]["used"] is True
    sc = load_scene(PLANETARY)
    taus = []
    for st in sc.stages:
        t = model.stage_life_tau(stage_groups(sc, st), initial_descriptors(sc, st))["mean"]
        taus.append(t * sc.module_mm / (cal.kd * st.load_n_mm * st.meshes_per_input_rev1))
    n50 = min(taus) * cal.kd / p["kd_quantiles"]["p50"]
    assert p["life_cycles"]["p50"] == pytest.approx(n50, rel=1e-6)
    lo, hi = p["surrogate"]["life_band_cycles_at_kd"]
    assert lo < min(taus) < hi
    assert any("gear surrogate" in w for w in p["warnings"])
    html = (tmp_path / "rep" / "report.html").read_text(encoding="utf-8")
    assert "<h3>Gear surrogate</h3>" in html


def test_report_falls_back_to_the_direct_simulation_outside_and_says_why(tmp_path):
    """A 28 deg pressure angle is outside the trained design (14.5-25 deg): the direct (Winkler) simulation
    gives the life, method.extrapolation is giwm, and the warning and the JSON name the reason."""
    import tomllib

    from lifepredict.design.spec import to_toml
    from lifepredict.report.page import run_report

    d = tomllib.loads(STEEL_PAIR.read_text(encoding="utf-8"))
    d["scene"]["pressure_angle_deg"] = 28.0
    scene = tmp_path / "pair28.toml"
    scene.write_text(to_toml(d), encoding="utf-8")
    p = run_report(scene, _calibration(), tmp_path / "rep", force=True)
    assert p["method"]["extrapolation"] == "giwm" and p["surrogate"]["used"] is False
    assert "pressure_angle_deg = 28 is outside the trained range [14.5, 25]" in p["surrogate"]["reason"]
    assert any(w.startswith("gear surrogate not used: outside its envelope") for w in p["warnings"])
    direct = run_report(scene, _calibration(), tmp_path / "rep2", force=True, surrogate=False)
    assert p["life_cycles"] == direct["life_cycles"]


def test_an_internal_limiting_mesh_is_flagged_as_less_certain(shipped):
    """Most internal meshes' FE flank wear is not resolved in mesh positions (docs/fe_wear.md), so a
    surrogate life limited by an internal mesh says so; an external one does not."""
    from lifepredict.calibration.window import OperatingWindow, WearCalibration
    from lifepredict.gears.surrogate_adaptive import holdout_design
    from lifepredict.gears.surrogate_life import predict_life_surrogate

    model, card = shipped
    cal = WearCalibration(kd=1e-8, kd_ci95=(1e-8, 1e-8), window=OperatingWindow((1.0, 1e5), (1e-3, 1e6)),
                          source="test")
    d = holdout_design(card)
    by_kind = {}
    for c in card["holdout"]["cases"]:
        row = d.iloc[c["case_id"]]
        by_kind.setdefault(bool(row["internal"]), row)
    assert set(by_kind) == {True, False}
    for internal, row in by_kind.items():
        scene, _ = case_of(row).scene_and_stage()
        res = predict_life_surrogate(scene, cal, model, force=True)
        flagged = any("is an internal mesh" in w for w in res.warnings)
        assert flagged is internal


def test_score_is_sklearns_r2_of_predict_on_a_points_table(shipped):
    """GearWearSurrogate.score (inherited from surrogate.gp.EstimatorParams; it raised
    AttributeError while the class had no ``predict``): scikit-learn's regressor score, R^2 of
    ``predict(X)`` against y, on a table of what ``fit`` takes: here the held-out FE lives of the
    card at the FE's limiting flank and allowable wear. ``predict`` is ``predict_tau``'s mean row by
    row (a batch and a single-row GP mean differ by the BLAS's summation order: 1e-12 relative)."""
    import pandas as pd
    from sklearn.metrics import r2_score

    from lifepredict.gears.surrogate_adaptive import holdout_design
    from lifepredict.gears.surrogate_model import DESCRIPTORS, initial_descriptors

    model, card = shipped
    d = holdout_design(card)
    rows, y, single = [], [], []
    for c in card["holdout"]["cases"][:6]:
        scene, st = case_of(d.iloc[c["case_id"]]).scene_and_stage()
        groups, descs = stage_groups(scene, st), initial_descriptors(scene, st)
        f = c["fe_limiting_flank"]
        H = float(groups.wear_group)
        rows.append({**groups.to_dict(), **{k: descs[f - 1][k] for k in DESCRIPTORS}, "internal": float(groups.internal),
                     "wear": H, "flank": f})
        y.append(c["fe_life_tau"])
        single.append(model.predict_tau(groups, [H], f, descs[f - 1])[0][0])
    X = pd.DataFrame(rows)
    pred = model.predict(X)
    np.testing.assert_allclose(pred, single, rtol=1e-12)
    assert model.score(X, y) == pytest.approx(r2_score(y, pred), rel=1e-12)
    w = np.linspace(0.5, 2.0, len(y))
    assert model.score(X, y, sample_weight=w) == pytest.approx(r2_score(y, pred, sample_weight=w), rel=1e-12)
    assert model.score(X, y) > 0.9          # held-out lives within 10 % (the card's targets)
