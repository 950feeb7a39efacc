"""``design``'s material check: the calibration's {pin, disc} against the base scene and every
material a sweep sets (``lifepredict.calibration.materials.check_pair``, the one check)."""
from __future__ import annotations

from lifepredict.calibration.materials import check_pair, scene_pairs
from lifepredict.errors import InputError


def design_check(args, cal) -> tuple[list[str], bool]:
    """``design``'s material check: the base GEAR.toml and every material the sweep sets
    (``--vary material=...`` / ``gears.NAME.material=...``). Inputs that do not parse are left
    to the sweep's own checks (their messages, in their order)."""
    if cal.source == "command line":
        return [], False
    import copy
    import itertools

    from lifepredict.design.sweep import read_base
    from lifepredict.gears.geometry import scene_from_dict

    try:
        base = read_base(args.gear)
    except InputError:
        return [], False
    axes = []
    for text in args.vary:
        key, _, spec = str(text).partition("=")
        key = key.strip()
        parts = key.split(".")
        if key == "material" or (len(parts) == 3 and parts[0] == "gears" and parts[2] == "material"):
            names = [s.strip() for s in spec.split(",") if s.strip()]
            if names and ":" not in spec:
                axes.append((key, names))
    pairs = []
    for combo in itertools.islice(itertools.product(*[n for _, n in axes]), 1000):
        d = copy.deepcopy(base)
        for (key, _), name in zip(axes, combo):
            for gname, g in (d.get("gears") or {}).items():
                if isinstance(g, dict) and (key == "material" or key == f"gears.{gname}.material"):
                    g["material"] = name
        try:
            pairs += scene_pairs(scene_from_dict(d, str(args.gear)))
        except InputError:
            continue
    if not pairs:
        return [], False
    return check_pair(cal, pairs, args.allow_material_mismatch)
