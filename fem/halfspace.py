"""Elastic half-space point-load displacements used as far-field boundary values.

Prescribing these on the truncated outer boundary of a body makes the finite
block behave like the half-space that Hertz theory assumes, so the computed
approach is the approach of distant points (eq. 3.2) and not that of a
clamped block (a ~a/L error). Formulas: Johnson, Contact Mechanics (1985),
eq. 3.19 (Cerruti, tangential force) and 3.22 (Boussinesq, normal force); depth
z points into the body, ``rho = sqrt(x^2+y^2+z^2)``, G the shear modulus.
"""
from __future__ import annotations

import numpy as np

from lifepredict.physics.materials import Material


def _g(material: Material) -> float:
    return material.e_mpa / (2.0 * (1.0 + material.nu))


def boussinesq(x, y, depth, force_n: float, material: Material) -> np.ndarray:
    """Displacement (u_x, u_y, u_depth) [mm] from a normal force [N] pressing into the half-space at the origin."""
    nu = material.nu
    rho = np.sqrt(x * x + y * y + depth * depth)
    c = force_n / (4.0 * np.pi * _g(material))
    lateral = c * (depth / rho**3 - (1.0 - 2.0 * nu) / (rho * (rho + depth)))
    uz = c * (depth * depth / rho**3 + 2.0 * (1.0 - nu) / rho)
    return np.array([lateral * x, lateral * y, uz])


def cerruti(x, y, depth, force_n: float, material: Material) -> np.ndarray:
    """Displacement (u_x, u_y, u_depth) [mm] from a tangential force [N] along +x at the origin."""
    nu = material.nu
    rho = np.sqrt(x * x + y * y + depth * depth)
    c = force_n / (4.0 * np.pi * _g(material))
    rz = rho + depth
    ux = c * (1.0 / rho + x * x / rho**3 + (1.0 - 2.0 * nu) * (1.0 / rz - x * x / (rho * rz * rz)))
    uy = c * (x * y / rho**3 - (1.0 - 2.0 * nu) * x * y / (rho * rz * rz))
    uz = c * (x * depth / rho**3 + (1.0 - 2.0 * nu) * x / (rho * rz))
    return np.array([ux, uy, uz])
