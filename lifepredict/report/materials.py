"""``report``'s material check: the calibration's {pin, disc} against every mesh of the gear scene
(``lifepredict.calibration.materials.check_pair``, the one check; here, where gear scenes are known)."""
from __future__ import annotations

from lifepredict.calibration.materials import check_pair, scene_pairs


def report_check(args, cal) -> tuple[list[str], bool]:
    """``report``'s material check of ``cal`` against the scene ``args.gear`` (a kD typed on the
    command line, ``--kd``, is the user's own for these gears: not checked)."""
    if cal.source == "command line":
        return [], False
    from lifepredict.gears.geometry import load_gear_scene

    return check_pair(cal, scene_pairs(load_gear_scene(args.gear)), args.allow_material_mismatch)
