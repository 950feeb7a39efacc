"""Multi-fidelity wear surrogate: closed form times a learned, physically bounded correction.

Prediction of the pin's maximum linear wear depth hw at sliding distance s:

    hw = h_cf(s) * r,    log r = GP(log10 zeta, log10 lambda, mu)

* ``h_cf`` is the rigid Kauzlarich & Williams closed form (theory §3.3) on the spherical cap
  that the GIWM uses (eq. 3.6b, a^2 = 2 RP h - h^2): the worn cap volume
  pi (RP h^2 - h^3/3) equals kD_eff FN s. For h << RP it is eq. 3.14,
  h = sqrt(FN kD s / (pi RP)). kD_eff is Sarkar's (eq. 2.36).
* ``r`` is the elastic correction learned by a Gaussian process (``surrogate.gp``: fitted by
  scikit-learn, stored and evaluated as numpy arrays) from the simulator's runs, on the
  physics-based features zeta = Pi_s^1.5 / sqrt(lambda) and the load group
  lambda = FN/(Ec RP^2). zeta is the ratio of the elastic displacement (eq. 3.3) to the
  wear depth: with a^2 ~ 2 RP h and h ~ eq. 3.14,
  he/h_cf = pi^0.75/(2 sqrt 2) * zeta, and the GIWM gives r ~ 1 - 2 he/h_cf as zeta -> 0.
* Extrapolation in cycles (Pi_s below the trained minimum, i.e. longer sliding): the
  correction must vanish like zeta (leading order above), so log r is carried from the
  training boundary as log r_b (zeta/zeta_b)^p with p between the GP's local exponent at
  the boundary and the asymptotic 1; the band spans both exponents plus the boundary's
  GP band. The long-run limit is the closed form itself.
* An FE-trained model's friction feature is gapped at mu = 0+ (``FE_MODEL_GAP``: the FE is
  axisymmetric at mu = 0 and 3D above), and its band is calibrated per family by
  leave-one-run-out cross-validation (``band_scale_``, ``_case_cv_band_scale``).

Every fitted model carries its training envelope (Pi_s, lambda, mu, geometry, kD ratio)
and, optionally, the calibration window (contact pressure, sliding velocity, checked with
lifepredict.calibration.window.OperatingWindow). Queries outside are refused with OutOfWindowError
naming the variable and range, unless extrapolation is allowed; then they are flagged.
"""
from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field

import numpy as np

from lifepredict.errors import InputError, require_array
from lifepredict.physics.hertz import sphere_on_flat
from lifepredict.calibration.window import OperatingWindow, refuse_or_flag

from lifepredict.physics.criterion import pi_s
from surrogate.doe import load_group, sarkar_kd
from surrogate.gp import EstimatorParams, FittedGP, fit_gp

INPUT_COLUMNS = ("load_n", "radius_mm", "ec_mpa", "kd", "friction", "distance_mm")
FEATURE_NAMES = ("log10_zeta", "log10_load_group", "friction")

# Coefficient of the leading elastic term: he/h_cf = ELASTIC_RATIO * zeta (see module doc).
ELASTIC_RATIO = math.pi ** 0.75 / (2.0 * math.sqrt(2.0))


def _float_arrays(*values):
    """The values as float arrays of one shape (broadcast only where the shapes differ)."""
    arrs = [np.asarray(v, dtype=float) for v in values]
    shape = arrs[0].shape
    if all(a.shape == shape for a in arrs):
        return arrs
    return np.broadcast_arrays(*arrs)


