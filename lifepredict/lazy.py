"""Lazy public names for the packages' ``__init__`` (PEP 562).

A package lists its submodules and the public names they define; the names load on first
access, so importing a package stays cheap (``lifepredict --help``) and pulls in no other
layer. One implementation for every package of the product.
"""
from __future__ import annotations

from importlib import import_module

__all__ = ["lazy_exports"]


def lazy_exports(package: str, submodules, exports: dict, namespace: dict):
    """(__all__, __getattr__, __dir__) for ``package``.

    ``exports``: public name -> the submodule that defines it; ``namespace``: the package's
    ``globals()`` (a loaded name is cached there, so the next access is a plain lookup).
    """
    names = [*submodules, *exports]

    def __getattr__(name):
        if name in exports:
            value = getattr(import_module(f"{package}.{exports[name]}"), name)
            namespace[name] = value
            return value
        if name in submodules:
            return import_module(f"{package}.{name}")
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__():
        return sorted(set(namespace) | set(names))

    return names, __getattr__, __dir__
