"""A test campaign: several pin-on-disc tests fitted into one calibration (docs/calibration.md).

Each test is fitted on its own (``fit.fit_kd``, the single-file fit, unchanged), then

* the pooled kD: one kD for all tests, least squares on the tests' residuals each weighted by
  its own noise variance s_i^2 = SSE_i,min / (n_i - 1) x its autocorrelation inflation (the one
  ``fit_kd`` uses for its interval), so a noisy or oversampled test does not dominate;
* the dependence test: kD = k0 (p/p0)^a (v/v0)^b against a constant, a likelihood-ratio test.
  With known weights -2 ln(L_const / L_law) = chi2_const,min - chi2_law,min, asymptotically
  chi^2 with as many degrees of freedom as the law has identifiable exponents (a only when the
  tests differ in pressure, b only when they differ in speed; none: no test). p is a test's
  distance-averaged mean contact pressure (the GIWM's, eq. 3.4; FN/A for a flat pin), v its
  median recorded speed, p0 and v0 their geometric means over the tests. kD is constant within
  a test (the law is identified between tests).
* the chosen law: "power" when p < ``alpha`` (default 0.01), else "constant". The calibration's
  ``kd`` is the pooled kD either way (what a constant-kD consumer uses); ``kd_law`` carries the law.
* the pooled interval: the profile of chi2_const at chi2_min + chi2_0.95(1) x max(1, Q/(m-1)),
  Q = chi2_const,min - sum_i chi2_i,min the tests' heterogeneity (Cochran's Q, m tests): tests
  that disagree beyond their own noise widen it by their Birge ratio.
* a stated wear-measurement uncertainty per test (``wear_uncertainty_um``, e.g. the +-1 um of the
  Si3N4 rig, theory §3.4) is systematic within a test, so no fit sees it: it moves that test's kD by
  u / (h_end d ln h_end / d ln kD) (2 u / h_end for a worn sphere, h ~ sqrt(kD)), and the pooled
  interval adds the tests' independent systematic parts in quadrature (on log kD) to the profile's.
* the window: ``window.swept_window`` over the tests (the one policy).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lifepredict.errors import InputError
from lifepredict.calibration.fit import KdFit, _least_squares_logk, _profile_interval, model_curve, model_wear
from lifepredict.calibration.window import (DEFAULT_VELOCITY_TOLERANCE, VELOCITY_TOLERANCE_RULE, SweptStates,
                                            WearCalibration, swept_window)

#: The significance level at which the dependence test chooses the power law.
DEFAULT_ALPHA = 0.01
CHI2_95_1DF = 3.841458820694124   # chi^2_0.95 with 1 degree of freedom (scipy.stats.chi2.ppf(0.95, 1))


@dataclass(frozen=True)
class CampaignTest:
    """One ``[[test]]`` of a campaign TOML (keys as written there; None: from the file or not given)."""

    file: str
    label: str = ""
    load_n: float | None = None
    velocity_mm_s: float | None = None
    pin_radius_mm: float | None = None
    flat_area_mm2: float | None = None
    track_radius_mm: float | None = None
    pin_material: object = None
    disc_material: object = None
    environment: str = "unknown"
    trim: str | None = None
    format: str | None = None
    wear_uncertainty_um: float = 0.0


@dataclass(frozen=True)
class PowerLaw:
    """kD(p, v) = k0 (p/p0)^a (v/v0)^b [mm^2/N], p [MPa], v [mm/s] (a calibration's ``kd_law``)."""

    k0: float
    a: float
    b: float
    p0_mpa: float
    v0_mm_s: float

    def factor(self, pressure_mpa, velocity_mm_s):
        """kD(p, v) / k0."""
        return (np.asarray(pressure_mpa, float) / self.p0_mpa) ** self.a * \
            (np.asarray(velocity_mm_s, float) / self.v0_mm_s) ** self.b

    def kd(self, pressure_mpa, velocity_mm_s):
        return self.k0 * self.factor(pressure_mpa, velocity_mm_s)


def kd_law_of(calibration) -> PowerLaw | None:
    """The calibration's chosen kD(p, v) law (``law`` "power", ``kd_law``), or None (constant kD)."""
    d = calibration.extra.get("kd_law") if calibration.extra.get("law") == "power" else None
    if not d:
        return None
    try:
        return PowerLaw(float(d["k0"]), float(d["a"]), float(d["b"]), float(d["p0_mpa"]), float(d["v0_mm_s"]))
    except (KeyError, TypeError, ValueError):
        raise InputError("calibration.kd_law needs k0, a, b, p0_mpa, v0_mm_s (numbers)") from None


def _swept_pressure(fit: KdFit, kd_pool: float) -> tuple:
    """A test's swept pressure range under its own kD fit and under the pooled kD the calibration
    applies: a prediction of that very test with the calibration (pooled kD) wears it by a slightly
    different amount and must land inside (the Si3N4 200 mN test: 1.7415 MPa at the pooled kD against
    1.7416 MPa at its own), so the low edge is the lower of the two end pressures."""
    lo, hi = fit.calibration.extra["swept"]["pressure_mpa"]
    if fit.geometry.kind == "flat" or fit.distance_mm.size == 0:
        return (lo, hi)
    curve = model_curve(fit.geometry, fit.load_n, kd_pool, float(np.max(fit.distance_mm)), sarkar=fit.sarkar,
                        n_steps=fit.n_steps, pressure=fit.pressure)
    return (min(lo, float(np.asarray(curve.mean_pressure_mpa)[-1])), hi)


def require_constant_kd(calibration, path: str) -> None:
    """THE rule for a kD(p, v) law on a life path that integrates a constant kD only (``path``: what the
    user asked for): such a path refuses the calibration in one line instead of living the law on the
    constant pooled kD without a word. The shipped paths all integrate the law (the direct simulation, the
    [[duty]] bins, the FE flank wear, design's scaled and surrogate models, ``gears.surrogate_life``); this
    stays for any new one until it does."""
    if kd_law_of(calibration) is not None:
        raise InputError(f"{path} integrates a constant kD, and this calibration carries a kD(p, v) law "
                         "(law = \"power\"): use a path that integrates it (report, design)")


@dataclass
class CampaignFit:
    """Result of :func:`fit_campaign`: the calibration plus the per-test fits."""

    calibration: WearCalibration
    fits: list
    labels: list
    pooled_kd: float
    pooled_ci95: tuple
    statistic: float | None
    p_value: float | None
    law: str
    law_params: dict | None
    info: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return self.calibration.to_dict()


def _weights(fit: KdFit) -> float:
    """s_i^2: the test's noise variance from its own best fit, times its AR(1) inflation."""
    n = fit.distance_mm.size
    sse = float(((fit.wear_mm - fit.fitted_mm) ** 2).sum())
    return max(sse / max(n - 1, 1), 1e-30) * fit.ci_inflation


def _test_pressure(fit: KdFit) -> float:
    """The test's distance-averaged mean contact pressure [MPa] at its fitted kD (eq. 3.4)."""
    g = fit.geometry
    if g.kind == "flat":
        return fit.load_n / g.area_mm2
    c = model_curve(g, fit.load_n, fit.kd, float(fit.distance_mm.max()), sarkar=fit.sarkar, n_steps=fit.n_steps,
                    pressure=fit.pressure)
    s, p = np.asarray(c.distance_mm, float), np.asarray(c.mean_pressure_mpa, float)
    return float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(s)) / (s[-1] - s[0]))


