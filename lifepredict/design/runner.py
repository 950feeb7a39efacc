"""How ``lifepredict design`` evaluates designs: a result cache on disk (joblib files keyed by
content digests, ``lifepredict.design.spec.cache_key``) and a parallel map (joblib processes or
Dask) with one progress bar under the one progress switch (``lifepredict.progress``)."""
from __future__ import annotations

import os
import warnings
from contextlib import contextmanager
from pathlib import Path

from lifepredict.errors import PARAM_SLOT, InputError


def cache_path(cache_dir, name: str) -> Path | None:
    return None if cache_dir is None else Path(cache_dir) / name


def cache_load(path: Path | None):
    if path is None or not path.exists():
        return None
    import joblib

    try:
        return joblib.load(path)
    except Exception:  # noqa: BLE001 - a damaged cache entry is recomputed, never fatal
        return None


def cache_save(path: Path | None, value) -> None:
    if path is None:
        return
    import joblib

    from lifepredict.files import atomic_write

    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, lambda tmp: joblib.dump(value, tmp))


def pickle_load(path: Path | None):
    """A cache entry written by ``pickle_save``; None if absent or damaged (then recomputed)."""
    if path is None or not path.exists():
        return None
    import pickle

    try:
        with open(path, "rb") as fh:
            return pickle.load(fh)
    except Exception:  # noqa: BLE001 - a damaged cache entry is recomputed, never fatal
        return None


def pickle_save(path: Path | None, value) -> None:
    """A small cache entry as a plain pickle (C pickler), renamed into place without an fsync
    (``files.atomic_write(durable=False)``: a damaged entry is a miss of ``pickle_load``). For the
    entries written once per tooth geometry of a sweep, where joblib's pickler and the fsync cost
    ~6 ms an entry (more than the unworn mesh pass they store). Not readable by ``cache_load``: a
    kind of entry uses one pair, under its own file names."""
    if path is None:
        return
    import pickle

    from lifepredict.files import atomic_write

    def write(tmp: Path) -> None:
        with open(tmp, "wb") as fh:
            pickle.dump(value, fh, protocol=pickle.HIGHEST_PROTOCOL)

    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, write, durable=False)


def parallel_map(fn, tasks: list, n_jobs: int = 1, backend: str = "local", desc: str = "", progress: bool = False,
                 dask_address: str | None = None):
    """``[fn(*t) for t in tasks]`` with joblib (local processes) or Dask (``backend="dask"``: the running
    cluster at ``dask_address``, e.g. tcp://host:8786, else a local cluster of ``n_jobs`` workers); a
    progress bar on stderr when ``progress`` and the one switch (``lifepredict.progress``) are on."""
    if not tasks:
        return []
    from lifepredict.progress import call_capturing_warnings, progress_bar, progress_enabled, reissue_warnings

    bar = progress_bar(len(tasks), desc=desc, enabled=progress and progress_enabled(), leave=False)
    try:
        if n_jobs == 1 and backend == "local" and not dask_address:
            out = []
            for t in tasks:
                out.append(fn(*t))
                bar.update(1)
            return out
        import joblib

        if backend == "dask" or dask_address:
            with dask_client(dask_address, n_jobs), joblib.parallel_config(backend="dask"):
                out = []
                for r, recs in joblib.Parallel(return_as="generator")(
                        joblib.delayed(call_capturing_warnings)(fn, *t) for t in tasks):
                    reissue_warnings(recs)   # a worker's warnings go to the run's notes, not its stderr
                    out.append(r)
                    bar.update(1)
                return out
        out = []
        for r, recs in joblib.Parallel(n_jobs=n_jobs, return_as="generator")(
                joblib.delayed(call_capturing_warnings)(fn, *t) for t in tasks):
            reissue_warnings(recs)   # a worker's warnings go to the run's notes, not its stderr
            out.append(r)
            bar.update(1)
        return out
    finally:
        bar.close()


#: Starting local worker processes for a design sweep (loky spawn, the imports, the gear surrogate
#: model read in each worker) took ~3.4 s for two workers on this 2-core box, while the cold
#: 1 000-design sweep of benchmarks/bench_design_lhs.py is ~3 s of work in one process: below this
#: many seconds of work saved, the workers cost more than they save (``local_or_workers``).
WORKER_START_S = 3.0


def local_or_workers(serial_s: float, n_jobs: int, backend: str = "local",
                     dask_address: str | None = None) -> tuple[int, str, str | None]:
    """(n_jobs, backend, dask_address) to run about ``serial_s`` seconds of work (its estimate in
    one process) with: one process when local worker processes would save less than they cost
    to start (``serial_s (1 - 1/n_jobs) < WORKER_START_S``), else as asked. A Dask cluster (the
    dask backend or an address) is used whatever the size: it was asked for by name. The rows are
    the same either way (each task is the same function of its inputs)."""
    if backend != "local" or dask_address or n_jobs <= 1:
        return n_jobs, backend, dask_address
    if serial_s * (1.0 - 1.0 / n_jobs) < WORKER_START_S:
        return 1, "local", None
    return n_jobs, backend, dask_address


def check_dask_address(address: str) -> str:
    """``--dask-scheduler ADDRESS``: a scheduler address (tcp://host:8786, tls://..., or host:port)."""
    text = str(address).strip()
    rest = text.split("://", 1)[1] if "://" in text else text
    if not rest or any(c.isspace() for c in text) or ("://" not in text and ":" not in text):
        raise InputError(f"--dask-scheduler {address!r}: expected a scheduler address such as tcp://host:8786",
                         param="dask_scheduler")
    return text


@contextmanager
def dask_client(address: str | None, n_jobs: int = 1):
    """A dask.distributed client of the scheduler at ``address`` (an existing cluster: only the client is
    closed afterwards), or of a local cluster of ``n_jobs`` single-threaded worker processes (closed
    afterwards), as ``surrogate build --dask-scheduler`` connects (``surrogate.dataset.run_cached``)."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise InputError("the dask backend needs the dask extra: pip install 'lifepredict[dask]'") from None
    if address:
        from surrogate.dataset import connect_scheduler

        client = connect_scheduler(address)
        try:
            yield client
        finally:
            client.close()
        return
    with LocalCluster(n_workers=max(n_jobs, 1), threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        yield client


def available_cores() -> int:
    """Cores this process may run on (its affinity mask, not the machine's count)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - macOS / Windows
        return max(1, os.cpu_count() or 1)


def cap_jobs(jobs) -> int:
    """``jobs`` (an integer >= 1) capped at ``available_cores()`` with one warning: more workers
    than cores only add start-up time and memory (100 000 workers never started)."""
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise InputError(f"{PARAM_SLOT} must be an integer >= 1, got {jobs!r}", param="jobs")
    cores = available_cores()
    if jobs > cores:
        warnings.warn(f"jobs = {jobs} is more than the {cores} cores available: running {cores} workers",
                      stacklevel=2)
        return cores
    return jobs
