"""The wide design space of the gear surrogate, its held-out draws in physical parameters and the adaptive
design of experiments (issue 22 items 1 and 2). No FE run here (one takes 10-140 s): where a build is
needed, the FE run of each point is replaced by the real Winkler simulation of the same point, as
tests/test_gear_surrogate_build_cli.py does; the Winkler path's life is exactly H / r0 (its rates do
not change with wear, docs/gears.md), so a surrogate trained on it must give c_FE = 0 and reproduce the
held-out lives to round-off: an independent closed form for the realisation of a physical draw as its
1 mm reference point (same groups, same wear time) with two materials and any pressure angle.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

import lifepredict.gears.surrogate_doe as doe
from lifepredict.gears.surrogate_doe import case_of, fe_validity, stage_groups, valid_design, validity
from lifepredict.gears.surrogate_wide import PhysicalSpace, envelope_coverage, physical_holdout
from surrogate.gear_doe import WIDE_DEFAULTS, GearDesignSpace, latin_design, undercut_limit
from surrogate.gear_doe_wide import WIDE_SPACE


@pytest.fixture(scope="module")
def wide_design():
    return valid_design(WIDE_SPACE, 24, seed=3)[0]


def test_the_wide_sampler_respects_its_ranges_and_the_geometry_checks(wide_design):
    d = wide_design
    s = WIDE_SPACE
    assert len(d) == 24
    assert d["z1"].between(*s.z1).all() and (d["z2"] >= s.z1[0]).all()
    assert d["pressure_angle_deg"].between(*s.pressure_angle_deg).all()
    ext = ~d["internal"].astype(bool)
    assert d.loc[ext, "ratio"].between(*s.ratio).all() and d.loc[~ext, "ratio"].between(*s.ratio_internal).all()
    # shifts: from the undercut limit at the point's own pressure angle (or -0.5) up to 0.8
    for x, z, only_ext in (("x1", "z1", False), ("x2", "z2", True)):
        lo = np.maximum(-0.5, undercut_limit(d[z], d["pressure_angle_deg"]))
        rows = ext if only_ext else np.ones(len(d), bool)
        assert (d.loc[rows, x] >= lo[rows] - 1e-12).all() and (d[x] <= 0.8 + 1e-12).all() and (d[x] >= -0.5).all()
    two = (d["e_ratio"] != 1.0) | (d["nu_ratio"] != 1.0)
    assert 0 < two.sum() < len(d)                                   # both one and two materials drawn
    assert d.loc[two, "e_ratio"].between(*s.e_ratio).all()
    assert d["nu"].between(*s.nu).all() and (d["nu"] / d["nu_ratio"]).between(*s.nu).all()
    wol = d["wear_group"] / d["load_group"]
    assert wol.between(*s.wear_over_load).all() and d["load_group"].between(*s.load_group).all()
    for _, r in d.iterrows():
        case = case_of(r)
        assert validity(case) is None and fe_validity(case) is None
        assert WIDE_SPACE.violations(stage_groups(*case.scene_and_stage())) == []


def test_the_wide_lhs_fills_the_ranges_of_item_1():
    """A Latin hypercube of 64 points puts one point in each 1/64 of every range: the extremes of the
    pressure angle and of log(wear over load) come within 1/64 of the span of the bounds."""
    d = latin_design(WIDE_SPACE, 64, seed=0)
    a = d["pressure_angle_deg"]
    assert a.min() < 14.5 + 10.5 / 64 and a.max() > 25.0 - 10.5 / 64
    lw = np.log10(d["wear_group"] / d["load_group"])
    assert lw.min() < 1 + 3 / 64 and lw.max() > 4 - 3 / 64


def test_a_wide_realised_point_carries_its_pressure_angle_and_both_materials(wide_design):
    r = wide_design[(wide_design["e_ratio"] != 1.0)].iloc[0]
    case = case_of(r)
    g = stage_groups(*case.scene_and_stage())
    for k in ("pressure_angle_deg", "e_ratio", "nu_ratio", "load_group", "wear_group", "x1", "x2", "nu"):
        assert math.isclose(getattr(g, k), float(r[k]), rel_tol=1e-12), k
    assert math.isclose(g.freq_ratio, float(r["freq_ratio"]), rel_tol=1e-12)


def test_the_narrow_space_and_its_cases_keep_their_dictionaries():
    """The shipped build's space, design tables and FE cache keys are those of before: the wide fields are
    left out of the dictionaries at their narrow values (WIDE_DEFAULTS)."""
    from lifepredict.gears.surrogate_build import MICRO_GEAR_SPACE

    d = MICRO_GEAR_SPACE.to_dict()
    assert not MICRO_GEAR_SPACE.wide and not set(WIDE_DEFAULTS) & set(d)
    assert GearDesignSpace.from_dict(d) == MICRO_GEAR_SPACE
    case = case_of(valid_design(MICRO_GEAR_SPACE, 1, seed=20)[0].iloc[0])
    assert set(case.to_dict()) == {"z1", "z2", "x1", "x2", "internal", "load_group", "wear_group", "freq_ratio",
                                   "nu", "module_mm", "e_mpa", "kd"}
    assert WIDE_SPACE.wide and GearDesignSpace.from_dict(WIDE_SPACE.to_dict()) == WIDE_SPACE


def test_the_physical_sampler_gives_groups_inside_the_wide_space_per_regime():
    ho, tally = physical_holdout(WIDE_SPACE, 1, seed=5)
    assert len(tally["per_regime"]) == 12 and all(v == 1 for v in tally["per_regime"].values())
    assert len(ho) == 12 and ho["regime"].nunique() == 12
    p = PhysicalSpace()
    assert ho["phys_module_mm"].between(*p.module_mm).all() and ho["phys_torque_n_mm"].between(*p.torque_n_mm).all()
    assert ho["phys_pressure_angle_deg"].between(*p.pressure_angle_deg).all()
    for _, r in ho.iterrows():
        case = case_of(r)
        g = stage_groups(*case.scene_and_stage())
        assert WIDE_SPACE.violations(g) == [] and fe_validity(case) is None
        # the realised point has the draw's groups: its allowable wear over its module, its pressure angle
        assert math.isclose(g.wear_group, 1e-3 * r["phys_allowable_wear_um"] / r["phys_module_mm"], rel_tol=1e-12)
        assert math.isclose(g.pressure_angle_deg, r["phys_pressure_angle_deg"], rel_tol=1e-12)
        assert math.isclose(g.e_ratio, r["phys_e1_mpa"] / r["phys_e2_mpa"], rel_tol=1e-12)


def test_envelope_coverage_of_a_seeded_lhs_over_item_1():
    """Target: >= 95 % of the valid designs of a seeded LHS over item 1's ranges inside the envelope. The
    envelope leaves out contact ratios within 0.025 of 2 (about 4 % of the designs): 1000 points, so that
    the binomial standard deviation of a ~96 % share (0.7 %) resolves the 95 % target (150 points: 1.6 %).
    Every refusal is the contact-ratio band, which names its ratio."""
    cov = envelope_coverage(WIDE_SPACE, 1000, seed=11)
    assert cov["valid"] > 800
    assert cov["coverage"] >= 0.95, cov
    assert set(cov["outside_reasons"]) == {"contact ratio"}


def test_the_wide_envelope_computes_the_wear_over_load_it_refuses(wide_design):
    g = stage_groups(*case_of(wide_design.iloc[0]).scene_and_stage()).to_dict()
    g["load_group"] = g["wear_group"] / 5.0
    why = WIDE_SPACE.violations(g)
    assert any("= 5 is below the trained 10" in w for w in why), why


# ----------------------------------------------------------------------------- the adaptive loop
def _gp(seed=0, n=12):
    from surrogate.gp import fit_gp

    rng = np.random.default_rng(seed)
    X = rng.uniform(0.0, 1.0, size=(n, 2))
    y = np.sin(3.0 * X[:, 0]) + X[:, 1] + 0.1 * rng.normal(size=n)    # noise: a well-conditioned kernel
    return fit_gp(X, y), rng


def _posterior_var(gp, Xs_train, Zs):
    """Predictive variance (standardised) at Zs given training points Xs_train, the GP's kernel: the
    textbook formula k(z,z) + noise - k(z,X) (K + noise I)^-1 k(X,z), without the model's Cholesky."""
    K = gp.cross_kernel(Xs_train, Xs_train) + (gp.noise_level + gp.jitter) * np.eye(len(Xs_train))
    k = gp.cross_kernel(Zs, Xs_train)
    return gp.constant_value + gp.noise_level - np.einsum("ij,ji->i", k, np.linalg.solve(K, k.T))


