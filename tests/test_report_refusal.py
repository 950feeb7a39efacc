"""Issue 21 item 4 (a refusal keeps its work) and item 2 (FE positions as a setting).

A refused ``report`` writes the life, the limiting point, the CSVs and the warnings it computed,
marked REFUSED; ``--json`` prints that JSON with exit 2; a ``--force`` rerun into the same folder
reuses the stored stage wear histories (content-hashed) instead of simulating again.
``--positions N`` / ``[fe] positions`` reach the FE wear and report.json's fe_resolution.
"""
import csv
import json
import pickle

import pytest

import lifepredict.gears.fe_wear as fe_wear
import lifepredict.gears.life as life
import lifepredict.report.page as page
from lifepredict.cli import main
from lifepredict.errors import InputError
from lifepredict.gears.geometry import scene_from_dict
from lifepredict.gears.history_store import HISTORY_FILE
from lifepredict.report.page import REPORT_CSVS, REPORT_KEYS
from lifepredict.schema import FE_POSITIONS_MAX, load_toml

SCENE = "lifepredict/data/planetary_si3n4_10000rpm.toml"   # the documented refusal example (151 mm/s)
CAL = "lifepredict/data/si3n4_calibration.json"


@pytest.fixture
def counted(monkeypatch):
    """Counts the direct (Winkler) stage wear simulations."""
    calls = []
    real = life.simulate_wear

    def counting(*a, **k):
        calls.append(1)
        return real(*a, **k)

    monkeypatch.setattr(life, "simulate_wear", counting)
    return calls


def _run(tmp_path, capsys, *extra, out="out"):
    code = main(["report", SCENE, "--calibration", CAL, "--direct", "--out", str(tmp_path / out), "--json",
                 *extra])
    return code, capsys.readouterr()


