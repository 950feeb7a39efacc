"""Writing files so that nothing half-written is ever left behind, and JSON of numpy data.

One atomic writer for the whole product: write into a temporary file beside the target,
flush it to disk, then ``os.replace`` it over the target (atomic on POSIX), so a process
killed mid-write leaves either the old file or the new one, never a mix.

One output-folder mechanism for every command that writes a run's files (``--out DIR``):
``staged_output(out_dir, flag, owned=...)`` checks the location before any work starts,
takes an exclusive lock (a second run into the same folder is refused at once, naming the
flag), hands the command a staging folder beside ``out_dir`` and, when the command
succeeds, puts the run's files in place as a set: a new or empty ``out_dir`` (or one that
holds only files of an earlier run, ``owned``) is replaced by one ``rename`` of the staging
folder, atomic on POSIX; a killed, failed or refused run leaves the old set untouched. A
folder that also holds the user's own files is updated file by file (each ``os.replace``
atomic; the window between the first and the last rename is microseconds, not the run),
and files of an earlier run that the new run does not write are removed. Staging folders
of killed runs are cleaned up by the next run into the same folder.
``check_output_file(path, flag)`` and ``staged_files({flag: path})`` do the same for
single-file outputs (``--csv``, ``--plot``, ``fit --out``).
"""
from __future__ import annotations

import contextlib
import errno
import fnmatch
import hashlib
import json
import math
import os
import shutil
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from lifepredict.errors import InputError

__all__ = ["atomic_write", "to_jsonable", "dumps_json", "staged_output", "output_lock", "check_output_dir",
           "check_output_file", "check_writable_dir", "staged_files", "owned_files", "staged_run"]


def atomic_write(path: str | Path, write: Callable[[Path], None], durable: bool = True) -> Path:
    """Call ``write(tmp_path)`` then move ``tmp_path`` onto ``path`` atomically.

    ``write`` receives a temporary path in the target's folder (same file system, so the
    final rename is atomic). On any failure the temporary file is removed and the target is
    untouched. ``durable``: flush the file to disk before the rename (fsync); False for a cache
    entry that a reader checks and recomputes when damaged (a crash may then leave it empty or
    short, never half of another entry), where the fsync costs more than the entry (~4 ms each).
    """
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        write(tmp)
        if durable:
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


# ------------------------------------------------------------------ output locations
NAME_MAX = 255      # bytes per path component (Linux, macOS); the staging names stay short


def _why(exc: OSError) -> str:
    return exc.strerror or str(exc)


def _check_names(path: Path, flag: str) -> None:
    for part in path.parts:
        if len(os.fsencode(part)) > NAME_MAX:
            raise InputError(f"{flag} {path}: the name {part[:20]}... is {len(os.fsencode(part))} bytes long "
                             f"(at most {NAME_MAX})")


def check_output_dir(out_dir, flag: str = "--out") -> Path:
    """Refuse an output folder that cannot be one (a file, a too long name, below a file)."""
    out = Path(out_dir)
    _check_names(out.absolute(), flag)
    if out.exists() and not out.is_dir():
        raise InputError(f"{flag} {out} exists and is not a folder")
    for anc in out.absolute().parents:
        if anc.exists():
            if not anc.is_dir():
                raise InputError(f"{flag} {out}: {anc} is a file, not a folder")
            break
    return out


def check_output_file(path, flag: str, suffixes: Iterable[str] | None = None) -> Path:
    """Refuse a file output before any work: parent folder missing or not writable, the path a
    folder, the name too long, or (``suffixes``) an extension the writer does not know."""
    p = Path(path)
    _check_names(p.absolute(), flag)
    if suffixes is not None:
        sfx = p.suffix.lower().lstrip(".")
        allowed = sorted(s.lstrip(".") for s in suffixes)
        if sfx not in allowed:
            raise InputError(f"cannot write {flag} {p}: unknown file type {p.suffix or '(none)'!r}; use one of "
                             f"{', '.join('.' + s for s in allowed)}")
    if p.is_dir():
        raise InputError(f"cannot write {flag} {p}: it is a folder, not a file")
    parent = p.absolute().parent
    for anc in (parent, *parent.parents):
        if anc.exists():
            if not anc.is_dir():
                raise InputError(f"cannot write {flag} {p}: {anc} is a file, not a folder")
            break
    if not parent.is_dir():
        raise InputError(f"cannot write {flag} {p}: the folder {parent} does not exist")
    _probe(parent, f"cannot write {flag} {p}")
    return p


