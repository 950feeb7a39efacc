"""kD calibration: recovery and CI coverage on synthetic data, the Si3N4 case, real TE67 fits."""
import math

import numpy as np
import pytest

from lifepredict.physics import giwm
from lifepredict.calibration.fit import fit_friction, fit_kd
from lifepredict.errors import InputError
from lifepredict.calibration.readers import WearTest, read_test, trim_run_in
from lifepredict.calibration.window import WearCalibration
from datapaths import TE67_DIR

DATA = TE67_DIR
# Si3N4 pin and disc (theory §3.4): E = 304 GPa, nu = 0.24 both; RP = 0.794 mm; 200 mN; 500 m.
EC_SI3N4 = 1.0 / (2 * (1 - 0.24**2) / 304000.0)   # eq. 3.1 written out, not via materials.py
R_SI3N4 = 0.794
KD_SI3N4 = 13.5e-9


def _si3n4_data(rng, noise_mm=1e-3, n=100, kd=KD_SI3N4, sarkar=None):
    s = np.linspace(0.0, 500e3, n + 1)[1:]
    curve = giwm.pin_wear(0.2, R_SI3N4, EC_SI3N4, kd, 500e3, step_mm=50.0, sarkar=sarkar)
    y = np.interp(s, curve.distance_mm, curve.wear_depth_mm)
    return WearTest(s, y + rng.normal(0.0, noise_mm, s.size), 0.2, 400.0)


def test_si3n4_recovers_kd_and_window():
    rng = np.random.default_rng(12345)
    t = _si3n4_data(rng, noise_mm=1e-3, n=200)   # +-1 um: the test rig's wear resolution (theory §3.4)
    fit = fit_kd(t, radius_mm=R_SI3N4, ec_mpa=EC_SI3N4)
    lo, hi = fit.kd_ci95
    assert lo <= KD_SI3N4 <= hi
    # Standard error ~ 1 um / (23 um * sqrt(200)) * ~2 (concave curve) ~ 0.6 %: 2 % is > 3 SE.
    assert fit.kd == pytest.approx(KD_SI3N4, rel=0.02)
    assert fit.rmse_mm == pytest.approx(1e-3, rel=0.15)   # the residual is the injected noise
    # Window: Hertz p_max at 200 mN, eq. 3.2 by hand: a0 = (3 F R / (4 Ec))^(1/3).
    a0 = (3 * 0.2 * R_SI3N4 / (4 * EC_SI3N4)) ** (1 / 3)
    p_max = 1.5 * 0.2 / (math.pi * a0**2)
    assert p_max == pytest.approx(1169.0, abs=1.0)        # the brief's published value
    plo, phi = fit.calibration.window.pressure_mpa
    assert phi == pytest.approx(p_max, rel=1e-9)
    # Final mean pressure from the worn geometry (eqs. 3.3, 3.6b): a^2 = 2 R h - h^2, h = hw + he.
    hw = fit.fitted_mm[-1]
    a = math.sqrt(2 * R_SI3N4 * hw)
    for _ in range(50):
        h = hw + 0.2 / (2 * EC_SI3N4 * a)
        a = math.sqrt(2 * R_SI3N4 * h - h * h)
    assert plo == pytest.approx(0.2 / (math.pi * a * a), rel=1e-3)
    # one recorded speed, widened by the default velocity tolerance x/ 2 (window.tolerance_band)
    assert fit.calibration.window.velocity_mm_s == pytest.approx((200.0, 800.0), rel=1e-15)
    assert fit.calibration.extra["velocity_tolerance"] == 2.0
    assert fit.calibration.extra["swept"]["velocity_mm_s"] == [400.0, 400.0]
    # The calibration JSON round-trips through the consumer's loader.
    back = WearCalibration.from_dict(fit.to_dict())
    assert back.kd == fit.kd and back.window == fit.calibration.window


@pytest.mark.parametrize("geometry", ["sphere", "flat"])
def test_ci_coverage_over_seeded_trials(geometry):
    """The 95 % profile CI must cover the true kD in >= 90 % of 100 seeded noisy data sets."""
    rng = np.random.default_rng(2024)
    hits = 0
    n_trials = 100
    for _ in range(n_trials):
        if geometry == "sphere":
            t = _si3n4_data(rng, noise_mm=1.5e-3, n=60)
            fit = fit_kd(t, radius_mm=R_SI3N4, ec_mpa=EC_SI3N4)
            kd_true = KD_SI3N4
        else:
            kd_true = 4e-8
            s = np.linspace(0, 2e5, 61)[1:]
            y = kd_true * 50.0 * s / 20.0 + rng.normal(0, 2e-3, s.size)   # theory §3: dh/ds = kD FN/A
            fit = fit_kd(WearTest(s, y, 50.0, 150.0), flat_pin_area_mm2=20.0)
        lo, hi = fit.kd_ci95
        hits += lo <= kd_true <= hi
    coverage = hits / n_trials
    print(f"{geometry}: profile CI coverage {coverage:.2f} over {n_trials} trials")
    assert coverage >= 0.90


