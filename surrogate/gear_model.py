"""Gear wear surrogate: the limiting flank's wear against cycles from FE flank wear runs
(multi-fidelity on the Winkler path), with a band and a training envelope (theory §8.11).

What it predicts. For one mesh stage and either flank f, the wear time tau_f(H) (eq. 8.29)
at which the flank's deepest wear reaches H = h/m. The stage's life is the smaller of the
two flanks' tau at the allowable wear, turned back into input revolutions with
N = tau m / (kD P' n1).

How (eq. 8.32):

    log tau_f(H) = log(H / r0_f) + w c_FE(x)

* ``r0_f`` = the largest unworn wear rate dH/dtau of the flank (one Winkler mesh pass on the
  unworn profile). The Winkler path's wear grows exactly linearly in cycles (its rates do not
  change with wear), so H / r0 IS the fast model's answer: the low fidelity, exact and cheap.
* ``c_FE``: a GP (``surrogate.gp``) of log(tau_FE r0 / H) over the features x (groups, log H,
  the flank), trained on FE flank wear runs; 0 where FE and Winkler agree.
* ``w``: the weight on the correction, 1, or with ``shrinkage="loo"`` the one in [0, 1] that predicts
  the left-out runs' lives best (``loo_weight``). A correction that does not carry over to runs it
  was not trained on is weighted down, to 0 (the fast model with a calibrated band) when the left-out
  runs do not support it at all.
* The band: ``band_sigma`` GP standard deviations, times ``band_scale_by_mesh_`` (external /
  internal meshes; ``band_scale_`` overall) so that leave-one-FE-run-out cross validation covers
  90 % of the left-out runs of that mesh kind at their life (>= 1, or with ``band_narrow`` below 1 where
  the GP's sd is pessimistic); in the path-end zone
  (``surrogate.gear_doe.in_path_end_zone``) by the zone's own factor where it is wider
  (``band_scale_by_zone_``, from >= 10 left-out runs in the zone), and in each regime of the card (mesh kind x
  decade of wear over load group) by the regime's factor where it is wider (``band_scale_by_regime_``, from
  >= 10 left-out runs of the regime, else of its decade; ``regime_band_scales``, ``row_band_scale``).

Envelope. The box the seeded design filled (``surrogate.gear_doe.GearDesignSpace.violations``):
every group inside its sampled range, 20 deg pressure angle, one material for both gears.
Outside, the life falls back to the direct simulation (``lifepredict.gears.surrogate_life``).

This module is the learning part: features, the flank descriptors of an unworn mesh pass,
the curve points of the training runs and the estimator. What needs gear scenes or the gear
wear simulation (the unworn Winkler pass of a stage, the descriptors of a design table, which
FE runs are resolved) is in ``lifepredict.gears.surrogate_model``, which re-exports every
name of this module. Files saved before the move name the class
``lifepredict.gears.surrogate_model.GearWearSurrogate`` (``PERSIST_ALIASES``; still loaded).

Layer: ``surrogate`` (lifepredict.errors, surrogate.gp, surrogate.gear_doe, surrogate.gear_loo,
surrogate.gear_transient).
"""
from __future__ import annotations

import numpy as np

from lifepredict.lazy import LazyModule
from lifepredict.errors import InputError
from surrogate.gear_doe import GearDesignSpace, group_values, regime_key, wear_decade
from surrogate.gear_loo import MIN_RUNS_PER_KIND, block_loo, band_factor, loo_weight, regime_band_scales
from surrogate.gear_transient import TRANSIENT_FITS, transient_coef, transient_terms
from surrogate.gp import EstimatorParams

pd = LazyModule("pandas")  # imported on first use: a prediction from a loaded model needs none

#: the continuous groups of a stage that the envelope checks (surrogate_doe.stage_groups)
GROUPS = ("load_group", "z1", "ratio", "x1", "x2", "freq_ratio", "nu")
#: features of the GPs, built by ``features``
FEATURES = ("log10_load_group", "log10_wear", "z1", "log_ratio", "x1", "x2", "log_freq_ratio", "nu",
            "internal", "flank", "log10_wear_over_load_group", "contact_ratio", "edge_lo", "edge_hi", "peak_at")
