"""Calibrate the GIWM-or-FE threshold of the criterion (theory §4, 6.4) on 3D frictional FE wear runs.

A family of pin-on-disc runs spanning Pi_s ~ 0.005 .. 1 (sliding distance, load, kD and the
material pair varied), each on the 3D half model with Coulomb friction mu = 0.5 (the theory §6.2
mean; the dissertation gives none for point A). For each run: Pi_s (lifepredict.physics.criterion.pi_s),
the asymmetry of the worn pin (fem.asymmetry: centroid shift of the worn volume along the
sliding direction over the contact radius, I), the same measure for the unworn pressure
(I_el, the Pi_s -> infinity limit) and the surviving fraction f = I / I_el.

In the half-space setting the amplitude I_el is set by the material coupling mu*beta (Dundurs;
beta = 0 for identical materials: no asymmetry at any Pi_s), while the fraction f -- how much of
the frictional elastic asymmetry survives in the worn profile -- is what Pi_s controls (the runs
with other loads/kD collapse onto the distance sweep). The threshold is where f crosses 1/2 (the
midpoint of the elastic-to-wear transition, log-interpolated in Pi_s); f = 0.9 and 0.1 bound the
transition band. The Fig. 5.14 measure (centre-line front/back difference over the max wear)
crossing 5 % is printed too.

Writes lifepredict/data/pi_threshold_calibration.csv and (if matplotlib works)
benchmarks/out/threshold.png. Usage: python benchmarks/calibrate_threshold.py [--quick]
"""
from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

from fem.asymmetry import elastic_asymmetry, run_asymmetry
from fem.wear_scenes import build_wear_run, load_scene
from lifepredict.physics.criterion import distance_for_pi_s, pi_s
from lifepredict.physics.materials import Material, effective_modulus_mpa, get_material

ROOT = Path(__file__).resolve().parents[1]
CSV = ROOT / "lifepredict" / "data" / "pi_threshold_calibration.csv"
PNG = ROOT / "benchmarks" / "out" / "threshold.png"
MU = 0.5
RADIUS_MM = 0.794
# compliant, compressible pin on WC: |beta| ~ 0.4, a much larger coupling than PTFE/steel (0.07)
SOFT = Material("soft-compressible", 10e3, 0.1)


def case(label, pin, disc, load_n, kd, target_pi, kd_disc=0.0, mu=MU):
    ec = effective_modulus_mpa(pin, disc)
    s = distance_for_pi_s(load_n, RADIUS_MM, ec, kd, target_pi)
    return dict(label=label, pin=pin, disc=disc, load_n=load_n, kd=kd, kd_disc=kd_disc, distance_mm=s, mu=mu)


def family(quick: bool):
    ptfe, steel, si, wc = get_material("ptfe"), get_material("steel"), get_material("si3n4"), get_material("wc")
    sweep = [1.0, 0.349, 0.2, 0.116, 0.07, 0.0366, 0.02, 0.0116, 0.009148, 0.005]
    if quick:
        sweep = [0.349, 0.0366, 0.009148]
    cases = [case("PTFE/steel 0.2 N kD 92e-8", ptfe, steel, 0.2, 92e-8, p) for p in sweep]
    for p in ([0.349, 0.07, 0.0366, 0.02, 0.0116] if not quick else [0.0366]):
        cases.append(case("PTFE/steel 0.5 N kD 92e-9", ptfe, steel, 0.5, 92e-9, p))
        cases.append(case("PTFE/steel 0.05 N kD 3e-7", ptfe, steel, 0.05, 3e-7, p))
        cases.append(case("soft/WC 0.2 N kD 1e-7", SOFT, wc, 0.2, 1e-7, p))
    for p in ([0.349, 0.0366, 0.009148] if not quick else [0.009148]):
        cases.append(case("Si3N4/Si3N4 0.2 N kD 13.5e-9", si, si, 0.2, 13.5e-9, p, kd_disc=13.5e-9))
    for p in (0.349, 0.005):  # symmetry controls: mu = 0 must give round-off, also after re-meshes
        cases.append(case("PTFE/steel 0.2 N kD 92e-8 mu 0", ptfe, steel, 0.2, 92e-8, p, mu=0.0))
    return cases


