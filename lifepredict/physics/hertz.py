"""Hertz contact closed forms (theory §2). Units: N, mm, MPa.

``sphere_on_flat``: eq. 3.2 (point contact). ``line_contact``: plane-strain
cylinder on flat per unit length (textbook half width b = sqrt(4 P' R / (pi Ec)),
Johnson 1985, eq. 4.45). These are the references every FE test compares against.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from lifepredict.errors import require_positive


def _semi_elliptic_mpa(p_max_mpa: float, coord_mm, half_width_mm: float):
    """The Hertz pressure of both contacts, the one copy: p_max*sqrt(1-(x/a)^2) inside, 0 outside
    (``coord_mm``: r of the circle or x of the line; ``half_width_mm``: a or b)."""
    import numpy as np

    x = np.asarray(coord_mm, dtype=float)
    return p_max_mpa * np.sqrt(np.clip(1.0 - (x / half_width_mm) ** 2, 0.0, None))


def _checked_contact(load_name: str, load, load_unit: str, radius_mm, ec_mpa) -> tuple[float, float, float]:
    """(load, radius, Ec) of a Hertz entry point: each > 0, then inside the shared validity ranges
    (``schema.check_contact_inputs``: no overflow in the closed forms)."""
    f = require_positive(load_name, load, load_unit)
    r = require_positive("radius", radius_mm, "mm")
    ec = require_positive("effective modulus", ec_mpa, "MPa")
    from lifepredict.schema import check_contact_inputs

    check_contact_inputs(f, r, ec)
    return f, r, ec


@dataclass(frozen=True)
class HertzSphere:
    """Circular Hertz contact: radius ``a_mm``, mean/max pressure [MPa], approach ``approach_mm``."""

    load_n: float
    radius_mm: float
    ec_mpa: float
    a_mm: float
    p_mean_mpa: float
    p_max_mpa: float
    approach_mm: float

    def pressure_mpa(self, r_mm):
        """p(r) = p_max*sqrt(1-(r/a)^2) inside the contact, 0 outside."""
        return _semi_elliptic_mpa(self.p_max_mpa, r_mm, self.a_mm)


def sphere_on_flat(load_n: float, radius_mm: float, ec_mpa: float) -> HertzSphere:
    """eq. 3.2: a0 = (3 F R / (4 Ec))^(1/3), p_mean = F/(pi a^2), p_max = 1.5 p_mean, delta = a^2/R."""
    f, r, ec = _checked_contact("load", load_n, "N", radius_mm, ec_mpa)
    a = (3.0 * f * r / (4.0 * ec)) ** (1.0 / 3.0)
    p_mean = f / (math.pi * a * a)
    return HertzSphere(f, r, ec, a, p_mean, 1.5 * p_mean, a * a / r)


@dataclass(frozen=True)
class HertzLine:
    """Plane-strain line contact per unit length: half width ``b_mm``, max/mean pressure [MPa]."""

    load_per_length_n_per_mm: float
    radius_mm: float
    ec_mpa: float
    b_mm: float
    p_max_mpa: float
    p_mean_mpa: float

    def pressure_mpa(self, x_mm):
        """p(x) = p_max*sqrt(1-(x/b)^2) inside the contact, 0 outside."""
        return _semi_elliptic_mpa(self.p_max_mpa, x_mm, self.b_mm)


def line_half_width_mm(load_per_length_n_per_mm, radius_mm, ec_mpa):
    """Johnson eq. 4.45, the one copy: b = sqrt(4 P' R / (pi Ec)) [mm]; floats or numpy arrays, no checks
    (``line_contact`` is the checked entry point; the gear and tooth-pair models call this on their own
    validated or array inputs)."""
    x = 4.0 * load_per_length_n_per_mm * radius_mm / (math.pi * ec_mpa)
    return math.sqrt(x) if isinstance(x, (int, float)) else x ** 0.5


def line_contact(load_per_length_n_per_mm: float, radius_mm: float, ec_mpa: float) -> HertzLine:
    """Johnson eq. 4.45: b = sqrt(4 P' R / (pi Ec)), p_max = 2 P' / (pi b), p_mean = P'/(2b)."""
    # load per length checked in the load range [N/mm]
    q, r, ec = _checked_contact("load per unit length", load_per_length_n_per_mm, "N/mm", radius_mm, ec_mpa)
    b = line_half_width_mm(q, r, ec)
    return HertzLine(q, r, ec, b, 2.0 * q / (math.pi * b), q / (2.0 * b))