def closed_form_depth_mm(load_n, radius_mm, kd_eff, distance_mm):
    """Rigid-pin wear depth [mm]: pi (R h^2 - h^3/3) = kD FN s (cap of eq. 3.6b; eq. 3.14 for h << R).

    Raises InputError where the worn volume exceeds the hemisphere (h > R): the pin is no
    longer a spherical cap and neither the GIWM nor this closed form applies.
    """
    f, r, k, s = _float_arrays(load_n, radius_mm, kd_eff, distance_mm)
    q = k * f * s / math.pi  # R h^2 - h^3/3
    r3 = r**3
    if (q > 2.0 * r3 / 3.0).any():
        raise InputError("the worn depth would exceed the pin radius (worn volume beyond the hemisphere): "
                         "the spherical-cap wear model no longer applies")
    # The cubic h^3 - 3 R h^2 + 3 q = 0 has its root in [0, R] at h = R (1 - 2 cos((phi - 2 pi)/3)),
    # cos phi = 3 q / (2 R^3) - 1 (trigonometric solution). For shallow wear that form cancels
    # (h << R), so there the start is eq. 3.14 with the cap's first-order excess,
    # sqrt(q/R) (1 + h/(6R)), accurate to O((h/R)^2). Two Newton steps on the convex f then
    # reach round-off from either start (quadratic convergence), without a loop to test for it.
    x = q / r3
    shallow = x < 1e-6
    # Each start is only evaluated where some row needs it (one-point queries take one branch).
    all_shallow = bool(shallow.all())
    if all_shallow or shallow.any():
        h_kw = np.sqrt(q / r)
        h = h_kw * (1.0 + h_kw / (6.0 * r))
    if not all_shallow:
        phi = np.arccos(np.minimum(np.maximum(1.5 * x - 1.0, -1.0), 1.0))  # clip to [-1, 1]
        h_trig = r * (1.0 - 2.0 * np.cos((phi - 2.0 * math.pi) / 3.0))
        h = np.where(shallow, h, h_trig) if shallow.any() else h_trig
    r2 = 2.0 * r
    for _ in range(2):
        dfh = r2 * h - h * h
        pos = dfh > 0
        if pos.all():  # the usual case: no row to hold
            h = h - (r * h * h - h**3 / 3.0 - q) / dfh
        else:
            h = np.where(pos, h - (r * h * h - h**3 / 3.0 - q) / np.where(pos, dfh, 1.0), h)
    return h


def mean_pressure_from_wear_mpa(load_n, radius_mm, ec_mpa, wear_depth_mm):
    """Mean contact pressure FN/(pi a^2) of the worn pin, with a and he coupled as in the GIWM.

    eq. 3.6: a^2 = 2 R h - h^2, h = hw + he, he = FN/(2 Ec a) (eq. 3.3). Solved by a
    vectorised Newton iteration on a, started from the rigid cap plus the Hertz radius.
    """
    f, r, e, hw = _float_arrays(load_n, radius_mm, ec_mpa, wear_depth_mm)
    a0 = (3.0 * f * r / (4.0 * e)) ** (1.0 / 3.0)
    r2, e2 = 2.0 * r, 2.0 * e  # loop constants (the same products the formulas below form first)
    a = np.sqrt(np.maximum(r2 * hw - hw * hw, 0.0) + a0 * a0)
    for _ in range(60):
        he = f / (e2 * a)
        h = hw + he
        g = a * a - r2 * h + h * h
        # dh/da = -he/a; dg = 2a + (2h - 2R) dh, written with the negation folded in (exact)
        dg = 2.0 * a - (2.0 * h - r2) * (he / a)
        step = g / dg
        a = np.maximum(a - step, 0.5 * a)
        if (np.abs(step) <= 1e-13 * a).all():
            break
    return f / (math.pi * a * a)


def _as_inputs(X) -> np.ndarray:
    """X as an (n, 6) float array in INPUT_COLUMNS order (DataFrame columns by name)."""
    if hasattr(X, "columns"):
        missing = [c for c in INPUT_COLUMNS if c not in X.columns]
        if missing:
            raise InputError(f"surrogate inputs lack columns {missing}; need {list(INPUT_COLUMNS)}")
        X = X[list(INPUT_COLUMNS)].to_numpy(dtype=float)
    a = require_array("surrogate inputs", X)
    if a.ndim != 2 or a.shape[1] != len(INPUT_COLUMNS):
        raise InputError(f"surrogate inputs must have shape (n, {len(INPUT_COLUMNS)}): {list(INPUT_COLUMNS)}")
    lowest = a.min(axis=0)  # one reduction (finite: require_array checked)
    for j, name in enumerate(INPUT_COLUMNS):
        bad = lowest[j] < 0 if name == "friction" else lowest[j] <= 0
        if bad:
            raise InputError(f"{name} must be {'>= 0' if name == 'friction' else '> 0'} everywhere")
    return a


def dimensionless(X) -> dict:
    """Pi_s, lambda, zeta, mu and the closed-form depth for each input row."""
    a = _as_inputs(X)
    load, radius, ec, kd, mu, s = a.T
    kd_eff = sarkar_kd(kd, mu)
    ps = pi_s(load, radius, ec, kd_eff, s)
    lam = load_group(load, radius, ec)
    return {"pi_s": ps, "load_group": lam, "friction": mu, "zeta": ps**1.5 / np.sqrt(lam),
            "h_cf": closed_form_depth_mm(load, radius, kd_eff, s), "load_n": load, "radius_mm": radius,
            "ec_mpa": ec}


