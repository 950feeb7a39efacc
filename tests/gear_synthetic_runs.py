"""Synthetic training runs of the gear surrogate whose FE/fast departure is known: the curve points a fit takes
(``surrogate.gear_model.curve_points`` with the flank descriptors), for the tests of the correction's shrinkage
and of the band's calibration per zone and per regime."""
from __future__ import annotations

import math

import numpy as np

from surrogate.gear_model import WEAR_LEVELS


def run_points(k: int, rng, departure, wear_over_load, *, edge_lo=0.5, edge_hi=0.5, peak_at=0.1,
               contact_ratio=1.6, elastic_at_peak=1.0, elastic_peak=1.0) -> list[dict]:
    """The curve points (one per WEAR_LEVELS) of synthetic run ``k`` over the narrow micro-gear space: its groups
    drawn from ``rng``, then its departure c = ``departure(groups, rng)``, then its allowable wear
    ``wear_over_load(rng)`` load groups; FE tau = (H / r0) exp(c) with r0 = 0.5, the same c at every level (a
    run-level departure); the flank descriptors as given (the elastic ones 1: no transient)."""
    g = {"z1": float(rng.integers(14, 40)), "ratio": float(rng.uniform(1.0, 4.0)), "x1": float(rng.uniform(0, .5)),
         "x2": float(rng.uniform(0, .5)), "load_group": float(10 ** rng.uniform(-6, -4)), "freq_ratio": 1.0,
         "nu": 0.3, "internal": False}
    c = departure(g, rng)
    r0, hmax = 0.5, wear_over_load(rng) * g["load_group"]
    return [{**g, "z2": g["z1"] * g["ratio"], "wear_group": hmax, "design_key": f"run{k:03d}", "case_id": k,
             "flank": 1, "level": lv, "wear": lv * hmax, "tau": lv * hmax / r0 * np.exp(c), "r0": r0,
             "edge_lo": edge_lo, "edge_hi": edge_hi, "peak_at": peak_at, "contact_ratio": contact_ratio,
             "elastic_at_peak": elastic_at_peak, "elastic_peak": elastic_peak}
            for lv in WEAR_LEVELS]


def two_kinds(n_first: int, n_second: int, seed: int, first: dict, second: dict):
    """The curve points (a DataFrame) of ``n_first`` runs of one kind then ``n_second`` of another, from one seeded
    rng: each kind a dict of ``run_points``' ``departure``, ``wear_over_load`` and descriptors."""
    import pandas as pd

    rng = np.random.default_rng(seed)
    return pd.DataFrame([p for k in range(n_first + n_second)
                         for p in run_points(k, rng, **(first if k < n_first else second))])


def fit_closed_form(points, **params):
    """A gear surrogate fitted to synthetic points over the narrow space: the shrinkage and noise floor of the
    adaptive build, the left-out folds in closed form (``cv_refit=False``: the hyper-parameters fixed);
    ``params``: further ``GearWearSurrogate`` parameters (e.g. ``band_narrow``)."""
    from lifepredict.gears.surrogate_model import GearWearSurrogate
    from surrogate.gear_doe import GearDesignSpace

    return GearWearSurrogate(cv_refit=False, fe_noise=0.005, shrinkage="loo", n_jobs=1, **params).fit(
        points, GearDesignSpace().to_dict())


def conformal_rank(z, band_sigma: float, floor: float | None = 1.0) -> float:
    """The tests' reference for ``surrogate.gear_loo.band_factor``, written out: the ceil((n + 1) 0.9)-th
    smallest z over band_sigma, at least ``floor`` (1: a band that never narrows; None: unclipped)."""
    z = np.sort(np.asarray(z, dtype=float))
    r = float(z[math.ceil((z.size + 1) * 0.9) - 1] / band_sigma)
    return r if floor is None else max(floor, r)
