"""lifepredict design on the gear surrogate: time per design, surrogate vs scaled, and the agreement
with what report runs.

What is measured (wall clock, one process, no result cache, shared 2-core box):
  sweeps of the shipped Si3N4 planetary stage with a window wide enough for them (kD of the
  shipped calibration, 1:2000 MPa, 100:1000 mm/s), A and B inside the surrogate's envelope:
  A: one geometry, face width 0.4..0.7 mm (5) x input torque 0.3..0.55 N mm (4) x material
     si3n4 / zro2 / steel (3) = 60 designs;
  B: module 0.09..0.11 mm (3) x face width 0.4..0.7 mm (4) x torque 0.35..0.6 (5) = 60: three geometries
     for the scaled model, one tooth geometry (one mesh pass) for the surrogate (design.geometry_cache);
  D: A on a finer grid (10 x 8 x 3 = 240): the per-geometry cost amortised further;
  C: A with the torque up to 0.8 N mm: the highest loads leave the envelope (allowable wear over
     load group < 1000) and fall back to the scaled model, whose direct run then dominates.
  Models (lifepredict.design): "surrogate" (SurrogateLifeModel: one unworn mesh pass per tooth geometry,
  scaled to every module, load, speed and material; the GP for all designs at once), "scaled" (ScaledLifeModel: one direct Winkler run per geometry plus the
  worn-profile pressure nodes), and "report" (ReportLifeModel: predict_life_surrogate on every
  design, what `lifepredict report` runs). Runs interleaved, REPEATS times each; the median and the
  spread (min..max) are printed. Also the largest relative difference of the surrogate rows from
  the report rows (life quantiles; limiting gear and window verdict must agree).
"""
import statistics
import sys
import time

from lifepredict.design.scaled_model import ScaledLifeModel
from lifepredict.design.spec import parse_vary
from lifepredict.design.surrogate_model import ReportLifeModel, SurrogateLifeModel
from lifepredict.design.sweep import calibration_from_options, make_designs, read_base
from lifepredict.gears.surrogate_life import shipped_model
from lifepredict.report.page import shipped_scene_path

SWEEPS = {
    "A (1 geometry)": ["scene.face_width_mm=0.4:0.7:5", "operation.input_torque_n_mm=0.3:0.55:4",
                       "material=si3n4,zro2,steel"],
    "B (3 modules)": ["scene.module_mm=0.09:0.11:3", "scene.face_width_mm=0.4:0.7:4",
                         "operation.input_torque_n_mm=0.35:0.6:5"],
    "D (A, 240 designs)": ["scene.face_width_mm=0.4:0.7:10", "operation.input_torque_n_mm=0.3:0.55:8",
                           "material=si3n4,zro2,steel"],
    "C (A, torque to 0.8)": ["scene.face_width_mm=0.4:0.7:5", "operation.input_torque_n_mm=0.3:0.8:4",
                             "material=si3n4,zro2,steel"],
}


def main(repeats: int = 3):
    cal = calibration_from_options(None, 1.35e-8, "1:2000,100:1000", "1.2e-8:1.5e-8")
    model = shipped_model()  # loaded once, outside the timings (report loads it once per process too)
    base = read_base(shipped_scene_path())
    print(f"{'sweep':20s} {'designs':>7} {'model':>9} {'ms/design median':>17} {'(min..max)':>16} {'outside':>7}")
    for name, vary in SWEEPS.items():
        designs = make_designs(base, [parse_vary(v, base) for v in vary])
        models = {"surrogate": lambda: SurrogateLifeModel(cal, model=model),
                  "scaled": lambda: ScaledLifeModel(cal),
                  "report": lambda: ReportLifeModel(cal, model=model)}
        times = {k: [] for k in models}
        rows = {}
        for _ in range(repeats):
            for k, make in models.items():  # interleaved
                m = make()
                t = time.perf_counter()
                rows[k] = m.predict(designs)
                times[k].append((time.perf_counter() - t) / len(designs))
        for k, ts in times.items():
            out = sum(1 for r in rows[k] if r.surrogate_outside) if k != "scaled" else 0
            print(f"{name:20s} {len(designs):7d} {k:>9} {1e3 * statistics.median(ts):17.2f} "
                  f"{1e3 * min(ts):7.2f}..{1e3 * max(ts):7.2f} {out:7d}")
        err = max(abs(getattr(a, f"life_cycles_{q}") / getattr(b, f"life_cycles_{q}") - 1)
                  for a, b in zip(rows["surrogate"], rows["report"]) for q in ("p10", "p50", "p90"))
        same = all((a.limiting_gear, a.limiting_position, a.in_window) ==
                   (b.limiting_gear, b.limiting_position, b.in_window)
                   for a, b in zip(rows["surrogate"], rows["report"]))
        diff = max(abs(a.life_cycles_p10 / b.life_cycles_p10 - 1)
                   for a, b in zip(rows["surrogate"], rows["scaled"]))
        print(f"{'':20s} surrogate vs report (per-design predict_life_surrogate): max life rel. diff {err:.1e}, "
              f"limiting point and window verdict agree: {same}; surrogate vs scaled (Winkler) P10 life: up to "
              f"{100 * diff:.1f} %")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
