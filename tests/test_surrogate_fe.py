"""The shipped FE-trained surrogate (surrogate/data/default_surrogate.skops) against FE runs it
never saw, a long FE run at 10x the trained cycles, the multi-fidelity option, the theory §3.4
Si3N4 experiments and the TE67 exports.

FE runs here use the shipped model's own solver settings (read from its provenance), so the
error measured is the surrogate's, not the FE discretisation's (docs/surrogate.md gives that
one). They are kept few and run once, in one parallel batch (module fixture ``fe_runs``): 6
held-out LHS cases (the shipped model is checked on all 6; the multi-fidelity model trains on
3 of them and is checked on the other 3) and the 2 long runs at 10x the trained cycles.
"""
import json
import math
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from lifepredict.calibration.fit import fit_kd
from lifepredict.errors import OutOfWindowError
from lifepredict.physics.giwm import pin_wear
from lifepredict.physics.hertz import sphere_on_flat
from lifepredict.calibration.readers import read_test
from lifepredict.calibration.window import OperatingWindow, WearCalibration
from surrogate.build import DEFAULT_CALIBRATION, DEFAULT_CARD, DEFAULT_MODEL, default_space
from surrogate.dataset import build_dataset
from surrogate.doe import latin_hypercube
from surrogate.model import INPUT_COLUMNS, WearSurrogate, dimensionless
from surrogate.persist import load_model, save_model
from surrogate.simulators import SolverSettings
from datapaths import TE67_DIR

SI3N4_EC = 161_290.32258064515  # eq. 3.1, Si3N4 on Si3N4 (304 GPa, 0.24)
SPC = 2 * math.pi * 3.0  # theory §6.2 wear track, 3 mm radius
#: theory §3.4's calibration window (kD 13.5e-9 fitted at 200 mN: its GIWM worn mean pressure after 500 m ..
#: the 800 mN Hertz peak, 400 mm/s x/ 2), to full precision: what the theory-§3.4 tests below query in. The
#: shipped model records the shipped campaign calibration's window instead (issue 20), which no longer
#: reaches 800 mN and starts at the pooled kD's end pressure
SPEC_3_4_WINDOW = OperatingWindow((1.7406126816651637, 1855.477725573748), (200.0, 800.0))
WIDE = OperatingWindow((1e-3, 1e5), (1.0, 1e4))  # model tests: the envelope, not the kD window, is under test
TE67 = TE67_DIR


@pytest.fixture(scope="module")
def shipped():
    return load_model(DEFAULT_MODEL)


@pytest.fixture(scope="module")
def fe_settings(shipped):
    return SolverSettings(**shipped.provenance_["solver_settings"])


LONG_RUN_LAMBDAS = (3e-7, 2e-5)  # load groups of the 10x-cycle runs: near both ends of the trained range
N_HELD_OUT = 6


@pytest.fixture(scope="module")
def fe_runs(shipped, fe_settings, tmp_path_factory):
    """Every FE reference of this module in one 2-job batch (the long runs first: they take longest).

    Rows 0-1 of the design: the long runs, Pi_s at their end sqrt(10) below the trained minimum,
    i.e. 10x the longest trained sliding at that load group. Rows 2-7: a 6-case LHS with a seed
    the shipped model was not built with (held out). Realised on the reference pin (FE results
    depend on the dimensionless groups only, doe.realise).
    """
    long = pd.DataFrame({"pi_s": shipped.envelope_["pi_s"][0] / math.sqrt(10.0), "load_group": LONG_RUN_LAMBDAS,
                         "friction": 0.0, "geometry": "sphere", "kd_ratio": 0.0})
    held = latin_hypercube(default_space("fe"), N_HELD_OUT, seed=11)
    sweep = build_dataset(tmp_path_factory.mktemp("fe") / "runs", design=pd.concat([long, held], ignore_index=True),
                          settings=fe_settings, simulator="fe", n_jobs=2)
    return sweep


@pytest.fixture(scope="module")
def held_out(fe_runs):
    return fe_runs.table[fe_runs.table["case_id"] >= len(LONG_RUN_LAMBDAS)].reset_index(drop=True)


