"""Suite-wide hooks.

The suite runs one test file per core (README's test command: pytest-xdist ``--dist loadfile``), each worker
taking the next file in collection order as it frees up. Files with a long physics run (``@pytest.mark.slow``)
are put first, so the short files fill the end on both cores instead of one core finishing a long file alone
(on 2 cores the alphabetical order left one core idle for the last ~5 of 15.5 minutes). Within a file the
order is the file's own.

Each xdist worker runs its BLAS (numpy's and scipy's OpenBLAS) and OpenMP on one thread. Their default is
one thread per core, so n workers on n cores ran up to 2n-3n threads; one worker per core already uses every
core. Set in the worker's environment before numpy loads, so the FE runs a test starts in subprocesses (the
CLI, joblib's workers) inherit it; a thread count the caller set is kept. Results do not depend on it beyond
round-off: the tests compare floats with tolerances (CONTRIBUTING.md).
"""
from __future__ import annotations

import os

from lifepredict.progress import BLAS_LOAD_TIME_VARS    # the variables the CLI's --threads sets (no numpy import)

if os.environ.get("PYTEST_XDIST_WORKER"):
    for _var in BLAS_LOAD_TIME_VARS:
        os.environ.setdefault(_var, "1")


def pytest_configure(config):
    if os.environ.get("PYTEST_XDIST_WORKER"):
        from threadpoolctl import threadpool_limits    # libraries a plugin loaded before this file

        threadpool_limits(int(os.environ["OPENBLAS_NUM_THREADS"]))


def pytest_collection_modifyitems(session, config, items):
    slow_files = {item.path for item in items if item.get_closest_marker("slow")}
    items.sort(key=lambda item: item.path not in slow_files)     # stable: each file keeps its order
