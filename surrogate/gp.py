"""The package's one Gaussian process: fitted by scikit-learn, stored and evaluated as numpy arrays.

``fit_gp(Z, target)`` standardises the features and the target, fits scikit-learn's
GaussianProcessRegressor (ConstantKernel * Matern(nu=5/2, one length scale per feature) +
WhiteKernel, ``normalize_y=False``, one BLAS thread) and returns a :class:`FittedGP`: only
numpy arrays and floats (standardisation, standardised training inputs and targets, the
weights alpha = K^-1 y, the lower Cholesky factor L of K, the kernel's hyperparameters and
the log-marginal likelihood). scikit-learn is imported inside ``fit_gp`` only.

``FittedGP.predict`` is the algebra of ``GaussianProcessRegressor.predict(return_std=True)``
(Rasmussen & Williams 2006, Algorithm 2.1) in numpy plus ``scipy.linalg.solve_triangular``:

    mean = K(Z*, X) alpha,   var = k(z*, z*) - |L^-1 K(X, Z*)|^2,

with the fitted kernel k(x, x') = c (1 + sqrt5 d + 5/3 d^2) exp(-sqrt5 d), d the Euclidean
distance of x/l and x'/l (Matern 5/2, ARD length scales l); the white-noise term adds to the
prior variance only (k(z*, z*) = c + noise, as sklearn's ``kernel_.diag``) and not to the cross
covariances (sklearn's WhiteKernel(X, Y) is zero for Y given). So loading and querying a saved
model needs neither scikit-learn nor skops (surrogate.persist reads FittedGP as a plain object).

Why a hand-written Matern is acceptable: it is the one evaluator of the fitted kernel in the
package, and every fit checks it against scikit-learn's own fitted ``kernel_`` (cross
covariances on the training points and on random points, and the diagonal): ``fit_gp``
raises if they differ by more than 1e-12 of the kernel's scale c. The arithmetic is sklearn's
(x/l, distances, then sqrt5 d, then (1 + K + K^2/3) exp(-K), then the constant times it), so
the two agree to round-off.

:class:`EstimatorParams`: ``get_params`` / ``set_params`` (from the ``__init__`` signature, as
scikit-learn does), ``__repr__`` and ``score`` (R^2) for estimators built on FittedGP, so that
``sklearn.base.clone`` works on them without their module importing scikit-learn.
"""
from __future__ import annotations

import inspect
import math
from dataclasses import dataclass

import numpy as np

from lifepredict.errors import InputError
from lifepredict.progress import blas_threads

SQRT5 = math.sqrt(5.0)

