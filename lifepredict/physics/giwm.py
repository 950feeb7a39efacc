"""Global Incremental Wear Models (GIWM) of a pin-on-disc test (theory §3, dissertation sec. 3.2).

Units: N, mm, MPa; kD in mm^3/(N*mm) (= mm^2/N); sliding distance s in mm (Sarkar's
friction fit uses metres internally, eq. 3.16).

Pin wear (theory §3.1, Fig. 3.1)
-----------------------------
Archard, local form along the mean pressure (eqs. 3.4, 3.5):  dhw/ds = kD * pf * FN/(pi a^2),
pf = 1 (mean pressure) or 1.5 (Hertz maximum). The contact radius a follows from the total
approach h = hw + he with he = FN/(2 Ec a) (Oliver & Pharr, eq. 3.3) and the chord relation
a^2 = 2 RP h - h^2 (eq. 3.6b). he and a are coupled; instead of iterating the pair per step we
parametrise the state by a, where everything is explicit:

    h(a)  = RP - sqrt(RP^2 - a^2)                   (chord, eq. 3.6b inverted)
    hw(a) = h(a) - FN/(2 Ec a)                      (eq. 3.6a with eq. 3.3)
    ds    = pi a^2 hw'(a) da / (kD pf FN)           (eq. 3.5 in the limit ds -> 0)

which integrates in closed form (``_pin_distance``). a(s) is then the inverse of a monotone
closed form, evaluated with a cubic Hermite interpolant that uses the exact derivative, so
the whole curve costs a few vectorised numpy passes regardless of the step.

Initial state. The dissertation starts from the Hertz radius a0 (eq. 3.2) and he0 =
FN/(2 Ec a0). The GIWM's own relations (eqs. 3.3 + 3.6b) are *not* the Hertz solution: at
hw = 0 they give a_c = solution of RP - sqrt(RP^2 - a^2) = FN/(2 Ec a) ~ (FN RP/Ec)^(1/3) =
1.10 a0 (flat-punch compliance against a chord). Our reading: entry 0 of every curve (s = 0)
is the dissertation's Hertz initial state (a0, he0, Hertz mean pressure); for s > 0 the state
is the consistent coupled solution, started from hw = 0 at a = a_c. This is the ds -> 0 limit
of the flow chart: its first explicit step also leaves a0 at once (to ~1.15 a0 with the
lagged he) and the wear of that step, kD p0 ds, vanishes with ds. The result therefore does
not depend on the output step (tests compare it with a converged fine-step Euler run,
``pin_wear_euler``).

Disc wear (theory §3.2, Fig. 3.4)
------------------------------
Per revolution, each disc point passes under the contact length 2 aH once (eq. 3.7):
hw_{i+1} = hw_i + 2 kD p_i aH_i with p = FN/(pi a aH) (eq. 3.8), so the wear per revolution is
2 kD FN/(pi a) -- aH cancels and enters only through he = FN/(2 Ec sqrt(aH a)) (eq. 3.9).
With aH(a) = k_H sqrt(FN RP/(pi a pi Ec)) (eq. 3.11, k_H = 1; the flow chart's k_H = 2)
he(a) ~ a^(-1/4), and again dN = pi a hw'(a) da/(2 kD FN) integrates in closed form
(``_disc_revolutions``). See ``disc_wear`` for the choice of k_H.

Sarkar (theory §1, eq. 2.36): kD_eff = kD sqrt(1 + 3 mu(s)^2) with mu(s) from eq. 3.16. Because
the factor depends on s only, it is a change of the distance variable: dhw/dsigma = kD p with
sigma(s) = int_0^s sqrt(1+3 mu^2) ds'. All models here run on sigma.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from lifepredict.errors import ConvergenceError, InputError, require_array, require_finite, require_positive
from lifepredict.physics.hermite import hermite_eval

# Sarkar's friction law lives in physics.sarkar; re-exported here for the GIWM's callers.
from lifepredict.physics.sarkar import SARKAR_SI3N4, SarkarFriction  # noqa: E402,F401


#: Pressure used in the wear law (theory §3.1, eq. 3.4 and the variant below eq. 3.6b):
#: the mean pressure, or the Hertz maximum taken as 1.5 x the mean.
PRESSURE_FACTORS = {"mean": 1.0, "max": 1.5}

#: Leading factor k_H of the disc's semi contact length aH = k_H sqrt(FN RP/(pi a pi Ec)).
#: "eq311": as printed in eq. 3.11; "flowchart": Fig. 3.4 (= Johnson's line-contact half width
#: b = sqrt(4 P' R/(pi Ec)) with the load per length P' = FN/(pi a), the dissertation's
#: corrected length pi a); "area": textbook b with the rectangle equal in area to the ellipse
#: (length pi a/2, P' = 2 FN/(pi a)).
HALF_LENGTH_FACTORS = {"eq311": 1.0, "flowchart": 2.0, "area": 2.0 * math.sqrt(2.0)}

#: Largest curve we build in memory (6 float64 arrays: ~1 GB); larger runs should use a
#: coarser step (or --every in the CLI).
MAX_POINTS = 20_000_000

# Interpolation nodes for the inverse a(s); the Hermite interpolant with exact slopes is
# accurate to ~1e-12 relative with this many (checked in tests against bisection).
_N_NODES = 2049


@dataclass
class WearCurve:
    """A GIWM wear history. Arrays have equal length; entry 0 is the initial state (s = 0).

    ``distance_mm``: sliding distance s; ``wear_depth_mm``: linear wear hw; ``contact_radius_mm``:
    contact radius a (pin) or half track width a (disc); ``mean_pressure_mpa``: FN/(contact area);
    ``elastic_displacement_mm``: he. Disc curves also carry ``revolutions`` and the semi contact
    length along sliding ``contact_half_length_mm`` (aH).
    """

    distance_mm: np.ndarray
    wear_depth_mm: np.ndarray
    contact_radius_mm: np.ndarray
    mean_pressure_mpa: np.ndarray
    elastic_displacement_mm: np.ndarray
    body: str
    revolutions: np.ndarray | None = None
    contact_half_length_mm: np.ndarray | None = None
    params: dict = field(default_factory=dict)

    _ARRAYS = ("distance_mm", "wear_depth_mm", "contact_radius_mm", "mean_pressure_mpa",
               "elastic_displacement_mm", "revolutions", "contact_half_length_mm")

    def __len__(self) -> int:
        return len(self.distance_mm)

    def columns(self) -> dict[str, np.ndarray]:
        """The arrays that are set, keyed by their CLI/JSON names."""
        return {k: getattr(self, k) for k in self._ARRAYS if getattr(self, k) is not None}

    def to_frame(self):
        import pandas as pd

        return pd.DataFrame(self.columns())

    def final(self) -> dict:
        """Last values, keyed as in the CLI JSON."""
        return {k: float(v[-1]) for k, v in self.columns().items()}

    def thinned(self, every: int) -> "WearCurve":
        """Every ``every``-th point, always keeping the first and the last."""
        every = int(every)
        if every < 1:
            raise InputError(f"every must be an integer >= 1, got {every}")
        idx = np.arange(0, len(self), every)
        if idx[-1] != len(self) - 1:
            idx = np.append(idx, len(self) - 1)
        kw = {k: v[idx] for k, v in self.columns().items()}
        return WearCurve(body=self.body, params=dict(self.params), **kw)


# ----------------------------------------------------------------------------- validation
def _check_common(load_n, radius_mm, ec_mpa, kd):
    from lifepredict.schema import HERTZ_MAX_RADIUS_RATIO, check_contact_inputs, check_hertz_ratio

    out = (require_positive("load", load_n, "N"), require_positive("radius", radius_mm, "mm"),
           require_positive("effective modulus Ec", ec_mpa, "MPa"), require_positive("kD", kd, "mm^2/N"))
    check_contact_inputs(*out)
    # the elastic start of the GIWM is Hertz (eq. 3.2): the one validity limit of every model
    a0 = (3.0 * out[0] * out[1] / (4.0 * out[2])) ** (1.0 / 3.0)
    if a0 > HERTZ_MAX_RADIUS_RATIO * out[1]:
        check_hertz_ratio(a0, out[1], f"load {out[0]:g} N on radius {out[1]:g} mm (Ec {out[2]:.4g} MPa)")
    return out


def _pressure_factor(pressure: str) -> float:
    try:
        return PRESSURE_FACTORS[str(pressure).strip().lower()]
    except KeyError:
        raise InputError(f"pressure must be one of {', '.join(PRESSURE_FACTORS)}, got {pressure!r}") from None


def _check_sarkar(sarkar):
    if sarkar is None:
        return None

    if not isinstance(sarkar, SarkarFriction):
        raise InputError(f"sarkar must be a SarkarFriction or None, got {type(sarkar).__name__}")
    return sarkar


def distance_grid(distance_mm, step_mm) -> np.ndarray:
    """0, step, 2 step, ..., distance (the last step is shortened to land on the distance)."""
    dist = require_positive("distance", distance_mm, "mm")
    from lifepredict.schema import CASE_RANGES, check_number

    check_number("distance", dist, CASE_RANGES["distance_mm"])
    step = require_positive("step", step_mm, "mm")
    if step > dist * (1.0 + 1e-12):
        raise InputError(f"step ({step:g} mm) must not exceed the distance ({dist:g} mm)")
    n = int(math.floor(dist / step * (1.0 + 1e-12)))
    if n + 2 > MAX_POINTS:
        raise InputError(f"distance/step gives {n + 1} points (> {MAX_POINTS}); use a larger step")
    grid = np.arange(n + 1, dtype=float) * step
    if dist - grid[-1] > 1e-9 * dist:
        grid = np.append(grid, dist)
    else:
        grid[-1] = dist
    return grid


def _effective(distance_mm: np.ndarray, sarkar: SarkarFriction | None) -> np.ndarray:
    return distance_mm.copy() if sarkar is None else sarkar.effective_distance(distance_mm)


# ------------------------------------------------------------------------ geometry helpers
def _chord_depth(a, radius_mm):
    """h = RP - sqrt(RP^2 - a^2), written without cancellation for a << RP (eq. 3.6b)."""
    a2 = np.multiply(a, a)
    if a2.ndim == 0:
        return float(a2 / (radius_mm + math.sqrt(radius_mm * radius_mm - a2)))
    den = radius_mm * radius_mm - a2              # in place below: two temporaries for 1e6 points
    np.sqrt(den, out=den)
    den += radius_mm
    a2 /= den
    return a2


def _invert_monotone(target, fun, dfun, lo, hi):
    """a with fun(a) = target for an increasing fun on [lo, hi], vectorised over target.

    Cubic Hermite interpolation of the inverse through _N_NODES nodes with exact slopes
    1/dfun; for a smooth monotone fun this is accurate to round-off level (tests check it).
    """
    nodes = np.linspace(lo, hi, _N_NODES)
    x = fun(nodes)
    x[0] = 0.0
    if hi - lo <= 1e-6 * lo or not np.all(np.diff(x) > 0.0):
        # [lo, hi] so narrow (a wear increment far below the state's own size, e.g. kD 1e-12 over
        # one revolution) that fun's values there are differences of nearly equal numbers, noisy
        # at the level of their increments (an interpolant through them need not be monotone):
        # the first-order inverse about lo is exact to O(((hi - lo)/lo)^2) <= 1e-12 relative.
        d0 = float(dfun(np.array([lo]))[0])
        target = np.asarray(target, dtype=float)
        return lo + target / d0 if np.isfinite(d0) and d0 > 0.0 else np.full_like(target, lo)
    slope = dfun(nodes)
    with np.errstate(divide="ignore"):
        inv_slope = np.where(np.isfinite(slope), 1.0 / slope, 0.0)
    return hermite_eval(x, nodes, inv_slope, np.clip(target, 0.0, x[-1]))


def _root(fun, lo, hi, what):
    flo, fhi = fun(lo), fun(hi)
    if not (flo < 0.0 < fhi):
        raise InputError(what)
    return bracketed_root(fun, lo, hi, flo, fhi, xtol=1e-15 * hi)


def bracketed_root(fun, lo, hi, flo, fhi, xtol, rtol=4 * np.finfo(float).eps, maxiter=200) -> float:
    """Root of a continuous scalar fun with fun(lo) < 0 < fun(hi): Illinois false position with a
    bisection safeguard (the bracket must halve at least every third step).

    Plain numpy/float arithmetic instead of scipy.optimize.brentq (same tolerances; tests compare
    them): importing scipy.optimize costs ~0.5 s on every GIWM command for two scalar roots.
    """
    side, width = 0, hi - lo
    for it in range(maxiter):
        if it % 3 == 2 and hi - lo > 0.5 * width:
            x = 0.5 * (lo + hi)                    # safeguard: false position stalled
        else:
            x = hi - fhi * (hi - lo) / (fhi - flo)
            if not lo < x < hi:
                x = 0.5 * (lo + hi)
        if it % 3 == 2:
            width = hi - lo
        fx = fun(x)
        if fx == 0.0:
            return x
        if fx < 0.0:
            lo, flo = x, fx
            if side == -1:
                fhi *= 0.5                          # Illinois: halve the retained end's value
            side = -1
        else:
            hi, fhi = x, fx
            if side == 1:
                flo *= 0.5
            side = 1
        if hi - lo <= xtol + rtol * abs(x):
            return x
    raise ConvergenceError(f"bracketed root did not converge in {maxiter} iterations on [{lo:g}, {hi:g}]")


# ------------------------------------------------------------------------------- pin GIWM
class _PinModel:
    """Closed-form coupled pin state as a function of the contact radius a (module doc)."""

    def __init__(self, load_n, radius_mm, ec_mpa):
        self.f, self.r, self.ec = load_n, radius_mm, ec_mpa
        r = radius_mm
        self.a_c = _root(lambda a: float(self.wear_depth(a)), 1e-9 * r, r,
                         f"load {load_n:g} N is too large for a pin of radius {r:g} mm with Ec = {ec_mpa:g} MPa: "
                         "the elastic contact radius would exceed the pin radius")
        self.g_c = self._g(self.a_c)

    def elastic(self, a):
        return self.f / (2.0 * self.ec * a)                      # eq. 3.3

    def wear_depth(self, a):
        return _chord_depth(a, self.r) - self.elastic(a)         # eqs. 3.6a/b

    def _g(self, a):
        # G(a) = int_0^a t^3/sqrt(R^2-t^2) dt = w^2 (R - w/3), w = chord depth (no cancellation)
        w = _chord_depth(a, self.r)
        return w * w * (self.r - w / 3.0)

    def work(self, a):
        """kD*FN*s(a)/pi for the mean-pressure law: int pi a^2 hw'(a) da / pi from a_c."""
        return (self._g(a) - self.g_c) + self.f * (a - self.a_c) / (2.0 * self.ec)

    def dwork(self, a):
        with np.errstate(divide="ignore"):
            return a**3 / np.sqrt(self.r**2 - a**2) + self.f / (2.0 * self.ec)


