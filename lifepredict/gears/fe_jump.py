"""Cycle jumps of the FE flank wear controlled on the change of the worn profile (issue 21, item 1).

The model is the error-controlled step of ``fem.stepping.implicit_step``: a jump dN from the worn
flanks h with the rates r(h) (loads implicit at the end of the jump, ``FEMeshWear.mesh_pass``) is
checked by the rates s on the jumped flanks h + dN r; its local error on the profile is the
difference of the Euler and the trapezoid step, 0.5 dN ||s - r||, measured against the worn profile
after the jump, ||h + dN r|| (L2 over the flank arcs of both flanks). Accepted when <= ``tol``.

Why not the rate change ||s - r|| / ||r|| of ``lifepredict.gears.wear.jump_to_allowable``: with the
wear following the FE contact, the local rate field carries the FE band's own structure (the
pressure profile of a worn, nearly conformal contact, its edges, the sampled positions) and moves
with it, so the relative L2 change of the RATES stays O(0.1..1) however short the jump, while the
profile it integrates to changes by dN times that: a rate-controlled jump shrinks to its floor
(docs/fe_wear.md, "Contact-following deposit"). The profile error scales with dN^2 and is
dominated by the converged quantity (the worn profile), not by the position sampling, so the
accepted jumps are the same whatever the position count.
"""
from __future__ import annotations

import math

import numpy as np

from lifepredict.gears.fe_deposit import trapezoid_weights
from lifepredict.gears.wear import JumpRecord, jump_start


def jump_on_profile(rates, grids, allowable_mm: float, tol: float, max_jumps: int, *, label: str = "FE wear",
                    on_accept=None, max_fraction: float = 0.05) -> tuple:
    """Cycle jumps until the deepest flank wear reaches ``allowable_mm`` (same returns as
    ``lifepredict.gears.wear.jump_to_allowable``): (revolutions, h1 history, h2 history, life, first pass,
    last pass, rejected, warnings). ``rates(h1, h2, dn) -> (rate1, rate2, pass)`` [mm/rev]; each jump
    raises the deepest wear by <= ``max_fraction`` of the allowable (>= 20 points on the wear curve)."""
    g1, g2 = grids
    w1, w2 = trapezoid_weights(g1.s_mm), trapezoid_weights(g2.s_mm)

    def norm(a, b):
        return math.sqrt(float(np.sum(w1 * a * a) + np.sum(w2 * b * b)))

    h1, h2, r1, r2, first, peak, dn, dn_min = jump_start(rates, g1.s_mm.size, g2.s_mm.size, allowable_mm)
    record = JumpRecord(h1, h2, allowable_mm, on_accept)
    rejected, warnings, last, rmax = 0, [], first, peak
    for _ in range(max_jumps):
        dn = min(dn, max_fraction * allowable_mm / rmax)
        r1, r2, start = rates(h1, h2, dn)
        t1, t2 = h1 + dn * r1, h2 + dn * r2
        s1, s2, mp = rates(t1, t2, dn)
        err = 0.5 * dn * norm(s1 - r1, s2 - r2) / max(norm(t1, t2), 1e-300)
        if err > tol and dn > dn_min:
            dn = max(dn * max(0.2, 0.9 * math.sqrt(tol / err)), dn_min)
            rejected += 1
            continue
        if err > tol:
            warnings.append(f"{label} jump at its floor with profile error {err:.2g} > tol {tol:g}")
        h1, h2, last = t1, t2, mp
        rmax = max(s1.max(), s2.max(), r1.max(), r2.max())
        if record.accept(dn, start, h1, h2):
            break
        dn *= 2.0 if err <= 0 else min(2.0, 0.9 * math.sqrt(tol / err))
    else:
        raise record.not_reached(label, max_jumps)
    return (*record.history(), first, last, rejected, warnings)