def _chi2_terms(fits, weights):
    """[chi2_i(log kD)]: each test's weighted SSE as a function of its log kD."""
    terms = []
    for f, w in zip(fits, weights):
        def chi2(x, f=f, w=w):
            try:
                r = f.wear_mm - model_wear(f.geometry, f.load_n, math.exp(x), f.distance_mm, sarkar=f.sarkar,
                                           n_steps=f.n_steps, pressure=f.pressure)
            except InputError:      # worn through: an impossible kD
                return 1e30
            return float(r @ r) / w
        terms.append(chi2)
    return terms


def _design(pressures, speeds):
    """(X, names): the law's design matrix on log(p/p0), log(v/v0), identifiable columns only."""
    lp = np.log(pressures)
    lv = np.log(speeds)
    cols, names = [np.ones(lp.size)], ["log_k0"]
    for x, name in ((lp - lp.mean(), "a"), (lv - lv.mean(), "b")):
        if np.ptp(x) > 1e-9 and np.linalg.matrix_rank(np.column_stack(cols + [x]), tol=1e-9) == len(cols) + 1:
            cols.append(x)
            names.append(name)
    return np.column_stack(cols), names


def _fit_law(terms, fits, X):
    """theta minimising sum_i chi2_i(X_i theta) (Gauss-Newton on the stacked weighted residuals)."""
    from scipy.optimize import least_squares

    xhat = np.log([f.kd for f in fits])
    se = np.array([max(math.log(f.kd_ci95[1] / f.kd_ci95[0]) / (2 * 1.96), 1e-6) for f in fits])
    wls = X / se[:, None]
    theta0 = np.linalg.lstsq(wls, xhat / se, rcond=None)[0]
    res = least_squares(lambda th: np.sqrt([max(t(x), 0.0) for t, x in zip(terms, X @ th)]), theta0,
                        x_scale=np.maximum(np.abs(theta0), 0.1), xtol=1e-12, ftol=1e-12, gtol=1e-12)
    # sqrt of each test's chi2 is a residual whose sum of squares is the objective
    return res.x, float(sum(t(x) for t, x in zip(terms, X @ res.x)))


