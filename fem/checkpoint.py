"""Checkpoints of a wear run: everything the stepping needs to continue bit-for-bit.

A checkpoint is one ``.npz`` (numpy arrays, no pickle) written atomically (``lifepredict.files.atomic_write``), so a run killed while writing leaves the previous checkpoint intact. The run
is deterministic given its state (distance, wear per body, last pressure, next step, mesh
refinement radius, counters, recorded history), so resuming reproduces the uninterrupted run.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from lifepredict.errors import InputError
from lifepredict.files import atomic_write

FORMAT_VERSION = 1


def save_checkpoint(path: str | Path, arrays: dict[str, np.ndarray], meta: dict) -> None:
    """Write ``arrays`` and a JSON ``meta`` dict atomically to ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {f"a_{k}": np.asarray(v) for k, v in arrays.items()}
    payload["meta_json"] = np.frombuffer(json.dumps({"format": FORMAT_VERSION, **meta}).encode(), dtype=np.uint8)

    def write(tmp: Path) -> None:
        with open(tmp, "wb") as fh:
            np.savez(fh, **payload)

    atomic_write(path, write)


def load_checkpoint(path: str | Path) -> tuple[dict[str, np.ndarray], dict]:
    """Read a checkpoint written by ``save_checkpoint``; InputError if it is not one."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"no checkpoint to resume from at {path}")
    try:
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(bytes(data["meta_json"]).decode())
            arrays = {k[2:]: data[k] for k in data.files if k.startswith("a_")}
    except (OSError, ValueError, KeyError) as exc:
        raise InputError(f"{path} is not a readable wear checkpoint ({exc})") from None
    if meta.get("format") != FORMAT_VERSION:
        raise InputError(f"{path}: checkpoint format {meta.get('format')} is not {FORMAT_VERSION}")
    return arrays, meta
