"""Where to run the next FE runs of an adaptive gear surrogate design (issue 22 item 2): the candidates
whose band is widest, a batch at a time (``widest_batch``), or, for part of a batch, the candidates beside
the training runs the model left out worst (``hardest_batch``).

The band of a candidate is ``band_sigma`` x its (calibrated) GP standard deviation at its life; the
widest is the one the model knows least. A batch is picked greedily: the widest candidate, then the
GP's posterior CONDITIONED on an observation there (the GP's own noise level), then the widest under
that, and so on. The posterior covariance of a GP does not depend on the observed values, so the
conditioning is exact without knowing what the FE run will give (no "kriging believer" value is
needed): with S the candidates' posterior covariance of the latent function (the band's variance is
diag S + noise, as ``gp.predict``'s) and i the pick,

    S <- S - S[:, i] S[i, :] / (S[i, i] + noise)

and a batch of k spreads over the candidates instead of k copies of one neighbourhood.

The band is the model's own doubt; where the FE departs from the fast model in a way no feature has
learned yet, the band can be narrow and the left-out error large (a contact ratio near 2, the deepest wear
at a path end: docs/gear_surrogate.md). ``hardest_batch`` takes the training runs by their leave-one-run-out
life error, largest first, and picks for each the candidate the GP correlates with it most (its kernel
k(z, x), the GP's own measure of "beside"), so that the next FE runs sample the zones where the model is
wrong, not only where it knows it does not know.

Layer: ``surrogate`` (numpy, scipy; the GP is ``surrogate.gp.FittedGP``).
"""
from __future__ import annotations

import numpy as np


def posterior_covariance(gp, Z) -> np.ndarray:
    """Posterior covariance of the latent function (standardised target units) of a ``surrogate.gp.FittedGP``
    at raw features Z (n, d): k(Z, Z) - v^T v with v = L^-1 k(X, Z); its diagonal plus the white noise is
    ``gp.predict``'s variance over ``target_scale``^2."""
    from scipy.linalg import solve_triangular

    Zs = (np.asarray(Z, dtype=float) - gp.feature_mean) / gp.feature_scale
    K = gp.cross_kernel(Zs, gp.X_train)
    v = solve_triangular(gp.L, K.T, lower=True, check_finite=False)
    return gp.cross_kernel(Zs, Zs) - v.T @ v


def widest_batch(gp, Z, k: int, scale=None) -> list[int]:
    """Indices of ``k`` candidate rows of Z (raw features, one row per candidate: its life) picked greedily
    by the widest band (module doc); ``scale``: per row the band's calibration factor (the model's
    ``band_scale_by_mesh_`` of the row's mesh kind), 1 if None. Ties: the first."""
    S = posterior_covariance(gp, Z)
    w = np.ones(len(S)) if scale is None else np.asarray(scale, dtype=float)
    picked: list[int] = []
    for _ in range(min(int(k), len(S))):
        var = np.diag(S) + gp.noise_level
        var[picked] = -np.inf
        i = int(np.argmax(w**2 * var))
        picked.append(i)
        S = S - np.outer(S[:, i], S[i, :]) / (S[i, i] + gp.noise_level)
    return picked


def hardest_batch(gp, Z, hard_X, hard_error, k: int, exclude=()) -> list[int]:
    """Indices of ``k`` candidate rows of Z (raw features) beside the training rows ``hard_X`` (raw features, the
    left-out runs at their life: ``GearWearSurrogate.cv_features_``), taken by ``hard_error`` (|left-out life
    error|) largest first: for each, the candidate not yet picked nor in ``exclude`` of the largest kernel
    correlation with it (module doc); round after round when ``k`` exceeds the hard rows. Ties: the first."""
    Zs = (np.asarray(Z, dtype=float) - gp.feature_mean) / gp.feature_scale
    Hs = (np.asarray(hard_X, dtype=float) - gp.feature_mean) / gp.feature_scale
    order = np.argsort(-np.abs(np.asarray(hard_error, dtype=float)), kind="stable")
    if order.size == 0:
        return []
    K = gp.cross_kernel(Hs[order], Zs)           # row i: the i-th hardest run against every candidate
    free = np.ones(len(Zs), dtype=bool)
    free[list(exclude)] = False
    picked: list[int] = []
    i = 0
    while len(picked) < int(k) and free.any():
        row = np.where(free, K[i % len(order)], -np.inf)
        j = int(np.argmax(row))
        picked.append(j)
        free[j] = False
        i += 1
    return picked
