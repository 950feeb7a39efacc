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

from lifepredict.lazy import LazyModule
from lifepredict.errors import InputError
from surrogate.doe import log_uniform, uniform, unit_hypercube

pd = LazyModule("pandas")  # imported on first use: a prediction from a loaded model needs none

PRESSURE_ANGLE_DEG = 20.0
#: columns of a design table, in LHS dimension order
DESIGN_COLUMNS = ("load_group", "wear_group", "z1", "ratio", "x1", "x2", "freq_ratio", "nu", "internal")
#: span of a sampled profile shift above its lowest value (``min_shift``; a ring: above 0.1)
SHIFT_SPAN = 0.5


def min_shift(teeth) -> np.ndarray:
    """Lowest profile shift of the design for a gear of ``teeth`` (undercut limit of the basic rack, >= 0)."""
    a = math.radians(PRESSURE_ANGLE_DEG)
    return np.maximum(0.0, 1.0 - np.asarray(teeth, dtype=float) * math.sin(a) ** 2 / 2.0)


def undercut_limit(teeth, pressure_angle_deg) -> np.ndarray:
    """Undercut limit of the generating rack, x >= 1 - z sin^2(alpha)/2 (may be negative; arrays broadcast;
    ``lifepredict.physics.gear_geometry.undercut_min_shift`` is the scalar the geometry checks use)."""
    a = np.radians(np.asarray(pressure_angle_deg, dtype=float))
    return 1.0 - np.asarray(teeth, dtype=float) * np.sin(a) ** 2 / 2.0


#: the fields of a wide design space (``GearDesignSpace``; issue 22 item 1) and the value each takes in the
#: narrow one (pressure angle fixed, one material, the SHIFT_SPAN rule, no wear-over-load range). At that
#: value a field is left out of ``to_dict``: a narrow space (and every card and cached run of before) keeps
#: its dictionary.
WIDE_DEFAULTS = {"pressure_angle_deg": (PRESSURE_ANGLE_DEG, PRESSURE_ANGLE_DEG), "e_ratio": (1.0, 1.0),
                 "two_materials": 0.0, "shift": (0.0, 0.0), "wear_over_load": (0.0, 0.0), "contact_ratio_gap": 0.0}


def group_values(groups):
    """A stage's groups by name: a mapping (a dict, a table row) as given, the groups of a real stage
    (``lifepredict.gears.surrogate_doe.StageGroups``, a frozen dataclass) by its ``to_dict``."""
    return groups.to_dict() if hasattr(groups, "to_dict") else groups


def two_materials(groups) -> bool:
    """A stage of two materials: gear 2's modulus or Poisson ratio over gear 1's differs from 1 by more than
    round-off (1e-9; a draw of one material gives exactly 1)."""
    g = group_values(groups)
    return bool(abs(float(g["e_ratio"]) - 1.0) > 1e-9 or abs(float(g["nu_ratio"]) - 1.0) > 1e-9)


def wear_decade(wear_over_load):
    """The decade k (10^k .. 10^(k+1)) of the allowable wear over the load group: a regime's second key
    (``regime_of``); an int for a number, an int array for an array."""
    k = np.floor(np.log10(np.asarray(wear_over_load, dtype=float))).astype(int)
    return int(k) if k.ndim == 0 else k


def regime_of(groups) -> tuple:
    """(mesh, decade k of the allowable wear over the load group, materials): the regime of a stage in which a
    gear surrogate's card scores its held-out runs (issue 22: 10^k .. 10^(k+1) load groups, one or two
    materials, external or internal)."""
    g = group_values(groups)
    wol = float(g["wear_group"]) / float(g["load_group"])
    return ("internal" if g["internal"] else "external", wear_decade(wol),
            2 if two_materials(g) else 1)


#: the path-end zone (``in_path_end_zone``): a path end of the limiting flank wears, unworn, at >= this share of
#: the deepest point's rate ...
PATH_END_RATE_RATIO = 0.95
#: ... and the allowable wear is below this many load groups (a few tooth deflections)
PATH_END_WEAR_OVER_LOAD = 100.0


def path_end_rate_ratio(desc: dict) -> float:
    """The largest unworn wear rate on a path end's share of a flank over the deepest point's: the larger of
    the flank descriptors ``edge_lo`` / ``edge_hi`` (``surrogate.gear_model.descriptors_from_pass``); 1 when the
    deepest unworn wear sits at a path end."""
    return float(max(desc["edge_lo"], desc["edge_hi"]))


