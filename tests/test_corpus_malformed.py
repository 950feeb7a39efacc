"""A hostile user's corpus: malformed invocations of every command, generated in code.

Every case must end with exit code 2 (bad input) or 3 (no convergence), exactly ONE line on
stderr that starts with ``lifepredict`` (the command, then the parameter / flag or the file and
key), no traceback, no numpy warning dump, and no file left behind in the case's folder
(inputs excepted). Most cases run in-process (``lifepredict.cli.main``) to keep the corpus
within seconds; a sample runs as real subprocesses, where Python's own warning printer and
interpreter exit are in play.

``python tests/test_corpus_malformed.py`` prints the tally by failure class.
"""
from __future__ import annotations

import contextlib
import io
import json
import os
import subprocess
import sys
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
TE67 = str(HERE / "data" / "te67-pps-ptfe" / "PPS_60N_1.tsv")
SCENE = str(HERE.parent / "lifepredict" / "data" / "planetary_si3n4.toml")
CAL = str(HERE.parent / "lifepredict" / "data" / "si3n4_calibration.json")

MAT = ["--pin-material", "si3n4", "--disc-material", "si3n4"]
CASE = ["--load", "0.2", "--radius", "0.794", *MAT, "--kd", "13.5e-9"]
GOOD_CSV = "distance_mm,wear_mm,load_n,velocity_mm_s\n0,0,1,10\n100,0.001,1,10\n200,0.002,1,10\n300,0.003,1,10\n"
PREDICT = ["--load", "0.2", "--radius", "0.794", *MAT, "--friction", "0.5", "--track-radius", "3",
           "--velocity", "400", "--cycles", "20", "--kd", "13.5e-9"]
REPORT_KD = ["--kd", "13.5e-9", "--window", "1.7:1855,100:800"]

#: The valid base invocation of every command ({tmp} is the case's own folder).
BASES = {
    "giwm-pin": ["giwm", "pin", *CASE, "--distance", "100"],
    "giwm-disc": ["giwm", "disc", *CASE, "--revolutions", "10"],
    "decide": ["decide", *CASE, "--distance", "8.6"],
    "fit": ["fit", "{tmp}/t.csv", "--flat-pin-area", "1"],
    "fe-contact": ["fe", "contact", "--scene", "sphere-axi", "--load", "0.2", "--radius", "0.794", *MAT],
    "fe-wear": ["fe", "wear", "--scene", "sphere-on-flat", "--distance", "15", "--n-out", "4", "--no-progress"],
    "surrogate-build": ["surrogate", "build", "--simulator", "giwm", "--cases", "4", "--out", "{tmp}/model"],
    "surrogate-predict": ["surrogate", "predict", "default", *PREDICT],
    "report": ["report", SCENE, *REPORT_KD, "--out", "{tmp}/rep"],
    "demo": ["demo", "--out", "{tmp}/demo"],
}
#: Numeric flags of each base, and whether 0 is invalid for it.
NUMERIC = {
    "giwm-pin": {"--load": 0, "--radius": 0, "--kd": 0, "--distance": 0, "--step": 0, "--track-radius": 0,
                 "--every": 0, "--pin-E": 0, "--pin-nu": None},
    "giwm-disc": {"--load": 0, "--radius": 0, "--kd": 0, "--revolutions": 0, "--track-radius": 0, "--every": 0},
    "decide": {"--load": 0, "--radius": 0, "--kd": 0, "--distance": 0, "--threshold": 0},
    "fit": {"--flat-pin-area": 0, "--load": 0, "--velocity": 0, "--n-boot": 0},
    "fe-contact": {"--load": 0, "--radius": 0, "--friction": None, "--mesh-size": 0},
    "fe-wear": {"--distance": 0, "--rotations": 0, "--tolerance": 0, "--n-out": 0, "--checkpoint-every": None},
    "surrogate-build": {"--cases": 0, "--jobs": 0, "--low-cases": 0, "--friction-max": None,
                        "--fe-mesh-size": 0, "--fe-tolerance": 0},
    "surrogate-predict": {"--load": 0, "--radius": 0, "--kd": 0, "--friction": None, "--track-radius": 0,
                          "--velocity": 0, "--kd-ratio": None},
    "report": {"--kd": 0},
}
BAD_NUMBERS = ["nan", "inf", "-inf", "-1", "abc", "", "1e999"]
#: Extreme but finite values each model must refuse (outside its validity range), by base and flag.
EXTREME = {
    "giwm-pin": {"--radius": ["1e300", "1e-300"], "--load": ["1e300", "1e-300"], "--kd": ["1e300"],
                 "--distance": ["1e300"], "--pin-E": ["1e-300", "1e300"], "--step": ["1e-300"]},
    "giwm-disc": {"--radius": ["1e300"], "--revolutions": ["1e-300", "1e300", "0.5"], "--kd": ["1e300"],
                  "--track-radius": ["1e300", "1e-300"]},
    "decide": {"--threshold": ["1e-300", "1e300"], "--radius": ["1e300"]},
    "fit": {"--flat-pin-area": ["1e300", "1e-300"]},
    "fe-contact": {"--mesh-size": ["1e-3", "1e-9", "1e300"], "--radius": ["1e300", "1e-300"],
                   "--load": ["1e300", "1e-300"], "--friction": ["1e300"]},
    "fe-wear": {"--n-out": ["100000000"], "--rotations": ["1e300", "1e9"], "--distance": ["1e300", "1e11"]},
    "surrogate-predict": {"--load": ["1e300"], "--radius": ["1e300"], "--cycles": ["1e300", "0", "-5", "x"]},
}


