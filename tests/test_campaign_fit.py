"""Campaign fit (issue 20 item 1): ``lifepredict fit`` of several files or a campaign TOML gives a
kD per test (the single-file fit's, to 1e-9), a pooled kD with its interval, and a likelihood-ratio
test of kD = k0 (p/p0)^a (v/v0)^b against a constant; the JSON records all of it."""
import json
import time

import numpy as np
import pytest

from lifepredict.calibration.campaign import CampaignTest, fit_campaign, read_campaign, run_campaign
from lifepredict.calibration.fit import fit_kd
from lifepredict.calibration.readers import WearTest, write_csv_test
from lifepredict.calibration.window import WearCalibration
from lifepredict.cli import main
from lifepredict.errors import InputError
from lifepredict.physics import giwm
from datapaths import TE67_DIR

EC = 1.0 / (2 * (1 - 0.24**2) / 304000.0)   # eq. 3.1
KD = 13.5e-9
CONDITIONS = ((0.2, 100.0), (0.4, 400.0), (0.8, 1600.0))   # load [N], speed [mm/s]


def _sphere_csv(folder, load, v, kd, seed):
    rng = np.random.default_rng(seed)
    s = np.linspace(0, 500e3, 101)[1:]
    c = giwm.pin_wear(load, 0.794, EC, kd, 500e3, step_mm=250.0)
    y = np.interp(s, c.distance_mm, c.wear_depth_mm) + rng.normal(0, 1e-3, s.size)   # +-1 um (theory §3.4)
    p = folder / f"si3n4_{load * 1e3:g}mN_{v:g}.csv"
    write_csv_test(WearTest(s, y, load, np.full(s.size, v)), p)
    return p


@pytest.fixture(scope="module")
def campaign_toml(tmp_path_factory):
    """3 Si3N4 tests with kD ~ v^0.5 and a campaign TOML listing them (defaults at the top level)."""
    d = tmp_path_factory.mktemp("campaign")
    files = [_sphere_csv(d, F, v, KD * (v / 400.0) ** 0.5, i) for i, (F, v) in enumerate(CONDITIONS)]
    tests = "\n".join(f'[[test]]\nfile = "{f.name}"\nload_n = {F}\nvelocity_mm_s = {v}\n'
                      for f, (F, v) in zip(files, CONDITIONS))
    toml = d / "campaign.toml"
    toml.write_text('pin_radius_mm = 0.794\npin_material = "si3n4"\ndisc_material = "si3n4"\n'
                    f'environment = "air, 23 C"\ntrim = "0"\n\n{tests}', encoding="utf-8")
    return toml, files


def _run(capsys, argv):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_per_test_kd_equals_the_single_file_fit_and_json_records_the_campaign(capsys, tmp_path, campaign_toml):
    toml, files = campaign_toml
    out = tmp_path / "fit.json"
    code, stdout, err = _run(capsys, ["fit", str(toml), "--json", "--out", str(out)])
    assert code == 0, err
    d = json.loads(stdout)
    for t, f in zip(d["tests"], files):
        code, single, err = _run(capsys, ["fit", str(f), "--radius", "0.794", "--pin-material", "si3n4",
                                          "--disc-material", "si3n4", "--json"])
        assert code == 0, err
        s = json.loads(single)
        # the same fit_kd on the same data: equal up to the optimiser's own reproducibility
        assert t["kd"] == pytest.approx(s["kd"], rel=1e-9)
        assert t["kd_ci95"] == pytest.approx(s["kd_ci95"], rel=1e-9)
    dep = d["dependence_test"]
    assert dep["df"] == 2 and dep["p_value"] < 0.01 and d["law"] == "power"
    assert d["kd_law"]["b"] == pytest.approx(0.5, abs=0.1)   # the generating exponent (1 um noise, 3 tests)
    lo, hi = d["pooled"]["kd_ci95"]
    assert lo < d["kd"] < hi and d["kd"] == d["pooled"]["kd"]
    assert d["pin_material"] == "si3n4" and d["environment"] == "air, 23 C"
    assert len(d["window"]["boxes"]) == 3          # three speeds: three swept boxes
    cal = WearCalibration.load(out)                # what report --calibration reads
    assert cal.kd == d["kd"] and cal.window.boxes


def test_several_files_on_the_command_line_are_a_campaign(capsys, campaign_toml):
    _, files = campaign_toml
    code, out, err = _run(capsys, ["fit", *map(str, files), "--radius", "0.794", "--pin-material", "si3n4",
                                   "--disc-material", "si3n4", "--json"])
    assert code == 0, err
    d = json.loads(out)
    assert [t["load_n"] for t in d["tests"]] == [0.2, 0.4, 0.8]
    assert d["velocity_tolerance"] == 2.0 and d["dependence_test"]["p_value"] < 0.01