def in_path_end_zone(rate_ratio, wear_over_load):
    """Where the blind held-out draws of the fifth build missed most (docs/gear_surrogate.md, "Path ends"): a
    path end wearing at >= ``PATH_END_RATE_RATIO`` of the deepest point's unworn rate with an allowable wear
    under ``PATH_END_WEAR_OVER_LOAD`` load groups. There the tooth deflection loads the path end harder than the
    fast model's quasi-steady sharing does, and the FE's deepest wear moves to it before the wear has
    reshaped the flank. A bool for numbers, a bool array for arrays (row by row)."""
    out = ((np.asarray(rate_ratio, dtype=float) >= PATH_END_RATE_RATIO)
           & (np.asarray(wear_over_load, dtype=float) < PATH_END_WEAR_OVER_LOAD))
    return bool(out) if out.ndim == 0 else out


def regime_key(internal: bool, decade: int) -> str:
    """A regime's name over both material kinds: "external, wear/load 1e1..1e2" (10-100 load groups); the key of its
    band factor in ``GearWearSurrogate.band_scale_by_regime_`` and the start of its ``regime_label``."""
    return f"{'internal' if internal else 'external'}, wear/load 1e{int(decade)}..1e{int(decade) + 1}"


def regime_label(r: tuple) -> str:
    """The card's name of a regime ``(mesh, decade, materials)`` (``regime_of``)."""
    return f"{regime_key(r[0] == 'internal', r[1])}, {r[2]} material{'s' * (r[2] == 2)}"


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
    #: the wide fields (WIDE_DEFAULTS: at these values the space is the narrow one). ``pressure_angle_deg``:
    #: range of the pressure angle; ``two_materials``: share of points with two materials, their modulus
    #: ratio E1/E2 sampled log-uniformly over ``e_ratio`` and each Poisson's ratio over ``nu``; ``shift``:
    #: absolute range of both profile shifts, an external gear's from its undercut limit at the point's
    #: pressure angle up (instead of SHIFT_SPAN above ``min_shift``); ``wear_over_load``: range of the
    #: allowable wear over the load group (H_max / Pi_P), sampled log-uniformly (instead of the load group).
    pressure_angle_deg: tuple = WIDE_DEFAULTS["pressure_angle_deg"]
    e_ratio: tuple = WIDE_DEFAULTS["e_ratio"]
    two_materials: float = WIDE_DEFAULTS["two_materials"]
    shift: tuple = WIDE_DEFAULTS["shift"]
    wear_over_load: tuple = WIDE_DEFAULTS["wear_over_load"]
    #: half width of the band of transverse contact ratios around an integer n >= 2 left out of the space
    #: (``contact_ratio_violation``): there the number of tooth pairs in contact changes and the FE life
    #: departs from the fast model's by up to ~20 % over a few hundredths of the contact ratio
    contact_ratio_gap: float = WIDE_DEFAULTS["contact_ratio_gap"]
    #: the tooth friction coefficients the envelope admits. Not sampled by the training design: the FE
    #: correction is learned on frictionless runs and friction enters the life through the fast model's
    #: torque balance (``lifepredict.gears.contact.friction_torque_factor``), the same in the FE; a build
    #: admits friction up to what a held-out draw of FE runs WITH friction scored (``build-gear
    #: --friction-max``, the card's ``friction_holdout``). (0, 0): frictionless scenes only.
    friction: tuple = (0.0, 0.0)

    @property
    def wide(self) -> bool:
        """Any wide field set (the GP then learns on the wide features, ``surrogate.gear_model.WIDE_FEATURES``)."""
        return any(getattr(self, k) != v for k, v in WIDE_DEFAULTS.items())

    def to_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()
                if k not in WIDE_DEFAULTS or v != WIDE_DEFAULTS[k]}

    @staticmethod
    def all_keys() -> dict:
        """Every field with its default (lists for ranges): what a saved ``design_space_`` may hold."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(GearDesignSpace()).items()}

    @classmethod
    def from_dict(cls, d: dict) -> "GearDesignSpace":
        return cls(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in d.items()})

    def violations(self, groups, rtol: float = 1e-9) -> list[str]:
        """Why a stage's groups (``stage_groups``; ``group_values``) lie outside this design space (empty: inside).

        The box the Latin hypercube filled: each group's range, the profile shifts relative to
        their sampled ranges (external: ``SHIFT_SPAN`` above the undercut limit ``min_shift``;
        a ring: 0.1 .. 0.1 + SHIFT_SPAN), the ratio range of its mesh kind, and the fixed choices
        (pressure angle, same material on both gears); the tooth friction (``friction_violation``)."""
        groups = group_values(groups)
        out = friction_violation(self, groups)
        if self.wide:
            return wide_violations(self, groups, rtol) + out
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


def friction_violation(space: GearDesignSpace, groups: dict) -> list[str]:
    """Why the stage's tooth friction (``friction``, 0 if the groups have none) lies outside ``space.friction``."""
    mu = float(groups.get("friction", 0.0) or 0.0)
    lo, hi = space.friction
    if lo <= mu <= hi:
        return []
    if hi == 0.0:
        return [f"friction = {mu:g}: this model admits frictionless scenes only (no held-out FE runs with friction "
                "scored it)"]
    return [f"friction = {mu:g} is outside [{lo:g}, {hi:g}], the range its held-out FE runs with friction covered"]


