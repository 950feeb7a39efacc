"""Design of experiments of the gear wear surrogate in dimensionless gear groups (theory §8.11):
the design space (the model's training envelope) and its seeded Latin hypercube.

The groups of one mesh stage (eqs. 8.29-8.31; the dimensional analysis is in
``lifepredict.gears.surrogate_doe``): load group Pi_P = P'/(Ec m), allowable wear group h/m,
teeth z1, ratio u = z2/z1, profile shifts x1, x2, the mesh frequency ratio q, Poisson's ratio
and the mesh kind (internal / external), with the pressure angle (20 deg) and the basic rack
fixed. Realising a design point as a spur mesh and running it needs gear scenes and the
gear wear simulation, which live above this layer (``lifepredict.gears.surrogate_doe``:
GearCase, valid_design, run_sweep); this module is numbers only.

Layer: ``surrogate`` (imports lifepredict.errors, numpy, pandas, scipy).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd

from lifepredict.errors import InputError
from surrogate.doe import log_uniform, uniform, unit_hypercube

PRESSURE_ANGLE_DEG = 20.0
#: columns of a design table, in LHS dimension order
DESIGN_COLUMNS = ("load_group", "wear_group", "z1", "ratio", "x1", "x2", "freq_ratio", "nu", "internal")
#: span of a sampled profile shift above its lowest value (``min_shift``; a ring: above 0.1)
SHIFT_SPAN = 0.5


def min_shift(teeth) -> np.ndarray:
    """Lowest profile shift of the design for a gear of ``teeth`` (undercut limit of the basic rack, >= 0)."""
    a = math.radians(PRESSURE_ANGLE_DEG)
    return np.maximum(0.0, 1.0 - np.asarray(teeth, dtype=float) * math.sin(a) ** 2 / 2.0)


def group_values(groups):
    """A stage's groups by name: a mapping (a dict, a table row) as given, the groups of a real stage
    (``lifepredict.gears.surrogate_doe.StageGroups``, a frozen dataclass) by its ``to_dict``."""
    return groups.to_dict() if hasattr(groups, "to_dict") else groups


@dataclass(frozen=True)
class GearDesignSpace:
    """Ranges of the dimensionless gear groups (module doc). ``load_group`` and ``wear_group``
    (the allowable wear over the module a run goes to) and ``freq_ratio`` are sampled
    log-uniformly, the rest uniformly; a profile shift is sampled over ``SHIFT_SPAN`` above
    the gear's undercut limit (``min_shift``); ``ratio`` of an internal mesh over
    ``ratio_internal``. ``internal``: fraction of internal meshes (0..1)."""

    load_group: tuple = (1e-5, 2e-3)
    wear_group: tuple = (0.02, 0.12)
    z1: tuple = (14, 40)
    ratio: tuple = (1.0, 4.0)
    ratio_internal: tuple = (2.0, 5.0)
    freq_ratio: tuple = (0.2, 5.0)
    nu: tuple = (0.22, 0.32)
    internal: float = 0.5
    #: lower bound of H_max / Pi_P (allowable wear over the load group, ~ wear over tooth deflection);
    #: 0 = none. With a bound, a point's load group is sampled up to min(hi, H_max / bound).
    min_wear_over_load: float = 0.0

    def to_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, d: dict) -> "GearDesignSpace":
        return cls(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in d.items()})

    def violations(self, groups, rtol: float = 1e-9) -> list[str]:
        """Why a stage's groups (``stage_groups``; ``group_values``) lie outside this design space (empty: inside).

        The box the Latin hypercube filled: each group's range, the profile shifts relative to
        their sampled ranges (external: ``SHIFT_SPAN`` above the undercut limit ``min_shift``;
        a ring: 0.1 .. 0.1 + SHIFT_SPAN), the ratio range of its mesh kind, and the fixed choices
        (pressure angle, same material on both gears)."""
        groups = group_values(groups)
        out = []
        if not math.isclose(float(groups["pressure_angle_deg"]), PRESSURE_ANGLE_DEG, rel_tol=1e-12):
            out.append(f"pressure angle {groups['pressure_angle_deg']:g} deg (trained at {PRESSURE_ANGLE_DEG:g} "
                       "deg only)")
        for k, what in (("e_ratio", "Young's moduli"), ("nu_ratio", "Poisson's ratios")):
            if not math.isclose(float(groups[k]), 1.0, rel_tol=1e-9):
                out.append(f"different {what} on the two gears (trained on one material for both)")
        internal = bool(groups["internal"])
        if internal and self.internal <= 0 or not internal and self.internal >= 1:
            out.append(f"{'internal' if internal else 'external'} meshes were not trained")
        ranges = {"load_group": self.load_group, "wear_group": self.wear_group, "z1": self.z1,
                  "ratio": self.ratio_internal if internal else self.ratio, "freq_ratio": self.freq_ratio,
                  "nu": self.nu}
        x2_lo = 0.1 if internal else float(min_shift(groups["z2"]))
        ranges["x1"] = (float(min_shift(groups["z1"])), float(min_shift(groups["z1"])) + SHIFT_SPAN)
        ranges["x2"] = (x2_lo, x2_lo + SHIFT_SPAN)
        for k, (lo, hi) in ranges.items():
            v = float(groups[k])
            tol = rtol * max(abs(lo), abs(hi), 1.0)
            if not lo - tol <= v <= hi + tol:
                out.append(f"{k} = {v:.4g} is outside the trained range [{lo:.4g}, {hi:.4g}]")
        ratio = float(groups["wear_group"]) / float(groups["load_group"])
        if self.min_wear_over_load > 0 and ratio < self.min_wear_over_load * (1 - rtol):
            out.append(f"allowable wear over load group (h/m)/(P'/(Ec m)) = {ratio:.4g} is below the trained "
                       f"{self.min_wear_over_load:g}{wear_over_deflection_text(groups, ratio, self.min_wear_over_load)}"
                       ", a regime where the FE life departed from the fast model's by up to 60 % in the first "
                       "design over it (docs/gear_surrogate.md, theory §8.11)")
        return out


def wear_over_deflection_text(groups, ratio: float, bound: float) -> str:
    """The allowable wear against the tooth deflection P'/c' of the stage, computed, for the envelope's
    message: ``groups`` may carry ``allowable_mm`` and ``deflection_mm`` (``lifepredict.gears.surrogate_life
    .envelope_reasons`` adds them from the stage's load and mesh stiffness); h/delta = (h/m)/(P'/(Ec m)) x
    c'/Ec, so the trained bound in load groups is ``bound`` x (h/delta) / ratio for this stage's stiffness.
    Empty when they are not given (the message then names only the groups' ratio)."""
    h, d = groups.get("allowable_mm"), groups.get("deflection_mm")
    if not (h and d and d > 0):
        return ""
    r = float(h) / float(d)
    return (f": the allowable wear {1e3 * float(h):.3g} um is {r:.3g} x the tooth deflection P'/c' = "
            f"{1e3 * float(d):.3g} um (the trained runs: at least {bound * r / ratio:.3g} x)")


def latin_design(space: GearDesignSpace, n_cases: int, seed: int = 0) -> pd.DataFrame:
    """``n_cases`` points of a seeded scrambled Latin hypercube over ``space`` (teeth rounded)."""
    u = unit_hypercube(len(DESIGN_COLUMNS), n_cases, seed)
    n = len(u)

    def logu(col, lo, hi):
        return log_uniform(u[:, col], lo, hi)

    def lin(col, lo, hi):
        return uniform(u[:, col], lo, hi)

    internal = u[:, 8] < space.internal
    z1 = np.rint(lin(2, space.z1[0] - 0.499, space.z1[1] + 0.499)).astype(int)
    ratio = np.where(internal, lin(3, *space.ratio_internal), lin(3, *space.ratio))
    z2 = np.maximum(np.rint(ratio * z1).astype(int), z1)
    x1 = min_shift(z1) + u[:, 4] * SHIFT_SPAN
    x2 = np.where(internal, u[:, 5] * SHIFT_SPAN + 0.1, min_shift(z2) + u[:, 5] * SHIFT_SPAN)
    wear = logu(1, *space.wear_group)
    lg_hi = np.full(n, float(space.load_group[1]))
    if space.min_wear_over_load > 0:
        lg_hi = np.minimum(lg_hi, wear / space.min_wear_over_load)
        if np.any(lg_hi <= space.load_group[0]):
            raise InputError("design space: wear_group / min_wear_over_load falls below the load group's lower bound")
    load = log_uniform(u[:, 0], space.load_group[0], lg_hi)
    return pd.DataFrame({
        "load_group": load, "wear_group": wear,
        "z1": z1, "z2": z2, "ratio": z2 / z1, "x1": x1, "x2": x2,
        "freq_ratio": logu(6, *space.freq_ratio), "nu": lin(7, *space.nu), "internal": internal,
    })
