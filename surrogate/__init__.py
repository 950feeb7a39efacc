"""Surrogate wear models trained on simulator runs (FE wear processor; GIWM twin as low fidelity).

doe        Latin-hypercube design in dimensionless inputs (Pi_s, load group, friction, ...)
simulators FE wear processor and GIWM twin, one case -> wear depth at output distances
dataset    parallel sweep (joblib / dask) with content-hash cache and provenance
model      WearSurrogate: closed form x GP correction (flat pin: closed form), window guard, band
persist    skops save/load
build      sweep(s) -> fit -> save; the shipped default model (data/default_surrogate.skops)

Layer: imports ``lifepredict`` physics and calibration and ``fem``, never the application
(gears, report, CLI). See docs/surrogate.md.
"""
from importlib import import_module

_SUBMODULES = ('doe', 'simulators', 'dataset', 'model', 'persist', 'build')

#: public name -> the submodule that defines it (re-exported lazily)
_EXPORTS = {
    "WearSurrogate": "model",
    "save_model": "persist", "load_model": "persist",
    "build_surrogate": "build",
}

__all__ = [*_SUBMODULES, *_EXPORTS]


def __getattr__(name):
    # PEP 562: submodules and their public names load on first access, so importing this
    # package stays cheap (``lifepredict --help``) and pulls in no other layer.
    if name in _EXPORTS:
        value = getattr(import_module(f"{__name__}.{_EXPORTS[name]}"), name)
        globals()[name] = value
        return value
    if name in _SUBMODULES:
        return import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
