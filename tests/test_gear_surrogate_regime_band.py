"""The band of the gear surrogate per regime of its card (``GearWearSurrogate.band_scale_by_regime_``,
``surrogate.gear_loo.regime_band_scales``, ``row_band_scale``): mesh kind x decade of the allowable wear over
the load group, calibrated by leave-one-run-out on the training runs of the regime (or of its decade, both mesh
kinds, where the regime alone has fewer than 10), with the same finite-sample conformal rank as the mesh kinds',
and used there where it is wider than the mesh kind's.

Shown on synthetic training runs whose FE/fast departure is known (as tests/test_gear_surrogate_zone_band.py):
runs at 20-80 load groups scatter by sd 0.15 in log life, runs at 1000-10^4 by sd 0.01, no run in the path-end
zone (edge rates 0.5). The reference is the conformal rank written out here on the model's own left-out z-scores,
with each row's decade taken from its features by the decade's definition (floor of log10)."""
from __future__ import annotations

import numpy as np
import pytest

from lifepredict.gears.surrogate_model import GearWearSurrogate
from surrogate.gear_doe import regime_of, wear_decade
from surrogate.gear_loo import regime_band_scales
from surrogate.gear_model import FEATURES, regime_key

from gear_synthetic_runs import conformal_rank, fit_closed_form, two_kinds


def _runs(n_low, n_high=20, seed=1):
    low = dict(departure=lambda g, r: r.normal(0.0, 0.15), wear_over_load=lambda r: 10 ** r.uniform(1.3, 1.9),
               edge_lo=0.5, edge_hi=0.4, peak_at=0.3)
    high = dict(departure=lambda g, r: r.normal(0.0, 0.01), wear_over_load=lambda r: 10 ** r.uniform(3.05, 3.95),
                edge_lo=0.5, edge_hi=0.4, peak_at=0.3)
    return two_kinds(n_low, n_high, seed, low, high)


def test_a_decade_whose_runs_scatter_more_gets_its_own_wider_band(tmp_path):
    from surrogate.persist import load_estimator, save_estimator

    m = fit_closed_form(_runs(n_low=14))
    decade = np.floor(m.cv_features_[:, FEATURES.index("log10_wear_over_load_group")]).astype(int)
    low = decade == 1
    assert low.sum() == 14 and set(decade[~low]) == {3}       # one life row per run; the first 14 are at 1e1..1e2
    assert m.band_scale_by_zone_ == {}                          # no run in the path-end zone
    # exact comparisons: both sides are the same stored floats (cv_z_, band_sigma) through the same one division,
    # or np.maximum / np.where picks of them (as tests/test_gear_surrogate_zone_band.py)
    # no internal run: an internal regime takes its decade's factor, here the external runs'
    want = {regime_key(i, d): conformal_rank(m.cv_z_[sel], m.band_sigma) for d, sel in ((1, low), (3, ~low)) for i in (False, True)}
    assert m.band_scale_by_regime_ == pytest.approx(want, rel=1e-12)
    mesh = m.band_scale_by_mesh_["external"]
    assert m.band_scale_by_regime_[regime_key(False, 1)] > mesh          # the data insist: 15x the scatter
    s = m.row_band_scale(m.cv_features_, m.cv_internal_)
    np.testing.assert_array_equal(s[low], np.full(low.sum(), m.band_scale_by_regime_[regime_key(False, 1)]))
    np.testing.assert_array_equal(s[~low], np.full((~low).sum(), max(mesh, m.band_scale_by_regime_[regime_key(False, 3)])))
    # calibrated: >= 90 % of the decade's left-out lives inside its band, where the overall factor covered fewer
    assert np.mean(m.cv_z_[low] <= m.band_sigma * s[low] * (1 + 1e-12)) >= 0.9
    back = load_estimator(save_estimator(m, tmp_path / "m.skops"), GearWearSurrogate)    # saved, checked on load
    assert back.band_scale_by_regime_ == m.band_scale_by_regime_
    np.testing.assert_array_equal(back.row_band_scale(m.cv_features_, m.cv_internal_), s)


