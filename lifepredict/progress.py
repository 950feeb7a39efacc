"""Progress bars, logging and BLAS threads: the run-time plumbing every layer may use.

Base layer (like ``errors`` and ``files``): imports only the standard library at module
level, so importing it costs nothing on the ``--help`` path; tqdm and threadpoolctl are
imported inside the functions that need them.

API
---
``progress_bar(total, desc, enabled=None, unit="it", **tqdm_kwargs)``
    A ``tqdm`` bar on **stderr** (stdout stays clean for ``--json``). ``total`` may be a
    float (e.g. a sliding distance in mm); advance it with ``bar.update(delta)``, show
    extra state with ``bar.set_postfix_str("solves 12")``, and close it (or use it as a
    context manager)::

        from lifepredict.progress import progress_bar
        with progress_bar(distance_mm, "fe wear", unit="mm") as bar:
            while s < distance_mm:
                ...
                bar.update(ds)                      # same units as total
                bar.set_postfix_str(f"solves {n}", refresh=False)

    ``enabled=None`` (the default, and what library code should pass) follows the
    process-wide switch ``set_progress_enabled``; the CLI turns it off for ``--json`` and
    ``--no-progress``. ``enabled=False`` forces it off (a no-op bar with the same methods),
    ``True`` forces it on.

``set_progress_enabled(flag)`` / ``progress_enabled()``
    The process-wide switch (default on). Set once by ``lifepredict.cli.main``.

``get_logger(name)``
    ``logging.getLogger`` under the ``lifepredict`` hierarchy: ``get_logger(__name__)`` in
    ``fem/wear.py`` gives ``lifepredict.fem.wear``. Library code logs through it instead of
    ``print`` (messages reach stderr once ``configure_logging`` ran; a library user who never
    configures logging sees only warnings, Python's default).

``configure_logging(quiet=False)``
    One stderr handler on the ``lifepredict`` logger, plain ``message`` format, level INFO
    (WARNING when ``quiet``). Idempotent (calling it again only changes the level).
    ``logging_configured()`` says whether it ran (the CLI's ``progress`` lines use the logger
    then, and print to stderr otherwise).

``captured_warnings()``
    THE warning capture of a run (``report``'s and ``design``'s run functions): a context
    manager yielding a list that receives, after the block, every warning raised inside it
    (numpy's floating-point RuntimeWarnings included) as one line each, first occurrence only
    (``warning_note``); the run writes them into its page and JSON instead of the terminal.
    ``call_capturing_warnings(fn, *args)`` runs ``fn`` in a worker process the same way and
    returns (result, records); ``reissue_warnings(records)`` raises them again in the parent,
    inside its capture (a joblib worker's stderr is the terminal's).

``blas_threads(n=None, whole_process=False)``
    The one BLAS limit: a context manager limiting the BLAS pools already loaded to ``n``
    threads while inside (threadpoolctl; every layer's limit is this one).
    ``n=None`` reads ``LIFEPREDICT_BLAS_THREADS`` (default 1); ``n=0`` means no limit
    (the libraries' own default: one thread per core). Why one thread: on a 2-core box
    numpy's and scipy's OpenBLAS each start a pool and fight over the cores; our sparse
    and small dense work does not gain from BLAS threads (issue 10: the 3D wear run takes
    0.62x the time with one thread). Libraries already loaded are limited through
    threadpoolctl and restored after the block. With ``whole_process`` (the CLI, once for the
    whole command) also the ones loaded later inside the block (our imports are lazy, so
    scipy's OpenBLAS usually is): the ``OPENBLAS_NUM_THREADS`` / ``OMP_NUM_THREADS`` /
    ``MKL_NUM_THREADS`` variables are set for the duration of the block, which those libraries
    read when they load (such a pool keeps the limit after the block, so a library call never
    sets them). ``resolve_blas_threads(n)`` returns the
    number that would be applied (``None`` = no limit) and raises ``InputError`` on a bad
    value.
"""
from __future__ import annotations

import contextlib
import logging
import os
import sys

__all__ = ["progress_bar", "set_progress_enabled", "progress_enabled", "get_logger",
           "configure_logging", "logging_configured", "blas_threads", "resolve_blas_threads", "BLAS_THREADS_ENV",
           "BLAS_LOAD_TIME_VARS",
           "captured_warnings", "warning_note", "call_capturing_warnings", "reissue_warnings"]

