"""Nothing is lost: output folders, interrupted and concurrent runs, checkpoint and cache integrity.

A run's files appear together or not at all (``lifepredict.files.staged_output``): a report
killed with SIGKILL never leaves new CSVs beside an old report.json; two reports into one
``--out`` at once serialise or the second refuses; a refusal over an older report replaces it
whole. A wear checkpoint resumes only with the inputs that wrote it; a damaged checkpoint or
surrogate cache entry is reported in one line or recomputed, never a traceback.
"""
from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from lifepredict.cli import main
from lifepredict.errors import InputError
from lifepredict.files import staged_output

ROOT = Path(__file__).resolve().parents[1]
SCENE = str(ROOT / "lifepredict" / "data" / "planetary_si3n4.toml")
WINDOW = ["--window", "1.7:1855,100:800"]
CLI = [sys.executable, "-c", "import sys; from lifepredict.cli import main; sys.exit(main())"]


def _report_argv(out, kd):
    return ["report", SCENE, "--kd", kd, *WINDOW, "--out", str(out), "--json"]


def _consistent(out: Path) -> float:
    """The P50 life of report.json, after checking life.csv of the same folder says the same."""
    rep = json.loads((out / "report.json").read_text())
    with open(out / "life.csv", newline="") as fh:
        rows = {r["quantile"]: float(r["cycles"]) for r in csv.DictReader(fh)}
    assert rows["p50"] == pytest.approx(rep["life_cycles"]["p50"], rel=1e-12), "a mix of two runs"
    assert set(rep["files"]) == {p.name for p in out.iterdir()}
    return rep["life_cycles"]["p50"]


def _snapshot(out: Path) -> dict:
    return {p.name: p.read_bytes() for p in sorted(out.iterdir())}


def _leftovers(parent: Path) -> list[str]:
    """Staging folders, swapped-out sets and locks of the mechanism left in ``parent``."""
    return sorted(p.name for p in parent.iterdir() if p.name.startswith(".lp-"))


# ------------------------------------------------------------------ the mechanism itself
def test_staged_output_replaces_a_set_and_keeps_the_users_files(tmp_path):
    out = tmp_path / "o"
    with staged_output(out, owned=("*.csv",)) as st:
        (st / "a.csv").write_text("1")
        (st / "b.csv").write_text("1")
    assert sorted(p.name for p in out.iterdir()) == ["a.csv", "b.csv"]
    (out / "mine.txt").write_text("the user's")
    with staged_output(out, owned=("*.csv",)) as st:
        (st / "a.csv").write_text("2")
    # the old b.csv (ours, not written again) is gone, the user's file is kept
    assert sorted(p.name for p in out.iterdir()) == ["a.csv", "mine.txt"]
    assert (out / "a.csv").read_text() == "2" and (out / "mine.txt").read_text() == "the user's"
    with pytest.raises(RuntimeError):
        with staged_output(out, owned=("*.csv",)) as st:
            (st / "a.csv").write_text("3")
            raise RuntimeError("the run failed")
    assert (out / "a.csv").read_text() == "2"          # a failed run changes nothing
    assert _leftovers(tmp_path) == []


def test_second_writer_is_refused_while_the_first_holds_the_folder(tmp_path):
    out = tmp_path / "o"
    with staged_output(out) as st:
        (st / "x").write_text("first")
        with pytest.raises(InputError, match="being written by another lifepredict run"):
            with staged_output(out):
                pass
    assert (out / "x").read_text() == "first" and _leftovers(tmp_path) == []


def test_leftovers_of_a_killed_run_are_cleaned_and_a_half_swap_restored(tmp_path):
    out = tmp_path / "o"
    with staged_output(out) as st:
        (st / "r.txt").write_text("old")
    tag = next(iter(p.name for p in tmp_path.iterdir())) and None  # noqa: F841 - readability
    # a run killed between the two renames of a swap: out moved aside, new set not in place
    from lifepredict.files import _tag

    os.rename(out, tmp_path / f".lp-old-{_tag(out)}-99999")
    (tmp_path / f".lp-stage-{_tag(out)}-99998").mkdir()
    with staged_output(out) as st:
        assert (out / "r.txt").read_text() == "old"    # restored before the new run writes
        (st / "r.txt").write_text("new")
    assert (out / "r.txt").read_text() == "new" and _leftovers(tmp_path) == []


