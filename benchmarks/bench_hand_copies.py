"""Each hand copy of library code against the library it copies: start-up and hot-path cost.

The rule (docs/performance.md, "Hand copies of library code"): a copy stays only where this
benchmark shows it is needed, and then with a test against the library. For every copy this
prints the time WITH the copy (the code as shipped) and WITH THE LIBRARY (the same command in a
fresh process, the copy replaced by the library call through a patch applied before the
command runs), medians of ``--repeat`` interleaved fresh processes, wall and process CPU
(user + sys of the child, every thread), next to ``python -c "import numpy"``; and the per-call
time of the hot loop the copy sits in (in this process, after warm-up).

copies measured:
  skops     surrogate.persist.read_skops_light   vs skops.io.load (+ its audit)
  gp        surrogate.gp.FittedGP.predict/Matern vs sklearn GaussianProcessRegressor.predict
  estimator surrogate.gp.EstimatorParams         vs deriving from sklearn.base.BaseEstimator
  hermite   lifepredict.physics.hermite          vs scipy.interpolate.CubicHermiteSpline
  brentq    lifepredict.physics.giwm.bracketed_root vs scipy.optimize.brentq

    python benchmarks/bench_hand_copies.py [--repeat 5] [--only skops gp estimator hermite brentq]
        [--no-report] [--json out.json]

Timings are of a shared 2-core box: compare the two columns of one run, not runs of different days.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

PREDICT = ["surrogate", "predict", "--load", "0.2", "--radius", "0.794", "--pin-material", "si3n4",
           "--disc-material", "si3n4", "--friction", "0.5", "--track-radius", "3", "--velocity", "400",
           "--cycles", "10,1000", "--kd", "1.35e-8", "--json"]
GIWM_500M = ["giwm", "pin", "--load", "0.2", "--radius", "0.5", "--pin-material", "si3n4", "--disc-material",
             "si3n4", "--kd", "1e-6", "--distance", "500000", "--json"]
REPORT = ["report", str(ROOT / "lifepredict" / "data" / "planetary_si3n4.toml"), "--calibration",
          str(ROOT / "lifepredict" / "data" / "si3n4_calibration.json"), "--force", "--json"]

# --- patches that put the library in place of a copy (run before the command) ---------------
PATCH = {
    "copy": "",
    # skops' own reader: the light reader declines every file, so load_model/load_estimator use skops.io
    "skops": """
        import surrogate.persist as _p
        def _decline(*a, **k):
            raise _p._NotLight("benchmark: skops reader")
        _p.read_skops_light = _decline
    """,
    # scikit-learn's GP predict: the FittedGP's arrays put into a GaussianProcessRegressor
    "gp": """
        import numpy as _np
        import surrogate.gp as _g
        def _sk_predict(self, Z, return_std=True):
            gp = getattr(self, "_sk", None)
            if gp is None:
                from sklearn.gaussian_process import GaussianProcessRegressor
                from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel
                k = (ConstantKernel(self.constant_value, "fixed") * Matern(self.length_scale, "fixed", nu=self.nu)
                     + WhiteKernel(self.noise_level, "fixed"))
                gp = GaussianProcessRegressor(k, alpha=self.jitter, optimizer=None, normalize_y=False)
                gp.kernel_, gp.X_train_, gp.y_train_ = k, self.X_train, self.y_train
                gp.alpha_, gp.L_ = self.alpha, self.L
                gp._y_train_mean, gp._y_train_std = _np.zeros(1), _np.ones(1)
                gp.n_features_in_ = self.X_train.shape[1]
                self._sk = gp
            Zs = (_np.asarray(Z, dtype=float) - self.feature_mean) / self.feature_scale
            if not return_std:
                return gp.predict(Zs) * self.target_scale + self.target_mean, None
            m, s = gp.predict(Zs, return_std=True)
            return m * self.target_scale + self.target_mean, s * self.target_scale
        _g.FittedGP.predict = _sk_predict
    """,
    # scikit-learn's estimator base: what deriving WearSurrogate / GearWearSurrogate from
    # BaseEstimator + RegressorMixin costs at start-up (the import; the methods are not hot)
    "estimator": """
        import sklearn.base  # noqa: F401
    """,
    # scipy's CubicHermiteSpline in place of physics.hermite (before giwm/sarkar import it)
    "hermite": """
        import lifepredict.physics.hermite as _h
        def _scipy_hermite(x, y, dydx, xq):
            from scipy.interpolate import CubicHermiteSpline
            return CubicHermiteSpline(x, y, dydx)(xq)
        _h.hermite_eval = _scipy_hermite
    """,
    # scipy's brentq in place of giwm.bracketed_root (same tolerances)
    "brentq": """
        import lifepredict.physics.giwm as _gw
        def _brentq(fun, lo, hi, flo, fhi, xtol, rtol=4 * 2.220446049250313e-16, maxiter=200):
            from scipy.optimize import brentq
            return brentq(fun, lo, hi, xtol=xtol, rtol=rtol, maxiter=maxiter)
        _gw.bracketed_root = _brentq
    """,
}

RUN = """
import sys
{patch}
from lifepredict.cli import main
rc = main(sys.argv[1:])
heavy = ("sklearn", "skops", "scipy", "pandas")
print("HEAVY", sorted({{m.split(".")[0] for m in sys.modules if m.split(".")[0] in heavy}}), file=sys.stderr)
sys.exit(rc)
"""


def fresh(code: str, argv=(), cwd=None) -> tuple[float, float, str]:
    """(wall, CPU) seconds of a fresh interpreter running ``code``, and its stderr."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True, cwd=cwd,
                       env={**os.environ, "PYTHONDONTWRITEBYTECODE": "1"})
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        raise RuntimeError(f"{argv}: exit {r.returncode}\n{r.stderr[-2000:]}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), r.stderr


def cli_code(variant: str) -> str:
    return RUN.format(patch=textwrap.dedent(PATCH[variant]))


def startup_table(cases, repeat):
    """cases: (label, argv, [variants]); interleaved: every repeat runs every variant once."""
    rows = {}
    numpy = []
    for _ in range(repeat):
        numpy.append(fresh("import numpy")[:2])
        for label, argv, variants in cases:
            for v in variants:
                wall, cpu, err = fresh(cli_code(v), argv)
                heavy = [ln for ln in err.splitlines() if ln.startswith("HEAVY")][-1][6:]
                rows.setdefault((label, v), {"wall": [], "cpu": [], "heavy": heavy})
                rows[(label, v)]["wall"].append(wall)
                rows[(label, v)]["cpu"].append(cpu)
    med = lambda xs: statistics.median(xs)  # noqa: E731
    print(f"\n`python -c 'import numpy'`: {med([w for w, _ in numpy]):.3f} s wall, "
          f"{med([c for _, c in numpy]):.3f} s CPU (median of {repeat})")
    print(f"{'command':<22} {'variant':<10} {'wall s':>7} {'CPU s':>7} {'min wall':>9}  heavy modules loaded")
    out = []
    for (label, v), r in rows.items():
        print(f"{label:<22} {v:<10} {med(r['wall']):7.3f} {med(r['cpu']):7.3f} {min(r['wall']):9.3f}  {r['heavy']}")
        out.append({"command": label, "variant": v, "wall_s": med(r["wall"]), "cpu_s": med(r["cpu"]),
                    "min_wall_s": min(r["wall"]), "heavy": r["heavy"]})
    return {"numpy_wall_s": med([w for w, _ in numpy]), "numpy_cpu_s": med([c for _, c in numpy]), "rows": out}


def per_call(fun, repeat=200, warm=20) -> float:
    for _ in range(warm):
        fun()
    ts = []
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(repeat):
            fun()
        ts.append((time.perf_counter() - t0) / repeat)
    return min(ts)


def hot_paths(only):
    """Per-call times, in this process, copy vs library (the import of the library excluded)."""
    import numpy as np
    from threadpoolctl import threadpool_limits

    rows = []
    if "gp" in only:
        from surrogate.build import DEFAULT_MODEL
        from surrogate.persist import load_model

        ns: dict = {}
        exec(textwrap.dedent(PATCH["gp"]).replace("_g.FittedGP.predict = _sk_predict", ""), ns)
        sk_predict = ns["_sk_predict"]
        g = load_model(DEFAULT_MODEL).gp_
        rng = np.random.default_rng(7)
        lo, hi = g.X_train.min(axis=0), g.X_train.max(axis=0)
        for n in (1, 2, 200):
            Z = (rng.uniform(lo, hi, size=(n, g.X_train.shape[1]))) * g.feature_scale + g.feature_mean
            with threadpool_limits(limits=1):
                t_copy = per_call(lambda: g.predict(Z), repeat=50 if n > 2 else 200)
                t_lib = per_call(lambda: sk_predict(g, Z), repeat=50 if n > 2 else 200)
                m, s = g.predict(Z)
                m2, s2 = sk_predict(g, Z)
            diff = max(float(np.max(np.abs(m - m2) / np.abs(m2).max())), float(np.max(np.abs(s - s2) / s2.max())))
            rows.append(("gp", f"WearSurrogate GP predict, {n} row(s), n_train {g.X_train.shape[0]}", t_copy, t_lib,
                         diff))
        from lifepredict.gears.surrogate_life import shipped_model

        gg = shipped_model().gp_
        Z = gg.X_train[:2] * gg.feature_scale + gg.feature_mean
        with threadpool_limits(limits=1):
            t_copy, t_lib = per_call(lambda: gg.predict(Z)), per_call(lambda: sk_predict(gg, Z))
            m, s = gg.predict(Z)
            m2, s2 = sk_predict(gg, Z)
        diff = max(float(np.max(np.abs(m - m2) / np.abs(m2).max())), float(np.max(np.abs(s - s2) / s2.max())))
        rows.append(("gp", f"gear GP predict_tau row (report/design loop), n_train {gg.X_train.shape[0]}", t_copy,
                     t_lib, diff))
    if "hermite" in only:
        from scipy.interpolate import CubicHermiteSpline

        from lifepredict.physics.hermite import hermite_eval

        rng = np.random.default_rng(3)
        for nk, nq in ((257, 1), (257, 500_001)):
            x = np.cumsum(rng.uniform(0.01, 1.0, nk))
            y, d = rng.normal(size=nk), rng.normal(size=nk)
            xq = rng.uniform(x[0], x[-1], nq)
            rep = 200 if nq == 1 else 5
            t_copy = per_call(lambda: hermite_eval(x, y, d, xq), repeat=rep, warm=2)
            t_lib = per_call(lambda: CubicHermiteSpline(x, y, d)(xq), repeat=rep, warm=2)
            ref = CubicHermiteSpline(x, y, d)(xq)
            diff = float(np.max(np.abs(hermite_eval(x, y, d, xq) - ref)) / np.max(np.abs(ref)))
            rows.append(("hermite", f"{nk} knots, {nq} points (build + evaluate)", t_copy, t_lib, diff))
    if "brentq" in only:
        import math

        from scipy.optimize import brentq

        from lifepredict.physics.giwm import bracketed_root

        f = lambda a: math.tan(a) - a - 1.0  # noqa: E731
        t_copy = per_call(lambda: bracketed_root(f, 0.1, 1.5, f(0.1), f(1.5), xtol=1.5e-15), repeat=2000)
        t_lib = per_call(lambda: brentq(f, 0.1, 1.5, xtol=1.5e-15, rtol=4 * np.finfo(float).eps), repeat=2000)
        diff = abs(bracketed_root(f, 0.1, 1.5, f(0.1), f(1.5), xtol=1.5e-15) - brentq(f, 0.1, 1.5, xtol=1.5e-15))
        rows.append(("brentq", "tan(a) - a - 1 on [0.1, 1.5], xtol 1.5e-15", t_copy, t_lib, diff))
    if "skops" in only:
        import skops.io  # noqa: F401  (imported: the per-call figure is the read alone)

        from lifepredict.gears.surrogate_build import shipped_model_path
        from lifepredict.gears.surrogate_model import GearWearSurrogate
        from surrogate.build import DEFAULT_MODEL
        from surrogate.persist import _load_with_skops, estimator_types, read_skops_light

        rows.append(("skops", "read the shipped WearSurrogate (skops.io already imported)",
                     per_call(lambda: read_skops_light(DEFAULT_MODEL), repeat=5, warm=1),
                     per_call(lambda: _load_with_skops(DEFAULT_MODEL), repeat=5, warm=1), 0.0))
        tr = estimator_types(GearWearSurrogate)
        rows.append(("skops", "read the shipped gear surrogate (skops.io already imported)",
                     per_call(lambda: read_skops_light(shipped_model_path(), tr), repeat=5, warm=1),
                     per_call(lambda: _load_with_skops(shipped_model_path(), tr), repeat=5, warm=1), 0.0))
    print(f"\n{'copy':<9} {'call':<62} {'copy ms':>9} {'library ms':>11} {'lib/copy':>9} {'max rel diff':>13}")
    for c, what, a, b, diff in rows:
        print(f"{c:<9} {what:<62} {a * 1e3:9.4f} {b * 1e3:11.4f} {b / a:9.2f} {diff:13.3g}")
    return [{"copy": c, "call": w, "copy_s": a, "library_s": b, "max_rel_diff": d} for c, w, a, b, d in rows]


def import_costs(repeat):
    """CPU of importing the library each copy avoids, in a fresh process beyond numpy."""
    libs = {"skops": "import skops.io", "gp": "import sklearn.gaussian_process",
            "estimator": "import sklearn.base", "hermite": "import scipy.interpolate",
            "brentq": "import scipy.optimize"}
    base = statistics.median(fresh("import numpy")[1] for _ in range(repeat))
    print(f"\n{'library import (beyond numpy)':<36} {'CPU s':>7}")
    out = {}
    for k, stmt in libs.items():
        cpu = statistics.median(fresh("import numpy; " + stmt)[1] for _ in range(repeat)) - base
        out[k] = cpu
        print(f"{stmt:<36} {cpu:7.3f}")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--only", nargs="+", default=["skops", "gp", "estimator", "hermite", "brentq"])
    ap.add_argument("--no-report", action="store_true", help="skip `lifepredict report` (~3 s a run)")
    ap.add_argument("--json")
    args = ap.parse_args(argv)
    only = set(args.only)
    print(f"load average {os.getloadavg()[0]:.2f}, {time.strftime('%Y-%m-%d %H:%M:%S %Z')}")
    cases = []
    surrogate_variants = ["copy"] + [v for v in ("skops", "gp", "estimator") if v in only]
    if len(surrogate_variants) > 1:
        cases.append(("surrogate predict", PREDICT, surrogate_variants))
    giwm_variants = ["copy"] + [v for v in ("hermite", "brentq") if v in only]
    if len(giwm_variants) > 1:
        cases.append(("giwm pin 500 m --json", GIWM_500M, giwm_variants))
    if not args.no_report and len(surrogate_variants) > 1:
        with tempfile.TemporaryDirectory() as tmp:
            report = REPORT + ["--out", str(Path(tmp) / "r")]
            cases.append(("report (planetary)", report, [v for v in surrogate_variants if v != "estimator"]))
            res = {"startup": startup_table(cases, args.repeat)}
    else:
        res = {"startup": startup_table(cases, args.repeat)} if cases else {}
    res["imports"] = import_costs(args.repeat)
    res["hot"] = hot_paths(only)
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=1), encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