@dataclass(eq=False)
class FittedGP:
    """A fitted GP regressor as arrays: standardisation, training data, weights, kernel.

    Inputs ``Z`` of :meth:`predict` are raw features; they are standardised with
    ``feature_mean`` / ``feature_scale`` and the prediction is returned in the raw target's
    units (``target_mean`` + ``target_scale`` x the standardised GP). ``X_train``, ``y_train``,
    ``alpha`` (K^-1 y) and ``L`` (lower Cholesky factor of K + jitter I) are in standardised
    units. Kernel: ``constant_value`` * Matern(``length_scale``, ``nu``) + White(``noise_level``).
    """

    feature_mean: np.ndarray
    feature_scale: np.ndarray
    target_mean: float
    target_scale: float
    X_train: np.ndarray
    y_train: np.ndarray
    alpha: np.ndarray
    L: np.ndarray
    constant_value: float
    length_scale: np.ndarray
    nu: float
    noise_level: float
    jitter: float
    log_marginal_likelihood: float

    # ---- kernel ------------------------------------------------------------------
    def cross_kernel(self, A, B) -> np.ndarray:
        """k(A, B) of standardised points, without the white term (sklearn's kernel_(A, B))."""
        if self.nu != 2.5:
            raise ValueError(f"FittedGP evaluates the Matern 5/2 kernel only, not nu = {self.nu}")
        ls = self.length_scale
        a, b = A / ls, B / ls
        # squared distance summed feature by feature, in order (as scipy's cdist)
        d2 = np.subtract.outer(a[:, 0], b[:, 0])
        d2 *= d2
        for j in range(1, a.shape[1]):
            t = np.subtract.outer(a[:, j], b[:, j])
            t *= t
            d2 += t
        K = np.sqrt(d2, out=d2) * SQRT5
        K = (1.0 + K + K**2 / 3.0) * np.exp(-K)
        return self.constant_value * K

    @property
    def prior_variance(self) -> float:
        """k(z, z): the constant times Matern(0) = 1, plus the white noise (sklearn's kernel_.diag)."""
        return self.constant_value * 1.0 + self.noise_level

    # ---- prediction --------------------------------------------------------------
    def predict(self, Z, return_std: bool = True):
        """(mean, standard deviation) of the raw target at raw features Z (n, d); std None
        if not ``return_std`` (the triangular solve is then skipped)."""
        Z = np.asarray(Z, dtype=float)
        if Z.shape[0] > 1:
            # Several rows: the triangular solve becomes a BLAS-3 call, and OpenBLAS's threads on
            # a busy 2-core box made it 2-4x slower than one thread at every batch size measured
            # (2..5000 rows, benchmarks/bench_surrogate.py); one row is a BLAS-2 solve, unthreaded.
            # scipy's BLAS (its own OpenBLAS in the wheels, used by solve_triangular) loaded
            # before the limit, so that the limit covers it: without this import a first batch
            # prediction in a fresh process ran its solve on 2 threads (one standard deviation
            # in 300 came out 4e-13 relative away from the one-thread value).
            import scipy.linalg  # noqa: F401

            with blas_threads(1):
                return self._predict(Z, return_std)
        return self._predict(Z, return_std)

    def _predict(self, Z, return_std):
        # A fitted model's kernel stays finite (distances over its length scales); only a damaged
        # file (finite but absurd scales: validate() passes them) overflows: refused, never a NaN
        # answer or a numpy warning on the user's terminal.
        with np.errstate(over="ignore", invalid="ignore"):
            Zs = (Z - self.feature_mean) / self.feature_scale
            K = self.cross_kernel(Zs, self.X_train)
            m = (K @ self.alpha) * self.target_scale + self.target_mean
            s = None
            if return_std:
                from scipy.linalg import solve_triangular

                v = solve_triangular(self.L, K.T, lower=True, check_finite=False)
                var = self.prior_variance - np.einsum("ij,ij->j", v, v)
                s = np.sqrt(np.maximum(var, 0.0)) * self.target_scale
        if not (np.isfinite(m).all() and (s is None or np.isfinite(s).all())):
            raise InputError("the surrogate model's GP gives non-finite predictions at finite inputs: the model file "
                             "is damaged (rebuild it)")
        return m, s

    # ---- validation --------------------------------------------------------------
    def validate(self) -> "FittedGP":
        """Raise ValueError unless the fields are what a fit writes: float64 arrays of consistent
        shapes (n training rows, d features: X_train (n, d), y_train and alpha (n,), L (n, n);
        feature_mean, feature_scale, length_scale (d,)), finite, positive scales, and finite float
        scalars; nu 2.5. A loaded file is checked with it (surrogate.persist), so that a damaged or
        re-assembled file (arrays swapped between members) is refused at load, not by numpy
        inside a query."""
        arrays = {k: getattr(self, k, None) for k in ("feature_mean", "feature_scale", "X_train", "y_train", "alpha",
                                                      "L", "length_scale")}
        for k, v in arrays.items():
            if type(v) is not np.ndarray or v.dtype != np.float64:
                raise ValueError(f"FittedGP.{k} is a {type(v).__name__} (dtype {getattr(v, 'dtype', None)}), "
                                 "not a float64 array")
            if not np.isfinite(v).all():
                raise ValueError(f"FittedGP.{k} holds non-finite values")
        X = arrays["X_train"]
        if X.ndim != 2 or X.shape[0] < 1 or X.shape[1] < 1:
            raise ValueError(f"FittedGP.X_train has shape {X.shape}, not (rows, features)")
        n, d = X.shape
        want = {"feature_mean": (d,), "feature_scale": (d,), "length_scale": (d,), "y_train": (n,), "alpha": (n,),
                "L": (n, n)}
        for k, shape in want.items():
            if arrays[k].shape != shape:
                raise ValueError(f"FittedGP.{k} has shape {arrays[k].shape}, not {shape} "
                                 f"({n} training rows, {d} features)")
        for k in ("target_mean", "target_scale", "constant_value", "nu", "noise_level", "jitter",
                  "log_marginal_likelihood"):
            v = getattr(self, k, None)
            if type(v) is not float or not math.isfinite(v):
                raise ValueError(f"FittedGP.{k} is {v!r}, not a finite float")
        if not (np.all(arrays["feature_scale"] > 0) and np.all(arrays["length_scale"] > 0) and self.target_scale > 0
                and self.constant_value > 0 and self.noise_level >= 0):
            raise ValueError("FittedGP has a scale, length scale, constant or noise level out of range")
        if self.nu != 2.5:
            raise ValueError(f"FittedGP evaluates the Matern 5/2 kernel only, not nu = {self.nu}")
        return self

    # ---- description -------------------------------------------------------------
    def __str__(self) -> str:
        """The fitted kernel in scikit-learn's notation (as str(GaussianProcessRegressor.kernel_))."""
        ls = ", ".join(f"{v:.3g}" for v in np.atleast_1d(self.length_scale))
        return (f"{math.sqrt(self.constant_value):.3g}**2 * Matern(length_scale=[{ls}], nu={self.nu:.3g}) "
                f"+ WhiteKernel(noise_level={self.noise_level:.3g})")

    @property
    def kernel_(self) -> str:
        """str(self): for callers that printed GaussianProcessRegressor.kernel_."""
        return str(self)

    # ---- from scikit-learn -------------------------------------------------------
    @classmethod
    def from_sklearn(cls, gp, feature_mean, feature_scale, target_mean, target_scale, *, check=True) -> "FittedGP":
        """The fitted attributes of a GaussianProcessRegressor (kernel
        ConstantKernel * Matern + WhiteKernel, ``normalize_y=False``) fitted on standardised
        features and target, with that standardisation. ``check``: compare the numpy kernel
        with the fitted ``kernel_`` (:meth:`check_kernel`)."""
        kernel = gp.kernel_
        try:
            const, matern, white = kernel.k1.k1, kernel.k1.k2, kernel.k2
            names = (type(kernel).__name__, type(kernel.k1).__name__, type(const).__name__, type(matern).__name__,
                     type(white).__name__)
        except AttributeError:
            names = (type(kernel).__name__,)
        if names != ("Sum", "Product", "ConstantKernel", "Matern", "WhiteKernel"):
            raise ValueError(f"FittedGP needs a ConstantKernel * Matern + WhiteKernel GP, got {kernel}")
        if getattr(gp, "normalize_y", False):
            raise ValueError("FittedGP needs a GP fitted with normalize_y=False (the model owns the scaling)")
        n_features = gp.X_train_.shape[1]
        out = cls(feature_mean=np.array(feature_mean, dtype=float), feature_scale=np.array(feature_scale, dtype=float),
                  target_mean=float(target_mean), target_scale=float(target_scale),
                  X_train=np.array(gp.X_train_, dtype=float), y_train=np.array(gp.y_train_, dtype=float),
                  alpha=np.array(gp.alpha_, dtype=float), L=np.array(gp.L_, dtype=float),
                  constant_value=float(const.constant_value),
                  length_scale=np.array(np.broadcast_to(np.asarray(matern.length_scale, dtype=float), (n_features,))),
                  nu=float(matern.nu), noise_level=float(white.noise_level), jitter=float(gp.alpha),
                  log_marginal_likelihood=float(gp.log_marginal_likelihood_value_))
        if check:
            out.check_kernel(kernel)
        return out

    def check_kernel(self, kernel, n_random: int = 16, rtol: float = 1e-12) -> float:
        """Largest difference of :meth:`cross_kernel` / :attr:`prior_variance` from a fitted
        sklearn kernel (training points against themselves, random points against the training
        points, the diagonal), relative to the constant c; raises RuntimeError above ``rtol``."""
        rng = np.random.default_rng(0)
        X = self.X_train
        R = rng.normal(scale=1.5, size=(n_random, X.shape[1]))
        worst = 0.0
        for A in (X, R):
            worst = max(worst, float(np.max(np.abs(self.cross_kernel(A, X) - kernel(A, X)))))
        worst = max(worst, float(np.max(np.abs(self.prior_variance - kernel.diag(R)))))
        worst /= self.constant_value
        if not worst <= rtol:
            raise RuntimeError(f"the numpy Matern evaluator differs from sklearn's fitted kernel {kernel} by "
                               f"{worst:.3g} of its scale (> {rtol:g}): FittedGP must not be used")
        return worst


