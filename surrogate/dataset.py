"""Training-data generation: run every case of a design, cache by content hash, record provenance.

Layout of a sweep directory::

    DIR/cases/<hash>.parquet   one finished case (tidy rows), written atomically
    DIR/training.parquet       all cases of the design (or training.csv with fmt="csv")
    DIR/provenance.json        design space, scales, solver settings, code version, hashes

A case's hash covers its physical inputs, the simulator name, the solver settings and
the lifepredict version, so a rerun skips finished cases and an interrupted sweep
resumes where it stopped (each case is saved the moment it returns). Cases run in
parallel with joblib; ``backend="dask"`` sends the same sweep to a Dask cluster through
joblib's dask backend (optional extra ``lifepredict[dask]``).
"""
from __future__ import annotations

import functools
import hashlib
import json
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from lifepredict import __version__
from lifepredict.errors import InputError
from lifepredict.files import atomic_write
from lifepredict.versions import library_versions, source_digest

from surrogate.doe import DesignSpace, PhysicalCase, ReferenceScales, latin_hypercube, realise
from surrogate.simulators import SolverSettings, get_simulator

TABLE_NAME = "training"
PROVENANCE_NAME = "provenance.json"


#: the sources a case's result depends on (lifepredict.versions.source_digest): the simulators,
#: the design's realisation of a case, the FE and the physics they call
SIMULATOR_CODE = ("surrogate/simulators.py", "surrogate/doe.py", "fem", "lifepredict/physics")


def case_hash(case: PhysicalCase, simulator: str, settings: SolverSettings) -> str:
    """Content hash of everything that determines a case's result (floats by repr: exact)."""
    payload = {"case": case.to_dict(), "simulator": simulator, "settings": settings.to_dict(),
               "code": source_digest(*SIMULATOR_CODE)}
    if simulator == "fe" and case.friction > 0:
        # The FE simulator's wear law at friction > 0 is Sarkar's kD_eff (simulators module doc);
        # a frictional case cached before it was (plain kD) must not be reused. Frictionless
        # cases (kD_eff = kD exactly) keep their keys.
        payload["fe_wear_law"] = "sarkar"
    text = json.dumps(payload, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:20]


def table_hash(table: pd.DataFrame) -> str:
    """Content hash of a training table (values and column names, row order included)."""
    h = hashlib.sha256(",".join(map(str, table.columns)).encode("utf-8"))
    h.update(pd.util.hash_pandas_object(table, index=False).to_numpy().tobytes())
    return h.hexdigest()[:20]


def build_provenance() -> dict:
    """Where a build's code came from: the lifepredict version and, when run from a git checkout,
    the commit and whether it is dirty (a provenance record, not a cache key)."""
    out = {"lifepredict": __version__, "git_commit": None, "git_dirty": None}
    root = Path(__file__).resolve().parents[1]
    try:
        out["git_commit"] = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True,
                                           text=True, timeout=10, check=True).stdout.strip()
        status = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--", "surrogate", "lifepredict"],
                                capture_output=True, text=True, timeout=10, check=True).stdout
        out["git_dirty"] = bool(status.strip())
    except (OSError, subprocess.SubprocessError):
        pass
    return out


#: the older name (lifepredict.gears.surrogate_build imports it)
code_version = build_provenance


def run_case(case: PhysicalCase, key: str, case_id: int, *, simulator: str,
             settings: SolverSettings) -> pd.DataFrame:
    """Run one case and return its tidy rows (inputs repeated on every output row)."""
    return tag_rows(get_simulator(simulator)(case, settings), case.to_dict(), case_id, key, simulator=simulator)


def tag_rows(rows: pd.DataFrame, inputs: dict, case_id: int, key: str, **labels) -> pd.DataFrame:
    """A case's tidy rows with its inputs, ``case_id``, ``case_hash`` and ``labels`` on every row."""
    for name, value in {**inputs, "case_id": case_id, "case_hash": key, **labels}.items():
        rows[name] = value
    return rows