#: Environment variable with the default number of BLAS threads (0 = no limit).
BLAS_THREADS_ENV = "LIFEPREDICT_BLAS_THREADS"
#: Thread-count variables read by OpenBLAS, OpenMP runtimes and MKL when they load.
BLAS_LOAD_TIME_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")

_ROOT = "lifepredict"
_progress_on = True


# --------------------------------------------------------------------------- progress
def set_progress_enabled(flag: bool) -> None:
    """Process-wide default for ``progress_bar(enabled=None)``."""
    global _progress_on
    _progress_on = bool(flag)


def progress_enabled() -> bool:
    return _progress_on


def progress_bar(total, desc: str = "", enabled: bool | None = None, unit: str = "it", **tqdm_kwargs):
    """A tqdm bar on stderr (see the module docstring); disabled -> a silent bar."""
    from tqdm import tqdm

    on = _progress_on if enabled is None else bool(enabled)
    opts = dict(total=total, desc=desc, unit=unit, file=sys.stderr, disable=not on,
                dynamic_ncols=True, leave=True)
    if isinstance(total, float):
        # a float total (mm, revolutions): show 3 significant digits, not tqdm's integer counts
        opts["bar_format"] = "{desc}: {percentage:5.1f}%|{bar}| {n:.4g}/{total:.4g} " + unit + \
                             " [{elapsed}<{remaining}{postfix}]"
    opts.update(tqdm_kwargs)
    return tqdm(**opts)


# --------------------------------------------------------------------------- warnings
def warning_note(message, category, filename: str = "", lineno: int = 0) -> str:
    """One line for a warning: ``RuntimeWarning in numpy/_core/fromnumeric.py:86: overflow ...``
    (the file's last two path parts; the message's first line)."""
    text = str(message).splitlines()[0].strip() if str(message).strip() else ""
    name = getattr(category, "__name__", str(category))
    where = "/".join(str(filename).replace("\\", "/").split("/")[-2:]) if filename else ""
    return f"{name}" + (f" in {where}:{lineno}" if where else "") + (f": {text}" if text else "")


@contextlib.contextmanager
def _warnings_as_notes(note):
    """Every warning inside the block as the one line ``note(message, category, filename, lineno)``
    (each once), appended to the yielded list when the block ends (also when it raises)."""
    import warnings

    notes: list[str] = []
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        try:
            yield notes
        finally:
            for w in rec:
                line = note(w.message, w.category, w.filename, w.lineno)
                if line not in notes:
                    notes.append(line)


def captured_warnings():
    """Every warning inside the block as a one-line note (``warning_note``, each once), appended to
    the yielded list when the block ends (also when it raises)."""
    return _warnings_as_notes(warning_note)


def run_note(message, category, filename: str = "", lineno: int = 0) -> str:
    """A warning as a run's note (page and JSON): lifepredict's own warning (a ``UserWarning`` raised in
    the package, e.g. ``--jobs`` capped at the cores) by its message's first line, any other as
    ``library warning: <warning_note>``."""
    path = str(filename).replace("\\", "/")
    if issubclass(category, UserWarning) and "/lifepredict/" in path and str(message).strip():
        return str(message).splitlines()[0].strip()
    return f"library warning: {warning_note(message, category, filename, lineno)}"


def captured_run_notes():
    """Every warning inside the block as a run's note (``run_note``, each once), appended to the yielded
    list when the block ends: for the checks before a run (``design``'s plan), whose warnings are the
    page's and JSON's notes too, not only a line on the terminal."""
    return _warnings_as_notes(run_note)


def call_capturing_warnings(fn, *args):
    """(fn(*args), [(message, category, filename, lineno), ...]) for a worker process: its warnings
    are returned to the parent (``reissue_warnings``) instead of printed on its stderr."""
    import warnings

    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        out = fn(*args)
    return out, [(str(w.message), w.category, str(w.filename), int(w.lineno)) for w in rec]


def reissue_warnings(records) -> None:
    """Raise a worker's warnings (``call_capturing_warnings``) again here, where they are captured."""
    import warnings

    for message, category, filename, lineno in records:
        warnings.warn_explicit(message, category, filename, lineno)