def test_refused_run_keeps_life_limiting_point_profiles_and_warnings(tmp_path, capsys, counted):
    code, cap = _run(tmp_path, capsys)
    assert code == 2 and len(counted) == 2           # both stages simulated once
    assert cap.err.count("\n") == 1 and "outside the calibration window" in cap.err and "--force" in cap.err
    out = tmp_path / "out"
    d = json.loads((out / "report.json").read_text())
    assert json.loads(cap.out) == d                  # --json prints the REFUSED report.json, exit 2
    assert set(d) == REPORT_KEYS and d["refused"] is True and d["forced"] is False
    assert 0 < d["life_cycles"]["p10"] <= d["life_cycles"]["p50"] <= d["life_cycles"]["p90"]
    assert d["life_hours"]["p50"] > 0 and d["limiting"]["gear"] == "sun"
    assert d["window"]["limiting_point_inside"] is False and d["window"]["violations"]
    assert d["warnings"][0].startswith("REFUSED: limiting flank point is outside the calibration window")
    assert "not valid for use" in d["warnings"][0] and not any(w.startswith("EXTRAPOLATED") for w in d["warnings"])
    assert d["method"]["wear"] == "giwm" and d["surrogate"]["used"] is False and d["stages"]
    assert set(REPORT_CSVS) | {HISTORY_FILE, "report.html", "report.json"} == set(d["files"])
    assert {p.name for p in out.iterdir()} == set(d["files"])
    with open(out / "life.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["quantile"] for r in rows] == ["p10", "p50", "p90"] and all(r["extrapolated"] == "True" for r in rows)
    assert float(rows[1]["cycles"]) == pytest.approx(d["life_cycles"]["p50"])
    html = (out / "report.html").read_text()
    assert "(REFUSED)</title>" in html and "REFUSED &mdash; not valid for use" in html
    assert "REFUSED: not valid for use" in html and "Life to the allowable wear" in html


def test_forced_rerun_reuses_the_stored_histories(tmp_path, capsys, counted):
    assert _run(tmp_path, capsys)[0] == 2 and len(counted) == 2
    code, cap = _run(tmp_path, capsys, "--force")
    assert code == 0 and len(counted) == 2           # nothing simulated again
    reused = json.loads(cap.out)
    assert reused["forced"] is True and reused["refused"] is False
    assert HISTORY_FILE not in reused["files"] and not (tmp_path / "out" / HISTORY_FILE).exists()
    # the same report as a forced run from scratch
    code, cap = _run(tmp_path, capsys, "--force", out="fresh")
    assert code == 0 and len(counted) == 4
    fresh = json.loads(cap.out)
    assert reused["life_cycles"] == fresh["life_cycles"] and reused["limiting"] == fresh["limiting"]
    assert reused["warnings"] == fresh["warnings"] and reused["stages"] == fresh["stages"]


def test_a_store_for_other_inputs_or_a_foreign_file_is_not_used(tmp_path, capsys, counted):
    assert _run(tmp_path, capsys)[0] == 2
    store = tmp_path / "out" / HISTORY_FILE
    data = pickle.loads(store.read_bytes())
    store.write_bytes(pickle.dumps(dict(data, key="0" * 64)))      # stored for other inputs
    assert _run(tmp_path, capsys, "--force")[0] == 0 and len(counted) == 4
    assert _run(tmp_path, capsys)[0] == 2 and len(counted) == 6
    marker = tmp_path / "ran"

    class Evil:
        def __reduce__(self):
            return (open, (str(marker), "w"))

    store.write_bytes(pickle.dumps({"format": 1, "key": data["key"], "histories": Evil()}))
    assert _run(tmp_path, capsys, "--force")[0] == 0 and len(counted) == 8
    assert not marker.exists()                       # the restricted unpickler built nothing foreign


# ------------------------------------------------------------------ positions (item 2)
def _fake_fe(calls):
    """simulate_fe_wear on the Winkler history (the FE is minutes): records n_positions and gives an
    FE history with it, so the argument path CLI -> page -> life -> fe_wear -> report.json is checked."""
    def fake(scene, stage, kd, allowable_mm, tol=0.05, progress=None, **options):
        calls.append(options["n_positions"])
        h = life.simulate_wear(stage.geometry, stage.omega1_rad_s, stage.load_n_mm, stage.ec_mpa,
                               stage.mesh_stiffness_n_mm2, kd, (stage.meshes_per_input_rev1,
                                                                stage.meshes_per_input_rev2), allowable_mm, tol=tol)
        return fe_wear.FEFlankWearHistory(h.kd, h.allowable_mm, h.grids, h.revolutions, h.h1, h.h2,
                                          h.life_revolutions, h.first, h.last, h.n_rejected, h.warnings, fe=None,
                                          passes=[], load_roughness=0.0, n_positions=options["n_positions"])
    return fake


@pytest.mark.parametrize("flag, scene_positions, expect", [(["--positions", "6"], None, 6), ([], 8, 8),
                                                           (["--positions", "6"], 8, 6), ([], None, 12)])
def test_positions_reach_fe_resolution(tmp_path, capsys, monkeypatch, flag, scene_positions, expect):
    calls = []
    monkeypatch.setattr(fe_wear, "simulate_fe_wear", _fake_fe(calls))
    monkeypatch.setattr(page, "fe_pitch_check", lambda res: {})
    scene = SCENE
    if scene_positions is not None:
        text = open(SCENE, encoding="utf-8").read() + f"\n[fe]\npositions = {scene_positions}\n"
        scene = tmp_path / "scene.toml"
        scene.write_text(text, encoding="utf-8")
    code = main(["report", str(scene), "--calibration", CAL, "--fe", "--force", "--out", str(tmp_path / "o"),
                 "--json", *flag])
    cap = capsys.readouterr()
    assert code == 0, cap.err
    d = json.loads(cap.out)
    assert calls == [expect, expect]
    assert [s["fe_resolution"]["positions"] for s in d["stages"]] == [expect, expect]


@pytest.mark.parametrize("value, word", [("3", "--positions must be >= 4"),
                                         (str(FE_POSITIONS_MAX + 1), f"<= {FE_POSITIONS_MAX}")])
def test_positions_flag_is_checked(tmp_path, capsys, value, word):
    code = main(["report", SCENE, "--calibration", CAL, "--fe", "--positions", value, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and word in err and err.count("\n") == 1
    assert not (tmp_path / "o").exists()


def test_positions_needs_fe(tmp_path, capsys):
    assert main(["report", SCENE, "--calibration", CAL, "--positions", "6", "--out", str(tmp_path / "o")]) == 2
    assert "give it with --fe" in capsys.readouterr().err


@pytest.mark.parametrize("value, ok", [(4, True), (12, True), (FE_POSITIONS_MAX, True), (3, False),
                                       (FE_POSITIONS_MAX + 1, False), (6.0, False), (True, False)])
def test_scene_fe_positions_is_validated(value, ok):
    d = load_toml(SCENE, "gear file")
    d["fe"] = {"positions": value}
    if ok:
        assert scene_from_dict(d, "s.toml").fe_positions == value
    else:
        with pytest.raises(InputError, match="fe.positions"):
            scene_from_dict(d, "s.toml")


def test_unresolved_warning_names_the_setting():
    import inspect

    src = inspect.getsource(fe_wear.simulate_fe_wear)
    assert "--positions N" in src and "[fe] positions" in src and "with n_positions" not in src


def test_fe_refusal_then_force_reuses_the_fe_histories(tmp_path, capsys, monkeypatch):
    """--fe: the refused run stores its FE histories (without the position models), --force loads them."""
    calls = []
    monkeypatch.setattr(fe_wear, "simulate_fe_wear", _fake_fe(calls))
    monkeypatch.setattr(page, "fe_pitch_check", lambda res: {})
    argv = ["report", SCENE, "--calibration", CAL, "--fe", "--positions", "6", "--out", str(tmp_path / "o"), "--json"]
    assert main(argv) == 2 and calls == [6, 6]
    refused = json.loads(capsys.readouterr().out)
    assert refused["refused"] is True and [s["fe_resolution"]["positions"] for s in refused["stages"]] == [6, 6]
    assert main(argv + ["--force"]) == 0 and calls == [6, 6]
    forced = json.loads(capsys.readouterr().out)
    assert forced["stages"] == refused["stages"] and forced["life_cycles"] == refused["life_cycles"]
    assert main(argv[:6] + ["8"] + argv[7:]) == 2 and calls == [6, 6, 8, 8]    # other positions: other key
