"""Readers: TE67 export parsing (against an independent line count of the raw file) and CSV."""
import re

import numpy as np
import pytest

from lifepredict.errors import InputError
from lifepredict.calibration.readers import (WearTest, detect_format, parse_trim, read_csv_test, read_te67, read_test,
                                  trim_run_in, write_csv_test)

from datapaths import TE67_DIR

DATA = TE67_DIR
F60 = DATA / "PPS+30PTFE_60N_200RPM_30MINS_1.tsv"
TIME_ROW = re.compile(r"^\t\d\d:\d\d:\d\d\t")


def _raw_rows(path):
    """Independent count: data lines start with a tab and hh:mm:ss; split by step and velocity."""
    rows = [ln.split("\t") for ln in path.read_text(encoding="latin-1").splitlines() if TIME_ROW.match(ln)]
    step = np.array([float(r[2]) for r in rows])
    vel = np.array([float(r[5].replace(",", ".")) for r in rows])
    return rows, step, vel


def test_te67_rows_load_radius_velocity():
    rows, step, vel = _raw_rows(F60)
    t = read_test(F60)
    assert t.format == "te67"
    # Kept: rows of step 2 that move, plus the origin point (s=0, wear=0) that the
    # stationary rows define. This file has no distance-counter glitch.
    moving_main = int(((step == 2) & (vel > 0)).sum())
    assert t.n_points == moving_main + 1
    assert t.distance_mm[0] == 0.0 and t.wear_mm[0] == 0.0
    assert t.load_n == pytest.approx(59.841, abs=1e-9)   # the recorded value, to the digit
    assert t.track_radius_mm == 14.0
    lo, hi = t.velocity_range_mm_s()
    assert 145.0 <= lo <= hi <= 155.0                      # 0.150 m/s = 150 mm/s while sliding
    # Distance: last kept row is the last step-2 row: 541.246 m in the raw file.
    assert t.distance_mm[-1] == pytest.approx(541246.0)
    # Wear = reference - displacement: reference 3743.5 um (median of 3742, 3745), last
    # step-2 displacement 3671 um -> 72.5 um.
    assert t.wear_mm[-1] == pytest.approx((3743.5 - 3671) * 1e-3)
    assert np.median(t.wear_mm) > 0
    text = " ".join(t.warnings)
    assert "step(s) 3" in text and "before sliding starts" in text
    # This file's header names another test (PPS+15PTFE...): the reader must say so.
    assert "header names test 'PPS+15PTFE_60N_200RPM_30MINS_1'" in text
    assert t.meta["duplicate_column:friction force"] == "identical"
    assert t.friction is not None and t.friction.shape == t.distance_mm.shape


def test_te67_negative_wear_and_drift_are_reported():
    t = read_te67(DATA / "PPS+30PTFE_60N_200RPM_30MINS_2.tsv")
    neg = float((t.wear_mm < 0).mean())
    assert neg > 0.2   # independent of the warning text: a third of the points are negative
    text = " ".join(t.warnings)
    assert f"wear is negative in {100 * neg:.0f} % of points" in text
    assert "the pin rises by" in text


def test_te67_distance_counter_glitch_dropped_visibly():
    f = DATA / "PPS+30PTFE_100N_200RPM_30MINS_1.tsv"
    rows, step, vel = _raw_rows(f)
    t = read_test(f)
    assert np.all(np.diff(t.distance_mm) >= 0)
    assert t.n_points == int(((step == 2) & (vel > 0)).sum()) + 1 - 1   # one glitch row dropped
    assert any("distance counter went back" in w for w in t.warnings)
    assert t.load_n == pytest.approx(98.1) and t.track_radius_mm == 22.0


