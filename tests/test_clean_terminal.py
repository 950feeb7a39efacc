"""The clean-terminal rule (issue 23 item 6): no Python warning text on stderr of any command, no
progress bar with ``--json`` or ``--no-progress``, and a library warning becomes a one-line note
in the page and the JSON instead.

The corpus of failing commands (tests/test_corpus_*.py) checks the same rule through its shared
``classify`` (``python warning text``); here the successful commands: the golden CLI runs
(tests/test_golden_cli.py) as real processes with Python's warning printer on
(``PYTHONWARNINGS=default``), a design sweep on two worker processes (whose stderr is the
terminal's), and the capture itself, planted: a numpy RuntimeWarning raised in a joblib worker.
"""
import json
import os
import re
import subprocess
import sys
import warnings

import numpy as np
import pytest

from test_corpus_malformed import python_warning_text
from test_golden_cli import ROOT, RUNS

#: tqdm's bar: "  40%|####      | 2/5 [00:01<00:02,  1.5it/s]"
BAR = re.compile(r"\d+%\||\d+(\.\d+)?(it/s|s/it)\b")
SCENE = ROOT / "lifepredict" / "data" / "planetary_si3n4.toml"
CAL = ROOT / "lifepredict" / "data" / "si3n4_calibration.json"


def _run(argv, tmp_path):
    args = [a.replace("{out}", str(tmp_path / "out")).replace("<root>", str(ROOT)) for a in argv]
    env = {**os.environ, "PYTHONWARNINGS": "default", "OMP_NUM_THREADS": "1"}
    return subprocess.run([sys.executable, "-m", "lifepredict", *args], capture_output=True, text=True,
                          timeout=600, env=env)


#: the fast golden runs (the demo and the direct report run a wear simulation: seconds each)
FAST = ["decide_point_b", "giwm_pin_a0", "fe_contact_sphere_axi", "demo"]


@pytest.mark.parametrize("name", FAST)
def test_golden_commands_leave_a_clean_terminal(name, tmp_path):
    # the demo (two report runs, ~20 s) once, without --json: its bars and progress lines are the point
    for extra in ((["--json"], []) if name != "demo" else ([],)):
        argv = RUNS[name] + extra if extra else ["--no-progress", *RUNS[name]]
        r = _run(argv, tmp_path)
        assert r.returncode == 0, r.stderr[-2000:]
        assert not python_warning_text(r.stderr), r.stderr[-2000:]
        assert not BAR.search(r.stderr), f"a progress bar with {extra or '--no-progress'}:\n{r.stderr[-2000:]}"
        assert "Traceback" not in r.stderr
        if extra:
            json.loads(r.stdout)          # --json: stdout is the JSON alone