def pin_wear(load_n, radius_mm, ec_mpa, kd, distance_mm, step_mm=1.0, pressure="mean",
             sarkar: SarkarFriction | None = None) -> WearCurve:
    """GIWM pin wear (theory §3.1): soft spherical pin of radius ``radius_mm`` on a hard flat.

    Exact (closed-form) solution of the coupled eqs. 3.3-3.6 in the limit of small increments,
    sampled at s = 0, step, ..., distance. Entry 0 is the Hertz initial state of the
    dissertation (a0 from eq. 3.2, he0 = FN/(2 Ec a0), p = FN/(pi a0^2)); s > 0 is the
    consistent coupled state started from hw = 0 (see the module docstring for why).
    ``pressure``: "mean" (eq. 3.4) or "max" (1.5 x mean in the wear law; the reported
    ``mean_pressure_mpa`` stays the mean). ``sarkar``: friction-modified kD (eq. 2.36/3.16).
    Raises InputError for invalid input, or when the spherical tip would be worn through
    (a reaching RP) within the distance.
    """
    f, r, ec, kd = _check_common(load_n, radius_mm, ec_mpa, kd)
    pf = _pressure_factor(pressure)
    sarkar = _check_sarkar(sarkar)
    s = distance_grid(distance_mm, step_mm)
    model = _PinModel(f, r, ec)
    # work(a) = kD pf FN sigma / pi  (eq. 3.5 integrated; sigma = Sarkar-effective distance)
    target = (kd * pf * f / math.pi) * (s if sarkar is None else sarkar.effective_distance(s))
    full = float(model.work(r))
    if target[-1] >= full:
        s_max = _first_distance_reaching(full * math.pi / (kd * pf * f), s, sarkar)
        raise InputError(f"the pin's spherical tip is worn through (contact radius reaches RP = {r:g} mm) "
                         f"at s ~ {s_max:.4g} mm < distance {s[-1]:g} mm; the GIWM pin geometry ends there")
    a_end = _root(lambda a: float(model.work(a)) - target[-1], model.a_c, r,
                  "internal: cannot bracket the final contact radius") if target[-1] > 0 else model.a_c
    a = _invert_monotone(target, model.work, model.dwork, model.a_c, max(a_end, model.a_c * (1 + 1e-12)))
    from lifepredict.physics.hertz import sphere_on_flat

    a[0] = sphere_on_flat(f, r, ec).a_mm                         # dissertation's initial state
    he = model.elastic(a)
    hw = _chord_depth(a, r)
    hw -= he
    np.maximum(hw, 0.0, out=hw)                                  # round-off at a ~ a_c
    hw[0] = 0.0
    p = (f / math.pi) / (a * a)
    return WearCurve(s, hw, a, p, he, "pin",
                     params=dict(load_n=f, radius_mm=r, ec_mpa=ec, kd=kd, pressure=str(pressure).lower(),
                                 sarkar=None if sarkar is None else (sarkar.a, sarkar.b, sarkar.c_m),
                                 consistent_initial_radius_mm=model.a_c))