def test_csv_round_trip_and_units(tmp_path):
    s = np.linspace(0, 1e5, 50)
    w = 3e-9 * s + 1e-4 * np.sin(s / 1e4)
    t = WearTest(s, w, 2.5, np.full(50, 400.0), np.full(50, 0.5))
    p = tmp_path / "a.csv"
    write_csv_test(t, p)
    u = read_csv_test(p)
    assert np.array_equal(u.distance_mm, s) and np.array_equal(u.wear_mm, w)
    assert u.load_n == 2.5 and np.array_equal(u.velocity_mm_s, t.velocity_mm_s)
    assert np.array_equal(u.friction, t.friction)
    # metres and micrometres convert to mm
    q = tmp_path / "b.csv"
    q.write_text("# comment line\ndistance_m,wear_um\n0,0\n1.5,2\n3,4\n", encoding="utf-8")
    v = read_test(q)
    assert np.allclose(v.distance_mm, [0, 1500, 3000]) and np.allclose(v.wear_mm, [0, 0.002, 0.004])
    assert detect_format(q.read_text()) == "csv"


@pytest.mark.parametrize("content, message", [
    ("", "empty"),
    ("distance_mm,depth\n0,0\n1,1\n2,2\n", "missing column wear_mm or wear_um"),
    ("distance_mm,wear_mm\n0,0\n1,abc\n2,2\n", "'abc' is not a number"),
    ("distance_mm,wear_mm\n0,0\n1,nan\n2,2\n", "NaN"),
    ("distance_mm,wear_mm\n0,0\n2,1\n1,2\n", "not monotone"),
    ("distance_mm,wear_mm\n0,3\n1,2\n2,1\n3,0\n", "wear decreases as distance increases"),
    ("distance_mm,wear_mm\n0,0\n1,1\n", "at least 3 data rows"),
    ("distance_mm,distance_m,wear_mm\n0,0,0\n1,1,1\n2,2,2\n", "both give distance_mm"),
    ("distance_mm,wear_mm,load_n\n0,0,1\n1,1,-1\n2,2,1\n", "load_n must be > 0"),
    ("distance_mm,wear_mm\n-1,0\n1,1\n2,2\n", "distance is negative"),
    ("distance_mm,wear_mm\n0,1\n1,1\n2,1\n", "wear is constant"),
])
def test_csv_malformed(tmp_path, content, message):
    p = tmp_path / "bad.csv"
    p.write_text(content, encoding="utf-8")
    with pytest.raises(InputError, match=re.escape(message)):
        read_test(p, "csv")


def test_detect_and_format_errors(tmp_path):
    p = tmp_path / "x.txt"
    p.write_text("hello world\n1 2 3\n", encoding="utf-8")
    with pytest.raises(InputError, match="cannot tell the file format"):
        read_test(p)
    with pytest.raises(InputError, match="unknown format 'xls'"):
        read_test(F60, "xls")
    b = tmp_path / "bin.dat"
    b.write_bytes(b"\x00\x01\x02" * 100)
    with pytest.raises(InputError, match="binary"):
        read_test(b)
    with pytest.raises(InputError, match="no TE67 column line"):
        read_test(tmp_path / "x.txt", "te67")


def test_trim_run_in():
    t = read_test(F60)
    assert parse_trim("20") == ("m", 20.0) and parse_trim("20m") == ("m", 20.0)
    assert parse_trim("10%") == ("fraction", 0.1)
    u = trim_run_in(t, "20")
    i0 = int(np.argmax(t.distance_mm >= 20000.0))
    assert u.n_points == t.n_points - i0
    assert u.distance_mm[0] == 0.0 and u.wear_mm[0] == 0.0
    assert u.wear_mm[-1] == pytest.approx(t.wear_mm[-1] - t.wear_mm[i0])
    assert any("run-in trimmed" in w for w in u.warnings)
    v = trim_run_in(t, "50%")
    assert v.distance_mm[-1] == pytest.approx(t.distance_mm[-1] - t.distance_mm[t.distance_mm >= 0.5 * t.distance_mm[-1]][0])
    for bad in ("-3", "abc", "150%"):
        with pytest.raises(InputError, match="trim_run_in"):
            parse_trim(bad)
    with pytest.raises(InputError, match="fewer than 3 points"):
        trim_run_in(t, "5000")


