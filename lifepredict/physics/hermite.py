"""Piecewise cubic Hermite interpolation in plain numpy (values and slopes at the knots).

The GIWM inverts its closed-form state functions and integrates Sarkar's friction factor
with cubic Hermite interpolants whose slopes are known exactly. This is the arithmetic of
``scipy.interpolate.CubicHermiteSpline`` (its piecewise-polynomial coefficients, formula for
formula, and ``PPoly``'s evaluation: the interval by ``x[i] <= xq < x[i+1]``, the last one
closed, then ``c3 + c2 s + c1 s^2 + c0 s^3`` summed in that order with the powers built by
repeated multiplication), without importing scipy.interpolate.

Why a copy (benchmarks/bench_hand_copies.py, docs/performance.md "Hand copies of library
code"): ``import scipy.interpolate`` costs ~0.5 s of CPU on every GIWM command, more than the
whole 500 m ``giwm pin --json`` run takes without it. tests/test_hermite.py compares it with
scipy to the round-off bound of the evaluation (bit-identical in the development environment).
"""
from __future__ import annotations

import numpy as np

__all__ = ["hermite_eval"]


def hermite_eval(x, y, dydx, xq) -> np.ndarray:
    """Evaluate the cubic Hermite interpolant through (x, y) with slopes dydx at ``xq``.

    ``x`` strictly increasing; ``xq`` inside [x[0], x[-1]] (clip first: no extrapolation).
    """
    x, y, dydx = (np.asarray(v, dtype=float) for v in (x, y, dydx))
    xq = np.asarray(xq, dtype=float)
    # CubicHermiteSpline's coefficients (highest power first: c0 s^3 + c1 s^2 + c2 s + c3)
    dx = np.diff(x)
    slope = np.diff(y) / dx
    t = (dydx[:-1] + dydx[1:] - 2 * slope) / dx
    c0 = t / dx
    c1 = (slope - dydx[:-1]) / dx - t
    i = np.searchsorted(x, xq, side="right")
    i -= 1
    np.clip(i, 0, x.size - 2, out=i)
    s = xq - x[i]
    # PPoly's sum in its order: c3, + c2 z, + c1 z, + c0 z with z = s, s^2, s^3
    z = s.copy()
    res = y[:-1][i]
    res += dydx[:-1][i] * z
    z *= s
    res += c1[i] * z
    z *= s
    res += c0[i] * z
    return res