def _first_distance_reaching(sigma, s, sarkar):
    """Physical distance at which the effective distance equals sigma (for messages)."""
    if sarkar is None:
        return sigma
    sig = sarkar.effective_distance(s)
    return float(np.interp(sigma, sig, s))


def pin_wear_euler(load_n, radius_mm, ec_mpa, kd, distance_mm, step_mm=1.0, pressure="mean",
                   sarkar: SarkarFriction | None = None) -> WearCurve:
    """Reference: the dissertation's explicit Euler loop (Fig. 3.1, eq. 3.5), literally.

    p_i = FN/(pi a_i^2); hw_{i+1} = hw_i + kD_i pf p_i ds; h_{i+1} = hw_{i+1} + he_i;
    a_{i+1} = sqrt(2 RP h - h^2); he_{i+1} = FN/(2 Ec a_{i+1}); starting from Hertz a0 and
    he0 = FN/(2 Ec a0). The coupling is lagged by one increment as in the flow chart. A Python
    loop (O(1 us) per step): for tests and benchmarks at fine steps, not for production.
    """
    f, r, ec, kd = _check_common(load_n, radius_mm, ec_mpa, kd)
    pf = _pressure_factor(pressure)
    sarkar = _check_sarkar(sarkar)
    s = distance_grid(distance_mm, step_mm)
    ds = np.diff(s)
    kdi = kd * pf * (np.ones_like(ds) if sarkar is None else sarkar.factor(s[:-1]))
    from lifepredict.physics.hertz import sphere_on_flat

    a = sphere_on_flat(f, r, ec).a_mm
    he = f / (2.0 * ec * a)
    hw = 0.0
    out_a, out_hw, out_he = [a], [hw], [he]
    sqrt, pi, two_r = math.sqrt, math.pi, 2.0 * r
    for k, d in zip(kdi.tolist(), ds.tolist()):
        hw += k * f / (pi * a * a) * d
        h = hw + he
        a = sqrt(two_r * h - h * h)
        he = f / (2.0 * ec * a)
        out_a.append(a), out_hw.append(hw), out_he.append(he)
    a_arr = np.array(out_a)
    return WearCurve(s, np.array(out_hw), a_arr, f / (pi * a_arr**2), np.array(out_he), "pin",
                     params=dict(load_n=f, radius_mm=r, ec_mpa=ec, kd=kd, scheme="explicit-euler"))