def _probe(folder: Path, what: str) -> None:
    """Create and remove a file in ``folder``: the one reliable test of writability (permission
    bits do not tell for root, read-only mounts or /proc)."""
    probe = folder / f".lp-probe-{os.getpid()}"
    try:
        fd = os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise InputError(f"{what}: {_why(exc)}") from None


def check_writable_dir(path, flag: str) -> Path:
    """``check_output_dir`` and a probe write in the folder (or its nearest existing ancestor),
    for a folder a run writes into in place (a cache): refused before any work, nothing created."""
    out = check_output_dir(path, flag)
    anc = next(a for a in (out.absolute(), *out.absolute().parents) if a.exists())
    _probe(anc, f"{flag} {out}: cannot write in {anc}")
    return out


@contextlib.contextmanager
def staged_files(targets: dict):
    """{flag: path} (None values skipped) -> yields {flag: temporary path}; on success every
    temporary file replaces its target (each atomically), on failure none is written."""
    chosen = {f: check_output_file(p, f) for f, p in targets.items() if p is not None}
    tmps = {f: p.with_name(f".{p.stem[:40]}.tmp{os.getpid()}{p.suffix}") for f, p in chosen.items()}
    try:
        yield tmps
        for f, tmp in tmps.items():
            if not tmp.exists():
                raise RuntimeError(f"{f}: the writer did not write {tmp}")
        for f, tmp in tmps.items():
            os.replace(tmp, chosen[f])
    finally:
        for tmp in tmps.values():
            with contextlib.suppress(OSError):
                tmp.unlink()


def _tag(out: Path) -> str:
    return hashlib.sha1(os.fsencode(out.name)).hexdigest()[:12]


class _Lock:
    """Exclusive advisory lock on ``.lp-lock-<hash>`` beside the folder (flock: released by the
    kernel when the holder dies, even by SIGKILL); the file is removed on release."""

    def __init__(self, out: Path, flag: str):
        import fcntl

        self.path = out.parent / f".lp-lock-{_tag(out)}"
        while True:
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            except OSError as exc:
                raise InputError(f"{flag} {out}: cannot write in {out.parent}: {_why(exc)}") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                os.close(fd)
                if exc.errno in (errno.EAGAIN, errno.EACCES):
                    raise InputError(f"{flag} {out} is being written by another lifepredict run; wait for it to "
                                     "finish or choose another folder") from None
                raise InputError(f"{flag} {out}: cannot lock: {_why(exc)}") from None
            # the holder before us may have removed the file after we opened it: lock the live one
            try:
                same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
            except FileNotFoundError:
                same = False
            if same:
                self.fd = fd
                os.ftruncate(fd, 0)
                os.write(fd, str(os.getpid()).encode())
                return
            os.close(fd)

    def release(self) -> None:
        with contextlib.suppress(OSError):
            os.unlink(self.path)       # while still holding it: a waiter re-checks the inode
        os.close(self.fd)


@contextlib.contextmanager
def output_lock(out_dir, flag: str = "--out"):
    """Check ``out_dir`` and hold the folder's exclusive lock for the block (parents created,
    removed again if the block fails and they are empty)."""
    out = check_output_dir(out_dir, flag)
    existed = out.exists()
    created = _make_parents(out.absolute().parent, flag)
    try:
        lock = _Lock(out, flag)
    except BaseException:
        _remove_empty(created)
        raise
    try:
        yield out
    except BaseException:
        if not existed:
            _remove_empty_tree(out)     # a failed first run leaves no empty folders behind
        lock.release()
        _remove_empty(created)
        raise
    lock.release()


