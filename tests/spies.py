"""Test helper: count the calls of a module-level function while a test runs (``count_calls``)."""
from __future__ import annotations


def count_calls(monkeypatch, module, name: str) -> dict:
    """Replace ``module.name`` for the test by a wrapper that counts its calls and calls the original;
    returns the counter ({"n": calls so far}). Callers that look the function up in the module at call time
    are counted (a name imported into another module before the patch is not)."""
    count = {"n": 0}
    real = getattr(module, name)

    def spy(*a, **k):
        count["n"] += 1
        return real(*a, **k)

    monkeypatch.setattr(module, name, spy)
    return count
