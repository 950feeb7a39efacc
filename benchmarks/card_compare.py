"""Two gear surrogate builds scored on the same held-out FE runs: the new card's.

A rebuild on a changed FE (e.g. the FE converged above a contact ratio of 2) changes both the training runs
and the held-out runs. The old card's figures are the old model against the old FE: they cannot be set
beside the new card's. This script scores the OLD model on the NEW card's held-out cases (each draw rebuilt
with ``holdout_design``, each case's FE life the new card's ``fe_life_tau``, the surrogate's life and band
from ``versus_fe``: the very pass the build scores with) and prints, per draw and per regime, both models'
median and max life error and band coverage against the targets of the new card.

    python benchmarks/card_compare.py NEW_CARD.json                   # old = the shipped model
    python benchmarks/card_compare.py NEW_CARD.json --old MODEL.skops
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import pandas as pd

from lifepredict.gears.surrogate_adaptive import holdout_design
from lifepredict.gears.surrogate_build import shipped_model_path, versus_fe
from lifepredict.gears.surrogate_doe import case_of
from lifepredict.gears.surrogate_life import load_gear_model
from surrogate.gear_build import holdout_by_regime, holdout_path_end, holdout_summary

from card_path_end import draws   # the card's held-out draws (a sibling script: benchmarks/ is on sys.path)

COLUMNS = ("n", "median_abs_life_error", "max_abs_life_error", "coverage")


def old_on_new(old_model, card: dict, which: str, cases: list[dict]) -> pd.DataFrame:
    """The old model's ``versus_fe`` rows on the new card's cases of one draw (same FE lives)."""
    design = holdout_design(card, which)
    rows = []
    for c in cases:
        scene, stage = case_of(design.iloc[c["case_id"]]).scene_and_stage()
        rows.append({"case_id": c["case_id"], **versus_fe(old_model, scene, stage, c["fe_life_tau"])})
    return pd.DataFrame(rows)


def _summaries(t: pd.DataFrame) -> dict:
    out = {"all": holdout_summary(t), "path-end zone": holdout_path_end(t)}
    out.update({r["regime"]: r for r in holdout_by_regime(t)})
    return out


def compare(card: dict, old_model) -> pd.DataFrame:
    rows = []
    for name, d, which in draws(card):
        new = pd.DataFrame(d["cases"])
        old = old_on_new(old_model, card, which, d["cases"])
        s_new, s_old = _summaries(new), _summaries(old)
        for key in s_new:
            row = {"draw": name, "cases": key}
            for label, s in (("new", s_new[key]), ("old", s_old.get(key, {}))):
                row.update({f"{label}_{k}": s.get(k) for k in COLUMNS if not (label == "old" and k == "n")})
            rows.append(row)
    return pd.DataFrame(rows)


def regimes_meeting(table: pd.DataFrame, targets: dict) -> pd.DataFrame:
    """Per draw, how many regimes (not "all", not the zone) meet every target, for the new and the old model."""
    reg = table[~table["cases"].isin(["all", "path-end zone"])]

    def meets(t, label):
        return ((t[f"{label}_median_abs_life_error"] <= targets["median_abs_life_error"])
                & (t[f"{label}_max_abs_life_error"] <= targets["max_abs_life_error"])
                & (t[f"{label}_coverage"] >= targets["coverage"]))

    return pd.DataFrame([{"draw": d, "regimes": len(t), "new_meeting": int(meets(t, "new").sum()),
                          "old_meeting": int(meets(t, "old").sum())} for d, t in reg.groupby("draw", sort=False)])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("card", help="the new build's card (JSON)")
    ap.add_argument("--old", default=str(shipped_model_path()), help="the old model (default: the shipped one)")
    args = ap.parse_args(argv)
    card = json.loads(Path(args.card).read_text(encoding="utf-8"))
    table = compare(card, load_gear_model(args.old))
    targets = (card.get("adaptive") or {}).get("targets")
    print(f"targets: {targets}")
    with pd.option_context("display.width", 220, "display.max_rows", 200, "display.float_format", "{:.4f}".format):
        print(table.to_string(index=False))
        if targets:
            print(regimes_meeting(table, targets).to_string(index=False))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
