"""Helpers shared by CLI sub-commands: one-line argument errors, material options, output."""
from __future__ import annotations

import argparse
import sys

from fem.memory import DEFAULT_MAX_MEMORY_GB  # only lifepredict.errors: cheap for --help
from lifepredict.errors import InputError
from lifepredict.files import dumps_json, to_jsonable  # noqa: F401 (re-exported for commands)


class LineErrorParser(argparse.ArgumentParser):
    """argparse with a single-line error message on stderr and exit code 2 (no usage dump), and
    negative numbers as flag values (``--kd -8e-9``, ``--load -inf``, ``--sarkar -1,0.1,1``).

    argparse takes a token that starts with '-' for an option unless it looks like ``-1`` or
    ``-.5``: ``-8e-9``, ``-inf`` and ``-1:2`` answered "expected one argument" instead of the
    value's own check ("kd must be > 0"). ``parse_known_args`` (which argparse also calls for
    each sub-command's parser) first joins ``--flag VALUE`` into ``--flag=VALUE`` when the flag
    takes one value and VALUE is a number or starts with '-' and a digit or '.': no option of
    the command line looks like that, so nothing else changes meaning.
    """

    def error(self, message):  # noqa: D401 - argparse API
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")

    def parse_known_args(self, args=None, namespace=None):
        if args is None:
            args = sys.argv[1:]
        return super().parse_known_args(self._join_negative_values(list(args)), namespace)

    def _value_flags(self) -> dict:
        """{option string: takes exactly one value} of this parser's own options."""
        return {opt: a.nargs in (None, "?", 1) for a in self._actions for opt in a.option_strings}

    def _join_negative_values(self, args: list) -> list:
        flags = self._value_flags()
        longs = [f for f in flags if f.startswith("--")]
        out, i = [], 0
        while i < len(args):
            tok = args[i]
            if tok == "--":              # everything after is positional: argparse's rule
                out.extend(args[i:])
                break
            opt = tok if tok in flags else _unique_prefix(tok, longs) if self.allow_abbrev else None
            if (opt is not None and flags.get(opt) and "=" not in tok and i + 1 < len(args)
                    and _negative_value(args[i + 1]) and args[i + 1] not in flags):
                out.append(f"{tok}={args[i + 1]}")
                i += 2
                continue
            out.append(tok)
            i += 1
        return out


def _negative_value(token) -> bool:
    """``-8e-9``, ``-inf``, ``-nan``, ``-1,2``, ``-1e-9:1e-9``: a negative number (or a list or
    range starting with one), never an option name."""
    if not isinstance(token, str) or not token.startswith("-") or token.startswith("--"):
        return False
    try:
        float(token)
        return True
    except ValueError:
        return len(token) > 1 and (token[1].isdigit() or token[1] == ".")


def _unique_prefix(token, longs):
    if not isinstance(token, str) or not token.startswith("--") or "=" in token:
        return None
    hits = [f for f in longs if f.startswith(token)]
    return hits[0] if len(hits) == 1 else None


def add_json_flag(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true",
                        help="machine-readable JSON on stdout (nothing else is printed on stdout)")


def add_material_args(parser: argparse.ArgumentParser, role: str) -> None:
    """--ROLE-material NAME | --ROLE-E MPA --ROLE-nu X  (role: 'pin' or 'disc')."""
    parser.add_argument(f"--{role}-material", dest=f"{role}_material", metavar="NAME",
                        help=f"{role} material from the built-in library (see 'lifepredict giwm --help')")
    parser.add_argument(f"--{role}-E", dest=f"{role}_e", type=float, metavar="MPA",
                        help=f"{role} Young's modulus [MPa] (with --{role}-nu, instead of a name)")
    parser.add_argument(f"--{role}-nu", dest=f"{role}_nu", type=float, metavar="X",
                        help=f"{role} Poisson's ratio (with --{role}-E)")


def material_from_args(args, role: str):
    from lifepredict.physics.materials import resolve_material
    from lifepredict.schema import MATERIAL_TABLE, check_value

    e, nu = getattr(args, f"{role}_e"), getattr(args, f"{role}_nu")
    if e is not None:
        e = check_value(f"--{role}-E", e, MATERIAL_TABLE["e_mpa"])
    if nu is not None:
        nu = check_value(f"--{role}-nu", nu, MATERIAL_TABLE["nu"])
    try:
        return resolve_material(getattr(args, f"{role}_material"), e, nu, role=role)
    except InputError as exc:  # every refusal of resolve_material is about these flags: name them
        raise InputError(f"{exc} (--{role}-material NAME, or --{role}-E MPA with --{role}-nu X)") from None


