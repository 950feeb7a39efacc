"""The path-end zone of a gear surrogate card's held-out draws (surrogate.gear_doe.in_path_end_zone).

For each draw of the card (the stop rule's, the one no rule read, the one with friction) it rebuilds the
held-out designs (``holdout_design``), computes each scored case's ``path_end_rate_ratio`` (the limiting
flank's unworn path-end rate over its deepest point's, ``initial_descriptors``: the pass ``versus_fe`` uses)
and prints the held-out figures inside and outside the zone, and by the ratio alone. A card written before
the cases carried the ratio gains it with ``--write`` (each case's field and each draw's ``path_end``
summary, ``surrogate.gear_build.holdout_path_end``); the figures are the card's own errors, nothing refitted.

    python benchmarks/card_path_end.py                       # the shipped card, print only
    python benchmarks/card_path_end.py CARD.json --write     # add the fields to CARD.json
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import pandas as pd

from lifepredict.files import atomic_write, to_jsonable
from lifepredict.gears.surrogate_adaptive import holdout_design
from lifepredict.gears.surrogate_build import shipped_card_path
from lifepredict.gears.surrogate_doe import case_of
from lifepredict.gears.surrogate_model import initial_descriptors
from surrogate.gear_build import holdout_path_end, holdout_summary
from surrogate.gear_doe import in_path_end_zone, path_end_rate_ratio


def draws(card: dict):
    """(name, the card's dict of the draw, which for holdout_design) of each held-out draw."""
    ad = card.get("adaptive") or {}
    if ad.get("stop_holdout"):
        yield "stop", ad["stop_holdout"], "stop"
    if card.get("holdout") and not (ad.get("reported_holdout") or {}).get("read_by_stop_rule", True):
        yield "reported", card["holdout"], "reported"
    if card.get("friction_holdout"):
        yield "friction", card["friction_holdout"], "friction"


def with_ratios(card: dict) -> dict:
    """``card`` with every scored case's ``path_end_rate_ratio`` and every draw's ``path_end`` (in place)."""
    for _, d, which in draws(card):
        design = holdout_design(card, which)
        for c in d["cases"]:
            descs = initial_descriptors(*case_of(design.iloc[c["case_id"]]).scene_and_stage())
            c["path_end_rate_ratio"] = path_end_rate_ratio(descs[c["surrogate_limiting_flank"] - 1])
        d["path_end"] = holdout_path_end(pd.DataFrame(d["cases"]))
    return card


def table(card: dict) -> pd.DataFrame:
    rows = []
    for name, d, _ in draws(card):
        t = pd.DataFrame(d["cases"])
        zone = pd.Series([in_path_end_zone(r, w) for r, w in zip(t["path_end_rate_ratio"], t["wear_over_load"])])
        for label, pick in (("in the zone", zone), ("low wear, not at a path end", ~zone & (t["wear_over_load"] < 100)),
                            ("100 load groups and more", t["wear_over_load"] >= 100)):
            s = holdout_summary(t[pick.to_numpy()]) if pick.any() else {"n": 0}
            rows.append({"draw": name, "cases": label, **{k: s.get(k) for k in
                                                          ("n", "median_abs_life_error", "max_abs_life_error", "coverage")}})
    return pd.DataFrame(rows)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("card", nargs="?", default=str(shipped_card_path()))
    ap.add_argument("--write", action="store_true", help="write the ratios and the zone summaries into the card")
    args = ap.parse_args(argv)
    path = Path(args.card)
    card = with_ratios(json.loads(path.read_text(encoding="utf-8")))
    with pd.option_context("display.width", 160, "display.float_format", "{:.4f}".format):
        print(table(card).to_string(index=False))
    if args.write:
        text = json.dumps(to_jsonable(card), indent=2) + "\n"   # as surrogate.gear_build.save_build writes it
        atomic_write(path, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))
        print(f"written: {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
