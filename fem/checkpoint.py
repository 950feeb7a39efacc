"""Checkpoints of a wear run: everything the stepping needs to continue bit-for-bit.

A checkpoint is one ``.npz`` (numpy arrays, no pickle) written atomically (``lifepredict.files.atomic_write``), so a run killed while writing leaves the previous checkpoint intact. The run
is deterministic given its state (distance, wear per body, last pressure, next step, mesh
refinement radius, counters, recorded history), so resuming reproduces the uninterrupted run.

Integrity: a fresh run records its inputs (the scene and the run settings) with their sha256
and the code version in ``checkpoint.inputs.json`` beside the checkpoint (``start_run``);
``check_resume`` refuses a resume with other inputs or another code version, naming the
input that differs. A damaged checkpoint (truncated, bad metadata) is an ``InputError``.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from lifepredict.errors import InputError
from lifepredict.files import atomic_write
from lifepredict.versions import library_versions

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
    except Exception as exc:  # noqa: BLE001 - truncated zip, bad JSON, missing member: all "damaged"
        raise InputError(f"checkpoint {path} is damaged or not a wear checkpoint ({type(exc).__name__}: "
                         f"{str(exc).splitlines()[0] if str(exc) else ''}); delete it or start a fresh run") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT_VERSION:
        fmt = meta.get("format") if isinstance(meta, dict) else None
        raise InputError(f"{path}: checkpoint format {fmt} is not {FORMAT_VERSION}")
    from lifepredict.schema import CHECKPOINT_META, check_table

    check_table(f"checkpoint {path.name} meta", meta, CHECKPOINT_META, allow_unknown=True)
    return arrays, meta


# ------------------------------------------------------------------ inputs of a run
#: the sources a wear run's state depends on (lifepredict.versions.source_digest)
WEAR_CODE = ("fem", "lifepredict/physics", "lifepredict/schema.py")


def wear_code_digest() -> str:
    """Digest of the code that determines a wear run's state (``WEAR_CODE`` and the library
    versions): a checkpoint resumes only under the code that wrote it, whatever the version number."""
    from lifepredict.versions import source_digest

    return source_digest(*WEAR_CODE)


def inputs_path(checkpoint: str | Path) -> Path:
    """The inputs record that travels with a checkpoint: ``checkpoint.inputs.json`` beside it."""
    p = Path(checkpoint)
    return p.with_name(p.stem + ".inputs.json")


def fingerprint(inputs: dict) -> str:
    """sha256 of the canonical JSON of ``inputs`` and the code digest."""
    import hashlib

    text = json.dumps({"code_digest": wear_code_digest(), "inputs": inputs}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def start_run(checkpoint: str | Path, inputs: dict) -> None:
    """A fresh run: drop an earlier checkpoint, then record this run's inputs (atomically), so a
    checkpoint on disk always belongs to the inputs recorded beside it."""
    ck = Path(checkpoint)
    ck.parent.mkdir(parents=True, exist_ok=True)
    ck.unlink(missing_ok=True)
    # the library versions travel with the checkpoint (lifepredict.versions); a resume checks only
    # the code digest and the inputs: a checkpoint is state, not a result compared across builds
    record = {"code_digest": wear_code_digest(), "hash": fingerprint(inputs), "inputs": inputs,
              "versions": library_versions()}
    text = json.dumps(record, sort_keys=True, indent=1, default=str)
    atomic_write(inputs_path(ck), lambda tmp: tmp.write_text(text, encoding="utf-8"))


def check_resume(checkpoint: str | Path, inputs: dict) -> None:
    """InputError unless the checkpoint was written for ``inputs`` by this code (digest); the
    message names the first input that differs."""
    ck = Path(checkpoint)
    rec_path = inputs_path(ck)
    if not ck.is_file():
        raise InputError(f"no checkpoint to resume from at {ck}")
    try:
        record = json.loads(rec_path.read_text(encoding="utf-8"))
        recorded, code, digest = record["inputs"], record.get("code_digest"), record["hash"]
    except FileNotFoundError:
        raise InputError(f"checkpoint {ck} has no inputs record {rec_path.name}: it cannot be checked against "
                         "this run; start a fresh run") from None
    except Exception as exc:  # noqa: BLE001 - damaged record
        raise InputError(f"checkpoint inputs record {rec_path} is damaged ({type(exc).__name__}); start a "
                         "fresh run") from None
    if code != wear_code_digest():
        raise InputError(f"checkpoint {ck} was written by other code (sources or libraries, digest {code}; "
                         f"this is {wear_code_digest()}): start a fresh run")
    if not isinstance(recorded, dict) or fingerprint(recorded) != digest:
        raise InputError(f"checkpoint {ck}: its inputs record {rec_path.name} does not match its hash (edited or "
                         "damaged); start a fresh run")
    if digest == fingerprint(inputs):
        return
    mine = json.loads(json.dumps(inputs, sort_keys=True, default=str))
    for key in sorted(set(recorded) | set(mine)):
        if recorded.get(key) != mine.get(key):
            raise InputError(f"checkpoint {ck} was written for {key} = {recorded.get(key)!r}, this run has "
                             f"{mine.get(key)!r}: resume with the same inputs, or start a fresh run")
    raise InputError(f"checkpoint {ck}: the inputs differ from the record in their JSON form; start a fresh run")