def fit_gp(Z, target, *, n_restarts_optimizer: int = 1, random_state=0, length_scale_bounds=(1e-2, 1e3),
           noise_bounds=(1e-12, 1e-2)) -> FittedGP:
    """A Matern 5/2 ARD GP on standardised features Z (n, d) and a standardised target (n,).

    The target is standardised here (mean 0, standard deviation 1, as ``normalize_y=True``
    would do inside sklearn) and the GP is fitted with ``normalize_y=False``, so that the
    model owns the scaling. Kernel: ConstantKernel(1, (1e-3, 1e3)) * Matern(ones,
    ``length_scale_bounds``, nu=2.5) + WhiteKernel(1e-6, ``noise_bounds``), hyperparameters by
    maximum likelihood (``n_restarts_optimizer`` restarts, ``random_state``), on one BLAS
    thread. Returns the :class:`FittedGP` (its kernel checked against sklearn's).
    """
    import warnings

    from sklearn.exceptions import ConvergenceWarning
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel
    Z = np.asarray(Z, dtype=float)
    target = np.asarray(target, dtype=float)
    mean = Z.mean(axis=0)
    scale = np.where(Z.std(axis=0) > 0, Z.std(axis=0), 1.0)
    # Smooth deterministic simulator: Matern 5/2 with one length scale per feature
    # (ARD), a small white term for the simulator's own discretisation noise.
    kernel = (ConstantKernel(1.0, (1e-3, 1e3)) * Matern(length_scale=np.ones(Z.shape[1]),
                                                        length_scale_bounds=length_scale_bounds, nu=2.5)
              + WhiteKernel(min(max(1e-6, noise_bounds[0]), noise_bounds[1]), noise_bounds))
    y_mean = float(np.mean(target))
    y_std = float(np.std(target))
    # a constant target: scale 1, as sklearn's _handle_zeros_in_scale does (tiny -> 1)
    y_std = y_std if y_std >= 10.0 * np.finfo(float).eps else 1.0
    gp = GaussianProcessRegressor(kernel=kernel, normalize_y=False, n_restarts_optimizer=n_restarts_optimizer,
                                  random_state=random_state)
    # A few hundred rows: multi-threaded BLAS gains nothing and, on a busy 2-core box,
    # oversubscription made the fit ~10x slower (20 s vs 2 s measured). One thread.
    with blas_threads(1), warnings.catch_warnings():
        # A length scale at its upper bound means "this feature does not matter" (friction
        # is already inside kD_eff for the GIWM twin, or held at 0 for FE): expected.
        warnings.simplefilter("ignore", ConvergenceWarning)
        gp.fit((Z - mean) / scale, (target - y_mean) / y_std)
    return FittedGP.from_sklearn(gp, mean, scale, y_mean, y_std)