#: features of a model trained on a wide design space (``GearDesignSpace.wide``): FEATURES and the wide
#: groups, log(E1/E2), nu1/nu2 and the pressure angle; a model without ``features_`` uses FEATURES
WIDE_FEATURES = FEATURES + ("log_e_ratio", "nu_ratio", "pressure_angle_deg")
#: the wide groups and their value on a narrow point (a table without the column: one material, 20 deg)
WIDE_GROUPS = {"e_ratio": 1.0, "nu_ratio": 1.0, "pressure_angle_deg": 20.0}
#: levels (fractions of a run's allowable wear) at which each training run's curve is sampled
WEAR_LEVELS = (0.15, 0.3, 0.5, 0.7, 0.85, 1.0)


def features(groups, names=FEATURES) -> np.ndarray:
    """Feature matrix (rows x ``names``: FEATURES or WIDE_FEATURES) from a table (DataFrame or dict of
    arrays) of groups with ``wear`` (H), ``flank`` (1/2) and the flank's DESCRIPTORS; the wide groups
    (WIDE_GROUPS) default to one material at 20 deg where the table has no column of them."""
    def col(k):
        if k in WIDE_GROUPS and k not in groups:
            return np.full(len(np.asarray(groups["wear"])), WIDE_GROUPS[k])
        return np.asarray(groups[k], dtype=float)

    lg, lw = np.log10(col("load_group")), np.log10(col("wear"))
    cols = [lg, lw, col("z1"), np.log(col("ratio")), col("x1"), col("x2"), np.log(col("freq_ratio")),
            col("nu"), col("internal"), col("flank") - 1.0, lw - lg, col("contact_ratio"),
            col("edge_lo"), col("edge_hi"), col("peak_at")]
    if tuple(names) == WIDE_FEATURES:
        cols += [np.log(col("e_ratio")), col("nu_ratio"), col("pressure_angle_deg")]
    elif tuple(names) != FEATURES:
        raise InputError(f"unknown gear surrogate feature set {list(names)}")
    return np.column_stack(cols)


#: share of the flank at either end whose rate the edge descriptors look at
EDGE_SHARE = 0.1


def descriptors_from_pass(stage, mp, shared) -> tuple[dict, dict]:
    """Per flank, from an unworn MeshPass (per-mesh rates for kD = 1; per input revolution n_f kD rate_f,
    so dH_f/dtau = (n_f rate_f / m) / (P' n1 / m)) and the same flanks' rates under the elastic sharing of
    unworn teeth (``shared``: (rate1, rate2) of ``lifepredict.gears.wear.equal_share_rates``):

    * ``r0``: the largest rate dH/dtau (eq. 8.32);
    * ``edge_lo`` / ``edge_hi``: the largest rate on the first / last ``EDGE_SHARE`` of the flank over r0
      (how close the ends of the active profile come to the deepest point: where the FE's deepest wear
      moves to when the tooth deflection loads a path end harder than the quasi-steady sharing does);
    * ``peak_at``: where r0 sits along the flank (0 start, 1 end of the active profile);
    * ``contact_ratio`` of the mesh;
    * ``elastic_at_peak``: the elastic sharing's rate at the deepest point over r0, and ``elastic_peak``: its
      largest rate over r0 (how much harder the tooth deflection loads the deepest point, and the flank, than the
      quasi-steady sharing does while the wear is still comparable with the deflection: the transient of
      ``transient_terms``).
    """
    n1, n2 = stage.meshes_per_input_rev1, stage.meshes_per_input_rev2
    out = []
    for rate, elastic in ((mp.rate1, shared[0]), (mp.rate2 * n2 / n1, shared[1] * n2 / n1)):
        r = np.asarray(rate, dtype=float) / stage.load_n_mm
        e = np.asarray(elastic, dtype=float) / stage.load_n_mm
        r0, i = float(r.max()), int(np.argmax(r))
        k = max(1, int(round(EDGE_SHARE * r.size)))
        out.append({"r0": r0, "edge_lo": float(r[:k].max() / r0), "edge_hi": float(r[-k:].max() / r0),
                    "peak_at": float(i / (r.size - 1)), "contact_ratio": float(stage.geometry.contact_ratio),
                    "elastic_at_peak": float(e[i] / r0), "elastic_peak": float(e.max() / r0)})
    return out[0], out[1]


