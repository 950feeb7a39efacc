"""The transient low fidelity of the gear surrogate (``GearWearSurrogate(transient=True)``, theory §8.11).

The fast model's quasi-steady load sharing holds once the wear has outgrown the tooth deflection. Before, the
deflection shares the load between the engaged pairs (the elastic sharing of unworn teeth,
``lifepredict.gears.wear.equal_share_rates``), and the flank's deepest point wears faster than the fast model
says. These are the terms of that transient, and their coefficients (least squares or Huber's loss).

Layer: ``surrogate`` (numpy, scikit-learn, lifepredict.errors).
"""
from __future__ import annotations

import numpy as np


def transient_terms(t) -> np.ndarray:
    """Rows x 2: log(elastic_at_peak) and log(elastic_peak) (``descriptors_from_pass``) times load group / H, of a
    table ``t`` (dict of arrays or DataFrame) with those columns, ``load_group`` and ``wear`` (H).

    Why (theory §8.11). The quasi-steady sharing of the fast model holds once the wear has outgrown the tooth
    deflection; before, the deflection shares the load (the elastic sharing) and the deepest point wears faster,
    by the factor e = ``elastic_at_peak``, for a wear of the order of the deflection, c x load group (in H). Its
    life is then shorter than H / r0 by log(tau_fast / tau) ~ (c load group / H) log e (to first order in
    c load group / H): a term linear in these columns, whose coefficients the fit learns (``transient_coef_``).
    On the ninth build's held-out FE runs at 10-100 load groups, the first term correlates with the fast model's
    log life error by 0.85 (docs/gear_surrogate.md, "A transient low fidelity")."""
    from lifepredict.errors import InputError

    lg = np.asarray(t["load_group"], dtype=float) / np.asarray(t["wear"], dtype=float)
    e = [np.asarray(t[k], dtype=float) for k in ("elastic_at_peak", "elastic_peak")]
    if not all(np.all(np.isfinite(v) & (v > 0)) for v in e):
        # both sharings load every engaged pair, so a rate ratio is > 0; anything else is a damaged table
        raise InputError("the transient low fidelity needs elastic_at_peak and elastic_peak > 0 (rate ratios)")
    return np.column_stack([np.log(v) * lg for v in e])


#: how ``transient_coef`` fits b: least squares, or Huber's loss (robust to rows the transient cannot explain)
TRANSIENT_FITS = ("lstsq", "huber")
#: Huber's threshold in units of the residuals' scale, the textbook value: 95 % of least squares' efficiency when
#: the residuals are Gaussian (Huber 1981, Robust Statistics, section 4.6), not tuned on our runs
HUBER_EPSILON = 1.35


def transient_coef(T, y, fit: str = "lstsq") -> np.ndarray:
    """The coefficients b of the transient low fidelity log tau = log(H / r0) - T b, fitted to the FE's
    log(tau r0 / H) = y on -T (``transient_terms``) over every training row (a linear mean of the GP).

    ``fit`` "lstsq": least squares. "huber": Huber's loss (``sklearn.linear_model.HuberRegressor``, its scale
    estimated with b, ``HUBER_EPSILON``): rows departing from the fast model by far more than any transient does
    weigh linearly, not quadratically. Why: the rows of a flank whose unworn rate r0 is small (the FE wears it
    up to 18x faster than H / r0 says, a departure of the worn mesh, not of the sharing's transient) are 1 % of
    the tenth build's 651 rows and pull the least-squares b away from the rest (docs/gear_surrogate.md, "A robust
    transient"); the GP learns those rows either way."""
    T, y = np.asarray(T, dtype=float), np.asarray(y, dtype=float)
    if fit == "lstsq":
        coef, *_ = np.linalg.lstsq(T, -y, rcond=None)
        return coef
    if fit != "huber":
        from lifepredict.errors import InputError

        raise InputError(f"transient_fit must be one of {TRANSIENT_FITS}, got {fit!r}")
    from sklearn.linear_model import HuberRegressor

    if not np.any(y):   # no departure at all (e.g. Winkler runs): b = 0, where the scale would have no minimum
        return np.zeros(T.shape[1])
    h = HuberRegressor(epsilon=HUBER_EPSILON, alpha=0.0, fit_intercept=False, max_iter=1000)
    return np.asarray(h.fit(T, -y).coef_, dtype=float)
