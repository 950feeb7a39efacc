"""The lifetime report: report.json, a self-contained report.html, CSV tables and plots.

page   the payload (stable keys ``REPORT_KEYS``), writing the report, the shipped demo
html   the styled page
plots  figures with captions

Layer: above ``lifepredict.gears``, below ``lifepredict.cli``.
"""
from lifepredict.lazy import lazy_exports

_SUBMODULES = ('page', 'html', 'plots')

#: public name -> the submodule that defines it (re-exported lazily)
_EXPORTS = {
    "REPORT_KEYS": "page", "build_payload": "page", "write_report": "page", "run_report": "page",
    "run_demo_report": "page", "si3n4_calibration": "page",
}

__all__, __getattr__, __dir__ = lazy_exports(__name__, _SUBMODULES, _EXPORTS, globals())
