"""The FE correction of the gear surrogate stays 0 unless the runs it was not trained on insist (issue 22;
docs/gear_surrogate.md, "A correction that stays 0 unless the data insist").

``GearWearSurrogate(shrinkage="loo")`` multiplies the GP correction by the weight w in [0, 1] that minimises
the leave-one-run-out squared life error, sum (w m_-B - y)^2 (``loo_weight``: least squares through the
origin, clipped). Shown on synthetic training runs whose FE/fast ratio is known:

* a smooth function of one group (what a correction is for): the left-out runs are predicted, w ~ 1;
* a scatter per run that no feature explains (what the wide campaign's correction mostly learned): the
  left-out predictions do not carry over, w ~ 0, and the model is the fast one with a band calibrated on
  the same weighted left-out lives.
"""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from lifepredict.gears.surrogate_model import GearWearSurrogate
from surrogate.gear_doe import GearDesignSpace
from surrogate.gear_loo import loo_weight

from gear_synthetic_runs import run_points


def test_loo_weight_is_the_clipped_least_squares_slope_through_the_origin():
    m = np.array([0.1, -0.2, 0.3, 0.05])
    y = 0.6 * m
    assert loo_weight(y, m) == pytest.approx(0.6, rel=1e-12)
    y = np.array([0.02, -0.01, 0.0, 0.04])
    assert loo_weight(y, m) == pytest.approx(float(m @ y / (m @ m)), rel=1e-12)
    assert loo_weight(-m, m) == 0.0 and loo_weight(3.0 * m, m) == 1.0   # clipped to [0, 1]
    assert loo_weight(y, np.zeros(4)) == 0.0                            # no correction to weigh


def _runs(correction, n_runs=40, seed=0):
    """Curve points of ``n_runs`` synthetic runs over the narrow design space: FE tau = (H / r0) exp(c), with
    c = ``correction(x1, rng)`` the same at every wear level of a run (a run-level departure)."""
    rng = np.random.default_rng(seed)
    return pd.DataFrame([p for k in range(n_runs)
                         for p in run_points(k, rng, lambda g, r: correction(g["x1"], r), lambda r: 1e3 * 10 ** r.uniform(0, 1))])


def _fit(points, refit=True, shrinkage="loo"):
    # refitted folds, as the adaptive build uses with shrinkage (surrogate_adaptive._fit)
    return GearWearSurrogate(cv_refit=refit, fe_noise=0.005, shrinkage=shrinkage, n_jobs=1).fit(
        points, GearDesignSpace().to_dict())


def _smooth(x1, rng):
    return 0.2 * (x1 - 0.25) / 0.25


def _scatter(x1, rng):
    return rng.normal(0.0, 0.05)


def test_a_correction_that_carries_over_keeps_nearly_its_full_weight():
    m = _fit(_runs(_smooth, n_runs=24))
    # the left-out runs of a smooth one-group function are predicted to within the GP's interpolation error,
    # so the slope of y on m_-B is close to 1 (0.8: a 20 % shrink would be a poor fit of a noiseless smooth c)
    assert 0.8 <= m.correction_weight_ <= 1.0


def test_a_correction_that_does_not_carry_over_is_weighted_down():
    """A scatter per run that no feature explains (sd 0.05), 24 runs. The weight is an estimate: refitted
    folds gave 0.21, 0.11, 0.10 and 0 on seeds 0..3 (the left-out means are small and noisy, so the slope is
    too), where folds with the hyper-parameters of the full fit gave 0.85, 1, 1 and 1 (their length scales
    were chosen on the left-out run too). What must hold on any seed: the weight minimises the left-out
    squared life error over [0, 1], so it is at least as good there as no correction (0) and the full one (1)."""
    m = _fit(_runs(_scatter, n_runs=24, seed=0))
    assert m.correction_weight_ < 0.5
    res, m_loo = m.cv_residuals_, m.cv_correction_     # w m_-B - y and m_-B at the left-out lives
    y = m.correction_weight_ * m_loo - res
    err_w = float(np.sum(res ** 2))
    assert err_w <= float(np.sum(y ** 2)) * (1 + 1e-12)                 # no correction
    assert err_w <= float(np.sum((m_loo - y) ** 2)) * (1 + 1e-12)       # the full correction
    # the band is calibrated on the same weighted left-out lives: >= 90 % of them inside (conformal rank)
    assert np.mean(m.cv_z_ <= m.band_sigma * m.band_scale_ * (1 + 1e-12)) >= 0.9


def test_without_shrinkage_the_weight_is_one_as_before():
    m = _fit(_runs(_scatter, n_runs=12), refit=False, shrinkage=None)
    assert m.correction_weight_ == 1.0 and m.shrinkage is None


def test_the_weight_is_saved_and_checked_on_load(tmp_path):
    from surrogate.persist import load_estimator, save_estimator

    m = _fit(_runs(_scatter, n_runs=12), refit=False)
    p = save_estimator(m, tmp_path / "m.skops")
    back = load_estimator(p, GearWearSurrogate)
    assert back.correction_weight_ == m.correction_weight_ and back.shrinkage == "loo"
    with pytest.raises(Exception, match="shrinkage must be None or 'loo'"):
        GearWearSurrogate(shrinkage="median").fit(_runs(_scatter, n_runs=4), GearDesignSpace().to_dict())