def _inside(model, table):
    d = dimensionless(table[list(INPUT_COLUMNS)])
    ok = np.ones(len(table), bool)
    for key in ("pi_s", "load_group", "friction"):
        ok &= (d[key] >= model.envelope_[key][0]) & (d[key] <= model.envelope_[key][1])
    return ok


def _errors(model, table):
    t = table[_inside(model, table)]
    pred, lo, hi = model.predict_interval(t[list(INPUT_COLUMNS)])
    y = t["wear_depth_mm"].to_numpy()
    rel = pred / y - 1.0
    return len(t), float(np.sqrt(np.mean(rel**2))), float(np.abs(rel).max()), float(np.mean((y >= lo) & (y <= hi)))


def test_shipped_model_is_fe_trained_small_and_carries_its_provenance(shipped):
    size = DEFAULT_MODEL.stat().st_size
    assert size < 2 * 1024**2  # the size limit for shipped data
    card = json.loads(DEFAULT_CARD.read_text())
    assert card["training_hash"] == shipped.training_hash_ and card["size_bytes"] == size
    assert shipped.simulator == "fe" and shipped.provenance_["simulator"] == "fe"
    # friction 0..1: the frictionless block and the 3D frictional block (levels up to mu = 1)
    assert shipped.envelope_ == card["envelope"] and shipped.envelope_["friction"] == [0.0, 1.0]
    assert [p["n_cases"] for p in card["design_parts"]] == [32, 30]
    assert shipped.source_table_hash_ == shipped.provenance_["training_hash"] == card["table_hash"]
    # it records the shipped calibration's window (the campaign fit of issue 20; written by
    # benchmarks/build_default_surrogate.py --rewindow, metadata only: the training hashes above are the
    # build's), to full precision
    cal = WearCalibration.load(DEFAULT_CALIBRATION)
    assert shipped.calibration_window == cal.window.to_dict()
    assert shipped.provenance_["code_version"]["git_commit"]


def test_shipped_model_vs_held_out_fe_runs(shipped, held_out):
    assert set(held_out["case_hash"]).isdisjoint(shipped.provenance_["case_hashes"])
    n, rms, worst, cover = _errors(shipped, held_out)
    print(f"\nshipped surrogate vs {n} held-out FE rows ({N_HELD_OUT} runs): RMS rel {rms:.2e}, max rel {worst:.2e}, "
          f"2-sigma band coverage {cover:.2f}")
    assert n >= 45  # most held-out rows lie inside the trained box
    assert rms <= 0.03 and worst <= 0.10  # the targets


