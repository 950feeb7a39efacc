"""The documented CSV layout of a pin-on-disc test (``lifepredict.calibration.readers``' docstring,
docs/calibration.md): header, units, cells, the checks, one :class:`WearTest`.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from lifepredict.errors import InputError
from lifepredict.calibration.table_text import _check_header_width, _frame, _lines, _read_text, _to_numbers
from lifepredict.calibration.wear_test import WearTest, _check_distance, _noise_and_drift_warnings, _single_load

_CSV_UNITS = {  # column -> (canonical, factor to the canonical unit)
    "distance_mm": ("distance_mm", 1.0), "distance_m": ("distance_mm", 1000.0),
    "wear_mm": ("wear_mm", 1.0), "wear_um": ("wear_mm", 1e-3),
    # what ``lifepredict giwm pin --csv`` writes (lifepredict.physics.giwm.WearCurve.columns): the
    # tool reads its own output
    "wear_depth_mm": ("wear_mm", 1.0),
    "load_n": ("load_n", 1.0), "velocity_mm_s": ("velocity_mm_s", 1.0), "friction": ("friction", 1.0),
}
#: The other columns of a GIWM curve (giwm --csv): known, not used by a fit (no "ignored" warning).
_GIWM_COLUMNS = ("contact_radius_mm", "mean_pressure_mpa", "elastic_displacement_mm")
#: Columns only a GIWM *disc* curve has: its wear_depth_mm is the disc track's, not a pin's.
_GIWM_DISC_COLUMNS = ("revolutions", "contact_half_length_mm")


def read_csv_test(path) -> WearTest:
    """Read the documented CSV layout (see module docstring)."""
    p, text = _read_text(path)
    return _parse_csv(p, text)


def _parse_csv(p: Path, text: str) -> WearTest:
    """The steps: the table as text cells, the known columns, their numbers, the checks."""
    table, raw_header, header = _csv_cells(p, text)
    cols, factors, ignored = _csv_columns(p, header)
    body = table.iloc[1:].reset_index(drop=True)
    if len(body) < 3:
        raise InputError(f"{p}: needs at least 3 data rows, has {len(body)}")
    data = _csv_numbers(p, body, header, cols, factors)
    warnings: list[str] = []
    if ignored:
        warnings.append(f"ignored unknown columns: {', '.join(ignored)}")
    s, w = data["distance_mm"], data["wear_mm"]
    for name, a in (("distance", s), ("wear", w)):
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            raise InputError(f"{p}: {name} is NaN or infinite in row {bad[0] + 2}")
    _check_distance(p, s)
    load = _single_load(p, data["load_n"], warnings) if "load_n" in data else None
    vel = None
    if "velocity_mm_s" in data:
        v = data["velocity_mm_s"]
        if np.any(~np.isfinite(v)):
            raise InputError(f"{p}: velocity_mm_s is empty, NaN or infinite in row {np.flatnonzero(~np.isfinite(v))[0] + 2}")
        if np.any(v < 0):
            raise InputError(f"{p}: velocity_mm_s is negative in row {np.flatnonzero(v < 0)[0] + 2}")
        vel = v
    fr = None
    if "friction" in data:
        fr = data["friction"]
        if np.any(~np.isfinite(fr)) or np.any(fr < 0):
            raise InputError(f"{p}: friction must be a finite coefficient >= 0 in every row")
    _check_wear_direction(p, s, w)
    test = WearTest(s, w, load, vel, fr, str(p), "csv", None, warnings, {})
    _noise_and_drift_warnings(test)
    return test


def _csv_cells(p: Path, text: str):
    """(table of text cells with the header as row 0, the header as written, lower-cased header).

    Every cell as text first: the header row is ours to read (case, duplicates, units) and a
    cell that is not a number is reported by row and column. Extra cells beyond the header are
    ignored (usecols), missing ones are blank; rows of blank cells only are dropped."""
    import pandas as pd  # here, not at module level: importing WearTest stays cheap
    lines = _lines(text)
    comments = [i for i, ln in enumerate(lines) if ln.lstrip().startswith("#")]
    header_line = next((ln for ln in lines if ln.strip() and not ln.lstrip().startswith("#")), "")
    _check_header_width(p, header_line, ",", "header row")
    first = _frame(p, text, header=None, dtype=str, keep_default_na=False, skiprows=comments, nrows=1,
                   skip_blank_lines=True)
    if first.empty:
        raise InputError(f"{p}: no header row (only comments or blank lines)")
    width = first.shape[1]
    table = _frame(p, text, header=None, dtype=str, keep_default_na=False, skiprows=comments,
                   skip_blank_lines=True, usecols=range(width))
    filled = table.fillna("").apply(lambda c: c.str.strip() != "").any(axis=1)
    table = table[filled].reset_index(drop=True)
    if table.empty:
        raise InputError(f"{p}: no header row (only comments or blank lines)")
    raw_header = [str(c) if not pd.isna(c) else "" for c in table.iloc[0]]
    header = [c.strip().lower() for c in raw_header]
    if len(set(header)) != len(header):
        raise InputError(f"{p}: duplicate column names in header {raw_header}")
    return table, raw_header, header


def _csv_columns(p: Path, header: list) -> tuple[dict, dict, list]:
    """({canonical: column index}, {canonical: unit factor}, ignored names) of the header."""
    cols: dict[str, int] = {}
    factors: dict[str, float] = {}
    ignored = []
    disc = [c for c in _GIWM_DISC_COLUMNS if c in header]
    if disc and "wear_depth_mm" in header:
        raise InputError(f"{p}: a GIWM disc curve (columns {', '.join(disc)}; 'lifepredict giwm disc --csv'): its "
                         "wear_depth_mm is the disc track's; a fit calibrates kD from a pin's wear")
    for j, name in enumerate(header):
        if name not in _CSV_UNITS:
            if name not in _GIWM_COLUMNS:
                ignored.append(name)
            continue
        canon, fac = _CSV_UNITS[name]
        if canon in cols:
            raise InputError(f"{p}: columns {header[cols[canon]]!r} and {name!r} both give {canon}; keep one")
        cols[canon], factors[canon] = j, fac
    for need, alts in (("distance_mm", "distance_mm or distance_m"), ("wear_mm", "wear_mm or wear_um")):
        if need not in cols:
            raise InputError(f"{p}: missing column {alts}; header is {', '.join(header)}")
    return cols, factors, ignored


def _csv_numbers(p: Path, body, header: list, cols: dict, factors: dict) -> dict:
    """{canonical: values in the canonical unit}; a cell that is not a number named by row and column
    (a blank distance or wear cell too: they are required)."""
    import pandas as pd  # here, not at module level: importing WearTest stays cheap
    data: dict[str, np.ndarray] = {}
    for canon, j in cols.items():
        vals, bad = _to_numbers(body[j])
        if canon in ("distance_mm", "wear_mm"):
            bad |= np.isnan(vals) & (body[j].fillna("").str.strip() == "").to_numpy()
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            cell = body[j].iloc[i]
            cell = "" if pd.isna(cell) else str(cell).strip()
            raise InputError(f"{p}: row {i + 2}, column {header[j]!r}: {cell!r} is not a number")
        data[canon] = vals * factors[canon]
    return data


def _check_wear_direction(p, s: np.ndarray, w: np.ndarray) -> None:
    """Wear that clearly falls as distance grows means mixed-up columns or a raw position."""
    span = np.ptp(w)
    if span == 0:
        raise InputError(f"{p}: wear is constant ({w[0]:g} mm); nothing to fit")
    slope = np.polyfit(s, w, 1)[0]
    r = np.corrcoef(s, w)[0, 1]
    if slope < 0 and r < -0.5:
        raise InputError(f"{p}: wear decreases as distance increases (correlation {r:.2f}); columns mixed up, "
                         "or is this a pin position (displacement) rather than wear?")