def test_a_model_fitted_before_the_regime_band_predicts_as_before():
    """A model without the attribute (a file of before) has each row at its mesh kind's factor."""
    m = fit_closed_form(_runs(n_low=14))
    del m.band_scale_by_regime_
    s = m.row_band_scale(m.cv_features_, m.cv_internal_)
    np.testing.assert_array_equal(s, np.full(s.size, m.band_scale_by_mesh_["external"]))


def test_a_regime_with_few_runs_takes_its_decades_factor_and_a_thin_decade_none():
    """Decade 1: 12 external and 4 internal left-out runs, the internal ones scattered most: the external regime has
    its own factor, the internal one its decade's (all 16). Decade 2: 6 runs, no entry."""
    z_ext, z_int, z_thin = np.linspace(0.1, 2.2, 12), np.array([3.0, 5.0, 6.0, 8.0]), np.linspace(0.1, 9.0, 6)
    z = np.r_[z_ext, z_int, z_thin]
    internal = np.r_[np.zeros(12, bool), np.ones(4, bool), np.zeros(6, bool)]
    decade = np.r_[np.ones(16, int), np.full(6, 2)]
    got = regime_band_scales(z, internal, decade, 2.0)
    assert got == pytest.approx({regime_key(False, 1): conformal_rank(z_ext, 2.0),
                                 regime_key(True, 1): conformal_rank(np.r_[z_ext, z_int], 2.0)}, rel=1e-12)
    assert got[regime_key(True, 1)] > got[regime_key(False, 1)]


def test_the_regime_key_names_the_cards_regime():
    """The key is the card's regime label without its materials, with the decade of ``regime_of``."""
    groups = {"load_group": 1e-4, "wear_group": 3.7e-3, "z1": 20.0, "ratio": 2.0, "x1": 0.0, "x2": 0.0,
              "freq_ratio": 1.0, "nu": 0.3, "internal": True, "e_ratio": 1.0, "nu_ratio": 1.0}
    mesh, dec, _ = regime_of(groups)
    assert dec == wear_decade(37.0) == 1
    assert regime_key(True, dec) == "internal, wear/load 1e1..1e2"
    np.testing.assert_array_equal(wear_decade(np.array([10.0, 99.9, 100.0, 9999.0])), [1, 1, 2, 3])


def test_the_page_names_the_regimes_wider_than_one():
    """The page's "Gear surrogate" card names each regime's band factor that widens the band (above the narrowest
    mesh kind's: 1 on a model that never narrows), and none when no regime does (a model of before, or every
    factor 1)."""
    from lifepredict.report.html import _surrogate_card

    sur = {"used": True, "stages": {}, "trained_on": "runs", "band_sigma": 2.0, "band_scale": 1.0,
           "band_scale_by_mesh": {"external": 1.0, "internal": 1.2}, "band_scale_by_zone": {},
           "band_scale_by_regime": {regime_key(False, 1): 1.94, regime_key(True, 3): 1.0},
           "not_computed": "the worn pass"}
    page = _surrogate_card(sur)
    assert "at least 1.94 (external, wear/load 1e1..1e2)" in page
    assert "1e3..1e4" not in page
    assert "wear/load" not in _surrogate_card({**sur, "band_scale_by_regime": {regime_key(True, 3): 1.0}})
    assert "wear/load" not in _surrogate_card({k: v for k, v in sur.items() if k != "band_scale_by_regime"})
    # a model whose band may narrow (band_narrow): a regime's factor below 1 that still widens its mesh kind's is
    # named, one below every mesh kind's is not
    narrow = {**sur, "band_scale": 0.48, "band_scale_by_mesh": {"external": 0.47, "internal": 0.71},
              "band_scale_by_regime": {regime_key(False, 1): 0.516, regime_key(True, 2): 0.032}}
    page = _surrogate_card(narrow)
    assert "at least 0.516 (external, wear/load 1e1..1e2)" in page and "1e2..1e3" not in page