def test_te67_campaign_of_repeats_is_pooled(capsys):
    names = ["PPS+30PTFE_60N_200RPM_30MINS_1.tsv", "PPS+30PTFE_60N_200RPM_30MINS_2.tsv",
             "PPS+30PTFE_100N_200RPM_30MINS_1.tsv"]
    code, out, err = _run(capsys, ["fit", *[str(TE67_DIR / n) for n in names], "--flat-pin-area", "28.27",
                                   "--json"])
    assert code == 0, err
    d = json.loads(out)
    single = [fit_kd(t, flat_pin_area_mm2=28.27).kd for t in
              (__import__("lifepredict.calibration.readers", fromlist=["read_test"]).read_test(TE67_DIR / n)
               for n in names)]
    assert [t["kd"] for t in d["tests"]] == pytest.approx(single, rel=1e-9)
    # repeats of one blend differ by more than their noise (72 vs 20 um at 540 m, docs/calibration.md):
    # the pooled interval is widened by the Birge ratio
    assert d["pooled"]["birge_ratio"] > 1
    # flat pin: each test's SSE is a convex quadratic in kD, so the minimiser of their weighted sum
    # lies between the tests' own minimisers
    assert min(single) < d["kd"] < max(single)
    lo, hi = d["kd_ci95"]
    assert lo < d["kd"] < hi


def test_3_test_campaign_fits_within_2_s(campaign_toml):
    tests, _ = read_campaign(campaign_toml[0])
    t0 = time.perf_counter()
    run_campaign(tests)
    # issue 20 target <= 2 s (benchmarks/bench_calibrate.py part 4 measures ~0.2 s on this machine)
    assert time.perf_counter() - t0 < 2.0


# --------------------------------------------------------------------------- detection rates
A_FLAT = 28.27                       # mm^2, the TE67 PPS pin (docs/calibration.md)
NOISE_MM = 1.5e-3                    # the TE67 LVDT noise measured on PPS_60N_1 (meta noise_um ~1.5 um)
GRID = ((60.0, 100.0), (100.0, 100.0), (60.0, 400.0), (100.0, 400.0))


def _flat_campaign(seed, b):
    """GIWM flat-pin tests (eq. 2.35, h = kD FN s/A) plus the measured noise; kD = 9e-8 (v/200)^b."""
    rng = np.random.default_rng(seed)
    s = np.linspace(0, 540e3, 61)[1:]
    fits = []
    for load, v in GRID:
        y = np.asarray(giwm.flat_pin_wear(load, A_FLAT, 9e-8 * (v / 200.0) ** b, s)) + rng.normal(0, NOISE_MM, s.size)
        fits.append(fit_kd(WearTest(s, y, load, v), flat_pin_area_mm2=A_FLAT))
    return fit_campaign(fits, [f"{F:g} N @ {v:g}" for F, v in GRID])


def test_a_v_half_law_is_detected_and_a_constant_rarely_flagged():
    from scipy.stats import binom

    law = [_flat_campaign(seed, 0.5) for seed in range(40)]
    hits = sum(c.p_value < 0.01 for c in law)
    assert hits >= 0.95 * len(law)
    assert np.median([c.law_params["b"] for c in law]) == pytest.approx(0.5, abs=0.02)
    const = [_flat_campaign(1000 + seed, 0.0) for seed in range(300)]
    flagged = sum(c.p_value < 0.01 for c in const)
    # A calibrated test at alpha = 0.01 flags 1 % (3 of 300); the target is <= 5 % (15 of 300).
    # If the true rate were 5 %, seeing <= 8 flags would have probability binom.cdf(8, 300, 0.05)
    # = 0.034: passing the bound argues the rate is below 5 % at the 3.4 % level, and a test that
    # is calibrated (1 %) exceeds it with probability binom.sf(8, 300, 0.01) = 0.0036.
    assert binom.cdf(8, 300, 0.05) < 0.05 and binom.sf(8, 300, 0.01) < 0.005
    assert flagged <= 8
    assert all(c.law == "constant" for c in const if c.p_value >= 0.01)


def test_a_campaign_of_two_material_pairs_or_environments_is_refused(tmp_path):
    a = CampaignTest("a.csv", "a", pin_radius_mm=0.794, pin_material="si3n4", disc_material="si3n4")
    b = CampaignTest("b.csv", "b", pin_radius_mm=0.794, pin_material="zro2", disc_material="zro2")
    with pytest.raises(InputError, match="one material pair"):
        run_campaign([a, b])
    c = CampaignTest("c.csv", "c", pin_radius_mm=0.794, pin_material="si3n4", disc_material="si3n4",
                     environment="water")
    with pytest.raises(InputError, match="one environment"):
        run_campaign([a, c])


def test_campaign_toml_keys_are_checked(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('[[test]]\nfile = "x.csv"\nload = 0.2\n', encoding="utf-8")
    code, _, err = _run(capsys, ["fit", str(bad)])
    assert code == 2 and len(err.strip().splitlines()) == 1 and "load" in err and "load_n" in err
    empty = tmp_path / "empty.toml"
    empty.write_text('pin_radius_mm = 0.794\n', encoding="utf-8")
    code, _, err = _run(capsys, ["fit", str(empty)])
    assert code == 2 and "[[test]]" in err
