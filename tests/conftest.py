"""Suite-wide hooks.

The suite runs one test file per core (README's test command: pytest-xdist ``--dist loadfile``), each worker
taking the next file in collection order as it frees up. Files with a long physics run (``@pytest.mark.slow``)
are put first, so the short files fill the end on both cores instead of one core finishing a long file alone
(on 2 cores the alphabetical order left one core idle for the last ~5 of 15.5 minutes). Within a file the
order is the file's own.
"""
from __future__ import annotations


def pytest_collection_modifyitems(session, config, items):
    slow_files = {item.path for item in items if item.get_closest_marker("slow")}
    items.sort(key=lambda item: item.path not in slow_files)     # stable: each file keeps its order
