"""Rebuild the shipped gear wear surrogate (lifepredict/data/gear_surrogate.skops and its card).

    python benchmarks/build_gear_surrogate.py [--work DIR] [--jobs N] [--backend loky|dask]

The same build as ``lifepredict surrogate build-gear --work benchmarks/out/gear_surrogate --model
lifepredict/data/gear_surrogate.skops --named lifepredict/data/planetary_si3n4.toml --named
tests/data/spur_steel_m1_z20_40.toml`` (``lifepredict.gears.surrogate_build.rebuild``), with the
held-out table printed.

Runs (or reuses from DIR, default benchmarks/out/gear_surrogate) the seeded FE flank wear
sweep of ``lifepredict.gears.surrogate_build.DEFAULT_BUILD`` (36 training and 10 held-out
FE runs, 40 Winkler runs for the linearity check), fits, checks the held-out runs and writes
the model and its card (provenance, design space, held-out life errors and band coverage).
The FE runs take ~1 min each on this 2-core machine (two at a time with --jobs 2); a rerun
only runs what is missing. Prints the held-out table.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--work", default=str(ROOT / "benchmarks" / "out" / "gear_surrogate"),
                    help="sweep cache directory")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--backend", default="loky", choices=("loky", "dask"))
    ap.add_argument("--dask-address", default=None)
    ap.add_argument("--model", default=None, help="where to write the model (default: the shipped one)")
    args = ap.parse_args(argv)

    from lifepredict.gears.surrogate_build import rebuild, shipped_model_path

    t0 = time.perf_counter()

    def on_case(i, n, key):
        print(f"  case {i}/{n} {key}  {time.perf_counter() - t0:.0f} s", file=sys.stderr, flush=True)

    named = [ROOT / "lifepredict" / "data" / "planetary_si3n4.toml", ROOT / "tests" / "data" / "spur_steel_m1_z20_40.toml"]
    build, path = rebuild(args.work, args.model or shipped_model_path(), n_jobs=args.jobs, backend=args.backend,
                          dask_address=args.dask_address, on_case=on_case, named_scenes=named,
                          command="python benchmarks/build_gear_surrogate.py " + " ".join(argv or sys.argv[1:]))
    h = build.holdout
    print(f"model: {path} ({path.stat().st_size / 1e3:.0f} kB), {build.model.n_fe_runs_} FE runs, "
          f"band scale {build.model.band_scale_:.3g} (by mesh: "
          + ", ".join(f"{k} {v:.3g}" for k, v in build.model.band_scale_by_mesh_.items()) + ")")
    print(f"{'case':>4} {'FE life tau':>12} {'surrogate':>12} {'error %':>8} {'band lo':>10} {'band hi':>10} "
          f"{'covered':>7} {'flank FE/sur':>12}")
    for r in h.itertuples():
        print(f"{r.case_id:>4} {r.fe_life_tau:12.5g} {r.surrogate_life_tau:12.5g} {100 * r.error:8.2f} "
              f"{r.lo:10.4g} {r.hi:10.4g} {str(r.covered):>7} {r.fe_limiting_flank:>6}/{r.surrogate_limiting_flank}")
    ho = build.card["holdout"]
    print(f"held-out: median |error| {100 * ho['median_abs_life_error']:.2f} %, max {100 * ho['max_abs_life_error']:.2f} %, "
          f"coverage {100 * ho['coverage']:.0f} %, limiting flank agrees {100 * ho['limiting_flank_agrees']:.0f} %")
    print("named scenes (each stage as its design point, FE vs surrogate vs Winkler):")
    for r in build.card["named_cases"]:
        print(f"  {r['scene']:32s} {r['stage']:12s} FE {r['fe_life_tau']:.5g}  surrogate {r['surrogate_life_tau']:.5g} "
              f"({100 * r['error']:+.2f} %, band {r['lo']:.4g}..{r['hi']:.4g})  Winkler {r['winkler_life_tau']:.5g}")
    un = build.card["holdout"]["unresolved_cases"]
    if un:
        print(f"held-out FE runs NOT resolved in mesh positions (no reference; not scored): {len(un)}")
        for r in un:
            print(f"  case {r['case_id']}: roughness {r['fe_load_roughness']:.2f}, FE {r['fe_life_tau']:.5g}, "
                  f"surrogate {r['surrogate_life_tau']:.5g} ({100 * r['error']:+.1f} %)")
    n_bad = len(build.card["provenance"]["unresolved_runs"]["fe"])
    print(f"training FE runs left out as not resolved in mesh positions: {n_bad}")
    fe = build.card["fe_run_count"]
    print(f"FE runs: {fe['total']} ({fe['run']} run now, {fe['reused']} reused from {args.work})")
    print(f"whole build {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
