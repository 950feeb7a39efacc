"""A hostile user's corpus for ``lifepredict design``: every bad input ends before any work.

Same contract as tests/test_corpus_malformed.py (whose machinery this reuses): exit 2 (or 3),
exactly one stderr line starting with ``lifepredict``, no traceback, no file left behind in the
case's folder, and here also: within 10 s (the hostile inputs that used to run for minutes -
a sweep of 10^8 designs, 100 000 workers - are refused or capped before any design is built).
Sweeps stay tiny (two designs) so that a case the checks let through would still end quickly.

``python tests/test_corpus_design.py`` prints the failing cases.
"""
from __future__ import annotations

import json
import re
import time
from pathlib import Path

import pytest

from test_corpus_malformed import (CAL, SCENE, SCENE_MUTATIONS, Case, _check, _mutate_toml, _prepare, _tree,
                                   classify, run_in_process, run_subprocess)

TINY = ["--vary", "scene.face_width_mm=0.4:0.6:2"]
#: design requires a calibration, as report does (issue 20): the shipped Si3N4 one for the Si3N4 scene
SI_CAL = ["--calibration", CAL]
BASE = ["design", SCENE, *TINY, *SI_CAL, "--verify", "0", "--out", "{tmp}/out"]
KD = ["--kd", "1.35e-8", "--window", "1:2000,100:1000"]
MAX_SECONDS = 10.0


def _with(*extra):
    """BASE with ``extra``, and the shipped calibration unless ``extra`` gives its own."""
    own = {"--calibration", "--kd", "--kd-ci", "--window"} & set(extra)
    return [*(BASE if not own else [a for a in BASE if a not in SI_CAL]), *extra]


def _swap(flag, value):
    """BASE with ``flag``'s value replaced."""
    a = list(BASE)
    a[a.index(flag) + 1] = value
    return a


def _scene(section, key, value):
    return {"g.toml": _mutate_toml(Path(SCENE).read_text(encoding="utf-8"), section, key, value)}


def _without_section(section):
    """The shipped scene without ``[section]`` and its keys."""
    out, skip = [], False
    for line in Path(SCENE).read_text(encoding="utf-8").split("\n"):
        if line.startswith("["):
            skip = line == f"[{section}]"
        if not skip:
            out.append(line)
    return "\n".join(out)


GEAR_ARGV = ["design", "{tmp}/g.toml", *TINY, *SI_CAL, "--verify", "0", "--out", "{tmp}/out"]


def _base_file_cases():
    """The base GEAR.toml refused as report refuses it, naming the file and the key."""
    out = [Case("base-no-operation", GEAR_ARGV, {"g.toml": _without_section("operation")}),
           Case("base-negative-module", GEAR_ARGV, _scene("scene", "module_mm", "-0.1")),
           Case("base-fractional-teeth", GEAR_ARGV, _scene("gears.sun", "teeth", "18.5")),
           Case("base-unknown-material", GEAR_ARGV, _scene("gears.sun", "material", '"unobtainium"')),
           Case("base-undercut", GEAR_ARGV, _scene("gears.sun", "profile_shift", "-0.3")),
           Case("base-missing", GEAR_ARGV, {}),
           Case("base-directory", GEAR_ARGV, {"g.toml": None}),
           Case("base-binary", GEAR_ARGV, {"g.toml": bytes(range(256))}),
           Case("base-not-toml", GEAR_ARGV, {"g.toml": "[scene\nkind = "})]
    for section, key, value in SCENE_MUTATIONS:
        out.append(Case(f"base-{section}.{key}={value}", GEAR_ARGV, _scene(section, key, value)))
    return out


def _output_cases():
    return [
        Case("out-is-a-file", _swap("--out", "{tmp}/afile"), {"afile": "keep me"}),
        Case("out-below-a-file", _swap("--out", "{tmp}/afile/x"), {"afile": "keep me"}),
        Case("out-read-only-fs", _swap("--out", "/proc/self/lp-out")),
        Case("out-name-too-long", _swap("--out", "{tmp}/" + "x" * 300)),
        Case("out-html-is-a-folder", BASE, {"out/design.html": None}),
        Case("out-cache-is-a-file", BASE, {"out/cache": "not a folder"}),
        Case("cache-is-a-file", _with("--cache", "{tmp}/afile"), {"afile": "keep me"}),
        Case("cache-below-a-file", _with("--cache", "{tmp}/afile/c"), {"afile": "keep me"}),
        Case("cache-read-only-fs", _with("--cache", "/proc/self/lp-cache")),
    ]


