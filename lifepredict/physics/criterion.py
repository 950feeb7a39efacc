"""When is FE needed? The dimensionless Pi_s / Pi_e criterion (theory §4, dissertation sec. 3.2.3).

Pi_s = sqrt(FN/(Ec^2 RP kD s))  (eq. 3.15b, right-hand side) uses only the inputs;
Pi_e = he/sqrt(hw RP)            (eq. 3.15b, left-hand side) is read off the GIWM pin state at s.
The dissertation derives Pi_e ~ (sqrt(pi)/2) Pi_s from K&W's elastic-free wear law (eq. 3.14)
and a ~ sqrt(2 RP hw); the GIWM includes the elastic approach in a, so its Pi_e differs from
that line by a few per cent (Fig. 3.6; at point B 0.00846 against sqrt(pi)/2 * 0.009148 =
0.00811). Large Pi => elastic deformation matters against wear => FE (asymmetric wear, Fig. 5.14);
small Pi => GIWM.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from lifepredict.errors import InputError, require_array, require_positive

#: Default Pi_s above which the FE Wear-Processor is recommended, calibrated on 3D frictional FE
#: wear runs (benchmarks/calibrate_threshold.py; evidence: lifepredict/data/pi_threshold_calibration.csv;
#: docs/fe_wear.md). Pin-on-disc, mu = 0.5, Pi_s = 0.005..1 varied through distance, load, kD and the
#: material pair. The worn pin's front/back asymmetry (fem.asymmetry: centroid shift of the worn volume
#: over the contact radius; theory §6.4, Fig. 5.14) has an amplitude set by the friction-material coupling
#: (mu x Dundurs beta; zero for identical materials such as point B's Si3N4), while the fraction of that
#: elastic asymmetry which survives in the worn profile is what Pi_s controls: ~1 for Pi_s >~ 0.1, 0.39
#: at 0.037 and 0.064 at point B's 0.009148 (PTFE/steel, 200 mN). Threshold = the lowest Pi_s at which a
#: family's surviving fraction falls to 1/2: 0.0272 (PTFE/steel 50 mN; 0.046 at 200 mN, 0.064 at
#: 500 mN, 0.029 for a compliant compressible pin on WC), rounded down -- cautious, since at fixed Pi_s
#: lighter contacts (smaller a0/RP) keep more asymmetry. Mesh uncertainty of the crossing ~20 %.
#: Point A (0.349) -> FE, point B (0.009148) -> GIWM, as the dissertation found.
DEFAULT_PI_S_THRESHOLD = 0.027

#: The two published reference points (theory §4): (label, Pi_s, verdict).
REFERENCE_POINTS = (("B: Si3N4/Si3N4, 200 mN, 8.6 mm", 0.009148, "giwm"),
                    ("A: PTFE/steel, 200 mN, 0.55 mm", 0.349, "fe"))


def _inputs(load_n, radius_mm, ec_mpa, kd, distance_mm):
    from lifepredict.schema import check_contact_inputs

    out = (require_positive("load", load_n, "N"), require_positive("radius", radius_mm, "mm"),
           require_positive("effective modulus Ec", ec_mpa, "MPa"), require_positive("kD", kd, "mm^2/N"),
           require_positive("distance", distance_mm, "mm"))
    check_contact_inputs(*out)          # the shared validity ranges: Pi_s cannot overflow
    return out


def pi_s(load_n, radius_mm, ec_mpa, kd, distance_mm):
    """Dimensionless system parameter Pi_s = sqrt(FN/(Ec^2 RP kD s)) (eq. 3.15b).

    Scalars give a float (every input validated, > 0). Any array input gives an array
    (broadcast; inputs finite and >= 0, Pi_s = inf at s = 0, its limit at the start of sliding):
    the vectorised form the surrogate's training tables and queries use.
    """
    if all(np.ndim(v) == 0 for v in (load_n, radius_mm, ec_mpa, kd, distance_mm)):
        f, r, ec, k, s = _inputs(load_n, radius_mm, ec_mpa, kd, distance_mm)
        return math.sqrt(f / (ec * ec * r * k * s))
    f, r, ec, k, s = (require_array(name, v, nonnegative=True) for name, v in
                      (("load", load_n), ("radius", radius_mm), ("effective modulus Ec", ec_mpa),
                       ("kD", kd), ("distance", distance_mm)))
    with np.errstate(divide="ignore"):
        return np.sqrt(f / (ec * ec * r * k * s))


def pi_e(load_n, radius_mm, ec_mpa, kd, distance_mm) -> float:
    """Dimensionless elastic deformation Pi_e = he/sqrt(hw RP) of the GIWM pin state at s (eq. 3.15a)."""
    # giwm (and through it scipy) only when Pi_e is evaluated: the CLI reads this module's
    # constants while building its parser, and --help must not pay for scipy.
    from lifepredict.physics.giwm import pin_wear

    f, r, ec, kd, s = _inputs(load_n, radius_mm, ec_mpa, kd, distance_mm)
    state = pin_wear(f, r, ec, kd, s, step_mm=s).final()
    if not state["wear_depth_mm"] > 0:   # no resolvable wear yet (hw rounds to 0): the ratio is undefined
        raise InputError(f"Pi_e is undefined at distance {s:g} mm: the wear depth rounds to {state['wear_depth_mm']:g} mm")
    return state["elastic_displacement_mm"] / math.sqrt(state["wear_depth_mm"] * r)


def distance_for_pi_s(load_n, radius_mm, ec_mpa, kd, pi_s_value) -> float:
    """Sliding distance [mm] at which Pi_s falls to ``pi_s_value`` (Pi_s ~ s^-1/2)."""
    f = require_positive("load", load_n, "N")
    r = require_positive("radius", radius_mm, "mm")
    ec = require_positive("effective modulus Ec", ec_mpa, "MPa")
    kd = require_positive("kD", kd, "mm^2/N")
    p = require_positive("Pi_s", pi_s_value)
    return f / (ec * ec * r * kd * p * p)


@dataclass
class Decision:
    """GIWM or FE for one pin-on-disc case, with the numbers and the reasons in words."""

    method: str                    # "giwm" | "fe"
    pi_s: float
    pi_e: float
    threshold: float
    reasons: list[str] = field(default_factory=list)
    giwm_valid_from_mm: float = float("nan")   # sliding distance beyond which Pi_s < threshold

    def to_dict(self) -> dict:
        return dict(method=self.method, pi_s=self.pi_s, pi_e=self.pi_e, threshold=self.threshold,
                    reasons=list(self.reasons), giwm_valid_from_mm=self.giwm_valid_from_mm)


def decide(load_n, radius_mm, ec_mpa, kd, distance_mm, threshold=DEFAULT_PI_S_THRESHOLD) -> Decision:
    """GIWM if Pi_s < threshold, else FE (theory §4); the reasons say why and from where on GIWM holds."""
    f, r, ec, kd, s = _inputs(load_n, radius_mm, ec_mpa, kd, distance_mm)
    thr = require_positive("threshold", threshold)
    from lifepredict.schema import CASE_RANGES, check_number

    check_number("threshold", thr, CASE_RANGES["threshold"])   # distance_for_pi_s ~ 1/thr^2 stays finite
    ps = pi_s(f, r, ec, kd, s)
    pe = pi_e(f, r, ec, kd, s)
    s_ok = distance_for_pi_s(f, r, ec, kd, thr)
    approx = math.sqrt(math.pi) / 2.0 * ps
    reasons = []
    if ps < thr:
        method = "giwm"
        reasons.append(f"Pi_s = {ps:.4g} < {thr:g}: elastic deformation is small against wear depth; "
                       "GIWM sufficient (wear stays axisymmetric)")
    else:
        method = "fe"
        reasons.append(f"Pi_s = {ps:.4g} >= {thr:g}: elastic deformation is large against wear depth; "
                       "expect asymmetric (leading-edge) wear that the GIWM cannot represent; use FE")
    reasons.append(f"Pi_e = he/sqrt(hw RP) = {pe:.4g} from the GIWM state at s = {s:g} mm "
                   f"(K&W estimate sqrt(pi)/2 Pi_s = {approx:.4g})")
    if method == "fe":
        reasons.append(f"Pi_s falls below {thr:g} after s = {s_ok:.4g} mm of sliding: the GIWM is adequate "
                       "for the later, wear-dominated stage")
    else:
        reasons.append(f"Pi_s ~ s^-1/2: the GIWM holds for sliding distances beyond {s_ok:.4g} mm")
    reasons.append(f"reference points: B (Pi_s = 0.009148) GIWM sufficient, A (Pi_s = 0.349) FE required "
                   "(dissertation Fig. 3.6, 5.14)")
    return Decision(method, ps, pe, thr, reasons, s_ok)
