"""``lifepredict fe contact|wear``: dispatcher; each verb lives in its own module."""
from __future__ import annotations

import importlib

from lifepredict.cli.common import LineErrorParser

FE_VERBS = ("lifepredict.cli.fe_contact_cmd", "lifepredict.cli.fe_wear_cmd")


def register(subparsers) -> None:
    parser = subparsers.add_parser("fe", help="finite element contact and wear simulations")
    verbs = parser.add_subparsers(dest="fe_command", metavar="VERB", parser_class=LineErrorParser)
    verbs.required = True
    for name in FE_VERBS:
        try:
            mod = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:
                raise
            continue
        mod.register(verbs)
