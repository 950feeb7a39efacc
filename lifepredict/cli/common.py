"""Helpers shared by CLI sub-commands: one-line argument errors, material options, output."""
from __future__ import annotations

import argparse
import sys

from lifepredict.files import dumps_json, to_jsonable  # noqa: F401 (re-exported for commands)


class LineErrorParser(argparse.ArgumentParser):
    """argparse with a single-line error message on stderr and exit code 2 (no usage dump)."""

    def error(self, message):  # noqa: D401 - argparse API
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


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

    return resolve_material(getattr(args, f"{role}_material"), getattr(args, f"{role}_e"),
                            getattr(args, f"{role}_nu"), role=role)


def emit(args, payload: dict, text: str | None = None) -> None:
    """Print JSON (with --json) or the human text to stdout."""
    if getattr(args, "json", False):
        sys.stdout.write(fast_dumps_json(payload))
        sys.stdout.write("\n")
    else:
        print(text if text is not None else dumps_json(payload, indent=2))


def fast_dumps_json(payload) -> str:
    """Compact strict JSON of ``payload``, numerically identical to ``dumps_json``.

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
        return dumps_json(payload)
    try:
        return orjson.dumps(_orjson_ready(payload), option=orjson.OPT_SERIALIZE_NUMPY).decode()
    except (TypeError, orjson.JSONEncodeError):
        return dumps_json(payload)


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
    """Progress and log lines go to stderr so --json stdout stays clean.

    Through the ``lifepredict.cli`` logger once ``lifepredict.cli.main`` configured logging
    (so ``--quiet`` silences them), else straight to stderr.
    """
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


def effective_modulus_from_args(args) -> float:
    from lifepredict.physics.materials import effective_modulus_mpa

    return effective_modulus_mpa(material_from_args(args, "pin"), material_from_args(args, "disc"))