# ------------------------------------------------------------------ report
@pytest.fixture(scope="module")
def old_report(tmp_path_factory):
    """A finished report (kD 13.5e-9) to be overwritten, and its P50 life."""
    out = tmp_path_factory.mktemp("old") / "rep"
    assert main(_report_argv(out, "13.5e-9")) == 0
    return out, _consistent(out)


def _copy(src: Path, dst: Path) -> Path:
    import shutil

    shutil.copytree(src, dst)
    return dst


def test_report_killed_mid_run_leaves_the_old_set(old_report, tmp_path):
    src, p50_old = old_report
    out = _copy(src, tmp_path / "rep")
    before = _snapshot(out)
    # the new run (kD halved: the life doubles) killed with SIGKILL while it works
    proc = subprocess.Popen(CLI + _report_argv(out, "6.75e-9"), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    while not any(p.name.startswith(".lp-stage-") for p in tmp_path.iterdir()) and time.monotonic() < deadline:
        time.sleep(0.02)
    time.sleep(0.3)   # into the computation (the staging folder exists from the start; a report takes ~1-2 s)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    if proc.returncode == -signal.SIGKILL:
        # not one new file beside the old ones, unless the kill came after the swap: then the whole new set
        assert _snapshot(out) == before or _consistent(out) == pytest.approx(2 * p50_old, rel=1e-3)
    # killed or (on a fast box) finished: the folder is one run's set, never a mix
    p50 = _consistent(out)
    assert p50 in (pytest.approx(p50_old), pytest.approx(2 * p50_old, rel=1e-3))
    # the next run cleans what the killed one left beside the folder and writes its set
    assert main(_report_argv(out, "6.75e-9")) == 0
    assert _consistent(out) == pytest.approx(2 * p50_old, rel=1e-3)   # life ~ 1/kD (eq. 8.26)
    assert _leftovers(tmp_path) == []


def test_two_reports_into_one_out_serialise_or_refuse(tmp_path):
    out = tmp_path / "rep"
    procs = [subprocess.Popen(CLI + _report_argv(out, kd), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                              text=True) for kd in ("13.5e-9", "6.75e-9")]
    results = [(p.wait(timeout=300), p.stderr.read()) for p in procs]
    codes = sorted(c for c, _ in results)
    assert codes in ([0, 0], [0, 2]), results
    for code, err in results:
        if code == 2:
            assert err.count("\n") == 1 and "being written by another lifepredict run" in err
    _consistent(out)                                   # whichever won, one run's set
    assert _leftovers(tmp_path) == []


def test_refusal_over_an_older_report_leaves_no_stale_files(old_report, tmp_path, capsys):
    out = _copy(old_report[0], tmp_path / "rep")
    assert list(out.glob("*.csv"))
    t0 = time.time_ns()
    code = main(["report", SCENE, "--kd", "13.5e-9", "--window", "1.7:1855,399:401", "--out", str(out), "--json"])
    err = capsys.readouterr().err
    assert code == 2 and "outside the calibration window" in err
    refused = json.loads((out / "report.json").read_text())
    assert refused["refused"] is True
    # exactly the refusal's own files (a refusal keeps its work: its CSVs, marked extrapolated),
    # none of the older report's left beside them: every CSV is this run's
    assert sorted(p.name for p in out.iterdir()) == sorted(refused["files"])
    assert all(p.stat().st_mtime_ns >= t0 for p in out.glob("*.csv"))   # written by this run
    assert "True" in (out / "life.csv").read_text(encoding="utf-8")      # the extrapolated column
    if (out / "report.html").exists():
        assert "REFUSED" in (out / "report.html").read_text(encoding="utf-8").upper()


@pytest.mark.parametrize("case", ["file", "proc", "too-long", "below-a-file"])
def test_report_bad_out_refused_before_work(tmp_path, capsys, case):
    (tmp_path / "afile").write_text("keep")
    out = {"file": tmp_path / "afile", "proc": Path("/proc/self/lp-report"),
           "too-long": tmp_path / ("x" * 300), "below-a-file": tmp_path / "afile" / "rep"}[case]
    t0 = time.perf_counter()
    assert main(_report_argv(out, "13.5e-9")) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out" in err
    assert time.perf_counter() - t0 < 1.0              # refused before the life computation
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"] and (tmp_path / "afile").read_text() == "keep"


# ------------------------------------------------------------------ surrogate build
def test_surrogate_build_killed_then_rerun_resumes_from_its_cache(tmp_path, capsys):
    argv = ["surrogate", "build", "--simulator", "giwm", "--cases", "12", "--json"]
    assert main(argv + ["--out", str(tmp_path / "full")]) == 0
    full = json.loads(capsys.readouterr().out)
    out = tmp_path / "killed"
    proc = subprocess.Popen(CLI + argv + ["--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    while not list((out / "cases").glob("*.parquet")) and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    # damage one finished cache entry as a disk error would: discarded with one warning, recomputed
    entries = sorted((out / "cases").glob("*.parquet"))
    assert entries
    entries[0].write_bytes(entries[0].read_bytes()[:20])
    assert main(argv + ["--out", str(out)]) == 0
    cap = capsys.readouterr()
    resumed = json.loads(cap.out)
    assert resumed["training_hash"] == full["training_hash"]      # the same training data
    assert resumed["n_run"] >= 1 and resumed["n_cached"] + resumed["n_run"] == 12
    warn = [ln for ln in cap.err.splitlines() if "warning" in ln]
    assert len(warn) == 1 and "damaged cache entr" in warn[0]


# ------------------------------------------------------------------ wear checkpoints
WEAR = ["fe", "wear", "--scene", "sphere-on-flat", "--distance", "15", "--n-out", "4", "--json", "--no-progress"]


@pytest.fixture(scope="module")
def wear_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("wear") / "w"
    assert main(WEAR + ["--out", str(out)]) == 0
    return out


def _resume(capsys, out, *extra, scene_text=None):
    argv = list(WEAR)
    if scene_text is not None:
        toml = out.parent / "changed.toml"
        toml.write_text(scene_text)
        argv[4:4] = [str(toml)]
    code = main(argv + ["--out", str(out), "--resume", *extra])
    return code, capsys.readouterr().err


def test_resume_with_another_load_or_scene_names_the_input(wear_run, tmp_path, capsys):
    out = _copy(wear_run, tmp_path / "w")
    code, err = _resume(capsys, out, scene_text='load_n = 0.4\n')
    assert code == 2 and err.count("\n") == 1 and "load_n = 0.2" in err and "0.4" in err
    code, err = _resume(capsys, out, scene_text='kd_pin = 2e-8\n')
    assert code == 2 and "kd_pin" in err
    code, err = _resume(capsys, out, "--stepping", "explicit-delta")
    assert code == 2 and "stepping" in err and err.count("\n") == 1
    # the same inputs resume (a finished run: nothing left to do, the same answer)
    assert main(WEAR + ["--out", str(out), "--resume"]) == 0


@pytest.mark.parametrize("damage", ["truncated-checkpoint", "garbage-checkpoint", "truncated-inputs",
                                    "missing-inputs", "edited-inputs"])
def test_damaged_checkpoint_is_one_line_exit_2(wear_run, tmp_path, capsys, damage):
    out = _copy(wear_run, tmp_path / "w")
    ck, rec = out / "checkpoint.npz", out / "checkpoint.inputs.json"
    if damage == "truncated-checkpoint":
        ck.write_bytes(ck.read_bytes()[: ck.stat().st_size // 2])
    elif damage == "garbage-checkpoint":
        ck.write_bytes(os.urandom(4096))
    elif damage == "truncated-inputs":
        rec.write_text(rec.read_text()[:40])
    elif damage == "missing-inputs":
        rec.unlink()
    else:
        d = json.loads(rec.read_text())
        d["inputs"]["load_n"] = 0.3
        rec.write_text(json.dumps(d))
    before = _snapshot(out)
    code, err = _resume(capsys, out)
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert "checkpoint" in err
    assert _snapshot(out) == before                    # a refused resume changes nothing


def test_truncated_checkpoint_meta_is_refused_by_the_schema(tmp_path):
    from fem.checkpoint import load_checkpoint, save_checkpoint

    p = tmp_path / "c.npz"
    save_checkpoint(p, {"p": np.zeros(3)}, {"s": 1.0})      # meta without the stepping's keys
    with pytest.raises(InputError, match="is missing"):
        load_checkpoint(p)
