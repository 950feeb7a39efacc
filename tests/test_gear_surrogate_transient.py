"""The transient low fidelity (``GearWearSurrogate(transient=True)``, ``build-gear --adaptive --transient``): the
fast model's life H / r0 shortened by log(tau_fast / tau) = T b, T = ``surrogate.gear_transient.transient_terms``
(log of the elastic sharing's rate over the quasi-steady one, at the deepest point and at its largest, times load
group / H), b fitted by least squares (or Huber's loss, ``transient_fit="huber"``) on the training rows; the GP
learns what is left.

Shown on synthetic runs whose FE life IS that closed form with known coefficients, plus a run-level scatter of sd
0.002 in log life (the elastic descriptors drawn per run, as the FE runs' spread: 1-4 at the deepest point, up to
3x more at the largest): the fit must find the coefficients to within their standard error, and the left-out lives
and a new run's life to the scatter. The plain model on the same runs is the contrast: the elastic descriptors are
not GP features, so it cannot learn the transient and misses by its size. The physics of the two sharings is in
tests/test_gears_equal_share.py."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from lifepredict.gears.surrogate_model import GearWearSurrogate
from surrogate.gear_transient import transient_coef, transient_terms

from gear_synthetic_runs import fit_closed_form, run_points

#: the order of the coefficients a fit to the shipped build's FE runs finds (1.3-1.8 and 0.4-0.9)
B_TRUE = np.array([1.8, 0.4])
#: the run-level scatter of the synthetic FE lives (log tau), below the GP's noise floor fe_noise = 0.005
SD = 0.002


def _runs(seed: int, n: int = 24, with_transient: bool = True) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    rows = []
    for k in range(n):
        e_at = float(rng.uniform(1.0, 4.0))
        e_pk = e_at * float(rng.uniform(1.0, 3.0))
        rows += run_points(k, rng, departure=lambda g, r: r.normal(0.0, SD),
                           wear_over_load=lambda r: 10 ** r.uniform(1.0, 2.5), elastic_at_peak=e_at, elastic_peak=e_pk)
    t = pd.DataFrame(rows)
    if with_transient:
        t["tau"] = t["tau"] * np.exp(-transient_terms(t) @ B_TRUE)
    return t


def test_transient_terms_are_the_written_out_formula():
    t = {"load_group": np.array([1e-5, 2e-5]), "wear": np.array([1e-4, 1e-3]),
         "elastic_at_peak": np.array([2.0, 1.0]), "elastic_peak": np.array([3.0, 5.0])}
    # the same float operations as the formula: log(e) * (load group / H)
    np.testing.assert_allclose(transient_terms(t), [[np.log(2.0) * 0.1, np.log(3.0) * 0.1],
                                                    [0.0, np.log(5.0) * 0.02]], rtol=1e-14)
    # no transient (both sharings alike, e = 1): no term, whatever the wear
    assert not np.any(transient_terms({**t, "elastic_at_peak": np.ones(2), "elastic_peak": np.ones(2)}))
    from lifepredict.errors import InputError

    for bad in (0.0, -1.0, np.nan):    # a rate ratio is > 0: a table with anything else is refused, not logged
        with pytest.raises(InputError, match="elastic_at_peak and elastic_peak > 0"):
            transient_terms({**t, "elastic_peak": np.array([3.0, bad])})


def test_the_fit_finds_the_coefficients_and_the_lives_of_left_out_and_new_runs():
    pts = _runs(seed=3)
    m = fit_closed_form(pts, transient=True)
    T = transient_terms(pts)
    # the coefficients to within 5 standard errors. The scatter is per run (one eps on all 6 levels of a run), so the
    # rows' errors are not independent: the rows' standard error sd sqrt(diag((T'T)^-1)) is inflated by sqrt(6),
    # the most that 6 identical errors per run can inflate it
    se = SD * np.sqrt(np.diag(np.linalg.inv(T.T @ T))) * np.sqrt(6)
    assert np.all(np.abs(m.transient_coef_ - B_TRUE) <= 5 * se), (m.transient_coef_, se)
    np.testing.assert_allclose(m.transient_coef_, transient_coef(T, np.log(pts["tau"] * pts["r0"] / pts["wear"])),
                               rtol=1e-12)   # the one least-squares formula, on the same floats
    # the left-out lives (weighted model - FE, log tau) to the scatter: rms <= 2 SD. What is left for the GP is the
    # run scatter (sd SD) and the coefficients' error (T b_err <= 5 se |T| ~ 1e-4 here); the rms of 24 draws of
    # N(0, SD^2) exceeds 1.5 SD with probability ~ 4e-4 (chi-square, 24 dof), so 2 SD is no tuning
    assert np.sqrt(np.mean(m.cv_residuals_ ** 2)) <= 2 * SD
    # a new run (another seed) at every level: the closed form without its scatter, to 0.01 = 5 SD (the scatter
    # averaged into the fit is ~ SD / sqrt(24); the transient itself is up to ~1.9 in log life here)
    new = _runs(seed=4, n=6)
    truth = np.log(new["wear"] / new["r0"]) - transient_terms(new) @ B_TRUE
    got = np.log(m.predict(new))
    assert np.max(np.abs(got - truth)) <= 0.01
    # the contrast: without the transient the same runs' left-out lives miss by the transient's size
    plain = fit_closed_form(pts)
    assert np.sqrt(np.mean(plain.cv_residuals_ ** 2)) > 10 * np.sqrt(np.mean(m.cv_residuals_ ** 2))
    assert np.max(np.abs(np.log(plain.predict(new)) - truth)) > 0.1


def test_without_a_transient_in_the_runs_the_coefficients_vanish():
    # runs whose FE life is the fast model's (with its scatter): the fit adds no transient, to its standard error
    pts = _runs(seed=5, with_transient=False)
    m = fit_closed_form(pts, transient=True)
    T = transient_terms(pts)
    se = SD * np.sqrt(np.diag(np.linalg.inv(T.T @ T))) * np.sqrt(6)
    assert np.all(np.abs(m.transient_coef_) <= 5 * se)


def test_a_transient_model_survives_save_and_load_and_bad_files_are_refused(tmp_path):
    from surrogate.persist import load_estimator, save_estimator

    m = fit_closed_form(_runs(seed=6), transient=True)
    back = load_estimator(save_estimator(m, tmp_path / "t.skops"), GearWearSurrogate)
    assert back.transient is True
    np.testing.assert_array_equal(back.transient_coef_, m.transient_coef_)
    new = _runs(seed=7, n=3)
    np.testing.assert_array_equal(back.predict(new), m.predict(new))
    m.transient = "yes"
    with pytest.raises(ValueError, match="transient is 'yes'"):
        load_estimator(save_estimator(m, tmp_path / "bad.skops"), GearWearSurrogate)
    m.transient, m.transient_coef_ = True, np.array([1.0, np.nan])
    with pytest.raises(ValueError, match="transient_coef_"):
        load_estimator(save_estimator(m, tmp_path / "bad2.skops"), GearWearSurrogate)


def test_a_model_of_before_has_no_transient():
    m = fit_closed_form(_runs(seed=8, n=12, with_transient=False))
    del m.transient                          # a file saved before the parameter: the class default
    assert m.transient is False and m.get_params()["transient"] is False
    rows = _runs(seed=9, n=2, with_transient=False)
    # its low fidelity is the Winkler path H / r0 alone, to the last bit (no term is subtracted)
    np.testing.assert_array_equal(m.low_fidelity(rows), np.log(rows["wear"].to_numpy(float) / rows["r0"].to_numpy(float)))


def test_report_names_the_low_fidelity_with_its_coefficients():
    from lifepredict.gears.surrogate_life import low_fidelity_record

    m = fit_closed_form(_runs(seed=10, n=12), transient=True)
    rec = low_fidelity_record(m)
    assert rec["transient"] is True and rec["transient_coef"] == [float(v) for v in m.transient_coef_]
    assert "eq. 8.32a" in rec["words"] and f"{m.transient_coef_[0]:.3g}" in rec["words"]
    assert rec["transient_fit"] == "lstsq" and "by least squares" in rec["words"]
    hub = low_fidelity_record(fit_closed_form(_runs(seed=10, n=12), transient=True, transient_fit="huber"))
    assert hub["transient_fit"] == "huber" and "by Huber's loss" in hub["words"]
    plain = fit_closed_form(_runs(seed=10, n=12))
    assert low_fidelity_record(plain) == {"transient": False, "words": "the fast model (Winkler path, H / r0)"}


def test_a_transient_model_asks_for_the_elastic_descriptors_a_plain_one_does_not():
    from lifepredict.errors import InputError

    groups = {"load_group": 1e-5, "z1": 20.0, "ratio": 2.0, "x1": 0.1, "x2": 0.1, "freq_ratio": 1.0, "nu": 0.3,
              "internal": False, "wear_group": 1e-3}
    old = {"r0": 0.5, "edge_lo": 0.5, "edge_hi": 0.5, "peak_at": 0.1, "contact_ratio": 1.6}   # a caller of before
    plain = fit_closed_form(_runs(seed=11, n=12, with_transient=False))
    assert np.isfinite(plain.predict_tau(groups, [1e-3], 1, old)[0]).all()
    m = fit_closed_form(_runs(seed=11, n=12), transient=True)
    with pytest.raises(InputError, match="lack elastic_at_peak, elastic_peak"):
        m.predict_tau(groups, [1e-3], 1, old)
    full = {**old, "elastic_at_peak": 2.0, "elastic_peak": 3.0}
    # with them: the closed form's life (the fit's b, within the tolerance of the fit test above)
    truth = np.log(1e-3 / 0.5) - (1e-5 / 1e-3) * (B_TRUE[0] * np.log(2.0) + B_TRUE[1] * np.log(3.0))
    assert abs(np.log(m.predict_tau(groups, [1e-3], 1, full)[0][0]) - truth) <= 0.01


def _with_a_slow_flank(pts: pd.DataFrame) -> pd.DataFrame:
    """``pts`` plus the rows of run 0's other flank, whose FE life is 11x shorter than its H / r0 (exp(-2.4)), as on
    the tenth build's FE run whose slow flank the FE wore up to 18x faster: a departure of the worn mesh, not of
    the sharing's transient."""
    slow = pts[pts["case_id"] == 0].copy()
    slow["flank"], slow["tau"] = 2, slow["tau"] * np.exp(-2.4)
    return pd.concat([pts, slow], ignore_index=True)