def test_design_on_two_workers_is_silent_with_no_progress(tmp_path):
    """--no-progress: no bar of the parallel map, of the gear surrogate's passes, of the verification."""
    r = _run(["--no-progress", "design", str(SCENE), "--vary", "scene.face_width_mm=0.4:0.6:2",
              "--vary", "operation.input_torque_n_mm=0.3:0.5:2", "--calibration", str(CAL), "--verify", "1",
              "--jobs", "2", "--out", str(tmp_path / "d")], tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    assert not BAR.search(r.stderr) and not python_warning_text(r.stderr), r.stderr


def fresh_workers():
    """Stop loky's reusable workers, so the next parallel call starts new ones."""
    from joblib.externals.loky import get_reusable_executor
    get_reusable_executor().shutdown(wait=True, kill_workers=True)


def _divide_by_zero(x):
    return float(np.log(np.zeros(1))[0]) + x


def test_a_worker_warning_becomes_a_note_not_terminal_text(capfd):
    """numpy's RuntimeWarning in a loky worker: returned to the parent and captured as a one-line note.
    Planted first: the same call through joblib alone prints Python's warning text on the worker's stderr."""
    import joblib

    from lifepredict.design.runner import parallel_map
    from lifepredict.progress import captured_warnings

    def planted(x):
        with warnings.catch_warnings():
            warnings.simplefilter("always")      # printed every time, whatever the worker printed before
            return _divide_by_zero(x)

    # loky reuses its workers, and a worker writes to the stderr it was started with: one started in an
    # earlier test writes into that test's capture, so both halves start fresh workers under this one's
    fresh_workers()
    joblib.Parallel(n_jobs=2)(joblib.delayed(planted)(x) for x in (1.0, 2.0))
    assert python_warning_text(capfd.readouterr().err), "the planted worker warning did not reach stderr"
    fresh_workers()
    with captured_warnings() as notes:
        out = parallel_map(planted, [(1.0,), (2.0,)], n_jobs=2)
    assert out == [-np.inf, -np.inf]
    err = capfd.readouterr().err
    assert not python_warning_text(err), err
    assert len(notes) == 1 and notes[0].startswith("RuntimeWarning in ") and "divide by zero" in notes[0]
    assert "\n" not in notes[0]


def test_report_notes_a_library_warning_in_page_and_json(tmp_path, monkeypatch):
    """A warning raised inside the report's computation is a note in report.json and on the page."""
    from lifepredict.calibration.window import WearCalibration
    from lifepredict.report import page
    real = page._surrogate_life

    def noisy(*a, **k):   # inside the computation: numpy's divide-by-zero warning
        with warnings.catch_warnings():
            warnings.simplefilter("always")
            np.log(np.zeros(1))
        return real(*a, **k)

    monkeypatch.setattr(page, "_surrogate_life", noisy)
    cal = WearCalibration.load(CAL)
    payload = page.run_report(SCENE, cal, tmp_path, force=True)
    notes = [w for w in payload["warnings"] if w.startswith("library warning: RuntimeWarning")]
    assert len(notes) == 1 and "divide by zero" in notes[0]
    saved = json.loads((tmp_path / "report.json").read_text(encoding="utf-8"))
    assert notes[0] in saved["warnings"]
    assert notes[0].split(": ", 1)[1].split(":")[0] in (tmp_path / "report.html").read_text(encoding="utf-8")


@pytest.mark.parametrize("argv", [
    ["report", str(SCENE), "--calibration", str(CAL), "--out", "{file}"],
    ["design", str(SCENE), "--vary", "scene.face_width_mm=0.4:0.6:2", "--calibration", str(CAL), "--verify", "0",
     "--out", "{file}"],
    ["demo", "--out", "{file}"],
    ["fe", "contact", "--scene", "sphere-axi", "--load", "0.2", "--radius", "0.794", "--pin-material", "si3n4",
     "--disc-material", "si3n4", "--out", "{file}"],
    ["surrogate", "build", "--out", "{file}"],
    ["fit", str(ROOT / "tests" / "data" / "te67-pps-ptfe" / "PPS_60N_1.tsv"), "--flat-pin-area", "1",
     "--out", "{dir}"],
], ids=["report", "design", "demo", "fe-contact", "surrogate-build", "fit"])
def test_an_output_path_error_is_one_line_exit_2(argv, tmp_path, capsys):
    """--out naming an existing file (a folder for fit's FIT.json): exit 2, one line, the file kept."""
    from lifepredict.cli import main

    f = tmp_path / "afile"
    f.write_text("keep me", encoding="utf-8")
    code = main([a.replace("{file}", str(f)).replace("{dir}", str(tmp_path)) for a in argv])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and err.startswith("lifepredict")
    assert f.read_text(encoding="utf-8") == "keep me"


def test_console_summary_counts_library_warnings_instead_of_printing_them():
    from lifepredict.cli.common import summary_warnings

    lines = summary_warnings(["5 designs outside the window", "library warning: RuntimeWarning in a.py:1: x",
                              "library warning: RuntimeWarning in b.py:2: y"], "design.html")
    assert lines == ["warning: 5 designs outside the window",
                     "note: 2 library warnings recorded in design.html and its JSON"]
    assert summary_warnings([], "report.html") == []