def _sweep_cases():
    vary = ["design", SCENE, *SI_CAL, "--verify", "0", "--out", "{tmp}/out"]
    bad_vary = {
        "huge-n": "scene.face_width_mm=0.3:0.6:100000000", "unknown-key": "scene.colour=1:2:3",
        "lo-above-hi": "scene.face_width_mm=0.6:0.3:3", "n-zero": "scene.face_width_mm=0.3:0.6:0",
        "n-negative": "scene.face_width_mm=0.3:0.6:-2", "text": "scene.face_width_mm=a:b:3",
        "n-fraction": "scene.face_width_mm=0.3:0.6:2.5", "nan": "scene.face_width_mm=nan:0.6:3",
        "no-equals": "scene.face_width_mm", "empty-key": "=0.3:0.6:3", "no-values": "scene.face_width_mm=",
        "float-without-n": "scene.face_width_mm=0.3:0.6", "four-parts": "scene.face_width_mm=0.3:0.6:2:1",
        "outside-schema": "scene.module_mm=-1:0.1:3", "teeth-outside-schema": "gears.sun.teeth=2:20",
        "teeth-fraction": "gears.sun.teeth=15.5:20", "material-unknown": "material=si3n4,unobtainium",
        "material-range": "material=0:1:2", "section-key": "scene=1:2:3", "text-key": "scene.kind=1:2:3",
        "torque-negative": "operation.input_torque_n_mm=-1:1:3", "no-such-gear": "gears.moon.teeth=10:20",
    }
    out = [Case(f"vary-{k}", [*vary, "--vary", v]) for k, v in bad_vary.items()]
    out += [
        Case("vary-none", vary),
        Case("vary-twice", [*BASE, *TINY]),
        # 100 x 999 = 99 900 per axis pair is allowed; x 2 more is not: refused before any design is built
        Case("vary-grid-product", [*vary, "--vary", "scene.face_width_mm=0.3:0.6:1000",
                                   "--vary", "operation.input_torque_n_mm=0.3:0.6:1000"]),
        Case("vary-integer-range-product", [*vary, "--vary", "gears.sun.teeth=5:9999",
                                            "--vary", "scene.face_width_mm=0.3:0.6:200"]),
        Case("samples-huge", _with("--samples", "100000000")),
        Case("samples-above-limit", _with("--samples", "100001")),
        Case("samples-zero", _with("--samples", "0")),
        Case("samples-negative", _with("--samples", "-5")),
        Case("samples-text", _with("--samples", "many")),
        Case("seed-negative", _with("--samples", "2", "--seed", "-1")),
        Case("seed-negative-grid", _with("--seed", "-1")),
        Case("seed-text", _with("--seed", "x")),
    ]
    return out


