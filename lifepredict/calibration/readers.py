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
"""
from __future__ import annotations

import csv
import io
import math
import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from lifepredict.errors import InputError

if TYPE_CHECKING:  # annotations only; pandas itself is imported where a table is read
    import pandas as pd

FORMATS = ("csv", "te67")

# Fraction of points with negative wear above which the reader warns (a few isolated
# points at the LVDT's 1 um resolution are normal noise at the start of a test).
NEGATIVE_WEAR_WARN_FRACTION = 0.01
# A rise of the pin (wear going back) larger than this many noise standard deviations and
# at least 3 um (3 LVDT counts) is reported as drift.
DRIFT_SIGMAS = 4.0
DRIFT_MIN_UM = 3.0


@dataclass
class WearTest:
    """One pin-on-disc wear curve.

    ``distance_mm`` sliding distance [mm] (non-decreasing), ``wear_mm`` linear wear [mm];
    ``load_n`` normal load [N] if the file records it; ``velocity_mm_s`` sliding velocity
    [mm/s], an array per point, a float, or None; ``friction`` coefficient of friction per
    point or None; ``track_radius_mm`` wear-track radius (TE67 records it; it is NOT the pin
    radius); ``warnings`` what the reader noticed; ``meta`` free-form facts (header, noise).
    """

    distance_mm: np.ndarray
    wear_mm: np.ndarray
    load_n: float | None = None
    velocity_mm_s: np.ndarray | float | None = None
    friction: np.ndarray | None = None
    source: str = ""
    format: str = "csv"
    track_radius_mm: float | None = None
    warnings: list[str] = field(default_factory=list)
    meta: dict = field(default_factory=dict)

    @property
    def n_points(self) -> int:
        return int(self.distance_mm.size)

    def velocity_range_mm_s(self) -> tuple[float, float] | None:
        """(lo, hi) sliding velocity while sliding [mm/s], or None if not recorded.

        For per-point velocities the 1st..99th percentile of the moving points is used, so
        the few spin-up seconds at the start do not stretch the window down to ~0 mm/s.
        """
        v = self.velocity_mm_s
        if v is None:
            return None
        arr = np.atleast_1d(np.asarray(v, dtype=float))
        arr = arr[np.isfinite(arr) & (arr > 0)]
        if arr.size == 0:
            return None
        if arr.size == 1:
            return float(arr[0]), float(arr[0])
        return float(np.percentile(arr, 1)), float(np.percentile(arr, 99))

    def subset(self, mask: np.ndarray) -> "WearTest":
        """A copy keeping only the points where ``mask`` is true (arrays sliced alike)."""
        v = self.velocity_mm_s
        if isinstance(v, np.ndarray) and v.shape == self.distance_mm.shape:
            v = v[mask]
        fr = self.friction[mask] if self.friction is not None else None
        return replace(self, distance_mm=self.distance_mm[mask], wear_mm=self.wear_mm[mask],
                       velocity_mm_s=v, friction=fr, warnings=list(self.warnings), meta=dict(self.meta))


# --------------------------------------------------------------------------- resource limits
# Checked BEFORE the table is parsed (pandas holds every cell of the text table as a Python
# string: measured 4.5 s and 0.6 GB of resident memory for 10^6 rows x 4 columns, 51 MB), so
# that no file makes a command take more than seconds or hundreds of MB before it is refused:
#
# * MAX_TEST_COLUMNS: a tribometer record has a few dozen columns at most (the TE67 export has
#   15, the documented CSV layout 2-5); 256 is 10x that. A header of two million columns is
#   refused from its first line, never tokenized.
# * MAX_TEST_ROWS: a TE67 logs at <= 10 Hz, a 24 h test is 8.6e5 rows and a day's export is
#   ~20 MB; longer tests are logged slower. 5e6 rows (nearly 6 days at 10 Hz) is what the reader
#   accepts; the rows are counted by a chunked scan of the raw bytes (~0.2 s for 256 MiB, 1 MiB
#   of memory), not estimated.
# * MAX_TEST_BYTES: 5e6 rows of a few short numbers (~50 bytes each) is 256 MiB; a bigger file
#   is refused from its size, before a byte is read (a 10^8-row file, a sparse 1 GB file).
# * MAX_LINE_BYTES: a line of 256 cells of 64 characters is 16 KiB; 64 KiB leaves room for the
#   TE67's free-text header lines. One enormous line (a file without line breaks, a header of
#   megabytes) is refused from the scan.
# * MAX_TEST_CELLS: the cells of the whole file (delimiters counted by the scan): rows x columns
#   of the largest accepted shapes, so that short rows with hundreds of extra cells cannot make
#   the tokenizer produce 10^9 fields within the byte limit.
MAX_TEST_COLUMNS = 256
MAX_TEST_ROWS = 5_000_000
MAX_TEST_BYTES = 256 * 2**20
MAX_LINE_BYTES = 64 * 2**10
MAX_TEST_CELLS = 50_000_000


def _scan_table_bytes(p: Path, size: int) -> None:
    """Rows, line lengths, cells and NUL bytes of a test-data file, by a chunked scan of the raw
    bytes (flat memory), each refused with one line naming the file and the limit."""
    from lifepredict.files import SCAN_CHUNK_BYTES

    rows = cells = 0
    line = 0          # bytes of the line being scanned (carried across chunks)
    offset = 0
    try:
        fh = open(p, "rb")
    except OSError as exc:
        raise InputError(f"cannot read test data file {p}: {exc.strerror or exc}") from None
    with fh:
        while True:
            chunk = fh.read(SCAN_CHUNK_BYTES)
            if not chunk:
                break
            if offset == 0 and chunk[:2] in (b"\xff\xfe", b"\xfe\xff"):
                raise InputError(f"test data file {p} is UTF-16 encoded; save it as UTF-8 (or the TE67 software's "
                                 "own export) and read it again")
            if b"\x00" in chunk:
                raise InputError(f"test data file {p} looks binary (NUL bytes at byte {offset + chunk.index(0)}); "
                                 "expected CSV or a TE67 text export")
            # CR-only files (old Mac exports) count CRs as line ends
            ends = chunk.count(b"\n") or chunk.count(b"\r")
            rows += ends
            cells += chunk.count(b",") + chunk.count(b"\t")
            # line lengths: split at the line ends (C speed; a CR-only file splits at CR); the
            # first piece continues the carried line, the last one is carried on
            parts = chunk.split(b"\n" if b"\n" in chunk else b"\r")
            if len(parts) == 1:
                line += len(chunk)
            else:
                if line + len(parts[0]) > MAX_LINE_BYTES or max(map(len, parts[1:-1]), default=0) > MAX_LINE_BYTES:
                    raise InputError(f"test data file {p} has a line of more than {MAX_LINE_BYTES // 1024} KiB "
                                     f"(near byte {offset}); a table row of at most {MAX_TEST_COLUMNS} columns is "
                                     "far shorter: not a CSV or TE67 table")
                line = len(parts[-1])
            if line > MAX_LINE_BYTES:
                raise InputError(f"test data file {p} has a line of more than {MAX_LINE_BYTES // 1024} KiB "
                                 f"(near byte {offset}); a table row of at most {MAX_TEST_COLUMNS} columns is far "
                                 "shorter: not a CSV or TE67 table")
            if rows > MAX_TEST_ROWS:
                raise InputError(f"test data file {p} has more than {MAX_TEST_ROWS:.3g} rows (the limit of a "
                                 "tribometer record: ~6 days at 10 Hz); split or decimate it")
            if cells > MAX_TEST_CELLS:
                raise InputError(f"test data file {p} has more than {MAX_TEST_CELLS:.3g} cells (the limit is "
                                 f"{MAX_TEST_ROWS:.3g} rows of ~10 columns); decimate it or drop unused columns")
            offset += len(chunk)


def _check_header_width(p: Path, line: str, sep: str, where: str) -> None:
    """Columns of the header (the CSV's first line, the TE67 column line) against MAX_TEST_COLUMNS."""
    n = line.count(sep) + 1
    if n > MAX_TEST_COLUMNS:
        raise InputError(f"{p}: the {where} has {n} columns; a tribometer record has at most a few dozen "
                         f"(limit {MAX_TEST_COLUMNS})")


# --------------------------------------------------------------------------- detection
def _read_text(path) -> tuple[Path, str]:
    from lifepredict.files import check_input_file, read_input_bytes

    p, size = check_input_file(path, "test data file", MAX_TEST_BYTES)
    _scan_table_bytes(p, size)
    raw = read_input_bytes(p, "test data file", MAX_TEST_BYTES)
    if not raw.strip():
        raise InputError(f"test data file {p} is empty")
    if raw[:2] in (b"\xff\xfe", b"\xfe\xff"):
        raise InputError(f"test data file {p} is UTF-16 encoded; save it as UTF-8 (or the TE67 software's "
                         "own export) and read it again")
    if b"\x00" in raw:
        raise InputError(f"test data file {p} looks binary (NUL bytes); expected CSV or a TE67 text export")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        # TE67 software writes the Windows code page; latin-1 never fails and keeps ASCII.
        text = raw.decode("latin-1")
    # Control characters other than tab, CR, LF, FF do not occur in a text table: a header
    # followed by binary data, or a binary file without NUL bytes.
    bad = _CONTROL.search(text)
    if bad:
        line = text.count("\n", 0, bad.start()) + 1
        raise InputError(f"test data file {p} looks binary (control byte {ord(bad.group()):#04x} on line {line}); "
                         "expected CSV or a TE67 text export")
    return p, text


_CONTROL = re.compile(r"[\x01-\x08\x0b\x0e-\x1f\x7f]")


def _lines(text: str) -> list[str]:
    """Physical lines as pandas' parser splits them (CR, LF or CRLF; str.splitlines would
    also split at characters such as U+0085 that a latin-1 export may contain)."""
    lines = re.split(r"\r\n|\r|\n", text)
    return lines[:-1] if lines and lines[-1] == "" else lines


def _frame(p: Path, text: str, **read_csv_kw) -> pd.DataFrame:
    """``pd.read_csv`` on the decoded text; a parser failure becomes one line naming the file."""
    import pandas as pd  # here, not at module level: importing WearTest stays cheap
    try:
        return pd.read_csv(io.StringIO(text), **read_csv_kw)
    except pd.errors.EmptyDataError:
        raise InputError(f"{p}: no data rows") from None
    except (pd.errors.ParserError, csv.Error, ValueError) as exc:
        msg = " ".join(str(exc).split())  # pandas' message may span lines
        raise InputError(f"{p}: not a readable table: {msg}") from None


_NAN_WORDS = ("nan", "+nan", "-nan")


def _to_numbers(cells: pd.Series, decimal_comma: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """(values, bad) of a column of cells: blank or missing -> NaN; ``bad`` marks cells that are
    neither blank nor a number. Float columns (pandas parsed them) pass through."""
    import pandas as pd  # here, not at module level: importing WearTest stays cheap
    if pd.api.types.is_float_dtype(cells.dtype) or pd.api.types.is_integer_dtype(cells.dtype):
        return cells.to_numpy(dtype=float), np.zeros(len(cells), bool)
    txt = cells.astype("string").str.strip()
    if decimal_comma:
        txt = txt.str.replace(",", ".", regex=False)  # '3600,' -> 3600.0 (the export's style)
    vals = pd.to_numeric(txt, errors="coerce").astype(float).to_numpy()
    filled = (txt.fillna("") != "").to_numpy()
    bad = np.isnan(vals) & filled & ~txt.str.lower().isin(_NAN_WORDS).fillna(False).to_numpy(bool)
    return vals, bad


def _te67_column_line(lines: list[str]) -> int | None:
    """Index of the TE67 column line (tab separated, names Distance and Displacement)."""
    for i, line in enumerate(lines[:200]):
        if "\t" not in line:
            continue
        names = {_norm_te67(c) for c in line.split("\t")}
        if {"distance", "displacement"} <= names:
            return i
    return None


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
                     "distance_mm|distance_m and wear_mm|wear_um); pass fmt='csv'|'te67'", param="fmt='csv'|'te67'")


def read_test(path, fmt: str | None = None) -> WearTest:
    """Read a wear test file; ``fmt`` 'csv', 'te67' or None (detect from the content)."""
    if fmt is not None and fmt not in FORMATS:
        raise InputError(f"unknown format {fmt!r}; known: {', '.join(FORMATS)}")
    p, text = _read_text(path)
    if fmt is None:
        try:
            fmt = detect_format(text)
        except InputError as exc:
            raise InputError(f"{p}: {exc}") from None
    return _parse_te67(p, text) if fmt == "te67" else _parse_csv(p, text)


# --------------------------------------------------------------------------- CSV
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
    import pandas as pd  # here, not at module level: importing WearTest stays cheap
    lines = _lines(text)
    comments = [i for i, ln in enumerate(lines) if ln.lstrip().startswith("#")]
    header_line = next((ln for ln in lines if ln.strip() and not ln.lstrip().startswith("#")), "")
    _check_header_width(p, header_line, ",", "header row")
    # Every cell as text first: the header row is ours to read (case, duplicates, units) and
    # a cell that is not a number is reported by row and column. Extra cells beyond the
    # header are ignored (usecols), missing ones are blank.
    first = _frame(p, text, header=None, dtype=str, keep_default_na=False, skiprows=comments, nrows=1,
                   skip_blank_lines=True)
    if first.empty:
        raise InputError(f"{p}: no header row (only comments or blank lines)")
    width = first.shape[1]
    table = _frame(p, text, header=None, dtype=str, keep_default_na=False, skiprows=comments,
                   skip_blank_lines=True, usecols=range(width))
    filled = table.fillna("").apply(lambda c: c.str.strip() != "").any(axis=1)
    table = table[filled].reset_index(drop=True)  # rows with only blank cells are dropped
    if table.empty:
        raise InputError(f"{p}: no header row (only comments or blank lines)")
    raw_header = [str(c) if not pd.isna(c) else "" for c in table.iloc[0]]
    header = [c.strip().lower() for c in raw_header]
    if len(set(header)) != len(header):
        raise InputError(f"{p}: duplicate column names in header {raw_header}")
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
    body = table.iloc[1:].reset_index(drop=True)
    if len(body) < 3:
        raise InputError(f"{p}: needs at least 3 data rows, has {len(body)}")
    data: dict[str, np.ndarray] = {}
    for canon, j in cols.items():
        vals, bad = _to_numbers(body[j])
        if canon in ("distance_mm", "wear_mm"):
            bad |= np.isnan(vals) & (body[j].fillna("").str.strip() == "").to_numpy()  # required: blank is bad
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            cell = body[j].iloc[i]
            cell = "" if pd.isna(cell) else str(cell).strip()
            raise InputError(f"{p}: row {i + 2}, column {header[j]!r}: {cell!r} is not a number")
        data[canon] = vals * factors[canon]
    warnings: list[str] = []
    if ignored:
        warnings.append(f"ignored unknown columns: {', '.join(ignored)}")
    s, w = data["distance_mm"], data["wear_mm"]
    for name, a in (("distance", s), ("wear", w)):
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            raise InputError(f"{p}: {name} is NaN or infinite in row {bad[0] + 2}")
    _check_distance(p, s)
    load = None
    if "load_n" in data:
        load = _single_load(p, data["load_n"], warnings)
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


def _check_distance(p, s: np.ndarray) -> None:
    if np.any(s < 0):
        raise InputError(f"{p}: distance is negative in row {np.flatnonzero(s < 0)[0] + 2}")
    dec = np.flatnonzero(np.diff(s) < 0)
    if dec.size:
        i = dec[0]
        raise InputError(f"{p}: distance is not monotone: it decreases from {s[i]:g} to {s[i + 1]:g} mm at "
                         f"data row {i + 2}; are the distance and wear columns swapped, or the distance reset?")
    if s[-1] <= s[0]:
        raise InputError(f"{p}: distance does not increase (all {s[0]:g} mm)")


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


def _single_load(p, load: np.ndarray, warnings: list[str]) -> float:
    vals = load[np.isfinite(load)] if np.any(np.isfinite(load)) else load
    if np.any(~np.isfinite(load)):
        bad = np.flatnonzero(~np.isfinite(load))[0]
        raise InputError(f"{p}: load_n is empty, NaN or infinite in row {bad + 2}")
    if np.any(vals <= 0):
        raise InputError(f"{p}: load_n must be > 0 N, got {vals[vals <= 0][0]:g} N")
    med = float(np.median(vals))
    spread = float(np.ptp(vals)) / med
    if spread > 0.02:
        warnings.append(f"load varies by {100 * spread:.1f} % over the test ({vals.min():.4g}..{vals.max():.4g} N); "
                        f"the median {med:.4g} N is used")
    return med


# --------------------------------------------------------------------------- TE67
def _norm_te67(name: str) -> str:
    """'Sliding Velocity (m/s)' -> 'sliding velocity' (units in parentheses are dropped)."""
    return re.sub(r"\s*\(.*?\)\s*", " ", name).strip().lower()


def read_te67(path) -> WearTest:
    """Read a TE67 pin-on-disc export (see module docstring and docs/calibration.md).

    What it does, each stated in ``warnings`` when it changes the data:
    rows of steps other than the main (longest) ``This Step`` are dropped (the exports end
    with one row of step 3, the end-of-test step); rows before sliding starts (velocity 0)
    define the reference pin position and are then dropped; the point (s=0, wear=0) is
    kept as the origin; wear = reference - displacement [um -> mm]; negative wear and
    drift (the pin rising) are reported, not removed.
    """
    p, text = _read_text(path)
    return _parse_te67(p, text)


def _parse_te67(p: Path, text: str) -> WearTest:
    import pandas as pd  # here, not at module level: importing WearTest stays cheap
    lines = _lines(text)
    ic = _te67_column_line(lines)
    if ic is None:
        raise InputError(f"{p}: no TE67 column line (tab separated, with Distance and Displacement) "
                         "in the first 200 lines")
    _check_header_width(p, lines[ic], "\t", "TE67 column line")
    names = [_norm_te67(c) for c in lines[ic].split("\t")]
    header = {}
    for line in lines[:ic]:
        parts = [x.strip() for x in line.split("\t") if x.strip()]
        if len(parts) >= 2:
            header[parts[0]] = parts[-1]
    warnings: list[str] = []
    # First occurrence of each name; report duplicates (the export has two "Friction Force").
    index: dict[str, int] = {}
    dups: dict[str, list[int]] = {}
    for j, n in enumerate(names):
        if not n:
            continue
        if n in index:
            dups.setdefault(n, [index[n]]).append(j)
        else:
            index[n] = j
    need = ("distance", "displacement", "sliding velocity", "load")
    missing = [n for n in need if n not in index]
    if missing:
        raise InputError(f"{p}: TE67 column line lacks {', '.join(missing)}")
    # Only the numeric columns we use are parsed (Time is hh:mm:ss text).
    wanted = ("distance", "displacement", "sliding velocity", "load", "this step", "radius",
              "friction coefficient", "friction force")
    used = sorted({index[n] for n in wanted if n in index} | {j for js in dups.values() for j in js})
    # The rows below the column line, one DataFrame row per physical line (blank lines kept
    # so that row i is file line ic + 2 + i); the export never quotes.
    body_lines = lines[ic + 1:]
    width = max((ln.count("\t") + 1 for ln in body_lines), default=0)
    if body_lines and width <= max(used):
        raise InputError(f"{p}: the rows below the TE67 column line have at most {width} cells, but the column "
                         f"line puts {names[max(used)]!r} in column {max(used) + 1}; is the export cut short?")
    frame = _frame(p, "\n".join(body_lines), sep="\t", decimal=",", header=None, usecols=used,
                   skip_blank_lines=False, quoting=csv.QUOTE_NONE)
    if len(frame) != len(body_lines):
        raise InputError(f"{p}: the TE67 table has {len(frame)} rows for {len(body_lines)} lines; "
                         "is it a TE67 export?")
    blank = np.array([not ln.strip() for ln in body_lines], bool)
    # A data row has a number in its Distance cell; anything else (the "Test completed"
    # line) is footer, kept in meta.
    dist_cells = frame[index["distance"]]
    if pd.api.types.is_numeric_dtype(dist_cells.dtype):
        has_distance = dist_cells.notna().to_numpy()
    else:
        has_distance = dist_cells.astype("string").str.contains(r"\d", regex=True).fillna(False).to_numpy(bool)
    is_row = ~blank & has_distance
    footer = [ln.strip() for ln, f in zip(body_lines, ~blank & ~has_distance) if f]
    rows = frame[is_row]
    line_no = np.flatnonzero(is_row) + ic + 2
    a = np.empty((len(rows), len(used)))
    for m, j in enumerate(used):
        vals, bad = _to_numbers(rows[j], decimal_comma=True)
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise InputError(f"{p}: line {line_no[k]}, column {names[j]!r}: {str(rows[j].iloc[k]).strip()!r} "
                             "is not a number")
        a[:, m] = vals
    if a.shape[0] < 3:
        raise InputError(f"{p}: TE67 export has {a.shape[0]} data rows; at least 3 are needed")
    n_raw = a.shape[0]
    pos = {j: m for m, j in enumerate(used)}

    def col(n):
        return a[:, pos[index[n]]] if n in index else None

    meta = {"header": header, "n_rows_raw": n_raw, "footer": footer}
    for n, js in dups.items():
        same = np.allclose(a[:, pos[js[0]]], a[:, pos[js[1]]], equal_nan=True)
        meta[f"duplicate_column:{n}"] = "identical" if same else "different"
        if not same:
            warnings.append(f"the {len(js)} '{n}' columns differ; the first is used")
    keep = np.ones(n_raw, bool)
    step = col("this step")
    if step is not None and np.any(np.isfinite(step)):
        vals, counts = np.unique(step[np.isfinite(step)], return_counts=True)
        main = vals[np.argmax(counts)]
        other = np.isfinite(step) & (step != main)
        if other.any():
            warnings.append(f"dropped {int(other.sum())} row(s) of step(s) "
                            f"{', '.join(f'{x:g}' for x in np.unique(step[other]))}; only the main sliding "
                            f"step {main:g} ({int(counts.max())} rows) is used")
            keep &= ~other
        meta["step"] = float(main)
    s_m, disp, vel_ms, load = col("distance"), col("displacement"), col("sliding velocity"), col("load")
    finite = np.isfinite(s_m) & np.isfinite(disp) & np.isfinite(vel_ms)
    if (keep & ~finite).any():
        warnings.append(f"dropped {int((keep & ~finite).sum())} row(s) with missing distance, displacement or velocity")
        keep &= finite
    idx = np.flatnonzero(keep)
    if idx.size < 3:
        raise InputError(f"{p}: fewer than 3 usable rows in the sliding step")
    moving = vel_ms[idx] > 0
    if not moving.any():
        raise InputError(f"{p}: the sliding velocity is 0 in every row; nothing slid")
    first = int(np.argmax(moving))
    if first > 0:
        ref = float(np.median(disp[idx[:first]]))
        warnings.append(f"{first} row(s) before sliding starts (velocity 0) set the reference pin position "
                        f"{ref:g} um (median) and are dropped")
    else:
        ref = float(disp[idx[0]])
    idx = idx[first:]
    # The revolution counter occasionally steps back by one count (seen in a 100 N export:
    # 25.711 -> 25.573 -> 25.987 m). Rows below the running maximum are dropped, said, and
    # a counter that goes back often is refused rather than repaired.
    sm = s_m[idx]
    back = np.concatenate([[False], sm[1:] < np.maximum.accumulate(sm)[:-1]])
    if back.any():
        if back.mean() > 0.01:
            raise InputError(f"{p}: the distance goes back in {int(back.sum())} of {idx.size} rows; "
                             "is the Distance column really the cumulative sliding distance?")
        k = int(np.flatnonzero(back)[0])
        warnings.append(f"dropped {int(back.sum())} row(s) where the distance counter went back "
                        f"(first: {sm[k - 1]:g} -> {sm[k]:g} m at test time row {idx[k] + 1})")
        idx = idx[~back]
    s_mm = s_m[idx] * 1000.0
    wear = (ref - disp[idx]) * 1e-3  # position falls as the pin wears; um -> mm
    # The origin (s=0, wear=0) is what the reference means; put it in as the first point.
    if s_mm[0] > 0:
        s_mm = np.concatenate([[0.0], s_mm])
        wear = np.concatenate([[0.0], wear])
        pad = True
    else:
        pad = False
    _check_distance(p, s_mm)

    def per_point(c):
        v = c[idx]
        return np.concatenate([[v[0]], v]) if pad else v

    vel = per_point(vel_ms) * 1000.0
    if pad:
        vel[0] = 0.0  # at the origin the disc is at rest
    loads = load[idx][np.isfinite(load[idx])]
    load_n = _single_load(p, loads, warnings) if loads.size else None
    fr = col("friction coefficient")
    friction = per_point(fr) if fr is not None else None
    if friction is not None and pad:
        friction[0] = friction[1]
    rad = col("radius")
    track = float(np.median(rad[idx][np.isfinite(rad[idx])])) if rad is not None and np.isfinite(rad[idx]).any() else None
    stopped = np.flatnonzero(vel_ms[idx][1:] <= 0)
    if stopped.size:
        warnings.append(f"the disc stood still in {stopped.size} row(s) during the test (kept; they add no distance)")
    name = header.get("test 2") or next((v for k, v in header.items() if k.lower().startswith("test ")
                                         and "started" not in k.lower()), None)
    if name and name.strip().lower() != p.stem.lower():
        warnings.append(f"the header names test {name!r} but the file is {p.name!r}; check which test this is")
    meta["reference_displacement_um"] = ref
    test = WearTest(s_mm, wear, load_n, vel, friction, str(p), "te67", track, warnings, meta)
    _noise_and_drift_warnings(test)
    return test


# --------------------------------------------------------------------------- checks shared by both
def _moving_median(x: np.ndarray, half: int) -> np.ndarray:
    from scipy.ndimage import median_filter

    return median_filter(x, size=2 * half + 1, mode="nearest")


def _noise_and_drift_warnings(test: WearTest) -> None:
    """Negative wear, noise level and pin rises (drift), stated in test.warnings and test.meta."""
    w, s = test.wear_mm, test.distance_mm
    n = w.size
    neg = w < 0
    frac = float(neg.mean())
    if frac > NEGATIVE_WEAR_WARN_FRACTION:
        i = int(np.argmin(w))
        test.warnings.append(f"wear is negative in {100 * frac:.0f} % of points (min {w[i] * 1e3:.3g} um at "
                             f"s = {s[i] / 1e3:.4g} m): thermal expansion or sensor drift?")
    if n < 15:
        return
    half = max(3, min(25, n // 50))
    smooth = _moving_median(w, half)
    resid = w - smooth
    # Robust noise scale: 1.4826 * MAD of the residual about the running median.
    sigma = float(1.4826 * np.median(np.abs(resid - np.median(resid))))
    test.meta["noise_um"] = sigma * 1e3
    runmax = np.maximum.accumulate(smooth)
    drop = runmax - smooth
    j = int(np.argmax(drop))
    if drop[j] > max(DRIFT_SIGMAS * sigma, DRIFT_MIN_UM * 1e-3):
        i = int(np.flatnonzero(smooth[: j + 1] == runmax[j])[0])
        test.warnings.append(f"the pin rises by {drop[j] * 1e3:.3g} um between s = {s[i] / 1e3:.4g} m and "
                             f"s = {s[j] / 1e3:.4g} m (wear going back: thermal expansion, debris or drift)")
        test.meta["max_rise_um"] = float(drop[j] * 1e3)
    if smooth[-1] > 0 and sigma > 0.25 * smooth[-1]:
        test.warnings.append(f"noise ({sigma * 1e3:.3g} um) is more than 25 % of the final wear "
                             f"({smooth[-1] * 1e3:.3g} um); kD will be poorly determined")
    if smooth[-1] <= 0:
        test.warnings.append(f"the final wear is not positive ({smooth[-1] * 1e3:.3g} um, smoothed): the pin "
                             "did not measurably wear or the drift dominates")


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
        raise InputError(f"trim_run_in must be metres (e.g. 20 or 20m) or a percentage of the distance "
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
        raise InputError(f"trim_run_in {value}: fewer than 3 points remain after {cut_mm / 1e3:g} m "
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
