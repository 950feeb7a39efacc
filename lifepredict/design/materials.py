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
    import itertools

    from lifepredict.design.spec import apply_design, parse_vary
    from lifepredict.design.sweep import read_base
    from lifepredict.gears.geometry import scene_from_dict

    try:
        base = read_base(args.gear)
    except InputError:
        return [], False
    axes = []
    for text in args.vary:       # the sweep's own parse; what it refuses, it refuses later in order
        try:
            axis = parse_vary(text, base)
        except InputError:
            continue
        if axis.kind == "category":
            axes.append(axis)
    pairs = []
    for combo in itertools.islice(itertools.product(*[a.values for a in axes]), 1000):
        try:
            pairs += scene_pairs(scene_from_dict(apply_design(base, dict(zip((a.key for a in axes), combo))),
                                                 str(args.gear)))
        except InputError:
            continue
    if not pairs:
        return [], False
    return check_pair(cal, pairs, args.allow_material_mismatch)