def run_case(c):
    t0 = time.perf_counter()
    sc = load_scene("pin-on-disc", load_n=c["load_n"], pin_radius_mm=RADIUS_MM, pin_material=c["pin"],
                    disc_material=c["disc"], kd_pin=c["kd"], kd_disc=c["kd_disc"], friction=c["mu"],
                    distance_mm=c["distance_mm"], model="3d", tolerance=0.05, mesh_size_3d=0.5)
    run = build_wear_run(sc)
    el = elastic_asymmetry(run)
    hist = run.processor.run(sc.distance_mm, n_out=2)
    worn = run_asymmetry(run, hist)
    ps = pi_s(sc.load_n, sc.pin_radius_mm, sc.ec_mpa, sc.kd_pin, sc.distance_mm)
    vol_err = hist.volume_mm3["pin"][-1] / (sc.kd_pin * sc.load_n * sc.distance_mm) - 1.0
    frac = worn.index / el.index if abs(el.index) > 1e-9 else float("nan")
    return dict(label=c["label"], pin=c["pin"].name, disc=c["disc"].name, load_n=sc.load_n, radius_mm=RADIUS_MM,
                ec_mpa=sc.ec_mpa, kd_pin=sc.kd_pin, kd_disc=sc.kd_disc, friction=sc.friction,
                distance_mm=sc.distance_mm, pi_s=ps, asymmetry_index=worn.index, elastic_index=el.index,
                surviving_fraction=frac, front_back=worn.front_back, centerline=worn.centerline,
                pin_wear_mm=hist.max_wear_mm["pin"][-1], contact_radius_mm=worn.contact_radius_mm,
                pin_volume_error=vol_err, contact_solves=hist.contact_solves, remeshes=hist.remeshes,
                wall_s=time.perf_counter() - t0)


def crossing(pis, vals, level):
    """Pi_s where vals (ordered by decreasing Pi_s) first falls below level, log-interpolated."""
    order = np.argsort(pis)[::-1]
    p, v = np.asarray(pis)[order], np.asarray(vals)[order]
    for i in range(1, len(p)):
        if v[i - 1] >= level > v[i]:
            t = (v[i - 1] - level) / (v[i - 1] - v[i])
            return float(math.exp(math.log(p[i - 1]) + t * (math.log(p[i]) - math.log(p[i - 1]))))
    return float("nan")


def main(argv):
    import pandas as pd

    quick = "--quick" in argv
    rows = []
    print(f"{'case':32s} {'Pi_s':>9} {'s [mm]':>10} {'I':>9} {'I_el':>9} {'f=I/I_el':>8} {'centre':>8} "
          f"{'a_eq[um]':>8} {'vol err':>8} {'solves':>6} {'remesh':>6} {'wall [s]':>8}")
    for c in family(quick):
        r = run_case(c)
        rows.append(r)
        print(f"{r['label']:32s} {r['pi_s']:9.4g} {r['distance_mm']:10.4g} {r['asymmetry_index']:9.3e} "
              f"{r['elastic_index']:9.3e} {r['surviving_fraction']:8.3f} {r['centerline']:8.4f} "
              f"{r['contact_radius_mm'] * 1e3:8.2f} {r['pin_volume_error']:8.1e} {r['contact_solves']:6d} "
              f"{r['remeshes']:6d} {r['wall_s']:8.1f}", flush=True)
    df = pd.DataFrame(rows)
    print(f"\n{'family':32s} {'f=0.9':>8} {'f=1/2':>8} {'f=0.1':>8} {'centre 5%':>9}   (Pi_s at the crossing)")
    crossings = {}
    for label, g in df[df.friction > 0].groupby("label", sort=False):
        if g.surviving_fraction.notna().sum() < 3:
            continue
        vals = [crossing(g.pi_s, g.surviving_fraction, lv) for lv in (0.9, 0.5, 0.1)]
        vals.append(crossing(g.pi_s, g.centerline, 0.05))
        crossings[label] = vals
        print(f"{label:32s} " + " ".join(f"{v:8.4g}" for v in vals))
    half = [v[1] for v in crossings.values() if np.isfinite(v[1])]
    thr = min(half)
    print(f"threshold (cautious: lowest f = 1/2 crossing over the families) Pi_s = {thr:.4g}")
    if not quick:
        CSV.parent.mkdir(parents=True, exist_ok=True)
        df.to_csv(CSV, index=False, float_format="%.6g")
        print(f"wrote {CSV}")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6, 4))
        for label, g in df[df.friction > 0].groupby("label"):
            ok = np.isfinite(g.surviving_fraction)
            if ok.any():
                g = g[ok].sort_values("pi_s")
                ax.semilogx(g.pi_s, g.surviving_fraction, "o-", label=label)
        ax.axhline(0.5, color="k", lw=0.8, ls=":")
        ax.axvline(thr, color="r", lw=0.8, ls="--", label=f"threshold {thr:.3g}")
        for p, name in ((0.349, "A"), (0.009148, "B")):
            ax.axvline(p, color="grey", lw=0.6)
            ax.text(p, 1.02, name, ha="center")
        ax.set_xlabel("Pi_s")
        ax.set_ylabel("worn asymmetry / elastic asymmetry")
        ax.legend(fontsize=7)
        fig.tight_layout()
        PNG.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(PNG, dpi=110)
        print(f"wrote {PNG}")
    except Exception as exc:  # the plot is a convenience; the CSV is the evidence
        print(f"no plot: {exc}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
