"""Sarkar's friction-modified wear (docs/theory.md, eqs. 2.36 and 3.16).

Under Coulomb friction mu the von Mises equivalent of the contact traction grows by
sqrt(1 + 3 mu^2), and so does the wear rate: kD_eff = kD sqrt(1 + 3 mu^2). This module holds
that factor (the only place it is computed) and the friction evolution mu(s) fitted by
Herz et al. (2004) to silicon nitride pin-on-disc tests.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lifepredict.errors import InputError, require_finite, require_positive
from lifepredict.physics.hermite import hermite_eval

__all__ = ["sarkar_factor", "SarkarFriction", "SARKAR_SI3N4"]


def sarkar_factor(friction):
    """Sarkar's wear factor sqrt(1 + 3 mu^2) (eq. 2.36); numpy in, numpy out."""
    mu = np.asarray(friction, dtype=float)
    return np.sqrt(1.0 + 3.0 * mu * mu)


@dataclass(frozen=True)
class SarkarFriction:
    """Friction evolution mu(s) = A exp(-s/c) + b with s in metres (eq. 3.16)."""

    a: float
    b: float
    c_m: float

    def __post_init__(self):
        a = require_finite("Sarkar A", self.a)
        b = require_finite("Sarkar b", self.b)
        require_positive("Sarkar c", self.c_m, "m")
        # mu is monotone between A + b (s = 0) and b (s -> inf); both ends must be >= 0.
        if b < 0 or a + b < 0:
            raise InputError(f"Sarkar friction must stay >= 0: need b >= 0 and A + b >= 0, got A={a:g}, b={b:g}")

    def mu(self, distance_mm) -> np.ndarray:
        s_m = np.asarray(distance_mm, dtype=float) * 1e-3
        return self.a * np.exp(-s_m / self.c_m) + self.b

    def factor(self, distance_mm) -> np.ndarray:
        """Sarkar's wear factor along the sliding distance (eq. 2.36)."""
        return sarkar_factor(self.mu(distance_mm))

    def effective_distance(self, distance_mm) -> np.ndarray:
        """sigma(s) = int_0^s sqrt(1 + 3 mu(s')^2) ds' [mm], for s >= 0.

        Trapezoid sums on a uniform grid with spacing c/2000 up to 40 c (global error
        ~ h^2/12 |f'| c ~ 1e-8 relative), then a cubic Hermite interpolant whose slopes are the
        exact integrand f (local error ~ h^4 |f'''|/384, negligible). Beyond 40 c, mu = b to
        exp(-40) ~ 4e-18, so sigma is linear there.
        """
        s = np.asarray(distance_mm, dtype=float)
        c_mm = self.c_m * 1e3
        top = min(float(np.max(s, initial=0.0)), 40.0 * c_mm)
        if top <= 0.0:
            return np.zeros_like(s)
        n = max(int(math.ceil(top / (c_mm / 2000.0))), 1) + 1
        grid = np.linspace(0.0, top, n)
        f = self.factor(grid)
        sig = np.concatenate(([0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(grid))))
        out = hermite_eval(grid, sig, f, np.clip(s, 0.0, top))
        beyond = s > top
        if np.any(beyond):
            out[beyond] = sig[-1] + float(sarkar_factor(self.b)) * (s[beyond] - top)
        return out


#: Table 3.1 (Herz et al. 2004, silicon nitride), keyed by the normal load in N.
SARKAR_SI3N4: dict[float, SarkarFriction] = {
    0.2: SarkarFriction(0.226, 0.496, 32.877),
    0.4: SarkarFriction(0.244, 0.396, 607.837),
    0.8: SarkarFriction(0.284, 0.404, 81.704),
}