def cached_frames(simulate, cases: list, keys: list, cases_dir, **run_options) -> tuple[list, int]:
    """(tables of every case in order, number run now): runs ``simulate(case, key, index)`` through
    :func:`run_cached` for the cases without a saved ``cases_dir/<key>.parquet`` and reads all
    back, each with its index in ``cases`` as ``case_id`` (a cached case may have been run under
    another index). ``run_options`` go to :func:`run_cached`."""
    cases_dir = Path(cases_dir)
    todo = [i for i, k in enumerate(keys) if not (cases_dir / f"{k}.parquet").exists()]
    if todo:
        run_cached(simulate, [(cases[i], keys[i], i) for i in todo], [keys[i] for i in todo], cases_dir,
                   **run_options)
    frames = []
    for i, k in enumerate(keys):
        f = pd.read_parquet(cases_dir / f"{k}.parquet")
        f["case_id"] = i
        frames.append(f)
    return frames, len(todo)


def _write_atomic(frame: pd.DataFrame, path: Path) -> None:
    # a crash mid-write never leaves a half case behind
    atomic_write(path, lambda tmp: frame.to_parquet(tmp, index=False))


@dataclass
class SweepResult:
    """A finished sweep: the tidy ``table``, its ``provenance`` and what was run vs reused."""

    table: pd.DataFrame
    provenance: dict
    n_run: int
    n_cached: int
    wall_s: float
    path: Path | None


def build_dataset(out_dir, n_cases: int = 48, seed: int = 0, *, space: DesignSpace = DesignSpace(),
                  scales: ReferenceScales = ReferenceScales(), settings: SolverSettings = SolverSettings(),
                  simulator: str = "giwm", n_jobs: int = 1, backend: str = "loky",
                  dask_address: str | None = None, design: pd.DataFrame | None = None,
                  fmt: str = "parquet", on_case=None, design_parts: list | None = None) -> SweepResult:
    """Run (or reuse) every case of an LHS design and write the tidy table with provenance.

    ``design`` overrides the LHS (a table with doe.DESIGN_COLUMNS). ``backend``: "loky"
    (local processes, default), "threading", or "dask" (joblib's dask backend; connects to
    ``dask_address`` or starts a local cluster with ``n_jobs`` workers). ``on_case(i, n,
    key)`` is called in the parent after each finished case is saved (progress reporting).
    ``design_parts``: how a given ``design`` was made (e.g. the seeded LHS blocks it stacks),
    recorded in the provenance as is.
    """
    get_simulator(simulator)  # fail fast on an unknown name
    if fmt not in ("parquet", "csv"):
        raise InputError(f"table format must be 'parquet' or 'csv', got {fmt!r}")
    if backend not in ("loky", "threading", "dask"):
        raise InputError(f"backend must be loky, threading or dask, got {backend!r}")
    out = Path(out_dir)
    cases_dir = out / "cases"
    cases_dir.mkdir(parents=True, exist_ok=True)
    if design is None:
        design = latin_hypercube(space, n_cases, seed)
    cases = realise(design, scales)
    keys = [case_hash(c, simulator, settings) for c in cases]
    t0 = time.perf_counter()
    frames, n_run = cached_frames(functools.partial(run_case, simulator=simulator, settings=settings), cases, keys,
                                  cases_dir, n_jobs=n_jobs, backend=backend, dask_address=dask_address,
                                  on_case=on_case)
    wall = time.perf_counter() - t0
    n_cached = len(cases) - n_run
    table = pd.concat(frames, ignore_index=True)
    for col in design.columns:  # the dimensionless design inputs, per row
        table[f"design_{col}"] = np.repeat(design[col].to_numpy(), [len(f) for f in frames])
    provenance = {
        "simulator": simulator,
        "n_cases": len(cases),
        "seed": int(seed),
        "design_space": space.to_dict(),
        "reference_scales": scales.to_dict(),
        "solver_settings": settings.to_dict(),
        "code_version": build_provenance(),
        "versions": library_versions(),
        "case_hashes": keys,
        "training_hash": table_hash(table),
        "n_rows": int(len(table)),
        "created_unix": time.time(),
        "design_parts": design_parts,
        "build": {"n_run": n_run, "n_cached": n_cached, "wall_s": wall, "n_jobs": int(n_jobs),
                  "backend": backend},
    }
    table_path = out / f"{TABLE_NAME}.{fmt}"
    if fmt == "parquet":
        table.to_parquet(table_path, index=False)
    else:
        table.to_csv(table_path, index=False)
    (out / PROVENANCE_NAME).write_text(json.dumps(provenance, indent=2), encoding="utf-8")
    return SweepResult(table, provenance, n_run, n_cached, wall, table_path)