def wear_over_deflection_text(groups, ratio: float, bound: float, side: str = "at least") -> str:
    """The allowable wear against the tooth deflection P'/c' of the stage, computed, for the envelope's
    message: ``groups`` may carry ``allowable_mm`` and ``deflection_mm`` (``lifepredict.gears.surrogate_life
    .envelope_reasons`` adds them from the stage's load and mesh stiffness); h/delta = (h/m)/(P'/(Ec m)) x
    c'/Ec, so the trained bound in load groups is ``bound`` x (h/delta) / ratio for this stage's stiffness.
    Empty when they are not given (the message then names only the groups' ratio). ``side``: "at least" for a
    lower bound, "at most" for an upper one."""
    h, d = groups.get("allowable_mm"), groups.get("deflection_mm")
    if not (h and d and d > 0):
        return ""
    r = float(h) / float(d)
    return (f": the allowable wear {1e3 * float(h):.3g} um is {r:.3g} x the tooth deflection P'/c' = "
            f"{1e3 * float(d):.3g} um (the trained runs: {side} {bound * r / ratio:.3g} x)")


def latin_design(space: GearDesignSpace, n_cases: int, seed: int = 0) -> pd.DataFrame:
    """``n_cases`` points of a seeded scrambled Latin hypercube over ``space`` (teeth rounded); a wide
    space: ``latin_design_wide``."""
    if space.wide:
        return latin_design_wide(space, n_cases, seed)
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


# ----------------------------------------------------------------------------- the wide space
#: columns of a wide design table (the narrow DESIGN_COLUMNS, z2 and the wide groups)
WIDE_COLUMNS = ("load_group", "wear_group", "z1", "z2", "ratio", "x1", "x2", "freq_ratio", "nu", "internal",
                "pressure_angle_deg", "e_ratio", "nu_ratio")
#: LHS dimensions of the wide design
_DIMS = 13

def shift_range(space: GearDesignSpace, teeth, pressure_angle_deg, internal=False):
    """(lo, hi) of a gear's profile shift in a wide space: external from the undercut limit at its pressure
    angle (or the space's lower bound, whichever is higher) to the upper bound; a ring over the whole range
    (no rack undercut; the geometry checks judge its tip)."""
    lo = np.where(internal, space.shift[0], np.maximum(space.shift[0], undercut_limit(teeth, pressure_angle_deg)))
    return lo, np.full(np.shape(lo), float(space.shift[1]))


def latin_design_wide(space: GearDesignSpace, n_cases: int, seed: int = 0) -> pd.DataFrame:
    """``n_cases`` points of a seeded scrambled Latin hypercube over a wide ``space`` (module doc). Teeth
    rounded, z2 at least the lowest z1; the allowable wear over the load group is sampled log-uniformly
    over the part of ``wear_over_load`` that keeps the load group in its range."""
    u = unit_hypercube(_DIMS, n_cases, seed)
    internal = u[:, 8] < space.internal
    z1 = np.rint(uniform(u[:, 2], space.z1[0] - 0.499, space.z1[1] + 0.499)).astype(int)
    ratio = np.where(internal, uniform(u[:, 3], *space.ratio_internal), uniform(u[:, 3], *space.ratio))
    z2 = np.maximum(np.rint(ratio * z1).astype(int), int(space.z1[0]))
    alpha = uniform(u[:, 9], *space.pressure_angle_deg)
    lo1, hi1 = shift_range(space, z1, alpha)
    lo2, hi2 = shift_range(space, z2, alpha, internal)
    wear = log_uniform(u[:, 1], *space.wear_group)
    r_lo = np.maximum(space.wear_over_load[0], wear / space.load_group[1])
    r_hi = np.minimum(space.wear_over_load[1], wear / space.load_group[0])
    if np.any(r_lo > r_hi):
        raise InputError("design space: wear_over_load and load_group leave no load group for some wear_group")
    wol = log_uniform(u[:, 0], r_lo, r_hi)
    two = u[:, 10] < space.two_materials
    nu1 = uniform(u[:, 7], *space.nu)
    nu2 = np.where(two, uniform(u[:, 12], *space.nu), nu1)
    return pd.DataFrame({
        "load_group": wear / wol, "wear_group": wear, "z1": z1, "z2": z2, "ratio": z2 / z1,
        "x1": lo1 + u[:, 4] * (hi1 - lo1), "x2": lo2 + u[:, 5] * (hi2 - lo2),
        "freq_ratio": log_uniform(u[:, 6], *space.freq_ratio), "nu": nu1, "internal": internal,
        "pressure_angle_deg": alpha, "e_ratio": np.where(two, log_uniform(u[:, 11], *space.e_ratio), 1.0),
        "nu_ratio": nu1 / nu2})


