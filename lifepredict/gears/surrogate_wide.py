"""Held-out designs of the wide gear surrogate drawn the way users bring them (issue 22 items 1 and 2):
uniform in the PHYSICAL parameters, not in the gear groups the training design fills.

A draw is a spur stage as a user writes it: module, teeth, pressure angle, profile shifts, face width,
input torque and speed, the two materials (each modulus log-uniform over ``e_mpa``, each Poisson's
ratio uniform over ``nu``; one material for both gears with probability 1 - ``two_materials``), the
allowable wear, and the stage's place in a planetary (N planets: a sun meshes q = 1/N, a ring q = N;
N = 1 a plain pair). Its groups are the stage's (``surrogate_doe.stage_groups``), realised on the 1 mm
reference pair for the FE run (same groups, same wear time: tests/test_gear_surrogate.py). Draws the
report's geometry checks refuse or that lie outside the design space are dropped and counted; the rest
are kept per regime (mesh kind, decade of the allowable wear over the load group, one or two materials;
``surrogate.gear_build.holdout_by_regime``) up to a quota each, so every regime gets its share of a
uniform draw without weighting the draw itself.

Layer: ``gears`` (surrogate_doe; surrogate.gear_doe for the space).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

import numpy as np
import pandas as pd

from lifepredict.errors import InputError
from surrogate.gear_doe import GearDesignSpace, regime_label, regime_of  # noqa: F401 (re-exported)


@dataclass(frozen=True)
class PhysicalSpace:
    """Ranges of the physical parameters of a held-out draw (module doc; log-uniform: module, face width,
    torque, speed, moduli, allowable wear; uniform: the rest). Shifts are uniform from the undercut limit
    at the draw's pressure angle (or ``shift[0]``) to ``shift[1]``, a ring's over all of ``shift``."""

    module_mm: tuple = (0.05, 1.0)
    z1: tuple = (10, 80)
    ratio: tuple = (0.5, 6.0)
    ratio_internal: tuple = (1.5, 8.0)
    shift: tuple = (-0.5, 0.8)
    pressure_angle_deg: tuple = (14.5, 25.0)
    face_width_mm: tuple = (0.2, 5.0)
    torque_n_mm: tuple = (1e-3, 1e4)
    speed_rpm: tuple = (100.0, 1e4)
    e_mpa: tuple = (40e3, 400e3)
    nu: tuple = (0.2, 0.4)
    two_materials: float = 0.5
    allowable_wear_um: tuple = (0.5, 200.0)
    internal: float = 0.5
    planets: tuple = (1, 5)
    #: Coulomb friction coefficient of the tooth pair, uniform; drawn from a stream of its own
    #: (``draw_physical``), so a frictionless space's draws of a seed are those of before
    friction: tuple = (0.0, 0.0)

    def to_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}


def draw_physical(space: PhysicalSpace, n: int, seed: int) -> pd.DataFrame:
    """``n`` seeded draws uniform in the physical parameters (module doc), as a table."""
    from surrogate.gear_doe import undercut_limit

    rng = np.random.default_rng(seed)

    def lin(lo, hi):
        return rng.uniform(lo, hi, n)

    def log(lo, hi):
        return np.exp(rng.uniform(math.log(lo), math.log(hi), n))

    internal = rng.uniform(size=n) < space.internal
    z1 = rng.integers(space.z1[0], space.z1[1] + 1, n)
    ratio = np.where(internal, lin(*space.ratio_internal), lin(*space.ratio))
    z2 = np.maximum(np.rint(ratio * z1).astype(int), int(space.z1[0]))
    alpha = lin(*space.pressure_angle_deg)
    lo1 = np.maximum(space.shift[0], undercut_limit(z1, alpha))
    lo2 = np.where(internal, space.shift[0], np.maximum(space.shift[0], undercut_limit(z2, alpha)))
    two = rng.uniform(size=n) < space.two_materials
    e1, nu1 = log(*space.e_mpa), lin(*space.nu)
    e2, nu2 = np.where(two, log(*space.e_mpa), e1), np.where(two, lin(*space.nu), nu1)
    return pd.DataFrame({
        "module_mm": log(*space.module_mm), "z1": z1, "z2": z2, "internal": internal, "pressure_angle_deg": alpha,
        "x1": lo1 + rng.uniform(size=n) * (space.shift[1] - lo1),
        "x2": lo2 + rng.uniform(size=n) * (space.shift[1] - lo2),
        "face_width_mm": log(*space.face_width_mm), "torque_n_mm": log(*space.torque_n_mm),
        "speed_rpm": log(*space.speed_rpm), "e1_mpa": e1, "nu1": nu1, "e2_mpa": e2, "nu2": nu2,
        "allowable_wear_um": log(*space.allowable_wear_um),
        "planets": rng.integers(space.planets[0], space.planets[1] + 1, n),
        "friction": np.random.default_rng([seed, 1]).uniform(*space.friction, n) if space.friction[1] > 0 else 0.0})


def scene_of_draw(row) -> dict:
    """The gear scene (dict, as a user's GEAR.toml reads) of one physical draw: a pair."""
    gear = {"teeth": int(row["z2"]), "profile_shift": float(row["x2"]),
            "material": {"e_mpa": float(row["e2_mpa"]), "nu": float(row["nu2"])}}
    if bool(row["internal"]):
        gear["internal"] = True
    return {"scene": {"kind": "pair", "module_mm": float(row["module_mm"]),
                      "pressure_angle_deg": float(row["pressure_angle_deg"]),
                      "face_width_mm": float(row["face_width_mm"]),
                      "allowable_wear_mm": 1e-3 * float(row["allowable_wear_um"])},
            "operation": {"input_torque_n_mm": float(row["torque_n_mm"]), "input_speed_rpm": float(row["speed_rpm"]),
                          **({"friction": float(row["friction"])} if float(row.get("friction", 0.0)) else {})},
            "gears": {"pinion": {"teeth": int(row["z1"]), "profile_shift": float(row["x1"]),
                                 "material": {"e_mpa": float(row["e1_mpa"]), "nu": float(row["nu1"])}},
                      "gear": gear}}


def groups_of_draw(row):
    """(StageGroups, None) of a draw, or (None, reason) if the report's geometry checks refuse it. The stage's
    gear-2 meshes per input revolution follow its planets: q = 1/N on a sun (external), N on a ring."""
    from lifepredict.gears.geometry import scene_from_dict
    from lifepredict.gears.surrogate_doe import stage_groups

    try:
        scene = scene_from_dict(scene_of_draw(row), "held-out draw")
    except InputError as exc:
        return None, str(exc)
    st = scene.stages[0]
    n = int(row["planets"])
    q = n if bool(row["internal"]) else 1.0 / n
    st = replace(st, meshes_per_input_rev2=q * st.meshes_per_input_rev1 * st.gear1.teeth / st.gear2.teeth)
    return stage_groups(scene, st), None


def physical_holdout(space: GearDesignSpace, per_regime: int, seed: int, physical: PhysicalSpace = PhysicalSpace(),
                     max_draws: int = 200_000, chunk: int = 2000, extra: dict | None = None) -> tuple[pd.DataFrame, dict]:
    """(design, tally): up to ``per_regime`` draws of every regime of ``space`` (module doc) as design rows
    (``surrogate_doe.design_row`` of the realised 1 mm point, with the draw's physical parameters and its
    regime), and the tally of the draws: how many were drawn, refused by the geometry checks, outside the
    space, kept, left over (their regime full) and refused by the FE's tooth mesh (``fe_validity``).
    ``extra``: more draws in the regimes it names (``regime_label``: the draws whose FE run failed are
    replaced by the next ones of the same sequence, so the first ``per_regime`` stay the same)."""
    from lifepredict.gears.surrogate_doe import design_row, fe_validity

    lo = int(math.floor(math.log10(space.wear_over_load[0])))
    hi = int(math.ceil(math.log10(space.wear_over_load[1]))) - 1
    regimes = [(mesh, dec, mat) for mesh in ("external", "internal") for dec in range(lo, hi + 1) for mat in (1, 2)]
    got = {r: [] for r in regimes}
    quota = {r: per_regime + int((extra or {}).get(regime_label(r), 0)) for r in regimes}
    tally = {"drawn": 0, "invalid": 0, "outside": 0, "fe_refused": 0, "kept": 0, "regime_full": 0}
    k = 0
    while tally["drawn"] < max_draws and any(len(v) < quota[r] for r, v in got.items()):
        for _, row in draw_physical(physical, chunk, seed + 7919 * k).iterrows():
            tally["drawn"] += 1
            g, why = groups_of_draw(row)
            if g is None:
                tally["invalid"] += 1
                continue
            if space.violations(g):
                tally["outside"] += 1
                continue
            r = regime_of(g)
            if r not in got or len(got[r]) >= quota[r]:
                tally["regime_full"] += 1
                continue
            if fe_validity(g.case()) is not None:
                tally["fe_refused"] += 1
                continue
            got[r].append({**design_row(g.case()), **{f"phys_{c}": row[c] for c in row.index},
                           "regime": regime_label(r)})
            tally["kept"] += 1
        k += 1
    tally["per_regime"] = {f"{r[0]}, 1e{r[1]}, {r[2]}": len(v) for r, v in got.items()}
    rows = [x for v in got.values() for x in v]
    return pd.DataFrame(rows), tally


def item1_lhs(space: GearDesignSpace, n: int, seed: int) -> pd.DataFrame:
    """A seeded Latin hypercube over the ranges of issue 22 item 1 as a user states them, NOT the training
    sampler's: z1 10-80, ratio 0.5-6 external / 1.5-8 internal, both profile shifts uniform over -0.5..0.8
    (the geometry checks, not the sampler, remove the undercut ones), pressure angle 14.5-25 deg, E1/E2
    0.1-10 log-uniform with each Poisson's ratio 0.2-0.4 (half the points one material), allowable wear
    10-1e4 load groups; the wear group (which item 1 leaves open) and the mesh frequency ratio over the
    space's ranges. Columns of a design table (``surrogate_doe.case_of``)."""
    from surrogate.doe import log_uniform, uniform, unit_hypercube

    u = unit_hypercube(13, n, seed)
    internal = u[:, 8] < 0.5
    z1 = np.rint(uniform(u[:, 2], 9.501, 80.499)).astype(int)
    z2 = np.rint(z1 * np.where(internal, uniform(u[:, 3], 1.5, 8.0), uniform(u[:, 3], 0.5, 6.0))).astype(int)
    two = u[:, 10] < 0.5
    nu1 = uniform(u[:, 7], 0.2, 0.4)
    wear = log_uniform(u[:, 1], *space.wear_group)
    return pd.DataFrame({"load_group": wear / log_uniform(u[:, 0], 10.0, 1e4), "wear_group": wear, "z1": z1, "z2": z2,
                         "x1": uniform(u[:, 4], -0.5, 0.8), "x2": uniform(u[:, 5], -0.5, 0.8),
                         "freq_ratio": log_uniform(u[:, 6], *space.freq_ratio), "nu": nu1, "internal": internal,
                         "pressure_angle_deg": uniform(u[:, 9], 14.5, 25.0),
                         "e_ratio": np.where(two, log_uniform(u[:, 11], 0.1, 10.0), 1.0),
                         "nu_ratio": nu1 / np.where(two, uniform(u[:, 12], 0.2, 0.4), nu1)})


def envelope_coverage(space: GearDesignSpace, n: int = 2000, seed: int = 0) -> dict:
    """Share of the valid designs (the report's geometry checks: ``surrogate_doe.validity``) of ``item1_lhs``
    that lie inside ``space`` (``GearDesignSpace.violations``), the count of each reason outside, and how
    many of the inside ones the FE cannot mesh (``fe_validity``: the surrogate answers there with a warning)."""
    from collections import Counter

    from lifepredict.gears.surrogate_doe import case_of, fe_validity, stage_groups, validity

    valid = inside = fe_refused = 0
    reasons: Counter = Counter()
    for _, row in item1_lhs(space, n, seed).iterrows():
        case = case_of(row)
        if validity(case) is not None:
            continue
        valid += 1
        why = space.violations(stage_groups(*case.scene_and_stage()))
        if why:
            reasons.update({w.split(" =")[0].split(" is ")[0]: 1 for w in why})
            continue
        inside += 1
        fe_refused += fe_validity(case) is not None
    return {"n": int(n), "seed": int(seed), "valid": valid, "inside": inside,
            "coverage": inside / valid if valid else float("nan"), "fe_refused_inside": int(fe_refused),
            "outside_reasons": dict(reasons)}
