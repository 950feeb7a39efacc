"""Stored stage wear histories of a refused run, keyed by what determines them.

A refused ``report`` (the limiting flank point outside the calibration window) keeps its work:
the stage wear histories go to ``HISTORY_FILE`` in the output folder with their key, and a rerun
(``--force``) into the same folder loads them instead of simulating again (``report --fe``: minutes
of FE flank wear). The key (``history_key``) is a sha256 of every input that determines a history:
the scene as parsed (the TOML's tables, not its bytes: a comment does not invalidate it), kD, the
wear method, its settings (FE positions, jump tolerance) and the digest of the code that computes
it (``versions.source_digest`` of ``HISTORY_CODE``: any edit there, or another numpy/scipy,
invalidates the store). A store with another key is ignored (the stages are simulated again).

The file is a pickle of plain history dataclasses (the FE history without its position models
and per-jump passes: gigabytes, and nothing the report reads). It is read with an unpickler that
builds only numpy arrays and lifepredict.gears dataclasses, so a foreign file cannot run code.
"""
from __future__ import annotations

import dataclasses
import hashlib
import io
import json
import pickle
from pathlib import Path

#: The store's file name in a report's output folder (listed in report.json ``files``).
HISTORY_FILE = "wear_histories.pkl"
#: The sources a stage wear history depends on (the Winkler and FE wear, the FE, the physics and
#: the schema's defaults, the material library).
HISTORY_CODE = ("lifepredict/gears", "lifepredict/physics", "fem", "lifepredict/schema.py",
                "lifepredict/data/materials.toml")
#: Largest store read back: an FE history is (jumps x flank nodes) x 2 floats per stage, a few MB;
#: far above that the file is not ours.
MAX_STORE_BYTES = 256 * 2**20
_FORMAT = 1


def history_key(scene_dict: dict, kd: float, method: str, settings: dict) -> str:
    """sha256 hex of the inputs and code that determine the stage wear histories."""
    from lifepredict.versions import source_digest

    blob = json.dumps({"format": _FORMAT, "scene": scene_dict, "kd": float(kd).hex(), "method": method,
                       "settings": settings, "code": source_digest(*HISTORY_CODE)}, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()


def _plain_pass(mp):
    from lifepredict.gears.wear import MeshPass

    if type(mp) is MeshPass:
        return mp
    return MeshPass(**{f.name: getattr(mp, f.name) for f in dataclasses.fields(MeshPass)})


def storable(hist):
    """``hist`` without what cannot or need not be stored: the FE history's position models (``fe``)
    and per-jump passes (load-curve closures), its mesh passes as plain ``MeshPass``."""
    changes = {"first": _plain_pass(hist.first), "last": _plain_pass(hist.last)}
    names = {f.name for f in dataclasses.fields(hist)}
    if "fe" in names:
        changes.update(fe=None, passes=[])
    return dataclasses.replace(hist, **changes)


def save_histories(path, key: str, histories: dict) -> None:
    """Write {stage name: history} with ``key`` to ``path``."""
    data = {"format": _FORMAT, "key": key, "histories": {k: storable(h) for k, h in histories.items()}}
    Path(path).write_bytes(pickle.dumps(data, protocol=pickle.HIGHEST_PROTOCOL))


class _Restricted(pickle.Unpickler):
    """Builds numpy arrays and lifepredict.gears dataclasses only (and nothing callable else)."""

    _NUMPY = {("numpy", "ndarray"), ("numpy", "dtype"), ("numpy.core.multiarray", "_reconstruct"),
              ("numpy._core.multiarray", "_reconstruct"), ("numpy.core.multiarray", "scalar"),
              ("numpy._core.multiarray", "scalar"), ("numpy", "float64"), ("numpy", "int64"), ("numpy", "bool_"),
              ("numpy._core.numeric", "_frombuffer"), ("numpy.core.numeric", "_frombuffer")}

    def find_class(self, module, name):
        if (module, name) in self._NUMPY:
            return super().find_class(module, name)
        if module.startswith("lifepredict.gears.") and not name.startswith("_"):
            obj = super().find_class(module, name)
            if isinstance(obj, type) and dataclasses.is_dataclass(obj):
                return obj
        raise pickle.UnpicklingError(f"{module}.{name} is not part of a stored wear history")


def load_histories(path, key: str) -> dict | None:
    """{stage name: history} stored at ``path`` under ``key``; None when there is none, it is
    unreadable, too large or stored for other inputs or code (then the stages are simulated)."""
    p = Path(path)
    try:
        if not p.is_file() or p.stat().st_size > MAX_STORE_BYTES:
            return None
        data = _Restricted(io.BytesIO(p.read_bytes())).load()
    except Exception:   # a damaged or foreign store is not an error: the work is done again
        return None
    if not isinstance(data, dict) or data.get("format") != _FORMAT or data.get("key") != key:
        return None
    hist = data.get("histories")
    return hist if isinstance(hist, dict) else None
