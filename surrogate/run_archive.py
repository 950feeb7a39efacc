"""Finished sweep runs carried between machines: a zip of a run cache (``surrogate.dataset.run_cached``).

A sweep's work directory holds one parquet per finished run, ``SWEEP/cases/KEY.parquet``, KEY the
content digest of the run's inputs and, for the FE flank wear, of the code that ran it
(``lifepredict.gears.surrogate_doe.case_key``). An archive is those files, byte for byte, under the
same relative names (``fe/cases/KEY.parquet``). ``import_runs`` writes every run the work directory
lacks, so a build started on another machine (a fresh CI box, a cluster, the next day) resumes where
the archive ends; a run made by other code has another key and is simply not asked for. Nothing is
re-encoded: an imported run is the file the sweep wrote.

An archive may carry a ``MANIFEST.json``: what made its runs (the FE code digest in their keys and the library
versions in that digest, ``lifepredict.gears.surrogate_doe.run_manifest``). ``manifest_mismatch`` says, before a
build starts, that its FE runs will not be reused by this install and which versions to install so they are.
"""
from __future__ import annotations

import json
import re
import zipfile
from pathlib import Path

from lifepredict.errors import InputError
from lifepredict.files import atomic_write

#: an archive member: SWEEP/cases/KEY.parquet (a sweep directory name, a hex content key)
MEMBER = re.compile(r"^[a-z][a-z0-9_]*/cases/[0-9a-f]{8,64}\.parquet$")
#: the archive's record of the code that made its runs (``export_runs(manifest=...)``)
MANIFEST = "MANIFEST.json"


def run_files(work) -> list[Path]:
    """The finished runs of ``work`` (every ``SWEEP/cases/KEY.parquet``), sorted by name."""
    work = Path(work)
    return sorted(p for p in work.glob("*/cases/*.parquet") if MEMBER.match(p.relative_to(work).as_posix()))


def export_runs(work, archive, manifest: dict | None = None) -> int:
    """Write every finished run of ``work`` into the zip ``archive`` (stored, not recompressed: parquet is
    compressed already); returns how many. ``manifest``: written as ``MANIFEST.json`` with the run count added.
    Written atomically: an interrupted export leaves no partial file."""
    work = Path(work)
    files = run_files(work)
    if not files:
        raise InputError(f"{work}: no finished runs (no */cases/*.parquet) to export", param="work")

    def write(tmp):
        with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_STORED) as z:
            for p in files:
                z.write(p, p.relative_to(work).as_posix())
            if manifest is not None:
                z.writestr(MANIFEST, json.dumps({**manifest, "runs": len(files)}, indent=1, sort_keys=True))

    atomic_write(Path(archive), write)
    return len(files)


def _open(archive) -> zipfile.ZipFile:
    try:
        return zipfile.ZipFile(archive)
    except FileNotFoundError:
        raise InputError(f"run archive {archive}: no such file", param="runs_from") from None
    except zipfile.BadZipFile:
        raise InputError(f"run archive {archive}: not a zip file", param="runs_from") from None


def read_manifest(archive) -> dict | None:
    """The archive's ``MANIFEST.json`` (None: an archive without one)."""
    with _open(Path(archive)) as z:
        if MANIFEST not in z.namelist():
            return None
        try:
            out = json.loads(z.read(MANIFEST))
        except ValueError as exc:
            raise InputError(f"run archive {archive}: {MANIFEST} is not JSON ({exc})", param="runs_from") from None
    if not isinstance(out, dict):
        raise InputError(f"run archive {archive}: {MANIFEST} is not a JSON object", param="runs_from")
    return out


def manifest_mismatch(recorded: dict | None, current: dict) -> str | None:
    """One line saying that the archive's FE runs (``recorded``: its manifest) will not be reused by the code
    of ``current`` (``run_manifest()`` of this install), and why: the library versions that differ, with
    the ones to install, or else the FE code itself; None when the FE code digests agree or the archive
    has no manifest (nothing to compare)."""
    if recorded is None or recorded.get("fe_code_digest") == current["fe_code_digest"]:
        return None
    mine, theirs = current.get("versions", {}), recorded.get("versions", {})
    differ = sorted(k for k in set(mine) | set(theirs) if mine.get(k) != theirs.get(k))
    commit = (recorded.get("provenance") or {}).get("git_commit")
    if differ:
        why = "its runs were made with " + ", ".join(f"{k} {theirs.get(k, 'absent')} (here {mine.get(k, 'absent')})"
                                                     for k in differ)
        pins = [f"{k}=={theirs[k]}" for k in differ if k not in ("python", "lifepredict") and k in theirs]
        fix = "; to reuse them install " + " ".join(pins) if pins else ""
    else:
        why, fix = "its runs were made by other FE code", ""
    return (f"the archive's FE runs will not be reused here: {why}{fix}"
            + (f" (they were made at commit {commit[:12]})" if commit else ""))


def import_runs(archive, work) -> tuple[int, int]:
    """Write the runs of ``archive`` that ``work`` lacks; returns (written, already there). A run already in
    ``work`` is kept as it is. Every member name is checked before anything is written: an archive with a
    name that is not ``SWEEP/cases/KEY.parquet`` (a path outside the work directory above all) is refused."""
    archive, work = Path(archive), Path(work)
    with _open(archive) as z:
        names = [n for n in z.namelist() if not n.endswith("/") and n != MANIFEST]
        bad = [n for n in names if not MEMBER.match(n)]
        if bad:
            raise InputError(f"run archive {archive}: {len(bad)} members are not SWEEP/cases/KEY.parquet "
                             f"(first: {bad[0]!r}); refused, nothing written", param="runs_from")
        written = present = 0
        for name in names:
            target = work / name
            if target.exists():
                present += 1
                continue
            target.parent.mkdir(parents=True, exist_ok=True)
            data = z.read(name)
            atomic_write(target, lambda tmp, data=data: Path(tmp).write_bytes(data))
            written += 1
    return written, present
