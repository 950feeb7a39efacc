"""Pin-on-disc test data readers: a documented CSV layout and the TE67 tribometer export.

Both readers return a :class:`WearTest` (distance and wear in mm, load in N, sliding
velocity in mm/s, friction coefficient if recorded) plus a ``warnings`` list: anything the
reader noticed and did (dropped rows, negative wear, drift) is said there, never silently.

CSV layout (``docs/calibration.md``): a header row with

* distance: ``distance_mm`` or ``distance_m`` (m -> mm x 1000), required, non-decreasing;
* wear: ``wear_mm`` or ``wear_um`` (um -> mm / 1000), required, linear wear depth
  (``wear_depth_mm``, as ``lifepredict giwm pin --csv`` writes it, is read as ``wear_mm``);
* optional ``load_n`` (one value or constant per row), ``velocity_mm_s``, ``friction``.

Lines starting with ``#`` are comments. Column names are case-insensitive.

TE67 export (``tests/data/te67-pps-ptfe/README.md``): tab separated, comma decimal
mark, CRLF, a free-text header block before the column line. ``Displacement`` is the pin's
vertical position in um and falls as the pin wears, so wear = reference - displacement.

Both tables are parsed by pandas (``read_csv``; for TE67 ``sep="\t", decimal=","``); this
module adds what a tribometer file needs beyond that: which lines are comments or footer,
units, the checks, and one-line ``InputError`` messages naming the file (never a parser
traceback) for anything that is not such a table: binary or UTF-16 files, directories,
a header followed by garbage, empty files.

Modules: this one dispatches (``read_test``, ``detect_format``) and trims and writes;
``wear_test`` (WearTest, the checks both readers share), ``table_text`` (size and shape guards,
decoding, pandas), ``csv_reader`` and ``te67_reader``. Their public names are importable here.
"""
from __future__ import annotations

import math

import numpy as np

from lifepredict.errors import PARAM_SLOT, InputError
from lifepredict.calibration.csv_reader import _parse_csv, read_csv_test
from lifepredict.calibration.table_text import (MAX_LINE_BYTES, MAX_TEST_BYTES, MAX_TEST_CELLS,  # noqa: F401
                                                MAX_TEST_COLUMNS, MAX_TEST_ROWS, _lines, _read_text)
from lifepredict.calibration.te67_reader import _parse_te67, _te67_column_line, read_te67
from lifepredict.calibration.wear_test import (DRIFT_MIN_UM, DRIFT_SIGMAS, NEGATIVE_WEAR_WARN_FRACTION,  # noqa: F401
                                               WearTest)

__all__ = ["WearTest", "FORMATS", "read_test", "detect_format", "read_csv_test", "read_te67", "parse_trim",
           "trim_run_in", "write_csv_test", "MAX_TEST_BYTES", "MAX_TEST_ROWS", "MAX_TEST_COLUMNS",
           "MAX_LINE_BYTES", "MAX_TEST_CELLS"]

FORMATS = ("csv", "te67")



def detect_format(text: str) -> str:
    """'te67' or 'csv' from the content; InputError if neither fits."""
    lines = _lines(text)
    if _te67_column_line(lines) is not None:
        return "te67"
    for line in lines:
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        names = {c.strip().lower() for c in s.split(",")}
        if names & {"distance_mm", "distance_m"} or names & {"wear_mm", "wear_um"}:
            return "csv"
        break
    raise InputError("cannot tell the file format: not a TE67 export (no tab-separated column line with "
                     "Distance and Displacement) and not a lifepredict CSV (first line must name "
                     "distance_mm|distance_m and wear_mm|wear_um); pass {param}", param="fmt", value="csv|te67",
                     spelled="fmt='csv'|'te67'")


def read_test(path, fmt: str | None = None) -> WearTest:
    """Read a wear test file; ``fmt`` 'csv', 'te67' or None (detect from the content)."""
    if fmt is not None and fmt not in FORMATS:
        raise InputError(f"unknown format {fmt!r}; known: {', '.join(FORMATS)}")
    p, text = _read_text(path)
    if fmt is None:
        try:
            fmt = detect_format(text)
        except InputError as exc:   # the file named in front; the parameter kept
            raise InputError(f"{p}: {exc.template}", param=exc.param, value=exc.value, spelled=exc.spelled,
                             suggest=exc.suggest) from None
    return _parse_te67(p, text) if fmt == "te67" else _parse_csv(p, text)



# --------------------------------------------------------------------------- run-in and writing
def parse_trim(value: str | float | None) -> tuple[str, float] | None:
    """'--trim-run-in' value: '20' or '20m' -> ('m', 20.0) metres; '10%' -> ('fraction', 0.1)."""
    if value is None:
        return None
    txt = str(value).strip().lower()
    try:
        if txt.endswith("%"):
            f = float(txt[:-1]) / 100.0
            if not (0.0 <= f < 1.0) or not math.isfinite(f):
                raise ValueError
            return "fraction", f
        m = float(txt[:-1] if txt.endswith("m") else txt)
        if m < 0 or not math.isfinite(m):
            raise ValueError
        return "m", m
    except ValueError:
        raise InputError(f"{PARAM_SLOT} must be metres (e.g. 20 or 20m) or a percentage of the distance "
                         f"(e.g. 10%), got {value!r}", param="trim_run_in") from None


def trim_run_in(test: WearTest, value) -> WearTest:
    """Drop the run-in: points with s < trim; distance and wear re-zeroed at the cut (stated in warnings).

    After the cut the curve starts at (0, 0) again: the fit then describes the steady wear
    rate, not the bedding-in. ``value`` as in :func:`parse_trim`.
    """
    spec = parse_trim(value) if not isinstance(value, tuple) else value
    if spec is None or spec[1] == 0:
        return test
    kind, x = spec
    cut_mm = x * 1000.0 if kind == "m" else x * float(test.distance_mm[-1])
    keep = test.distance_mm >= cut_mm
    if keep.sum() < 3:
        raise InputError(f"{PARAM_SLOT} {value}: fewer than 3 points remain after {cut_mm / 1e3:g} m "
                         f"(the test is {test.distance_mm[-1] / 1e3:g} m long)", param="trim_run_in")
    out = test.subset(keep)
    s0, w0 = float(out.distance_mm[0]), float(out.wear_mm[0])
    out.distance_mm = out.distance_mm - s0
    out.wear_mm = out.wear_mm - w0
    out.warnings.append(f"run-in trimmed: {int((~keep).sum())} point(s) with s < {cut_mm / 1e3:.4g} m dropped; "
                        f"distance and wear re-zeroed at s = {s0 / 1e3:.4g} m (wear there {w0 * 1e3:.3g} um)")
    out.meta["trimmed_at_mm"] = s0
    return out


def write_csv_test(test: WearTest, path) -> None:
    """Write the CSV layout read by :func:`read_csv_test` (round trip; full float precision)."""
    import pandas as pd  # here, not at module level: importing WearTest stays cheap
    cols = {"distance_mm": test.distance_mm, "wear_mm": test.wear_mm}
    if test.load_n is not None:
        cols["load_n"] = np.full(test.n_points, test.load_n)
    if test.velocity_mm_s is not None:
        cols["velocity_mm_s"] = np.broadcast_to(np.asarray(test.velocity_mm_s, float), (test.n_points,))
    if test.friction is not None:
        cols["friction"] = test.friction
    # float_format None: pandas writes each float's shortest round-trip repr
    pd.DataFrame({k: np.asarray(v, dtype=float) for k, v in cols.items()}).to_csv(
        path, index=False, encoding="utf-8", lineterminator="\r\n")
