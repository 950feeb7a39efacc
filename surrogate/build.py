"""One way to build a surrogate: sweep(s) -> fit -> save (used by the CLI and the default-model script).

High fidelity is the FE wear processor (``simulator="fe"``); with ``low_fidelity="giwm"``
a second, cheaper GIWM sweep over the same design space is run into ``DIR/low_fidelity``
and the model learns the FE/GIWM ratio on top of a GIWM-trained correction
(``WearSurrogate.fit(..., low_fidelity=...)``). The shipped default model
(``surrogate/data/default_surrogate.skops``) is built by ``benchmarks/build_default_surrogate.py``
with ``DEFAULT_BUILD`` below.
"""
from __future__ import annotations

import json
import time
import warnings
from dataclasses import dataclass, replace
from pathlib import Path

from typing import TYPE_CHECKING

from lifepredict.errors import InputError
from lifepredict.versions import library_versions

if TYPE_CHECKING:
    from surrogate.dataset import SweepResult
    from surrogate.doe import DesignSpace
    from surrogate.model import WearSurrogate
    from surrogate.simulators import SolverSettings

# The sweep, design, model and persistence modules are imported where a build needs them: a
# query only needs the paths below (``lifepredict surrogate predict`` imports this module for
# DEFAULT_MODEL), and the sweep's modules import pandas (~0.3-1 s).

DATA_DIR = Path(__file__).resolve().parent / "data"
DEFAULT_MODEL = DATA_DIR / "default_surrogate.skops"
DEFAULT_CARD = DATA_DIR / "default_surrogate.json"
DEFAULT_CALIBRATION = Path(__file__).resolve().parents[1] / "lifepredict" / "data" / "si3n4_calibration.json"

# What the shipped model is built with (benchmarks/build_default_surrogate.py): FE at
# mesh 0.05 / step tolerance 0.01 (within 0.2-0.8 % of a 0.035 / 0.005 run, docs/surrogate.md),
# single fidelity (one GP), on two stacked LHS blocks: 32 cases at friction 0 (seed 0, the
# axisymmetric FE, as before) and 30 cases over friction 0..1 (seed 2, the 3D frictional FE,
# ~0.3-1.5 s a case), so the envelope's friction is [0, 1].
DEFAULT_BUILD = {"simulator": "fe", "n_cases": 32, "seed": 0, "low_fidelity": None, "low_cases": 48,
                 "low_seed": 1, "fe_mesh_size": 0.05, "fe_tolerance": 0.01, "friction_max": 0.0,
                 "friction_cases": 30, "friction_seed": 2, "friction_range": [0.0, 1.0]}


def default_space(simulator: str, friction_max: float | None = None) -> DesignSpace:
    """The design space of a build: friction up to 1 for the GIWM twin; 0 for FE unless asked
    (friction 0 is the axisymmetric FE model, seconds per case; friction > 0 a 3D one)."""
    if friction_max is None:
        friction_max = 0.0 if simulator == "fe" else 1.0
    if not 0.0 <= friction_max <= 1.0:
        raise InputError(f"friction maximum must lie in [0, 1], got {friction_max}")
    from surrogate.doe import DesignSpace

    return DesignSpace(friction=(0.0, float(friction_max)))


def stacked_design(space: DesignSpace, n_cases: int, seed: int, friction_cases: int, friction_seed: int,
                   friction_range=(0.0, 1.0)):
    """(design, union space, parts): the LHS of ``space`` (``n_cases``, ``seed``) over a second LHS
    of the same space with friction in ``friction_range`` (``friction_cases``, ``friction_seed``;
    its friction levels at the top of their strata, see below)."""
    import numpy as np
    import pandas as pd

    from surrogate.doe import latin_hypercube

    lo, hi = (float(v) for v in friction_range)
    if not 0.0 <= lo <= hi <= 1.0 or int(friction_cases) < 1:
        raise InputError(f"friction block: range must lie in [0, 1] and cases >= 1, got {friction_range}, "
                         f"{friction_cases}")
    fr_space = replace(space, friction=(lo, hi))
    block = latin_hypercube(fr_space, friction_cases, friction_seed)
    # Friction levels at the top of their LHS strata, lo + (hi - lo) k/n, k = 1..n: still one
    # point per stratum, and the block reaches hi itself, so the trained envelope (the data's
    # range) is the closed [lo or 0, hi] a designer asks for (mu = 1 included), not [.., 0.98].
    n = int(friction_cases)
    if hi > lo:
        k = np.minimum(np.floor((block["friction"].to_numpy() - lo) / (hi - lo) * n), n - 1) + 1
        block["friction"] = lo + (hi - lo) * k / n
    design = pd.concat([latin_hypercube(space, n_cases, seed), block], ignore_index=True)
    union = replace(space, friction=(min(space.friction[0], lo), max(space.friction[1], hi)))
    parts = [{"n_cases": int(n_cases), "seed": int(seed), "design_space": space.to_dict()},
             {"n_cases": int(friction_cases), "seed": int(friction_seed), "design_space": fr_space.to_dict()}]
    return design, union, parts


