"""Where to run the next FE runs of an adaptive gear surrogate design (issue 22 item 2): the candidates
whose band is widest, a batch at a time.

The band of a candidate is ``band_sigma`` x its (calibrated) GP standard deviation at its life; the
widest is the one the model knows least. A batch is picked greedily: the widest candidate, then the
GP's posterior CONDITIONED on an observation there (the GP's own noise level), then the widest under
that, and so on. The posterior covariance of a GP does not depend on the observed values, so the
conditioning is exact without knowing what the FE run will give (no "kriging believer" value is
needed): with S the candidates' posterior covariance of the latent function (the band's variance is
diag S + noise, as ``gp.predict``'s) and i the pick,

    S <- S - S[:, i] S[i, :] / (S[i, i] + noise)

and a batch of k spreads over the candidates instead of k copies of one neighbourhood.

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