# Friction feature of an FE-trained model: mu, shifted by FE_MODEL_GAP where mu > 0. The FE
# simulator changes model at mu = 0+ (axisymmetric at 0, the 3D half model above, fem.wear_scenes):
# two discretisations of one problem, 0.1-3 % apart in wear depth (docs/surrogate.md). Without
# the gap the GP must put that step between mu = 0 and the first frictional case and gets the
# 3D runs near mu = 0 wrong by the step; with it the frictionless cases sit one unit away from
# the 3D ones and each family is learned in its own range (mu > 0 queries answer as the 3D FE).
FE_MODEL_GAP = 1.0


def _features(zeta, lam, mu, gap: float = 0.0) -> np.ndarray:
    Z = np.empty((np.size(zeta), 3))
    np.log10(zeta, out=Z[:, 0])
    np.log10(lam, out=Z[:, 1])
    Z[:, 2] = mu
    if gap:
        Z[:, 2] += gap * (Z[:, 2] > 0)
    return Z


@dataclass
class SurrogatePrediction:
    """Wear depth of the pin [mm] at each query point with its band, and the window verdict."""

    cycles: np.ndarray
    distance_mm: np.ndarray
    wear_depth_mm: np.ndarray
    wear_depth_lo_mm: np.ndarray
    wear_depth_hi_mm: np.ndarray
    mean_pressure_mpa: np.ndarray
    pi_s: np.ndarray
    extrapolated: np.ndarray
    in_window: bool
    warnings: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"cycles": self.cycles, "wear_depth_mm": self.wear_depth_mm,
                "wear_depth_lo_mm": self.wear_depth_lo_mm, "wear_depth_hi_mm": self.wear_depth_hi_mm,
                "in_window": bool(self.in_window), "warnings": list(self.warnings),
                "distance_mm": self.distance_mm, "mean_pressure_mpa": self.mean_pressure_mpa,
                "pi_s": self.pi_s, "extrapolated": self.extrapolated}