DESCRIPTORS = ("r0", "edge_lo", "edge_hi", "peak_at", "contact_ratio", "elastic_at_peak", "elastic_peak")
#: the descriptors only a model with the transient low fidelity reads (``GearWearSurrogate(transient=True)``)
TRANSIENT_DESCRIPTORS = ("elastic_at_peak", "elastic_peak")


def finished_runs(table: pd.DataFrame) -> pd.DataFrame:
    """The rows of the runs that finished (``lifepredict.gears.surrogate_doe.simulate`` marks the others ``failed``)."""
    if "failed" not in table.columns:
        return table
    return table[table["failed"].fillna("") == ""]


def curve_points(table: pd.DataFrame, levels=WEAR_LEVELS) -> pd.DataFrame:
    """Each run's (tau, H) curve of each flank sampled at ``levels`` x its allowable wear (where reached).

    Linear interpolation of tau in H between the stored cycle-jump states (the jump controller
    keeps >= 20 states per run and the curve is smooth, so this is the run's own accuracy).
    """
    rows = []
    table = finished_runs(table)
    for (cid, flank), f in table.groupby(["case_id", "flank"], sort=True):
        f = f.sort_values("state")
        tau, wear = f["tau"].to_numpy(float), f["wear"].to_numpy(float)
        wear = np.maximum.accumulate(wear)   # wear never falls; guards ties of equal states
        first = f.iloc[0]
        hmax = float(first["wear_group"])
        for lv in levels:
            h = lv * hmax
            if h > wear[-1] * (1 + 1e-9) or h <= wear[0]:
                continue
            t = float(np.interp(h, wear, tau))
            rows.append({"design_key": design_key(first),
                         **{k: first[k] for k in ("case_id", "case_hash", "z1", "z2", "x1", "x2", "internal",
                                                 "load_group", "wear_group", "freq_ratio", "nu")},
                         # a narrow case's rows have no column of a wide group (or NaN beside a wide case's)
                         **{k: float(first[k]) if k in first.index and not pd.isna(first[k]) else v
                            for k, v in WIDE_GROUPS.items()},
                         "ratio": float(first["z2"]) / float(first["z1"]), "flank": int(flank), "level": lv,
                         "wear": h, "tau": t})
    return pd.DataFrame(rows)


def design_key(row) -> str:
    """The design point of a run (the same for its Winkler and its FE run: both realise one design row)."""
    key = "|".join(repr(float(row[k])) for k in ("z1", "z2", "x1", "x2", "internal", "load_group", "wear_group",
                                                "freq_ratio", "nu"))
    # the wide groups only where they differ from a narrow point's (the keys of before stay)
    wide = [repr(float(row[k])) for k, v in WIDE_GROUPS.items()
            if k in row.keys() and not (pd.isna(row[k]) or float(row[k]) == v)]
    return "|".join([key, *wide]) if wide else key


def path_end_rows(X, names) -> np.ndarray:
    """Per row of a feature matrix X (columns ``names``) whether it lies in the path-end zone
    (``surrogate.gear_doe.in_path_end_zone``): its flank's larger edge descriptor and its wear over load group
    (the row's own wear: at a run's life, the allowable)."""
    from surrogate.gear_doe import in_path_end_zone

    X, names = np.asarray(X, dtype=float), list(names)
    edge = np.maximum(X[:, names.index("edge_lo")], X[:, names.index("edge_hi")])
    return np.atleast_1d(in_path_end_zone(edge, 10.0 ** X[:, names.index("log10_wear_over_load_group")]))


def row_decades(X, names) -> np.ndarray:
    """Per row of a feature matrix X (columns ``names``) the decade of its wear over load group
    (``surrogate.gear_doe.wear_decade``; at a run's life, the allowable's: the regime's)."""
    X, names = np.atleast_2d(np.asarray(X, dtype=float)), list(names)
    return np.atleast_1d(wear_decade(10.0 ** X[:, names.index("log10_wear_over_load_group")]))


def _life_rows(points: pd.DataFrame) -> np.ndarray:
    """Rows at a run's life: the deepest wear level of the run's limiting flank (the flank that
    reached the allowable wear, i.e. has the level 1 point)."""
    lv = points["level"].to_numpy(float)
    return np.isclose(lv, max(WEAR_LEVELS))


