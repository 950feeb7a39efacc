"""Lazy public names for the packages' ``__init__`` (PEP 562).

A package lists its submodules and the public names they define; the names load on first
access, so importing a package stays cheap (``lifepredict --help``) and pulls in no other
layer. One implementation for every package of the product.
"""
from __future__ import annotations

from importlib import import_module

__all__ = ["lazy_exports", "LazyModule"]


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


class LazyModule:
    """A module imported on first attribute access: ``pd = LazyModule("pandas")`` at the top of a module
    whose functions use pandas but whose import must stay cheap. The report on the gear surrogate loads
    the model's modules, which build and score their tables with pandas; the prediction it makes uses none,
    and importing pandas was 0.3-0.6 s of a report's 2 s (benchmarks/bench_report_surrogate.py)."""

    def __init__(self, name: str):
        self._name = name

    def __getattr__(self, attr):
        return getattr(import_module(self._name), attr)

    def __repr__(self):
        return f"<lazy module {self._name!r}>"
