"""Piecewise cubic Hermite interpolation in plain numpy (values and slopes at the knots).

The GIWM inverts its closed-form state functions and integrates Sarkar's friction factor
with cubic Hermite interpolants whose slopes are known exactly. The same arithmetic as
``scipy.interpolate.CubicHermiteSpline`` (tests compare them), without importing
scipy.interpolate, which costs ~0.5 s of start-up on every GIWM command.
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
    i = np.clip(np.searchsorted(x, xq, side="right") - 1, 0, x.size - 2)
    h = x[i + 1] - x[i]
    t = (xq - x[i]) / h
    t2, t3 = t * t, t * t * t
    h00, h10 = 2 * t3 - 3 * t2 + 1, t3 - 2 * t2 + t
    h01, h11 = -2 * t3 + 3 * t2, t3 - t2
    return h00 * y[i] + h10 * h * dydx[i] + h01 * y[i + 1] + h11 * h * dydx[i + 1]