def _flag_cases():
    return [
        Case("jobs-zero", _with("--jobs", "0")), Case("jobs-negative", _with("--jobs", "-3")),
        Case("jobs-text", _with("--jobs", "all")),
        Case("verify-negative", _swap("--verify", "-1")), Case("verify-text", _swap("--verify", "x")),
        Case("target-hours-negative", _with("--target-hours", "-1")),
        Case("target-hours-zero", _with("--target-hours", "0")),
        Case("target-hours-nan", _with("--target-hours", "nan")),
        Case("target-hours-inf", _with("--target-hours", "inf")),
        Case("target-cycles-negative", _with("--target-cycles", "-1e6")),
        Case("target-both", _with("--target-hours", "1", "--target-cycles", "1e6")),
        Case("quantile-unknown", _with("--quantile", "p99")),
        Case("objective-unknown", _with("--objective", "scene.colour")),
        Case("objective-text-column", _with("--target-hours", "1", "--objective", "reason")),
        Case("objective-maximise-unknown", _with("--objective=-colour")),
        Case("method-unknown", _with("--method", "magic")), Case("backend-unknown", _with("--backend", "mpi")),
        Case("kd-text", _with("--kd", "abc", "--window", "1:2000,100:1000")),
        Case("kd-negative", _with("--kd", "-1e-8", "--window", "1:2000,100:1000")),
        Case("kd-huge", _with("--kd", "1e300", "--window", "1:2000,100:1000")),
        Case("kd-nan", _with("--kd", "nan", "--window", "1:2000,100:1000")),
        Case("kd-without-window", _with("--kd", "1e-8")),
        Case("window-without-kd", _with("--window", "1:2000,100:1000")),
        Case("window-text", _with("--kd", "1e-8", "--window", "a:b,c:d")),
        Case("window-reversed", _with("--kd", "1e-8", "--window", "2000:1,100:1000")),
        Case("window-nan", _with("--kd", "1e-8", "--window", "nan:2000,100:1000")),
        Case("window-one-range", _with("--kd", "1e-8", "--window", "1:2000")),
        Case("kd-ci-text", _with(*KD, "--kd-ci", "a:b")),
        Case("kd-ci-three", _with(*KD, "--kd-ci", "1e-8:2e-8:3e-8")),
        Case("kd-ci-outside", _with(*KD, "--kd-ci", "1e-6:1e-5")),
        Case("kd-ci-negative", _with(*KD, "--kd-ci", "-1:2e-8")),
        Case("kd-ci-without-kd", _with("--kd-ci", "1e-8:2e-8")),
        Case("calibration-and-kd", _with("--calibration", CAL, *KD)),
        Case("calibration-missing", _with("--calibration", "{tmp}/none.json")),
        Case("calibration-not-json", _with("--calibration", "{tmp}/c.json"), {"c.json": "{kd: 1"}),
    ]


def all_cases():
    cases = _base_file_cases() + _output_cases() + _sweep_cases() + _flag_cases()
    ids = [c.id for c in cases]
    assert len(ids) == len(set(ids)), "duplicate case ids"
    return cases


CASES = all_cases()


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_design_hostile_in_process(case, tmp_path):
    """One line, exit 2, nothing written - and quickly (the refusal comes before any work)."""
    t0 = time.perf_counter()
    _check(case, tmp_path, run_in_process)
    assert time.perf_counter() - t0 < MAX_SECONDS, f"{case.id} took {time.perf_counter() - t0:.1f} s"


def test_corpus_covers_every_item():
    assert len(CASES) >= 40
    ids = " ".join(c.id for c in CASES)
    for item in ("base-no-operation", "base-negative-module", "base-fractional-teeth", "base-unknown-material",
                 "out-is-a-file", "out-below-a-file", "out-read-only-fs", "jobs-zero", "vary-huge-n",
                 "samples-huge", "verify-negative", "cache-is-a-file", "seed-negative", "target-hours-nan",
                 "quantile-unknown", "objective-unknown", "kd-text", "window-text", "kd-ci-text"):
        assert item in ids, item


@pytest.mark.parametrize("case_id, words", [
    ("base-no-operation", ["g.toml", "[operation]"]),
    ("base-negative-module", ["g.toml", "scene.module_mm"]),
    ("base-fractional-teeth", ["g.toml", "gears.sun.teeth"]),
    ("base-unknown-material", ["g.toml", "unobtainium"]),
    ("out-is-a-file", ["--out"]), ("out-read-only-fs", ["--out"]), ("cache-is-a-file", ["--cache"]),
    ("jobs-zero", ["--jobs"]), ("verify-negative", ["--verify"]), ("seed-negative", ["--seed"]),
    ("vary-huge-n", ["--vary", "100000"]), ("samples-huge", ["--samples", "100000"]),
    ("vary-grid-product", ["1000 x 1000", "100000"]), ("target-hours-nan", ["--target-hours"]),
    ("kd-negative", ["--kd"]), ("kd-ci-outside", ["--kd-ci"]), ("window-reversed", ["--window"]),
    ("objective-text-column", ["--objective"]),
])
def test_error_line_names_the_parameter(case_id, words, tmp_path):
    case = next(c for c in CASES if c.id == case_id)
    code, stderr, tb = run_in_process(_prepare(case, tmp_path))
    assert code == 2 and not tb and stderr.startswith("lifepredict design: error: "), stderr + tb
    for w in words:
        assert w in stderr, (w, stderr)