class GearWearSurrogate(EstimatorParams):
    """tau_f(H) of a spur mesh stage: rigid estimate x Winkler GP x FE/Winkler GP (module doc).

    Parameters
    ----------
    band_sigma : half width of the band in (calibrated) GP standard deviations.
    n_restarts_optimizer, random_state : of the GP hyper-parameter search (surrogate.gp.fit_gp).
    n_jobs : processes for the leave-one-run-out fits of the band calibration (joblib).
    cv_refit : refit the GP in every leave-one-run-out fold (True) or use the closed form with the
        hyper-parameters fixed (False; ``gear_loo.block_loo``).
    fe_noise : the FE life's own numerical scatter, a standard deviation of log tau (None: the white
        noise is free down to 1e-12 of the target's variance, as before). The white-noise variance of the
        GP is kept at or above it (``noise_floor``): a converged FE run moves by <= 0.62 % from N to 2N
        mesh positions (docs/performance.md), so 0.005 says "do not fit the FE closer than that" and stops
        the correction from interpolating that scatter into corrections of 10 % and more between runs.
    shrinkage : None (the correction at its full GP mean, as before) or ``"loo"``: the GP mean times the
        weight ``correction_weight_`` in [0, 1] that fits the leave-one-run-out lives best (``loo_weight``);
        the band is calibrated on the same weighted left-out lives.
    band_narrow : False (the band factors are >= 1: the GP's own sd is a floor, as before) or True: the factors
        are the conformal rank itself, below 1 where the GP's sd is pessimistic (``band_factor``). The mesh
        kind's factor is then the narrowest band that still covers 90 % of its left-out runs; the zone's and the
        regime's still only widen it (``row_band_scale``).
    transient : False (the low fidelity is the Winkler path H / r0, as before) or True: H / r0 shortened by the
        transient of the elastic sharing, log tau_LF = log(H / r0) - T b (``transient_terms``), b fitted by least
        squares on the training rows (``transient_coef_``, refitted in every refitting leave-one-run-out fold); the
        GP then learns what is left.
    transient_fit : how b is fitted (``surrogate.gear_transient.transient_coef``): "lstsq" (least squares, as
        before) or "huber" (Huber's loss: rows far beyond any transient weigh linearly).
    """

    #: the class's path in files saved before it moved into ``surrogate`` (the shipped model's);
    #: surrogate.persist.estimator_types allows it too (it resolves to this class, re-exported there)
    PERSIST_ALIASES = ("lifepredict.gears.surrogate_model.GearWearSurrogate",)
    #: class default for models saved before the parameter existed (they refitted every fold)
    cv_refit = True

    #: class default for models saved before the parameter existed (a free white noise)
    fe_noise = None
    #: class defaults for models saved before the shrinkage existed: the full correction
    shrinkage = None
    correction_weight_ = 1.0
    #: class default for models saved before the parameter existed (factors >= 1)
    band_narrow = False
    #: class default for models saved before the parameter existed (the Winkler path alone)
    transient = False
    transient_fit = "lstsq"

    def __init__(self, band_sigma=2.0, n_restarts_optimizer=1, random_state=0, n_jobs=1, cv_refit=True,
                 fe_noise=None, shrinkage=None, band_narrow=False, transient=False, transient_fit="lstsq"):
        self.band_sigma = band_sigma
        self.n_restarts_optimizer = n_restarts_optimizer
        self.random_state = random_state
        self.n_jobs = n_jobs
        self.cv_refit = cv_refit
        self.fe_noise = fe_noise
        self.shrinkage = shrinkage
        self.band_narrow = band_narrow
        self.transient = transient
        self.transient_fit = transient_fit

    def noise_bounds(self, y) -> tuple[float, float]:
        """Bounds of the GP's white-noise variance in units of the standardised target (``surrogate.gp.fit_gp``):
        (1e-12, 1e-2) without ``fe_noise``; with it, from (fe_noise / std(y))^2 up to the whole variance."""
        if self.fe_noise is None:
            return (1e-12, 1e-2)
        sd = float(np.std(y))
        lo = min((float(self.fe_noise) / sd) ** 2, 0.5) if sd > 0 else 1e-12
        return (lo, 1.0)

    # ------------------------------------------------------------------ fitting
    def fit(self, fe_points: pd.DataFrame, design_space: dict, provenance: dict | None = None):
        """Fit c_FE (eq. 8.32) from FE curve points (``curve_points`` with the column ``r0``) of a
        design over ``design_space`` (``GearDesignSpace.to_dict()``: the envelope)."""
        from surrogate.gp import fit_gp

        if len(fe_points) == 0:
            raise InputError("no FE training points")
        if self.shrinkage not in (None, "loo"):
            raise InputError(f"shrinkage must be None or 'loo', got {self.shrinkage!r}")
        if self.transient_fit not in TRANSIENT_FITS:
            raise InputError(f"transient_fit must be one of {TRANSIENT_FITS}, got {self.transient_fit!r}")
        # a wide design space: the GP learns on the wide groups too (WIDE_FEATURES)
        self.features_ = list(WIDE_FEATURES if GearDesignSpace.from_dict(design_space).wide else FEATURES)
        X, y = self._xy(fe_points)
        T = transient_terms(fe_points) if self.transient else None
        if T is not None:
            self.transient_coef_ = transient_coef(T, y, self.transient_fit)
        y_gp = y if T is None else y + T @ self.transient_coef_
        self.gp_ = fit_gp(X, y_gp, n_restarts_optimizer=self.n_restarts_optimizer, random_state=self.random_state,
                          noise_bounds=self.noise_bounds(y_gp))
        # the envelope is the box the seeded design filled (GearDesignSpace.violations)
        self.design_space_ = GearDesignSpace.from_dict(design_space).to_dict()
        self.n_fe_runs_ = int(fe_points["design_key"].nunique())
        self.n_training_points_ = int(len(fe_points))
        self.band_scale_ = self._cv_band_scale(fe_points, X, y, T)
        self.provenance_ = dict(provenance or {})
        return self

    @property
    def feature_names(self) -> tuple:
        """The GP's features: ``features_`` (set by ``fit``); FEATURES for a model saved before it."""
        return tuple(getattr(self, "features_", FEATURES))

    def _xy(self, points):
        X = features(points, self.feature_names)
        y = np.log(points["tau"].to_numpy(float) * points["r0"].to_numpy(float) / points["wear"].to_numpy(float))
        return X, y

    def _cv_band_scale(self, points, X, y, T=None):
        """Leave-one-FE-run-out cross validation: the factor on the GP's standard deviation that
        makes the ``band_sigma`` band cover 90 % of the left-out runs at their LIFE, i.e. at the
        deepest wear level of the run's limiting flank (what the band is used for; the early
        curve points are easier and would make it too narrow). >= 1 (never narrowed) unless ``band_narrow``. The
        left-out life residuals are kept (``cv_residuals_``: log tau, weighted model - FE; ``cv_correction_``: the
        left-out correction m_-B there, unweighted; ``cv_features_``: the GP features of those rows, raw). ``T``: the
        transient terms of the rows (``transient``; None: none), whose coefficients each refitting fold refits on its
        own runs (the closed form keeps the full fit's, as it keeps its kernel)."""
        from joblib import Parallel, delayed

        from surrogate.gp import fit_gp

        runs = points["design_key"].to_numpy()
        life_rows = _life_rows(points)
        internal = points["internal"].to_numpy(bool)
        folds = [(runs == r) for r in np.unique(runs)]
        folds = [out for out in folds if not out.all() and (out & life_rows).any()]

        def left_out(out):
            pick = out & life_rows
            yf = y if T is None else y + T @ transient_coef(T[~out], y[~out], self.transient_fit)
            gp = fit_gp(X[~out], yf[~out], n_restarts_optimizer=0, random_state=self.random_state,
                        noise_bounds=self.noise_bounds(yf[~out]))
            m, s = gp.predict(X[pick])
            return yf[pick], m, s, internal[pick]

        if not self.cv_refit:
            y_gp = y if T is None else y + T @ self.transient_coef_
            found = block_loo(self.gp_, y_gp, life_rows, internal, folds)
        else:
            # the folds are independent fits with a fixed seed: the same numbers in any order / process
            found = Parallel(n_jobs=self.n_jobs)(delayed(left_out)(out) for out in folds)
        if not found:
            self.band_scale_by_mesh_, self.band_scale_by_zone_, self.band_scale_by_regime_ = {}, {}, {}
            self.correction_weight_ = 0.0 if self.shrinkage == "loo" else 1.0   # no left-out run to insist
            return 1.0
        y_life, m_loo, s_loo, kind = (np.concatenate(v) for v in zip(*found))
        # the weight on the correction (1 without shrinkage), then the band on the weighted left-out lives
        self.correction_weight_ = loo_weight(y_life, m_loo) if self.shrinkage == "loo" else 1.0
        res = self.correction_weight_ * m_loo - y_life
        z = np.abs(res) / np.maximum(s_loo, 1e-12)
        self.cv_residuals_, self.cv_correction_ = res, m_loo
        self.cv_z_, self.cv_internal_ = z, kind
        # each fold's life rows in row order: the rows ``left_out`` and ``gear_loo.block_loo`` return, in their order
        self.cv_features_ = np.concatenate([X[out & life_rows] for out in folds])

        # the same calibration per mesh kind where there are enough left-out runs of it: the FE's
        # departure from the fast model differs between external and internal meshes (docs/gear_surrogate.md)
        narrow = bool(self.band_narrow)
        overall = band_factor(z, self.band_sigma, narrow)
        self.band_scale_by_mesh_ = {name: (band_factor(z[kind == flag], self.band_sigma, narrow)
                                           if np.count_nonzero(kind == flag) >= MIN_RUNS_PER_KIND else overall)
                                    for name, flag in (("external", False), ("internal", True))}
        # and of the path-end zone, where the blind held-out draws missed most (docs/gear_surrogate.md, "Path
        # ends"): used there where it is wider than the mesh kind's (``row_band_scale``)
        zone = path_end_rows(self.cv_features_, self.feature_names)
        self.band_scale_by_zone_ = ({"path_end": band_factor(z[zone], self.band_sigma, narrow)}
                                    if np.count_nonzero(zone) >= MIN_RUNS_PER_KIND else {})
        # and of each regime the card scores (mesh kind x decade of wear over load group), where the left-out
        # runs of the regime or of its decade are enough: the FE departs from the fast model most at 10-100
        # load groups, and one factor over all decades is set by the two easy ones (docs/gear_surrogate.md)
        self.band_scale_by_regime_ = regime_band_scales(z, kind, row_decades(self.cv_features_, self.feature_names),
                                                        self.band_sigma, narrow)
        return overall

    def _validate_loaded(self) -> None:
        """The loaded attributes the queries use (surrogate.loaded; surrogate.persist calls it after
        every load): an edited file is refused at load, not by its first query."""
        from surrogate import loaded as chk

        chk.required(self, ("band_sigma", "gp_", "design_space_", "band_scale_", "n_fe_runs_",
                            "n_training_points_"))
        chk.real(self.band_sigma, "band_sigma", lo=0.0)
        for name in ("n_restarts_optimizer", "random_state", "n_jobs"):
            chk.integer(getattr(self, name, None), name, optional=True)
        if self.fe_noise is not None:
            chk.real(self.fe_noise, "fe_noise", lo=0.0)
        if self.shrinkage not in (None, "loo"):
            raise ValueError(f"shrinkage is {self.shrinkage!r}, neither None nor 'loo'")
        for name in ("band_narrow", "transient"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise ValueError(f"{name} is {getattr(self, name)!r}, not True or False")
        if self.transient:
            coef = getattr(self, "transient_coef_", None)
            if not (isinstance(coef, np.ndarray) and coef.shape == (2,) and np.all(np.isfinite(coef))):
                raise ValueError(f"transient_coef_ is {coef!r}, not two finite numbers")
        if self.transient_fit not in TRANSIENT_FITS:
            raise ValueError(f"transient_fit is {self.transient_fit!r}, not one of {TRANSIENT_FITS}")
        chk.real(self.correction_weight_, "correction_weight_", lo=0.0)
        if self.correction_weight_ > 1.0:
            raise ValueError(f"correction_weight_ = {self.correction_weight_} is above 1")
        spaces = GearDesignSpace.all_keys()
        space = chk.mapping(self.design_space_, "design_space_", spaces, subset=True)   # absent: from_dict's default
        for k in space:
            if isinstance(spaces[k], list):
                chk.interval(space[k], f"design_space_[{k!r}]")
            else:
                chk.real(space[k], f"design_space_[{k!r}]", lo=0.0)
        chk.real(self.band_scale_, "band_scale_", positive=True)
        by_mesh = chk.mapping(getattr(self, "band_scale_by_mesh_", None) or {}, "band_scale_by_mesh_",
                              ("external", "internal"), subset=True)
        for k, v in by_mesh.items():
            chk.real(v, f"band_scale_by_mesh_[{k!r}]", positive=True)
        by_zone = chk.mapping(getattr(self, "band_scale_by_zone_", None) or {}, "band_scale_by_zone_", ("path_end",),
                              subset=True)
        for k, v in by_zone.items():
            chk.real(v, f"band_scale_by_zone_[{k!r}]", positive=True)
        for k, v in chk.mapping(getattr(self, "band_scale_by_regime_", None) or {}, "band_scale_by_regime_").items():
            chk.real(v, f"band_scale_by_regime_[{k!r}]", positive=True)
        chk.integer(self.n_fe_runs_, "n_fe_runs_")
        chk.integer(self.n_training_points_, "n_training_points_")
        for name in ("cv_residuals_", "cv_correction_", "cv_z_", "cv_internal_", "cv_features_"):
            if hasattr(self, name) and not isinstance(getattr(self, name), np.ndarray):
                raise TypeError(f"{name} is a {type(getattr(self, name)).__name__}, not an array")
        chk.provenance(self)
        unresolved = getattr(self, "provenance_", {}).get("unresolved_runs")
        if unresolved is not None:   # read by lifepredict.gears.surrogate_life
            for v in chk.mapping(chk.mapping(unresolved, "provenance_['unresolved_runs']").get("by_mesh", {}),
                                 "provenance_['unresolved_runs']['by_mesh']").values():
                chk.mapping(v, "provenance_['unresolved_runs']['by_mesh'][...]")
        names = getattr(self, "features_", list(FEATURES))
        if not isinstance(names, list) or tuple(names) not in (FEATURES, WIDE_FEATURES):
            raise ValueError("features_ is neither the narrow nor the wide feature list")
        chk.gp_dimension(self.gp_, len(names), "gp_")

    # ------------------------------------------------------------------ prediction
    def _check_fitted(self):
        if not hasattr(self, "gp_"):
            raise InputError("the gear surrogate is not fitted")

    def envelope_violations(self, groups) -> list[str]:
        """What of a stage (``lifepredict.gears.surrogate_doe.stage_groups``) lies outside the trained design space."""
        self._check_fitted()
        return GearDesignSpace.from_dict(self.design_space_).violations(groups)

    def predict_tau(self, groups, wear, flank: int, desc: dict):
        """(mean, lo, hi) of tau at the wear depths ``wear`` (H = h/m, array) of ``flank`` (1/2), whose
        unworn-pass descriptors are ``desc`` (``descriptors_from_pass``); ``groups``: a stage's groups
        (``surrogate.gear_doe.group_values``)."""
        self._check_fitted()
        groups = group_values(groups)
        H = np.atleast_1d(np.asarray(wear, dtype=float))
        t = {g: np.full(H.size, float(groups[g])) for g in GROUPS}
        t.update({k: np.full(H.size, float(groups.get(k, v))) for k, v in WIDE_GROUPS.items()})
        names = [k for k in DESCRIPTORS if self.transient or k not in TRANSIENT_DESCRIPTORS]
        missing = [k for k in names if k not in desc]
        if missing:
            raise InputError(f"the flank descriptors lack {', '.join(missing)} "
                             "(lifepredict.gears.surrogate_model.flank_descriptors gives them all)")
        t.update({k: np.full(H.size, float(desc[k])) for k in names})
        t["internal"] = np.full(H.size, float(bool(groups["internal"])))
        t["wear"] = H
        t["flank"] = np.full(H.size, float(flank))
        t["r0"] = np.full(H.size, float(desc["r0"]))
        return self.predict_tau_rows(t)

    def predict_tau_rows(self, t, chunk: int = 4096):
        """(mean, lo, hi) of tau row by row of a table ``t`` (dict of arrays or DataFrame) of the GROUPS,
        ``internal``, ``wear`` (H), ``flank`` and the flank's DESCRIPTORS: :meth:`predict_tau` of each row
        (which calls this), for many stages at once (``lifepredict.design``'s sweeps; ``chunk`` rows per
        GP call bound the kernel matrix's memory)."""
        self._check_fitted()
        X = features(t, self.feature_names)
        m, s = np.empty(len(X)), np.empty(len(X))
        for a in range(0, len(X), chunk):
            m[a:a + chunk], s[a:a + chunk] = self.gp_.predict(X[a:a + chunk])
        s = self.row_band_scale(X, np.asarray(t["internal"], dtype=float) > 0.5) * s
        base = self.low_fidelity(t)
        k = float(self.band_sigma)
        m = float(self.correction_weight_) * m
        return np.exp(base + m), np.exp(base + m - k * s), np.exp(base + m + k * s)

    def row_band_scale(self, X, internal) -> np.ndarray:
        """Per row of the feature matrix X the band's calibration factor on the GP's standard deviation: its mesh
        kind's (``band_scale_by_mesh_``, else ``band_scale_``), and in the path-end zone (``path_end_rows``) the
        zone's where that is wider (``band_scale_by_zone_``; models fitted before it have none), and the row's
        regime's where that is wider (``band_scale_by_regime_``, by the row's own wear over load group)."""
        by_mesh = getattr(self, "band_scale_by_mesh_", None) or {}
        s = np.where(internal, by_mesh.get("internal", self.band_scale_), by_mesh.get("external", self.band_scale_))
        zone_scale = (getattr(self, "band_scale_by_zone_", None) or {}).get("path_end")
        if zone_scale is not None:
            s = np.where(path_end_rows(X, self.feature_names), np.maximum(s, zone_scale), s)
        by_regime = getattr(self, "band_scale_by_regime_", None) or {}
        decade = row_decades(X, self.feature_names) if by_regime else np.zeros(0, int)
        if decade.size:   # a table (mesh kind x decade) looked up by index, not a key per row: the predictions' path
            lo = int(decade.min())
            table = np.array([[by_regime.get(regime_key(flag, d), 0.0) for d in range(lo, int(decade.max()) + 1)]
                              for flag in (False, True)])
            s = np.maximum(s, table[np.asarray(internal, bool).astype(int), decade - lo])
        return np.asarray(s, dtype=float)

    def predict(self, X) -> np.ndarray:
        """Mean wear time tau per row of a table X (DataFrame or dict of arrays) of what ``fit`` is
        given: the GROUPS, ``internal``, ``wear`` (H), ``flank`` (1/2) and the flank's DESCRIPTORS
        (``r0`` ...), e.g. ``lifepredict.gears.surrogate_model.add_descriptors(curve_points(table))``. Row by row the mean of
        :meth:`predict_tau`. No envelope check here (:meth:`envelope_violations`).

        With it, the inherited ``score(X, y)`` is scikit-learn's regressor score: R^2 of
        ``predict(X)`` against the wear times y (``sklearn.metrics.r2_score(y, predict(X))``).
        Lives span decades, so R^2 in tau is dominated by the longest; score log tau with
        ``r2_score(np.log(y), np.log(model.predict(X)))``."""
        self._check_fitted()
        Z = features(X, self.feature_names)
        m, _ = self.gp_.predict(Z, return_std=False)
        return np.exp(self.low_fidelity(X) + float(self.correction_weight_) * m)

    def low_fidelity(self, t) -> np.ndarray:
        """log tau of the low fidelity per row of a table ``t`` (``predict_tau_rows``'s): log(H / r0), the Winkler
        path (eq. 8.32), minus the transient T b where the model has one (``transient``)."""
        base = np.log(np.asarray(t["wear"], dtype=float) / np.asarray(t["r0"], dtype=float))
        if self.transient:
            base = base - transient_terms(t) @ np.asarray(self.transient_coef_, dtype=float)
        return base

    def stage_life_tau(self, groups, descs: tuple[dict, dict], wear: float | None = None) -> dict:
        """Life of a stage in wear time: the flank that first reaches ``wear`` (default: the
        stage's allowable wear group) and its tau with the band."""
        groups = group_values(groups)
        H = float(groups["wear_group"] if wear is None else wear)
        preds = [self.predict_tau(groups, [H], f, descs[f - 1]) for f in (1, 2)]
        f = 1 if preds[0][0][0] <= preds[1][0][0] else 2
        m, lo, hi = (float(v[0]) for v in preds[f - 1])
        other = preds[2 - f][0][0]
        return {"flank": f, "mean": m, "lo": lo, "hi": hi, "other_flank_mean": float(other)}
