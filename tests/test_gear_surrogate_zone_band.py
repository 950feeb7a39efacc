"""The band of the gear surrogate in the path-end zone (``GearWearSurrogate.band_scale_by_zone_``,
``row_band_scale``): calibrated by leave-one-run-out on the training runs in the zone alone (the same
finite-sample conformal rank as the mesh kinds'), used there where it is wider than the mesh kind's.

Shown on synthetic training runs whose FE/fast departure is known (as tests/test_gear_surrogate_shrinkage.py):
runs in the zone (a path end wearing at the deepest point's rate, 30 load groups) scatter by sd 0.15 in log
life, the others by sd 0.01. The reference is the conformal rank written out here on the model's own
left-out z-scores, with the zone taken from the left-out rows' features by the zone's definition."""
from __future__ import annotations

import numpy as np
import pytest

from lifepredict.gears.surrogate_model import GearWearSurrogate
from surrogate.gear_model import FEATURES

from gear_synthetic_runs import conformal_rank, fit_closed_form, two_kinds


def _runs(n_zone, n_other=20, seed=0):
    zone = dict(departure=lambda g, r: r.normal(0.0, 0.15), wear_over_load=lambda r: 30.0, edge_lo=1.0, edge_hi=0.4,
                peak_at=0.0)
    other = dict(departure=lambda g, r: r.normal(0.0, 0.01), wear_over_load=lambda r: 1e3 * 10 ** r.uniform(0, 1),
                 edge_lo=0.5, edge_hi=0.4, peak_at=0.3)
    return two_kinds(n_zone, n_other, seed, zone, other)


def _zone_of_rows(X):
    """The zone of feature rows, by its definition (written out): max(edge_lo, edge_hi) >= 0.95 and the row's wear
    over load group (10 ** the log10 feature) under 100."""
    edge = np.maximum(X[:, FEATURES.index("edge_lo")], X[:, FEATURES.index("edge_hi")])
    return (edge >= 0.95) & (10.0 ** X[:, FEATURES.index("log10_wear_over_load_group")] < 100.0)


def test_the_zone_gets_its_own_wider_band_where_its_runs_scatter_more(tmp_path):
    from surrogate.persist import load_estimator, save_estimator

    m = fit_closed_form(_runs(n_zone=14))
    zone = _zone_of_rows(m.cv_features_)
    assert zone.sum() == 14                       # one life row per run; the zone's runs are the first 14
    # exact comparisons below on any install: both sides are the same stored floats (the model's cv_z_, its
    # band_sigma) through the same one division, or np.where / np.maximum picks of them; the zone flags are far
    # from the bounds (edge 1.0 or 0.5, 30 or >= 1000 load groups) and "internal" is a stored 0.0 / 1.0
    assert m.band_scale_by_zone_["path_end"] == pytest.approx(conformal_rank(m.cv_z_[zone], m.band_sigma), rel=1e-12)
    mesh = m.band_scale_by_mesh_["external"]
    assert m.band_scale_by_zone_["path_end"] > mesh            # the data insist: the zone scatters 15x more
    # row by row: the zone's scale in the zone, the mesh kind's elsewhere
    s = m.row_band_scale(m.cv_features_, m.cv_internal_)
    np.testing.assert_array_equal(s[zone], np.full(zone.sum(), m.band_scale_by_zone_["path_end"]))
    np.testing.assert_array_equal(s[~zone], np.full((~zone).sum(), mesh))
    # calibrated: >= 90 % of the zone's left-out lives inside its band
    assert np.mean(m.cv_z_[zone] <= m.band_sigma * m.band_scale_by_zone_["path_end"] * (1 + 1e-12)) >= 0.9
    back = load_estimator(save_estimator(m, tmp_path / "m.skops"), GearWearSurrogate)    # saved, checked on load
    assert back.band_scale_by_zone_ == m.band_scale_by_zone_
    np.testing.assert_array_equal(back.row_band_scale(m.cv_features_, m.cv_internal_), s)


def test_too_few_runs_in_the_zone_keep_the_mesh_kinds_band(tmp_path):
    """Under 10 left-out runs in the zone there is no zone scale: every row has its mesh kind's, as before; a model
    without the attribute (fitted before it) loads and predicts the same way."""
    from surrogate.persist import load_estimator, save_estimator

    m = fit_closed_form(_runs(n_zone=6))
    assert m.band_scale_by_zone_ == {}
    s = m.row_band_scale(m.cv_features_, m.cv_internal_)
    np.testing.assert_array_equal(s, np.full(s.size, m.band_scale_by_mesh_["external"]))
    back = load_estimator(save_estimator(m, tmp_path / "m.skops"), GearWearSurrogate)
    assert back.band_scale_by_zone_ == {}
    del m.band_scale_by_zone_
    np.testing.assert_array_equal(m.row_band_scale(m.cv_features_, m.cv_internal_), s)