def test_jobs_beyond_the_cores_are_capped_with_one_warning(tmp_path):
    """--jobs 100000 used to start 100 000 workers (> 120 s): now the cores, one warning line."""
    from lifepredict.design.runner import available_cores

    t0 = time.perf_counter()
    code, stderr, tb = run_in_process(["design", SCENE, *TINY, *SI_CAL, "--verify", "0", "--jobs", "100000", "--json",
                                       "--out", str(tmp_path / "out"), "--cache", str(tmp_path / "cache")])
    assert code == 0 and not tb, stderr + tb
    # since issue 23 (pre-run warnings are notes of the page and JSON too): with --json the one line is in the
    # JSON's warnings, with every other warning of the run, and stderr stays empty (tests/test_pre_run_warnings.py:
    # without --json it is one line of the console summary)
    assert not stderr.strip(), stderr
    note = (f"jobs = 100000 is more than the {available_cores()} cores available: running {available_cores()} "
            "workers")
    assert time.perf_counter() - t0 < 60
    assert note in json.loads((tmp_path / "out" / "design.json").read_text(encoding="utf-8"))["warnings"]


def test_every_design_invalid_writes_a_page_that_says_so(tmp_path):
    """A sweep whose every design fails the geometry checks (the sun undercut) used to crash in
    the plot ('Data cannot be log-scaled'); the page now says there is no valid design."""
    out = tmp_path / "out"
    code, stderr, tb = run_in_process(["design", SCENE, "--vary", "gears.sun.profile_shift=-0.3:-0.2:2",
                                       *TINY, *SI_CAL, "--verify", "1", "--target-hours", "1", "--json", "--out", str(out)])
    assert code == 0 and not tb and "Traceback" not in stderr, stderr + tb
    assert "No valid design" in (out / "design.html").read_text(encoding="utf-8")
    assert {p.name for p in out.iterdir()} >= {"design.html", "design.json", "designs.csv"}


def test_out_keeps_the_users_files_and_replaces_its_own(tmp_path):
    """--out as report's: an earlier run's files are replaced as a set, the user's are kept."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine", encoding="utf-8")
    (out / "best_design.toml").write_text("stale", encoding="utf-8")   # an earlier run's, not written now
    # the 10 000 1/min refusal example: every design's limiting point is outside the window, so
    # this run writes no best design and the stale one must go
    slow = str(SCENE).replace("planetary_si3n4.toml", "planetary_si3n4_10000rpm.toml")
    code, stderr, tb = run_in_process(["design", slow, *TINY, *SI_CAL, "--verify", "0", "--json", "--out", str(out),
                                       "--cache", str(tmp_path / "cache")])
    assert code == 0 and not tb, stderr + tb
    names = {p.name for p in out.iterdir()}
    assert "notes.txt" in names and "best_design.toml" not in names and "design.html" in names
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".lp-")]


def test_limit_is_documented():
    """MAX_DESIGNS is stated in design --help and docs/design.md (the number a user reads)."""
    from lifepredict.cli import build_parser
    from lifepredict.design.spec import MAX_DESIGNS

    shown = f"{MAX_DESIGNS:,}".replace(",", " ")
    sub = next(a for a in build_parser()._actions if a.dest == "command").choices["design"]
    assert shown in re.sub(r"\s+", " ", sub.format_help())
    doc = (Path(__file__).resolve().parents[1] / "docs" / "design.md").read_text(encoding="utf-8")
    assert shown in doc and "MAX_DESIGNS" in doc and "--jobs" in doc


@pytest.mark.parametrize("case_id", ["vary-huge-n", "base-no-operation", "out-read-only-fs", "jobs-zero"])
def test_as_subprocess(case_id, tmp_path):
    """A sample as real processes: the interpreter's own warning printer and exit are in play."""
    case = next(c for c in CASES if c.id == case_id)
    argv = _prepare(case, tmp_path)
    before = _tree(tmp_path)
    t0 = time.perf_counter()
    code, stderr, tb = run_subprocess(argv)
    assert not classify(code, stderr, tb, before, _tree(tmp_path)), stderr + tb
    assert time.perf_counter() - t0 < 30


if __name__ == "__main__":
    from test_corpus_malformed import run_case

    for case in CASES:
        bad, dt, last = run_case(case)
        if bad or dt > 2:
            print(f"{'FAIL' if bad else 'slow'} {case.id}: {bad} ({dt:.1f}s) :: {last[:160]}", flush=True)
