"""An independent held-out score of gear surrogates: a fresh physical draw that no build and no stop rule saw.

The adaptive build (``lifepredict surrogate build-gear --space wide --adaptive``) stops when its own held-out
draw meets the targets, so that score is selected. This draws another seed of the same sampler (uniform in the
physical parameters of issue 22 item 1, ``lifepredict.gears.surrogate_wide.physical_holdout``, 10 resolved FE
runs per regime, failed and unresolved draws replaced as the build does), runs the FE (cached in WORK/fe, as
the build caches), and prints per model and regime the life error median and max, the band's coverage and
the fast model's own max; then the unresolved draws with each model's error against them anyway.

    python benchmarks/bench_gear_surrogate_fresh.py --work WORK --seed 63 MODEL.skops [MODEL.skops ...]

Measured 2026-12-24 (seed 63, 123 FE runs, about 1.5 h on 2 cores shared with other jobs): docs/gear_surrogate.md,
"The start-block build", last table; seed 63 is since the shipped build's reported draw (``--report-seed``).
Seed 64 (drawn after the shipped build, 10 per regime, about 40 min of FE on 2 cores): the same doc, "The shipped
model".
"""
from __future__ import annotations

import argparse
from pathlib import Path


def main(argv=None) -> int:
    from lifepredict.gears.surrogate_adaptive import _holdout_runs, regime_meets
    from lifepredict.gears.surrogate_build import holdout_check
    from lifepredict.gears.surrogate_life import load_gear_model
    from lifepredict.gears.surrogate_model import resolved_runs
    from lifepredict.gears.surrogate_wide import physical_holdout
    from surrogate.gear_build import holdout_by_regime, holdout_summary
    from surrogate.gear_doe_wide import WIDE_SPACE

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("models", nargs="+")
    ap.add_argument("--work", required=True, help="FE cache folder (WORK/fe), e.g. the build's --work")
    ap.add_argument("--seed", type=int, default=63)
    ap.add_argument("--per-regime", type=int, default=10)
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args(argv)
    kw = dict(tol=0.05, n_jobs=args.jobs, backend="loky", dask_address=None, on_case=None)
    design, tally = physical_holdout(WIDE_SPACE, args.per_regime, args.seed)
    fe, design, tally = _holdout_runs(Path(args.work), WIDE_SPACE, design, tally, args.per_regime, args.seed, kw)
    ok, bad = resolved_runs(fe)
    print(f"seed {args.seed}: {ok['case_id'].nunique()} resolved FE runs scored, {bad['case_id'].nunique()} unresolved")
    for path in args.models:
        m = load_gear_model(path)
        hold = holdout_check(m, ok)
        s, regimes = holdout_summary(hold), holdout_by_regime(hold)
        met = sum(regime_meets(r, args.per_regime) for r in regimes)
        print(f"\n{path}: correction weight {getattr(m, 'correction_weight_', 1.0):.3f}; median "
              f"{100 * s['median_abs_life_error']:.2f} %, max {100 * s['max_abs_life_error']:.2f} %, coverage "
              f"{100 * s['coverage']:.1f} %; targets met in {met} of {len(regimes)} regimes")
        print(f"{'regime':45s} {'n':>3s} {'median':>7s} {'max':>7s} {'cover':>6s} {'fast max':>8s}")
        for r in regimes:
            print(f"{r['regime']:45s} {r['n']:3d} {100 * r['median_abs_life_error']:6.2f}% "
                  f"{100 * r['max_abs_life_error']:6.2f}% {100 * r['coverage']:5.0f}% "
                  f"{100 * r['fast_max_abs_life_error']:7.2f}%")
        if len(bad):
            hb = holdout_check(m, bad)
            print("unresolved (model / fast error):", ", ".join(
                f"{100 * e:+.1f} / {100 * (w / f - 1):+.1f} %" for e, w, f in
                zip(hb["error"], hb["winkler_life_tau"], hb["fe_life_tau"])))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