def test_flat_pin_closed_form_and_prediction():
    # Noise-free data: least squares through the origin is exact, kD = A h/(FN s).
    s = np.linspace(0, 1e5, 30)
    t = WearTest(s, 2e-8 * 10.0 * s / 4.0, 10.0, 100.0)
    fit = fit_kd(t, flat_pin_area_mm2=4.0)
    assert fit.kd == pytest.approx(2e-8, rel=1e-6)
    assert fit.calibration.window.pressure_mpa == (2.5, 2.5)   # FN/A
    # Prediction at another load: h = kD F s / A (closed form).
    assert np.allclose(fit.predict(25.0, s), 2e-8 * 25.0 * s / 4.0, rtol=1e-6)


def test_bootstrap_ci_agrees_with_profile():
    rng = np.random.default_rng(7)
    s = np.linspace(0, 2e5, 81)[1:]
    t = WearTest(s, 4e-8 * 50 * s / 20 + rng.normal(0, 2e-3, s.size), 50.0, 150.0)
    prof = fit_kd(t, flat_pin_area_mm2=20.0)
    boot = fit_kd(t, flat_pin_area_mm2=20.0, ci="bootstrap", n_boot=60, seed=1)
    assert boot.kd == prof.kd
    w_p = prof.kd_ci95[1] - prof.kd_ci95[0]
    w_b = boot.kd_ci95[1] - boot.kd_ci95[0]
    # 60 resamples estimate the 2.5/97.5 % quantiles to ~+-25 %; a factor 1.6 is generous.
    assert 1 / 1.6 < w_b / w_p < 1.6
    assert "bootstrap" in boot.calibration.ci_method


def test_sarkar_model_and_friction_fit():
    sk = giwm.SARKAR_SI3N4[0.2]
    # mu(s) fit (eq. 3.16) recovers Table 3.1 from noise-free friction data.
    s = np.linspace(0, 500e3, 400)
    f = fit_friction(s, sk.mu(s))
    assert (f.a, f.b, f.c_m) == pytest.approx((sk.a, sk.b, sk.c_m), rel=1e-4)
    # GIWM data generated with Sarkar's law at kD = 10.2e-9 (theory §1): the Sarkar fit recovers
    # it; the plain Archard fit gives kD x mean sqrt(1+3 mu^2), i.e. ~13-14e-9 (reference: 13.5e-9).
    rng = np.random.default_rng(3)
    t = _si3n4_data(rng, noise_mm=2e-4, n=200, kd=10.2e-9, sarkar=sk)
    t.friction = sk.mu(t.distance_mm)
    sar = fit_kd(t, radius_mm=R_SI3N4, ec_mpa=EC_SI3N4, model="sarkar")       # mu fitted from the data
    assert sar.kd == pytest.approx(10.2e-9, rel=0.01)
    arch = fit_kd(t, radius_mm=R_SI3N4, ec_mpa=EC_SI3N4)
    assert 1.3 < arch.kd / sar.kd < 1.45   # sqrt(1+3*0.5^2) = 1.32 .. sqrt(1+3*0.72^2) = 1.6, weighted
    assert arch.calibration.sarkar is None and sar.calibration.sarkar["c_m"] == pytest.approx(sk.c_m, rel=1e-3)


def test_fit_input_errors():
    s = np.linspace(0, 1e4, 10)
    t = WearTest(s, 1e-9 * s, None, None)
    with pytest.raises(InputError, match="records no load"):
        fit_kd(t, flat_pin_area_mm2=1.0)
    with pytest.raises(InputError, match="records no sliding velocity"):
        fit_kd(t, load_n=1.0, flat_pin_area_mm2=1.0)
    assert fit_kd(t, load_n=1.0, flat_pin_area_mm2=1.0, velocity_mm_s=5.0).calibration.window.velocity_mm_s == (2.5, 10.0)
    with pytest.raises(InputError, match="unknown model"):
        fit_kd(t, load_n=1.0, flat_pin_area_mm2=1.0, model="linear")
    with pytest.raises(InputError, match="unknown CI method"):
        fit_kd(t, load_n=1.0, flat_pin_area_mm2=1.0, ci="jackknife")
    with pytest.raises(InputError, match="needs its radius"):
        fit_kd(t, load_n=1.0, radius_mm=1.0)
    with pytest.raises(InputError, match="never positive"):
        fit_kd(WearTest(s, -1e-9 * s, 1.0, 1.0), flat_pin_area_mm2=1.0)
    with pytest.raises(InputError, match="needs mu"):
        fit_kd(t, load_n=1.0, flat_pin_area_mm2=1.0, model="sarkar", velocity_mm_s=1.0)


