"""The TE67 tribometer export (``tests/data/te67-pps-ptfe/README.md``, docs/calibration.md):
the column line, the sliding step, the reference pin position, wear = reference - displacement.
"""
from __future__ import annotations

import csv
import re
from pathlib import Path

import numpy as np

from lifepredict.errors import InputError
from lifepredict.calibration.table_text import _check_header_width, _frame, _lines, _read_text, _to_numbers
from lifepredict.calibration.wear_test import WearTest, _check_distance, _noise_and_drift_warnings, _single_load


def _norm_te67(name: str) -> str:
    """'Sliding Velocity (m/s)' -> 'sliding velocity' (units in parentheses are dropped)."""
    return re.sub(r"\s*\(.*?\)\s*", " ", name).strip().lower()


def _te67_column_line(lines: list[str]) -> int | None:
    """Index of the TE67 column line (tab separated, names Distance and Displacement)."""
    for i, line in enumerate(lines[:200]):
        if "\t" not in line:
            continue
        names = {_norm_te67(c) for c in line.split("\t")}
        if {"distance", "displacement"} <= names:
            return i
    return None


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


#: the numeric columns a fit uses (Time is hh:mm:ss text and is not parsed)
_TE67_NEEDED = ("distance", "displacement", "sliding velocity", "load")
_TE67_WANTED = _TE67_NEEDED + ("this step", "radius", "friction coefficient", "friction force")


def _parse_te67(p: Path, text: str) -> WearTest:
    """The steps: the column line and header block, the numeric rows, the rows of the sliding
    step (reference position, counter steps back), the wear curve."""
    lines = _lines(text)
    ic, names, header, index, dups = _te67_columns(p, lines)
    warnings: list[str] = []
    cols, meta = _te67_numbers(p, lines, ic, names, index, dups, warnings)
    meta = {"header": header, **meta}
    idx, ref = _te67_sliding_rows(p, cols, warnings, meta)
    s_m, disp, vel_ms, load = cols["distance"], cols["displacement"], cols["sliding velocity"], cols["load"]
    s_mm = s_m[idx] * 1000.0
    wear = (ref - disp[idx]) * 1e-3  # position falls as the pin wears; um -> mm
    # The origin (s=0, wear=0) is what the reference means; put it in as the first point.
    pad = bool(s_mm[0] > 0)
    if pad:
        s_mm = np.concatenate([[0.0], s_mm])
        wear = np.concatenate([[0.0], wear])
    _check_distance(p, s_mm)

    def per_point(c):
        v = c[idx]
        return np.concatenate([[v[0]], v]) if pad else v

    vel = per_point(vel_ms) * 1000.0
    if pad:
        vel[0] = 0.0  # at the origin the disc is at rest
    loads = load[idx][np.isfinite(load[idx])]
    load_n = _single_load(p, loads, warnings) if loads.size else None
    fr = cols.get("friction coefficient")
    friction = per_point(fr) if fr is not None else None
    if friction is not None and pad:
        friction[0] = friction[1]
    rad = cols.get("radius")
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


def _te67_columns(p: Path, lines: list):
    """(column line index, normalised names, header block {key: value}, {name: first column},
    {name: its columns} of names that occur more than once: the export has two "Friction Force")."""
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
    index: dict[str, int] = {}
    dups: dict[str, list[int]] = {}
    for j, n in enumerate(names):
        if not n:
            continue
        if n in index:
            dups.setdefault(n, [index[n]]).append(j)
        else:
            index[n] = j
    missing = [n for n in _TE67_NEEDED if n not in index]
    if missing:
        raise InputError(f"{p}: TE67 column line lacks {', '.join(missing)}")
    return ic, names, header, index, dups


def _te67_numbers(p: Path, lines: list, ic: int, names: list, index: dict, dups: dict, warnings: list):
    """({name: values of the data rows} of the wanted columns, meta): rows below the column line
    with a number in their Distance cell (anything else, the "Test completed" line, is footer)."""
    import pandas as pd  # here, not at module level: importing WearTest stays cheap
    used = sorted({index[n] for n in _TE67_WANTED if n in index} | {j for js in dups.values() for j in js})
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
    pos = {j: m for m, j in enumerate(used)}
    meta = {"n_rows_raw": a.shape[0], "footer": footer}
    for n, js in dups.items():
        same = np.allclose(a[:, pos[js[0]]], a[:, pos[js[1]]], equal_nan=True)
        meta[f"duplicate_column:{n}"] = "identical" if same else "different"
        if not same:
            warnings.append(f"the {len(js)} '{n}' columns differ; the first is used")
    return {n: a[:, pos[index[n]]] for n in _TE67_WANTED if n in index}, meta


def _te67_sliding_rows(p: Path, cols: dict, warnings: list, meta: dict):
    """(row indices of the wear curve, reference pin position [um]): the main step's rows with
    distance, displacement and velocity; the rows before sliding starts set the reference and are
    dropped; rows where the revolution counter stepped back are dropped (each said in warnings)."""
    n_raw = cols["distance"].size
    keep = np.ones(n_raw, bool)
    step = cols.get("this step")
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
    s_m, disp, vel_ms = cols["distance"], cols["displacement"], cols["sliding velocity"]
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
    return idx, ref
