"""Property-based tests of the library entry points (hypothesis).

Any finite input either returns finite, physically ordered results or raises our
``InputError`` (never ZeroDivisionError, OverflowError, LinAlgError, a NaN or an infinity).
The inputs span the whole float range on a log scale (1e-300 .. 1e300, both signs, zero),
because the hostile values are the extreme ones; the physical orderings checked are the ones
the models guarantee: Hertz p_max = 1.5 p_mean and delta = a^2/R (eq. 3.2); wear depth and
contact radius non-decreasing and mean pressure non-increasing along the sliding distance
(theory §3.1-3.2: the worn pin flattens); Pi_s > 0 and the decision FE iff Pi_s >= threshold
(theory §4); the fitted kD of noise-free flat-pin data equals the true one and lies in its
CI; the window contains its own corners and nothing beyond its relative edge tolerance.
Each entry point gets >= 2000 examples in total; inputs are cheap (short curves).
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from lifepredict.calibration.fit import fit_kd
from lifepredict.calibration.readers import WearTest
from lifepredict.calibration.window import OperatingWindow
from lifepredict.errors import InputError
from lifepredict.physics import criterion, giwm, hertz

SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
                derandomize=True, database=None)


@st.composite
def anyfloat(draw):
    """A finite float: log-uniform magnitude 1e-300..1e300 with a sign, or zero, or a plain float."""
    kind = draw(st.integers(0, 9))
    if kind == 0:
        return 0.0
    if kind == 1:
        return draw(st.floats(allow_nan=False, allow_infinity=False))
    mag = 10.0 ** draw(st.floats(-300, 300))
    return -mag if kind == 2 else mag


@st.composite
def physical(draw, lo, hi):
    """Mostly a plausible positive value (log-uniform in [lo, hi]), sometimes any float."""
    if draw(st.integers(0, 3)) == 0:
        return draw(anyfloat())
    return 10.0 ** draw(st.floats(math.log10(lo), math.log10(hi)))


def _finite(*arrays) -> bool:
    return all(np.all(np.isfinite(np.asarray(a, dtype=float))) for a in arrays)


def _run(fn, *args, **kw):
    """fn(...) or None when it raised InputError; anything else propagates (and fails the test)."""
    # a numpy overflow / invalid operation inside is a failure, not a warning; gradual underflow
    # to zero is what floats do with tiny terms and harmless
    with np.errstate(over="raise", invalid="raise", divide="raise", under="ignore"):
        try:
            return fn(*args, **kw)
        except InputError:
            return None


# ------------------------------------------------------------------ Hertz
@settings(max_examples=2000, **SETTINGS)
@given(f=anyfloat(), r=anyfloat(), e=anyfloat())
def test_hertz_sphere_any_input(f, r, e):
    h = _run(hertz.sphere_on_flat, f, r, e)
    if h is None:
        return
    assert _finite(h.a_mm, h.p_mean_mpa, h.p_max_mpa, h.approach_mm)
    assert h.a_mm > 0 and h.p_mean_mpa > 0
    assert h.p_max_mpa == pytest.approx(1.5 * h.p_mean_mpa, rel=1e-12)
    assert h.approach_mm == pytest.approx(h.a_mm ** 2 / r, rel=1e-9)


@settings(max_examples=2000, **SETTINGS)
@given(q=anyfloat(), r=anyfloat(), e=anyfloat())
def test_hertz_line_any_input(q, r, e):
    h = _run(hertz.line_contact, q, r, e)
    if h is None:
        return
    assert _finite(h.b_mm, h.p_max_mpa, h.p_mean_mpa) and h.b_mm > 0
    # Johnson eq. 4.45: p_max = 2 q / (pi b) = (4/pi) p_mean
    assert h.p_max_mpa == pytest.approx(4.0 / math.pi * h.p_mean_mpa, rel=1e-12)


# ------------------------------------------------------------------ GIWM
@settings(max_examples=2000, **SETTINGS)
@given(f=physical(1e-3, 10), r=physical(0.05, 5), e=physical(1e3, 1e6), kd=physical(1e-12, 1e-5),
       s=physical(1, 1e5), n=st.integers(1, 40))
def test_pin_wear_any_input(f, r, e, kd, s, n):
    c = _run(giwm.pin_wear, f, r, e, kd, s, step_mm=abs(s) / n if s else 1.0)
    if c is None:
        return
    d, hw, a, p = c.distance_mm, c.wear_depth_mm, c.contact_radius_mm, c.mean_pressure_mpa
    assert _finite(d, hw, a, p, c.elastic_displacement_mm)
    assert np.all(np.diff(d) > 0) and d[-1] == pytest.approx(s, rel=1e-9)
    # hw = h - he: rounding of the total approach (~eps he) is the resolution of the wear depth
    tol = 1e-12 * (hw.max() + np.abs(c.elastic_displacement_mm).max())
    assert np.all(np.diff(hw) >= -tol) and np.all(hw >= -tol)
    assert np.all(np.diff(a) >= -1e-12 * a.max()) and np.all(np.diff(p) <= 1e-12 * p.max())
    assert np.all(a <= r * (1 + 1e-12))          # the contact cannot outgrow the pin


@settings(max_examples=2000, **SETTINGS)
@given(f=physical(1e-3, 10), r=physical(0.05, 5), e=physical(1e3, 1e6), kd=physical(1e-12, 1e-5),
       revs=st.one_of(st.integers(1, 60).map(float), anyfloat()), rt=physical(0.5, 20))
def test_disc_wear_any_input(f, r, e, kd, revs, rt):
    c = _run(giwm.disc_wear, f, r, e, kd, revolutions=revs, track_radius_mm=rt)
    if c is None:
        return
    d, hw = c.distance_mm, c.wear_depth_mm
    assert _finite(d, hw, c.contact_radius_mm, c.mean_pressure_mpa)
    assert np.all(np.diff(d) > 0) and np.all(np.diff(hw) >= -1e-12 * max(hw.max(), 1e-300))
    # from the first revolution on, the worn track only widens: the pressure cannot rise. (The
    # point at s = 0 is the unworn Hertz state, whose mean pressure can lie BELOW the first
    # revolution's value: the flowchart's track half length aH < Hertz a; a finding, not asserted.)
    p = c.mean_pressure_mpa[1:]
    assert np.all(np.diff(p) <= 1e-12 * max(p.max(), 1e-300))


# ------------------------------------------------------------------ criterion
@settings(max_examples=2000, **SETTINGS)
@given(f=anyfloat(), r=anyfloat(), e=anyfloat(), kd=anyfloat(), s=anyfloat())
def test_pi_s_pi_e_any_input(f, r, e, kd, s):
    ps = _run(criterion.pi_s, f, r, e, kd, s)
    if ps is not None:
        assert math.isfinite(ps) and ps > 0
        # eq. 3.15b: Pi_s = sqrt(FN / (Ec^2 RP kD s)), evaluated in logs (no overflow in the check)
        ref = 0.5 * (math.log(f) - 2 * math.log(e) - math.log(r) - math.log(kd) - math.log(s))
        assert math.log(ps) == pytest.approx(ref, abs=1e-9 * max(1.0, abs(ref)))
    pe = _run(criterion.pi_e, f, r, e, kd, s)
    if pe is not None:
        assert math.isfinite(pe) and pe >= 0


@settings(max_examples=2000, **SETTINGS)
@given(f=physical(1e-3, 10), r=physical(0.05, 5), e=physical(1e3, 1e6), kd=physical(1e-12, 1e-5),
       s=physical(1e-2, 1e6), th=physical(1e-4, 10))
def test_decide_any_input(f, r, e, kd, s, th):
    d = _run(criterion.decide, f, r, e, kd, s, threshold=th)
    if d is None:
        return
    assert d.method in ("giwm", "fe") and math.isfinite(d.pi_s)
    assert (d.method == "fe") == (d.pi_s >= d.threshold)
    assert d.reasons and all(isinstance(x, str) for x in d.reasons)


# ------------------------------------------------------------------ fit
@settings(max_examples=2000, **SETTINGS)
@given(kd=physical(1e-12, 1e-4), f=physical(1e-2, 1e3), area=physical(1e-2, 1e3), smax=physical(1, 1e7),
       n=st.integers(3, 12), scale=st.one_of(st.just(1.0), anyfloat()))
def test_fit_kd_flat_pin_any_input(kd, f, area, smax, n, scale):
    """Noise-free flat-pin data h = kD F s / A (closed form): the fit returns kD itself, inside its
    CI, or refuses the data with InputError; ``scale`` multiplies the wear column (garbage data)."""
    s = np.linspace(0.0, smax, n)
    with np.errstate(all="ignore"):
        w = kd * f * s / area * scale
    assume(np.all(np.isfinite(w)))
    test = WearTest(s, w, f, 100.0)
    fit = _run(fit_kd, test, flat_pin_area_mm2=area)
    if fit is None:
        return
    cal = fit.calibration
    lo, hi = cal.kd_ci95
    assert _finite(cal.kd, lo, hi) and 0 < lo <= cal.kd <= hi
    if scale == 1.0:
        assert cal.kd == pytest.approx(kd, rel=1e-6)   # exact data: least squares is exact to rounding


# ------------------------------------------------------------------ window
@settings(max_examples=2000, **SETTINGS)
@given(plo=anyfloat(), pw=physical(1, 1e4), vlo=anyfloat(), vw=physical(1, 1e4), p=anyfloat(), v=anyfloat())
def test_window_contains_any_input(plo, pw, vlo, vw, p, v):
    w = _run(OperatingWindow, (plo, plo * pw if plo > 0 else plo), (vlo, vlo * vw if vlo > 0 else vlo))
    if w is None:
        return
    (a, b), (c, d) = w.pressure_mpa, w.velocity_mm_s
    inside = _run(w.contains, [p, a, b, a, b], [v, c, d, d, c])
    assert inside.dtype == bool and inside.shape == (5,)
    assert inside[1:].all()                            # its own corners are inside
    if a <= p <= b and c <= v <= d:
        assert inside[0]
    if p < a * (1 - 1e-5) or p > b * (1 + 1e-5) or v < c * (1 - 1e-5) or v > d * (1 + 1e-5):
        assert not inside[0]                           # beyond any stated edge tolerance: outside
