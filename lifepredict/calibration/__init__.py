"""Calibration: from a pin-on-disc record to a wear coefficient with its interval and window.

readers  WearTest and the CSV / TE67 readers (pandas), run-in trimming
fit      kD fitted by least squares on the GIWM (theory §3), profile or bootstrap CI
window   OperatingWindow (the tested pressure / velocity ranges, the one window guard, theory §7)
         and WearCalibration (what ``lifepredict fit`` writes and life prediction reads)

Layer: imports ``lifepredict.physics`` and the base modules only.
"""
from importlib import import_module

_SUBMODULES = ('readers', 'fit', 'window')

#: public name -> the submodule that defines it (re-exported lazily)
_EXPORTS = {
    "WearTest": "readers", "read_test": "readers", "read_csv_test": "readers",
    "read_te67": "readers", "trim_run_in": "readers", "write_csv_test": "readers",
    "KdFit": "fit", "fit_kd": "fit", "fit_friction": "fit",
    "OperatingWindow": "window", "WearCalibration": "window",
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
