"""Finished sweep runs carried between machines: a zip of a run cache (``surrogate.dataset.run_cached``).

A sweep's work directory holds one parquet per finished run, ``SWEEP/cases/KEY.parquet``, KEY the
content digest of the run's inputs and, for the FE flank wear, of the code that ran it
(``lifepredict.gears.surrogate_doe.case_key``). An archive is those files, byte for byte, under the
same relative names (``fe/cases/KEY.parquet``). ``import_runs`` writes every run the work directory
lacks, so a build started on another machine (a fresh CI box, a cluster, the next day) resumes where
the archive ends; a run made by other code has another key and is simply not asked for. Nothing is
re-encoded: an imported run is the file the sweep wrote.
"""
from __future__ import annotations

import re
import zipfile
from pathlib import Path

from lifepredict.errors import InputError
from lifepredict.files import atomic_write

#: an archive member: SWEEP/cases/KEY.parquet (a sweep directory name, a hex content key)
MEMBER = re.compile(r"^[a-z][a-z0-9_]*/cases/[0-9a-f]{8,64}\.parquet$")


def run_files(work) -> list[Path]:
    """The finished runs of ``work`` (every ``SWEEP/cases/KEY.parquet``), sorted by name."""
    work = Path(work)
    return sorted(p for p in work.glob("*/cases/*.parquet") if MEMBER.match(p.relative_to(work).as_posix()))


def export_runs(work, archive) -> int:
    """Write every finished run of ``work`` into the zip ``archive`` (stored, not recompressed: parquet is
    compressed already); returns how many. Written atomically: an interrupted export leaves no partial file."""
    work = Path(work)
    files = run_files(work)
    if not files:
        raise InputError(f"{work}: no finished runs (no */cases/*.parquet) to export", param="work")

    def write(tmp):
        with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_STORED) as z:
            for p in files:
                z.write(p, p.relative_to(work).as_posix())

    atomic_write(Path(archive), write)
    return len(files)


def import_runs(archive, work) -> tuple[int, int]:
    """Write the runs of ``archive`` that ``work`` lacks; returns (written, already there). A run already in
    ``work`` is kept as it is. Every member name is checked before anything is written: an archive with a
    name that is not ``SWEEP/cases/KEY.parquet`` (a path outside the work directory above all) is refused."""
    archive, work = Path(archive), Path(work)
    try:
        z = zipfile.ZipFile(archive)
    except FileNotFoundError:
        raise InputError(f"run archive {archive}: no such file", param="runs_from") from None
    except zipfile.BadZipFile:
        raise InputError(f"run archive {archive}: not a zip file", param="runs_from") from None
    with z:
        names = [n for n in z.namelist() if not n.endswith("/")]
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
