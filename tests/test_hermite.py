"""physics.hermite and giwm.bracketed_root against scipy (independent implementations of the
same formulas): equal to round-off; a cubic is reproduced exactly."""
import numpy as np
import pytest
from scipy.interpolate import CubicHermiteSpline

from lifepredict.physics.hermite import hermite_eval


def test_equals_scipy_on_random_knots():
    """hermite_eval is CubicHermiteSpline's arithmetic (same coefficients, same interval rule, same
    summation order), so the two differ only where a compiler fuses or reorders scipy's C loop:
    at most one rounding per coefficient formula and per multiply-add, i.e. a few units of
    round-off u of the largest term. Bound: 16 u (|c3| + |c2 s| + |c1 s^2| + |c0 s^3|) per point,
    the terms taken from scipy's own coefficients (measured in this environment: bit-identical)."""
    rng = np.random.default_rng(3)
    for n in (2, 3, 60, 2049):
        x = np.cumsum(rng.uniform(0.01, 1.0, n))
        y, dydx = rng.normal(size=n), rng.normal(size=n) * rng.choice([1e-3, 1.0, 1e3], size=n)
        xq = np.concatenate([rng.uniform(x[0], x[-1], 5000), x])  # knots included (right-closed end)
        spline = CubicHermiteSpline(x, y, dydx)
        ref = spline(xq)
        i = np.clip(np.searchsorted(x, xq, side="right") - 1, 0, n - 2)
        s = xq - x[i]
        terms = sum(np.abs(spline.c[k, i]) * np.abs(s) ** (3 - k) for k in range(4))
        got = hermite_eval(x, y, dydx, xq)
        assert np.all(np.abs(got - ref) <= 16 * np.finfo(float).eps * terms)
        np.testing.assert_array_equal(hermite_eval(x, y, dydx, xq[::-1]), got[::-1])  # order-free


def test_cubic_reproduced_exactly():
    # A cubic is its own Hermite interpolant on any knots (values and slopes exact).
    x = np.array([0.0, 0.3, 1.1, 2.0])
    f = lambda t: 2 * t**3 - t**2 + 0.5 * t - 4  # noqa: E731
    df = lambda t: 6 * t**2 - 2 * t + 0.5  # noqa: E731
    xq = np.linspace(0, 2, 101)
    assert np.allclose(hermite_eval(x, f(x), df(x), xq), f(xq), rtol=0, atol=1e-12)


def test_bracketed_root_agrees_with_brentq():
    # Independent reference: scipy's Brent solver on the same brackets, same tolerance.
    import math

    from scipy.optimize import brentq

    from lifepredict.physics.giwm import bracketed_root

    cases = [(lambda a: a**3 - 2.0, 0.0, 3.0), (lambda a: math.tan(a) - a - 1.0, 0.1, 1.5),
             (lambda a: math.exp(a) - 1e6, 0.0, 50.0), (lambda a: (a - 1e-6) * 1e12, 0.0, 1.0),
             (lambda a: math.sqrt(a) - 1e-4, 0.0, 1.0)]
    for f, lo, hi in cases:
        got = bracketed_root(f, lo, hi, f(lo), f(hi), xtol=1e-15 * hi)
        ref = brentq(f, lo, hi, xtol=1e-15 * hi, rtol=4 * np.finfo(float).eps)
        assert got == pytest.approx(ref, rel=1e-12, abs=1e-15 * hi)
