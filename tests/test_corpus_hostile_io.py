"""Hostile input files and flag values: damaged models, mistyped calibration blocks, oversized
tables, negative numbers, units mistakes, and the tool reading its own output.

Every hostile case must pass the corpus contract of tests/test_corpus_malformed.py (``_check``:
exit 2, ONE stderr line starting with ``lifepredict``, no traceback, no numpy warning, no
leftover file) within 10 s; the oversized-file cases also within ~300 MB of traced memory
(tracemalloc: numpy and pandas report their buffers to it), i.e. they are refused BEFORE parsing.
"""
from __future__ import annotations

import io
import json
import os
import time
import tracemalloc
import zipfile
from pathlib import Path

import numpy as np
import pytest

from test_corpus_malformed import (BASES, CAL, MAT, PREDICT, REPORT_KD, SCENE, Case, _check, _mutate_toml,
                                   run_in_process)

ROOT = Path(__file__).resolve().parents[1]
WEAR_MODEL = ROOT / "surrogate" / "data" / "default_surrogate.skops"
GEAR_MODEL = ROOT / "lifepredict" / "data" / "gear_surrogate.skops"
MAX_SECONDS = 10.0
MAX_TRACED_MB = 300.0


def _timed_check(case, tmp, memory=False):
    if memory:
        tracemalloc.start()
    t0 = time.perf_counter()
    try:
        _check(case, tmp, run_in_process)
    finally:
        dt = time.perf_counter() - t0
        peak = tracemalloc.get_traced_memory()[1] / 2**20 if memory else 0.0
        if memory:
            tracemalloc.stop()
    assert dt < MAX_SECONDS, f"{case.id}: {dt:.1f} s"
    assert peak < MAX_TRACED_MB, f"{case.id}: {peak:.0f} MB traced"


# ------------------------------------------------------------------ 1. damaged model files
def _flip(data: bytes, at: float, n: int = 64) -> bytes:
    b = bytearray(data)
    i = int(len(b) * at)
    for k in range(i, min(i + n, len(b))):
        b[k] ^= 0xFF
    return bytes(b)


def _npy_claims_huge(data: bytes) -> bytes:
    """The model zip with its largest array member replaced by a .npy whose header claims 10^12
    float64 (8 TB) over 16 bytes of data: the reader must not allocate before it notices."""
    src = zipfile.ZipFile(io.BytesIO(data))
    big = max((i for i in src.infolist() if i.filename.endswith(".npy")), key=lambda i: i.file_size)
    hdr = io.BytesIO()
    np.lib.format.write_array_header_1_0(hdr, {"descr": "<f8", "fortran_order": False, "shape": (10**12,)})
    fake = hdr.getvalue()
    assert fake.startswith(b"\x93NUMPY")
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as dst:
        for info in src.infolist():
            body = (fake + b"\0" * 16) if info.filename == big.filename else src.read(info)
            dst.writestr(info.filename, body)
    return out.getvalue()


def _schema_not_json(data: bytes) -> bytes:
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as dst:
        dst.writestr("schema.json", "{ not json")
    return out.getvalue()


