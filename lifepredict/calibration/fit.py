"""Wear-coefficient calibration: fit kD of the GIWM to a measured wear curve.

Two pin geometries:

* spherical pin (radius, Ec): the GIWM pin model (theory §3.1, ``giwm.pin_wear``); the contact
  grows as the pin wears, so the wear depth is not proportional to kD (and the elastic
  part, eq. 3.3, makes it not even a power law), hence a 1-D least-squares search on
  log kD with the GIWM itself;
* flat-ended pin of constant contact area A: dh/ds = kD FN / A (eq. 2.35 with
  p = FN/A; ``giwm.flat_pin_wear``), linear in kD.

``model="sarkar"`` multiplies the wear rate by sqrt(1+3 mu(s)^2) (eq. 2.36) with
mu(s) = A exp(-s/c) + b (eq. 3.16), either given or fitted to the test's friction record.

The 95 % interval is a profile-likelihood interval by default: the kD values whose residual
sum of squares stays below SSE_min (1 + F_0.95(1, n-1)/(n-1)) (exact for the linear flat-pin
model with independent Gaussian errors, the usual asymptotic one for the spherical pin),
widened by (1+r1)/(1-r1) when the residuals are serially correlated with lag-1 coefficient
r1 > 0 (the variance inflation of a smooth regressor under AR(1) errors): tribometer
records at 1 Hz are strongly correlated, and an iid interval would be far too narrow.
``ci="bootstrap"`` gives a moving-block residual bootstrap percentile interval instead.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from lifepredict.errors import PARAM_SLOT, ConvergenceError, InputError, ParamText, require_positive
from lifepredict.physics.hertz import sphere_on_flat
from lifepredict.calibration.readers import WearTest
from lifepredict.calibration.window import (DEFAULT_VELOCITY_TOLERANCE, VELOCITY_TOLERANCE_RULE, SweptStates,
                                            WearCalibration, swept_window)

#: the ``sarkar`` parameter as its refusals suggest it (``give sarkar=(A, b, c)``; a command line: ``--sarkar A,b,c``)
_SARKAR = dict(param="sarkar", value="A,b,c", spelled="sarkar=(A, b, c)")

MODELS = ("archard", "sarkar")
CI_METHODS = ("profile", "bootstrap")
# Sampling points of the (closed-form) GIWM curve, linearly interpolated to the data
# distances, for the spherical pin. benchmarks/bench_calibrate.py, noise-free Si3N4 data:
# kD error 2e-4 at 50 points, 2e-5 at 200, 5e-8 (the data's own floor) from 1000 on.
DEFAULT_GIWM_STEPS = 2000


def _giwm():
    # Imported on use: giwm is written in parallel and this keeps the readers importable.
    from lifepredict.physics import giwm

    return giwm


@dataclass(frozen=True)
class PinGeometry:
    """``kind`` 'sphere' (``radius_mm``, ``ec_mpa``) or 'flat' (``area_mm2``, constant contact area)."""

    kind: str
    radius_mm: float | None = None
    ec_mpa: float | None = None
    area_mm2: float | None = None

    def to_dict(self) -> dict:
        return {"kind": self.kind, "radius_mm": self.radius_mm, "ec_mpa": self.ec_mpa, "area_mm2": self.area_mm2}


def make_geometry(radius_mm=None, ec_mpa=None, flat_pin_area_mm2=None) -> PinGeometry:
    """A flat pin if an area is given (radius and Ec then unused), else a sphere (both needed)."""
    if flat_pin_area_mm2 is not None:
        return PinGeometry("flat", area_mm2=require_positive("flat pin area", flat_pin_area_mm2, "mm^2"))
    if radius_mm is None or ec_mpa is None:
        raise InputError("a spherical pin needs its radius [mm] and the contact modulus Ec [MPa] "
                         "(pin and disc materials); or give the flat pin's contact area")
    return PinGeometry("sphere", radius_mm=require_positive("pin radius", radius_mm, "mm"),
                       ec_mpa=require_positive("effective modulus", ec_mpa, "MPa"))


def as_sarkar(sarkar):
    """None, a giwm.SarkarFriction, (A, b, c_m) or {'a','b','c_m'} -> SarkarFriction or None."""
    if sarkar is None:
        return None
    g = _giwm()
    if isinstance(sarkar, g.SarkarFriction):
        return sarkar
    try:
        if isinstance(sarkar, dict):
            a, b, c = sarkar["a"], sarkar["b"], sarkar["c_m"]
        else:
            a, b, c = sarkar
        return g.SarkarFriction(float(a), float(b), float(c))
    except (KeyError, TypeError, ValueError) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(f"Sarkar friction must be A,b,c (mu = A exp(-s/c) + b, c in m), got {sarkar!r}") from None


def sarkar_dict(sk) -> dict | None:
    return None if sk is None else {"a": float(sk.a), "b": float(sk.b), "c_m": float(sk.c_m)}


def fit_friction(distance_mm, mu):
    """Least-squares fit of eq. 3.16, mu(s) = A exp(-s/c) + b (s in m), to a friction record."""
    from scipy.optimize import curve_fit

    s_m = np.asarray(distance_mm, float) / 1000.0
    m = np.asarray(mu, float)
    ok = np.isfinite(s_m) & np.isfinite(m)
    s_m, m = s_m[ok], m[ok]
    if s_m.size < 4:
        raise InputError("too few friction values to fit mu(s) = A exp(-s/c) + b; give {param}", **_SARKAR)
    span = max(float(s_m[-1] - s_m[0]), 1e-9)

    def f(s, a, b, logc):
        return a * np.exp(-s / np.exp(logc)) + b

    p0 = (float(m[: max(2, m.size // 20)].mean() - m[-m.size // 5:].mean()), float(m[-m.size // 5:].mean()),
          math.log(span / 5))
    try:
        (a, b, logc), _ = curve_fit(f, s_m, m, p0=p0, maxfev=5000)
    except RuntimeError:
        raise InputError("could not fit mu(s) = A exp(-s/c) + b to the friction record; give {param}",
                         **_SARKAR) from None
    return _giwm().SarkarFriction(float(a), float(b), float(math.exp(logc)))


def model_wear(geometry: PinGeometry, load_n: float, kd: float, distance_mm, *, sarkar=None,
               n_steps: int = DEFAULT_GIWM_STEPS, pressure: str = "mean") -> np.ndarray:
    """Linear wear depth [mm] of the GIWM at ``distance_mm`` (the one model both fit and predict use)."""
    g = _giwm()
    s = np.asarray(distance_mm, float)
    if geometry.kind == "flat":
        return np.asarray(g.flat_pin_wear(load_n, geometry.area_mm2, kd, s, sarkar=sarkar), float)
    curve = model_curve(geometry, load_n, kd, float(s.max()), sarkar=sarkar, n_steps=n_steps, pressure=pressure)
    return np.interp(s, curve.distance_mm, curve.wear_depth_mm)


def model_curve(geometry: PinGeometry, load_n: float, kd: float, distance_max_mm: float, *, sarkar=None,
                n_steps: int = DEFAULT_GIWM_STEPS, pressure: str = "mean"):
    """The spherical-pin GIWM WearCurve up to ``distance_max_mm`` with ``n_steps`` increments."""
    if geometry.kind != "sphere":
        raise InputError("a WearCurve (contact radius, pressure) needs a spherical pin")
    step = distance_max_mm / max(int(n_steps), 1)
    return _giwm().pin_wear(load_n, geometry.radius_mm, geometry.ec_mpa, kd, distance_max_mm, step_mm=step,
                            pressure=pressure, sarkar=sarkar)


@dataclass
class KdFit:
    """Result of :func:`fit_kd`: the calibration (what life prediction consumes) plus the fit itself."""

    calibration: WearCalibration
    geometry: PinGeometry
    load_n: float
    sarkar: object | None
    r2: float
    distance_mm: np.ndarray
    wear_mm: np.ndarray
    fitted_mm: np.ndarray
    residual_lag1: float
    ci_inflation: float
    n_steps: int = DEFAULT_GIWM_STEPS
    pressure: str = "mean"
    info: dict = field(default_factory=dict)

    @property
    def kd(self) -> float:
        return self.calibration.kd

    @property
    def kd_ci95(self) -> tuple[float, float]:
        return self.calibration.kd_ci95

    @property
    def rmse_mm(self) -> float:
        return self.calibration.rmse_mm

    def predict(self, load_n: float, distance_mm, *, kd: float | None = None, sarkar=None) -> np.ndarray:
        """Wear depth [mm] at another load [N] and distances [mm] with the fitted kD (or ``kd``).

        The friction curve of the fitted test is reused unless ``sarkar`` is given (mu(s) was
        measured at the fitted load; Table 3.1 (docs/theory.md) shows it changes with load).
        """
        load = require_positive("load", load_n, "N")
        sk = as_sarkar(sarkar) if sarkar is not None else self.sarkar
        return model_wear(self.geometry, load, self.kd if kd is None else kd, distance_mm, sarkar=sk,
                          n_steps=self.n_steps, pressure=self.pressure)

    def predict_curve(self, load_n: float, distance_max_mm: float, *, sarkar=None):
        """The full GIWM WearCurve (spherical pin only) at another load."""
        sk = as_sarkar(sarkar) if sarkar is not None else self.sarkar
        return model_curve(self.geometry, require_positive("load", load_n, "N"), self.kd,
                           require_positive("distance", distance_max_mm, "mm"), sarkar=sk,
                           n_steps=self.n_steps, pressure=self.pressure)

    def to_dict(self) -> dict:
        """The calibration JSON plus the geometry and goodness of fit."""
        return self.calibration.to_dict()


def _residual_lag1(r: np.ndarray) -> float:
    r = r - r.mean()
    den = float(r @ r)
    return float(r[1:] @ r[:-1] / den) if den > 0 else 0.0


def _kd_start(geometry: PinGeometry, load_n: float, s: np.ndarray, y: np.ndarray) -> float:
    """A first guess: flat pin -> exact; sphere -> Kauzlarich & Williams, eq. 3.14 inverted."""
    h = max(float(np.max(y)), 1e-12)
    if geometry.kind == "flat":
        return h * geometry.area_mm2 / (load_n * float(s.max()))
    return math.pi * geometry.radius_mm * h * h / (load_n * float(s.max()))


def _least_squares_logk(sse, k0: float) -> tuple[float, float, int]:
    """Minimise sse(log kD) (unimodal) from a start k0: bracket by doubling steps, then bounded Brent."""
    from scipy.optimize import minimize_scalar

    x0 = math.log(k0)
    f0 = sse(x0)
    step = 0.5
    lo, hi = x0 - step, x0 + step
    flo, fhi = sse(lo), sse(hi)
    n = 3
    while flo < f0 or fhi < f0:  # move/extend until the minimum is bracketed
        if n > 80:
            raise ConvergenceError("could not bracket the kD minimum (wear does not depend on kD?)")
        if flo < f0:
            hi, x0, f0 = x0, lo, flo
            step *= 2
            lo = x0 - step
            flo = sse(lo)
        else:
            lo, x0, f0 = x0, hi, fhi
            step *= 2
            hi = x0 + step
            fhi = sse(hi)
        n += 1
    res = minimize_scalar(sse, bounds=(lo, hi), method="bounded", options={"xatol": 1e-9})
    return float(res.x), float(res.fun), n + int(res.nfev)


def _profile_interval(sse, x_hat: float, threshold: float) -> tuple[float, float]:
    """log kD values where sse crosses ``threshold`` on either side of the minimum (brentq)."""
    from scipy.optimize import brentq

    def g(x):
        return sse(x) - threshold

    out = []
    for direction in (-1.0, 1.0):
        step = 0.01
        x = x_hat + direction * step
        for _ in range(60):
            if g(x) > 0:
                break
            step *= 2.0
            x = x_hat + direction * step
        else:
            raise ConvergenceError("the kD profile likelihood does not rise: kD is not identifiable from this data")
        a, b = sorted((x_hat, x))
        out.append(brentq(g, a, b, xtol=1e-8))
    return out[0], out[1]


def fit_kd(test: WearTest, *, load_n: float | None = None, radius_mm: float | None = None,
           ec_mpa: float | None = None, flat_pin_area_mm2: float | None = None, model: str = "archard",
           sarkar=None, ci: str = "profile", n_boot: int = 200, seed: int | None = 0,
           velocity_mm_s: float | None = None, n_steps: int = DEFAULT_GIWM_STEPS,
           pressure: str = "mean", velocity_tolerance: float = DEFAULT_VELOCITY_TOLERANCE) -> KdFit:
    """Fit kD [mm^3/(N*mm)] of the GIWM to ``test`` by least squares on the linear wear depth.

    ``load_n`` overrides the file's load (a warning says so when they differ by > 2 %);
    geometry: ``flat_pin_area_mm2`` (flat pin) or ``radius_mm`` + ``ec_mpa`` (sphere);
    ``model`` 'archard' or 'sarkar' (``sarkar`` = (A, b, c_m) or fitted to ``test.friction``);
    ``ci`` 'profile' (default) or 'bootstrap' (``n_boot`` resamples, ``seed``);
    ``velocity_mm_s`` the sliding speed when the data has none (the data wins otherwise).
    The window (``window.swept_window``, the one policy): pressure from the initial Hertz p_max to
    the final GIWM mean pressure (sphere) or FN/A (flat); the velocity range of the data (1st..99th
    percentile while moving) widened x/ ``velocity_tolerance`` (``window.tolerance_band``).
    Warnings about an argument name its parameter (``load_n = 80 N overrides ...``,
    ``velocity_mm_s = ... ignored ...``) as ``lifepredict.errors.ParamText``: a command line
    shows its flag there (``param`` -> flag, no text searched).
    """
    if model not in MODELS:
        raise InputError(f"unknown model {model!r}; known: {', '.join(MODELS)}")
    if ci not in CI_METHODS:
        raise InputError(f"unknown CI method {ci!r}; known: {', '.join(CI_METHODS)}")
    warnings = list(test.warnings)
    load = _resolve_load(test, load_n, warnings)
    geometry = make_geometry(radius_mm, ec_mpa, flat_pin_area_mm2)
    s, y = _checked_curve(test, load, geometry)
    sk = _fit_sarkar(model, sarkar, test, s, warnings)
    wear_at, make_sse, refit = _objective(geometry, load, s, sk, n_steps, pressure)
    sse = make_sse(y)
    x_hat, nfev = refit(y, _kd_start(geometry, load, s, y))
    sse_min = sse(x_hat)
    kd = math.exp(x_hat)
    fitted = wear_at(kd)
    resid = y - fitted
    n = s.size
    r1 = _residual_lag1(resid)
    inflation = max(1.0, (1.0 + min(r1, 0.99)) / (1.0 - min(r1, 0.99)))
    if ci == "profile":
        lo, hi, ci_method = _profile_ci(sse, x_hat, sse_min, n, r1, inflation)
    else:
        lo, hi, block = _bootstrap_interval(refit, fitted, resid, x_hat, n_boot, seed, r1)
        ci_method = f"moving-block residual bootstrap ({n_boot} resamples, block {block}), percentile"
        lo, hi = min(lo, kd), max(hi, kd)
    if r1 > 0.5:
        warnings.append(f"fit residuals are serially correlated (lag-1 r = {r1:.2f}): the model misses a trend "
                        "(run-in, drift) or the data are oversampled; the CI accounts for it only approximately")
    sst = float(((y - y.mean()) ** 2).sum())
    r2 = 1.0 - sse_min / sst if sst > 0 else float("nan")
    rmse = math.sqrt(sse_min / n)
    sweep, wextra = swept_states(test, geometry, load, kd, s, sk, n_steps, pressure, velocity_mm_s, warnings)
    window = swept_window([sweep], velocity_tolerance)
    wextra.update(velocity_tolerance=float(velocity_tolerance), window_rule=VELOCITY_TOLERANCE_RULE,
                  swept=sweep.to_dict())
    extra = {"r2": r2, "geometry": geometry.to_dict(), "residual_lag1": r1, "ci_inflation": inflation,
             "distance_max_mm": float(s.max()), "final_wear_mm": float(fitted[-1]), **wextra}
    if geometry.kind == "sphere":
        extra["giwm_steps"] = int(n_steps)
        extra["giwm_pressure"] = pressure
    cal = WearCalibration(kd=kd, kd_ci95=(lo, hi), window=window, model=model, rmse_mm=rmse, n_points=int(n),
                          warnings=warnings, ci_method=ci_method, load_n=load, sarkar=sarkar_dict(sk),
                          source=test.source, extra=extra)
    return KdFit(cal, geometry, load, sk, r2, s, y, fitted, r1, inflation, n_steps, pressure,
                 {"nfev": nfev})


def _checked_curve(test: WearTest, load: float, geometry) -> tuple[np.ndarray, np.ndarray]:
    """(distance, wear) of ``test`` once the case and the curve are inside the shared validity
    ranges (lifepredict.schema: the least squares cannot overflow) and some wear is positive."""
    from lifepredict.schema import CASE_RANGES, check_contact_inputs, check_number, check_wear_data

    check_contact_inputs(load, geometry.radius_mm, geometry.ec_mpa)
    check_wear_data(test.distance_mm, test.wear_mm, test.source or "wear data")
    if geometry.area_mm2 is not None:
        check_number("flat pin area", geometry.area_mm2, CASE_RANGES["area_mm2"])
    s = np.asarray(test.distance_mm, float)
    y = np.asarray(test.wear_mm, float)
    if s.size < 3:
        raise InputError(f"need at least 3 points to fit kD, got {s.size}")
    if float(np.max(y)) <= 0:
        hint = next((w for w in test.warnings if w.startswith("wear is negative")), "drift? sign?")
        raise InputError(f"the measured wear is never positive; kD cannot be fitted ({hint})")
    return s, y


def _fit_sarkar(model: str, sarkar, test: WearTest, s: np.ndarray, warnings: list):
    """The Sarkar friction of a 'sarkar' fit (given, or fitted to the test's friction record), else None."""
    if model != "sarkar":
        if sarkar is not None:
            raise InputError("a Sarkar friction curve was given but the model is 'archard'; use model 'sarkar'")
        return None
    if sarkar is not None:
        return as_sarkar(sarkar)
    if test.friction is None:
        raise InputError("model 'sarkar' needs mu(s): give {param} or data with a friction column", **_SARKAR)
    sk = fit_friction(s, test.friction)
    warnings.append(f"Sarkar friction fitted to the test's friction record: mu(s) = {sk.a:.4g} "
                    f"exp(-s/{sk.c_m:.4g} m) + {sk.b:.4g}")
    return sk


def _objective(geometry, load: float, s: np.ndarray, sk, n_steps: int, pressure: str):
    """(wear_at(kd), make_sse(data) -> sse(log kd), refit(data, start) -> (log kd, nfev)) of the fit."""
    def wear_at(kd):
        return model_wear(geometry, load, kd, s, sarkar=sk, n_steps=n_steps, pressure=pressure)

    def make_sse(yy):
        # A trial kD that wears the spherical tip through is an impossible fit: a huge SSE
        # (finite, so the bracketing and brentq steps stay well defined).
        worn_through = 1e30 * (1.0 + float(yy @ yy))

        def sse(x):
            try:
                r = yy - wear_at(math.exp(x))
            except InputError:
                return worn_through
            return float(r @ r)
        return sse

    g1 = wear_at(1.0) if geometry.kind == "flat" else None

    def refit(yy, start) -> tuple[float, int]:
        """log kD minimising the SSE against data yy."""
        if g1 is not None:
            # Linear in kD (h = kD FN sigma(s)/A): least squares through the origin, exact.
            kd_lin = float(g1 @ yy) / float(g1 @ g1)
            if kd_lin <= 0:
                raise InputError("the measured wear does not grow with distance (least-squares kD <= 0)")
            return math.log(kd_lin), 1
        x, _, nf = _least_squares_logk(make_sse(yy), start)
        return x, nf

    return wear_at, make_sse, refit


def _profile_ci(sse, x_hat: float, sse_min: float, n: int, r1: float, inflation: float) -> tuple[float, float, str]:
    """(lo, hi, method) of the profile-likelihood 95 % interval (F(1, n-1) threshold, widened
    for lag-1 residual autocorrelation)."""
    from scipy.stats import f as f_dist

    fq = float(f_dist.ppf(0.95, 1, max(n - 1, 1)))
    threshold = sse_min * (1.0 + inflation * fq / max(n - 1, 1))
    xlo, xhi = _profile_interval(sse, x_hat, threshold)
    ci_method = "profile likelihood (F(1, n-1) threshold)"
    if inflation > 1.0:
        ci_method += f", widened x{inflation:.3g} for lag-1 residual autocorrelation {r1:.2f}"
    return math.exp(xlo), math.exp(xhi), ci_method


def _resolve_load(test: WearTest, load_n, warnings: list[str]) -> float:
    if load_n is None:
        if test.load_n is None:
            raise InputError("the data records no load: give {param}", param="load_n", value="N", spelled="load_n [N]")
        return require_positive("load from the file", test.load_n, "N")
    load = require_positive("load", load_n, "N")
    if test.load_n is not None and abs(load - test.load_n) > 0.02 * test.load_n:
        warnings.append(ParamText(f"{PARAM_SLOT} {load:g} N overrides the file's load {test.load_n:g} N", "load_n",
                                  spelled="load_n ="))
    return load


def _bootstrap_interval(refit, fitted, resid, x_hat, n_boot, seed, r1):
    """Moving-block bootstrap of the residuals (block ~ 3 correlation lengths), refit, percentiles."""
    n_boot = int(n_boot)
    if n_boot < 20:
        raise InputError(f"bootstrap needs at least 20 resamples, got {n_boot}")
    n = resid.size
    block = 1 if r1 < 0.05 else int(min(max(1, math.ceil(-3.0 / math.log(min(r1, 0.99)))), max(1, n // 4)))
    rng = np.random.default_rng(seed)
    centred = resid - resid.mean()
    ks = np.empty(n_boot)
    n_blocks = -(-n // block)
    for b in range(n_boot):
        starts = rng.integers(0, n - block + 1, size=n_blocks)
        idx = (starts[:, None] + np.arange(block)[None, :]).ravel()[:n]
        yb = fitted + centred[idx]
        try:
            xb, _ = refit(yb, math.exp(x_hat))
        except InputError:   # a resample without growing wear: kD -> 0 for that draw
            xb = -math.inf
        ks[b] = math.exp(xb)
    lo, hi = np.percentile(ks, [2.5, 97.5])
    if not lo > 0:
        raise InputError("bootstrap: over 2.5 % of the resamples show no wear growth; the data do not "
                         "determine kD (more data, or {param})", param="ci", value="profile")
    return float(lo), float(hi), block


def swept_states(test, geometry, load, kd, s, sk, n_steps, pressure, velocity_mm_s, warnings):
    """(SweptStates, extra): the (p, v) states a test swept (pressure from the unworn Hertz peak
    down to the GIWM mean pressure at its end, eq. 3.2 and 3.4; its recorded speeds) and the
    JSON facts of the sweep."""
    extra = {}
    if geometry.kind == "flat":
        p = load / geometry.area_mm2
        prange = (p, p)
    else:
        hz = sphere_on_flat(load, geometry.radius_mm, geometry.ec_mpa)
        curve = model_curve(geometry, load, kd, float(s.max()), sarkar=sk, n_steps=n_steps, pressure=pressure)
        p_end = float(np.asarray(curve.mean_pressure_mpa)[-1])
        prange = (min(p_end, hz.p_max_mpa), hz.p_max_mpa)
        extra.update(p_max_hertz_mpa=hz.p_max_mpa, p_mean_final_mpa=p_end,
                     contact_radius_final_mm=float(np.asarray(curve.contact_radius_mm)[-1]))
    vr = test.velocity_range_mm_s()
    if vr is None:
        if velocity_mm_s is None:
            raise InputError("the data records no sliding velocity: give {param} (needed for the "
                             "tested window)", param="velocity_mm_s", value="MM_S", spelled="velocity_mm_s")
        v = require_positive("velocity", velocity_mm_s, "mm/s")
        vr = (v, v)
        extra["velocity_source"] = "user"
    else:
        extra["velocity_source"] = "data (1st..99th percentile while sliding)"
        if velocity_mm_s is not None:
            v = require_positive("velocity", velocity_mm_s, "mm/s")
            if not vr[0] * 0.95 <= v <= vr[1] * 1.05:
                warnings.append(ParamText(f"{PARAM_SLOT} {v:g} mm/s ignored: the data records {vr[0]:.4g}..{vr[1]:.4g} mm/s",
                                          "velocity_mm_s", spelled="velocity_mm_s ="))
    return SweptStates(test.source or "test", prange, vr), extra