def kauzlarich_williams(load_n, radius_mm, kd, distance_mm) -> np.ndarray:
    """Kauzlarich & Williams (2001), no elasticity: hw = sqrt(FN kD s/(pi RP)) (eq. 3.14)."""
    f = require_positive("load", load_n, "N")
    r = require_positive("radius", radius_mm, "mm")
    kd = require_positive("kD", kd, "mm^2/N")
    s = require_array("distance", distance_mm, nonnegative=True)
    return np.sqrt(f * kd * s / (math.pi * r))


def flat_pin_wear(load_n, area_mm2, kd, distance_mm, sarkar: SarkarFriction | None = None) -> np.ndarray:
    """Flat-ended pin of constant contact area: dh/ds = kD_eff FN/A, so h = kD FN sigma(s)/A."""
    f = require_positive("load", load_n, "N")
    area = require_positive("area", area_mm2, "mm^2")
    kd = require_positive("kD", kd, "mm^2/N")
    s = require_array("distance", distance_mm, nonnegative=True)
    return kd * f * _effective(s, _check_sarkar(sarkar)) / area


# ------------------------------------------------------------------------------ disc GIWM
class _DiscModel:
    """Closed-form coupled disc state as a function of the half track width a (module doc)."""

    def __init__(self, load_n, radius_mm, ec_mpa, k_h):
        self.f, self.r, self.ec, self.k_h = load_n, radius_mm, ec_mpa, k_h
        r = radius_mm
        self.a_c = _root(lambda a: float(self.wear_depth(a)), 1e-9 * r, r,
                         f"load {load_n:g} N is too large for a pin of radius {r:g} mm with Ec = {ec_mpa:g} MPa: "
                         "the elastic track width would exceed the pin radius")
        self.j_c = self._j(self.a_c) + self.a_c * self.elastic(self.a_c) / 3.0

    def half_length(self, a):
        """aH = k_H sqrt(FN RP/(pi a pi Ec)) (eq. 3.11 with k_H = 1, Fig. 3.4 with k_H = 2)."""
        return (self.k_h * math.sqrt(self.f * self.r / (math.pi * math.pi * self.ec))) / np.sqrt(a)

    def elastic_from(self, a, a_h):
        return (self.f / (2.0 * self.ec)) / np.sqrt(a_h * a)                   # eq. 3.9

    def elastic(self, a):
        return self.elastic_from(a, self.half_length(a))

    def wear_depth(self, a):
        return _chord_depth(a, self.r) - self.elastic(a)

    def _j(self, a):
        # int_0^a t^2/sqrt(R^2-t^2) dt = R^2/2 (asin x - x sqrt(1-x^2)), x = a/R
        x = a / self.r
        return 0.5 * self.r**2 * (np.arcsin(x) - x * np.sqrt(1.0 - x * x))

    def work(self, a):
        """2 kD FN N(a)/pi: int a hw'(a) da from a_c, with he ~ a^(-1/4) => int a he'/... = a he/3."""
        return self._j(a) + a * self.elastic(a) / 3.0 - self.j_c

    def dwork(self, a):
        with np.errstate(divide="ignore"):
            return a * a / np.sqrt(self.r**2 - a * a) + 0.25 * self.elastic(a)