def test_the_adaptive_loop_picks_the_widest_band_then_conditions_on_it():
    """First pick: the candidate of the largest predicted standard deviation (the model's own predict).
    Second pick: the largest variance once the first is a training point (textbook formula)."""
    from surrogate.gear_adaptive import posterior_covariance, widest_batch

    gp, rng = _gp()
    Z = rng.uniform(-0.5, 1.5, size=(40, 2))
    _, s = gp.predict(Z)
    S = posterior_covariance(gp, Z)
    np.testing.assert_allclose(np.sqrt(np.diag(S) + gp.noise_level) * gp.target_scale, s, rtol=1e-8)
    pick = widest_batch(gp, Z, 2)
    assert pick[0] == int(np.argmax(s))
    Zs = (Z - gp.feature_mean) / gp.feature_scale
    var2 = _posterior_var(gp, np.vstack([gp.X_train, Zs[pick[0]]]), Zs)
    var2[pick[0]] = -np.inf
    assert pick[1] == int(np.argmax(var2))
    # a per-row band scale weights the choice: a candidate scaled 10x wins
    w = np.ones(len(Z))
    j = int(np.argsort(s)[len(s) // 2])
    w[j] = 10.0
    assert widest_batch(gp, Z, 1, w) == [j]


def test_the_closed_form_leave_one_run_out_equals_the_explicit_one():
    """``cv_refit=False``: left-out residuals and z-scores of blocks of rows against the explicit GP fitted
    without the block (same kernel)."""
    from surrogate.gear_loo import block_loo

    gp, _ = _gp(n=30)
    y = gp.y_train * gp.target_scale + gp.target_mean
    folds = [np.arange(30) // 3 == k for k in range(10)]
    life = np.zeros(30, bool)
    life[::3] = True
    out = block_loo(gp, y, life, np.zeros(30, bool), folds)
    K = gp.cross_kernel(gp.X_train, gp.X_train) + (gp.noise_level + gp.jitter) * np.eye(30)
    for f, (y_left, m_left, sd, _) in zip(folds, out):
        r, z = m_left - y_left, np.abs(m_left - y_left) / sd
        o = ~f
        kb = K[np.ix_(f, o)]
        m = kb @ np.linalg.solve(K[np.ix_(o, o)], gp.y_train[o])
        C = K[np.ix_(f, f)] - kb @ np.linalg.solve(K[np.ix_(o, o)], kb.T)
        p = life[f]
        np.testing.assert_allclose(r, (m - gp.y_train[f])[p] * gp.target_scale, rtol=1e-7, atol=1e-12)
        np.testing.assert_allclose(z, np.abs(m - gp.y_train[f])[p] / np.sqrt(np.diag(C)[p]), rtol=1e-6)


@pytest.fixture
def fe_as_winkler(monkeypatch):
    real = doe._run
    monkeypatch.setattr(doe, "_run", lambda method, scene, st, case, tol: real("winkler", scene, st, case, tol))


def test_build_gear_adaptive_on_the_wide_space(tmp_path, capsys, fe_as_winkler):
    """The CLI's adaptive campaign end to end on Winkler runs: rounds until the budget, the card's
    held-out table per regime (12 regimes of the wide space), a model of the wide features that loads
    and gives the held-out lives to round-off (c_FE = 0 on Winkler runs, module doc)."""
    from lifepredict.cli import main
    from lifepredict.gears.surrogate_model import WIDE_FEATURES, GearWearSurrogate
    from surrogate.persist import load_estimator

    model = tmp_path / "m" / "wide.skops"
    rc = main(["surrogate", "build-gear", "--work", str(tmp_path / "w"), "--model", str(model), "--space", "wide",
               "--adaptive", "--fe-cases", "5", "--fe-seeds", "3", "--holdout-cases", "1", "--holdout-seeds", "4",
               "--batch", "2", "--budget", "9", "--pool", "12", "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    card = json.loads(model.with_suffix(".json").read_text())
    ad = card["adaptive"]
    assert [r["training_runs"] for r in ad["rounds"]] == [5, 7, 9] and ad["stop"] == "run budget 9 spent"
    assert len(card["holdout"]["by_regime"]) == 12 and out["holdout"]["n"] == 12
    assert all(len(r["picked_band_halfwidth"]) == 2 for r in ad["rounds"][:-1])
    assert card["holdout"]["max_abs_life_error"] < 1e-9
    # the card names its held-out design: the draws rebuilt from its quota, seed and replacements are the
    # scored cases (each case's allowable wear over load group, as realised, to round-off)
    from lifepredict.gears.surrogate_adaptive import holdout_design

    d = holdout_design(card)
    for c in card["holdout"]["cases"]:
        g = stage_groups(*case_of(d.iloc[c["case_id"]]).scene_and_stage())
        assert math.isclose(g.wear_group / g.load_group, c["wear_over_load"], rel_tol=1e-12)
    assert "replaced_fe_failures" in ad["holdout_draws"] and ad["settings"]["fe_noise"] == 0.005
    m = load_estimator(model, GearWearSurrogate)
    assert m.feature_names == WIDE_FEATURES and GearDesignSpace.from_dict(m.design_space_) == WIDE_SPACE
    assert "--adaptive" in card["build"]["command"]


def _small_adaptive_build(tmp_path, capsys, *flags):
    """(JSON output, card) of ``build-gear --adaptive`` on the wide space with a 5-run start block, 1 held-out run
    per regime (seed 4), batches of 2 from pools of 12, and ``flags``."""
    from lifepredict.cli import main

    model = tmp_path / "m" / "wide.skops"
    rc = main(["surrogate", "build-gear", "--work", str(tmp_path / "w"), "--model", str(model), "--space", "wide",
               "--adaptive", "--fe-cases", "5", "--fe-seeds", "3", "--holdout-cases", "1", "--holdout-seeds", "4",
               "--batch", "2", "--pool", "12", *flags, "--json"])
    assert rc == 0
    return json.loads(capsys.readouterr().out), json.loads(model.with_suffix(".json").read_text())


@pytest.mark.slow
def test_adaptive_build_scores_a_held_out_draw_with_friction(tmp_path, capsys, fe_as_winkler):
    """``--friction-max 0.8 --friction-seed S``: the envelope admits friction 0..0.8, and a third draw with mu
    uniform over it, each run WITH its friction, is scored once: the card's ``friction_holdout``. On Winkler
    runs (the fast model with the torque balance, theory §8.4.1) the model is exact, c_FE = 0: its base carries
    the friction, so the errors are round-off (< 1e-9, as the frictionless draw's), while the frictionless
    fast model is off on those runs by the friction's own effect. Bad friction flags are refused."""
    from lifepredict.cli import main
    from lifepredict.gears.surrogate_adaptive import holdout_design

    out, card = _small_adaptive_build(tmp_path, capsys, "--friction-max", "0.8", "--friction-seed", "6", "--budget", "5")
    fr = card["friction_holdout"]
    assert fr["seed"] == 6 and fr["friction"] == [0.0, 0.8] == card["design_space"]["friction"]
    assert out["friction_holdout"]["n"] == fr["holdout"]["n"] == 12 and len(fr["by_regime"]) == 12
    assert fr["holdout"]["max_abs_life_error"] < 1e-9
    assert card["build"]["fe_runs"] == card["adaptive"]["rounds"][-1]["training_runs"] + 12 + 12
    assert "--friction-max 0.8" in card["build"]["command"] and "--friction-seed 6" in card["build"]["command"]
    d = holdout_design(card, "friction")
    mu = d["friction"].to_numpy()[[c["case_id"] for c in fr["cases"]]]
    assert np.all((mu > 0) & (mu < 0.8))
    # the friction mattered on these runs: the frictionless fast model misses them
    from dataclasses import replace

    from lifepredict.gears.surrogate_model import initial_descriptors

    dry = []
    for c in fr["cases"]:
        case = replace(case_of(d.iloc[c["case_id"]]), friction=0.0)
        g, descs = stage_groups(*case.scene_and_stage()), initial_descriptors(*case.scene_and_stage())
        dry.append(min(g.wear_group / x["r0"] for x in descs) / c["fe_life_tau"] - 1.0)
    assert np.max(np.abs(dry)) > 0.02
    for bad, said in ((["--friction-max", "0.5"], "needs --friction-seed"),
                      (["--friction-seed", "6"], "needs --friction-max"),
                      (["--friction-max", "0.5", "--friction-seed", "4"], "differ from the other held-out"),
                      (["--friction-max", "-0.1", "--friction-seed", "6"], "--friction-max must be")):
        assert main(["surrogate", "build-gear", "--work", str(tmp_path / "w2"), "--model", str(tmp_path / "x.skops"),
                     "--space", "wide", "--adaptive", "--holdout-seeds", "4", *bad]) == 2
        assert said in capsys.readouterr().err
    assert not (tmp_path / "w2").exists()


def test_a_model_of_before_loads_with_the_narrow_features():
    """The model shipped until 2026-12-24 (trained without the wide features; tests/data/gear_surrogate_narrow.skops)
    loads, reads FEATURES and answers a stage of its space with the full correction (it has no weight: 1); a
    narrow stage's groups give no wide columns it would misread."""
    from pathlib import Path

    from lifepredict.gears.surrogate_build import MICRO_GEAR_SPACE
    from lifepredict.gears.surrogate_model import FEATURES, GearWearSurrogate, initial_descriptors
    from surrogate.persist import load_estimator

    m = load_estimator(Path(__file__).parent / "data" / "gear_surrogate_narrow.skops", GearWearSurrogate)
    assert m.feature_names == FEATURES and not hasattr(m, "features_")
    assert m.correction_weight_ == 1.0 and m.shrinkage is None
    assert m.gp_.X_train.shape[1] == len(FEATURES)
    scene, st = case_of(valid_design(MICRO_GEAR_SPACE, 1, seed=27)[0].iloc[0]).scene_and_stage()
    g = stage_groups(scene, st)
    life = m.stage_life_tau(g, initial_descriptors(scene, st))
    assert life["lo"] < life["mean"] < life["hi"] and np.isfinite(life["mean"])
    assert m.envelope_violations(g) == []
    assert isinstance(pd.DataFrame([g.to_dict()]), pd.DataFrame)


@pytest.mark.slow
def test_adaptive_build_reports_a_draw_its_stop_rule_never_read(tmp_path, capsys, fe_as_winkler):
    """``--report-seed``: the stop rule reads the --holdout-seeds draw (``adaptive.stop_holdout``) and the card's
    ``holdout`` is the other draw, scored once by the final model; ``holdout_design`` rebuilds that one. On
    Winkler runs the model is exact (c_FE = 0), so the targets hold on 1 run per regime at the start block and
    only the band target decides: one far below any band keeps adding runs to the budget, one above every
    band stops where the targets alone stop."""
    from lifepredict.cli import main
    from lifepredict.gears.surrogate_adaptive import adaptive_build, holdout_design

    out, card = _small_adaptive_build(tmp_path, capsys, "--report-seed", "5", "--band-target", "0.5", "--budget", "7")
    ad = card["adaptive"]
    assert ad["stop_holdout"]["seed"] == 4 and ad["reported_holdout"]["seed"] == 5
    assert out["stop_holdout"]["n"] == 12 == len(ad["stop_holdout"]["cases"])
    assert ad["reported_holdout"]["read_by_stop_rule"] is False and ad["settings"]["report_seed"] == 5
    assert len(ad["stop_holdout"]["by_regime"]) == 12 and card["holdout"]["n"] == 12
    assert card["build"]["fe_runs"] == ad["rounds"][-1]["training_runs"] + 12 + 12
    assert all(r["widest_band_halfwidth"] > 0 for r in ad["rounds"])
    assert "--report-seed 5" in card["build"]["command"] and "--band-target 0.5" in card["build"]["command"]
    d = holdout_design(card)
    scored = {c["case_id"]: c["wear_over_load"] for c in card["holdout"]["cases"]}
    for cid, wl in scored.items():
        g = stage_groups(*case_of(d.iloc[cid]).scene_and_stage())
        assert math.isclose(g.wear_group / g.load_group, wl, rel_tol=1e-12)
    stop_draw = holdout_design(card, "stop")
    assert stop_draw.equals(physical_holdout(WIDE_SPACE, 1, 4)[0])
    for c in ad["stop_holdout"]["cases"]:   # the stop rule's cases index that draw
        g = stage_groups(*case_of(stop_draw.iloc[c["case_id"]]).scene_and_stage())
        assert math.isclose(g.wear_group / g.load_group, c["wear_over_load"], rel_tol=1e-12)
    assert not np.allclose(np.sort(d["phys_torque_n_mm"].to_numpy()), np.sort(stop_draw["phys_torque_n_mm"].to_numpy()))

    for bad in (["--report-seed", "4"], ["--band-target", "0"], ["--band-target", "nan"]):  # refused, nothing run
        assert main(["surrogate", "build-gear", "--work", str(tmp_path / "w2"), "--model", str(tmp_path / "x.skops"),
                     "--space", "wide", "--adaptive", "--holdout-seeds", "4", *bad]) == 2
    assert "--report-seed 4 is the stop rule's held-out seed" in capsys.readouterr().err
    assert not (tmp_path / "w2").exists() and not (tmp_path / "x.skops").exists()

    kw = dict(space=WIDE_SPACE, start_cases=5, start_seed=3, batch=2, budget=7, pool=12, holdout_per_regime=1,
              holdout_seed=4, min_regime_runs=1)
    alone = adaptive_build(tmp_path / "w", **kw).card["adaptive"]
    assert alone["stop"] == "targets met in every regime" and len(alone["rounds"]) == 1
    strict = adaptive_build(tmp_path / "w", band_target=1e-9, **kw).card["adaptive"]
    assert strict["stop"] == "run budget 7 spent" and [r["training_runs"] for r in strict["rounds"]] == [5, 7]
    loose = adaptive_build(tmp_path / "w", band_target=1e3, **kw).card["adaptive"]
    assert loose["stop"].startswith("targets met in every regime and every band") and len(loose["rounds"]) == 1