def contact_ratio_violation(contact_ratio, gap: float) -> str:
    """Why a transverse contact ratio lies in the band left out of a space (empty: it does not, or the stage
    carries none): within ``gap`` of an integer n >= 2, where n + 1 pairs share the load for a moment of the
    mesh cycle (above n) or n - 1 pairs carry it alone (below n). There the tooth deflection and the worn
    tips decide how long the extra pair engages, which the fast model's unworn load sharing does not see:
    the converged FE life departed from it by -16 % .. +21 % within 0.025 of 2, and by <= 5.8 % everywhere
    else, on 119 held-out physical draws (docs/gear_surrogate.md)."""
    if contact_ratio is None or not gap > 0:
        return ""
    eps = float(contact_ratio)
    n = round(eps)
    if n < 2 or abs(eps - n) >= gap:
        return ""
    return (f"contact ratio = {eps:.4g} is within {gap:g} of {n}, where the number of tooth pairs in contact changes "
            f"and the FE life departs from the fast model by up to ~20 % (not trained; docs/gear_surrogate.md)")


def wide_violations(space: GearDesignSpace, groups: dict, rtol: float = 1e-9) -> list[str]:
    """Why a stage's groups lie outside a wide ``space`` (``GearDesignSpace.violations`` of a wide space):
    each group's range, the second material's (E1/E2 and nu2 = nu1 / nu_ratio), the shifts over their
    ranges at the stage's pressure angle (``shift_range``), the wear over the load group."""
    out = []
    internal = bool(groups["internal"])
    if internal and space.internal <= 0 or not internal and space.internal >= 1:
        out.append(f"{'internal' if internal else 'external'} meshes were not trained")
    alpha = float(groups["pressure_angle_deg"])
    e_ratio, nu_ratio = float(groups["e_ratio"]), float(groups["nu_ratio"])
    two = abs(e_ratio - 1.0) > 1e-9 or abs(nu_ratio - 1.0) > 1e-9
    if two and space.two_materials <= 0:
        out.append("different materials on the two gears (trained on one material for both)")
    ranges = {"load_group": space.load_group, "wear_group": space.wear_group, "z1": space.z1,
              "ratio": space.ratio_internal if internal else space.ratio, "freq_ratio": space.freq_ratio,
              "nu": space.nu, "pressure_angle_deg": space.pressure_angle_deg}
    values = {k: float(groups[k]) for k in ranges}
    if two:
        ranges.update({"e_ratio": space.e_ratio, "nu2": space.nu})
        values.update({"e_ratio": e_ratio, "nu2": float(groups["nu"]) / nu_ratio})
    if int(groups["z2"]) < space.z1[0]:
        out.append(f"z2 = {int(groups['z2'])} teeth is below the trained lowest {space.z1[0]:g}")
    for name, z, ring in (("x1", groups["z1"], False), ("x2", groups["z2"], internal)):
        lo, hi = shift_range(space, float(z), alpha, ring)
        ranges[name], values[name] = (float(lo), float(hi)), float(groups[name])
    for k, (lo, hi) in ranges.items():
        v = values[k]
        tol = rtol * max(abs(lo), abs(hi), 1.0)
        if not lo - tol <= v <= hi + tol:
            out.append(f"{k} = {v:.4g} is outside the trained range [{lo:.4g}, {hi:.4g}]")
    cr = contact_ratio_violation(groups.get("contact_ratio"), space.contact_ratio_gap)
    if cr:
        out.append(cr)
    ratio = float(groups["wear_group"]) / float(groups["load_group"])
    lo, hi = space.wear_over_load
    if ratio < lo * (1 - rtol):
        out.append(f"allowable wear over load group (h/m)/(P'/(Ec m)) = {ratio:.4g} is below the trained "
                   f"{lo:g}{wear_over_deflection_text(groups, ratio, lo)}")
    elif ratio > hi * (1 + rtol):
        out.append(f"allowable wear over load group (h/m)/(P'/(Ec m)) = {ratio:.4g} is above the trained "
                   f"{hi:g}{wear_over_deflection_text(groups, ratio, hi, 'at most')}")
    return out