class EstimatorParams:
    """scikit-learn's estimator protocol for a regressor, without importing scikit-learn.

    ``get_params`` / ``set_params`` read the parameter names from ``__init__``'s signature (as
    ``sklearn.base.BaseEstimator`` does: ``__init__`` stores each argument under its own name),
    ``__repr__`` shows the parameters that differ from their defaults, ``score`` is R^2 of
    ``predict`` (as ``RegressorMixin.score``), so ``sklearn.base.clone`` and the usual
    parameter handling work.
    """

    _estimator_type = "regressor"

    @classmethod
    def _get_param_names(cls) -> list[str]:
        init = cls.__init__
        if init is object.__init__:
            return []
        params = [p for p in inspect.signature(init).parameters.values() if p.name != "self"]
        for p in params:
            if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
                raise RuntimeError(f"{cls.__name__}.__init__ must name its parameters (no *args / **kwargs)")
        return sorted(p.name for p in params)

    def get_params(self, deep: bool = True) -> dict:
        out = {}
        for name in self._get_param_names():
            value = getattr(self, name)
            if deep and hasattr(value, "get_params") and not isinstance(value, type):
                out.update((f"{name}__{k}", v) for k, v in value.get_params().items())
            out[name] = value
        return out

    def set_params(self, **params):
        if not params:
            return self
        valid = self.get_params(deep=True)
        nested: dict = {}
        for key, value in params.items():
            name, delim, sub = key.partition("__")
            if name not in valid:
                raise ValueError(f"invalid parameter {name!r} for estimator {type(self).__name__}; "
                                 f"valid parameters are {self._get_param_names()}")
            if delim:
                nested.setdefault(name, {})[sub] = value
            else:
                setattr(self, name, value)
                valid[name] = value
        for name, sub in nested.items():
            valid[name].set_params(**sub)
        return self

    def __repr__(self) -> str:
        defaults = {p.name: p.default for p in inspect.signature(type(self).__init__).parameters.values()}
        shown = []
        for name, value in self.get_params(deep=False).items():
            default = defaults.get(name, inspect.Parameter.empty)
            try:
                same = default is not inspect.Parameter.empty and bool(value == default)
            except (TypeError, ValueError):  # arrays and the like: show them
                same = False
            if not same:
                shown.append(f"{name}={value!r}")
        return f"{type(self).__name__}({', '.join(shown)})"

    def score(self, X, y, sample_weight=None) -> float:
        """R^2 of ``predict(X)`` against y (sklearn's r2_score: 1 - SS_res / SS_tot, weighted;
        a constant y gives 1 for a perfect prediction and 0 otherwise)."""
        y = np.asarray(y, dtype=float).ravel()
        pred = np.asarray(self.predict(X), dtype=float).ravel()
        w = np.ones_like(y) if sample_weight is None else np.asarray(sample_weight, dtype=float).ravel()
        ss_res = float(np.sum(w * (y - pred) ** 2))
        ss_tot = float(np.sum(w * (y - np.average(y, weights=w)) ** 2))
        if ss_tot == 0.0:
            return 1.0 if ss_res == 0.0 else 0.0
        return 1.0 - ss_res / ss_tot