class WearSurrogate(EstimatorParams):
    """Pin wear depth vs sliding distance: closed form x GP correction, with envelope guard.

    Parameters
    ----------
    band_sigma : half width of the band in GP standard deviations (2 ~ 95 %).
    n_restarts_optimizer, random_state : passed to ``surrogate.gp.fit_gp`` (sklearn's optimiser).
    allow_extrapolation : if False (default) ``predict`` refuses inputs outside the envelope.
    calibration_window : OperatingWindow.to_dict() of the kD calibration tests, or None;
        ``query`` checks contact pressure and sliding velocity against it.
    geometry, kd_ratio_range : what the training data covered (set from the dataset by
        ``fit_table``; the GIWM twin is a sphere on a hard disc).
    simulator : name of the simulator the training data came from ("giwm" / "fe").

    ``fit(X, y)``: X has INPUT_COLUMNS (load_n, radius_mm, ec_mpa, kd, friction,
    distance_mm), y is the pin's maximum linear wear depth [mm].

    Fitted GPs (``gp_``, ``gp_low_``) are :class:`surrogate.gp.FittedGP`: numpy arrays, so a
    saved model loads and predicts without scikit-learn. The scikit-learn estimator protocol
    (get_params, set_params, clone, score) comes from :class:`surrogate.gp.EstimatorParams`.
    """

    def __init__(self, band_sigma=2.0, n_restarts_optimizer=1, random_state=0, allow_extrapolation=False,
                 calibration_window=None, geometry=("sphere",), kd_ratio_range=(0.0, 0.0), simulator="giwm",
                 pressure="mean"):
        self.band_sigma = band_sigma
        self.n_restarts_optimizer = n_restarts_optimizer
        self.random_state = random_state
        self.allow_extrapolation = allow_extrapolation
        self.calibration_window = calibration_window
        self.geometry = geometry
        self.kd_ratio_range = kd_ratio_range
        self.simulator = simulator
        self.pressure = pressure

    # ---- fitting -------------------------------------------------------------------
    def _fit_gp(self, Z, target) -> FittedGP:
        """A Matern 5/2 ARD GP on standardised features and target (``surrogate.gp.fit_gp``)."""
        return fit_gp(Z, target, n_restarts_optimizer=self.n_restarts_optimizer, random_state=self.random_state)

    def fit(self, X, y, low_fidelity=None):
        """Fit log(y / h_cf) (see module doc). ``low_fidelity=(X_lo, y_lo)``: runs of a cheaper
        simulator (the GIWM twin) on the same inputs; then a GP is fitted to log(y_lo / h_cf)
        and a second GP to the high-fidelity residual log(y / y_lo) (multi-fidelity: the FE/GIWM
        ratio is learned), and the prediction is their sum (variances add)."""
        d = dimensionless(X)
        hw = require_array("wear depth", y, positive=True).ravel()
        if hw.size != d["zeta"].size:
            raise InputError(f"X has {d['zeta'].size} rows but y has {hw.size}")
        if self.calibration_window is not None:
            OperatingWindow.from_dict(self.calibration_window)  # validate early
        # the model-change gap of the friction feature (FE_MODEL_GAP), for FE training data only
        self.friction_gap_ = FE_MODEL_GAP if self.simulator == "fe" else 0.0
        Z = _features(d["zeta"], d["load_group"], d["friction"], self.friction_gap_)
        target = np.log(hw / d["h_cf"])
        self.gp_low_ = None
        self.low_fidelity_ = None
        if low_fidelity is not None:
            X_lo, y_lo = low_fidelity
            d_lo = dimensionless(X_lo)
            h_lo = require_array("low-fidelity wear depth", y_lo, positive=True).ravel()
            if h_lo.size != d_lo["zeta"].size:
                raise InputError(f"low-fidelity X has {d_lo['zeta'].size} rows but y has {h_lo.size}")
            Z_lo = _features(d_lo["zeta"], d_lo["load_group"], d_lo["friction"], self.friction_gap_)
            self.gp_low_ = self._fit_gp(Z_lo, np.log(h_lo / d_lo["h_cf"]))
            target = target - self.gp_low_.predict(Z, return_std=False)[0]
            a_lo = _as_inputs(X_lo)
            hl = hashlib.sha256(np.ascontiguousarray(a_lo).tobytes())
            hl.update(np.ascontiguousarray(h_lo).tobytes())
            self.low_fidelity_ = {"n_points": int(h_lo.size), "training_hash": hl.hexdigest()[:20],
                                  "pi_s": [float(d_lo["pi_s"].min()), float(d_lo["pi_s"].max())],
                                  "load_group": [float(d_lo["load_group"].min()), float(d_lo["load_group"].max())]}
        self.gp_ = self._fit_gp(Z, target)
        self.band_scale_ = self._case_cv_band_scale(self.gp_, _as_inputs(X)[:, :5], self.friction_gap_ > 0)
        self.envelope_ = {
            "pi_s": [float(d["pi_s"].min()), float(d["pi_s"].max())],
            "load_group": [float(d["load_group"].min()), float(d["load_group"].max())],
            "friction": [float(d["friction"].min()), float(d["friction"].max())],
            "geometry": [str(g) for g in self.geometry],
            "kd_ratio": [float(self.kd_ratio_range[0]), float(self.kd_ratio_range[1])],
        }
        a = _as_inputs(X)
        h = hashlib.sha256(np.ascontiguousarray(a).tobytes())
        h.update(np.ascontiguousarray(hw).tobytes())
        if self.low_fidelity_ is not None:
            h.update(self.low_fidelity_["training_hash"].encode())
        self.training_hash_ = h.hexdigest()[:20]
        self.n_training_points_ = int(hw.size)
        self.n_features_in_ = len(INPUT_COLUMNS)
        return self

    @staticmethod
    def _case_cv_band_scale(gp, case_inputs, by_family=False) -> tuple[float, float]:
        """Factors (>= 1) on the GP's standard deviation from leave-one-case-out cross-validation:
        (frictionless rows, frictional rows); one pooled factor for both unless ``by_family`` (an
        FE-trained model, whose two families are two FE models: axisymmetric and 3D).

        The rows of one simulator run (same load, radius, Ec, kD, mu) share its discretisation
        error (step control, re-mesh), a per-run offset that the i.i.d. white-noise term, fitted
        on the smooth rows within runs, underestimates: the band came out too narrow for runs the
        model never saw (82 % coverage of held-out 3D FE rows at 2 sigma). With the fitted kernel
        fixed, leaving run S out gives residuals [K^-1]_SS^-1 (K^-1 y)_S with covariance
        [K^-1]_SS^-1 in closed form (Rasmussen & Williams 2006 §5.4.2, by blocks); the RMS of
        the standardised residuals over a family's rows is how much wider its band must be to
        be calibrated on new runs (shipped model: 1.40 for the 3D rows, 0.48 -> 1 for the
        axisymmetric ones). Never narrower than the GP's own (factor >= 1).
        """
        from scipy.linalg import cho_solve

        n = gp.alpha.shape[0]
        _, groups = np.unique(case_inputs, axis=0, return_inverse=True)
        groups = np.ravel(groups)
        if n < 4 or groups.max() < 2:  # fewer than 3 runs: nothing to cross-validate on
            return (1.0, 1.0)
        k_inv = cho_solve((gp.L, True), np.eye(n), check_finite=False)
        z2 = {False: [], True: []}
        for g in range(groups.max() + 1):
            idx = np.flatnonzero(groups == g)
            a_inv = np.linalg.inv(k_inv[np.ix_(idx, idx)])
            r = a_inv @ gp.alpha[idx]
            z2[bool(by_family and case_inputs[idx[0], 4] > 0)].append(r * r / np.maximum(np.diag(a_inv), 1e-300))
        scale = {k: float(max(1.0, math.sqrt(np.mean(np.concatenate(v))))) if v else 1.0 for k, v in z2.items()}
        return (scale[False], scale[True] if by_family else scale[False])

    def fit_table(self, table, provenance: dict | None = None, low_table=None, low_provenance: dict | None = None):
        """Fit on a tidy training table from ``surrogate.dataset`` and keep its provenance.

        ``low_table``: a low-fidelity sweep (GIWM twin) for the multi-fidelity correction;
        its provenance is kept under ``provenance_["low_fidelity"]``.
        """
        if "kd_ratio" in table and table["kd_ratio"].nunique() > 1:
            raise InputError("the surrogate's features do not include the kD ratio: train on one kD ratio")
        geoms = tuple(sorted(set(map(str, table["geometry"])))) if "geometry" in table else ("sphere",)
        kdr = (float(table["kd_ratio"].min()), float(table["kd_ratio"].max())) if "kd_ratio" in table else (0.0, 0.0)
        self.set_params(geometry=geoms, kd_ratio_range=kdr)
        if provenance:
            self.set_params(simulator=provenance.get("simulator", self.simulator),
                            pressure=provenance.get("solver_settings", {}).get("pressure", self.pressure))
        low = None if low_table is None else (low_table[list(INPUT_COLUMNS)], low_table["wear_depth_mm"].to_numpy(float))
        self.fit(table[list(INPUT_COLUMNS)], table["wear_depth_mm"].to_numpy(float), low_fidelity=low)
        self.provenance_ = dict(provenance or {})
        if low_table is not None:
            self.provenance_["low_fidelity"] = dict(low_provenance or {})
        self.source_table_hash_ = str(self.provenance_.get("training_hash", ""))
        return self

    def _validate_loaded(self) -> None:
        """The loaded attributes the queries use (surrogate.loaded; surrogate.persist calls it)."""
        from surrogate.loaded import check_wear_surrogate

        check_wear_surrogate(self)

    # ---- envelope ----------------------------------------------------------------
    def envelope_violations(self, d: dict, geometry: str = "sphere", kd_ratio: float = 0.0) -> tuple[list, list]:
        """(violations, notes) of dimensionless inputs against the training envelope."""
        env = self.envelope_
        out, notes = [], []
        ps, lam, mu = d["pi_s"], d["load_group"], d["friction"]
        lo, hi = env["pi_s"]
        ps_min, ps_max = ps.min(), ps.max()
        if ps_max > hi * (1 + 1e-9):
            out.append(f"Pi_s {ps_max:.4g} is above the training envelope [{lo:.4g}, {hi:.4g}] "
                       "(elastic deformation dominates this early sliding: run the FE simulator)")
        if ps_min < lo * (1 - 1e-9):
            notes.append(f"Pi_s down to {ps_min:.4g} is below the trained minimum {lo:.4g}: longer "
                         "sliding than trained, elastic correction carried to the closed-form asymptote "
                         "(eq. 3.14) with a widened band")
        for key, label, vals in (("load_group", "load group FN/(Ec*RP^2)", lam), ("friction", "friction coefficient", mu)):
            lo, hi = env[key]
            span = max(abs(hi), 1e-300)
            vmin, vmax = vals.min(), vals.max()
            if vmin < lo - 1e-9 * span or vmax > hi + 1e-9 * span:
                out.append(f"{label} {vmin:.4g}..{vmax:.4g} is outside the training envelope "
                           f"[{lo:.4g}, {hi:.4g}]")
        if geometry not in env["geometry"]:
            out.append(f"geometry {geometry!r} is outside the training envelope {env['geometry']}")
        lo, hi = env["kd_ratio"]
        if not (lo - 1e-12 <= kd_ratio <= hi + 1e-12):
            out.append(f"kD ratio {kd_ratio:.4g} is outside the training envelope [{lo:.4g}, {hi:.4g}]")
        return out, notes

    # ---- prediction --------------------------------------------------------------
    def _gp(self, low: bool = False) -> FittedGP:
        """The main or the low-fidelity GP (stored by ``fit``)."""
        gp = getattr(self, "gp_low_" if low else "gp_", None)
        if isinstance(gp, FittedGP):
            return gp
        if gp is not None:  # not reachable through load_model (the allow-list refuses such files)
            raise InputError("this surrogate holds a scikit-learn GP object (an older lifepredict's format); "
                             "convert it with surrogate.persist.convert_legacy_file or rebuild it with "
                             "'lifepredict surrogate build'")
        raise InputError("the surrogate is not fitted: call fit or fit_table first")

    def _log_correction(self, zeta, lam, mu, with_std=True):
        """Mean and standard deviation of log r (sum of the low-fidelity and residual GPs if
        multi-fidelity); ``with_std=False``: the mean only (std None)."""
        Z = _features(zeta, lam, mu, getattr(self, "friction_gap_", 0.0))  # files before the gap: none
        m, s = self._gp().predict(Z, with_std)
        if with_std:  # leave-one-run-out calibration of the band (fit); files before it: 1
            b0, b1 = getattr(self, "band_scale_", (1.0, 1.0))
            s = s * (np.where(np.asarray(mu) > 0, b1, b0) if b1 != b0 else b0)
        if getattr(self, "gp_low_", None) is not None:
            m_lo, s_lo = self._gp(low=True).predict(Z, with_std)
            m = m + m_lo
            if with_std:
                s = np.sqrt(s * s + s_lo * s_lo)
        return m, s

    def _predict_parts(self, d: dict) -> dict:
        ps_min = self.envelope_["pi_s"][0]
        zeta, lam, mu = d["zeta"], d["load_group"], d["friction"]
        beyond = d["pi_s"] < ps_min * (1 - 1e-12)
        zb = np.where(beyond, ps_min**1.5 / np.sqrt(lam), zeta)  # boundary zeta at the same lambda
        m, s = self._log_correction(zb, lam, mu)
        lo, hi = m - self.band_sigma * s, m + self.band_sigma * s
        if beyond.any():
            every = bool(beyond.all())  # then no row selection is needed (one-point queries)
            zb_b = zb if every else zb[beyond]
            lam_b = lam if every else lam[beyond]
            ratio = (zeta if every else zeta[beyond]) / zb_b
            # Local exponent of |log r| in zeta at the boundary (finite difference of the GP
            # mean over a 10 % step in Pi_s); bounded by the asymptotic exponent 1.
            zb2 = (ps_min * 1.1) ** 1.5 / np.sqrt(lam_b)
            m2, _ = self._log_correction(zb2, lam_b, mu if every else mu[beyond], with_std=False)
            mb = m if every else m[beyond]
            with np.errstate(divide="ignore", invalid="ignore"):
                p_loc = np.log(np.abs(m2) / np.abs(mb)) / np.log(zb2 / zb_b)
            # NaN -> 1; +-inf are clipped to 1 / 0 (as numpy.nan_to_num then clip did)
            p_loc = np.minimum(np.maximum(np.where(np.isnan(p_loc), 1.0, p_loc), 0.0), 1.0)
            p_mid = 0.5 * (p_loc + 1.0)
            sb = s if every else s[beyond]
            lo_b, hi_b = mb - self.band_sigma * sb, mb + self.band_sigma * sb
            r_loc = ratio**p_loc
            # the band spans the four candidates (both exponents, both band edges)
            c0, c1, c2, c3 = lo_b * r_loc, hi_b * r_loc, lo_b * ratio, hi_b * ratio
            m = m.copy()
            m[beyond] = mb * ratio**p_mid
            lo[beyond] = np.minimum(np.minimum(c0, c1), np.minimum(c2, c3))
            hi[beyond] = np.maximum(np.maximum(c0, c1), np.maximum(c2, c3))
        h = d["h_cf"]
        return {"mean": h * np.exp(m), "lo": h * np.exp(lo), "hi": h * np.exp(hi), "beyond": beyond}

    def predict_interval(self, X, allow_extrapolation: bool | None = None):
        """(wear depth, lower band, upper band) [mm] for each row of X."""
        allow = self.allow_extrapolation if allow_extrapolation is None else allow_extrapolation
        d = dimensionless(X)
        problems, _ = self.envelope_violations(d)
        refuse_or_flag(problems, allow)
        p = self._predict_parts(d)
        return p["mean"], p["lo"], p["hi"]

    def predict(self, X):
        """Pin wear depth [mm] for each row of X (refuses out-of-envelope rows unless allowed)."""
        return self.predict_interval(X)[0]

    def query(self, *, load_n, kd, friction, cycles, sliding_per_cycle_mm, radius_mm=None, ec_mpa=None,
              velocity_mm_s=None, window: OperatingWindow | None = None, geometry="sphere", kd_ratio=0.0,
              area_mm2=None, allow_extrapolation=False) -> SurrogatePrediction:
        """Wear depth vs cycles for one operating point, checked against both envelopes.

        ``window`` (or the model's calibration_window) is the kD calibration's pressure and
        velocity window: the contact pressure over the whole run (from the unworn Hertz
        maximum down to the worn mean pressure after the last queried cycle, in the window's
        own terms: :meth:`window_pressures_mpa`) and the sliding velocity must lie inside
        (``OperatingWindow.check``, together with the training envelope). Without any window
        the query is refused: a kD is only valid where it was measured (theory §7).

        ``geometry="flat"`` (with ``area_mm2``; radius and Ec unused): a flat-ended pin of
        constant contact area, see :meth:`_flat_pin`.
        """
        from lifepredict.errors import require_positive

        n = require_array("cycles", cycles, positive=True).ravel()
        spc = require_positive("sliding per cycle", sliding_per_cycle_mm, "mm")
        s = n * spc
        if window is None and self.calibration_window is not None:
            window = OperatingWindow.from_dict(self.calibration_window)
        if window is None:
            raise InputError("no calibration window: pass the kD calibration (fit JSON) so that pressure and "
                             "velocity can be checked")
        if velocity_mm_s is None:
            raise InputError("sliding velocity is needed for the window check (mm/s)")
        v = require_positive("sliding velocity", velocity_mm_s, "mm/s")
        if geometry == "flat":
            return self._flat_pin(load_n, area_mm2, kd, friction, n, s, v, window, allow_extrapolation)
        if area_mm2 is not None:
            raise InputError("a contact area is a flat pin's input: give geometry 'flat' with it")
        if radius_mm is None or ec_mpa is None:
            raise InputError(f"a {geometry} pin needs its radius [mm] and the contact modulus Ec [MPa]")
        X = np.empty((s.size, len(INPUT_COLUMNS)))
        for j, v_ in enumerate((load_n, radius_mm, ec_mpa, kd, friction)):
            X[:, j] = float(v_)
        X[:, 5] = s
        d = dimensionless(X)
        problems, notes = self.envelope_violations(d, geometry, float(kd_ratio))
        p = self._predict_parts(d)
        p_run = self.contact_pressure_mpa(d, p["mean"])
        # The run's pressures in the window's terms (Hertz start, GIWM end). The GIWM solve is
        # ~40 % of a query; when even the closed-form lower bound of its end pressure lies
        # inside the window, the exact value cannot lie outside (it is between the bound and
        # the start), so the solve is skipped: same verdict, same messages (none).
        p_start = sphere_on_flat(load_n, radius_mm, ec_mpa).p_max_mpa
        pressures = np.array([p_start, self.giwm_end_pressure_bound_mpa(load_n, radius_mm, ec_mpa, kd, friction, s)])
        if not window.contains(pressures, v).all():
            pressures = self.window_pressures_mpa(load_n, radius_mm, ec_mpa, kd, friction, s)
        flags = window.check(pressures, v, allow_extrapolation, also=problems)
        return SurrogatePrediction(cycles=n, distance_mm=s, wear_depth_mm=p["mean"], wear_depth_lo_mm=p["lo"],
                                   wear_depth_hi_mm=p["hi"], mean_pressure_mpa=p_run, pi_s=d["pi_s"],
                                   extrapolated=p["beyond"] | bool(flags), in_window=not flags,
                                   warnings=flags + notes)

    def _flat_pin(self, load_n, area_mm2, kd, friction, n, s, velocity_mm_s, window, allow_extrapolation):
        """Flat-ended pin of constant contact area A (the TE67 pins, docs/calibration.md).

        The contact area does not change as the pin wears and the elastic deformation does
        not change it either, so the learned elastic correction is identically 1 and the
        surrogate is the closed form h = kD_eff FN s / A (eq. 2.35 with p = FN/A; Sarkar
        kD_eff, eq. 2.36), the same function the flat-pin kD fit uses
        (``giwm.flat_pin_wear``). Nothing of the training envelope (Pi_s, load group) enters;
        the calibration window does: the pressure FN/A and the velocity must lie inside it.
        The band is zero wide (the closed form is exact given kD; kD's own uncertainty is
        the calibration's ``kd_ci95``).
        """
        from lifepredict.errors import require_positive
        from lifepredict.physics.giwm import flat_pin_wear

        if area_mm2 is None:
            raise InputError("a flat pin needs its contact area {param} [mm^2]", param="area_mm2", suggest=True)
        area = require_positive("flat pin area", area_mm2, "mm^2")
        f = require_positive("load", load_n, "N")
        if not (np.isfinite(friction) and friction >= 0):
            raise InputError(f"friction must be >= 0, got {friction}")
        h = np.asarray(flat_pin_wear(f, area, float(sarkar_kd(kd, friction)), s), dtype=float)
        p = np.full(s.shape, f / area)
        flags = window.check(p, velocity_mm_s, allow_extrapolation)
        note = (f"flat pin, constant contact area {area:g} mm^2: no elastic correction, closed form "
                "h = kD_eff FN s / A (eq. 2.35); the band is zero wide (kD's uncertainty is the calibration's)")
        return SurrogatePrediction(cycles=n, distance_mm=s, wear_depth_mm=h, wear_depth_lo_mm=h.copy(),
                                   wear_depth_hi_mm=h.copy(), mean_pressure_mpa=p, pi_s=np.full(s.shape, np.nan),
                                   extrapolated=np.full(s.shape, bool(flags)), in_window=not flags,
                                   warnings=flags + [note])

    def _wear_law(self) -> str:
        return self.pressure if self.pressure in ("mean", "max") else "mean"

    def window_pressures_mpa(self, load_n, radius_mm, ec_mpa, kd, friction, distance_mm) -> np.ndarray:
        """The run's pressure range in the calibration window's own terms: [start, end] [MPa].

        A kD window (``lifepredict.calibration.fit``, the shipped Si3N4 calibration) runs from
        the unworn Hertz maximum (eq. 3.2) down to the GIWM mean pressure at the end of the
        calibrating test. The run is checked with the same two quantities: the Hertz maximum at
        its start and the GIWM mean pressure (``pressure`` wear law of this model, Sarkar kD_eff)
        after its longest distance (the mean pressure falls monotonically with wear, so these
        are the run's extremes). Not with the surrogate's own worn state: that one carries the
        learned FE correction, which at the calibrating test's own end (200 mN, 500 m)
        differs from the GIWM by 2e-4 relative, so the calibrating test fell outside its own
        window (end pressure 1.74026 vs 1.74061 MPa).
        """
        from lifepredict.physics.giwm import pin_wear

        s_end = float(np.max(distance_mm))
        kd_eff = float(sarkar_kd(kd, friction))
        p_end = pin_wear(float(load_n), float(radius_mm), float(ec_mpa), kd_eff, s_end, step_mm=s_end,
                         pressure=self._wear_law()).final()["mean_pressure_mpa"]
        return np.array([sphere_on_flat(load_n, radius_mm, ec_mpa).p_max_mpa, p_end])

    def giwm_end_pressure_bound_mpa(self, load_n, radius_mm, ec_mpa, kd, friction, distance_mm) -> float:
        """A lower bound of the GIWM mean pressure after ``max(distance_mm)`` [MPa], in closed form.

        From the GIWM's own equations (theory §3.1; lifepredict.physics.giwm): (i) the volume
        it wears, int pi a^2 dhw, is at least the cap volume at the wear depth (a >= the worn
        flat's radius; with a_c, he_c the consistent initial state, capvol(hw + he) -
        capvol(he_c) + pi FN (a - a_c)/(2 Ec) >= capvol(hw) since capvol is convex), so hw is
        at most the rigid cap depth h_cf of kD_eff x (1.5 for the "max" law) FN s; (ii) he =
        FN/(2 Ec a) falls as a grows from a_c, and a_c^3 >= FN RP/(2 Ec) (chord depth <= a^2/RP),
        so he <= FN/(2 Ec (FN RP/(2 Ec))^(1/3)); (iii) a^2 = 2 RP h - h^2 grows with h = hw + he
        up to RP. Hence p = FN/(pi a^2) >= FN/(pi (2 RP h_up - h_up^2)), h_up = min(h_cf + he_max, RP).
        ``query`` uses it to skip the GIWM solve when even this bound lies inside the window
        (the verdict is the same; the messages always use the exact GIWM value).
        """
        from lifepredict.physics.giwm import PRESSURE_FACTORS

        f, r, e = float(load_n), float(radius_mm), float(ec_mpa)
        k = float(sarkar_kd(kd, friction)) * PRESSURE_FACTORS[self._wear_law()]
        s_end = float(np.max(distance_mm))
        h_cf = float(closed_form_depth_mm(f, r, k, s_end))
        he_max = f / (2.0 * e * (f * r / (2.0 * e)) ** (1.0 / 3.0))
        h_up = min(h_cf + he_max, r)
        # 1e-12: the GIWM's end state is a spline inversion accurate to round-off, not exact
        return f / (math.pi * (2.0 * r * h_up - h_up * h_up)) * (1.0 - 1e-12)

    def contact_pressure_mpa(self, d: dict, wear_depth_mm) -> np.ndarray:
        """Mean contact pressure of the worn pin at the predicted depths (the fit window's lower end)."""
        return mean_pressure_from_wear_mpa(d["load_n"], d["radius_mm"], d["ec_mpa"], wear_depth_mm)
