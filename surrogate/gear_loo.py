"""The leave-one-run-out calibration of the gear surrogate (``surrogate.gear_model.GearWearSurrogate``): the band
factor from left-out z-scores (split-conformal rank), per regime, the closed-form left-out GP of fixed kernel, and
the weight of the GP's correction that the left-out lives support.

Layer: ``surrogate`` (numpy, scipy; surrogate.gear_doe).
"""
from __future__ import annotations

import math

import numpy as np

from surrogate.gear_doe import regime_key

#: fewest left-out runs of a mesh kind for its own band calibration (else the overall one)
MIN_RUNS_PER_KIND = 10

#: the smallest band factor of a model that may narrow (``band_narrow``): the persisted factors must be > 0
NARROW_FLOOR = 1e-6


def band_factor(z, band_sigma: float, narrow: bool = False) -> float:
    """The factor on the GP's standard deviation that makes the ``band_sigma`` band cover 90 % of new runs, from
    left-out runs' z = |residual| / sd. Finite-sample (split-conformal) rank: the ceil((n + 1) 0.9)-th smallest
    of n exchangeable scores covers a new one with probability >= 0.9; the plain 0.9 quantile covers
    ~0.9 n/(n+1) and less (held-out 87 % with it on the first build of this design). ``narrow`` False: >= 1
    (never narrowed, the GP's own sd is a floor); True: the rank itself (below 1 where the GP's sd is
    pessimistic), at least ``NARROW_FLOOR``."""
    zs = np.sort(np.asarray(z, dtype=float))
    k = min(zs.size, math.ceil((zs.size + 1) * 0.9))
    return max(NARROW_FLOOR if narrow else 1.0, float(zs[k - 1]) / float(band_sigma))


def regime_band_scales(z, internal, decade, band_sigma: float, narrow: bool = False) -> dict:
    """Band factors per regime (mesh kind x decade) from the left-out runs' z = |residual| / sd at their life:
    ``band_factor`` of the regime's own z where it has >= MIN_RUNS_PER_KIND left-out runs, else of its decade's
    (both mesh kinds) where that has; a regime with neither has no entry (the mesh kind's factor holds there)."""
    z, internal, decade = np.asarray(z, float), np.asarray(internal, bool), np.asarray(decade, int)
    out = {}
    for d in np.unique(decade):
        in_dec = decade == d
        for flag in (False, True):
            cell = in_dec & (internal == flag)
            pick = cell if np.count_nonzero(cell) >= MIN_RUNS_PER_KIND else in_dec
            if np.count_nonzero(pick) >= MIN_RUNS_PER_KIND:
                out[regime_key(flag, d)] = band_factor(z[pick], band_sigma, narrow)
    return out


def block_loo(gp, y, life_rows, internal, folds) -> list:
    """Leave-one-run-out of a GP with its hyper-parameters FIXED (``cv_refit=False``), in closed form: with
    P = (K + noise I)^-1 and a run's rows B, the left-out mean residual is y_B - m_-B = (P_BB)^-1 (P y)_B and
    the left-out predictive covariance (P_BB)^-1 (Rasmussen & Williams 2006, section 5.4.2, by blocks). The
    refitting folds (the default) re-estimate the kernel too and cost one GP fit per run; this costs one
    inverse. Returns what ``left_out`` does per fold, at its life rows: FE y, left-out mean and standard
    deviation (log tau), mesh kind."""
    from scipy.linalg import cho_solve

    ys = gp.y_train    # the standardised y of the fit, in its order
    P = cho_solve((gp.L, True), np.eye(len(ys)))
    a = P @ ys
    out = []
    for fold in folds:
        idx = np.flatnonzero(fold)
        Pbb = P[np.ix_(idx, idx)]
        r = np.linalg.solve(Pbb, a[idx]) * gp.target_scale          # y - m_-B (raw units)
        sd = np.sqrt(np.maximum(np.diag(np.linalg.inv(Pbb)), 1e-300)) * gp.target_scale
        pick = life_rows[idx]
        out.append((y[idx][pick], y[idx][pick] - r[pick], sd[pick], internal[idx][pick]))
    return out


def loo_weight(y, m_loo) -> float:
    """The weight w in [0, 1] on the FE correction that minimises the leave-one-run-out squared life error
    sum (w m_-B - y)^2 (least squares through the origin, clipped): 0 when the left-out corrections do not
    predict the FE's departure from the fast model at all, 1 when they do it fully. The correction then
    stays 0 unless the runs it was not trained on insist (Rasmussen & Williams 2006, section 5.4.2: the
    leave-one-out predictive criterion in place of the marginal likelihood for what generalises)."""
    y, m = np.asarray(y, dtype=float), np.asarray(m_loo, dtype=float)
    mm = float(np.dot(m, m))
    return float(np.clip(np.dot(m, y) / mm, 0.0, 1.0)) if mm > 0 else 0.0