def check_flags(args, spec: dict) -> None:
    """Check (and store back) every given flag against its ``lifepredict.schema.Key``.

    ``spec``: {"--flag": Key}; the flag's argparse dest is derived (``--pin-E`` -> pin_e).
    Flags not given (None) are skipped: required-ness is argparse's or the command's job.
    """
    from lifepredict.schema import check_value

    for flag, key in spec.items():
        dest = flag.lstrip("-").replace("-", "_").lower()
        value = getattr(args, dest, None)
        if value is not None:
            setattr(args, dest, check_value(flag, value, key))


#: THE table: library parameter (``InputError.param``) -> the flag that sets it. A tuple lists the
#: flags of different commands (the first one the running command has is shown); a command shows a
#: flag only if it has it (a gear report's ``load_n`` is no ``--load``). A message shows the flag at
#: its slot (``InputError.shown_as``); one without a slot (a lower layer's older wording) is shown
#: as written after its flag: ``--jobs: jobs must be ...``.
PARAM_FLAGS = {
    # case inputs (lifepredict.schema.CASE_RANGES keys)
    "load_n": "--load", "radius_mm": "--radius", "kd": "--kd", "distance_mm": "--distance",
    "velocity_mm_s": "--velocity", "friction": "--friction", "track_radius_mm": "--track-radius",
    "revolutions": "--revolutions", "threshold": "--threshold", "area_mm2": ("--flat-pin-area", "--pin-area"),
    "mesh_size": ("--mesh-size", "--fe-mesh-size"), "cycles": "--cycles", "step_mm": "--step",
    # fit, reports, design
    "sarkar": "--sarkar", "ci": "--ci", "fmt": "--format", "trim_run_in": "--trim-run-in",
    "force": "--force", "allow_extrapolation": "--allow-extrapolation", "window": "--window",
    "kd_ci95": "--kd-ci", "kd_ci": "--kd-ci", "out_dir": "--out", "jobs": "--jobs", "verify_k": "--verify",
    "positions": "--positions", "velocity_tolerance": "--velocity-tolerance",
    "target_hours": "--target-hours", "target_cycles": "--target-cycles", "gear_model": "--gear-model",
    # fe contact's gear pair
    "stage": "--stage", "position_mm": ("--position-mm", "--roll-angle"),
}


def flag_for(param, args=None, *, given: bool = True) -> str | None:
    """The flag of library parameter ``param`` (PARAM_FLAGS) that the command of ``args`` has, or
    None. ``given``: only a flag the user set (not None): a value at fault is the flag's only if
    it came from the flag (``fit``'s load may come from the file). Any command's flag without ``args``."""
    flags = PARAM_FLAGS.get(param, ()) if param is not None else ()
    for flag in (flags,) if isinstance(flags, str) else flags:
        dest = flag.lstrip("-").replace("-", "_").lower()
        if args is None or (hasattr(args, dest) and (not given or getattr(args, dest) is not None)):
            return flag
    return None


def flag_message(exc: InputError, args=None) -> str:
    """The message of a library ``InputError`` with its parameter shown as the command's flag
    (``flag_for``; a suggested value, ``exc.value``, or a suggested parameter, ``exc.suggest``,
    needs the flag to exist, a value at fault the flag to be given): at the message's slot, or in front of a message without one."""
    given = getattr(exc, "value", None) is None and not getattr(exc, "suggest", False)
    flag = flag_for(getattr(exc, "param", None), args, given=given)
    if flag is None:
        return str(exc)
    if exc.has_slot:
        return exc.shown_as(flag)
    return f"{flag}: {exc}"


