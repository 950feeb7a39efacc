"""Designs side by side (``lifepredict compare A.toml B.toml ...``, issue 23 item 4).

Each gear scene gets its life on the fast model over its duty (``gears.duty``: ``[[duty]]`` or
``[operation]`` as the one bin; forced, and marked when the limiting point is outside the
calibration window), the target and margins (``--target-hours`` or the scene's ``[requirements]``),
and the worn state at the target (backlash increase and loaded transmission error from the fast
model's compliance, ``gears.precision``). One compare.json and one compare.html in the report
page's style (lifepredict.report.html). Lives in the design layer: the stage volume is
``design.model.stage_volume_mm3``.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

from lifepredict.errors import InputError
from lifepredict.versions import library_versions

COMPARE_KEYS = ("designs", "calibration", "target_hours", "seconds", "files", "versions", "provenance",
                "warnings")
MAX_COMPARE = 20


def material_check(path, calibration, allow: bool = False) -> tuple[list[str], bool]:
    """``report``'s material check of one design (``calibration.materials.check_pair``): the calibration's
    pin/disc against the design's meshes; a kD typed on the command line is not checked."""
    if calibration.source == "command line":
        return [], False
    from lifepredict.calibration.materials import check_pair, scene_pairs
    from lifepredict.gears.geometry import load_gear_scene

    return check_pair(calibration, scene_pairs(load_gear_scene(path)), allow)


def compare_one(path, calibration, target_hours: float | None = None) -> dict:
    """One design's row of the comparison (module doc)."""
    from lifepredict.design.model import stage_volume_mm3
    from lifepredict.gears import precision
    from lifepredict.gears.duty import predict_duty_life
    from lifepredict.gears.geometry import load_gear_scene
    from lifepredict.report.target_blocks import target_of

    scene = load_gear_scene(path)
    # forced: a limiting point outside the window is shown, marked extrapolated (res.forced), not refused
    res = predict_duty_life(scene, calibration, force=True)
    hours, q = target_of(scene, target_hours)
    row = {"file": str(path), "name": Path(path).stem, "kind": scene.kind,
           "life_hours": {k: float(v) for k, v in res.life_hours.items()},
           "life_cycles": {k: float(v) for k, v in res.life_revolutions.items()},
           "life_days": (None if scene.hours_per_day is None else
                         {k: float(v) / scene.hours_per_day for k, v in res.life_hours.items()}),
           "limiting": res.limiting.to_dict(), "window_share_inside": res.window.share_inside,
           "limiting_point_inside": res.window.limiting_point_inside, "extrapolated": res.forced,
           "method": {"wear": "giwm", "extrapolation": "giwm", "criterion": res.criterion.method,
                      "words": "Winkler path, duty summed"},
           "volume_mm3": stage_volume_mm3(scene), "duty_bins": max(len(scene.duty), 1),
           "target": None, "at_target": None}
    if hours is not None:
        row["target"] = precision.target_summary(res, hours, q)
        s = precision.state_at(res, hours, "p50")
        row["at_target"] = {"hours": hours, "quantile": "p50", "model": s["model"], "beyond_life": s["beyond_life"],
                            "max_wear_um": s["max_wear_um"], "backlash_increase_um": s["backlash_increase_um"],
                            "transmission_error_um": s["transmission_error_um"],
                            "carrier_backlash": s["carrier_backlash"]}
    return row


def _provenance(paths, calibration, rows) -> dict:
    """compare.json ``provenance`` (``lifepredict.versions.run_provenance``): every design file's sha256,
    the calibration's (its values), the methods in the page's words."""
    from lifepredict.versions import run_provenance

    inputs = {f"design {i}": p for i, p in enumerate(paths, 1)}
    inputs["calibration"] = calibration.to_dict()
    return run_provenance(inputs, list(dict.fromkeys(r["method"]["words"] for r in rows)))


def run_compare(paths, calibration, out_dir, target_hours: float | None = None,
                allow_material_mismatch: bool = False) -> dict:
    """compare.json and compare.html of the designs ``paths`` in ``out_dir``; returns the payload. Every
    design's material check runs first (a refused one is one ``InputError`` before any life is computed)."""
    from lifepredict.files import atomic_write, check_output_dir, dumps_json

    paths = [str(p) for p in paths]
    if not 1 <= len(paths) <= MAX_COMPARE:
        raise InputError(f"compare takes 1..{MAX_COMPARE} gear files, got {len(paths)}")
    out = check_output_dir(out_dir)
    t0 = time.perf_counter()
    from lifepredict.progress import captured_run_notes

    with captured_run_notes() as caught:   # every warning of the run: a one-line note of the page and JSON
        checks = [material_check(p, calibration, allow_material_mismatch) for p in paths]
        rows = [dict(compare_one(p, calibration, target_hours), notes=n, material_mismatch=m)
                for p, (n, m) in zip(paths, checks)]
    payload = {"designs": rows, "target_hours": target_hours, "files": ["compare.html", "compare.json"],
               "warnings": [f"{r['name']}: {n}" for r in rows for n in r["notes"]] + caught,
               "calibration": {"kd": calibration.kd, "kd_ci95": list(calibration.kd_ci95),
                               "window": calibration.window.to_dict(), "source": calibration.source},
               "versions": library_versions(), "seconds": None,
               "provenance": _provenance(paths, calibration, rows)}
    out.mkdir(parents=True, exist_ok=True)
    from lifepredict.report.compare import render_compare

    atomic_write(out / "compare.html", lambda p: p.write_text(render_compare(payload), encoding="utf-8"))
    payload["seconds"] = time.perf_counter() - t0
    atomic_write(out / "compare.json", lambda p: p.write_text(dumps_json(payload, indent=2), encoding="utf-8"))
    return json.loads(dumps_json(payload))
