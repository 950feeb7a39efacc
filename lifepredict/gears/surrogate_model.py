"""Gear wear surrogate: the limiting flank's wear against cycles from FE flank wear runs
(multi-fidelity on the Winkler path), with a band and a training envelope (theory §8.11).

The learning part (features, descriptors of a mesh pass, curve points, GearWearSurrogate) is
``surrogate.gear_model``, re-exported here (its old home: report, design and tests import it from
here, and model files saved before the move name the class by this path). What stays here needs
the gear scenes or the gear wear simulation: the unworn Winkler mesh pass of a stage, the
descriptors of a design table, which FE runs are resolved in mesh positions.
"""
from __future__ import annotations

import numpy as np

from lifepredict.lazy import LazyModule
from surrogate.gear_model import (DESCRIPTORS, EDGE_SHARE, FEATURES, GROUPS, MIN_RUNS_PER_KIND,  # noqa: F401
                                  WEAR_LEVELS, WIDE_FEATURES, WIDE_GROUPS, GearWearSurrogate, _life_rows,
                                  curve_points, descriptors_from_pass, design_key, features, finished_runs)

pd = LazyModule("pandas")  # imported on first use: a prediction from a loaded model needs none


def initial_descriptors(scene, stage) -> tuple[dict, dict]:
    """Per flank: r0 and the rate-profile descriptors of the unworn Winkler mesh pass (``flank_descriptors``)."""
    from lifepredict.gears.wear import flank_grids, mesh_pass

    g = stage.geometry
    grids = flank_grids(g, 481)
    z = np.zeros(481)
    mp = mesh_pass(g, stage.omega1_rad_s, stage.load_n_mm, stage.ec_mpa, stage.mesh_stiffness_n_mm2, z, z, grids,
                   241, sharing="worn", meshes_per_rev=(stage.meshes_per_input_rev1, stage.meshes_per_input_rev2),
                   pressure=False, friction=stage.friction)
    return flank_descriptors(stage, mp)


def flank_descriptors(stage, mp) -> tuple[dict, dict]:
    """``descriptors_from_pass`` of a stage's unworn pass ``mp`` (its flank grids and traverse), with the same
    flanks' rates under the elastic sharing of unworn teeth (``wear.equal_share_rates``, one deposit)."""
    from lifepredict.gears.wear import equal_share_rates, flank_grids

    g = stage.geometry
    shared = equal_share_rates(g, stage.omega1_rad_s, stage.load_n_mm, flank_grids(g, mp.rate1.size), mp.xi_mm.size,
                               stage.friction)
    return descriptors_from_pass(stage, mp, shared)


def resolved_runs(table: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(resolved, unresolved) rows of the finished runs: an FE run whose worn load curve alternated between
    mesh positions (``fe_wear.load_roughness`` above ``fe_wear.ROUGHNESS_LIMIT``) is no reference: its
    wear is deposited away from its FE contact, and its life may move with the number of positions
    (by < 2 % to ~10 % per doubling in docs/fe_wear.md; the check cannot tell which), so it is neither
    trained on nor used to score the model. Nor is a run that had to show its life unchanged at twice the
    positions (``fe_wear.doubling_reason``: its deepest wear beyond its outermost FE position, or a contact
    ratio above 2) and whose life still moved by more than ``fe_wear.END_TOL`` from 24 to 48 positions
    (``end_converged`` 0). Runs without the columns (Winkler) count as resolved."""
    from lifepredict.gears.fe_wear import ROUGHNESS_LIMIT

    table = finished_runs(table)
    if "load_roughness" not in table.columns:
        return table, table.iloc[:0]
    bad = table["load_roughness"].to_numpy(float) > ROUGHNESS_LIMIT
    if "end_converged" in table.columns:
        bad |= table["end_converged"].to_numpy(float) == 0.0
    return table[~bad], table[bad]


def add_descriptors(points: pd.DataFrame) -> pd.DataFrame:
    """The DESCRIPTORS of the flank of each row as columns (one mesh pass per distinct design point)."""
    from lifepredict.gears.surrogate_doe import case_of

    cache = {}
    cols = {k: np.empty(len(points)) for k in DESCRIPTORS}
    for i, (_, row) in enumerate(points.iterrows()):
        key = row["design_key"]
        if key not in cache:
            cache[key] = initial_descriptors(*case_of(row).scene_and_stage())
        d = cache[key][int(row["flank"]) - 1]
        for k in DESCRIPTORS:
            cols[k][i] = d[k]
    out = points.copy()
    for k, v in cols.items():
        out[k] = v
    return out