def _model_cases():
    out = []
    predict = ["surrogate", "predict", "{tmp}/bad.skops", *PREDICT]
    for tag, path in (("wear", WEAR_MODEL), ("gear", GEAR_MODEL)):
        data = path.read_bytes()
        variants = {
            "flip-middle": _flip(data, 0.5), "flip-quarter": _flip(data, 0.25), "flip-end": _flip(data, 0.97),
            "truncated-half": data[: len(data) // 2], "truncated-100": data[:100], "empty": b"",
            "text": b"this is not a model\n", "zeros": b"\0" * 4096, "npy-claims-8TB": _npy_claims_huge(data),
            "schema-not-json": _schema_not_json(data),
        }
        for vid, content in variants.items():
            out.append(Case(f"model-{tag}-{vid}", predict, {"bad.skops": content}))
    out.append(Case("model-build-dir-damaged", ["surrogate", "predict", "{tmp}/m", *PREDICT],
                    {"m/model.skops": _flip(WEAR_MODEL.read_bytes(), 0.5)}))
    return out


# ------------------------------------------------------------------ 2. calibration blocks
CAL_BLOCKS = [("geometry", "sphere"), ("geometry", [1, 2]), ("geometry", 3), ("geometry", True),
              ("geometry", None), ("geometry", {"kind": "cube"}), ("geometry", {"kind": "flat"}),
              ("geometry", {"kind": "sphere", "radius_mm": "x", "ec_mpa": 1e5}),
              ("geometry", {"kind": "flat", "area_mm2": -1}), ("derivation", "text"), ("derivation", [1]),
              ("r2", "high"), ("giwm_steps", 2.5), ("window", [1, 2]), ("sarkar", [0.1, 0.2, 1.0]),
              ("velocity_source", 5), ("kd_ci95", [2e-8, 1.3e-8])]


def _cal_cases():
    base = json.loads(Path(CAL).read_text())
    out = []
    flat_predict = ["surrogate", "predict", "default", "--load", "0.2", "--friction", "0.5", "--track-radius", "3",
                    "--velocity", "400", "--cycles", "20", "--geometry", "flat", "--calibration", "{tmp}/c.json"]
    for key, value in CAL_BLOCKS:
        text = json.dumps({**base, key: value})
        tag = f"{key}={json.dumps(value)[:20]}"
        out.append(Case(f"cal-block-predict-{tag}", flat_predict, {"c.json": text}))
        out.append(Case(f"cal-block-report-{tag}", ["report", SCENE, "--calibration", "{tmp}/c.json", "--out",
                                                    "{tmp}/rep"], {"c.json": text}))
    return out


# ------------------------------------------------------------------ 3.-5., 7.-9. flags and scenes
def _flag_cases():
    build = BASES["surrogate-build"]
    p = BASES["surrogate-predict"]
    fe = BASES["fe-wear"]
    scene = Path(SCENE).read_text()
    m08 = _mutate_toml(scene, "scene", "module_mm", "0.08")
    out = [
        Case("build-seed=-1", build + ["--seed=-1"]), Case("build-seed-space--5", build + ["--seed", "-5"]),
        Case("build-seed-2^40", build + ["--seed", str(2**40)]), Case("build-seed-float", build + ["--seed", "1e3"]),
        Case("fe-wear-log-dir", fe + ["--log", "{tmp}/d"], {"d": None}),
        Case("fe-wear-log=dir", fe + ["--log={tmp}/d"], {"d": None}),
        Case("fe-wear-scene-file-dir", [*fe[:4], "{tmp}/d", *fe[4:]], {"d": None}),
        Case("predict-cycles=1e-300", [x if x != "20" else "1e-300" for x in p]),
        Case("predict-cycles-list-1e-300", [x if x != "20" else "5,1e-300" for x in p]),
        Case("predict-cycles-1e15", [x if x != "20" else "1e15" for x in p]),
        Case("predict-spc-1e-300", [x for x in p if x not in ("--track-radius", "3")] + ["--sliding-per-cycle", "1e-300"]),
        Case("giwm-kd-neg-exp", [*BASES["giwm-pin"][:-4], "--kd", "-8e-9", "--distance", "100"]),
        Case("giwm-load-neg-inf", _sub_value(BASES["giwm-pin"], "--load", "-inf")),
        Case("giwm-radius-neg-nan", _sub_value(BASES["giwm-pin"], "--radius", "-nan")),
        Case("giwm-sarkar-neg-list", BASES["giwm-pin"] + ["--sarkar", "-1,0.1,1"]),
        Case("predict-kd-ratio-abbrev-neg", p + ["--kd-rat", "-0.5"]),
        Case("root-threads-neg", ["--threads", "-1", *BASES["giwm-pin"]]),
        Case("report-kd-ci-reversed", BASES["report"] + ["--kd-ci", "9e-9:7e-9"]),
        Case("report-kd-ci-neg", BASES["report"] + ["--kd-ci", "-1e-9:2e-8"]),
        Case("report-kd-ci-equal", BASES["report"] + ["--kd-ci", "1.35e-8:1.35e-8"]),
        Case("allowable-2mm", ["report", "{tmp}/g.toml", *REPORT_KD, "--out", "{tmp}/rep"],
             {"g.toml": _mutate_toml(m08, "scene", "allowable_wear_mm", "2")}),
        Case("allowable-0.5mm", ["report", "{tmp}/g.toml", *REPORT_KD, "--out", "{tmp}/rep"],
             {"g.toml": _mutate_toml(scene, "scene", "allowable_wear_mm", "0.5")}),
        Case("allowable-0.03mm", ["report", "{tmp}/g.toml", *REPORT_KD, "--out", "{tmp}/rep"],
             {"g.toml": _mutate_toml(scene, "scene", "allowable_wear_mm", "0.03")}),
    ]
    return out


def _sub_value(argv, flag, value):
    a = list(argv)
    a[a.index(flag) + 1] = value
    return a


# ------------------------------------------------------------------ 6. oversized files
HEADER = "distance_mm,wear_mm,load_n,velocity_mm_s\n"
FIT = ["fit", "{tmp}/big.csv", "--flat-pin-area", "1"]
TE67_HEAD = "Test 1\tx\r\nDistance (m)\tDisplacement (um)\tSliding Velocity (m/s)\tLoad (N)\r\n"


def _write(path: Path, kind: str) -> None:
    """Write one oversized shape at ``path`` (sparse where the size is the point: no disk cost)."""
    if kind == "2M-columns":                       # the 4 MB header that ran 238 s and 8 GB
        path.write_text(",".join(["distance_mm", "wear_mm"] + ["c"] * 2_000_000) + "\n0,0\n1,1\n2,2\n")
    elif kind == "300-columns":                    # short enough a line, too many columns
        path.write_text(",".join(["distance_mm", "wear_mm"] + [f"c{i}" for i in range(300)]) + "\n0,0\n1,1\n2,2\n")
    elif kind == "1e8-rows-by-size":               # 10^8 rows of '0,0\n' claimed by its 400 MB size
        with open(path, "wb") as f:
            f.write(HEADER.encode() + b"0,0,1,10\n" * 1000)
            f.truncate(400 * 2**20)
    elif kind == "sparse-200MB":                   # below the size limit; NULs after the header
        with open(path, "wb") as f:
            f.write(HEADER.encode() + b"0,0,1,10\n1,1,1,10\n")
            f.truncate(200 * 2**20)
    elif kind == "enormous-line":                  # 8 MB without a line break after the header
        path.write_bytes(HEADER.encode() + b"1" * (8 * 2**20) + b"\n")
    elif kind == "header-is-enormous-line":
        path.write_bytes(b"distance_mm,wear_mm," + b"x" * (2 * 2**20) + b"\n0,0\n")
    elif kind == "6M-rows":                        # more rows than a tribometer records, 12 MB
        path.write_bytes(b"distance_mm\n" + b"0\n" * 6_000_000)
    elif kind == "cells":                          # few rows, each 60 000 empty cells: 5.4e7 cells
        path.write_bytes(HEADER.encode() + (b"0,0,1,10" + b"," * 60_000 + b"\n") * 900)
    elif kind == "te67-300-columns":
        path.write_text("Test 1\tx\r\n" + "\t".join(["Distance (m)", "Displacement (um)", "Sliding Velocity (m/s)",
                                                     "Load (N)"] + [f"c{i}" for i in range(300)]) + "\r\n1\t2\t3\t4\r\n")
    elif kind == "te67-sparse":
        with open(path, "wb") as f:
            f.write(TE67_HEAD.encode())
            f.truncate(100 * 2**20)
    elif kind == "te67-enormous-line":
        path.write_bytes(TE67_HEAD.encode() + b"1\t" * (2**20) + b"\r\n")
    elif kind == "fifo":
        os.mkfifo(path)
    else:
        raise AssertionError(kind)


BIG_TABLES = ["2M-columns", "300-columns", "1e8-rows-by-size", "sparse-200MB", "enormous-line",
              "header-is-enormous-line", "6M-rows", "cells", "te67-300-columns", "te67-sparse", "te67-enormous-line",
              "fifo"]


def _big_text_files():
    """(id, argv, file name, writer) for oversized scene / calibration / model files."""
    pad = "#" + "x" * 1000 + "\n"
    scene = Path(SCENE).read_text()
    cal = Path(CAL).read_text()

    def padded_scene(p):
        p.write_text(pad * 2100 + scene)

    def padded_cal(p):
        p.write_text(cal[:-2] + ', "derivation2": "' + "x" * (2 * 2**20) + '"}')

    def sparse(n):
        def w(p):
            with open(p, "wb") as f:
                f.truncate(n)
        return w

    return [
        ("scene-2MB", ["report", "{tmp}/big", *REPORT_KD, "--out", "{tmp}/rep"], padded_scene),
        ("scene-sparse-200MB", ["report", "{tmp}/big", *REPORT_KD, "--out", "{tmp}/rep"], sparse(200 * 2**20)),
        ("wear-scene-2MB", [*BASES["fe-wear"][:4], "{tmp}/big", *BASES["fe-wear"][4:]], padded_scene),
        ("cal-2MB", ["report", SCENE, "--calibration", "{tmp}/big", "--out", "{tmp}/rep"], padded_cal),
        ("cal-sparse-200MB", ["surrogate", "predict", "default", *PREDICT[:-2], "--calibration", "{tmp}/big"],
         sparse(200 * 2**20)),
        ("model-sparse-300MB", ["surrogate", "predict", "{tmp}/big", *PREDICT], sparse(300 * 2**20)),
    ]


def _zip_bomb(p: Path) -> None:
    """A 300 KB zip whose one member inflates to 300 MB (the directory says so)."""
    with zipfile.ZipFile(p, "w", zipfile.ZIP_DEFLATED) as z, z.open("schema.json", "w", force_zip64=True) as f:
        chunk = b"\0" * 2**20
        for _ in range(300):
            f.write(chunk)


HOSTILE = _model_cases() + _cal_cases() + _flag_cases()


@pytest.mark.parametrize("case", HOSTILE, ids=[c.id for c in HOSTILE])
def test_hostile_in_process(case, tmp_path):
    _timed_check(case, tmp_path)


@pytest.mark.parametrize("kind", BIG_TABLES)
@pytest.mark.parametrize("fmt", [None, "csv", "te67"])
def test_oversized_tables_refused_before_parsing(kind, fmt, tmp_path):
    _write(tmp_path / "big.csv", kind)
    argv = FIT + (["--format", fmt] if fmt else [])
    _timed_check(Case(f"big-{kind}-{fmt}", argv), tmp_path, memory=True)


@pytest.mark.parametrize("cid, argv, writer", _big_text_files(), ids=[t[0] for t in _big_text_files()])
def test_oversized_text_files_refused(cid, argv, writer, tmp_path):
    writer(tmp_path / "big")
    _timed_check(Case(cid, argv), tmp_path, memory=True)


def test_zip_bomb_model_refused(tmp_path):
    _zip_bomb(tmp_path / "bomb.skops")
    _timed_check(Case("zip-bomb", ["surrogate", "predict", "{tmp}/bomb.skops", *PREDICT]), tmp_path, memory=True)


def test_device_as_calibration_refused(tmp_path):
    _timed_check(Case("dev-zero-cal", ["report", SCENE, "--calibration", "/dev/zero", "--out", "{tmp}/rep"]),
                 tmp_path, memory=True)


def test_corpus_size():
    n = len(HOSTILE) + len(BIG_TABLES) * 3 + len(_big_text_files()) + 2
    assert n >= 40, n


# ------------------------------------------------------------------ the messages say what is wrong
def _stderr(argv, tmp_path, files=None):
    case = Case("msg", argv, files or {})
    from test_corpus_malformed import _prepare

    code, err, tb = run_in_process(_prepare(case, tmp_path))
    assert code == 2 and not tb, err + tb
    return err.strip()


def test_damaged_model_message_names_the_file(tmp_path):
    err = _stderr(["surrogate", "predict", "{tmp}/m.skops", *PREDICT], tmp_path,
                  {"m.skops": _flip(WEAR_MODEL.read_bytes(), 0.5)})
    assert "m.skops" in err and "damaged" in err


def test_calibration_block_message_names_the_key(tmp_path):
    text = json.dumps({**json.loads(Path(CAL).read_text()), "geometry": "sphere"})
    err = _stderr(["report", SCENE, "--calibration", "{tmp}/c.json", "--out", "{tmp}/rep"], tmp_path, {"c.json": text})
    assert "c.json.geometry must be a table" in err


def test_seed_message(tmp_path):
    err = _stderr(BASES["surrogate-build"] + ["--seed=-1"], tmp_path)
    assert "--seed must be an integer >= 0" in err


def test_tiny_cycles_one_line_naming_cycles(tmp_path):
    err = _stderr([x if x != "20" else "1e-300" for x in BASES["surrogate-predict"]], tmp_path)
    assert err.count("\n") == 0 and "--cycles 1e-300" in err and "warning" not in err


def test_kd_ci_order_named(tmp_path):
    err = _stderr(BASES["report"] + ["--kd-ci", "9e-9:7e-9"], tmp_path)
    assert err.endswith("--kd-ci LO:HI must have LO < HI, got 9e-09:7e-09"), err


def test_allowable_wear_units_mistake_named(tmp_path):
    scene = _mutate_toml(_mutate_toml(Path(SCENE).read_text(), "scene", "module_mm", "0.08"),
                         "scene", "allowable_wear_mm", "2")
    err = _stderr(["report", "{tmp}/g.toml", *REPORT_KD, "--out", "{tmp}/rep"], tmp_path, {"g.toml": scene})
    assert "scene.allowable_wear_mm = 2 mm is 25x the module 0.08 mm" in err
    assert "did you mean 2 um = 0.002 mm?" in err and "pin" not in err


def test_too_many_columns_message(tmp_path):
    _write(tmp_path / "big.csv", "300-columns")
    err = _stderr(FIT, tmp_path)
    assert "302 columns" in err and "big.csv" in err


# ------------------------------------------------------------------ 7. negative numbers are values
@pytest.mark.parametrize("value, words", [("-8e-9", "--kd must be > 0"), ("-inf", "--kd must be finite"),
                                          ("-nan", "--kd must be finite"), ("-1E-3", "--kd must be > 0")])
def test_negative_number_reaches_the_value_check(value, words, tmp_path):
    argv = _sub_value(BASES["giwm-pin"], "--kd", value)
    err = _stderr(argv, tmp_path)
    assert words in err and "expected one argument" not in err


def test_negative_poisson_ratio_is_accepted(tmp_path):
    argv = ["giwm", "pin", "--load", "0.2", "--radius", "0.794", "--pin-E", "300000", "--pin-nu", "-0.1",
            "--disc-material", "si3n4", "--kd", "13.5e-9", "--distance", "100", "--json"]
    code, err, tb = run_in_process(argv)
    assert code == 0 and not tb, err + tb


def test_join_keeps_other_tokens():
    from lifepredict.cli.common import LineErrorParser

    p = LineErrorParser(prog="t")
    p.add_argument("--x", type=float)
    p.add_argument("--flag", action="store_true")
    p.add_argument("rest", nargs="*")
    a = p.parse_args(["--x", "-8e-9", "--flag", "--", "-1e-3"])
    assert a.x == -8e-9 and a.flag and a.rest == ["-1e-3"]
    assert p.parse_args(["--x", "-inf"]).x == -np.inf
    assert p.parse_args(["--x=-2.5e3"]).x == -2500.0
    assert p.parse_args(["--x", "-5"]).x == -5.0


# ------------------------------------------------------------------ 10. fit reads giwm's csv
def test_fit_recovers_kd_from_giwm_csv(tmp_path):
    """``giwm pin --csv`` with kD = 13.5e-9 -> ``fit`` of that file. The curve is the exact
    Archard + Hertz GIWM, so the fitted kD differs only by the two GIWMs' stepping (1 mm steps in
    the giwm run, 2000 steps over 500 m in the fit's model) and the fit's stopping tolerance:
    measured 4.6e-8 relative; 1e-6 allows for platform round-off and still fails any unit or
    column mix-up (those are factors of 1000 or of order 1)."""
    kd = 13.5e-9
    csv = tmp_path / "g.csv"
    code, err, tb = run_in_process(["giwm", "pin", "--load", "0.2", "--radius", "0.794", *MAT, "--kd", str(kd),
                                    "--distance", "500000", "--every", "500", "--csv", str(csv)])
    assert code == 0 and not tb, err + tb
    import contextlib

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code, err, tb = run_in_process(["fit", str(csv), "--radius", "0.794", *MAT, "--load", "0.2",
                                        "--velocity", "400", "--out", str(tmp_path / "fit.json")])
    assert code == 0 and not tb, err + tb
    assert "missing column" not in err and "ignored unknown columns" not in err
    fit = json.loads((tmp_path / "fit.json").read_text())
    assert abs(fit["kd"] / kd - 1) < 1e-6, fit["kd"]


def test_fit_refuses_giwm_disc_csv(tmp_path):
    csv = tmp_path / "d.csv"
    code, err, tb = run_in_process([*BASES["giwm-disc"], "--csv", str(csv)])
    assert code == 0, err + tb
    err = _stderr(["fit", str(csv), "--flat-pin-area", "1", "--load", "0.2", "--velocity", "400"], tmp_path)
    assert "disc" in err