def test_argument_warnings_name_the_parameters():
    """The library speaks in its parameters (the CLI maps them to flags, test_cli_fit)."""
    s = np.linspace(0, 1e4, 10)
    t = WearTest(s, 1e-9 * s, 2.0, 400.0)
    w = fit_kd(t, load_n=3.0, flat_pin_area_mm2=1.0, velocity_mm_s=100.0).calibration.warnings
    assert "load_n = 3 N overrides the file's load 2 N" in w
    assert "velocity_mm_s = 100 mm/s ignored: the data records 400..400 mm/s" in w
    assert not any("--" in x for x in w)
    # within 2 % of the file's load and 5 % of its velocity: nothing to say
    quiet = fit_kd(t, load_n=2.02, flat_pin_area_mm2=1.0, velocity_mm_s=410.0).calibration.warnings
    assert not any(x.startswith(("load_n", "velocity_mm_s")) for x in quiet)


# Fit at 60 N, predict the ~100 N test of the same blend (TE67, flat pin: the area cancels in
# the prediction h = kD F s / A, so the assumed A only scales kD and the window's pressure).
PAIRS = [("PPS", "PPS_60N_1.tsv", "PPS_100N_1.tsv"),
         ("PPS+30PTFE", "PPS+30PTFE_60N_200RPM_30MINS_1.tsv", "PPS+30PTFE_100N_200RPM_30MINS_1.tsv"),
         ("PPS+45PTFE", "PPS+45PTFE_60N_200RPM_30MINS_2.tsv", "PPS+45PTFE_100N_200RPM_30MINS_1.tsv")]
AREA_MM2 = 28.27   # documented assumption: a 6 mm diameter flat pin (not recorded in the files)


def test_te67_fit_60n_predict_100n(capsys):
    """Measured on this tree (flat pin, Archard, no trim):
       PPS         kD 8.93e-8  rmse 3.4 um  | 100 N: RMS error 11.2 um, end wear +3 %
       PPS+30PTFE  kD 8.00e-8  rmse 13.6 um | 100 N: RMS error 34.2 um, end wear +49 %
       PPS+45PTFE  kD 2.45e-8  rmse 8.7 um  | 100 N: RMS error  8.7 um, end wear -3 %
    The PTFE blends run in strongly (concave curves): a constant-rate law through the origin
    does not describe them (R^2 0.27 and < 0); the prediction errors are what they are."""
    lines = []
    for blend, f60, f100 in PAIRS:
        t, u = read_test(DATA / f60), read_test(DATA / f100)
        fit = fit_kd(t, flat_pin_area_mm2=AREA_MM2)
        pred = fit.predict(u.load_n, u.distance_mm)
        rms = float(np.sqrt(np.mean((pred - u.wear_mm) ** 2)))
        rel_end = float((pred[-1] - u.wear_mm[-1]) / u.wear_mm[-1])
        lines.append(f"{blend:11s} kD {fit.kd:.3g} CI [{fit.kd_ci95[0]:.3g}, {fit.kd_ci95[1]:.3g}] "
                     f"rmse {fit.rmse_mm * 1e3:.2f} um R2 {fit.r2:.3f} | {u.load_n:g} N: RMS error "
                     f"{rms * 1e3:.1f} um, end wear {100 * rel_end:+.0f} % (measured {u.wear_mm[-1] * 1e3:.1f} um)")
        assert math.isfinite(rms) and math.isfinite(rel_end)
        # Least squares: the fit is no worse than the best kD nearby (a property, not a value).
        for k in (0.98 * fit.kd, 1.02 * fit.kd):
            assert np.sum((t.wear_mm - fit.predict(t.load_n, t.distance_mm, kd=k)) ** 2) > \
                np.sum((t.wear_mm - fit.fitted_mm) ** 2)
        # Serially correlated residuals must be flagged and the CI widened accordingly.
        assert fit.ci_inflation > 1 and any("serially correlated" in w for w in fit.calibration.warnings)
    # The steady part of pure PPS (run-in of 20 m trimmed) is described within its noise: the
    # rmse is within 2x the LVDT noise estimated independently (MAD about a running median).
    t = trim_run_in(read_test(DATA / "PPS_60N_1.tsv"), "20")
    fit = fit_kd(t, flat_pin_area_mm2=AREA_MM2)
    lines.append(f"PPS trimmed 20 m: rmse {fit.rmse_mm * 1e3:.2f} um vs noise {t.meta['noise_um']:.2f} um")
    assert fit.rmse_mm * 1e3 < 2.0 * t.meta["noise_um"]
    with capsys.disabled():
        print("\nTE67 fit 60 N -> predict 100 N (flat pin, A = 28.27 mm^2 assumed):")
        for ln in lines:
            print("  " + ln)
