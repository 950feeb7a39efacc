"""The kD band (lifepredict.physics.kd_band): quantiles of kD and the life quantiles they give.

References, independent of the code under test:
- closed form (no friction scatter): scipy.stats.lognorm(s=sigma, scale=kd).ppf, to 1e-12
  (both are kd exp(sigma z_q); only the last ulps of z_q and exp differ);
- the same quantiles from a seeded 10^6-sample Monte Carlo, within 4 of its own standard errors;
- the friction-scatter path (sampled, seeded) against the quantiles of the exact mixture
  distribution by quadrature, within 4 standard errors of its 40 000 draws, and bit-identical to
  the figures recorded in the demo golden;
- the four places that turn a life at kD into life quantiles (report direct, report surrogate,
  design scaled, design surrogate) against each other on the shipped example, to 1e-12.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate, optimize, stats

from lifepredict.calibration.window import WearCalibration
from lifepredict.physics.kd_band import (KD_OF_LIFE, Z_CI95, Z_OF_QUANTILE, kd_quantiles, kd_sigma_ln,
                                         life_quantiles)
from lifepredict.physics.sarkar import sarkar_factor

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "lifepredict/data/planetary_si3n4.toml"
CALIBRATION = ROOT / "lifepredict/data/si3n4_calibration.json"
SHIPPED = json.loads(CALIBRATION.read_text())
KD, CI = SHIPPED["kd"], tuple(SHIPPED["kd_ci95"])
LEVELS = {"p10": 0.1, "p50": 0.5, "p90": 0.9}


def test_normal_quantiles_are_scipys():
    for q, p in LEVELS.items():
        assert Z_OF_QUANTILE[q] == stats.norm.ppf(p)   # to the last bit
    # the interval's z as the calibration uses it (7 digits of norm.ppf(0.975))
    assert Z_CI95 == pytest.approx(stats.norm.ppf(0.975), rel=1e-7)


@pytest.mark.parametrize("kd, ci", [(KD, CI), (1e-8, (0.8e-8, 1.25e-8)), (2e-9, (1e-9, 5e-9)),
                                    (3e-7, (2.9e-7, 3.05e-7))])
def test_closed_form_equals_scipy_lognormal(kd, ci):
    sigma = math.log(ci[1] / ci[0]) / (2 * 1.959964)
    want = stats.lognorm(s=sigma, scale=kd).ppf([0.1, 0.5, 0.9])
    for friction in (None, 0.5):   # a friction without scatter changes nothing
        got = kd_quantiles(kd, ci, friction, 0.0)
        np.testing.assert_allclose([got["p10"], got["p50"], got["p90"]], want, rtol=1e-12, atol=0)
    assert kd_quantiles(kd, ci)["p50"] == kd


def test_closed_form_within_the_standard_error_of_a_large_monte_carlo():
    # n = 10^6 seeded draws of ln kD ~ N(ln kd, sigma). The standard error of a sample quantile is
    # sqrt(p (1 - p) / n) / f(x_p); for the log-normal, relative to x_p, sigma sqrt(p (1-p)/n) / phi(z_p)
    # (7.5e-5 at P10/P90, 5.5e-5 at P50 for the shipped interval). 4 standard errors: a correct
    # closed form fails with probability ~6e-5 per quantile; the seed makes the check deterministic.
    n = 10 ** 6
    sigma = kd_sigma_ln(CI)
    k = KD * np.exp(sigma * np.random.default_rng(20240607).standard_normal(n))
    mc = np.percentile(k, [10, 50, 90])
    got = kd_quantiles(KD, CI)
    for (q, p), m in zip(LEVELS.items(), mc):
        se = sigma * math.sqrt(p * (1 - p) / n) / stats.norm.pdf(stats.norm.ppf(p))
        assert abs(got[q] / m - 1) < 4 * se, q


def test_point_interval_gives_one_value():
    assert kd_quantiles(1e-8, (1e-8, 1e-8)) == {"p10": 1e-8, "p50": 1e-8, "p90": 1e-8}


def _mixture_quantiles(kd, ci, friction, friction_std):
    """Quantiles and densities of kD_eff = kd exp(sigma Z) S(mu)/S(mu0), mu ~ N(friction, std):
    F(k) = E_mu[Phi((ln(k/kd) - ln(S(mu)/S(mu0))) / sigma)] by quadrature over mu within +-9
    standard deviations (the mass outside, 2e-19, and with it the clip of mu at 0, 10 standard
    deviations out here, are left out)."""
    sigma = kd_sigma_ln(ci)
    s0 = float(sarkar_factor(friction))
    lo, hi = friction - 9 * friction_std, friction + 9 * friction_std
    assert lo > 0

    def expect(g):
        def f(mu):
            return g(math.log(float(sarkar_factor(mu)) / s0)) * stats.norm.pdf(mu, friction, friction_std)
        return integrate.quad(f, lo, hi, epsabs=0, epsrel=1e-13, limit=200)[0]

    def cdf(k):
        return expect(lambda lr: stats.norm.cdf((math.log(k / kd) - lr) / sigma))

    def pdf(k):
        return expect(lambda lr: stats.norm.pdf((math.log(k / kd) - lr) / sigma)) / (sigma * k)

    out = {}
    for q, p in LEVELS.items():
        x = optimize.brentq(lambda k: cdf(k) - p, kd / 2, kd * 2, xtol=1e-24, rtol=1e-14)
        out[q] = (x, pdf(x))
    return out


def test_friction_scatter_is_sampled_seeded_and_matches_the_exact_mixture():
    n = 40000
    got = kd_quantiles(KD, CI, 0.5, 0.05)
    # reproducible: the same figures on every call; the seed is what fixes them
    assert kd_quantiles(KD, CI, 0.5, 0.05) == got
    assert kd_quantiles(KD, CI, 0.5, 0.05, seed=7) != got
    # the figures the demo and report_direct goldens hold (the sampled path is the recorded one)
    golden = json.loads((ROOT / "tests/data/golden/demo.json").read_text())["kd_quantiles"]
    assert got == golden
    # against the exact distribution, within 4 standard errors sqrt(p(1-p)/n)/f(x_p) of n draws
    for q, (x, f) in _mixture_quantiles(KD, CI, 0.5, 0.05).items():
        p = LEVELS[q]
        se = math.sqrt(p * (1 - p) / n) / f
        assert abs(got[q] - x) < 4 * se, (q, got[q], x, se)
    # friction scatter widens the band beyond the log-normal's
    plain = kd_quantiles(KD, CI)
    assert got["p90"] / got["p10"] > plain["p90"] / plain["p10"]


def test_life_quantiles_take_the_complementary_kd_quantile():
    kq = {"p10": 1.0e-8, "p50": 1.2e-8, "p90": 1.5e-8}
    lives = life_quantiles(1000.0, 1.2e-8, kq)
    assert KD_OF_LIFE == {"p10": "p90", "p50": "p50", "p90": "p10"}
    assert lives == {"p10": 1000.0 * 1.2e-8 / 1.5e-8, "p50": 1000.0, "p90": 1000.0 * 1.2e-8 / 1.0e-8}
    assert lives["p10"] < lives["p50"] < lives["p90"]


@pytest.fixture(scope="module")
def shipped_runs(tmp_path_factory):
    """The shipped example under the shipped calibration, with its friction scatter (sampled kD
    quantiles) and without (closed form): report's direct and surrogate results and design's
    scaled and surrogate rows of the same designs."""
    from lifepredict.design.model import Design
    from lifepredict.design.scaled_model import ScaledLifeModel
    from lifepredict.design.spec import apply_design, content_hash
    from lifepredict.design.surrogate_model import SurrogateLifeModel
    from lifepredict.design.sweep import read_base
    from lifepredict.gears.geometry import scene_from_dict
    from lifepredict.gears.life import life_from_stages, predict_life
    from lifepredict.gears.surrogate_life import predict_life_surrogate

    cal = WearCalibration.load(CALIBRATION)
    base = read_base(SCENE)
    designs = []
    for point in ({}, {"operation.friction_std": 0.0}):
        s = apply_design(base, point)
        designs.append(Design(point, s, content_hash(s)))
    scenes = [scene_from_dict(d.scene) for d in designs]
    direct0 = predict_life(scenes[0], cal, force=True)
    # friction enters only the kD band, not the wear simulation: the second design's direct result
    # is the same stages through the same life_from_stages that predict_life ends with
    direct = [direct0, life_from_stages(scenes[1], cal, direct0.stages, force=True)]
    surrogate = [predict_life_surrogate(sc, cal, force=True) for sc in scenes]
    scaled_rows = ScaledLifeModel(cal, cache_dir=tmp_path_factory.mktemp("kd-cache")).predict(designs)
    sur_rows = {q: SurrogateLifeModel(cal, quantile=q).predict(designs) for q in ("p10", "p90")}
    return cal, scenes, direct, surrogate, scaled_rows, sur_rows


def test_four_call_sites_give_identical_lives_on_the_shipped_example(shipped_runs):
    cal, scenes, direct, surrogate, scaled_rows, sur_rows = shipped_runs
    assert scenes[0].friction_std > 0 and scenes[1].friction_std == 0
    for i in range(2):
        kq = kd_quantiles(cal.kd, cal.kd_ci95, scenes[i].friction, scenes[i].friction_std)
        d, s, row = direct[i], surrogate[i], scaled_rows[i]
        assert d.kd_quantiles == kq and s.kd_quantiles == kq
        # report (direct): the limiting stage's life at kD through life_quantiles
        n_d = min(sr.history.life_revolutions for sr in d.stages)
        assert d.life_revolutions == life_quantiles(n_d, cal.kd, kq)
        # design (scaled) on the same design: report's life
        assert row.method == "scaled"
        for q in ("p10", "p50", "p90"):
            assert getattr(row, f"life_cycles_{q}") == pytest.approx(d.life_revolutions[q], rel=1e-12, abs=0)
            assert getattr(row, f"life_hours_{q}") == pytest.approx(d.life_hours[q], rel=1e-12, abs=0)
        # report (surrogate) and its band ends
        n_s = min(sr.history.life_revolutions for sr in s.stages)
        assert s.life_revolutions == life_quantiles(n_s, cal.kd, kq)
        lo, hi = s.surrogate["life_band_cycles_at_kd"]
        band = s.surrogate["life_band_cycles"]
        assert band == {"p10_lo": life_quantiles(lo, cal.kd, kq)["p10"],
                        "p90_hi": life_quantiles(hi, cal.kd, kq)["p90"]}
        # design (surrogate) on the same design: report's life and band
        for q, rows in sur_rows.items():
            r = rows[i]
            assert r.method == "surrogate"
            for k in ("p10", "p50", "p90"):
                assert getattr(r, f"life_cycles_{k}") == pytest.approx(s.life_revolutions[k], rel=1e-12, abs=0)
            assert r.life_cycles_band_lo == pytest.approx(life_quantiles(lo, cal.kd, kq)[q], rel=1e-12, abs=0)
            assert r.life_cycles_band_hi == pytest.approx(life_quantiles(hi, cal.kd, kq)[q], rel=1e-12, abs=0)
        assert sur_rows["p10"][i].life_cycles_band_lo == pytest.approx(band["p10_lo"], rel=1e-12, abs=0)
        assert sur_rows["p90"][i].life_cycles_band_hi == pytest.approx(band["p90_hi"], rel=1e-12, abs=0)
    # without friction scatter the band is the log-normal's closed form
    assert direct[1].kd_quantiles == {q: cal.kd * math.exp(kd_sigma_ln(cal.kd_ci95) * z)
                                      for q, z in Z_OF_QUANTILE.items()}
