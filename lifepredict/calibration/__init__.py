"""Calibration: from a pin-on-disc record to a wear coefficient with its interval and window.

readers  read_test (format detection) and the readers' public names, run-in trimming, CSV writing;
         the parts: wear_test (WearTest, the checks both readers share), table_text (size and
         shape guards, decoding, pandas), csv_reader, te67_reader
fit      kD fitted by least squares on the GIWM (theory §3), profile or bootstrap CI
campaign several tests in one calibration: per-test and pooled kD, the kD(p, v) likelihood-ratio
         test, the campaign TOML (``lifepredict fit CAMPAIGN.toml``)
window   OperatingWindow (the tested pressure / velocity ranges, the one window guard, theory §7)
         and WearCalibration (what ``lifepredict fit`` writes and life prediction reads)

Layer: imports ``lifepredict.physics`` and the base modules only.
"""
from lifepredict.lazy import lazy_exports

_SUBMODULES = ('readers', 'wear_test', 'table_text', 'csv_reader', 'te67_reader', 'fit', 'window', 'campaign')

#: public name -> the submodule that defines it (re-exported lazily)
_EXPORTS = {
    "WearTest": "readers", "read_test": "readers", "read_csv_test": "readers",
    "read_te67": "readers", "trim_run_in": "readers", "write_csv_test": "readers",
    "KdFit": "fit", "fit_kd": "fit", "fit_friction": "fit",
    "OperatingWindow": "window", "WearCalibration": "window", "swept_window": "window",
    "run_campaign": "campaign", "fit_campaign": "campaign", "read_campaign": "campaign",
}

__all__, __getattr__, __dir__ = lazy_exports(__name__, _SUBMODULES, _EXPORTS, globals())