def test_the_huber_fit_finds_the_coefficients_where_rows_no_transient_explains_pull_least_squares_away():
    from surrogate.gear_transient import TRANSIENT_FITS

    pts = _runs(seed=3)
    T, y = transient_terms(pts), np.log(pts["tau"] * pts["r0"] / pts["wear"])
    se = SD * np.sqrt(np.diag(np.linalg.inv(T.T @ T))) * np.sqrt(6)     # as in the fit test above
    # clean runs: Huber's loss is 95 % as efficient as least squares on Gaussian scatter, so within the same 5 se
    # (measured <= 2.5 se over seeds 3-14, least squares <= 2.6)
    assert np.all(np.abs(transient_coef(T, y, "huber") - B_TRUE) <= 5 * se)
    bad = _with_a_slow_flank(pts)
    Tb, yb = transient_terms(bad), np.log(bad["tau"] * bad["r0"] / bad["wear"])
    # 6 rows of 150 pull least squares beyond 5 se (measured 9-360 se over seeds 3-14) ...
    assert np.any(np.abs(transient_coef(Tb, yb) - B_TRUE) > 5 * se)
    # ... and Huber's loss stays within them (measured <= 2.5 se over the same seeds)
    assert np.all(np.abs(transient_coef(Tb, yb, "huber") - B_TRUE) <= 5 * se)
    m = fit_closed_form(bad, transient=True, transient_fit="huber")
    np.testing.assert_allclose(m.transient_coef_, transient_coef(Tb, yb, "huber"), rtol=1e-12)   # the same fit
    new = _runs(seed=4, n=6)    # a new run's life, as in the fit test (0.01 = 5 SD)
    truth = np.log(new["wear"] / new["r0"]) - transient_terms(new) @ B_TRUE
    assert np.max(np.abs(np.log(m.predict(new)) - truth)) <= 0.01
    assert TRANSIENT_FITS == ("lstsq", "huber")
    from lifepredict.errors import InputError

    with pytest.raises(InputError, match="transient_fit must be one of"):
        fit_closed_form(pts, transient=True, transient_fit="l1")


def test_the_fit_method_survives_save_and_load_and_a_model_of_before_used_least_squares(tmp_path):
    from surrogate.persist import load_estimator, save_estimator

    m = fit_closed_form(_runs(seed=6, n=12), transient=True, transient_fit="huber")
    back = load_estimator(save_estimator(m, tmp_path / "h.skops"), GearWearSurrogate)
    assert back.transient_fit == "huber"
    np.testing.assert_array_equal(back.transient_coef_, m.transient_coef_)   # a save/load round trip of float64s: bytes, no arithmetic
    m.transient_fit = "l1"
    with pytest.raises(ValueError, match="transient_fit is 'l1'"):
        load_estimator(save_estimator(m, tmp_path / "bad.skops"), GearWearSurrogate)
    del m.transient_fit       # a file saved before the parameter (the tenth build's): the class default
    assert m.transient_fit == "lstsq" and m.get_params()["transient_fit"] == "lstsq"
