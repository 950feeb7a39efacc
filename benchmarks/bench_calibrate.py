"""Benchmark: kD calibration run time vs accuracy (not a test).

1. Spherical pin (Si3N4, theory §3.4): fitted kD vs the GIWM output resolution n_steps
   (the closed-form GIWM is sampled on n_steps points and interpolated to the data).
2. Run time vs number of data points (sphere, profile CI) and CI method (profile vs bootstrap).
3. Real TE67 file (3600 rows): read + fit time.
4. Campaign fit (``lifepredict fit CAMPAIGN.toml``; issue 20 target <= 2 s for 3 tests): 3 Si3N4
   CSV tests (sphere, 100 points each, kD ~ v^0.5) read + per-test fits + pooled + LRT, and the
   3-test TE67 flat-pin campaign (3600 rows each), end to end through ``run_campaign``.
Timings on a shared 2-core machine are noisy (+-30 %).
"""
import time
from pathlib import Path

import numpy as np

from lifepredict.physics import giwm
from lifepredict.calibration.fit import fit_kd
from lifepredict.calibration.readers import WearTest, read_test

EC = 1.0 / (2 * (1 - 0.24**2) / 304000.0)
KD = 13.5e-9
DATA = Path(__file__).resolve().parents[1] / "tests" / "data" / "te67-pps-ptfe"  # vendored copy of ../shared/data


def data(n, noise_mm, seed=0):
    rng = np.random.default_rng(seed)
    s = np.linspace(0, 500e3, n + 1)[1:]
    c = giwm.pin_wear(0.2, 0.794, EC, KD, 500e3, step_mm=5.0)
    return WearTest(s, np.interp(s, c.distance_mm, c.wear_depth_mm) + rng.normal(0, noise_mm, n), 0.2, 400.0)


def timed(fn, repeat=3):
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main():
    t = data(500, 0.0)   # noise-free: the only error left is the model sampling
    print("1. noise-free Si3N4 data (500 points): kD error vs GIWM sampling n_steps")
    print(f"{'n_steps':>8} {'time_s':>8} {'kd':>12} {'rel_err':>10}")
    for n in (50, 200, 1000, 2000, 8000, 32000):
        dt, f = timed(lambda: fit_kd(t, radius_mm=0.794, ec_mpa=EC, n_steps=n))
        print(f"{n:8d} {dt:8.3f} {f.kd:12.5e} {f.kd / KD - 1:10.2e}")
    print("\n2. run time vs data size and CI method (1 um noise)")
    print(f"{'points':>7} {'ci':>10} {'time_s':>8} {'kd':>12} {'ci_rel_halfwidth':>16}")
    for n in (100, 1000, 10000):
        t = data(n, 1e-3)
        for ci, kw in (("profile", {}), ("bootstrap", {"n_boot": 100})):
            dt, f = timed(lambda: fit_kd(t, radius_mm=0.794, ec_mpa=EC, ci=ci, **kw), repeat=1)
            lo, hi = f.kd_ci95
            print(f"{n:7d} {ci:>10} {dt:8.3f} {f.kd:12.5e} {(hi - lo) / 2 / f.kd:16.2e}")
    print("\n3. TE67 export (PPS+30PTFE 60 N, 3600 rows), flat pin")
    dt_r, test = timed(lambda: read_test(DATA / "PPS+30PTFE_60N_200RPM_30MINS_1.tsv"))
    dt_f, f = timed(lambda: fit_kd(test, flat_pin_area_mm2=28.27))
    dt_b, fb = timed(lambda: fit_kd(test, flat_pin_area_mm2=28.27, ci="bootstrap", n_boot=200), repeat=1)
    print(f"read {dt_r:.3f} s, fit+profile CI {dt_f:.4f} s, fit+bootstrap(200) {dt_b:.3f} s; "
          f"kD {f.kd:.3g} profile CI {f.kd_ci95[0]:.3g}..{f.kd_ci95[1]:.3g}, "
          f"bootstrap CI {fb.kd_ci95[0]:.3g}..{fb.kd_ci95[1]:.3g}")

    print("\n4. campaign fit, 3 tests (read + per-test fits + pooled kD + likelihood-ratio test)")
    import tempfile

    from lifepredict.calibration.campaign import CampaignTest, run_campaign
    from lifepredict.calibration.readers import write_csv_test

    with tempfile.TemporaryDirectory() as tmp:
        sphere = []
        for i, (load, v) in enumerate(((0.2, 100.0), (0.4, 400.0), (0.8, 1600.0))):
            rng = np.random.default_rng(i)
            s = np.linspace(0, 500e3, 101)[1:]
            c = giwm.pin_wear(load, 0.794, EC, KD * (v / 400.0) ** 0.5, 500e3, step_mm=250.0)
            f = Path(tmp) / f"t{i}.csv"
            write_csv_test(WearTest(s, np.interp(s, c.distance_mm, c.wear_depth_mm) + rng.normal(0, 1e-3, s.size),
                                    load, np.full(s.size, v)), f)
            sphere.append(CampaignTest(str(f), f"t{i}", pin_radius_mm=0.794, pin_material="si3n4",
                                       disc_material="si3n4"))
        flat = [CampaignTest(str(DATA / n), n, flat_area_mm2=28.27)
                for n in ("PPS+30PTFE_60N_200RPM_30MINS_1.tsv", "PPS+30PTFE_60N_200RPM_30MINS_2.tsv",
                          "PPS+30PTFE_100N_200RPM_30MINS_1.tsv")]
        print(f"{'campaign':>22} {'time_s (best of 3)':>19} {'pooled kD':>11} {'LR stat':>9} {'p':>9} {'law':>9}")
        for name, tests in (("Si3N4 sphere, 3 CSV", sphere), ("TE67 PPS+30PTFE, 3", flat)):
            dt, camp = timed(lambda: run_campaign(tests))
            st = camp.statistic
            print(f"{name:>22} {dt:19.3f} {camp.pooled_kd:11.4g} {st if st is not None else float('nan'):9.4g} "
                  f"{camp.p_value if camp.p_value is not None else float('nan'):9.3g} {camp.law:>9}")


if __name__ == "__main__":
    main()
