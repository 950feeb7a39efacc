"""The input torque a design carries for its target life (design.json ``torque_capacity``): from a sweep's
table (``torque_capacity``: exact where life ~ 1/T) and solved on a model whose life is not exactly ~ 1/T
(``solve_torque_capacity``, the gear surrogate). ``target``: the sweep's ``lifepredict.design.sweep.Target``
(not imported: the sweep imports this module)."""
from __future__ import annotations

import math

import numpy as np

from lifepredict.design.model import Design
from lifepredict.design.spec import VaryAxis, apply_design, design_id

#: the scene key of the input torque
TORQUE_KEY = "operation.input_torque_n_mm"


def torque_capacity(df, axes: list[VaryAxis], best_idx, target, quantile: str,
                    grid: bool = True) -> dict | None:
    """Max input torque for the target life against one varied key (the first numeric one
    that is not the torque), other keys at the recommended design's values.

    Exact for the life (life ~ 1/torque, ``model`` docstring): T_max = T life / target.
    The window is not re-checked at T_max (marked in the curve)."""
    if not target.given or best_idx is None:
        return None
    keys = [a for a in axes if a.numeric and a.key != TORQUE_KEY]
    if not keys:
        return None
    x = keys[0]
    # grid: a slice through the recommended design; LHS: every valid sample (the others vary)
    others = [a.key for a in axes if a.key not in (x.key, TORQUE_KEY)] if grid else []
    sel = df["valid"].copy()
    for k in others:
        sel &= df[k] == df.at[best_idx, k]
    sub = df[sel]
    col = target.column(quantile)
    pts = {}
    for i in sub.index:
        t = float(sub.at[i, TORQUE_KEY])
        tmax = t * sub.at[i, col] / target.value
        xv = float(sub.at[i, x.key])
        pts.setdefault(xv, []).append((tmax, bool(sub.at[i, "in_window"]), int(i)))
    xs = sorted(pts)
    if grid:  # every torque of the slice gives the same T_max (life ~ 1/T)
        tm = [float(np.mean([p[0] for p in pts[v]])) for v in xs]
        inw = [all(p[1] for p in pts[v]) for v in xs]
        src = [pts[v][0][2] for v in xs]
    else:  # LHS: the best sample at each value, preferring samples inside the window
        chosen = [max(pts[v], key=lambda p: (p[1], p[0])) for v in xs]
        tm, inw, src = [c[0] for c in chosen], [c[1] for c in chosen], [c[2] for c in chosen]
    return {"key": x.key, "values": xs, "max_torque_n_mm": tm, "in_window_at_design_torque": inw,
            "from_index": src,
            "note": "T_max = T * life / target (life ~ 1/T exactly); window not re-checked at T_max"
                    + ("" if grid else "; LHS: the largest T_max among the valid samples at each value "
                                        "(the other keys vary)"), "grid": grid}


def torque_step(here: tuple, last: tuple | None) -> float:
    """The next ln T of the torque-capacity solve from this step's (ln T, ln life/target) and the previous one's
    on the same model (None: none): the secant root of ln life/target in ln T where the two points give a slope
    between -2 and -1/2 (life ~ T^-1 to within that: the root lies near), else the fixed point ln T + ln ratio
    (exact for life ~ 1/T)."""
    u, g = here
    if last is not None and u != last[0]:
        slope = (g - last[1]) / (u - last[0])
        if -2.0 <= slope <= -0.5:
            return u - g / slope
    return u + g


def solve_torque_capacity(tc: dict, model, base: dict, designs: list[Design], target, quantile: str,
                          rtol: float = 1e-9, max_iter: int = 12) -> dict:
    """T_max of ``torque_capacity`` solved on a model whose life is not exactly ~ 1/T (the gear
    surrogate: the load group enters its FE correction): from the T life / target estimate, the
    fixed point T <- T life(T) / target at each value (the design ``from_index`` with the torque
    replaced), then secant steps in ln T (``torque_step``), until life(T_max) = target to ``rtol``. The
    fixed point shrinks the error by the factor |1 + d ln life / d ln T| a step (~0.05 on the shipped
    example), the secant superlinearly, so a few steps."""
    col = target.column(quantile)
    tm = list(tc["max_torque_n_mm"])
    done = [False] * len(tm)
    stopped, flips = [False] * len(tm), [0] * len(tm)   # alternating across the envelope (below)
    methods = [None] * len(tm)
    last = [None] * len(tm)   # (ln T, ln life/target) of each value's previous step on the same model
    for _ in range(max_iter):
        todo = [k for k in range(len(tm)) if not (done[k] or stopped[k])]
        if not todo:
            break
        trial = []
        for k in todo:
            p = dict(designs[tc["from_index"][k]].point, **{TORQUE_KEY: tm[k]})
            scene = apply_design(base, p)
            trial.append(Design(p, scene, design_id(scene)))
        for k, r in zip(todo, model.predict(trial)):
            flipped = methods[k] is not None and r.method != methods[k]
            flips[k] += flipped
            methods[k], life = r.method, getattr(r, col)
            if not r.valid or not life:
                done[k], methods[k] = True, f"invalid at T_max: {r.reason}"
                continue
            ratio = life / target.value
            done[k] = abs(ratio - 1.0) <= rtol
            if flips[k] >= 2 and not done[k]:
                # the steps crossed the gear surrogate's envelope and back (two models, two lives): the fixed
                # point alternates between them and never converges; stopped here, unconverged, this model's T
                stopped[k] = True
            elif not done[k]:
                here = (math.log(tm[k]), math.log(ratio))
                tm[k] = math.exp(torque_step(here, None if flipped else last[k]))
                last[k] = here
    n_out = sum(1 for x in methods if x != model.method)
    return {**tc, "max_torque_n_mm": tm, "converged": done, "method_at_max_torque": methods,
            "note": f"T_max solved on the {model.method} model: life(T_max) = target to {rtol:g} by T <- T life(T) "
                    "/ target (life is not exactly ~ 1/T there), from the design at each value; window not "
                    "re-checked at T_max" + ("" if tc["grid"] else "; LHS: from the sample with the largest "
                                                                    "estimate at each value")
                    + (f"; at {n_out} values T_max lies outside the gear surrogate's envelope: there it is the "
                       "fallback model's (method_at_max_torque)" if n_out else "")
                    + (f"; at {sum(stopped)} values the steps alternate across the envelope (the two models' "
                       "lives differ there): stopped, not converged" if any(stopped) else "")}
