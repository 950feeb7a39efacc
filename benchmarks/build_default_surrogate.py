"""Build the shipped default surrogate: surrogate/data/default_surrogate.skops (+ .json model card).

FE-trained (fem.wear_scenes.simulate_pin_wear) with the settings of ``surrogate.build.DEFAULT_BUILD``,
carrying the Si3N4 calibration window of theory §3.4 (lifepredict/data/si3n4_calibration.json).
The design stacks two seeded LHS blocks: 32 frictionless cases (seed 0, axisymmetric FE) and
30 cases over friction 0..1 (seed 2, the 3D frictional FE), so the model answers mu 0..1.
The sweep cache lives in --work (default ./default-surrogate-build), so a rerun is quick.
From scratch: about 5 min on 2 busy cores (measured 2026-12-16, docs/surrogate.md: axisymmetric
cases 1-15 s, 3D cases 0.3-2 s each, the GP fit on ~680 rows about a minute).

    python benchmarks/build_default_surrogate.py --jobs 2 [--work DIR] [--low-fidelity giwm|none]

(``lifepredict surrogate build`` makes single-block designs; the friction block is this script's.)

The calibration window is metadata (the default window of a query, ``WearSurrogate.query``; not in the
training data nor its hashes): after the shipped calibration is refitted it is rewritten, not rebuilt,

    python benchmarks/build_default_surrogate.py --rewindow

sets the model's ``calibration_window`` to lifepredict/data/si3n4_calibration.json's window, checks that
the training hashes and the predictions are unchanged, and writes the model and its card.

Files from before ``surrogate.gp`` (scikit-learn GP objects inside) are converted, not rebuilt:

    python benchmarks/build_default_surrogate.py --convert-legacy OLD.skops

reads OLD.skops (skops + scikit-learn), replaces each GP by the ``FittedGP`` of its fitted
attributes (``surrogate.persist.convert_legacy_file``: checked to predict what the scikit-learn
GP predicted, to 1e-12), writes the shipped model and updates the model card's file size; the
training data, hashes and everything else in the model stay as they were.
"""
from __future__ import annotations

import argparse
import json
import time

from lifepredict.calibration.window import WearCalibration
from surrogate.build import DEFAULT_BUILD, DEFAULT_CALIBRATION, DEFAULT_CARD, DEFAULT_MODEL, build_surrogate, \
    default_space, write_card
from surrogate.simulators import SolverSettings


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--work", default="default-surrogate-build")
    ap.add_argument("--low-fidelity", choices=("giwm", "none"), default=DEFAULT_BUILD["low_fidelity"] or "none")
    ap.add_argument("--convert-legacy", metavar="OLD", help="convert a pre-FittedGP model file instead of building")
    ap.add_argument("--rewindow", action="store_true", help="record the shipped calibration's window, no rebuild")
    args = ap.parse_args()
    if args.rewindow:
        rewindow()
        return
    if args.convert_legacy:
        convert(args.convert_legacy)
        return
    cfg = DEFAULT_BUILD
    window = WearCalibration.load(DEFAULT_CALIBRATION).window.to_dict()
    t0 = time.perf_counter()
    res = build_surrogate(args.work, simulator=cfg["simulator"], n_cases=cfg["n_cases"], seed=cfg["seed"],
                          n_jobs=args.jobs, settings=SolverSettings(fe_mesh_size=cfg["fe_mesh_size"],
                                                                    fe_tolerance=cfg["fe_tolerance"]),
                          space=default_space(cfg["simulator"], cfg["friction_max"]),
                          low_fidelity=None if args.low_fidelity == "none" else args.low_fidelity,
                          low_cases=cfg["low_cases"], low_seed=cfg["low_seed"], calibration_window=window,
                          friction_cases=cfg["friction_cases"], friction_seed=cfg["friction_seed"],
                          friction_range=tuple(cfg["friction_range"]),
                          on_case=lambda i, n, k: print(f"  case {i}/{n} ({k})", flush=True),
                          model_path=DEFAULT_MODEL)
    card = write_card(res, DEFAULT_CARD)
    print(f"wrote {res.path} ({res.path.stat().st_size / 1024:.0f} kB) and {card}")
    print(f"  {res.sweep.provenance['n_cases']} FE cases ({res.sweep.n_run} run, {res.sweep.n_cached} cached) "
          f"in {res.sweep.wall_s:.1f} s on {args.jobs} jobs; fit {res.fit_s:.1f} s; total {time.perf_counter() - t0:.1f} s")
    if res.low_sweep is not None:
        print(f"  low fidelity: {res.low_sweep.provenance['n_cases']} GIWM cases in {res.low_sweep.wall_s:.1f} s")
    print(f"  envelope {res.model.envelope_}")
    print(f"  training hash {res.model.training_hash_}")


def rewindow():
    import numpy as np

    from surrogate.persist import load_model, save_model

    model = load_model(DEFAULT_MODEL)
    old, window = model.calibration_window, WearCalibration.load(DEFAULT_CALIBRATION).window.to_dict()
    hashes = (model.training_hash_, model.source_table_hash_)
    X = np.array([[0.2, 0.794, 161290.0, 13.5e-9, 0.0, s] for s in np.geomspace(1.0, 5e5, 50)])
    before = model.predict_interval(X, allow_extrapolation=True)
    model.calibration_window = window
    save_model(model, DEFAULT_MODEL)
    again = load_model(DEFAULT_MODEL)
    if (again.training_hash_, again.source_table_hash_) != hashes or again.calibration_window != window:
        raise SystemExit("rewindow changed the model's training hashes or did not store the window")
    if not all(np.array_equal(a, b) for a, b in zip(before, again.predict_interval(X, allow_extrapolation=True))):
        raise SystemExit("rewindow changed the model's predictions")
    card = json.loads(DEFAULT_CARD.read_text(encoding="utf-8"))
    card["calibration_window"] = window
    card["size_bytes"] = DEFAULT_MODEL.stat().st_size
    DEFAULT_CARD.write_text(json.dumps(card, indent=2) + "\n", encoding="utf-8")
    print(f"calibration window {old} -> {window}; {DEFAULT_MODEL} and {DEFAULT_CARD} rewritten (hashes unchanged)")


def convert(old):
    from surrogate.persist import convert_legacy_file, load_model

    path = convert_legacy_file(old, DEFAULT_MODEL)
    card = json.loads(DEFAULT_CARD.read_text(encoding="utf-8"))
    model = load_model(path)
    if (model.training_hash_, model.source_table_hash_) != (card["training_hash"], card["table_hash"]):
        raise SystemExit(f"{old} is not the model the card {DEFAULT_CARD} describes (training hashes differ)")
    card["size_bytes"] = path.stat().st_size
    DEFAULT_CARD.write_text(json.dumps(card, indent=2) + "\n", encoding="utf-8")
    print(f"converted {old} -> {path} ({card['size_bytes'] / 1024:.0f} kB); card {DEFAULT_CARD} updated")


if __name__ == "__main__":
    main()