def _median_speed(fit: KdFit) -> float:
    sw = fit.calibration.extra["swept"]["velocity_mm_s"]
    return math.sqrt(sw[0] * sw[1])


def _systematic_rel(fit: KdFit, u_mm: float) -> float:
    """The relative kD error of a systematic wear error u [mm] at the end of the test."""
    if not u_mm:
        return 0.0
    s_end = fit.distance_mm[-1:]
    h = [float(model_wear(fit.geometry, fit.load_n, fit.kd * f, s_end, sarkar=fit.sarkar, n_steps=fit.n_steps,
                          pressure=fit.pressure)[-1]) for f in (1.0 - 1e-4, 1.0 + 1e-4)]
    sens = math.log(h[1] / h[0]) / math.log((1.0 + 1e-4) / (1.0 - 1e-4))     # d ln h_end / d ln kD
    return u_mm / (0.5 * (h[0] + h[1]) * sens)


def fit_campaign(fits: list[KdFit], labels: list[str], *, velocity_tolerance: float = DEFAULT_VELOCITY_TOLERANCE,
                 alpha: float = DEFAULT_ALPHA, source: str = "", materials: dict | None = None,
                 wear_uncertainty_mm=None, notes=(), campaign: str = "") -> CampaignFit:
    """The campaign calibration from per-test ``fit_kd`` results (see the module text).

    ``materials``: pin_material, disc_material, environment to record (one pair for all tests);
    ``wear_uncertainty_mm``: per test, a systematic wear uncertainty [mm] (0: none stated);
    ``notes``: warnings the campaign states about itself (copied into the calibration)."""
    from scipy.stats import chi2 as chi2_dist

    if len(fits) < 1:
        raise InputError("a campaign needs at least one test")
    if not 0.0 < alpha < 1.0:
        raise InputError(f"alpha must be in (0, 1), got {alpha!r}")
    weights = [_weights(f) for f in fits]
    terms = _chi2_terms(fits, weights)
    own = [t(math.log(f.kd)) for t, f in zip(terms, fits)]

    def chi2_const(x):
        return sum(t(x) for t in terms)

    start = math.exp(float(np.average(np.log([f.kd for f in fits]), weights=[1.0 / w for w in weights])))
    x_pool, _, _ = _least_squares_logk(chi2_const, start)
    c_min = chi2_const(x_pool)
    m = len(fits)
    q = max(c_min - sum(own), 0.0)
    birge = max(1.0, q / (m - 1)) if m > 1 else 1.0
    lo, hi = _profile_interval(chi2_const, x_pool, c_min + CHI2_95_1DF * birge)
    rel = [_systematic_rel(f, u) for f, u in zip(fits, wear_uncertainty_mm or [0.0] * m)]
    sys_se = 1.0 / math.sqrt(sum(1.0 / r**2 for r in rel)) if all(r > 0 for r in rel) else 0.0
    if sys_se > 0:   # profile (statistical) and systematic half-widths in quadrature, on log kD
        lo = x_pool - math.hypot(x_pool - lo, 1.96 * sys_se)
        hi = x_pool + math.hypot(hi - x_pool, 1.96 * sys_se)
    kd_pool = math.exp(x_pool)
    pressures = np.array([_test_pressure(f) for f in fits])
    speeds = np.array([_median_speed(f) for f in fits])
    X, names = _design(pressures, speeds)
    p0, v0 = float(np.exp(np.log(pressures).mean())), float(np.exp(np.log(speeds).mean()))
    df = X.shape[1] - 1
    stat = p_value = None
    law, law_params = "constant", None
    fitted_law = None
    if df > 0:
        theta, c_law = _fit_law(terms, fits, X)
        stat = max(c_min - c_law, 0.0)
        p_value = float(chi2_dist.sf(stat, df))
        par = dict(zip(names, theta))
        fitted_law = {"k0": float(math.exp(par["log_k0"])), "a": float(par.get("a", 0.0)),
                      "b": float(par.get("b", 0.0)), "p0_mpa": p0, "v0_mm_s": v0, "chi2_min": c_law}
        if p_value < alpha:
            law, law_params = "power", fitted_law
    window = swept_window([SweptStates(lab, _swept_pressure(f, kd_pool), tuple(f.calibration.extra["swept"]["velocity_mm_s"]))
                           for f, lab in zip(fits, labels)], velocity_tolerance)
    cal = _calibration(fits, labels, weights, kd_pool, (math.exp(lo), math.exp(hi)), birge, q, window, stat, df,
                       p_value, alpha, law, law_params, fitted_law, pressures, speeds, velocity_tolerance, source,
                       materials or {})
    cal.extra["pooled"]["systematic_rel_se"] = sys_se
    cal.extra["campaign"] = campaign or source
    for t, r in zip(cal.extra["tests"], rel):
        t["systematic_rel"] = r
    if sys_se > 0:
        cal.ci_method += f", with the stated wear uncertainty (systematic, {100 * sys_se:.3g} % on kD) in quadrature"
    cal.warnings[:0] = [str(n) for n in notes]
    return CampaignFit(cal, fits, labels, kd_pool, (math.exp(lo), math.exp(hi)), stat, p_value, law, law_params,
                       {"chi2_const_min": c_min, "heterogeneity_q": q})


