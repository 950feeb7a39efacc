"""A band that may narrow (``GearWearSurrogate(band_narrow=True)``, ``build-gear --adaptive --band-narrow``): the
calibration factor on the GP's standard deviation is the finite-sample conformal rank of the left-out runs'
z = |residual| / sd itself, below 1 where the GP's sd is pessimistic, instead of at least 1.

Shown on synthetic runs whose FE/fast departure is a smooth trend plus a scatter of sd 0.002 in log life: below the
GP's white-noise floor (``fe_noise`` 0.005, the converged FE's own scatter), so the GP's sd overstates the left-out
error, as on the shipped build's runs at 100-10^4 load groups. The reference is the conformal rank written out here
on the model's own left-out z-scores; the band's width is checked through ``predict_tau_rows`` against the same GP
with the factor >= 1."""
from __future__ import annotations

import math

import numpy as np
import pytest

from lifepredict.gears.surrogate_model import GearWearSurrogate
from surrogate.gear_loo import NARROW_FLOOR, band_factor
from surrogate.gear_model import features

from gear_synthetic_runs import conformal_rank, fit_closed_form, two_kinds


def _runs(seed=1):
    kind = dict(departure=lambda g, r: 0.1 * np.log10(g["load_group"]) + r.normal(0.0, 0.002),
                wear_over_load=lambda r: 10 ** r.uniform(1.3, 3.9), edge_lo=0.5, edge_hi=0.4, peak_at=0.3)
    return two_kinds(20, 0, seed, kind, kind)


def test_band_factor_narrows_only_when_asked():
    z = np.linspace(0.05, 1.0, 19)            # 20 scores would put the rank at the max; 19: the 18th smallest
    assert band_factor(z, 2.0) == 1.0                                   # the GP's own sd is the floor
    assert band_factor(z, 2.0, narrow=True) == pytest.approx(conformal_rank(z, 2.0, floor=None), rel=1e-12)
    assert band_factor(z, 2.0, narrow=True) < 1.0
    assert band_factor(np.zeros(12), 2.0, narrow=True) == NARROW_FLOOR    # a positive factor, even on exact runs
    wide = 5.0 * z                                                      # where the GP is optimistic, both widen alike
    assert band_factor(wide, 2.0) == band_factor(wide, 2.0, narrow=True) > 1.0


def test_a_narrow_model_has_the_narrowest_band_that_covers_its_left_out_runs(tmp_path):
    from surrogate.persist import load_estimator, save_estimator

    pts = _runs()
    narrow = fit_closed_form(pts, band_narrow=True)
    wide = fit_closed_form(pts)
    # the premise: the GP is pessimistic here (the factor >= 1 model is clipped at 1)
    assert wide.band_scale_ == 1.0 and wide.band_scale_by_mesh_ == {"external": 1.0, "internal": 1.0}
    f = conformal_rank(narrow.cv_z_, narrow.band_sigma, floor=None)
    assert f < 0.6                     # sd 0.002 against the floor 0.005: the GP's sd about 2x the left-out error
    # exact: the same stored floats through the same one division (as tests/test_gear_surrogate_regime_band.py)
    assert narrow.band_scale_ == pytest.approx(f, rel=1e-12)
    assert narrow.band_scale_by_mesh_["external"] == pytest.approx(f, rel=1e-12)
    # covers >= 90 % of the left-out lives, and a factor at the next smaller score would not cover the rank's count
    k = narrow.band_sigma * f
    assert np.mean(narrow.cv_z_ <= k * (1 + 1e-12)) >= 0.9
    assert np.mean(narrow.cv_z_ < k * (1 - 1e-12)) < math.ceil((narrow.cv_z_.size + 1) * 0.9) / narrow.cv_z_.size
    # the same GP (the factor enters no fit): both fits run the same code on the same points and seed in this
    # process, so they agree to rounding; rtol 1e-10 leaves room for a threaded BLAS's summation order (~1e-13
    # relative on these O(1) standardised targets) and is far below any change the factor could make (x0.5)
    np.testing.assert_allclose(narrow.gp_.predict(narrow.cv_features_)[1], wide.gp_.predict(narrow.cv_features_)[1],
                               rtol=1e-10)
    rows = pts[pts["level"] == pts["level"].max()]
    m_n, lo_n, hi_n = narrow.predict_tau_rows(rows)
    m_w, lo_w, hi_w = wide.predict_tau_rows(rows)
    np.testing.assert_allclose(m_n, m_w, rtol=1e-10)
    # log(hi / m) = band_sigma * factor * sd with the same sd: the ratio of the two half-widths is the ratio of the
    # rows' factors, to the GP's rounding (1e-9 on logs of O(0.01)); the other's are all 1 (clipped), this one's
    # are the mesh kind's f, or a regime's where that is wider (tests/test_gear_surrogate_regime_band.py)
    X = features(rows, narrow.feature_names)
    internal = rows["internal"].to_numpy(float) > 0.5
    np.testing.assert_array_equal(wide.row_band_scale(X, internal), np.ones(len(rows)))
    s = narrow.row_band_scale(X, internal)
    assert s.min() == pytest.approx(f, rel=1e-12) and s.max() < 1.0
    np.testing.assert_allclose(np.log(hi_n / m_n) / np.log(hi_w / m_w), s, rtol=1e-9)
    back = load_estimator(save_estimator(narrow, tmp_path / "n.skops"), GearWearSurrogate)   # saved, checked on load
    assert back.band_narrow is True and back.band_scale_ == narrow.band_scale_


def test_a_model_of_before_never_narrows_and_a_bad_flag_is_refused_at_load(tmp_path):
    from surrogate.persist import load_estimator, save_estimator

    m = fit_closed_form(_runs(seed=2))
    del m.band_narrow                       # a file saved before the parameter: the class default
    assert m.band_narrow is False and m.get_params()["band_narrow"] is False
    m.band_narrow = "yes"
    with pytest.raises(ValueError, match="band_narrow is 'yes'"):
        load_estimator(save_estimator(m, tmp_path / "bad.skops"), GearWearSurrogate)
