"""``lifepredict plan`` closes the loop (issue 20 item 4): on a gear/campaign pair whose limiting
flank points lie outside the window, running the proposed tests (synthetically: the GIWM at the true
kD plus the rig's noise) and refitting the campaign with them makes ``report`` accept the design."""
import json
from pathlib import Path

import numpy as np
import pytest

from lifepredict.calibration.readers import WearTest, write_csv_test
from lifepredict.cli import main
from lifepredict.physics import giwm
from lifepredict.physics.hertz import sphere_on_flat

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "lifepredict" / "data"
SLOW = str(DATA / "planetary_si3n4_10000rpm.toml")     # limiting point at 151 mm/s: outside 200..800
CAL = str(DATA / "si3n4_calibration.json")
KD_TRUE = 13.5e-9     # the kD the shipped campaign's records were generated with
EC = 1.0 / (2 * (1 - 0.24**2) / 304000.0)


@pytest.fixture(scope="module")
def plan(tmp_path_factory):
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["plan", SLOW, "--calibration", CAL, "--json"]) == 0
    return json.loads(buf.getvalue())


def test_plan_lists_the_outside_points_and_targets_the_limiting_ones(plan):
    assert plan["n_outside"] == len(plan["outside"]) > 0
    lo, hi = json.loads(Path(CAL).read_text())["window"]["velocity_mm_s"]
    assert all(not (lo <= p["velocity_mm_s"] <= hi) or p["pressure_mpa"] > 0 for p in plan["outside"])
    sun = [t for t in plan["targets"] if t["gear"] == "sun"]
    assert sun and sun[0]["velocity_mm_s"] == pytest.approx(150.89, rel=1e-3)   # the refusal's figure
    assert plan["covered"] and len(plan["tests"]) >= 1
    for t in plan["tests"]:
        # its sweep by the window policy: the Hertz peak of its load is the top (eq. 3.2, by hand) ...
        assert t["swept_pressure_mpa"][1] == pytest.approx(
            sphere_on_flat(t["load_n"], t["pin_radius_mm"], EC).p_max_mpa, rel=1e-9)
        # ... the speed band x/ the calibration's tolerance (2)
        assert t["velocity_band_mm_s"] == pytest.approx([t["velocity_mm_s"] / 2, t["velocity_mm_s"] * 2])
    # fewest: one test per band x/ 2 (a speed ratio of 4) that the limiting states' speeds need. Counted
    # here by the greedy cover of the sorted speeds, optimal on a line: with the tooth friction in the
    # pairs' loads (theory §8.4.1) the planet-ring's limiting point slides at ~29 mm/s, the sun's at ~151
    v = sorted(t["velocity_mm_s"] for t in plan["targets"])
    bands, lo = 1, v[0]
    for x in v[1:]:
        if x > 4 * lo * (1 + 1e-12):
            bands, lo = bands + 1, x
    assert len(plan["tests"]) == bands
    # every stage's limiting point is a target (the planet-ring's too: it limits once the sun is fixed)
    assert {t["stage"] for t in plan["targets"]} == {"sun-planet", "planet-ring"}


def test_running_the_proposed_tests_and_refitting_makes_report_accept(plan, tmp_path, capsys):
    # before: refused, and the refusal names the command that plans the tests
    assert main(["report", SLOW, "--calibration", CAL, "--out", str(tmp_path / "before")]) == 2
    assert "lifepredict plan" in capsys.readouterr().err
    rng = np.random.default_rng(20)
    tests = []
    for i, t in enumerate(plan["tests"]):
        s = np.linspace(0.0, t["distance_mm"], 101)
        c = giwm.pin_wear(t["load_n"], t["pin_radius_mm"], EC, KD_TRUE, t["distance_mm"], step_mm=t["distance_mm"] / 2000)
        y = np.interp(s, c.distance_mm, c.wear_depth_mm) + rng.normal(0, 1e-3, s.size)   # +-1 um rig noise
        f = tmp_path / f"proposed_{i}.csv"
        write_csv_test(WearTest(s, y, t["load_n"], np.full(s.size, t["velocity_mm_s"])), f)
        tests.append(f'[[test]]\nfile = "{f}"\nload_n = {t["load_n"]!r}\npin_radius_mm = {t["pin_radius_mm"]!r}\n')
    shipped = (DATA / "si3n4_campaign.toml").read_text(encoding="utf-8")
    campaign = tmp_path / "campaign.toml"
    campaign.write_text(shipped.replace('file = "si3n4_test_', f'file = "{DATA}/si3n4_test_') + "\n"
                        + "\n".join(tests), encoding="utf-8")
    fit = tmp_path / "fit.json"
    assert main(["fit", str(campaign), "--out", str(fit)]) == 0
    capsys.readouterr()
    out = tmp_path / "after"
    assert main(["report", SLOW, "--calibration", str(fit), "--out", str(out), "--json"]) == 0, capsys.readouterr().err
    d = json.loads((out / "report.json").read_text(encoding="utf-8"))
    assert d["window"]["limiting_point_inside"] and not d["forced"] and not d["refused"]
    assert "EXTRAPOLATED" not in json.dumps(d)


def test_fewest_speed_bands_and_the_load_of_a_hertz_peak():
    from lifepredict.gears.plan import MARGIN, _load_for_peak, _velocity_groups

    # speeds 100, 150, 390, 1000 mm/s with bands x/ 2: the greedy cover from the slowest is optimal
    # on a line: 100 opens the band [95.2, 381] (v_test 190.5), which holds 150 but not 390; 390 opens
    # [371, 1486] (v_test 743), which holds 1000
    groups = _velocity_groups([{"velocity_mm_s": v} for v in (1000.0, 100.0, 150.0, 390.0)], 2.0)
    assert [[t["velocity_mm_s"] for t in g] for _, g in groups] == [[100.0, 150.0], [390.0, 1000.0]]
    assert groups[0][0] == pytest.approx(100.0 * 2 / (1 + MARGIN))
    # eq. 3.2 inverted and back: the load whose unworn Hertz peak is 381 MPa on the Si3N4 pin
    load = _load_for_peak(381.0, 0.794, EC)
    assert sphere_on_flat(load, 0.794, EC).p_max_mpa == pytest.approx(381.0, rel=1e-12)