def _calibration(fits, labels, weights, kd, ci, birge, q, window, stat, df, p_value, alpha, law, law_params,
                 fitted_law, pressures, speeds, velocity_tolerance, source, materials) -> WearCalibration:
    """The campaign's WearCalibration (the JSON of ``lifepredict fit`` with several tests)."""
    n = int(sum(f.distance_mm.size for f in fits))
    sse = sum(float(((f.wear_mm - model_wear(f.geometry, f.load_n, kd, f.distance_mm, sarkar=f.sarkar,
                                                n_steps=f.n_steps, pressure=f.pressure)) ** 2).sum()) for f in fits)
    tests = []
    for f, lab, w, p, v in zip(fits, labels, weights, pressures, speeds):
        c = f.calibration
        tests.append({"label": lab, "source": c.source, "load_n": f.load_n, "velocity_mm_s": float(v),
                      "test_pressure_mpa": float(p), "kd": c.kd, "kd_ci95": list(c.kd_ci95), "ci_method": c.ci_method,
                      "rmse_mm": c.rmse_mm, "n_points": c.n_points, "noise_variance_mm2": w,
                      "geometry": f.geometry.to_dict(), "swept": c.extra["swept"], "window": c.window.to_dict(),
                      "warnings": [str(x) for x in c.warnings]})
    warnings = []
    if law == "power":
        warnings.append(f"kD depends on the test conditions: kD = {law_params['k0']:.4g} (p/{law_params['p0_mpa']:.4g} "
                        f"MPa)^{law_params['a']:.3g} (v/{law_params['v0_mm_s']:.4g} mm/s)^{law_params['b']:.3g} "
                        f"(likelihood ratio {stat:.4g}, p = {p_value:.3g}); report integrates it along the flank on the "
                        "direct simulation (the gear surrogate is not used); kd is the pooled constant, which the FE "
                        "flank wear (--fe) uses")
    if birge > 1.0:
        warnings.append(f"the tests disagree beyond their own noise (Q = {q:.4g} on {len(fits) - 1} df): the pooled "
                        f"interval is widened x{math.sqrt(birge):.3g} (Birge ratio)")
    dep = {"method": "likelihood ratio, kD = k0 (p/p0)^a (v/v0)^b against constant, chi^2(df)",
           "statistic": stat, "df": int(df), "p_value": p_value, "alpha": alpha, "power_fit": fitted_law}
    if df == 0:
        dep["note"] = "all tests at one pressure and one speed: no dependence can be tested"
    models = sorted({f.calibration.model for f in fits})
    extra = {"tests": tests, "law": law, "kd_law": law_params, "dependence_test": dep,
             "pooled": {"kd": kd, "kd_ci95": list(ci), "birge_ratio": birge, "heterogeneity_q": q},
             "velocity_tolerance": float(velocity_tolerance), "window_rule": VELOCITY_TOLERANCE_RULE,
             "campaign": source, **materials}
    return WearCalibration(kd=kd, kd_ci95=ci, window=window, model=models[0] if len(models) == 1 else "archard",
                           rmse_mm=math.sqrt(sse / n), n_points=n, warnings=warnings,
                           ci_method=f"pooled profile likelihood over {len(fits)} tests (chi^2_0.95(1) x Birge ratio)",
                           load_n=fits[0].load_n if len({f.load_n for f in fits}) == 1 else None,
                           source=source or ", ".join(labels), extra=extra)


