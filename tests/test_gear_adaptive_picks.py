"""Picks of the adaptive gear campaign beside the training runs the model left out worst
(``surrogate.gear_adaptive.hardest_batch``, ``surrogate_adaptive.round_picks``, ``build-gear --pick mixed``).

The reference for "beside" is independent of the GP's kernel code: the Matern 5/2 kernel decreases with the
distance scaled by the standardisation and the length scales, so the candidate of the largest kernel value is
the one nearest in that metric, computed here with numpy's norm."""
from __future__ import annotations

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

import lifepredict.gears.surrogate_doe as doe
from lifepredict.gears.surrogate_adaptive import round_picks
from surrogate.gear_adaptive import hardest_batch, widest_batch


def _gp(seed=0, n=12):
    from surrogate.gp import fit_gp

    rng = np.random.default_rng(seed)
    X = rng.uniform(0.0, 1.0, size=(n, 3))
    y = np.sin(3.0 * X[:, 0]) + X[:, 1] ** 2 + 0.1 * rng.normal(size=n)
    return fit_gp(X, y), rng


def _scaled_distance(gp, a, B):
    return np.linalg.norm((B - a) / (gp.feature_scale * gp.length_scale), axis=1)


def test_the_hardest_runs_get_their_nearest_candidates_largest_error_first():
    gp, rng = _gp()
    Z = rng.uniform(-0.2, 1.2, size=(30, 3))
    hard_X = rng.uniform(0.0, 1.0, size=(3, 3))
    err = np.array([0.01, -0.30, 0.20])              # the second run is the worst, then the third (|error|)
    picked = hardest_batch(gp, Z, hard_X, err, 4)
    free = np.ones(len(Z), dtype=bool)
    for run, j in zip([1, 2, 0, 1], picked):            # round after round once every hard run had one
        d = np.where(free, _scaled_distance(gp, hard_X[run], Z), np.inf)
        assert j == int(np.argmin(d))
        free[j] = False
    assert len(set(picked)) == 4
    # excluded candidates (the band's picks of the round) are never taken
    excl = picked[:2]
    again = hardest_batch(gp, Z, hard_X, err, 3, exclude=excl)
    assert not set(again) & set(excl)
    assert again[0] == int(np.argmin(np.where(np.isin(np.arange(len(Z)), excl), np.inf,
                                              _scaled_distance(gp, hard_X[1], Z))))
    assert hardest_batch(gp, Z, hard_X[:0], err[:0], 3) == []
    assert len(hardest_batch(gp, Z[:2], hard_X, err, 5)) == 2        # no more picks than candidates


def test_a_mixed_round_is_half_band_half_beside_the_worst_left_out_runs():
    gp, rng = _gp(seed=1)
    Z = rng.uniform(-0.2, 1.2, size=(25, 3))
    scale = np.ones(len(Z))
    model = SimpleNamespace(gp_=gp, cv_features_=rng.uniform(0, 1, size=(6, 3)), cv_residuals_=rng.normal(size=6))
    band, by = round_picks(model, Z, scale, 5, "band")
    assert band == widest_batch(gp, Z, 5, scale) and by == ["band"] * 5
    mixed, by = round_picks(model, Z, scale, 5, "mixed")
    first = widest_batch(gp, Z, 3, scale)                # ceil(5 / 2) by the band
    assert mixed[:3] == first and by == ["band"] * 3 + ["loo"] * 2
    assert mixed[3:] == hardest_batch(gp, Z, model.cv_features_, model.cv_residuals_, 2, exclude=first)
    assert len(set(mixed)) == 5
    # a model that left no run out (no folds) picks by the band alone
    none = SimpleNamespace(gp_=gp)
    assert round_picks(none, Z, scale, 5, "mixed") == (widest_batch(gp, Z, 5, scale), ["band"] * 5)


@pytest.fixture
def fe_as_winkler(monkeypatch):
    real = doe._run
    monkeypatch.setattr(doe, "_run", lambda method, scene, st, case, tol: real("winkler", scene, st, case, tol))


