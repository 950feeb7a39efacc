"""Checks of a stored Gaussian-process fit (surrogate.gp.FittedGP) against scikit-learn.

A shipped model stores the Cholesky factor L and the weights alpha that scikit-learn computed
on the machine that built it. A refit today, on another LAPACK/BLAS build, computes the same
factor only up to round-off, amplified by the condition of the kernel matrix K (6.8e8 for
the shipped pin-on-disc model: the refit's L differs by 8e-12, its alpha by 1.2e-8 relative).
So the checks are split in two, each with the tolerance its computation allows:

* ``assert_refit_agrees``: the stored (L, alpha) and a refit are both backward-stable solutions
  of one system. Each factor's backward error is measured, ``eta = ||L L^T - K||_2 / ||K||_2``
  (Higham, Accuracy and Stability, Thm 10.3: eta <= gamma_{n+1} ~ (n+1) u); to first order the
  two factors and weights then differ by at most ``kappa(K) (eta_stored + eta_refit)`` relative
  (Sun 1991 for the Cholesky factor, the standard linear-system bound for alpha), with a
  safety of 2 on the first-order bound. The stored factor's own backward error must be the
  round-off level of a Cholesky factorisation (elementwise, Thm 10.3), so a stale or wrong
  factor is caught however well conditioned K is.
* ``sklearn_on_stored``: scikit-learn's regressor holding the stored factors (its own fitted
  attributes L_ and alpha_ set to them), so that comparing predictions tests the algebra
  (same operations on the same numbers: round-off only, 1e-12) independently of the refit.
"""
from __future__ import annotations

import numpy as np


def sklearn_refit(fitted):
    """scikit-learn's GaussianProcessRegressor with a FittedGP's hyperparameters held fixed
    (optimizer=None), fitted on its stored standardised data, on one BLAS thread as fit_gp runs."""
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel
    from threadpoolctl import threadpool_limits

    kernel = (ConstantKernel(fitted.constant_value, "fixed") * Matern(fitted.length_scale, "fixed", nu=fitted.nu)
              + WhiteKernel(fitted.noise_level, "fixed"))
    gp = GaussianProcessRegressor(kernel, alpha=fitted.jitter, optimizer=None, normalize_y=False)
    with threadpool_limits(limits=1):
        return gp.fit(fitted.X_train, fitted.y_train)


def sklearn_on_stored(fitted):
    """A refit whose factor and weights are replaced by the stored ones (see the module doc)."""
    gp = sklearn_refit(fitted)
    gp.L_, gp.alpha_ = np.array(fitted.L), np.array(fitted.alpha)
    return gp


def kernel_matrix(gp, fitted) -> np.ndarray:
    """K = k(X, X) + jitter I, as GaussianProcessRegressor.fit builds it."""
    K = gp.kernel_(fitted.X_train)
    K[np.diag_indices_from(K)] += fitted.jitter
    return K


def _backward_error(L, K) -> float:
    return float(np.linalg.norm(L @ L.T - K, 2) / np.linalg.norm(K, 2))


def assert_refit_agrees(fitted, gp=None) -> None:
    """The stored (L, alpha) of ``fitted`` against a refit ``gp`` (sklearn_refit), see module doc."""
    gp = sklearn_refit(fitted) if gp is None else gp
    K = kernel_matrix(gp, fitted)
    n, u = len(K), np.finfo(float).eps / 2
    L, alpha = np.asarray(fitted.L), np.asarray(fitted.alpha)
    # the stored factor is a Cholesky factor of today's K, elementwise (Higham Thm 10.3), with
    # 10 u |K| for the kernel's own evaluation (a distance, a sqrt and an exp per element)
    absL = np.abs(L)
    bound = (n + 1) * u / (1 - (n + 1) * u) * (absL @ absL.T) + 10 * u * np.abs(K)
    assert np.all(np.abs(L @ L.T - K) <= bound), "the stored factor is not a Cholesky factor of the kernel matrix"
    # ... and alpha solves K alpha = y backward-stably (Thm 10.4: gamma_{3n+1} |L||L^T| |alpha|)
    g3n = (3 * n + 1) * u / (1 - (3 * n + 1) * u)
    resid = np.abs(K @ alpha - fitted.y_train)
    assert np.all(resid <= g3n * (absL @ (absL.T @ np.abs(alpha))) + 10 * u * (np.abs(K) @ np.abs(alpha))), \
        "the stored weights do not solve K alpha = y"
    kappa = np.linalg.cond(K)
    rel = 2.0 * kappa * (_backward_error(L, K) + _backward_error(gp.L_, K))
    assert np.linalg.norm(gp.L_ - L) <= rel * np.linalg.norm(L, 2), "refit factor beyond kappa * backward error"
    assert np.linalg.norm(gp.alpha_ - alpha) <= rel * np.linalg.norm(alpha), "refit weights beyond kappa * error"


def sklearn_predict(gp, fitted, Z):
    """sklearn's predict at raw features Z, with the FittedGP's standardisation (as the model
    before surrogate.gp predicted: kernel_, X_train_, alpha_, L_ and the stored scaling)."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        m, s = gp.predict((Z - fitted.feature_mean) / fitted.feature_scale, return_std=True)
    return m * fitted.target_scale + fitted.target_mean, s * fitted.target_scale