# --------------------------------------------------------------------------- the campaign TOML
def _test_schema():
    from lifepredict.schema import CASE_RANGES, Key

    return {"file": Key("string", required=True), "label": Key("string"), "load_n": CASE_RANGES["load_n"],
            "velocity_mm_s": CASE_RANGES["velocity_mm_s"], "pin_radius_mm": CASE_RANGES["radius_mm"],
            "flat_area_mm2": CASE_RANGES["area_mm2"], "track_radius_mm": Key("number", "mm", 0.0, 1e4, lo_open=True),
            "pin_material": Key("material"), "disc_material": Key("material"), "environment": Key("string"),
            "trim": Key("any"), "format": Key("string", choices=("csv", "te67")),
            "wear_uncertainty_um": Key("number", "um", 0.0, 1e4)}


def read_campaign(path) -> tuple[list[CampaignTest], dict]:
    """([CampaignTest], options) of a campaign TOML: ``[[test]]`` tables (keys of ``CampaignTest``),
    top-level keys as defaults for every test, plus ``velocity_tolerance`` and ``alpha``. Files
    relative to the TOML's folder."""
    from lifepredict.schema import Key, check_table, load_toml

    p = Path(path)
    raw = load_toml(p, "campaign file")
    schema = _test_schema()
    opts_schema = {"velocity_tolerance": Key("number", "", 1.0, None), "alpha": Key("number", "", 0.0, 1.0,
                                                                                      lo_open=True, hi_open=True),
                   "source": Key("string"), "notes": Key("any"), "test": Key("any")}
    defaults = {k: v for k, v in raw.items() if k in schema and k != "file"}
    opts = check_table(p.name, {k: v for k, v in raw.items() if k not in defaults}, opts_schema)
    tests_raw = raw.get("test")
    if not isinstance(tests_raw, list) or not tests_raw or not all(isinstance(t, dict) for t in tests_raw):
        raise InputError(f"{p.name}: a campaign lists its tests as [[test]] tables (file, load_n, velocity_mm_s, "
                         "pin_radius_mm or flat_area_mm2, pin_material, disc_material, ...)")
    tests = []
    for i, t in enumerate(tests_raw):
        d = check_table(f"{p.name}: test {i + 1}", {**defaults, **t}, schema)
        f = Path(d["file"])
        d["file"] = str(f if f.is_absolute() else p.parent / f)
        d.setdefault("label", f.stem)
        if d.get("trim") is not None:
            d["trim"] = str(d["trim"])
        tests.append(CampaignTest(**d))
    notes = opts.get("notes", [])
    if not (isinstance(notes, list) and all(isinstance(n, str) for n in notes)):
        raise InputError(f"{p.name}: notes must be a list of strings")
    return tests, {k: v for k, v in opts.items() if k != "test"}


