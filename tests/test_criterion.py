"""Pi_s / Pi_e criterion (theory §4) against the dissertation's points A and B and closed-form limits."""
import math

import pytest

from lifepredict.physics import criterion

from lifepredict.physics import giwm
from lifepredict.errors import InputError
from lifepredict.physics.materials import effective_modulus_mpa, get_material

SI = get_material("si3n4")
EC_SI = effective_modulus_mpa(SI, SI)
EC_A = effective_modulus_mpa(get_material("ptfe"), get_material("steel"))


def test_pi_s_point_b():
    # theory §4: Pi_s = 0.009148 at B (FN 0.2 N, RP 0.794 mm, kD 13.5e-9, s 8.6 mm). We get
    # 0.009132 (-0.17 %) with Ec = 161.29 GPa from eq. 3.1; the dissertation's value follows
    # exactly with Ec rounded to 161 GPa, so +-0.5 % covers that rounding (0.18 %) with margin.
    assert criterion.pi_s(0.2, 0.794, EC_SI, 13.5e-9, 8.6) == pytest.approx(0.009148, rel=0.005)
    assert criterion.pi_s(0.2, 0.794, 161e3, 13.5e-9, 8.6) == pytest.approx(0.009148, rel=2e-4)


def test_pi_e_point_b_against_converged_euler_and_dissertation():
    pe = criterion.pi_e(0.2, 0.794, EC_SI, 13.5e-9, 8.6)
    # Independent reference: the dissertation's explicit loop at ds = 1 um (converged: ds = 2 um
    # differs by 2e-5 relative) gives the same GIWM state.
    ref = giwm.pin_wear_euler(0.2, 0.794, EC_SI, 13.5e-9, 8.6, 1e-3).final()
    pe_ref = ref["elastic_displacement_mm"] / math.sqrt(ref["wear_depth_mm"] * 0.794)
    assert pe == pytest.approx(pe_ref, rel=1e-3)
    # The dissertation quotes Pi_e = 0.00846 at B, read from the GIWM series of Fig. 3.6 (log-log
    # over five decades). Our GIWM gives 0.00720 (-15 %). Pi_e at 8.6 mm depends on the early,
    # elastic-dominated history (the explicit loop gives 0.00686 at ds = 1 mm and 0.00460 at
    # ds = 8.6 mm), and no reading of the flow chart we tried (lagged or fixed he, mean/max
    # pressure, any ds) reproduces 0.00846 (docs/giwm.md). Tolerance 20 %: B must land in the
    # dissertation's place on Fig. 3.6 (well below point A's 0.3), not on its third digit.
    assert pe == pytest.approx(0.00846, rel=0.20)
    # Pi_e ~ sqrt(pi)/2 Pi_s (eq. 3.15b as digested) is an approximation: within 15 % at B.
    ps = criterion.pi_s(0.2, 0.794, EC_SI, 13.5e-9, 8.6)
    assert pe / ps == pytest.approx(math.sqrt(math.pi) / 2, rel=0.15)


def test_pi_e_wear_dominated_limit():
    # For he << hw, a^2 ~ 2 RP hw and hw from K&W (eq. 3.14) give exactly
    # Pi_e = FN/(2 Ec sqrt(2 RP hw) sqrt(hw RP)) = sqrt(pi/8) Pi_s. At 500 m of the Si3N4 case
    # he/hw ~ 1e-4 and hw/2RP ~ 1.5 %, so 2 % tolerance.
    pe = criterion.pi_e(0.2, 0.794, EC_SI, 13.5e-9, 500e3)
    ps = criterion.pi_s(0.2, 0.794, EC_SI, 13.5e-9, 500e3)
    assert pe / ps == pytest.approx(math.sqrt(math.pi / 8), rel=0.02)


