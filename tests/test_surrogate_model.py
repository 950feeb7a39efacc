"""WearSurrogate vs held-out GIWM runs, the closed-form asymptote, extrapolation in cycles,
the window/envelope guard and skops persistence.

The surrogate is trained once per module on a 24-case GIWM sweep (288 rows, ~1 s sweep +
a few s GP fit); the held-out set is a second LHS with another seed, never used in training.
"""
import inspect
import math
import re
import warnings

import numpy as np
import pandas as pd
import pytest
from sklearn.base import clone

from gp_checks import assert_refit_agrees, sklearn_on_stored, sklearn_predict, sklearn_refit
from lifepredict.errors import InputError, OutOfWindowError
from lifepredict.physics.giwm import kauzlarich_williams, pin_wear
from lifepredict.physics.hertz import sphere_on_flat
from lifepredict.calibration.window import OperatingWindow
from surrogate.dataset import build_dataset
from surrogate.doe import load_group, sarkar_kd
from surrogate.model import (ELASTIC_RATIO, INPUT_COLUMNS, WearSurrogate, closed_form_depth_mm, dimensionless,
                             mean_pressure_from_wear_mpa)
from surrogate.persist import load_model, save_model

SI3N4_EC = 161_290.32258064515  # eq. 3.1 for Si3N4 on Si3N4 (304 GPa, 0.24)


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    root = tmp_path_factory.mktemp("surrogate")
    train = build_dataset(root / "train", n_cases=24, seed=1, n_jobs=2)
    held = build_dataset(root / "held", n_cases=16, seed=2024, n_jobs=2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # GP optimiser notes on bounds
        model = WearSurrogate(calibration_window={"pressure_mpa": [0.1, 1e4], "velocity_mm_s": [100.0, 500.0]},
                              n_restarts_optimizer=0).fit_table(train.table, train.provenance)
    return model, train, held, root


def _inside(model, table):
    d = dimensionless(table[list(INPUT_COLUMNS)])
    env = model.envelope_
    ok = np.ones(len(table), bool)
    for key in ("pi_s", "load_group", "friction"):
        ok &= (d[key] >= env[key][0]) & (d[key] <= env[key][1])
    return ok


def test_closed_form_is_kw_for_shallow_wear_and_the_cap_volume_otherwise():
    f, r, kd = 0.2, 0.794, 13.5e-9
    s = np.array([1.0, 1e3, 1e5])
    h = closed_form_depth_mm(f, r, kd, s)
    # h << R: eq. 3.14, with the cap's first-order excess h/(6R) (from h^2 (1 - h/3R) = hKW^2);
    # the neglected terms are O((h/R)^2), i.e. a few % of the excess at h/R = 0.013.
    excess = h / kauzlarich_williams(f, r, kd, s) - 1.0
    np.testing.assert_allclose(excess, h / (6 * r), rtol=0.03)
    # Deep wear: the worn spherical cap volume pi h^2 (3R - h)/3 equals kD FN s (Archard).
    s_deep = 0.5 * (2 * math.pi * r**3 / 3) / (kd * f)  # half the hemisphere worn away
    hd = closed_form_depth_mm(f, r, kd, s_deep)
    assert math.pi * hd**2 * (3 * r - hd) / 3 == pytest.approx(kd * f * s_deep, rel=1e-12)
    with pytest.raises(InputError, match="pin radius"):
        closed_form_depth_mm(f, r, kd, 3 * s_deep)


def test_pressure_from_wear_matches_the_giwm_state():
    c = pin_wear(0.2, 0.794, SI3N4_EC, 13.5e-9, 5e4, step_mm=500.0)
    p = mean_pressure_from_wear_mpa(0.2, 0.794, SI3N4_EC, c.wear_depth_mm[1:])
    # Same coupled relations (eqs. 3.3, 3.6), solved independently: round-off agreement.
    np.testing.assert_allclose(p, c.mean_pressure_mpa[1:], rtol=1e-9)


def test_giwm_correction_vanishes_like_the_elastic_ratio():
    """The physics the cycle extrapolation relies on: (r - 1)/zeta -> -2 pi^0.75/(2 sqrt 2).

    r = hw_GIWM / h_closed_form. Next order is c zeta^(1/3) (from the h^2 + 2 he h balance);
    fitting m(zeta) = m0 + c zeta^(1/3) through three GIWM points and comparing the
    intercept m0 with the analytic -2*ELASTIC_RATIO to 1 % checks both the limit and its rate.
    """
    r_mm, ec, kd = 1.0, 1e5, 1e-8
    lam = 1e-8
    f = lam * ec * r_mm**2
    zetas, ms = [], []
    for ps in (1e-4, 3e-5, 1e-5):
        s = f / (ec**2 * r_mm * kd * ps**2)
        hw = pin_wear(f, r_mm, ec, kd, s, step_mm=s).final()["wear_depth_mm"]
        z = ps**1.5 / math.sqrt(lam)
        zetas.append(z)
        ms.append((hw / closed_form_depth_mm(f, r_mm, kd, s) - 1.0) / z)
    A = np.column_stack([np.ones(3), np.cbrt(zetas)])
    (m0, c), *_ = np.linalg.lstsq(A, np.array(ms), rcond=None)
    assert m0 == pytest.approx(-2 * ELASTIC_RATIO, rel=0.01)
    assert c > 0  # the correction approaches its limit from the less negative side


def test_held_out_error_inside_the_envelope(trained):
    model, train, held, _ = trained
    assert set(held.table["case_hash"]).isdisjoint(train.table["case_hash"])
    sel = _inside(model, held.table)
    assert sel.sum() >= 100  # most held-out rows lie inside the trained box
    t = held.table[sel]
    pred, lo, hi = model.predict_interval(t[list(INPUT_COLUMNS)])
    rel = pred / t["wear_depth_mm"].to_numpy() - 1.0
    rms, worst = float(np.sqrt(np.mean(rel**2))), float(np.abs(rel).max())
    coverage = float(np.mean((t["wear_depth_mm"] >= lo) & (t["wear_depth_mm"] <= hi)))
    print(f"\nheld-out n={sel.sum()}: RMS rel {rms:.2e}, max rel {worst:.2e}, 2-sigma band coverage {coverage:.2f}")
    assert rms <= 0.03 and worst <= 0.10  # the targets
    assert model.score(t[list(INPUT_COLUMNS)], t["wear_depth_mm"]) > 0.999


@pytest.mark.parametrize("lam,mu", [(2e-7, 0.1), (2e-6, 0.5), (2e-5, 0.9), (8e-5, 0.3)])
def test_ten_times_the_trained_cycles_against_a_long_run(trained, lam, mu):
    """Train on cycles <= N (Pi_s >= trained minimum), predict at 10 N, compare with a GIWM run to 10 N."""
    model, *_ = trained
    r_mm, kd = 0.794, 1e-8
    f = lam * SI3N4_EC * r_mm**2
    kd_eff = float(sarkar_kd(kd, mu))
    spc = 2 * math.pi * 3.0
    s_n = f / (SI3N4_EC**2 * r_mm * kd_eff * model.envelope_["pi_s"][0] ** 2)  # longest trained sliding
    n = s_n / spc
    res = model.query(load_n=f, radius_mm=r_mm, ec_mpa=SI3N4_EC, kd=kd, friction=mu, cycles=[n, 10 * n],
                      sliding_per_cycle_mm=spc, velocity_mm_s=200.0)
    assert res.in_window and not res.extrapolated[0] and res.extrapolated[1]
    assert any("below the trained minimum" in w for w in res.warnings)
    long_run = pin_wear(f, r_mm, SI3N4_EC, kd_eff, 10 * n * spc, step_mm=n * spc)
    truth = long_run.wear_depth_mm[-1]
    err = res.wear_depth_mm[1] / truth - 1.0
    print(f"\nlambda {lam:g} mu {mu}: 10 N rel error {err:+.2e}, band "
          f"[{res.wear_depth_lo_mm[1] / truth - 1:+.2e}, {res.wear_depth_hi_mm[1] / truth - 1:+.2e}]")
    assert res.wear_depth_lo_mm[1] <= truth <= res.wear_depth_hi_mm[1]
    assert abs(err) <= 0.03
    # The band must say something: its half width stays within the 3 % accuracy target,
    # otherwise containing the truth would be vacuous.
    assert 0.5 * (res.wear_depth_hi_mm[1] - res.wear_depth_lo_mm[1]) / truth <= 0.03


def _query(model, **kw):
    base = dict(load_n=2e-6 * SI3N4_EC * 0.794**2, radius_mm=0.794, ec_mpa=SI3N4_EC, kd=1e-8, friction=0.4,
                cycles=[10.0, 30.0], sliding_per_cycle_mm=2 * math.pi * 3.0, velocity_mm_s=200.0)
    base.update(kw)
    return model.query(**base)


def test_in_window_query_is_clean(trained):
    model, *_ = trained
    res = _query(model)
    assert res.in_window and res.warnings == [] and not res.extrapolated.any()
    assert np.all(res.wear_depth_lo_mm < res.wear_depth_mm) and np.all(res.wear_depth_mm < res.wear_depth_hi_mm)


@pytest.mark.parametrize("kw,match", [
    (dict(window=OperatingWindow((1.0, 100.0), (100.0, 500.0))), r"contact pressure .* \[1, 100\] MPa"),
    (dict(window=OperatingWindow((0.01, 1e4), (100.0, 150.0))), r"sliding velocity 200\.\.200 mm/s .* \[100, 150\]"),
    (dict(velocity_mm_s=900.0), r"sliding velocity .* \[100, 500\] mm/s"),
    (dict(cycles=[1e-4]), r"Pi_s .* above the training envelope"),
    (dict(load_n=1e-3 * SI3N4_EC * 0.794**2), r"load group FN/\(Ec\*RP\^2\) .* outside the training envelope"),
    (dict(load_n=1e-8 * SI3N4_EC * 0.794**2), r"load group FN/\(Ec\*RP\^2\) .* outside the training envelope"),
    (dict(friction=1.5), r"friction coefficient 1\.5\.\.1\.5 is outside the training envelope"),
    (dict(geometry="cylinder"), r"geometry 'cylinder' is outside"),
    (dict(kd_ratio=0.25), r"kD ratio 0\.25 is outside the training envelope \[0, 0\]"),
])
def test_out_of_window_queries_are_refused_or_flagged(trained, kw, match):
    model, *_ = trained
    with pytest.raises(OutOfWindowError, match=match):
        _query(model, **kw)
    res = _query(model, allow_extrapolation=True, **kw)
    assert not res.in_window and res.extrapolated.all()
    assert any(w.startswith("EXTRAPOLATED:") for w in res.warnings)
    assert np.all(np.isfinite(res.wear_depth_mm))


def test_pressure_window_uses_hertz_start_and_worn_end(trained):
    """The run is checked from the Hertz maximum at its start to the GIWM mean pressure after its
    last cycle: the quantities a kD window is made of (lifepredict.calibration.fit)."""
    model, *_ = trained
    f = 2e-6 * SI3N4_EC * 0.794**2
    p_max = sphere_on_flat(f, 0.794, SI3N4_EC).p_max_mpa
    s_end = 30.0 * 2 * math.pi * 3.0
    lo = pin_wear(f, 0.794, SI3N4_EC, float(sarkar_kd(1e-8, 0.4)), s_end, step_mm=s_end).final()["mean_pressure_mpa"]
    start, end = model.window_pressures_mpa(f, 0.794, SI3N4_EC, 1e-8, 0.4, [10.0 * 2 * math.pi * 3.0, s_end])
    assert start == p_max and end == pytest.approx(lo, rel=1e-14)
    res = _query(model)
    # the surrogate's own worn state (GIWM-trained here) is the same pressure to its GP error
    assert float(res.mean_pressure_mpa.min()) == pytest.approx(lo, rel=1e-3)
    # A window exactly covering [worn mean, Hertz max] accepts; one 1 % short at either end refuses.
    assert _query(model, window=OperatingWindow((lo, p_max), (200.0, 200.0))).in_window
    with pytest.raises(OutOfWindowError, match="contact pressure"):
        _query(model, window=OperatingWindow((lo, 0.99 * p_max), (200.0, 200.0)))
    with pytest.raises(OutOfWindowError, match="contact pressure"):
        _query(model, window=OperatingWindow((1.01 * lo, p_max), (200.0, 200.0)))


_sklearn_gp_of = sklearn_refit
_sklearn_predict = sklearn_predict


def test_numpy_gp_is_sklearns_gp_on_the_same_fit(trained):
    """The stored arrays are scikit-learn's fit of the stored hyperparameters to the stored data
    (a refit with them held reproduces L and alpha bit for bit), and FittedGP.predict, numpy
    Matern 5/2 + one triangular solve, gives what sklearn's predict gives on that fit, one row
    at a time and in batches: the old sklearn path against the new numpy path, to 1e-12."""
    from surrogate.model import _features

    model, train, held, _ = trained
    g = model.gp_
    gp = _sklearn_gp_of(g)
    assert np.array_equal(gp.L_, g.L) and np.array_equal(gp.alpha_, g.alpha)
    assert gp.log_marginal_likelihood_value_ == pytest.approx(g.log_marginal_likelihood, rel=1e-12)
    d = dimensionless(held.table[list(INPUT_COLUMNS)])
    Z = _features(d["zeta"], d["load_group"], d["friction"])
    m_ref, s_ref = _sklearn_predict(gp, g, Z)
    m, s = g.predict(Z)
    # same operations in the same order: round-off only (measured: bit-identical)
    np.testing.assert_allclose(m, m_ref, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(s, s_ref, rtol=1e-12, atol=1e-14)
    for i in range(0, len(Z), 37):  # single rows take the unthreaded BLAS-2 path, in both
        # (a row alone and inside a batch differ by the BLAS's summation order, amplified by
        # the kernel matrix's condition: up to 1e-5 relative in the smallest standard deviations)
        m1, s1 = g.predict(Z[i:i + 1])
        m1_ref, s1_ref = _sklearn_predict(gp, g, Z[i:i + 1])
        np.testing.assert_allclose([m1[0], s1[0]], [m1_ref[0], s1_ref[0]], rtol=1e-12, atol=1e-14)
    assert g.predict(Z, return_std=False)[1] is None
    np.testing.assert_array_equal(g.predict(Z, return_std=False)[0], m)


def test_fit_gp_is_sklearns_normalised_gp():
    """fit_gp standardises features and target itself; scikit-learn's own GaussianProcessRegressor
    with normalize_y=True on the same standardised features fits the same hyperparameters and
    predicts the same mean and standard deviation (to 1e-12; measured: equal to a few ulp)."""
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel
    from threadpoolctl import threadpool_limits

    from surrogate.gp import FittedGP, fit_gp

    rng = np.random.default_rng(3)
    Z = rng.uniform(size=(60, 2)) * [3.0, 2.0]
    y = np.sin(Z[:, 0]) * np.exp(-0.3 * Z[:, 1]) + 2.0
    g = fit_gp(Z, y)
    assert isinstance(g, FittedGP)
    assert all(isinstance(v, (np.ndarray, float)) for v in vars(g).values())  # arrays and floats only
    kernel = (ConstantKernel(1.0, (1e-3, 1e3)) * Matern(np.ones(2), (1e-2, 1e3), nu=2.5)
              + WhiteKernel(1e-6, (1e-12, 1e-2)))
    ref = GaussianProcessRegressor(kernel, normalize_y=True, n_restarts_optimizer=1, random_state=0)
    with threadpool_limits(limits=1), warnings.catch_warnings():
        warnings.simplefilter("ignore")  # bounds reached
        ref.fit((Z - Z.mean(axis=0)) / Z.std(axis=0), y)
    assert str(g) == str(ref.kernel_)
    assert g.log_marginal_likelihood == pytest.approx(ref.log_marginal_likelihood_value_, rel=1e-12)
    Q = rng.uniform(size=(50, 2)) * [3.0, 2.0]
    with threadpool_limits(limits=1):
        m_ref, s_ref = ref.predict((Q - g.feature_mean) / g.feature_scale, return_std=True)
    m, s = g.predict(Q)
    np.testing.assert_allclose(m, m_ref, rtol=1e-12)
    np.testing.assert_allclose(s, s_ref, rtol=1e-12)


def test_the_fit_time_kernel_check_bites(trained):
    """FittedGP.check_kernel (run by every fit) passes for the GP's own sklearn kernel and raises
    for a kernel that differs by a relative 1e-9 in one length scale."""
    from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel

    g = trained[0].gp_
    own = ConstantKernel(g.constant_value) * Matern(g.length_scale, nu=2.5) + WhiteKernel(g.noise_level)
    assert g.check_kernel(own) <= 1e-12
    ls = g.length_scale.copy()
    ls[0] *= 1 + 1e-9
    with pytest.raises(RuntimeError, match="numpy Matern evaluator differs"):
        g.check_kernel(ConstantKernel(g.constant_value) * Matern(ls, nu=2.5) + WhiteKernel(g.noise_level))
    with pytest.raises(RuntimeError, match="numpy Matern evaluator differs"):  # the diagonal too
        g.check_kernel(ConstantKernel(g.constant_value) * Matern(g.length_scale, nu=2.5)
                       + WhiteKernel(g.noise_level * 2 + 1e-10))


def test_legacy_files_are_refused_with_a_pointer_and_convert_exactly(trained, tmp_path):
    """A file of the format before surrogate.gp (sklearn GaussianProcessRegressor in gp_, the
    scaling on the model) is refused by load_model, naming the converter; the converter gives a
    model that predicts what the sklearn GP predicted (equal arrays: the same fit, see above)."""
    import copy

    import skops.io as sio

    from surrogate.persist import convert_legacy_file

    model, train, held, _ = trained
    legacy = copy.deepcopy(model)
    g = legacy.gp_
    legacy.gp_ = _sklearn_gp_of(g)
    legacy.feature_mean_, legacy.feature_scale_ = g.feature_mean, g.feature_scale
    legacy.target_mean_, legacy.target_scale_ = g.target_mean, g.target_scale
    sio.dump(legacy, tmp_path / "old.skops")
    with pytest.raises(InputError, match="older lifepredict.*convert_legacy_file"):
        load_model(tmp_path / "old.skops")
    with pytest.raises(InputError, match="scikit-learn GP object"):  # in memory: the same pointer
        legacy.predict_interval(held.table[list(INPUT_COLUMNS)].iloc[:3], allow_extrapolation=True)
    new = load_model(convert_legacy_file(tmp_path / "old.skops", tmp_path / "new.skops"))
    assert not any(k.endswith(("feature_mean_", "target_scale_")) for k in vars(new))
    X = held.table[list(INPUT_COLUMNS)]
    for a, b in zip(new.predict_interval(X, allow_extrapolation=True),
                    model.predict_interval(X, allow_extrapolation=True)):
        np.testing.assert_array_equal(a, b)


def test_shipped_model_predicts_what_its_sklearn_gp_predicted():
    """The shipped model (benchmarks/build_default_surrogate.py) against scikit-learn on its own
    stored fit: a refit with the stored
    hyperparameters reproduces its L and alpha to kappa(K) times round-off, and on those stored
    factors 400 query points spread over
    its envelope (Pi_s, load group, friction, log-uniform / uniform) get the same GP mean and
    standard deviation (1e-12)."""
    from surrogate.build import DEFAULT_MODEL
    from surrogate.gp import FittedGP
    from surrogate.model import _features

    shipped = load_model(DEFAULT_MODEL)
    g = shipped.gp_
    assert isinstance(g, FittedGP) and shipped.gp_low_ is None
    # built on another machine: a refit today agrees to kappa(K) x round-off (tests/gp_checks.py),
    # and the algebra is compared on the stored factors themselves
    assert_refit_agrees(g)
    gp = sklearn_on_stored(g)
    env = shipped.envelope_
    rng = np.random.default_rng(5)
    n = 400
    ps = 10 ** rng.uniform(*np.log10(env["pi_s"]), n)
    lam = 10 ** rng.uniform(*np.log10(env["load_group"]), n)
    mu = rng.uniform(*env["friction"], n)
    mu[:100] = 0.0  # the axisymmetric family (the friction gap's other side)
    Z = _features(ps**1.5 / np.sqrt(lam), lam, mu, shipped.friction_gap_)
    m_ref, s_ref = _sklearn_predict(gp, g, Z)
    m, s = g.predict(Z)
    np.testing.assert_allclose(m, m_ref, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(s, s_ref, rtol=1e-12, atol=1e-14)


def test_shipped_model_was_built_under_the_constraints_file():
    """The shipped pin-on-disc model is rebuilt by its documented command under
    benchmarks/constraints.txt (README): its card and the model record those versions."""
    import json
    from pathlib import Path

    from surrogate.build import DEFAULT_CARD, DEFAULT_MODEL

    pins = dict(line.strip().split("==") for line in
                (Path(__file__).resolve().parents[1] / "benchmarks" / "constraints.txt").read_text().splitlines()
                if "==" in line and not line.startswith("#"))
    card = json.loads(Path(DEFAULT_CARD).read_text())
    for lib in ("numpy", "scipy", "scikit-learn", "scikit-fem", "skops", "pandas"):
        assert card["versions"][lib] == pins[lib], lib
    assert load_model(DEFAULT_MODEL).provenance_["versions"] == card["versions"]


def test_predict_guards_the_envelope_too(trained):
    model, *_ = trained
    X = pd.DataFrame([[1e-3 * SI3N4_EC * 0.794**2, 0.794, SI3N4_EC, 1e-8, 0.3, 100.0]], columns=INPUT_COLUMNS)
    with pytest.raises(OutOfWindowError, match="load group"):
        model.predict(X)
    assert np.isfinite(model.predict_interval(X, allow_extrapolation=True)[0]).all()
    with pytest.raises(InputError, match="lack columns"):
        model.predict(X.drop(columns="kd"))


def test_estimator_api(trained):
    """scikit-learn's estimator protocol without scikit-learn in surrogate.model: parameters from
    __init__, sklearn.base.clone, set_params, repr, and score = sklearn's r2_score."""
    from sklearn.metrics import r2_score

    model, train, held, _ = trained
    params = model.get_params()
    assert params["band_sigma"] == 2.0 and params["simulator"] == "giwm"
    assert set(params) == set(inspect.signature(WearSurrogate.__init__).parameters) - {"self"}
    c = clone(model)
    assert type(c) is WearSurrogate and c is not model
    assert not hasattr(c, "gp_") and c.get_params() == params
    assert clone(model).set_params(band_sigma=1.0).band_sigma == 1.0
    with pytest.raises(ValueError, match="invalid parameter 'band'"):
        clone(model).set_params(band=1.0)
    assert repr(WearSurrogate()) == "WearSurrogate()"
    assert repr(WearSurrogate(band_sigma=1.0, simulator="fe")) == "WearSurrogate(band_sigma=1.0, simulator='fe')"
    X = held.table[_inside(model, held.table)][list(INPUT_COLUMNS)]
    y = held.table[_inside(model, held.table)]["wear_depth_mm"].to_numpy()
    assert model.score(X, y) == pytest.approx(r2_score(y, model.predict(X)), rel=1e-12)
    w = np.linspace(0.5, 2.0, len(y))
    assert model.score(X, y, sample_weight=w) == pytest.approx(r2_score(y, model.predict(X), sample_weight=w),
                                                               rel=1e-12)


def test_the_model_module_imports_no_sklearn():
    import subprocess
    import sys

    code = ("import sys; import surrogate.model, surrogate.persist; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('sklearn', 'skops')))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "[]"


def test_saved_and_loaded_model_predict_identically(trained, tmp_path):
    model, train, held, _ = trained
    path = save_model(model, tmp_path / "m.skops")
    loaded = load_model(path)
    X = held.table[_inside(model, held.table)][list(INPUT_COLUMNS)]
    for a, b in zip(model.predict_interval(X), loaded.predict_interval(X)):
        assert np.array_equal(a, b)
    a, b = _query(model, cycles=[10.0, 1e4]), _query(loaded, cycles=[10.0, 1e4])
    assert np.array_equal(a.wear_depth_mm, b.wear_depth_mm) and np.array_equal(a.wear_depth_hi_mm, b.wear_depth_hi_mm)
    assert loaded.training_hash_ == model.training_hash_
    assert loaded.source_table_hash_ == train.provenance["training_hash"]
    assert loaded.envelope_ == model.envelope_ and loaded.calibration_window == model.calibration_window


class _NotAllowed:  # a type outside the allow-list
    pass


def test_loading_refuses_foreign_files(tmp_path):
    import skops.io as sio
    from sklearn.linear_model import LinearRegression

    sio.dump(LinearRegression(), tmp_path / "lr.skops")
    with pytest.raises(InputError, match="not a WearSurrogate"):
        load_model(tmp_path / "lr.skops")
    sio.dump({"x": _NotAllowed()}, tmp_path / "bad.skops")
    with pytest.raises(InputError, match="allow-list"):
        load_model(tmp_path / "bad.skops")
    (tmp_path / "junk.skops").write_text("not a model")
    with pytest.raises(InputError, match="not a skops"):
        load_model(tmp_path / "junk.skops")
    with pytest.raises(InputError, match="no surrogate model"):
        load_model(tmp_path / "missing.skops")


@pytest.mark.parametrize("law", ["mean", "max"])
def test_closed_form_bound_of_the_giwm_end_pressure_and_the_same_verdict(trained, law):
    """The bound ``query`` uses to skip the GIWM solve is below the exact GIWM end pressure
    (the GIWM itself is the reference) over random inputs spanning 5 decades of load, 2.5 of
    radius, 3.5 of modulus, 5 of kD and 8 of distance; and a query's verdict and messages are
    those of the exact pressures, for windows whose lower edge is put just above/below the
    exact end pressure (the case where the bound cannot decide)."""
    model = clone(trained[0]).set_params(pressure=law)
    model.__dict__.update({k: v for k, v in vars(trained[0]).items() if k.endswith("_")})
    rng = np.random.default_rng(11)
    ratios = []
    for _ in range(400):
        f, r, e = 10 ** rng.uniform(-3, 2), 10 ** rng.uniform(-1.5, 1), 10 ** rng.uniform(2, 5.5)
        kd, mu, s = 10 ** rng.uniform(-10, -5), rng.uniform(0, 1), 10 ** rng.uniform(-1, 7)
        try:
            with np.errstate(invalid="ignore"):
                exact = model.window_pressures_mpa(f, r, e, kd, mu, [s])[1]
        except InputError:  # worn through the spherical tip: no GIWM state to bound
            continue
        ratios.append(model.giwm_end_pressure_bound_mpa(f, r, e, kd, mu, [s]) / exact)
    ratios = np.array(ratios)
    assert ratios.size > 250 and ratios.max() < 1.0  # a bound, never above the exact value
    assert np.median(ratios) > 0.5  # and not a vacuous one
    base = dict(load_n=2e-6 * SI3N4_EC * 0.794**2, radius_mm=0.794, ec_mpa=SI3N4_EC, kd=1e-8, friction=0.4,
                cycles=[10.0, 30.0], sliding_per_cycle_mm=2 * math.pi * 3.0, velocity_mm_s=200.0)
    start, end = model.window_pressures_mpa(base["load_n"], 0.794, SI3N4_EC, 1e-8, 0.4, [30.0 * 2 * math.pi * 3.0])
    inside = OperatingWindow((end * (1 - 1e-7), start), (200.0, 200.0))
    assert model.query(**base, window=inside).in_window
    # beyond the window's edge tolerance (WINDOW_RTOL: half a revolution of quantisation)
    from lifepredict.calibration.window import WINDOW_RTOL

    outside = OperatingWindow((end * (1 + 3 * WINDOW_RTOL), start), (200.0, 200.0))
    s_end = [30.0 * 2 * math.pi * 3.0]
    assert model.giwm_end_pressure_bound_mpa(base["load_n"], 0.794, SI3N4_EC, 1e-8, 0.4, s_end) < end
    with pytest.raises(OutOfWindowError) as exc:
        model.query(**base, window=outside)
    # the message names the exact GIWM end pressure, with enough digits to differ from the edge
    got = re.search(r"contact pressure ([\d.]+)\.\.([\d.]+) MPa is outside the tested window "
                    r"\[([\d.]+), ([\d.]+)\] MPa", str(exc.value))
    assert got, str(exc.value)
    p_lo, p_hi, w_lo, w_hi = map(float, got.groups())
    assert p_lo == pytest.approx(end, rel=1e-4) and p_hi == pytest.approx(start, rel=1e-3) and p_lo < w_lo