@dataclass
class Case:
    id: str
    argv: list
    files: dict = field(default_factory=dict)   # name -> str | bytes | None (None: a directory)
    ro: bool = False                             # unused on root; kept for readability


def _sub(argv, flag, value):
    """argv with the value of ``flag`` replaced (or flag + value appended)."""
    a = list(argv)
    if flag in a:
        a[a.index(flag) + 1] = value
    else:
        a += [flag, value]
    return a


def _base_files(name):
    return {"t.csv": GOOD_CSV} if name == "fit" else {}


def _numeric_cases():
    out = []
    for base, flags in NUMERIC.items():
        for flag, zero in flags.items():
            values = BAD_NUMBERS + ([] if zero is None else ["0"])
            if base == "fe-wear" and flag == "--rotations":
                argv0 = [x for x in BASES[base] if x not in ("--distance", "15")]
            else:
                argv0 = BASES[base]
            for v in values:
                out.append(Case(f"{base}{flag}={v or 'empty'}", _sub(argv0, flag, v), _base_files(base)))
    for base, flags in EXTREME.items():
        for flag, values in flags.items():
            argv0 = BASES[base]
            if base == "fe-wear" and flag == "--rotations":
                argv0 = [x for x in argv0 if x not in ("--distance", "15")]
            for v in values:
                out.append(Case(f"{base}{flag}=extreme{v}", _sub(argv0, flag, v), _base_files(base)))
    return out


# ------------------------------------------------------------------ files
BINARY = bytes(range(256)) * 4
NESTED_JSON = "[" * 100_000 + "]" * 100_000


