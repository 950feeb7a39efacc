"""Reading a test-data table safely: the file-kind and size guard, the shape limits scanned from
the raw bytes before anything is parsed (``MAX_TEST_*``), the decoding, and pandas' parser with
its failures as one line naming the file. Used by the CSV and TE67 readers.
"""
from __future__ import annotations

import csv
import io
import re
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from lifepredict.errors import InputError

if TYPE_CHECKING:
    import pandas as pd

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


# --------------------------------------------------------------------------- text and cells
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