def test_point_a_pi_values_and_fe_decision():
    # Point A (theory §4): PTFE pin on steel, 200 mN, s = 0.55 mm: Pi_s = 0.349, Pi_e ~ 0.3 (one digit).
    d = criterion.decide(0.2, 0.794, EC_A, 92e-8, 0.55)
    assert d.pi_s == pytest.approx(0.349, rel=0.01)
    assert d.pi_e == pytest.approx(0.3, abs=0.05)
    assert d.method == "fe"
    assert "FE" in d.reasons[0] and "0.3486" in d.reasons[0]


def test_point_b_decides_giwm_with_reasons():
    d = criterion.decide(0.2, 0.794, EC_SI, 13.5e-9, 8.6)
    assert d.method == "giwm" and d.threshold == criterion.DEFAULT_PI_S_THRESHOLD
    assert "GIWM sufficient" in d.reasons[0] and "0.009132" in d.reasons[0]
    assert any("Pi_e" in r for r in d.reasons)
    # the distance from which Pi_s < threshold: Pi_s(s*) == threshold
    assert criterion.pi_s(0.2, 0.794, EC_SI, 13.5e-9, d.giwm_valid_from_mm) == pytest.approx(d.threshold, rel=1e-12)


def test_default_threshold_is_bracketed_by_a_and_b():
    b, a = 0.009148, 0.349
    assert b < criterion.DEFAULT_PI_S_THRESHOLD < a


def _half_crossing(rows):
    """Pi_s where the surviving asymmetry fraction first falls below 1/2 (log-interpolated)."""
    rows = sorted(rows, key=lambda r: -r[0])
    for (p0, f0), (p1, f1) in zip(rows, rows[1:]):
        if f0 >= 0.5 > f1:
            t = (f0 - 0.5) / (f0 - f1)
            return math.exp(math.log(p0) + t * (math.log(p1) - math.log(p0)))
    return math.nan


def test_default_threshold_is_the_fe_calibration():
    # The evidence (benchmarks/calibrate_threshold.py -> lifepredict/data/pi_threshold_calibration.csv):
    # 3D frictional FE wear runs; the default is the lowest Pi_s at which a family's worn-pin
    # asymmetry falls to half its elastic value, rounded down to 2 significant digits.
    import csv
    from pathlib import Path

    path = Path(criterion.__file__).parents[1] / "data" / "pi_threshold_calibration.csv"
    families = {}
    with path.open(encoding="utf-8") as fh:
        for r in csv.DictReader(fh):
            if float(r["friction"]) > 0 and r["surviving_fraction"] not in ("", "nan"):
                families.setdefault(r["label"], []).append((float(r["pi_s"]), float(r["surviving_fraction"])))
    crossings = [c for rows in families.values() if len(rows) >= 3 and math.isfinite(c := _half_crossing(rows))]
    assert len(crossings) >= 3
    lowest = min(crossings)
    assert criterion.DEFAULT_PI_S_THRESHOLD <= lowest < 1.1 * criterion.DEFAULT_PI_S_THRESHOLD


def test_threshold_is_a_parameter():
    assert criterion.decide(0.2, 0.794, EC_SI, 13.5e-9, 8.6, threshold=0.005).method == "fe"
    assert criterion.decide(0.2, 0.794, EC_A, 92e-8, 0.55, threshold=0.5).method == "giwm"


@pytest.mark.parametrize("args", [(0, 0.794, EC_SI, 1e-8, 1.0), (0.2, -1, EC_SI, 1e-8, 1.0),
                                  (0.2, 0.794, float("nan"), 1e-8, 1.0), (0.2, 0.794, EC_SI, 0.0, 1.0),
                                  (0.2, 0.794, EC_SI, 1e-8, 0.0)])
def test_criterion_rejects_bad_input(args):
    for fn in (criterion.pi_s, criterion.pi_e, criterion.decide):
        with pytest.raises(InputError):
            fn(*args)
    with pytest.raises(InputError):
        criterion.decide(0.2, 0.794, EC_SI, 1e-8, 1.0, threshold=-0.1)
