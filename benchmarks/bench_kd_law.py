"""The kD(p, v) law on the gear surrogate: the error of its fast-model law factor against the FE flank wear
integrating the law (issue 20; ``gears.surrogate_life.LAW_FACTOR_ERROR``).

The surrogate carries a law as L_sur,law = L_sur(k0) x c, c = L_fast,law / L_fast(k0) per flank (the fast
model's response to the law). It assumes the FE correction L_FE / L_fast does not change with the law.
Measured here on micro Si3N4 / ZrO2 spur pairs inside the surrogate's envelope (tests/test_design_scale_free's
PAIR and variants) and two laws with a, b != 0:

    error = (L_FE,law / L_FE,k0) / (L_fast,law / L_fast,k0) - 1

(the FE runs: ``predict_life(wear="fe")``, default positions with adaptive refinement). Also printed: the
surrogate's own life ratio (must equal the fast one by construction). Run:
``python benchmarks/bench_kd_law.py [FIRST]`` (minutes: three FE lives per design; FIRST: skip designs).
"""
from __future__ import annotations

import dataclasses
import sys
import time
import tomllib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from lifepredict.calibration.campaign import PowerLaw  # noqa: E402
from lifepredict.design.spec import apply_design  # noqa: E402
from lifepredict.design.sweep import calibration_from_options  # noqa: E402
from lifepredict.gears.geometry import scene_from_dict  # noqa: E402
from lifepredict.gears.life import predict_life  # noqa: E402

PAIR = tomllib.loads((Path(__file__).resolve().parents[1] / "tests" / "data" / "micro_si3n4_pair_20_40.toml")
                     .read_text(encoding="utf-8"))
DESIGNS = [{}, {"scene.module_mm": 0.13, "operation.input_torque_n_mm": 0.45, "scene.face_width_mm": 0.7},
           {"scene.module_mm": 0.12, "material": "zro2", "operation.input_speed_rpm": 7000.0},
           {"gears.pinion.teeth": 17, "gears.gear.teeth": 53}]
LAWS = [PowerLaw(1.35e-8, -0.4, 0.5, 500.0, 300.0), PowerLaw(1.35e-8, 0.5, -0.3, 500.0, 300.0)]


def main() -> None:
    const = calibration_from_options(None, 1.35e-8, "1:5000,1:5000", "1.2e-8:1.5e-8")
    print("| design | law (a, b) | fast law/k0 | FE law/k0 | error | FE positions (k0, law) | resolved | s |")
    print("|---|---|---|---|---|---|---|---|")
    worst = 0.0
    first = int(sys.argv[1]) if len(sys.argv) > 1 else 0
    for point in DESIGNS[first:]:
        scene = scene_from_dict(apply_design(PAIR, point))
        t0 = time.perf_counter()
        h0 = predict_life(scene, const, force=True, wear="fe").stages[0].history
        fast0 = predict_life(scene, const, force=True).stages[0].history.life_revolutions
        for law in LAWS:
            cal = dataclasses.replace(const, extra=dict(const.extra, law="power", kd_law=dataclasses.asdict(law)))
            h = predict_life(scene, cal, force=True, wear="fe").stages[0].history
            fast = predict_life(scene, cal, force=True).stages[0].history.life_revolutions
            ratio = h.life_revolutions / h0.life_revolutions
            err = ratio / (fast / fast0) - 1.0
            worst = max(worst, abs(err))
            print(f"| {point or 'base'} | {law.a:g}, {law.b:g} | {fast / fast0:.4f} | {ratio:.4f} | {err:+.4f} | "
                  f"{h0.n_positions}, {h.n_positions} | {h0.resolved}, {h.resolved} | {time.perf_counter() - t0:.0f} |",
                  flush=True)
    print(f"worst |error| = {worst:.4f}")


if __name__ == "__main__":
    main()