def _half_length_factor(half_length: str) -> float:
    try:
        return HALF_LENGTH_FACTORS[str(half_length).strip().lower()]
    except KeyError:
        raise InputError(f"half_length must be one of {', '.join(HALF_LENGTH_FACTORS)}, got {half_length!r}") from None


#: Validity range of the disc model's run length and track radius.
MIN_DISC_DISTANCE_MM = 1e-9
MAX_REVOLUTIONS = 1e12
MAX_TRACK_RADIUS_MM = 1e4   # a 20 m disc: beyond any tribometer


def _track_radius(track_radius_mm) -> float:
    rt = require_positive("track radius", track_radius_mm, "mm")
    if rt > MAX_TRACK_RADIUS_MM:
        raise InputError(f"track radius must be <= {MAX_TRACK_RADIUS_MM:g} mm, got {rt:g}")
    return rt


def _revolution_grid(revolutions, distance_mm, track_radius_mm, every):
    lap = 2.0 * math.pi * track_radius_mm
    if (revolutions is None) == (distance_mm is None):
        raise InputError("disc wear: give exactly one of revolutions or distance")
    n_total = (require_positive("revolutions", revolutions) if revolutions is not None
               else require_positive("distance", distance_mm, "mm") / lap)
    # Validity range of a disc run: at least MIN_DISC_DISTANCE_MM of sliding (below that the
    # distance grid underflows and no wear is resolved) and at most MAX_REVOLUTIONS (decades of
    # continuous running: beyond any test and any integer grid).
    if n_total > MAX_REVOLUTIONS:
        raise InputError(f"revolutions must be <= {MAX_REVOLUTIONS:g}, got {n_total:g}")
    if not n_total * lap >= MIN_DISC_DISTANCE_MM:
        raise InputError(f"disc wear: {n_total:g} revolutions on a {track_radius_mm:g} mm track slide "
                         f"{n_total * lap:g} mm, below the {MIN_DISC_DISTANCE_MM:g} mm the model resolves")
    every = int(require_positive("every", every))
    n_int = int(math.floor(n_total * (1 + 1e-12)))
    if n_int // every + 2 > MAX_POINTS:
        raise InputError(f"{n_int} revolutions give more than {MAX_POINTS} points; thin the output (every)")
    n = np.arange(0, n_int + 1, every, dtype=float)
    if n_total - n[-1] > 1e-9 * n_total:
        n = np.append(n, n_total)
    return n, lap


