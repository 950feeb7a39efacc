"""The one window policy (calibration.window.swept_window): each test's pressure sweeps from its
unworn Hertz peak down to its worn mean pressure at the end, at its recorded speeds widened by the
stated velocity tolerance, united over the tests; edges come from the data, never a zero-width
velocity window, and no second widening rule anywhere."""
import json
import math

import numpy as np
import pytest

from lifepredict.calibration.campaign import fit_campaign
from lifepredict.calibration.fit import fit_kd
from lifepredict.calibration.readers import WearTest, read_test
from lifepredict.calibration.window import (DEFAULT_VELOCITY_TOLERANCE, OperatingWindow, SweptStates,
                                            WearCalibration, swept_window, tolerance_band)
from lifepredict.cli import main
from lifepredict.errors import InputError
from lifepredict.physics import giwm
from datapaths import TE67_DIR

EC = 1.0 / (2 * (1 - 0.24**2) / 304000.0)   # eq. 3.1, Si3N4 on Si3N4
R = 0.794
KD = 13.5e-9


def _sphere_test(load, v, seed, kd=KD, n=100):
    rng = np.random.default_rng(seed)
    s = np.linspace(0, 500e3, n + 1)[1:]
    c = giwm.pin_wear(load, R, EC, kd, 500e3, step_mm=250.0)
    y = np.interp(s, c.distance_mm, c.wear_depth_mm) + rng.normal(0, 1e-3, s.size)
    return WearTest(s, y, load, np.full(s.size, v), source=f"{load * 1e3:g} mN @ {v:g}")


def _hand_worn_mean_pressure(load, hw):
    """FN/(pi a^2) of the worn pin at wear depth hw: eqs. 3.3 and 3.6b solved by fixed point."""
    a = math.sqrt(2 * R * hw)
    for _ in range(60):
        h = hw + load / (2 * EC * a)
        a = math.sqrt(2 * R * h - h * h)
    return load / (math.pi * a * a)


def _hertz_pmax(load):
    a0 = (3 * load * R / (4 * EC)) ** (1 / 3)    # eq. 3.2
    return 1.5 * load / (math.pi * a0**2)


@pytest.fixture(scope="module")
def three_loads():
    return [fit_kd(_sphere_test(F, 400.0, i), radius_mm=R, ec_mpa=EC) for i, F in enumerate((0.2, 0.4, 0.8))]


def test_each_test_sweeps_from_its_hertz_peak_down_to_its_worn_mean_pressure(three_loads):
    for f in three_loads:
        lo, hi = f.calibration.extra["swept"]["pressure_mpa"]
        assert hi == pytest.approx(_hertz_pmax(f.load_n), rel=1e-9)           # closed form, round-off only
        # the GIWM's final mean pressure against the hand fixed point at the fitted final wear: the
        # GIWM curve is sampled on 2000 steps and interpolated (kD error < 1e-7, bench_calibrate), 1e-3
        assert lo == pytest.approx(_hand_worn_mean_pressure(f.load_n, f.fitted_mm[-1]), rel=1e-3)
        assert lo < hi / 100                                                # the decay spans decades


def test_union_of_tests_at_one_speed_is_one_rectangle(three_loads):
    camp = fit_campaign(three_loads, ["200", "400", "800"])
    w = camp.calibration.window
    assert not w.boxes                                    # overlapping pressure sweeps at one speed merge
    sweeps = [f.calibration.extra["swept"]["pressure_mpa"] for f in three_loads]
    assert w.pressure_mpa == (min(s[0] for s in sweeps), max(s[1] for s in sweeps))
    assert w.pressure_mpa[1] == pytest.approx(_hertz_pmax(0.8), rel=1e-9)
    assert w.velocity_mm_s == tolerance_band(400.0, 400.0, DEFAULT_VELOCITY_TOLERANCE) == (200.0, 800.0)


def test_union_over_speeds_keeps_the_gap_between_tests():
    # two tests that did not sweep the same states: 10..100 MPa at 100 mm/s, 50..500 MPa at 1000 mm/s
    w = swept_window([SweptStates("slow", (10.0, 100.0), (100.0, 100.0)),
                      SweptStates("fast", (50.0, 500.0), (1000.0, 1000.0))], velocity_tolerance=2.0)
    assert w.pressure_mpa == (10.0, 500.0) and w.velocity_mm_s == (50.0, 2000.0)
    assert w.boxes == (((10.0, 100.0), (50.0, 200.0)), ((50.0, 500.0), (500.0, 2000.0)))
    inside = w.contains([20.0, 400.0, 20.0, 400.0, 80.0], [150.0, 900.0, 900.0, 150.0, 300.0])
    assert inside.tolist() == [True, True, False, False, False]     # within the bounding box, not swept
    msg = w.violations([400.0], [150.0])
    assert len(msg) == 1 and "between the tested states" in msg[0]
    with pytest.raises(Exception, match="between the tested states"):
        w.check([400.0], [150.0])
    # the boxes travel in the JSON and come back
    back = OperatingWindow.from_dict(json.loads(json.dumps(w.to_dict())))
    assert back == w


def test_velocity_edges_come_from_the_recorded_speeds():
    t = read_test(TE67_DIR / "PPS_60N_1.tsv")
    f = fit_kd(t, flat_pin_area_mm2=28.27, velocity_tolerance=1.5)
    vlo, vhi = t.velocity_range_mm_s()        # 1st..99th percentile of the moving points
    assert vhi > vlo                           # a real record scatters: width from the data
    assert f.calibration.extra["swept"]["velocity_mm_s"] == [vlo, vhi]
    assert f.calibration.window.velocity_mm_s == pytest.approx((vlo / 1.5, vhi * 1.5), rel=1e-15)
    assert f.calibration.extra["velocity_tolerance"] == 1.5


def test_zero_width_velocity_window_is_refused():
    t = _sphere_test(0.2, 400.0, 1, n=20)
    with pytest.raises(InputError, match="zero width") as exc:
        fit_kd(t, radius_mm=R, ec_mpa=EC, velocity_tolerance=1.0)
    assert exc.value.param == "velocity_tolerance"
    with pytest.raises(InputError, match=">= 1"):
        tolerance_band(400.0, 400.0, 0.5)


def test_cli_velocity_tolerance_flag_is_recorded_and_a_zero_width_refused(tmp_path, capsys):
    from lifepredict.calibration.readers import write_csv_test

    p = tmp_path / "t.csv"
    write_csv_test(_sphere_test(0.2, 400.0, 2, n=30), p)
    base = ["fit", str(p), "--radius", str(R), "--pin-material", "si3n4", "--disc-material", "si3n4"]
    assert main(base + ["--velocity-tolerance", "3", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["velocity_tolerance"] == 3.0 and d["window"]["velocity_mm_s"] == pytest.approx([400 / 3, 1200.0])
    assert "union" in d["window_rule"]
    assert main(base + ["--velocity-tolerance", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--velocity-tolerance" in err[0] and "zero width" in err[0]


def test_the_shipped_calibration_follows_the_same_rule():
    d = json.load(open("lifepredict/data/si3n4_calibration.json"))
    cal = WearCalibration.from_dict(d)
    # the Si3N4 tests ran at 400 mm/s only (theory §3.4): the window is the rule's band, nothing else
    assert cal.window.velocity_mm_s == tolerance_band(400.0, 400.0, DEFAULT_VELOCITY_TOLERANCE)
