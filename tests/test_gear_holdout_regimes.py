"""The gear surrogate card's held-out figures per regime (issue 22 item 2: mesh kind, decade of the allowable
wear over the load group, one or two materials; ``surrogate.gear_build.holdout_by_regime``). Reference: the
same figures computed by hand on a table whose regimes are known by construction."""
import numpy as np
import pandas as pd

from surrogate.gear_build import holdout_by_regime, holdout_summary


def _table():
    rng = np.random.default_rng(3)
    n = 24
    return pd.DataFrame({"error": rng.normal(0.0, 0.02, n), "covered": rng.random(n) < 0.9,
                         "internal": np.arange(n) % 2 == 1,
                         # 12 runs at 150..1100 (decades 1e2 and 1e3), 12 at 2e3..1.3e4 (1e3 and 1e4)
                         "wear_over_load": np.r_[np.linspace(150.0, 1100.0, 12), np.linspace(2e3, 1.3e4, 12)],
                         "two_materials": np.arange(n) % 3 == 0})


def test_each_regime_is_the_summary_of_its_own_rows():
    t = _table()
    rows = holdout_by_regime(t)
    assert sum(r["n"] for r in rows) == len(t)          # every run in exactly one regime
    for r in rows:
        lo, hi = r["wear_over_load_decade"]
        sel = ((t["internal"] == (r["mesh"] == "internal")) & (t["wear_over_load"] >= lo)
               & (t["wear_over_load"] < hi) & (t["two_materials"] == (r["materials"] == 2)))
        ref = holdout_summary(t[sel])
        assert r["n"] == ref["n"] > 0
        # same rows, same order statistics: equal to round-off (median / max / mean of the same floats)
        assert np.isclose(r["median_abs_life_error"], float(np.median(np.abs(t.loc[sel, "error"]))), rtol=1e-12)
        assert np.isclose(r["max_abs_life_error"], ref["max_abs_life_error"], rtol=1e-12)
        assert np.isclose(r["coverage"], float(t.loc[sel, "covered"].mean()), rtol=1e-12)
        assert r["regime"].startswith(r["mesh"])


def test_a_card_without_regime_columns_gives_one_regime():
    t = _table().drop(columns=["internal", "wear_over_load", "two_materials"])
    (row,) = holdout_by_regime(t)
    assert row["regime"] == "all" and row["n"] == len(t)


def test_the_fast_models_own_error_stands_beside_the_correction():
    """With the fast model's life beside the FE's, each regime also reports the fast model's error, the
    figure the FE correction has to beat (by hand: |tau_W / tau_FE - 1| of the regime's rows)."""
    t = _table()
    rng = np.random.default_rng(4)
    t["fe_life_tau"] = rng.uniform(1.0, 2.0, len(t))
    t["winkler_life_tau"] = t["fe_life_tau"] * (1.0 + rng.normal(0.0, 0.05, len(t)))
    for r in holdout_by_regime(t):
        lo, hi = r["wear_over_load_decade"]
        sel = ((t["internal"] == (r["mesh"] == "internal")) & (t["wear_over_load"] >= lo)
               & (t["wear_over_load"] < hi) & (t["two_materials"] == (r["materials"] == 2)))
        fast = np.abs(t.loc[sel, "winkler_life_tau"].to_numpy() / t.loc[sel, "fe_life_tau"].to_numpy() - 1.0)
        assert np.isclose(r["fast_median_abs_life_error"], np.median(fast), rtol=1e-12)
        assert np.isclose(r["fast_max_abs_life_error"], fast.max(), rtol=1e-12)
    assert "fast_median_abs_life_error" not in holdout_summary(_table())
