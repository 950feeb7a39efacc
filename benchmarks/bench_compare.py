"""``lifepredict compare`` of 3 designs (issue 23 target: <= 5 s): the shipped planetary, a wider
face and a 3-bin duty cycle with a reversing bin. Prints a table of wall time per run."""
from __future__ import annotations

import tempfile
import time
from pathlib import Path

from lifepredict.calibration.window import WearCalibration
from lifepredict.design.compare import run_compare
from lifepredict.report.page import shipped_calibration_path, shipped_scene_path

DUTY = """
[[duty]]
input_torque_n_mm = 0.5
input_speed_rpm = 10000.0
time_share = 0.6
[[duty]]
input_torque_n_mm = 0.3
input_speed_rpm = 6000.0
time_share = 0.3
[[duty]]
input_torque_n_mm = 0.4
input_speed_rpm = 8000.0
time_share = 0.1
direction = "reverse"
"""


def main(repeats: int = 3) -> None:
    cal = WearCalibration.load(shipped_calibration_path())
    base = shipped_scene_path().read_text(encoding="utf-8")
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp)
        files = [t / "a.toml", t / "b.toml", t / "c.toml"]
        files[0].write_text(base, encoding="utf-8")
        files[1].write_text(base.replace("face_width_mm = 0.5", "face_width_mm = 0.7"), encoding="utf-8")
        files[2].write_text(base + DUTY, encoding="utf-8")
        # CPU time beside the wall time: on a shared machine the wall time carries the other jobs' load
        print("| run | designs | wall [s] | CPU [s] |\n|---|---|---|---|")
        for k in range(repeats):
            t0, c0 = time.perf_counter(), time.process_time()
            run_compare(files, cal, t / f"out{k}", target_hours=0.8)
            print(f"| {k + 1} | 3 | {time.perf_counter() - t0:.2f} | {time.process_time() - c0:.2f} |")


if __name__ == "__main__":
    main()