def _material(rec, role: str):
    from lifepredict.physics.materials import Material, get_material

    if rec is None:
        return None
    if isinstance(rec, dict):
        return Material(role, float(rec["e_mpa"]), float(rec["nu"]))
    return get_material(rec)


def fit_test(t: CampaignTest, **fit_kwargs) -> KdFit:
    """One test of a campaign: read, trim, fit (``fit.fit_kd``, the single-file fit)."""
    from lifepredict.calibration.fit import fit_kd
    from lifepredict.calibration.readers import read_test, trim_run_in
    from lifepredict.physics.materials import effective_modulus_mpa

    test = read_test(t.file, t.format)
    if t.trim is not None:
        test = trim_run_in(test, t.trim)
    if t.flat_area_mm2 is not None:
        geom = {"flat_pin_area_mm2": t.flat_area_mm2}
    else:
        pin, disc = _material(t.pin_material, "pin"), _material(t.disc_material, "disc")
        if t.pin_radius_mm is None or pin is None or disc is None:
            raise InputError(f"test {t.label}: a spherical pin needs pin_radius_mm, pin_material and disc_material "
                             "(or give flat_area_mm2 for a flat pin)")
        geom = {"radius_mm": t.pin_radius_mm, "ec_mpa": effective_modulus_mpa(pin, disc)}
    return fit_kd(test, load_n=t.load_n, velocity_mm_s=t.velocity_mm_s, **geom, **fit_kwargs)


def campaign_materials(tests: list[CampaignTest]) -> dict:
    """pin_material, disc_material, environment of the campaign: one pair and one environment for
    all tests (a kD pooled over two material pairs belongs to neither; refused, naming both)."""
    from lifepredict.calibration.materials import material_record, pair_text, same_material

    recs = [(material_record(_material(t.pin_material, "pin")), material_record(_material(t.disc_material, "disc")))
            for t in tests]
    first = recs[0]
    for t, r in zip(tests, recs):
        for a, b in zip(r, first):
            if (a is None) != (b is None) or (a is not None and not same_material(a, b)):
                raise InputError(f"test {t.label} was run on {pair_text(*r) if None not in r else 'unrecorded materials'}"
                                 f", test {tests[0].label} on {pair_text(*first) if None not in first else 'unrecorded'}: "
                                 "one campaign, one material pair")
    envs = sorted({str(t.environment).strip() or "unknown" for t in tests})
    if len(envs) > 1:
        raise InputError(f"the tests were run in different environments ({'; '.join(envs)}): one campaign, one environment")
    return {"pin_material": first[0], "disc_material": first[1], "environment": envs[0]}


def run_campaign(tests: list[CampaignTest], *, velocity_tolerance: float = DEFAULT_VELOCITY_TOLERANCE,
                 alpha: float = DEFAULT_ALPHA, source: str = "", notes=(), campaign: str = "",
                 **fit_kwargs) -> CampaignFit:
    """Fit every test of a campaign and combine them (:func:`fit_campaign`)."""
    materials = campaign_materials(tests)
    fits = [fit_test(t, velocity_tolerance=velocity_tolerance, **fit_kwargs) for t in tests]
    unc = [t.wear_uncertainty_um * 1e-3 for t in tests]
    for f, t in zip(fits, tests):
        f.calibration.extra.update(pin_material=materials["pin_material"], disc_material=materials["disc_material"],
                                   environment=materials["environment"])
    return fit_campaign(fits, [t.label for t in tests], velocity_tolerance=velocity_tolerance, alpha=alpha,
                        source=source, materials=materials, wear_uncertainty_mm=unc, notes=notes,
                        campaign=campaign)
