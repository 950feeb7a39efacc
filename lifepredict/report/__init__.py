"""The lifetime report: report.json, a self-contained report.html, CSV tables and plots.

page   the payload (stable keys ``REPORT_KEYS``), writing the report, the shipped demo
html   the styled page
plots  figures with captions

Layer: above ``lifepredict.gears``, below ``lifepredict.cli``.
"""
from importlib import import_module

_SUBMODULES = ('page', 'html', 'plots')

#: public name -> the submodule that defines it (re-exported lazily)
_EXPORTS = {
    "REPORT_KEYS": "page", "build_payload": "page", "write_report": "page", "run_report": "page",
    "run_demo_report": "page", "si3n4_calibration": "page",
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