def _bad_file_contents(kind):
    """(id, content) of malformed files of any kind: binary, UTF-16, empty, directory, nested."""
    base = {"csv": GOOD_CSV, "toml": Path(SCENE).read_text(), "json": Path(CAL).read_text()}[kind]
    items = [("binary", BINARY), ("utf16", base.encode("utf-16")), ("empty", ""), ("directory", None),
             ("nul-bytes", base[:40] + "\0\0\0" + base[40:]), ("latin1", "é".encode("latin-1") * 50)]
    if kind == "csv":
        items += [("header-then-binary", GOOD_CSV.split("\n")[0].encode() + b"\n" + BINARY),
                  ("only-header", GOOD_CSV.split("\n")[0] + "\n"),
                  ("text-numbers", "distance_mm,wear_mm\na,b\nc,d\ne,f\n"),
                  ("nan-rows", "distance_mm,wear_mm\nnan,nan\nnan,nan\nnan,nan\n"),
                  ("inf-rows", "distance_mm,wear_mm,load_n,velocity_mm_s\n0,0,1,10\n1,inf,1,10\n2,inf,1,10\n"),
                  ("huge", "distance_mm,wear_mm,load_n,velocity_mm_s\n0,0,1,10\n1e300,1e300,1,10\n2e300,3e300,1,10\n"),
                  ("tiny", "distance_mm,wear_mm,load_n,velocity_mm_s\n0,0,1,10\n1e-300,1e-310,1,10\n2e-300,3e-310,1,10\n"),
                  ("decreasing", "distance_mm,wear_mm,load_n,velocity_mm_s\n300,0.003,1,10\n200,0.002,1,10\n100,0.001,1,10\n"),
                  ("one-row", "distance_mm,wear_mm,load_n,velocity_mm_s\n0,0,1,10\n"),
                  ("neg-load", GOOD_CSV.replace(",1,10", ",-1,10")),
                  ("ragged", "distance_mm,wear_mm\n0,0,5,6,7\n1\n2,2\n")]
    if kind == "json":
        items += [("nested", NESTED_JSON), ("list", "[1, 2, 3]"), ("string", '"kd"'), ("null", "null"),
                  ("truncated", base[: len(base) // 2])]
    if kind == "toml":
        items += [("truncated", base[: len(base) // 2]), ("not-toml", "this is = = not toml")]
    return items


def _replace_json(d, path, value):
    d = json.loads(json.dumps(d))
    node = d
    for k in path[:-1]:
        node = node[k]
    if value is _DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return d


_DELETE = object()

CAL_MUTATIONS = [
    (("kd",), True), (("kd",), "1e-9"), (("kd",), -1.0), (("kd",), 0.0), (("kd",), None), (("kd",), 1e300),
    (("kd",), 1e-300), (("kd",), [1e-8]), (("kd",), _DELETE), (("kd_ci95",), [1e-9]), (("kd_ci95",), "wide"),
    (("kd_ci95",), [1e-6, 1e-5]), (("kd_ci95",), [True, False]), (("window",), _DELETE), (("window",), "all"),
    (("window", "pressure_mpa"), [1855.0, 1.7]), (("window", "pressure_mpa"), [1.7]),
    (("window", "pressure_mpa"), ["a", "b"]), (("window", "velocity_mm_s"), [-1.0, 800.0]),
    (("window", "velocity_mm_s"), [200.0, 1e999]), (("window", "pressur_mpa"), [1.0, 2.0]),
    (("model",), "bogus"), (("model",), 3), (("sarkar",), "x"), (("sarkar",), {"a": 1e300, "b": 1e300, "c_m": 1e-300}),
    (("sarkar",), {"a": "q", "b": 0.1, "c_m": 1.0}), (("sarkar",), {"A": 0.1}), (("n_points",), 2.5),
    (("n_points",), "many"), (("load_n",), -0.2), (("load_n",), "heavy"), (("warnings",), 5),
    (("kdd",), 1e-8), (("windows",), {}), (("rmse_mm",), "small"), (("source",), 42),
]

SCENE_MUTATIONS = [
    ("scene", "module_mm", '"0.1"'), ("scene", "module_mm", "true"), ("scene", "module_mm", "1e300"),
    ("scene", "module_mm", "-0.1"), ("scene", "module_mm", "nan"), ("scene", "module_mm", "inf"),
    ("scene", "module_mm", "1e-300"), ("scene", "face_width_mm", "1e300"), ("scene", "face_width_mm", "0"),
    ("scene", "face_width_mm", "1e-300"), ("scene", "pressure_angle_deg", "89.9"), ("scene", "pressure_angle_deg", "-20"),
    ("scene", "pressure_angle_deg", "[20]"), ("scene", "allowable_wear_mm", "1e300"),
    ("scene", "allowable_wear_mm", "0"), ("scene", "kind", '"triple"'), ("scene", "kind", "1"),
    ("scene", "modul_mm", "0.1"), ("operation", "input_torque_n_mm", "1e300"),
    ("operation", "input_torque_n_mm", "-1"), ("operation", "input_torque_n_mm", '"lots"'),
    ("operation", "input_speed_rpm", "1e300"), ("operation", "input_speed_rpm", "0"),
    ("operation", "hours_per_day", "25"), ("operation", "hours_per_day", "true"),
    ("operation", "friction", "-0.5"), ("operation", "friction", '"high"'), ("operation", "friction", "1e300"),
    ("operation", "friction_std", "-1"), ("operation", "input_sped_rpm", "100"), ("planetary", "planets", "2.5"),
    ("planetary", "planets", "0"), ("planetary", "planets", "true"), ("planetary", "planets", "5"),
    ("planetary", "planet", "3"), ("gears.sun", "teeth", "18.5"), ("gears.sun", "teeth", '"18"'),
    ("gears.sun", "teeth", "3"), ("gears.sun", "teeth", "1000000000"), ("gears.sun", "material", '"unobtainium"'),
    ("gears.sun", "material", "{ e_mpa = -1, nu = 0.3 }"), ("gears.sun", "material", "{ e_mpa = 1e300, nu = 0.3 }"),
    ("gears.sun", "material", "{ e_mpa = 300000, nu = 0.7 }"), ("gears.sun", "material", "{ e_mpa = 300000 }"),
    ("gears.sun", "material", "5"), ("gears.sun", "profile_shift", "9"), ("gears.sun", "profile_shift", '"x"'),
    ("gears.sun", "tooth", "18"), ("gears.planet", "profile_shift", "nan"),
]


def _mutate_toml(text, section, key, value):
    """Set ``key = value`` in ``[section]`` of a TOML text (replacing the line or adding one)."""
    lines = text.split("\n")
    start = lines.index(f"[{section}]")
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("[")), len(lines))
    for i in range(start + 1, end):
        if lines[i].split("=")[0].strip() == key:
            lines[i] = f"{key} = {value}"
            break
    else:
        lines.insert(start + 1, f"{key} = {value}")
    return "\n".join(lines)


WEAR_MUTATIONS = [
    ("n_out", "2.5"), ("n_out", "0"), ("n_out", "-3"), ("n_out", '"many"'), ("n_out", "100000000"),
    ("worn_geometry", '"yes"'), ("worn_geometry", "1"), ("load_n", '"0.2"'), ("load_n", "true"),
    ("load_n", "-1"), ("load_n", "nan"), ("load_n", "1e300"), ("lod_n", "0.2"), ("kd_pin", "1e300"),
    ("kd_pin", "-1e-9"), ("kd_pin", "[1]"), ("friction", "-0.1"), ("friction", "inf"), ("pin_radius_mm", "0"),
    ("pin_radius_mm", "1e300"), ("pin_material", '"unobtainium"'), ("pin_material", "5"), ("mesh_size", "1e-9"),
    ("mesh_size", "0"), ("zone", "-1"), ("tolerance", "0"), ("model", '"4d"'), ("model", "3"),
    ("scene", '"ring-on-ring"'), ("pin_e_mpa", "300000"), ("pin_nu", "0.2"), ("distance_mm", "1e300"),
    ("track_radius_mm", "1e-300"), ("notes", '"x"'), ("mesh_size_3d", "0.9"),
]


def _file_cases():
    out = []
    fe_wear = ["fe", "wear", "--scene", "sphere-on-flat", "--distance", "15", "--n-out", "4", "--no-progress"]
    # the same bad file handed to every reader of its kind
    readers = {
        "csv": [("fit", ["fit", "{tmp}/bad", "--flat-pin-area", "1"]),
                ("fit-csv", ["fit", "{tmp}/bad", "--flat-pin-area", "1", "--format", "csv"]),
                ("fit-te67", ["fit", "{tmp}/bad", "--flat-pin-area", "1", "--format", "te67"])],
        "toml": [("report", ["report", "{tmp}/bad", *REPORT_KD, "--out", "{tmp}/rep"]),
                 ("fe-wear", [*fe_wear[:4], "{tmp}/bad", *fe_wear[4:]])],
        "json": [("report-cal", ["report", SCENE, "--calibration", "{tmp}/bad", "--out", "{tmp}/rep"]),
                 ("predict-cal", ["surrogate", "predict", "default", *PREDICT[:-2], "--calibration", "{tmp}/bad"]),
                 ("build-cal", ["surrogate", "build", "--simulator", "giwm", "--cases", "4", "--out", "{tmp}/m",
                                "--calibration", "{tmp}/bad"]),
                 ("predict-model", ["surrogate", "predict", "{tmp}/bad", *PREDICT])],
    }
    for kind, cmds in readers.items():
        for bid, content in _bad_file_contents(kind):
            for cid, argv in cmds:
                out.append(Case(f"file-{cid}-{kind}-{bid}", argv, {"bad": content}))
        for cid, argv in cmds:
            out.append(Case(f"file-{cid}-{kind}-missing", argv, {}))
    cal = json.loads(Path(CAL).read_text())
    for path, value in CAL_MUTATIONS:
        text = json.dumps(_replace_json(cal, path, value))
        tag = "-".join(path) + "=" + ("del" if value is _DELETE else json.dumps(value)[:24])
        out.append(Case(f"cal-report-{tag}", ["report", SCENE, "--calibration", "{tmp}/c.json", "--out",
                                              "{tmp}/rep"], {"c.json": text}))
        out.append(Case(f"cal-predict-{tag}", ["surrogate", "predict", "default", *PREDICT[:-2],
                                               "--calibration", "{tmp}/c.json"], {"c.json": text}))
    scene = Path(SCENE).read_text()
    for section, key, value in SCENE_MUTATIONS:
        out.append(Case(f"scene-{section}.{key}={value}", ["report", "{tmp}/g.toml", *REPORT_KD, "--out", "{tmp}/rep"],
                        {"g.toml": _mutate_toml(scene, section, key, value)}))
    for key, value in WEAR_MUTATIONS:
        out.append(Case(f"wear-scene-{key}={value}", [*fe_wear[:4], "{tmp}/w.toml", *fe_wear[4:]],
                        {"w.toml": f'scene = "sphere-on-flat"\n{key} = {value}\n'}))
        out.append(Case(f"wear-scene-json-{key}={value}", [*fe_wear[:4], "{tmp}/w.toml", *fe_wear[4:], "--json"],
                        {"w.toml": f'scene = "sphere-on-flat"\n{key} = {value}\n'}))
    return out


# ------------------------------------------------------------------ outputs
LONG = "x" * 300


def _output_cases():
    out = []
    outs = {  # base -> the output flag(s) that take a folder / a file
        "fe-contact": [("--out", "dir")], "fe-wear": [("--out", "dir")], "surrogate-build": [("--out", "dir")],
        "report": [("--out", "dir")], "demo": [("--out", "dir")],
        "giwm-pin": [("--csv", "file"), ("--plot", "png")], "giwm-disc": [("--csv", "file"), ("--plot", "png")],
        "fit": [("--out", "file"), ("--plot", "png")],
    }
    for base, flags in outs.items():
        for flag, kind in flags:
            bad = {"is-a-file": ("{tmp}/afile", {"afile": "keep me"}),     # folder outputs only (below)
                   "read-only-fs": ("/proc/self/lp-out" + ("" if kind == "dir" else ".png"), {}),
                   "missing-parent": ("{tmp}/no/such/dir/x" + (".png" if kind == "png" else ""), {}),
                   "name-too-long": ("{tmp}/" + LONG + (".png" if kind == "png" else ""), {})}
            if kind == "dir":
                del bad["missing-parent"]       # a folder output creates its parents (mkdir -p)
            else:                               # an existing file is overwritten: not an error
                del bad["is-a-file"]
                bad["is-a-dir"] = ("{tmp}/adir", {"adir": None})
                bad["below-a-file"] = ("{tmp}/afile/x" + (".png" if kind == "png" else ".csv"), {"afile": "keep"})
            if kind == "png":
                bad["bad-extension"] = ("{tmp}/plot.xyz", {})
            for bid, (value, files) in bad.items():
                files = {**_base_files(base), **files}
                out.append(Case(f"out-{base}{flag}-{bid}", _sub(BASES[base], flag, value), files))
    # two outputs, the second bad: the first must not be written either
    out.append(Case("out-giwm-csv-then-bad-plot", BASES["giwm-pin"] + ["--csv", "{tmp}/c.csv", "--plot",
                                                                       "{tmp}/no/such/dir/p.png"]))
    out.append(Case("out-fit-out-then-bad-plot", BASES["fit"] + ["--out", "{tmp}/f.json", "--plot", "{tmp}/p.xyz"],
                    _base_files("fit")))
    out.append(Case("out-report-html-is-dir", BASES["report"], {"rep/report.html": None}))
    return out


# ------------------------------------------------------------------ combinations and physics
def _combination_cases():
    g, d = BASES["giwm-pin"], BASES["giwm-disc"]
    c = BASES["fe-contact"]
    p = BASES["surrogate-predict"]
    out = [
        Case("giwm-pin-revolutions", g + ["--revolutions", "3"]), Case("giwm-pin-half-length", g + ["--half-length", "area"]),
        Case("giwm-disc-step", d + ["--step", "1"]), Case("giwm-disc-pressure", d + ["--pressure", "max"]),
        Case("giwm-pin-no-distance", [x for x in g if x not in ("--distance", "100")]),
        Case("giwm-sarkar-two", g + ["--sarkar", "1,2"]), Case("giwm-sarkar-text", g + ["--sarkar", "a,b,c"]),
        Case("giwm-sarkar-nan", g + ["--sarkar", "nan,0.1,1"]), Case("giwm-sarkar-huge", g + ["--sarkar", "1e300,1e300,1e-300"]),
        Case("giwm-sarkar-neg", g + ["--sarkar", "-1,0.1,1"]), Case("giwm-sarkar-preset", g + ["--sarkar", "si3n4-999mn"]),
        Case("giwm-material-unknown", _sub(g, "--pin-material", "unobtainium")),
        Case("giwm-material-and-E", g + ["--pin-E", "300000", "--pin-nu", "0.2"]),
        Case("giwm-E-without-nu", [x for x in g if x not in ("--pin-material", "si3n4")][:6] + ["--pin-E", "3e5"]
             + g[8:]),
        Case("giwm-contact-radius-large", ["giwm", "pin", "--load", "1", "--radius", "0.1", "--pin-E", "1",
                                           "--pin-nu", "0.3", "--disc-E", "1", "--disc-nu", "0.3", "--kd", "1e-9",
                                           "--distance", "1"]),
        Case("decide-no-distance", [x for x in BASES["decide"] if x not in ("--distance", "8.6")]),
        Case("fit-both-geometries", BASES["fit"] + ["--radius", "1", *MAT]), Case("fit-no-geometry", BASES["fit"][:2]),
        Case("fit-bad-model", BASES["fit"] + ["--model", "magic"]), Case("fit-bad-ci", BASES["fit"] + ["--ci", "guess"]),
        Case("fit-bad-format", BASES["fit"] + ["--format", "xlsx"]), Case("fit-trim-bad", BASES["fit"] + ["--trim-run-in", "x%"]),
        Case("fit-trim-all", BASES["fit"] + ["--trim-run-in", "100%"]), Case("fit-trim-neg", BASES["fit"] + ["--trim-run-in", "-5"]),
        Case("fit-sarkar-text", BASES["fit"] + ["--model", "sarkar", "--sarkar", "a,b,c"]),
        Case("fe-contact-friction-axi", c + ["--friction", "2"]),
        Case("fe-contact-cyl-friction", ["fe", "contact", "--scene", "cylinder-2d", "--load", "1", "--radius", "1",
                                         *MAT, "--friction", "-1"]),
        Case("fe-contact-no-load", [x for x in c if x not in ("--load", "0.2")]),
        Case("fe-contact-3d-fine", ["fe", "contact", "--scene", "pin-on-disc-3d", "--load", "0.2", "--radius", "0.794",
                                    *MAT, "--mesh-size", "1e-2"]),
        Case("fe-contact-radius-vs-load", ["fe", "contact", "--scene", "sphere-axi", "--load", "1", "--radius", "0.1",
                                           "--pin-E", "1", "--pin-nu", "0.3", "--disc-E", "1", "--disc-nu", "0.3"]),
        Case("fe-contact-format", c + ["--out", "{tmp}/o", "--format", "stl"]),
        Case("fe-wear-resume-no-out", BASES["fe-wear"] + ["--resume"]),
        Case("fe-wear-resume-nothing", BASES["fe-wear"] + ["--resume", "--out", "{tmp}/o"]),
        Case("fe-wear-both-distances", BASES["fe-wear"] + ["--rotations", "2"]),
        Case("surrogate-predict-no-kd", [x for x in p if x not in ("--kd", "13.5e-9")]),
        Case("surrogate-predict-missing-model", _sub(p, "predict", "predict")[:2] + ["{tmp}/nomodel"] + p[3:]),
        Case("surrogate-predict-flat-no-area", p + ["--geometry", "flat"]),
        Case("surrogate-predict-area-sphere", p + ["--pin-area", "1"]),
        Case("surrogate-predict-outside", _sub(p, "--velocity", "5")),
        Case("surrogate-build-dask-addr", BASES["surrogate-build"] + ["--backend", "dask", "--dask-scheduler", "tcp://nowhere:1"]),
        Case("report-both-cal", BASES["report"] + ["--calibration", CAL]),
        Case("report-no-cal", ["report", SCENE, "--out", "{tmp}/rep"]),
        Case("report-window-text", _sub(BASES["report"], "--window", "a:b,c:d")),
        Case("report-window-reversed", _sub(BASES["report"], "--window", "1855:1.7,200:800")),
        Case("report-window-nan", _sub(BASES["report"], "--window", "nan:1855,200:800")),
        Case("report-window-one", _sub(BASES["report"], "--window", "1.7:1855")),
        Case("report-kd-ci-text", BASES["report"] + ["--kd-ci", "a:b"]),
        Case("report-kd-ci-outside", BASES["report"] + ["--kd-ci", "1e-6:1e-5"]),
        Case("report-kd-ci-three", BASES["report"] + ["--kd-ci", "1:2:3"]),
        Case("report-scene-missing", ["report", "{tmp}/none.toml", *REPORT_KD, "--out", "{tmp}/rep"]),
    ]
    return out


def all_cases():
    cases = _numeric_cases() + _file_cases() + _output_cases() + _combination_cases()
    seen = set()
    for c in cases:
        assert c.id not in seen, c.id
        seen.add(c.id)
    return cases


CASES = all_cases()
#: A sample run as real subprocesses (24 cases spread over the corpus: every kind is represented;
#: each costs an interpreter start with numpy/scipy/pandas, ~1.5-4 s on a busy box).
SUBPROCESS_IDS = [c.id for c in CASES[:: max(1, len(CASES) // 24)]][:24] + [
    "file-fit-csv-tiny",                 # LAPACK prints on fd 1 past Python: only a real process shows it
    "wear-scene-json-pin_material=\"unobtainium\""]


# ------------------------------------------------------------------ running
def _prepare(case, tmp: Path) -> list[str]:
    for name, content in case.files.items():
        p = tmp / name
        p.parent.mkdir(parents=True, exist_ok=True)
        if content is None:
            p.mkdir(exist_ok=True)
        elif isinstance(content, bytes):
            p.write_bytes(content)
        else:
            p.write_text(content, encoding="utf-8")
    return [a.replace("{tmp}", str(tmp)) for a in case.argv]


def _tree(tmp: Path) -> set:
    return {str(p.relative_to(tmp)) for p in tmp.rglob("*")}


def run_in_process(argv) -> tuple[int | None, str, str]:
    """(exit code, stderr, traceback or '') of ``main(argv)``; warnings reaching the user count as stderr."""
    from lifepredict.cli import main

    err, out = io.StringIO(), io.StringIO()
    tb = ""
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out), warnings.catch_warnings():
        # Outside pytest's recorder a warning would be printed to stderr: do that here too
        warnings.simplefilter("default")
        warnings.showwarning = lambda m, c, f, n, file=None, line=None: sys.stderr.write(
            warnings.formatwarning(m, c, f, n, line))
        try:
            code = main(argv)
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 2
        except BaseException as exc:  # noqa: BLE001 - a traceback is what the corpus looks for
            import traceback

            code, tb = None, "".join(traceback.format_exception(exc))
    return code, err.getvalue(), tb


def classify(code, stderr, tb, before, after) -> list[str]:
    """Failure classes of one run: [] when it behaved."""
    bad = []
    if tb.startswith("stdout:"):
        bad.append("output on stdout")
        tb = ""
    if tb or "Traceback" in stderr:
        bad.append("traceback")
    elif code not in (2, 3):
        bad.append(f"exit {code}")
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    if not tb:
        if len(lines) != 1:
            bad.append(f"{len(lines)} stderr lines")
        elif not lines[0].startswith("lifepredict"):
            bad.append("unprefixed error line")
    if after - before:
        bad.append("leftover files")
    if python_warning_text(stderr):
        bad.append("python warning text")
    return bad


def python_warning_text(stderr: str) -> list[str]:
    """Lines of Python's own warning printer (``file.py:12: RuntimeWarning: ...``, ``warnings.warn(``)
    in ``stderr`` (tests/test_clean_terminal.py: none may reach the terminal)."""
    import re

    pat = re.compile(r"(\.py:\d+: \w*Warning\b)|(^\s*warnings\.warn\()|(\b\w+Warning: )")
    return [ln for ln in stderr.splitlines() if pat.search(ln)]


#: Bad input is refused before any work: no case may run longer (the issue's target; the slowest
#: refusal measured is an FE mesh estimate or a scene validation, well under a second on a quiet box).
MAX_SECONDS = 10.0


def _check(case, tmp, runner):
    import time

    argv = _prepare(case, tmp)
    before = _tree(tmp)
    t0 = time.perf_counter()
    code, stderr, tb = runner(argv)
    seconds = time.perf_counter() - t0
    bad = classify(code, stderr, tb, before, _tree(tmp))
    if seconds > MAX_SECONDS:
        bad.append(f"ran {seconds:.1f} s on bad input")
    assert not bad, f"{case.id}: {bad}\n$ lifepredict {' '.join(argv)}\n{stderr}{tb}"


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_malformed_in_process(case, tmp_path):
    _check(case, tmp_path, run_in_process)


def run_subprocess(argv) -> tuple[int, str, str]:
    proc = subprocess.run([sys.executable, "-m", "lifepredict", *argv], capture_output=True, text=True,
                          timeout=120, env={**os.environ, "PYTHONWARNINGS": "default"})
    # an error prints nothing on stdout (a --json consumer reads stdout): anything there is a failure
    return proc.returncode, proc.stderr, f"stdout: {proc.stdout[:200]}" if proc.stdout else ""


def test_corpus_is_large_enough():
    assert len(CASES) >= 400
    assert {c.argv[0] for c in CASES} >= {"giwm", "decide", "fit", "fe", "surrogate", "report", "demo"}


def test_malformed_as_subprocesses(tmp_path):
    """The sample as real processes, run two at a time: same contract as in-process."""
    from concurrent.futures import ThreadPoolExecutor

    chosen = [c for c in CASES if c.id in set(SUBPROCESS_IDS)]
    dirs = []
    for i, c in enumerate(chosen):
        d = tmp_path / f"c{i}"
        d.mkdir()
        dirs.append((c, d, _prepare(c, d)))
    befores = [_tree(d) for _, d, _ in dirs]
    with ThreadPoolExecutor(2) as pool:
        results = list(pool.map(lambda t: run_subprocess(t[2]), dirs))
    failures = []
    for (c, d, argv), before, (code, stderr, tb) in zip(dirs, befores, results):
        bad = classify(code, stderr, tb, before, _tree(d))
        if bad:
            failures.append(f"{c.id}: {bad}: {stderr[-300:]}")
    assert len(chosen) >= 26 and not failures, "\n".join(failures)


def run_case(case) -> tuple[list[str], float, str]:
    """(failure classes, seconds, last line of the output) of one case in a fresh folder (the tallies)."""
    import tempfile
    import time

    with tempfile.TemporaryDirectory() as td:
        tmp = Path(td)
        argv = _prepare(case, tmp)
        before = _tree(tmp)
        t = time.perf_counter()
        code, stderr, tb = run_in_process(argv)
        dt = time.perf_counter() - t
        bad = classify(code, stderr, tb, before, _tree(tmp))
    return bad, dt, (tb.strip().splitlines() or stderr.strip().splitlines() or [""])[-1]


if __name__ == "__main__":  # tally by failure class
    import collections
    import tempfile
    import time

    tally, examples = collections.Counter(), {}
    t0 = time.perf_counter()
    only = sys.argv[1] if len(sys.argv) > 1 else ""
    skip = sys.argv[2].split(",") if len(sys.argv) > 2 else []
    for case in CASES:
        if only not in case.id or any(s and s in case.id for s in skip):
            continue
        bad, dt, last = run_case(case)
        tally["cases"] += 1
        for b in bad:
            key = b if not b.endswith("stderr lines") else "multi-line stderr" if b[0] != "0" else "no stderr"
            tally[key] += 1
        if bad:
            tally["failed cases"] += 1
            print(f"FAIL {case.id}: {bad} ({dt:.1f}s) :: {last[:160]}", flush=True)
        elif dt > 2:
            print(f"slow {case.id} {dt:.1f}s")
    print(dict(tally), f"{time.perf_counter() - t0:.0f} s")