def test_build_gear_pick_mixed(tmp_path, capsys, fe_as_winkler):
    """``build-gear --adaptive --pick mixed --band-narrow`` on Winkler runs (as tests/test_gear_surrogate_wide.py):
    each round picks one of its two by the band and one beside a left-out run; the card and the command record the
    rule and the narrowing;
    the left-out rows' features are those of the left-out lives, in their order (the mesh-kind feature column
    equals the left-out mesh kinds row for row)."""
    from lifepredict.cli import main
    from lifepredict.gears.surrogate_model import GearWearSurrogate, WIDE_FEATURES
    from surrogate.gear_loo import band_factor
    from surrogate.persist import load_estimator

    model = tmp_path / "m" / "wide.skops"
    rc = main(["surrogate", "build-gear", "--work", str(tmp_path / "w"), "--model", str(model), "--space", "wide",
               "--adaptive", "--fe-cases", "5", "--fe-seeds", "3", "--holdout-cases", "1", "--holdout-seeds", "4",
               "--batch", "2", "--budget", "9", "--pool", "12", "--pick", "mixed", "--band-narrow", "--transient", "--transient-fit", "huber",
               "--keep-rounds", str(tmp_path / "rounds"), "--json"])
    assert rc == 0
    capsys.readouterr()
    card = json.loads(model.with_suffix(".json").read_text())
    ad = card["adaptive"]
    assert [r["training_runs"] for r in ad["rounds"]] == [5, 7, 9]
    assert all(r["picked_by"] == ["band", "loo"] for r in ad["rounds"][:-1])
    assert ad["settings"]["pick"] == "mixed" and "--pick mixed" in card["build"]["command"]
    m = load_estimator(model, GearWearSurrogate)
    assert m.cv_features_.shape == (m.cv_residuals_.size, len(WIDE_FEATURES))
    col = WIDE_FEATURES.index("internal")
    np.testing.assert_array_equal(m.cv_features_[:, col] > 0.5, m.cv_internal_)
    assert math.isfinite(float(np.abs(m.cv_residuals_).max()))
    # --band-narrow reached the fit: the factor is the left-out runs' conformal rank, unclipped (band_factor)
    assert m.band_narrow is True and ad["settings"]["band_narrow"] is True
    assert "--band-narrow" in card["build"]["command"]
    assert m.band_scale_ == band_factor(m.cv_z_, m.band_sigma, narrow=True)
    # --transient --transient-fit huber reached the fit. Its runs are the Winkler path itself (fe_as_winkler), whose
    # life is H / r0 exactly (linear in cycles, so the curve points' interpolation is exact too): the transient is 0
    # to round-off (least squares measured ~6e-15, Huber's ~2e-15; 1e-9 is far below any transient the FE shows,
    # coefficients of order 1)
    assert m.transient is True and ad["settings"]["transient"] is True and "--transient" in card["build"]["command"]
    assert m.transient_fit == "huber" and ad["settings"]["transient_fit"] == "huber"
    assert "--transient-fit huber" in card["build"]["command"]
    assert m.transient_coef_.shape == (2,) and np.all(np.abs(m.transient_coef_) <= 1e-9)
    # --keep-rounds: every round's model, as fitted; the last round's is the build's model (same fit, same floats)
    kept = sorted(p.name for p in (tmp_path / "rounds").iterdir())
    assert kept == ["round-0.skops", "round-1.skops", "round-2.skops"]
    last = load_estimator(tmp_path / "rounds" / "round-2.skops", GearWearSurrogate)
    assert last.n_fe_runs_ == m.n_fe_runs_ and last.band_scale_ == m.band_scale_
    np.testing.assert_array_equal(last.cv_z_, m.cv_z_)
    assert load_estimator(tmp_path / "rounds" / "round-0.skops", GearWearSurrogate).n_fe_runs_ < m.n_fe_runs_
    with pytest.raises(SystemExit) as bad:       # argparse refuses an unknown rule before anything runs
        main(["surrogate", "build-gear", "--work", str(tmp_path / "w2"), "--model", str(tmp_path / "x.skops"),
              "--space", "wide", "--adaptive", "--pick", "worst"])
    assert bad.value.code == 2 and "invalid choice: 'worst'" in capsys.readouterr().err
    from lifepredict.errors import InputError
    from lifepredict.gears.surrogate_adaptive import adaptive_build
    from surrogate.gear_doe_wide import WIDE_SPACE

    with pytest.raises(InputError, match="pick must be one of band, mixed"):
        adaptive_build(tmp_path / "w3", WIDE_SPACE, pick="worst")
    (tmp_path / "a-file").write_text("")
    with pytest.raises(InputError, match="a-file exists and is not a folder"):     # before any FE run
        adaptive_build(tmp_path / "w3", WIDE_SPACE, keep_rounds=tmp_path / "a-file")
    with pytest.raises(InputError, match="transient_fit must be one of lstsq, huber"):
        adaptive_build(tmp_path / "w3", WIDE_SPACE, transient=True, transient_fit="l1")
    rc = main(["surrogate", "build-gear", "--work", str(tmp_path / "w4"), "--model", str(tmp_path / "y.skops"),
               "--space", "wide", "--adaptive", "--transient-fit", "huber"])    # a fit of a transient not asked for
    assert rc != 0 and "--transient-fit fits the transient's coefficients: it needs --transient" in capsys.readouterr().err
    assert not any((tmp_path / w).exists() for w in ("w2", "w3", "w4"))
