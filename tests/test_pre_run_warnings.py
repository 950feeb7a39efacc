"""Warnings raised before a run starts, and those of ``compare``: one line each on the terminal, and a
note of the page and the JSON like every other warning of a run (issue 23 item 6).

Before: ``design --jobs 64`` printed ``lifepredict design: warning: jobs = 64 ...`` on stderr (the
checks run before the run's warning capture) and neither design.json nor design.html carried it;
``compare`` captured no warning at all (its JSON had no warnings, its page no notes).
"""
import json
import os
import subprocess
import sys
import warnings

import numpy as np

from test_corpus_malformed import python_warning_text
from test_golden_cli import ROOT

SCENE = ROOT / "lifepredict" / "data" / "planetary_si3n4.toml"
CAL = ROOT / "lifepredict" / "data" / "si3n4_calibration.json"


def test_design_jobs_capped_is_one_line_and_a_note_of_page_and_json(tmp_path):
    env = {**os.environ, "PYTHONWARNINGS": "default", "OMP_NUM_THREADS": "1"}
    r = subprocess.run([sys.executable, "-m", "lifepredict", "--no-progress", "design", str(SCENE),
                        "--vary", "scene.face_width_mm=0.4:0.6:2", "--calibration", str(CAL), "--verify", "0",
                        "--jobs", "64", "--out", str(tmp_path / "d")], capture_output=True, text=True, timeout=600,
                       env=env)
    assert r.returncode == 0, r.stderr[-2000:]
    lines = [ln for ln in (r.stdout + r.stderr).splitlines() if "jobs = 64" in ln]   # the terminal: once
    assert len(lines) == 1 and not python_warning_text(r.stderr), r.stderr
    note = lines[0].split("warning: ", 1)[1]
    assert note.startswith("jobs = 64 is more than the") and "running" in note
    payload = json.loads((tmp_path / "d" / "design.json").read_text(encoding="utf-8"))
    assert note in payload["warnings"]
    assert note in (tmp_path / "d" / "design.html").read_text(encoding="utf-8")


def test_compare_notes_a_library_warning_in_page_and_json(tmp_path, capsys, monkeypatch):
    """A numpy RuntimeWarning planted in the computation of one design (as a library would raise it)."""
    import lifepredict.design.compare as compare
    from lifepredict.cli import main

    real = compare.compare_one

    def planted(path, cal, target_hours=None):
        with np.errstate(divide="warn"):
            np.log(np.zeros(1))
        return real(path, cal, target_hours)

    monkeypatch.setattr(compare, "compare_one", planted)
    with warnings.catch_warnings():
        warnings.simplefilter("default")
        code = main(["compare", str(SCENE), "--calibration", str(CAL), "--out", str(tmp_path / "c")])
    cap = capsys.readouterr()
    assert code == 0, cap.err
    payload = json.loads((tmp_path / "c" / "compare.json").read_text(encoding="utf-8"))
    notes = [w for w in payload["warnings"] if w.startswith("library warning: RuntimeWarning")]
    assert len(notes) == 1 and "divide by zero" in notes[0]
    assert "divide by zero" in (tmp_path / "c" / "compare.html").read_text(encoding="utf-8")
    assert not python_warning_text(cap.err) and "note: 1 library warning recorded in compare.html" in cap.out