def _make_parents(parent: Path, flag: str) -> list[Path]:
    missing = []
    p = parent
    while not p.exists():
        missing.append(p)
        p = p.parent
    for d in reversed(missing):
        try:
            d.mkdir()
        except FileExistsError:
            pass
        except OSError as exc:
            _remove_empty(missing[missing.index(d) + 1:])
            raise InputError(f"{flag}: cannot create the folder {d}: {_why(exc)}") from None
    return missing


def _remove_empty(dirs) -> None:
    for d in dirs:          # deepest first
        with contextlib.suppress(OSError):
            d.rmdir()


def _remove_empty_tree(root: Path) -> None:
    """Remove ``root`` and its sub-folders bottom-up as long as they hold no file."""
    if not root.is_dir() or root.is_symlink():
        return
    for dirpath, _dirs, _files in sorted(os.walk(root), key=lambda t: -len(t[0])):
        with contextlib.suppress(OSError):
            os.rmdir(dirpath)


def _owned(name: str, owned) -> bool:
    return any(fnmatch.fnmatchcase(name, pat) for pat in owned)


def _restore_or_clean(out: Path) -> None:
    """Under the lock: finish what a killed run left (a swapped-out old set, staging folders)."""
    tag = _tag(out)
    olds = sorted(out.parent.glob(f".lp-old-{tag}-*"))
    if olds and not out.exists():
        os.rename(olds.pop(), out)    # killed between the two renames of a swap: the old set back
    for p in olds + sorted(out.parent.glob(f".lp-stage-{tag}-*")):
        shutil.rmtree(p, ignore_errors=True)


@contextlib.contextmanager
def staged_output(out_dir, flag: str = "--out", owned: Iterable[str] = ("*",), keep: Iterable[str] = ()):
    """Yield a staging folder; when the block succeeds its files become ``out_dir``'s run set.

    ``owned``: glob patterns of the files this command writes (an earlier run's files, replaced
    or removed as a set); ``keep``: names in ``out_dir`` that survive the swap (a checkpoint the
    run wrote in place). Entries of ``out_dir`` matching neither are the user's: kept.
    """
    owned, keep = tuple(owned), tuple(keep)
    with output_lock(out_dir, flag) as out:
        _restore_or_clean(out)
        stage = out.parent / f".lp-stage-{_tag(out)}-{os.getpid()}"
        try:
            stage.mkdir()
        except OSError as exc:
            raise InputError(f"{flag} {out}: cannot write in {out.parent}: {_why(exc)}") from None
        try:
            yield stage
            _commit(stage, out, owned, keep)
        finally:
            shutil.rmtree(stage, ignore_errors=True)


def _commit(stage: Path, out: Path, owned, keep) -> None:
    new = {p.name for p in stage.iterdir()}
    if not out.exists():
        os.rename(stage, out)
        return
    present = {p.name for p in out.iterdir()}
    kept = {n for n in present if n in keep and n not in new}
    foreign = {n for n in present - kept if not _owned(n, owned)}
    if not foreign:
        for n in kept:
            os.rename(out / n, stage / n)
        old = out.parent / f".lp-old-{_tag(out)}-{os.getpid()}"
        os.rename(out, old)
        os.rename(stage, out)          # the new set in place in one rename
        shutil.rmtree(old, ignore_errors=True)
        return
    # the folder holds the user's files too: replace ours one by one, drop our stale ones
    for n in sorted(new):
        target = out / n
        if target.is_dir() and not target.is_symlink():
            trash = out.parent / f".lp-old-{_tag(out)}-{os.getpid()}"
            os.rename(target, trash)
            os.rename(stage / n, target)
            shutil.rmtree(trash, ignore_errors=True)
        else:
            os.replace(stage / n, target)
    for n in present - new - foreign - kept:
        target = out / n
        if target.is_dir() and not target.is_symlink():
            shutil.rmtree(target, ignore_errors=True)
        else:
            with contextlib.suppress(OSError):
                target.unlink()