@dataclass
class BuildResult:
    model: WearSurrogate
    sweep: SweepResult
    low_sweep: SweepResult | None
    fit_s: float
    path: Path


def build_surrogate(out_dir, *, simulator: str = "fe", n_cases: int = 24, seed: int = 0, n_jobs: int = 1,
                    backend: str = "loky", dask_address: str | None = None, fmt: str = "parquet",
                    settings: SolverSettings | None = None, space: DesignSpace | None = None,
                    low_fidelity: str | None = "giwm", low_cases: int = 48, low_seed: int = 1,
                    calibration_window: dict | None = None, on_case=None, model_path=None,
                    friction_cases: int = 0, friction_seed: int = 2,
                    friction_range: tuple[float, float] = (0.0, 1.0)) -> BuildResult:
    """Run the sweep(s) (cached, resumable), fit the surrogate and save it (DIR/model.skops or ``model_path``).

    ``low_fidelity``: "giwm" for the multi-fidelity model, None for a single-fidelity one;
    ignored (None) when ``simulator`` is itself "giwm". ``settings``: the solver settings
    (default ``SolverSettings()``).
    ``friction_cases`` > 0 stacks a second seeded LHS block (``friction_seed``) over ``space``
    with friction in ``friction_range`` under the first (``n_cases`` over ``space``, ``seed``):
    one sweep, one table; the provenance's ``design_parts`` names both blocks and its
    ``design_space`` is their union. The first block's cases keep their cache keys.
    """
    from surrogate.dataset import build_dataset
    from surrogate.model import WearSurrogate
    from surrogate.persist import save_model
    from surrogate.simulators import SolverSettings

    if low_fidelity not in (None, "giwm"):
        raise InputError(f"low fidelity must be 'giwm' or none, got {low_fidelity!r}")
    settings = SolverSettings() if settings is None else settings
    if simulator == "giwm":
        low_fidelity = None
    space = space or default_space(simulator)
    out = Path(out_dir)
    design, parts = None, None
    if friction_cases:
        design, space, parts = stacked_design(space, n_cases, seed, friction_cases, friction_seed, friction_range)
    sweep = build_dataset(out, n_cases=n_cases, seed=seed, space=space, settings=settings, simulator=simulator,
                          n_jobs=n_jobs, backend=backend, dask_address=dask_address, fmt=fmt, on_case=on_case,
                          design=design, design_parts=parts)
    low = None
    if low_fidelity:
        low = build_dataset(out / "low_fidelity", n_cases=low_cases, seed=low_seed, space=space, settings=settings,
                            simulator=low_fidelity, n_jobs=n_jobs, backend=backend, dask_address=dask_address,
                            fmt=fmt)
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # GP optimiser chatter (bounds reached) is not a user problem
        model = WearSurrogate(calibration_window=calibration_window).fit_table(
            sweep.table, sweep.provenance, low_table=None if low is None else low.table,
            low_provenance=None if low is None else low.provenance)
    fit_s = time.perf_counter() - t0
    model.provenance_["fit_s"] = fit_s
    model.provenance_["versions"] = library_versions()
    path = save_model(model, model_path if model_path is not None else out)
    return BuildResult(model, sweep, low, fit_s, path)


def model_card(result: BuildResult) -> dict:
    """A short, human-readable summary of a built model (written beside the shipped one)."""
    m = result.model
    card = {"model_file": result.path.name, "size_bytes": result.path.stat().st_size,
            "training_hash": m.training_hash_, "table_hash": m.source_table_hash_, "simulator": m.simulator,
            "n_cases": result.sweep.provenance["n_cases"], "n_rows": m.n_training_points_,
            "design_parts": result.sweep.provenance.get("design_parts"),
            "solver_settings": result.sweep.provenance["solver_settings"],
            "design_space": result.sweep.provenance["design_space"],
            "envelope": m.envelope_, "calibration_window": m.calibration_window,
            "code_version": result.sweep.provenance["code_version"],
            # the fit's process: its scikit-learn and numpy made the stored factors (lifepredict.versions)
            "versions": m.provenance_.get("versions"),
            "build": {"sweep_wall_s": result.sweep.wall_s, "n_jobs": result.sweep.provenance["build"]["n_jobs"],
                      "fit_s": result.fit_s},
            "low_fidelity": None}
    if result.low_sweep is not None:
        card["low_fidelity"] = {"simulator": result.low_sweep.provenance["simulator"],
                                "n_cases": result.low_sweep.provenance["n_cases"],
                                "table_hash": result.low_sweep.provenance["training_hash"],
                                "sweep_wall_s": result.low_sweep.wall_s}
    return card


def write_card(result: BuildResult, path) -> Path:
    p = Path(path)
    p.write_text(json.dumps(model_card(result), indent=2) + "\n", encoding="utf-8")
    return p
