"""Writing files so that nothing half-written is ever left behind, and JSON of numpy data.

One atomic writer for the whole product: write into a temporary file beside the target,
flush it to disk, then ``os.replace`` it over the target (atomic on POSIX), so a process
killed mid-write leaves either the old file or the new one, never a mix.
"""
from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Callable

import numpy as np

__all__ = ["atomic_write", "to_jsonable", "dumps_json"]


def atomic_write(path: str | Path, write: Callable[[Path], None]) -> Path:
    """Call ``write(tmp_path)`` then move ``tmp_path`` onto ``path`` atomically.

    ``write`` receives a temporary path in the target's folder (same file system, so the
    final rename is atomic). On any failure the temporary file is removed and the target is
    untouched.
    """
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        write(tmp)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def to_jsonable(obj):
    """numpy arrays/scalars -> lists/floats; NaN/inf -> None (strict JSON).

    Arrays go through ``ndarray.tolist()`` in one call (C speed); only float lists are then
    scanned for non-finite values, and only when the array has any.
    """
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind == "f" and obj.size and not np.isfinite(obj).all():
            return to_jsonable(obj.astype(object).tolist())
        return obj.tolist()
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def dumps_json(payload, indent: int | None = None) -> str:
    """Strict JSON text of ``payload`` (numpy allowed inside)."""
    return json.dumps(to_jsonable(payload), allow_nan=False, indent=indent)
