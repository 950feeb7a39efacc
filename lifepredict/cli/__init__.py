"""``lifepredict`` command line: a thin layer over the library.

Each sub-command lives in its own module with ``register(subparsers)``; the module
imports heavy code (FE, surrogate) only inside its handler so ``--help`` stays fast.
Errors the user caused (``InputError``) become one line on stderr and exit code 2.
"""
from __future__ import annotations

import argparse
import importlib
import sys

from lifepredict.errors import ConvergenceError, InputError
from lifepredict.cli.common import LineErrorParser

# (module, help) in the order shown by --help. Each module defines register(subparsers).
COMMAND_MODULES = (
    "lifepredict.cli.giwm_cmd",
    "lifepredict.cli.decide_cmd",
    "lifepredict.cli.fit_cmd",
    "lifepredict.cli.fe_cmd",
    "lifepredict.cli.surrogate_cmd",
    "lifepredict.cli.report_cmd",
    "lifepredict.cli.design_cmd",
    "lifepredict.cli.plan_cmd",
    "lifepredict.cli.compare_cmd",
    "lifepredict.cli.demo_cmd",
)


def build_parser() -> LineErrorParser:
    parser = LineErrorParser(prog="lifepredict",
                             description="Dry sliding wear and life prediction for micro-machines.")
    parser.add_argument("--version", action=_VersionAction,
                        help="print the versions of lifepredict, Python and its numerical libraries, then exit")
    parser.add_argument("--threads", type=_thread_count, default=None, metavar="N",
                        help="BLAS/OpenMP threads for the numerical work (0 = the libraries' default, "
                             "one per core; default: $LIFEPREDICT_BLAS_THREADS, else 1)")
    parser.add_argument("--no-progress", dest="no_progress", action="store_true",
                        help="no progress bars on stderr (also off with --json)")
    parser.add_argument("--quiet", action="store_true", help="log only warnings and errors on stderr")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=LineErrorParser)
    sub.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


class _VersionAction(argparse.Action):
    """``--version``: the versions every result records (lifepredict.versions), read only when asked."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        from lifepredict.versions import version_text

        sys.stdout.write(version_text() + "\n")
        parser.exit(0)


def _thread_count(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = -1
    if n < 0:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0 (0 = no limit), got {text!r}")
    return n


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    # Run-time plumbing only once a command runs (not for --help / argument errors):
    # logging to stderr, progress bars off for --json, one BLAS limit for the whole command.
    from lifepredict import progress

    progress.configure_logging(quiet=getattr(args, "quiet", False))
    bars_were_on = progress.progress_enabled()
    progress.set_progress_enabled(not (getattr(args, "no_progress", False) or getattr(args, "json", False)))
    try:
        with progress.blas_threads(getattr(args, "threads", None), whole_process=True):
            code = args.func(args)
    except InputError as exc:
        print(f"lifepredict {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except ConvergenceError as exc:
        print(f"lifepredict {args.command}: did not converge: {exc}", file=sys.stderr)
        for line in exc.history[-10:]:
            print(f"  {line}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print(f"lifepredict {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # stdout closed early (e.g. piped into `head`): not an error of ours; silence the
        # interpreter's own flush at exit by pointing stdout at /dev/null.
        import os

        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    finally:
        progress.set_progress_enabled(bars_were_on)
    return int(code or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
