"""The versions of Python and of the libraries a result was computed with (base layer).

Every shipped model card, ``report.json``, ``design.json`` and FE checkpoint records
``library_versions()``; ``lifepredict --version`` prints it; a model loaded under other major
versions of its libraries says so in one line (``version_mismatch``). Versions are read from
the installed distributions' metadata, so nothing heavy is imported to learn them.
"""
from __future__ import annotations

import functools
import platform
from pathlib import Path

#: Distributions whose versions travel with a result (PyPI names), beside Python itself.
LIBRARIES = ("lifepredict", "numpy", "scipy", "scikit-learn", "scikit-fem", "skops", "pandas")


@functools.lru_cache(maxsize=1)
def _versions() -> tuple:
    from importlib.metadata import PackageNotFoundError, version

    out = [("python", platform.python_version())]
    for name in LIBRARIES:
        try:
            out.append((name, version(name)))
        except PackageNotFoundError:  # a source tree run without installing: say so, do not guess
            out.append((name, "not installed"))
    return tuple(out)


def library_versions() -> dict[str, str]:
    """{"python": "3.11.7", "lifepredict": "0.1.0", "numpy": ..., ...} of this process."""
    return dict(_versions())


def version_text() -> str:
    """What ``lifepredict --version`` prints: one line per distribution."""
    v = library_versions()
    return f"lifepredict {v['lifepredict']}\n" + "\n".join(f"  {k} {x}" for k, x in v.items() if k != "lifepredict")


def release_series(text: str) -> str:
    """The part of a version that promises compatibility: the major version, or major.minor
    for a 0.x release (``2.4.6 -> 2``, ``0.13.1 -> 0.13``); the text itself if it is not numeric."""
    parts = str(text).split(".")
    if not parts[0].isdigit():
        return str(text)
    return ".".join(parts[:2]) if parts[0] == "0" and len(parts) > 1 else parts[0]


def version_mismatch(recorded, what: str) -> str | None:
    """One line naming the libraries whose release series differs from this process's, or None.

    ``recorded``: a ``library_versions()`` dict stored with a result (anything else, e.g. a file
    from before versions were recorded, gives a line saying so). ``what`` names the result."""
    if not isinstance(recorded, dict) or not recorded:
        return f"{what} records no library versions (made before they were recorded): it may differ slightly here"
    now = library_versions()
    diff = [f"{k} {recorded[k]} (here {now[k]})" for k in now
            if k in recorded and k != "lifepredict" and release_series(recorded[k]) != release_series(now[k])]
    if not diff:
        return None
    return f"{what} was made with " + ", ".join(diff) + ": its results may differ slightly from a rebuild here"


#: The folder holding the lifepredict, fem and surrogate packages (their sources are read by path).
_SOURCE_ROOT = Path(__file__).resolve().parents[1]


@functools.lru_cache(maxsize=None)
def source_digest(*parts: str) -> str:
    """sha256 (24 hex digits) of the code that determines a stored result, once per process: the
    files of ``parts`` (paths from the source root: a package folder, ``"fem"``,
    ``"lifepredict/physics"``, or one file, ``"lifepredict/schema.py"``; a folder's ``.py`` files
    and, for a data folder, every file, by relative path and content) and ``library_versions()``.
    A cache keyed by it is invalidated by any edit to those sources (or another numpy, scipy, ...),
    never by a version number someone has to remember to bump."""
    import hashlib

    h = hashlib.sha256(repr(sorted(_versions())).encode())
    for part in parts:
        p = _SOURCE_ROOT / part
        if p.is_dir():
            files = sorted(f for f in p.rglob("*") if f.is_file() and "__pycache__" not in f.parts
                           and (f.suffix == ".py" or p.name == "data"))
        else:
            files = [p]
        for f in files:
            h.update(f"\0{f.relative_to(_SOURCE_ROOT).as_posix()}\0".encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:24]


def file_sha256(path) -> str:
    """sha256 (64 hex digits) of a file's bytes, read in 1 MiB chunks."""
    import hashlib

    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(2**20), b""):
            h.update(chunk)
    return h.hexdigest()


def run_provenance(inputs: dict, methods: list[str] | None = None) -> dict:
    """What every page and its JSON state about the run (``provenance``): the lifepredict
    version, the date (UTC, ISO 8601), the sha256 of each input and the methods in words.

    ``inputs``: {role: path (hashed from its bytes), or a dict (hashed from its canonical JSON:
    a calibration given on the command line), or None (skipped)}. Each entry is
    {"role", "name", "sha256", "from": "file" | "values"}."""
    import datetime
    import hashlib
    import json

    rows = []
    for role, src in inputs.items():
        if src is None:
            continue
        if isinstance(src, dict):
            text = json.dumps(src, sort_keys=True, default=str, separators=(",", ":"))
            rows.append({"role": role, "name": "(given as values)", "from": "values",
                         "sha256": hashlib.sha256(text.encode()).hexdigest()})
        else:
            rows.append({"role": role, "name": Path(src).name, "from": "file", "sha256": file_sha256(src)})
    return {"lifepredict": library_versions()["lifepredict"],
            "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "inputs": rows, "methods": list(methods or [])}