def test_fast_gp_algebra_is_sklearns(shipped, held_out):
    """The shipped model's FittedGP (numpy) against scikit-learn's GaussianProcessRegressor
    holding the same hyperparameters, at the held-out FE rows. The model was built on another
    machine: a refit on the stored standardised data reproduces its Cholesky factor and weights
    to kappa(K) times round-off (tests/gp_checks.py), and the algebra is compared on the stored
    factors themselves (same operations on the same numbers)."""
    from gp_checks import assert_refit_agrees, sklearn_on_stored, sklearn_predict

    from surrogate.model import _features

    g = shipped.gp_
    assert_refit_agrees(g)
    gp = sklearn_on_stored(g)
    d = dimensionless(held_out[list(INPUT_COLUMNS)])
    Z = _features(d["zeta"], d["load_group"], d["friction"], shipped.friction_gap_)
    m_ref, s_ref = sklearn_predict(gp, g, Z)
    m, s = g.predict(Z)
    # the same operations in the same order: agreement to round-off (measured: bit-identical)
    np.testing.assert_allclose(m, m_ref, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(s, s_ref, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("run", range(len(LONG_RUN_LAMBDAS)))
def test_ten_times_the_trained_cycles_against_a_long_fe_run(shipped, fe_runs, run):
    """Cycles N at the trained minimum Pi_s, predict 10 N, compare with one FE run to 10 N.

    Tolerance: the issue's 3 %. The truth must lie in the band widened by the FE's own step
    noise (0.5 %: the white-noise level of the GP, ~1e-3 relative, times a safety of 5).
    """
    rows = fe_runs.table[fe_runs.table["case_id"] == run]
    c = rows.iloc[-1]
    s_n = c.distance_mm / 10.0  # the longest trained sliding at this load group
    res = shipped.query(load_n=c.load_n, radius_mm=c.radius_mm, ec_mpa=c.ec_mpa, kd=c.kd, friction=0.0,
                        cycles=[s_n / SPC, 10 * s_n / SPC], sliding_per_cycle_mm=SPC, velocity_mm_s=400.0,
                        window=WIDE)
    assert res.pi_s[0] == pytest.approx(shipped.envelope_["pi_s"][0], rel=1e-9)
    assert res.in_window and not res.extrapolated[0] and res.extrapolated[1]
    assert any("below the trained minimum" in w for w in res.warnings)
    truth = float(c.wear_depth_mm)
    err = res.wear_depth_mm[1] / truth - 1.0
    lo, hi = res.wear_depth_lo_mm[1] / truth - 1, res.wear_depth_hi_mm[1] / truth - 1
    print(f"\nlambda {LONG_RUN_LAMBDAS[run]:g}: 10 N vs long FE run: rel error {err:+.2e}, band [{lo:+.2e}, {hi:+.2e}]")
    assert abs(err) <= 0.03
    assert lo - 0.005 <= 0.0 <= hi + 0.005
    assert 0.5 * (hi - lo) <= 0.03  # a band wider than the target would make containment vacuous


def test_multi_fidelity_learns_the_fe_giwm_ratio(fe_runs, held_out, tmp_path):
    """GIWM twin as the low-fidelity base, FE/GIWM learned from 3 FE runs, checked on 3 others.

    The 3 training runs are the held-out set's two extremes in the elastic ratio zeta (the
    limits below are claims about them) and one between (rank 2 of 6); the other 3 are never
    trained on here.

    Independent references for the learned ratio (the residual GP), at friction 0:
    * zeta -> 0 (long sliding): both wear like the rigid cap, FE/GIWM -> 1 (< 0.3 % at zeta 3e-3,
      the GIWM's own elastic term is ~zeta there and the FE's is smaller, theory §6.2);
    * zeta -> infinity (elastic contact, tiny wear): the FE wears the centre at the Hertz p_max
      = 1.5 FN/(pi a0^2) (eq. 3.2), the GIWM at FN/(pi a^2) with its coupled a^3 = FN RP/Ec
      (eqs. 3.3, 3.6b with hw = 0), i.e. a^2 = (4/3)^(2/3) a0^2; so FE/GIWM -> 1.5 (4/3)^(2/3) = 1.817.
      Tolerance 2 %: the FE's p_max is within 0.2 % of Hertz, its wear within ~1 % of a finer run.
    Then the multi-fidelity model meets the issue's targets on the held-out FE runs.
    """
    zeta_max = held_out.groupby("case_id").apply(lambda t: dimensionless(t[list(INPUT_COLUMNS)])["zeta"].max())
    order = zeta_max.sort_values().index.to_numpy()
    train_ids = order[[0, len(order) // 2 - 1, -1]]
    train = held_out["case_id"].isin(train_ids).to_numpy()
    lo = build_dataset(tmp_path / "giwm", n_cases=24, seed=12, space=default_space("fe"), simulator="giwm", n_jobs=2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = WearSurrogate(n_restarts_optimizer=0, calibration_window=WIDE.to_dict()).fit_table(
            held_out[train], fe_runs.provenance, low_table=lo.table, low_provenance=lo.provenance)
    hi = held_out[train]
    assert model.low_fidelity_["n_points"] == len(lo.table)
    assert model.provenance_["low_fidelity"]["simulator"] == "giwm"
    from surrogate.model import _features

    def ratio(zeta, lam):
        Z = _features(np.array([zeta]), np.array([lam]), np.array([0.0]))
        return float(np.exp(model.gp_.predict(Z)[0][0]))

    d = dimensionless(hi[list(INPUT_COLUMNS)])
    i_lo, i_hi = int(np.argmin(d["zeta"])), int(np.argmax(d["zeta"]))
    r_lo, r_hi = ratio(d["zeta"][i_lo], d["load_group"][i_lo]), ratio(d["zeta"][i_hi], d["load_group"][i_hi])
    print(f"\nlearned FE/GIWM: {r_lo:.4f} at zeta {d['zeta'][i_lo]:.3g}, {r_hi:.4f} at zeta {d['zeta'][i_hi]:.3g}")
    assert r_hi == pytest.approx(1.5 * (4 / 3) ** (2 / 3), rel=0.02)
    # Smallest trained zeta (~3e-2): the elastic terms are ~zeta of the depth, so the ratio is
    # within a few zeta of 1 and far below the elastic limit.
    assert 1.0 <= r_lo <= 1.0 + 5 * d["zeta"][i_lo]
    # Long run (400 mN Si3N4 at 500 m, zeta ~ 1e-5, far past the trained Pi_s): the carried
    # correction reaches the rigid cap, as the GIWM does: 1 % (as in the theory §3.4 test).
    s_long = 5e5
    long = model.query(load_n=0.4, radius_mm=0.794, ec_mpa=SI3N4_EC, kd=13.5e-9, friction=0.0, cycles=[s_long / SPC],
                       sliding_per_cycle_mm=SPC, velocity_mm_s=400.0)
    ref = pin_wear(0.4, 0.794, SI3N4_EC, 13.5e-9, s_long, step_mm=s_long / 4000).final()["wear_depth_mm"]
    assert long.wear_depth_mm[0] == pytest.approx(ref, rel=0.01)
    n, rms, worst, cover = _errors(model, held_out[~train])
    print(f"\nmulti-fidelity (3 FE + 24 GIWM runs) vs {n} held-out FE rows (3 other runs): RMS rel {rms:.2e}, "
          f"max rel {worst:.2e}")
    assert n >= 15 and rms <= 0.03 and worst <= 0.10
    path = save_model(model, tmp_path / "mf.skops")
    X = held_out[list(INPUT_COLUMNS)].iloc[:20]
    for a, b in zip(model.predict_interval(X, allow_extrapolation=True),
                    load_model(path).predict_interval(X, allow_extrapolation=True)):
        assert np.array_equal(a, b)


def test_shipped_model_saved_and_loaded_predicts_identically(shipped, held_out, tmp_path):
    again = load_model(save_model(shipped, tmp_path / "copy.skops"))
    X = held_out[list(INPUT_COLUMNS)]
    for a, b in zip(shipped.predict_interval(X, allow_extrapolation=True),
                    again.predict_interval(X, allow_extrapolation=True)):
        assert np.array_equal(a, b)
    q = dict(load_n=0.4, radius_mm=0.794, ec_mpa=SI3N4_EC, kd=13.5e-9, friction=0.0, cycles=[10.0, 1e4],
             sliding_per_cycle_mm=SPC, velocity_mm_s=400.0)
    assert np.array_equal(shipped.query(**q).wear_depth_hi_mm, again.query(**q).wear_depth_hi_mm)
    assert again.training_hash_ == shipped.training_hash_ and again.envelope_ == shipped.envelope_


def test_spec_3_4_si3n4_200_400_800_mN(shipped):
    """theory §3.4 (Herz et al. 2004): kD 13.5e-9 fitted at 200 mN, 400 mm/s, 500 m; 400 mN predicted
    well; 800 mN overestimated (measured 800 mN wear only slightly above 400 mN at 500 m).

    What the numbers in the text let us assert:
    * the surrogate reproduces the GIWM the fit was made with (eq. 3.5 loop, here
      lifepredict.physics.giwm) within 1 %: 500 m is far past the trained Pi_s (zeta ~ 1e-5), where
      the FE and the GIWM both follow the rigid cap and the surrogate's asymptote is that cap;
    * 200 mN at 500 m sits exactly on the calibration window's lower pressure edge (the
      window was computed from that GIWM point): the calibrating test itself is inside its
      own window, and a run 1e-4 longer (50 m) is refused: the guard is tight, not approximate;
    * the model's 800 mN wear is sqrt(2) x its 400 mN wear (h ~ sqrt(FN kD s / (pi RP)),
      eq. 3.14), i.e. ~41 % above it, not "slightly above": the model (surrogate and GIWM
      alike) overestimates the 800 mN test, as the text says. Tolerance 1 % on sqrt(2): the
      elastic correction and cap excess h/(6R) are < 0.5 % here.
    """
    s = 5e5  # 500 m
    cyc = [1e5 / SPC, s / SPC]  # 100 m and 500 m
    kd = 13.5e-9
    giwm = {f: pin_wear(f, 0.794, SI3N4_EC, kd, s, step_mm=s / 4000) for f in (0.2, 0.4, 0.8)}
    h = {}
    for f in (0.4, 0.8):
        res = shipped.query(load_n=f, radius_mm=0.794, ec_mpa=SI3N4_EC, kd=kd, friction=0.0, cycles=cyc,
                            sliding_per_cycle_mm=SPC, velocity_mm_s=400.0, window=SPEC_3_4_WINDOW)
        assert res.in_window  # inside theory §3.4's Si3N4 window (answered with the asymptote note)
        h[f] = res.wear_depth_mm[-1]
        assert h[f] == pytest.approx(giwm[f].wear_depth_mm[-1], rel=0.01)
    longer = [c * (1 + 1e-4) for c in cyc]  # 50 m past the test: GIWM end pressure 5e-5 lower
    with pytest.raises(OutOfWindowError, match=r"contact pressure 1\.7405\d*\.\.[\d.]+ MPa is outside"):
        shipped.query(load_n=0.2, radius_mm=0.794, ec_mpa=SI3N4_EC, kd=kd, friction=0.0, cycles=longer,
                      sliding_per_cycle_mm=SPC, velocity_mm_s=400.0, window=SPEC_3_4_WINDOW)
    res = shipped.query(load_n=0.2, radius_mm=0.794, ec_mpa=SI3N4_EC, kd=kd, friction=0.0, cycles=cyc,
                        sliding_per_cycle_mm=SPC, velocity_mm_s=400.0, window=SPEC_3_4_WINDOW)
    assert res.in_window and not any(w.startswith("EXTRAPOLATED") for w in res.warnings)
    window_low = SPEC_3_4_WINDOW.pressure_mpa[0]
    assert res.mean_pressure_mpa[-1] == pytest.approx(window_low, rel=1e-3)  # on the edge, not far out
    h[0.2] = res.wear_depth_mm[-1]
    assert h[0.2] == pytest.approx(giwm[0.2].wear_depth_mm[-1], rel=0.01)
    assert h[0.4] / h[0.2] == pytest.approx(math.sqrt(2), rel=0.01)
    assert h[0.8] / h[0.4] == pytest.approx(math.sqrt(2), rel=0.01)
    print(f"\ntheory §3.4 at 500 m (surrogate): 200 mN {h[0.2] * 1e3:.2f} um, 400 mN {h[0.4] * 1e3:.2f} um, "
          f"800 mN {h[0.8] * 1e3:.2f} um (800/400 = {h[0.8] / h[0.4]:.3f}; measured: 'only slightly above')")


# TE67 pairs (60 N, ~100 N) per blend. PPS+45PTFE's first 60 N test records no positive wear
# (the LVDT drifts upward all run: fit_kd refuses it), so its second 60 N test is used.
TE67_PAIRS = {"PPS": ("PPS_60N_1.tsv", "PPS_100N_1.tsv"),
              "PPS+30PTFE": ("PPS+30PTFE_60N_200RPM_30MINS_1.tsv", "PPS+30PTFE_100N_200RPM_30MINS_1.tsv"),
              "PPS+45PTFE": ("PPS+45PTFE_60N_200RPM_30MINS_2.tsv", "PPS+45PTFE_100N_200RPM_30MINS_1.tsv")}
TE67_AREA = 28.27  # mm^2, a 6 mm flat pin: assumed (not recorded), as in docs/calibration.md


def _te67_velocity(test):
    v = np.asarray(test.velocity_mm_s)
    return float(np.median(v[v > 0]))


def _te67_moving(test):
    """The record's sliding distances past the start (s = 0 is no cycle) and their wear [mm]."""
    s, y = np.asarray(test.distance_mm, float), np.asarray(test.wear_mm, float)
    return s[s > 0], y[s > 0]


def _te67_query(model, fit, test, area=TE67_AREA, **kw):
    spc = 2 * math.pi * test.track_radius_mm
    return model.query(load_n=test.load_n, kd=fit.kd, friction=0.0, cycles=_te67_moving(test)[0] / spc,
                       sliding_per_cycle_mm=spc, velocity_mm_s=_te67_velocity(test), window=fit.calibration.window,
                       geometry="flat", area_mm2=area, **kw)


@pytest.mark.parametrize("blend", list(TE67_PAIRS))
@pytest.mark.parametrize("direction", ["60->100", "100->60"])
def test_te67_flat_pin_calibrated_on_one_load_predicts_the_other(shipped, blend, direction):
    """TE67 PPS / PTFE exports: flat pins (docs/calibration.md), 150 mm/s, ~2.1 and ~3.5 MPa.

    Calibrate kD on one load with lifepredict.calibration.fit.fit_kd (flat pin, Archard), predict the
    other load's wear curve with the surrogate's flat-pin geometry (constant contact area: the
    elastic correction is identically 1, the surrogate is h = kD FN s / A, eq. 2.35).
    What is asserted:
    * the other load's pressure FN/A lies outside the calibration's one-point pressure
      window, so the query is refused naming that range; with extrapolation allowed every
      point is flagged;
    * the answer is the closed form kD FN s / A, computed here by hand (round-off);
    * the assumed area cancels (fitted kD scales with A, eq. 2.35): the curve for a 2x
      larger assumed area is the same to round-off; only the window pressure moves.
    The error against the measured curve is reported (docs/surrogate.md), not bounded: the
    PTFE blends bed in (fast first 10-20 um) and a constant-rate law misses that at any kD;
    and repeat 60 N tests of one blend differ by more than the load effect. Only for PPS, which
    wears at a steady rate, the theory §3.4 finding (a load-independent kD held at 2x load) bounds
    the end error of a 1.6x load step: within 25 %.
    """
    a, b = TE67_PAIRS[blend] if direction == "60->100" else TE67_PAIRS[blend][::-1]
    src, dst = read_test(TE67 / a), read_test(TE67 / b)
    fit = fit_kd(src, flat_pin_area_mm2=TE67_AREA)
    p_dst = dst.load_n / TE67_AREA
    with pytest.raises(OutOfWindowError, match=rf"contact pressure {p_dst:.4g}\.\.{p_dst:.4g} MPa is outside"):
        _te67_query(shipped, fit, dst)
    res = _te67_query(shipped, fit, dst, allow_extrapolation=True)
    assert not res.in_window and res.extrapolated.all()
    assert any(w.startswith("EXTRAPOLATED: contact pressure") for w in res.warnings)
    s, y = _te67_moving(dst)
    np.testing.assert_allclose(res.wear_depth_mm, fit.kd * dst.load_n * s / TE67_AREA, rtol=1e-12)
    np.testing.assert_array_equal(res.wear_depth_lo_mm, res.wear_depth_mm)  # exact given kD: no model band
    fit2 = fit_kd(src, flat_pin_area_mm2=2 * TE67_AREA)
    res2 = _te67_query(shipped, fit2, dst, area=2 * TE67_AREA, allow_extrapolation=True)
    np.testing.assert_allclose(res2.wear_depth_mm, res.wear_depth_mm, rtol=1e-9)
    assert fit2.calibration.window.pressure_mpa[0] == pytest.approx(0.5 * fit.calibration.window.pressure_mpa[0])
    # The source load itself is inside its own window (velocity 150 mm/s included).
    assert _te67_query(shipped, fit, src).in_window
    rms = float(np.sqrt(np.mean((res.wear_depth_mm - y) ** 2)))
    end = float(res.wear_depth_mm[-1] / y[-1] - 1)
    print(f"\nTE67 {blend} {src.load_n:g} N fit (kD {fit.kd:.3g}) -> {dst.load_n:g} N: RMS error "
          f"{rms * 1e3:.1f} um (final wear {y[-1] * 1e3:.1f} um), end {100 * end:+.1f} %")
    if blend == "PPS":
        assert abs(end) < 0.25


def test_te67_spherical_query_is_outside_the_shipped_model():
    """Asked as a sphere (the shipped model's geometry) the TE67 point is refused: its velocity is
    below the shipped Si3N4 window and 60 N on the reference sphere is above the trained load group."""
    t = read_test(TE67 / "PPS_60N_1.tsv")
    fit = fit_kd(t, flat_pin_area_mm2=TE67_AREA)
    model = load_model(DEFAULT_MODEL)
    with pytest.raises(OutOfWindowError) as exc:
        model.query(load_n=t.load_n, radius_mm=0.794, ec_mpa=SI3N4_EC, kd=fit.kd, friction=0.0,
                    cycles=[100.0, 1000.0], sliding_per_cycle_mm=2 * math.pi * t.track_radius_mm,
                    velocity_mm_s=_te67_velocity(t))
    msg = str(exc.value)
    assert "sliding velocity" in msg and "[200, 800] mm/s" in msg and "load group" in msg
    assert fit.calibration.extra["swept"]["velocity_mm_s"][1] < model.calibration_window["velocity_mm_s"][0]


def test_the_calibrating_test_is_inside_its_own_window(shipped):
    """Issue 13 item 6: the shipped Si3N4 calibration's own test (200 mN, 500 m, 400 mm/s) is inside.

    Why it was refused: the window's lower edge is the GIWM mean pressure at the end of that
    test (lifepredict.report.page.si3n4_calibration, stored to full precision, 1.7406126816651637
    MPa), but the surrogate checked the pressure of its OWN predicted worn state, whose
    learned FE correction makes the pin 2e-4 deeper there -> 1.74026 MPa, "outside". The check
    now uses the window's own quantities (Hertz p_max at the start, GIWM mean pressure at the
    end: WearSurrogate.window_pressures_mpa), so the test maps onto the edge to round-off
    (independent reference: the stored derivation value), within WINDOW_RTOL.
    """
    from lifepredict.calibration.window import WINDOW_RTOL, OperatingWindow, WearCalibration

    # the calibration the shipped model was built with (theory §3.4's window and kD 13.5e-9)
    cal = WearCalibration(13.5e-9, (1.2344803031022028e-08, 1.4655196968977974e-08), SPEC_3_4_WINDOW)
    s = 5e5
    p = shipped.window_pressures_mpa(0.2, 0.794, SI3N4_EC, cal.kd, 0.0, np.array([1e5, s]))
    # end: the stored derivation of the window edge (same GIWM state), to round-off
    assert p[1] == pytest.approx(1.7406126816651637, rel=1e-12)
    assert p[0] == pytest.approx(sphere_on_flat(0.2, 0.794, SI3N4_EC).p_max_mpa, rel=1e-15)
    spc = 2 * math.pi * 3.0
    res = shipped.query(load_n=0.2, radius_mm=0.794, ec_mpa=SI3N4_EC, kd=cal.kd, friction=0.0,
                        cycles=[s / spc], sliding_per_cycle_mm=spc, velocity_mm_s=400.0, window=cal.window)
    assert res.in_window
    # and the shipped campaign calibration's 200 mN test at its pooled kD is inside the window the
    # shipped model records by default (its low edge is that test's end pressure under the pooled kD)
    shipped_cal = WearCalibration.load(DEFAULT_CALIBRATION)
    res = shipped.query(load_n=0.2, radius_mm=0.794, ec_mpa=SI3N4_EC, kd=shipped_cal.kd, friction=0.0,
                        cycles=[s / spc], sliding_per_cycle_mm=spc, velocity_mm_s=400.0)
    assert res.in_window
    # The tolerance is what it says: an edge moved in by 2 x WINDOW_RTOL refuses the same test,
    # and the refusal prints enough digits to show the two numbers differ.
    lo, hi = cal.window.pressure_mpa
    tighter = OperatingWindow((lo * (1 + 2 * WINDOW_RTOL), hi), cal.window.velocity_mm_s)
    with pytest.raises(OutOfWindowError, match=r"contact pressure 1\.7406\d*\.\.[\d.]+ MPa is outside the tested "
                                               r"window \[1\.7406\d*, 1855[\d.]*\] MPa"):
        shipped.query(load_n=0.2, radius_mm=0.794, ec_mpa=SI3N4_EC, kd=cal.kd, friction=0.0, cycles=[s / spc],
                      sliding_per_cycle_mm=spc, velocity_mm_s=400.0, window=tighter)


N_FRICTION_HELD_OUT = 6


@pytest.fixture(scope="module")
def friction_held_out(shipped, fe_settings, tmp_path_factory):
    """6 held-out frictional FE runs (the 3D half model with Coulomb friction, fem.wear_scenes),
    a seeded LHS over the shipped design space with friction 0..1 (seed 31: neither a training
    seed, 0 and 2, nor the one the friction block was developed against, 21). ~5 s on 2 jobs."""
    held = latin_hypercube(default_space("fe", 1.0), N_FRICTION_HELD_OUT, seed=31)
    assert (held["friction"] > 0).all()  # every one is a 3D frictional run
    return build_dataset(tmp_path_factory.mktemp("fe_mu") / "runs", design=held, settings=fe_settings,
                         simulator="fe", n_jobs=2).table


def test_shipped_model_vs_held_out_frictional_3d_fe_runs(shipped, friction_held_out):
    """Issue 11 item 4: RMS <= 3 % against held-out 3D frictional FE runs; the band covers >= 90 %."""
    assert set(friction_held_out["case_hash"]).isdisjoint(shipped.provenance_["case_hashes"])
    n, rms, worst, cover = _errors(shipped, friction_held_out)
    print(f"\nshipped surrogate vs {n} held-out 3D frictional FE rows ({N_FRICTION_HELD_OUT} runs, mu "
          f"{friction_held_out['friction'].min():.2f}..{friction_held_out['friction'].max():.2f}): RMS rel {rms:.2e}, "
          f"max rel {worst:.2e}, 2-sigma band coverage {cover:.2f}")
    assert n >= 45
    assert rms <= 0.03 and worst <= 0.10
    assert cover >= 0.90


def test_friction_acts_through_sarkar_alone_for_one_material(shipped):
    """What the correction learned about friction, against theory: for two bodies of one material
    the Coulomb traction does not couple into the normal pressure (Dundurs beta = 0, theory §6.3),
    so at a fixed Sarkar kD_eff (eq. 2.36) the FE wear, and hence the learned correction, does not
    depend on mu. Query mu = 0.1 and mu = 1 with base kD chosen so kD_eff is the same: the
    predictions agree to the 3D FE's step-control scatter (0.2 % RMS measured against a run at a
    4x finer tolerance, docs/surrogate.md), taken as 0.5 %. And against the frictionless model
    (axisymmetric FE) they differ by at most the two FE discretisations' difference, 3 %."""
    kd_eff = 13.5e-9
    q = dict(load_n=0.4, radius_mm=0.794, ec_mpa=SI3N4_EC, cycles=[2.0, 20.0, 60.0], sliding_per_cycle_mm=SPC,
             velocity_mm_s=400.0, window=WIDE)
    h = {mu: shipped.query(kd=kd_eff / math.sqrt(1 + 3 * mu * mu), friction=mu, **q) for mu in (0.0, 0.1, 1.0)}
    assert all(r.in_window and not r.warnings for r in h.values())
    np.testing.assert_allclose(h[1.0].wear_depth_mm, h[0.1].wear_depth_mm, rtol=0.005)
    np.testing.assert_allclose(h[1.0].wear_depth_mm, h[0.0].wear_depth_mm, rtol=0.03)