def _bad_files(tmp_path):
    """Files that are not wear tables: each must give one InputError line naming the file."""
    header = "distance_mm,wear_mm\n0,0\n1,1\n2,2\n"
    te67_head = (F60.read_bytes().split(b"\r\n"))
    files = {
        "binary": b"\x00\x01\x02" * 100,
        "binary_without_nul": bytes(range(1, 256)) * 8,
        "utf16": header.encode("utf-16"),
        "utf16_te67": F60.read_text(encoding="latin-1").encode("utf-16"),
        "header_then_binary": b"distance_mm,wear_mm\n" + bytes(range(1, 256)) * 4,
        "te67_header_then_binary": b"\r\n".join(te67_head[:20]) + b"\r\n" + bytes(range(1, 256)) * 4,
        "nul_late": b"distance_mm,wear_mm\n0,0\n" + b"1,1\n" * 3000 + b"\x00",
        "empty": b"",
        "blank": b" \r\n\n\t\n",
        "unbalanced_quote": b'distance_mm,wear_mm\n0,0\n"1,1\n2,2\n3,3\n',
    }
    out = {}
    for name, data in files.items():
        p = tmp_path / f"{name}.csv"
        p.write_bytes(data)
        out[name] = p
    d = tmp_path / "a_directory.csv"
    d.mkdir()
    out["directory"] = d
    out["missing"] = tmp_path / "no_such_file.csv"
    return out


@pytest.mark.parametrize("fmt", [None, "csv", "te67"])
def test_bad_files_are_one_line_input_errors(tmp_path, fmt):
    for name, p in _bad_files(tmp_path).items():
        with pytest.raises(InputError) as exc:
            read_test(p, fmt)
        msg = str(exc.value)
        assert p.name in msg and "\n" not in msg, (name, msg)
        if name.startswith("utf16"):
            assert "UTF-16" in msg
        if "binary" in name or name == "nul_late":
            assert "binary" in msg, (name, msg)


def test_bad_files_through_the_cli_exit_2_with_one_line(tmp_path, capsys):
    from lifepredict.cli import main

    for name, p in _bad_files(tmp_path).items():
        code = main(["fit", str(p), "--load", "1", "--radius", "1", "--pin-material", "si3n4",
                     "--disc-material", "si3n4"])
        err = capsys.readouterr().err.strip()
        assert code == 2, (name, err)
        assert len(err.splitlines()) == 1 and p.name in err and "Traceback" not in err, (name, err)


def test_te67_rows_are_the_raw_files_rows_for_every_export():
    """Every vendored export: kept rows = the raw main-step moving rows (+ origin, - counter glitches)."""
    for f in sorted(DATA.glob("*.tsv")):
        rows, step, vel = _raw_rows(f)
        t = read_te67(f)
        main = np.bincount(step.astype(int)).argmax()
        dropped = sum(int(m) for w in t.warnings for m in re.findall(r"dropped (\d+) row\(s\) where the distance", w))
        assert t.n_points == int(((step == main) & (vel > 0)).sum()) + 1 - dropped, f.name
        raw_s = np.array([float(r[13].replace(",", ".")) for r in rows])[(step == main) & (vel > 0)]
        assert t.distance_mm[-1] == pytest.approx(raw_s.max() * 1e3), f.name


def test_te67_damaged_exports_name_the_line_or_the_cause(tmp_path):
    lines = F60.read_bytes().split(b"\r\n")
    ic = next(i for i, ln in enumerate(lines) if b"Displacement" in ln)
    row = lines[ic + 5].split(b"\t")
    row[16] = b"3x9"  # the Displacement cell of file line ic + 6 (1-based)
    junk = tmp_path / "junk.tsv"
    junk.write_bytes(b"\r\n".join(lines[:ic + 5] + [b"\t".join(row)] + lines[ic + 6:]))
    with pytest.raises(InputError, match=rf"line {ic + 6}, column 'displacement': '3x9' is not a number"):
        read_te67(junk)
    cut = tmp_path / "cut.tsv"
    cut.write_bytes(b"\r\n".join(lines[:ic + 1] + [b"\t".join(ln.split(b"\t")[:5]) for ln in lines[ic + 1:]]))
    with pytest.raises(InputError, match="at most 5 cells.*cut short"):
        read_te67(cut)
    head = tmp_path / "head.tsv"
    head.write_bytes(b"\r\n".join(lines[:ic + 1]))
    with pytest.raises(InputError, match="no data rows|at least 3"):
        read_te67(head)