def run_cached(simulate, tasks: list, keys: list, cases_dir, *, n_jobs: int = 1, backend: str = "loky",
               dask_address: str | None = None, on_case=None) -> None:
    """Run ``simulate(*task) -> DataFrame`` for every task and save each result as ``cases_dir/<key>.parquet``.

    The one sweep runner of the package (the pin-on-disc sweep above and the gear surrogate's FE
    sweep, ``lifepredict.gears.surrogate_doe``, use it): joblib processes (``backend="loky"``),
    threads, or a Dask cluster through joblib's dask backend (``dask_address``, or a local
    cluster with ``n_jobs`` workers). Results come back as they finish and are written
    atomically here, in the parent: an interrupted sweep keeps every finished case, a rerun
    skips them (the caller leaves finished keys out of ``tasks``), and remote workers need no
    shared disk. ``simulate`` must be picklable (a module-level function or a partial of one).
    ``on_case(done, total, key)`` after each saved case.
    """
    from joblib import Parallel, delayed, parallel_config

    if backend not in ("loky", "threading", "dask"):
        raise InputError(f"backend must be loky, threading or dask, got {backend!r}")
    cases_dir = Path(cases_dir)
    cases_dir.mkdir(parents=True, exist_ok=True)
    client = None
    if backend == "dask":
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:
            raise InputError("backend 'dask' needs the optional extra: pip install 'lifepredict[dask]'") from None
        if dask_address:
            client = connect_scheduler(dask_address)
        else:
            client = Client(LocalCluster(n_workers=max(1, int(n_jobs)), threads_per_worker=1,
                                         processes=True, dashboard_address=None))
    try:
        with parallel_config(backend=backend, n_jobs=int(n_jobs) if backend != "dask" else -1):
            results = Parallel(return_as="generator_unordered")(
                delayed(_run_keyed)(simulate, task, j) for j, task in enumerate(tasks))
            for done, (j, frame) in enumerate(results, start=1):
                _write_atomic(frame, cases_dir / f"{keys[j]}.parquet")
                if on_case is not None:
                    on_case(done, len(tasks), keys[j])
    finally:
        if client is not None:
            cluster = getattr(client, "cluster", None)
            client.close()
            if cluster is not None:
                cluster.close()


#: How long a client waits for an existing scheduler to answer: a scheduler on the cluster's network
#: answers its handshake in milliseconds, a busy one within a second; 3 s is generous, and a wrong
#: address ends in one line instead of distributed's default 30 s wait and a traceback.
DASK_CONNECT_SECONDS = 3


def connect_scheduler(address: str):
    """THE connection to an existing Dask scheduler (``--dask-scheduler ADDRESS``, every command that
    takes it): a ``dask.distributed.Client``, or one ``InputError`` naming the address."""
    from dask.distributed import Client

    try:
        return Client(address, timeout=DASK_CONNECT_SECONDS)
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"--dask-scheduler {address}: no dask scheduler answers there within "
                         f"{DASK_CONNECT_SECONDS} s ({type(exc).__name__}: {exc})", param="dask_scheduler") from None


def _run_keyed(simulate, task, j):
    return j, simulate(*task)


def load_dataset(path) -> tuple[pd.DataFrame, dict]:
    """Read a sweep directory (or its table file) back: (table, provenance)."""
    p = Path(path)
    d = p if p.is_dir() else p.parent
    table_path = p if p.is_file() else next((d / f"{TABLE_NAME}.{e}" for e in ("parquet", "csv")
                                             if (d / f"{TABLE_NAME}.{e}").exists()), None)
    if table_path is None or not table_path.exists():
        raise InputError(f"no training table in {d} (expected {TABLE_NAME}.parquet or .csv)")
    table = pd.read_parquet(table_path) if table_path.suffix == ".parquet" else pd.read_csv(table_path)
    try:
        provenance = json.loads((d / PROVENANCE_NAME).read_text(encoding="utf-8"))
    except OSError:
        raise InputError(f"no {PROVENANCE_NAME} beside {table_path}") from None
    return table, provenance