def guarded(handler):
    """Wrap a command handler: a library error's parameter becomes the command's flag
    (``flag_message``), warnings become one line each on stderr (never a numpy dump), an
    unexpected file-system error or running out of memory becomes an ``InputError`` (one line,
    exit 2) naming the file.

    Warnings are held until the handler returns: a run that ends in an ``InputError`` prints
    that one line only (the underflow warnings of a refused 1e-300 input are not the user's
    news), a run that succeeds or fails otherwise prints them, each once."""
    import functools

    @functools.wraps(handler)
    def run(args):
        import warnings

        import numpy as np

        seen: dict = {}

        def one_line(message, category, filename, lineno, file=None, line=None):
            text = str(message).splitlines()[0] if str(message) else category.__name__
            seen.setdefault(text, None)

        def flush():
            for text in seen:
                print(f"lifepredict {args.command}: warning: {text}", file=sys.stderr, flush=True)
            seen.clear()

        # overflow, division by zero and invalid operations are news; gradual underflow to zero (the GP
        # kernel's exp of a far point) is not: numpy's own default, kept
        with warnings.catch_warnings(), np.errstate(all="warn", under="ignore"):
            warnings.simplefilter("default")
            warnings.showwarning = one_line
            refused = False
            try:
                return handler(args)
            except InputError as exc:
                refused = True
                if getattr(exc, "param", None) is None:
                    raise
                raise InputError(flag_message(exc, args)) from None
            except MemoryError:
                refused = True
                raise InputError("ran out of memory: the problem is too large for this machine (reduce the mesh "
                                 "refinement or the number of output points)") from None
            except (IsADirectoryError, NotADirectoryError, PermissionError, FileExistsError) as exc:
                refused = True
                raise InputError(f"{exc.filename}: {exc.strerror}") from None
            except OSError as exc:
                if exc.filename is None or isinstance(exc, (BrokenPipeError, InterruptedError)):
                    raise
                refused = True
                raise InputError(f"{exc.filename}: {exc.strerror or exc}") from None
            finally:
                if not refused:
                    flush()

    return run


def held_logs(name: str = "lifepredict.fem"):
    """Context manager: records logged under ``name`` inside the block are held (not printed)
    and yielded as a list; ``replay(held)`` prints them afterwards. A command holds the lines
    of a build until it succeeded, so that an input error is the only line on stderr."""
    import contextlib
    import logging

    @contextlib.contextmanager
    def hold():
        lg = logging.getLogger(name)
        held: list = []

        class _Hold(logging.Handler):
            def emit(self, record):
                held.append(record)

        handler, propagate = _Hold(), lg.propagate
        lg.addHandler(handler)
        lg.propagate = False
        try:
            yield held
        finally:
            lg.removeHandler(handler)
            lg.propagate = propagate

    return hold()


def replay(held) -> None:
    import logging

    for record in held:
        logging.getLogger(record.name).handle(record)


#: Files a gear life report writes (lifepredict.report.page): `report` and `demo` replace them as a set.
REPORT_FILES = ("report.html", "report.json", "path_of_contact.csv", "wear_vs_cycles.csv", "wear_profiles.csv",
                "operating_points.csv", "life.csv")


def add_max_memory_flag(p) -> None:
    """--max-memory GB: the limit of ``fem.memory.check_resources`` (default ``DEFAULT_MAX_MEMORY_GB``)."""
    p.add_argument("--max-memory", dest="max_memory", type=float, default=DEFAULT_MAX_MEMORY_GB, metavar="GB",
                   help="refuse a run whose estimated memory exceeds this (default %(default)g GB)")


def emit(args, payload: dict, text: str | None = None) -> None:
    """Print JSON (with --json) or the human text to stdout."""
    if getattr(args, "json", False):
        out = sys.stdout
        buf = getattr(out, "buffer", None)
        if buf is not None and (getattr(out, "encoding", "") or "").lower().replace("-", "") == "utf8":
            # orjson's UTF-8 bytes straight to the binary stream: decoding 47 MB to str for the
            # text layer to encode it again cost 0.05 s of a 500 m GIWM run
            data = _fast_json_bytes(payload)
            out.flush()
            buf.write(data)
            buf.write(b"\n")
        else:  # another encoding: the standard encoder's ASCII-only text (orjson writes raw UTF-8)
            out.write(dumps_json(payload))
            out.write("\n")
    else:
        print(text if text is not None else dumps_json(payload, indent=2))


