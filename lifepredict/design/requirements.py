"""The recommendation against every requirement: the feasible designs in objective order, and the
precision limits of ``[requirements]`` (``max_backlash_increase_um``, ``max_transmission_error_um``)
checked on them in that order (docs/design.md "Requirements apart from design variables").

Feasible (``sweep.table``): valid, inside the calibration window, life at the quantile >= the
target, at the required load and speed, inside ``max_volume_mm3``. The precision limits need the
worn state at the target hours (``gears.precision``: backlash increase and loaded transmission error
from the fast model's compliance), which a sweep row does not carry: each candidate in objective
order is run on the fast model over its duty (``gears.duty``) until one meets them, at most
``MAX_PRECISION_CHECKS`` (then none is recommended and the run says so).
"""
from __future__ import annotations

MAX_PRECISION_CHECKS = 20
PRECISION_LIMITS = {"max_backlash_increase_um": "backlash_increase_um",
                    "max_transmission_error_um": "transmission_error_um"}


def feasible_order(df, target, quantile: str, objective: str, objective_values) -> list[int]:
    """Indices of the feasible designs, best first: the objective (``objective_values``), ties to the smaller
    stage (another objective), then to the longer life; without a target, the longest life first."""
    life = df[f"life_cycles_{quantile}"]
    feas = df[df["feasible"]]
    if feas.empty:
        return []
    if not target.given:
        return sorted(feas.index, key=lambda i: -life[i])
    obj = objective_values[feas.index]
    vol = df["volume_mm3"]
    return [int(i) for i in sorted(feas.index, key=lambda i: (obj[i], vol[i] if objective != "volume_mm3" else 0.0,
                                                              -life[i]))]


def precision_at_target(scene_dict: dict, calibration, hours: float, quantile: str) -> dict:
    """Backlash increase and loaded transmission error [um] of a design after ``hours`` at ``quantile``."""
    from lifepredict.gears.duty import predict_duty_life
    from lifepredict.gears.geometry import scene_from_dict
    from lifepredict.gears.precision import state_at

    res = predict_duty_life(scene_from_dict(scene_dict), calibration, force=True)
    s = state_at(res, hours, quantile)
    return {"backlash_increase_um": s["backlash_increase_um"], "transmission_error_um": s["transmission_error_um"],
            "model": s["model"]}


def recommend(order: list[int], designs, base: dict, calibration, target, quantile: str) -> tuple:
    """(index of the recommended design or None, the precision check record or None)."""
    req = base.get("requirements") or {}
    limits = {k: req[k] for k in PRECISION_LIMITS if req.get(k) is not None}
    if not order or not limits:
        return (order[0] if order else None), None
    if target.hours is None:
        from lifepredict.errors import InputError

        raise InputError("[requirements] max_backlash_increase_um / max_transmission_error_um need a target in hours "
                         "([requirements] life_hours or --target-hours): the worn state is taken there")
    checked = []
    for i in order[:MAX_PRECISION_CHECKS]:
        p = precision_at_target(designs[i].scene, calibration, target.hours, quantile)
        ok = all(p[PRECISION_LIMITS[k]] <= v for k, v in limits.items())
        checked.append({"index": int(i), "design_id": designs[i].design_id, **p, "meets_limits": ok})
        if ok:
            return int(i), {"limits": limits, "checked": checked, "hours": target.hours, "quantile": quantile}
    return None, {"limits": limits, "checked": checked, "hours": target.hours, "quantile": quantile,
                  "note": f"none of the {len(checked)} best feasible designs meets the precision limits"
                          + (f" (checked at most {MAX_PRECISION_CHECKS})" if len(order) > MAX_PRECISION_CHECKS else "")}