def disc_wear(load_n, radius_mm, ec_mpa, kd, *, revolutions=None, distance_mm=None, track_radius_mm=3.0,
              half_length="flowchart", sarkar: SarkarFriction | None = None, every: int = 1) -> WearCurve:
    """GIWM disc wear (theory §3.2): hard spherical pin on a soft disc, wear track radius r.

    Sampled every ``every`` revolutions (plus the final one) up to ``revolutions`` or
    ``distance_mm`` (= 2 pi r N). Closed form of eqs. 3.7-3.11 with one increment per revolution
    taken to the continuous limit (the increment 2 kD FN/(pi a) per revolution is ~1e-8 of the
    wear depth in real tests, so the per-revolution Euler loop and the continuum agree to that
    order; tests check it against the literal loop, ``disc_wear_per_revolution``). Entry 0 is
    the dissertation's initial state (aH0 = a0 Hertz, he0 = FN/(2 Ec a0), p0 = FN/(pi a0^2)).

    ``half_length`` chooses k_H in aH = k_H sqrt(FN RP/(pi a pi Ec)). Default "flowchart"
    (k_H = 2, Fig. 3.4): it is exactly the textbook plane-strain half width b =
    sqrt(4 P' RP/(pi Ec)) (Johnson eq. 4.45, ``hertz.line_contact``) with the load per unit
    length P' = FN/(pi a) -- the dissertation's "width multiplied by pi" correction -- whereas the
    printed eq. 3.11 drops the 4 under the root and has no textbook counterpart. The flow chart
    is also closer to the circular Hertz start it begins from: at a = a0 it gives aH = 0.74 a0,
    eq. 3.11 gives 0.37 a0. "eq311" reproduces eq. 3.11 as printed; "area" (k_H = 2 sqrt 2)
    uses a rectangle of the ellipse's area (aH(a0) = 1.04 a0). aH affects he only, since the
    wear per revolution 2 kD p aH = 2 kD FN/(pi a) does not depend on it.
    """
    f, r, ec, kd = _check_common(load_n, radius_mm, ec_mpa, kd)
    rt = _track_radius(track_radius_mm)
    sarkar = _check_sarkar(sarkar)
    k_h = _half_length_factor(half_length)
    n, lap = _revolution_grid(revolutions, distance_mm, rt, every)
    s = n * lap
    model = _DiscModel(f, r, ec, k_h)
    # = work(a), eq. 3.7 integrated over (Sarkar-effective) revolutions
    target = (2.0 * kd * f / math.pi) * (n if sarkar is None else sarkar.effective_distance(s) / lap)
    full = float(model.work(r))
    if target[-1] >= full:
        raise InputError(f"the disc wear track reaches the pin radius (a -> RP = {r:g} mm) before "
                         f"{n[-1]:g} revolutions; the GIWM disc geometry ends there")
    a_end = _root(lambda a: float(model.work(a)) - target[-1], model.a_c, r,
                  "internal: cannot bracket the final track width") if target[-1] > 0 else model.a_c
    a = _invert_monotone(target, model.work, model.dwork, model.a_c, max(a_end, model.a_c * (1 + 1e-12)))
    a_h = model.half_length(a)
    he = model.elastic_from(a, a_h)
    hw = _chord_depth(a, r)
    hw -= he
    np.maximum(hw, 0.0, out=hw)                                  # round-off at a ~ a_c
    hw[0] = 0.0
    from lifepredict.physics.hertz import sphere_on_flat

    a[0] = a_h[0] = sphere_on_flat(f, r, ec).a_mm               # dissertation's initial state
    he[0] = f / (2.0 * ec * a[0])
    p = (f / math.pi) / (a * a_h)
    return WearCurve(s, hw, a, p, he, "disc", revolutions=n, contact_half_length_mm=a_h,
                     params=dict(load_n=f, radius_mm=r, ec_mpa=ec, kd=kd, track_radius_mm=rt,
                                 half_length=str(half_length).lower(),
                                 sarkar=None if sarkar is None else (sarkar.a, sarkar.b, sarkar.c_m),
                                 consistent_initial_half_width_mm=model.a_c))