def _fast_json_bytes(payload) -> bytes:
    """Compact strict JSON of ``payload`` as UTF-8 bytes, numerically identical to ``dumps_json``.

    orjson writes float64/integer arrays straight from their buffers (0.12 s for the 2.5 M
    floats of a 500 m GIWM run, against 1.4 s for ``json.dumps`` of the ``tolist()`` data);
    the text may differ (``1e-6`` for ``1e-06``), the parsed numbers do not: both print the
    shortest repr that round-trips. Anything orjson would print differently (float32/16
    arrays and scalars, 0-d or non-contiguous arrays, non-str keys) is first converted as
    ``to_jsonable`` does; anything it refuses goes through ``dumps_json``.
    """
    try:
        import orjson
    except ImportError:  # pragma: no cover - orjson is a dependency; stay correct without it
        return dumps_json(payload).encode()
    try:
        return orjson.dumps(_orjson_ready(payload), option=orjson.OPT_SERIALIZE_NUMPY)
    except (TypeError, orjson.JSONEncodeError):
        return dumps_json(payload).encode()


def _orjson_ready(obj):
    import numpy as np

    if isinstance(obj, dict):
        return {str(k): _orjson_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_orjson_ready(v) for v in obj]
    if isinstance(obj, np.ndarray):
        exact = obj.dtype.kind in "biu" or (obj.dtype.kind == "f" and obj.itemsize == 8)
        if obj.ndim and exact:
            return np.ascontiguousarray(obj)
        return to_jsonable(obj)
    if isinstance(obj, (np.generic, float)):
        return to_jsonable(obj)
    return obj


def progress(message: str) -> None:
    """Progress lines go to stderr so --json stdout stays clean; off with the progress bars
    (``--no-progress``, ``--json``: the one switch, ``lifepredict.progress.progress_enabled``).
    Lines that are not progress (a file written, a warning) go through ``log_line``."""
    from lifepredict.progress import progress_enabled

    if progress_enabled():
        log_line(message)


def summary_warnings(warnings, page: str) -> list[str]:
    """The console's warning lines of a run with a page: its own warnings, and the library warnings
    it noted (``library warning: ...``) counted in one line pointing at the page and JSON (they are
    notes there, never terminal text)."""
    own = [f"warning: {w}" for w in warnings if not str(w).startswith("library warning: ")]
    n = len(warnings) - len(own)
    return own + ([f"note: {n} library warning{'s' if n > 1 else ''} recorded in {page} and its JSON"] if n else [])


def log_line(message: str) -> None:
    """A log line on stderr: through the ``lifepredict.cli`` logger once ``lifepredict.cli.main``
    configured logging (so ``--quiet`` silences it), else straight to stderr."""
    from lifepredict.progress import get_logger, logging_configured

    if logging_configured():
        get_logger("cli").info(message)
    else:
        print(message, file=sys.stderr, flush=True)


def add_common_case_args(p) -> None:
    """--load --radius --pin-* --disc-* --kd --distance (shared with ``decide``)."""
    p.add_argument("--load", type=float, required=True, metavar="N", help="normal load FN [N]")
    p.add_argument("--radius", type=float, required=True, metavar="MM", help="pin tip radius RP [mm]")
    add_material_args(p, "pin")
    add_material_args(p, "disc")
    p.add_argument("--kd", type=float, required=True, metavar="MM2_PER_N",
                   help="Archard wear coefficient kD [mm^3/(N mm)]")
    p.add_argument("--distance", type=float, metavar="MM", help="sliding distance s [mm]")


def check_case_args(args) -> None:
    """The --load --radius --kd --distance of ``add_common_case_args`` in their validity ranges."""
    from lifepredict.schema import CASE_RANGES

    check_flags(args, {f: CASE_RANGES[k] for f, k in (("--load", "load_n"), ("--radius", "radius_mm"),
                                                       ("--kd", "kd"), ("--distance", "distance_mm"))})


def check_hertz_args(args, ec_mpa: float) -> None:
    """Hertz contact radius of --load on --radius against the shared validity limit."""
    from lifepredict.physics.hertz import sphere_on_flat
    from lifepredict.schema import check_hertz_ratio

    a = sphere_on_flat(args.load, args.radius, ec_mpa).a_mm
    check_hertz_ratio(a, args.radius, f"--load {args.load:g} N on --radius {args.radius:g} mm (Ec {ec_mpa:.4g} MPa)")


def effective_modulus_from_args(args) -> float:
    from lifepredict.physics.materials import effective_modulus_mpa

    return effective_modulus_mpa(material_from_args(args, "pin"), material_from_args(args, "disc"))