def owned_files(out_dir, names: Iterable[str], manifest: str) -> tuple:
    """``names`` (the files a command writes) and the plain file names the previous run's
    ``manifest`` JSON in ``out_dir`` lists under "files" (an earlier version may have written others)."""
    found = set(names)
    try:
        files = json.loads((Path(out_dir) / manifest).read_text(encoding="utf-8")).get("files") or []
        found |= {f for f in files if isinstance(f, str) and f and "/" not in f and "\\" not in f
                  and f not in (".", "..")}
    except (OSError, ValueError, AttributeError):
        pass
    return tuple(sorted(found))


@contextlib.contextmanager
def staged_run(out_dir, names: Iterable[str], manifest: str, flag: str = "--out", keep: Iterable[str] = ()):
    """``staged_output`` for a command that writes the run set ``names`` (its ``manifest`` lists
    the files of an earlier run): refused before any work when ``out_dir`` cannot take it (a
    file, below a file, not writable, locked by another run, one of ``names`` a folder)."""
    names = tuple(names)
    with staged_output(out_dir, flag, owned=owned_files(out_dir, names, manifest), keep=keep) as stage:
        for name in names:
            if (Path(out_dir) / name).is_dir():
                raise InputError(f"{flag} {out_dir}: {name} is a folder; the run writes a file there")
        yield stage


# ------------------------------------------------------------------ input files
#: Bytes read per chunk when a reader scans a file before parsing it (rows, NUL bytes, line
#: lengths): 1 MiB keeps the scan's memory flat and a 256 MiB file costs ~0.2 s.
SCAN_CHUNK_BYTES = 2**20


def check_input_file(path, what: str, max_bytes: int) -> tuple[Path, int]:
    """The one guard every reader of a user's file calls BEFORE reading or parsing it.

    Refuses (one ``InputError`` naming ``what`` and the file): a missing path, a folder, anything
    that is not a regular file (a FIFO would block forever, ``/dev/zero`` never ends, a socket
    cannot be read) and a file larger than ``max_bytes`` (each reader states and argues its own
    limit next to its parser: the size decides what parsing it may cost). Returns (path, size).
    """
    import stat

    p = Path(path)
    try:
        st = p.stat()
    except FileNotFoundError:
        raise InputError(f"{what} {p} does not exist") from None
    except OSError as exc:
        raise InputError(f"cannot read {what} {p}: {_why(exc)}") from None
    if stat.S_ISDIR(st.st_mode):
        raise InputError(f"{what} {p} is a directory, not a file")
    if not stat.S_ISREG(st.st_mode):
        raise InputError(f"{what} {p} is not a regular file (a device, pipe or socket cannot be read as one)")
    if st.st_size > max_bytes:
        raise InputError(f"{what} {p} is {_size_text(st.st_size)}, above the limit of {_size_text(max_bytes)} "
                         "for such a file")
    return p, int(st.st_size)


def read_input_bytes(path, what: str, max_bytes: int) -> bytes:
    """The bytes of a user's file after :func:`check_input_file`, never more than ``max_bytes``
    (a file that grows while it is read, or a /proc file that reports size 0, is cut at the
    limit and refused rather than read on)."""
    p, _size = check_input_file(path, what, max_bytes)
    try:
        with open(p, "rb") as fh:
            data = fh.read(max_bytes + 1)
    except OSError as exc:
        raise InputError(f"cannot read {what} {p}: {_why(exc)}") from None
    if len(data) > max_bytes:
        raise InputError(f"{what} {p} is larger than the limit of {_size_text(max_bytes)} for such a file")
    return data


def _size_text(n: int) -> str:
    if n >= 2**20:
        return f"{n / 2**20:.4g} MiB"
    if n >= 2**10:
        return f"{n / 2**10:.4g} KiB"
    return f"{n} bytes"