# --------------------------------------------------------------------------- logging
def get_logger(name: str = "") -> logging.Logger:
    """Logger under ``lifepredict``: 'fem.wear' -> 'lifepredict.fem.wear'."""
    if not name or name == _ROOT:
        return logging.getLogger(_ROOT)
    if name.startswith(_ROOT + "."):
        return logging.getLogger(name)
    return logging.getLogger(f"{_ROOT}.{name}")


class _StderrHandler(logging.StreamHandler):
    """Writes to the *current* sys.stderr (pytest's capsys and redirections swap it)."""

    def __init__(self):
        super().__init__(sys.stderr)

    @property
    def stream(self):
        return sys.stderr

    @stream.setter
    def stream(self, value):  # StreamHandler.__init__ assigns it; always follow sys.stderr
        pass


def logging_configured() -> bool:
    """True once ``configure_logging`` put its stderr handler on the ``lifepredict`` logger."""
    return any(isinstance(h, _StderrHandler) for h in logging.getLogger(_ROOT).handlers)


def configure_logging(quiet: bool = False) -> logging.Logger:
    """stderr handler on the ``lifepredict`` logger; INFO, or WARNING when ``quiet``."""
    log = logging.getLogger(_ROOT)
    if not any(isinstance(h, _StderrHandler) for h in log.handlers):
        handler = _StderrHandler()
        handler.setFormatter(logging.Formatter("%(message)s"))
        log.addHandler(handler)
    log.setLevel(logging.WARNING if quiet else logging.INFO)
    log.propagate = False  # one copy of each line even if the caller configured the root logger
    return log


# --------------------------------------------------------------------------- BLAS threads
def resolve_blas_threads(n=None) -> int | None:
    """The BLAS thread limit to apply: ``n``, else $LIFEPREDICT_BLAS_THREADS, else 1; 0 -> None."""
    source = "threads"
    if n is None:
        raw = os.environ.get(BLAS_THREADS_ENV, "").strip()
        if not raw:
            return 1
        source = BLAS_THREADS_ENV
        try:
            n = int(raw)
        except ValueError:
            n = raw
    if isinstance(n, bool) or not isinstance(n, int) or n < 0:
        from lifepredict.errors import InputError

        raise InputError(f"{source} must be an integer >= 0 (0 = no limit), got {n!r}")
    return None if n == 0 else n


_CONTROLLER: list = []      # [(len(sys.modules) when made, ThreadpoolController)]


def _loaded_pools():
    """A threadpoolctl controller of the pools loaded now: made once per process (finding the
    libraries costs ~1 ms, a limit on a known controller ~0.02 ms) and made again when modules were
    imported since (a new extension module may have brought its own BLAS: scipy's OpenBLAS)."""
    n_modules = len(sys.modules)
    if not _CONTROLLER or _CONTROLLER[0][0] != n_modules:
        from threadpoolctl import ThreadpoolController  # a scikit-learn dependency

        _CONTROLLER[:] = [(len(sys.modules), ThreadpoolController())]
    return _CONTROLLER[0][1]


@contextlib.contextmanager
def blas_threads(n=None, *, whole_process: bool = False):
    """THE BLAS limit (see the module docstring): the BLAS pools loaded now limited to ``n``
    threads inside the block (``n=None``: $LIFEPREDICT_BLAS_THREADS, default 1; 0: no limit),
    through threadpoolctl, and restored after. A library call uses it as it is: a pool that first
    loads inside the block is not touched (its thread variables would pin it for the rest of the
    caller's process). ``whole_process``: the caller owns the process (the CLI, for a whole
    command): the load-time variables (OPENBLAS_NUM_THREADS, OMP_NUM_THREADS, MKL_NUM_THREADS)
    are set for the block too, so pools loading inside it start at the limit and keep it.

    Yields the applied limit (``None`` when unlimited).
    """
    limit = resolve_blas_threads(n)
    if limit is None:
        yield None
        return
    saved = {k: os.environ.get(k) for k in BLAS_LOAD_TIME_VARS} if whole_process else {}
    for k in saved:  # for pools that load inside the block
        os.environ[k] = str(limit)
    try:
        with _loaded_pools().limit(limits=limit, user_api="blas"):  # for pools already loaded
            yield limit
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