def disc_wear_per_revolution(load_n, radius_mm, ec_mpa, kd, revolutions: int, track_radius_mm=3.0,
                             half_length="flowchart", sarkar: SarkarFriction | None = None) -> WearCurve:
    """Reference: the flow chart of Fig. 3.4 literally, one Python iteration per revolution.

    hw_{i+1} = hw_i + 2 kD_i p_i aH_i; h = he_i + hw_{i+1}; a = sqrt(2 RP h - h^2);
    aH = k_H sqrt(FN RP/(pi a pi Ec)); p = FN/(pi a aH); he = FN/(2 Ec sqrt(aH a)).
    For tests and benchmarks (O(1 us) per revolution).
    """
    f, r, ec, kd = _check_common(load_n, radius_mm, ec_mpa, kd)
    rt = _track_radius(track_radius_mm)
    k_h = _half_length_factor(half_length)
    sarkar = _check_sarkar(sarkar)
    n_rev = int(require_positive("revolutions", revolutions))
    lap = 2.0 * math.pi * rt
    n = np.arange(n_rev + 1, dtype=float)
    kdi = kd * (np.ones(n_rev) if sarkar is None else sarkar.factor(n[:-1] * lap))
    from lifepredict.physics.hertz import sphere_on_flat

    a = a_h = sphere_on_flat(f, r, ec).a_mm
    he = f / (2.0 * ec * a)
    p = f / (math.pi * a * a)
    hw = 0.0
    cols = [[hw], [a], [a_h], [p], [he]]
    sqrt, pi, c_h = math.sqrt, math.pi, k_h * math.sqrt(f * r / (math.pi * math.pi * ec))
    for k in kdi.tolist():
        hw += 2.0 * k * p * a_h
        h = he + hw
        a = sqrt(2.0 * r * h - h * h)
        a_h = c_h / sqrt(a)
        p = f / (pi * a * a_h)
        he = f / (2.0 * ec * sqrt(a_h * a))
        for col, v in zip(cols, (hw, a, a_h, p, he)):
            col.append(v)
    hw_a, a_a, ah_a, p_a, he_a = (np.array(c) for c in cols)
    return WearCurve(n * lap, hw_a, a_a, p_a, he_a, "disc", revolutions=n, contact_half_length_mm=ah_a,
                     params=dict(load_n=f, radius_mm=r, ec_mpa=ec, kd=kd, scheme="per-revolution"))
