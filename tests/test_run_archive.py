"""Finished runs carried between machines (``surrogate.run_archive``, ``surrogate export-runs``,
``build-gear --runs-from``): an imported run is the very file the sweep wrote (bytes compared), a run the
work directory has is kept, a build resumed from an archive runs nothing the archive holds, and an
archive with a name outside SWEEP/cases/KEY.parquet is refused before anything is written."""
from __future__ import annotations

import json
import zipfile

import pandas as pd
import pytest

from lifepredict.cli import main
from spies import count_calls
from lifepredict.errors import InputError
from lifepredict.versions import library_versions
from surrogate.run_archive import MANIFEST, export_runs, import_runs, manifest_mismatch, read_manifest, run_files


def _work(root, runs: dict):
    """A work directory of parquet runs {relative name: frame}."""
    for name, frame in runs.items():
        p = root / name
        p.parent.mkdir(parents=True, exist_ok=True)
        frame.to_parquet(p, index=False)
    return root


RUNS = {"fe/cases/" + "ab" * 10 + ".parquet": pd.DataFrame({"tau": [0.0, 0.1, 0.2], "wear": [0.0, 0.01, 0.02]}),
        "fe/cases/" + "cd" * 10 + ".parquet": pd.DataFrame({"state": [-1], "failed": ["InputError: x"]}),
        "winkler/cases/" + "ef" * 10 + ".parquet": pd.DataFrame({"tau": [0.0, 1.0], "wear": [0.0, 0.05]})}


def test_an_imported_run_is_the_file_the_sweep_wrote(tmp_path):
    src = _work(tmp_path / "a", RUNS)
    (src / "fe" / "model.json").write_text("{}")         # not a run: not exported
    assert export_runs(src, tmp_path / "runs.zip") == 3
    dst = tmp_path / "b"
    assert import_runs(tmp_path / "runs.zip", dst) == (3, 0)
    assert [p.relative_to(dst).as_posix() for p in run_files(dst)] == sorted(RUNS)
    for name in RUNS:
        assert (dst / name).read_bytes() == (src / name).read_bytes()
    assert import_runs(tmp_path / "runs.zip", dst) == (0, 3)   # a second import writes nothing


def test_a_run_the_work_directory_has_is_kept(tmp_path):
    src = _work(tmp_path / "a", RUNS)
    export_runs(src, tmp_path / "runs.zip")
    name = next(iter(RUNS))
    mine = pd.DataFrame({"tau": [9.0]})
    dst = _work(tmp_path / "b", {name: mine})
    before = (dst / name).read_bytes()
    assert import_runs(tmp_path / "runs.zip", dst) == (2, 1)
    assert (dst / name).read_bytes() == before


@pytest.mark.parametrize("member", ["../outside.parquet", "fe/cases/../../x.parquet", "fe/cases/NOTHEX.parquet",
                                    "/abs/cases/" + "ab" * 10 + ".parquet", "fe/model.json"])
def test_an_archive_with_a_foreign_name_is_refused_whole(tmp_path, member):
    bad = tmp_path / "bad.zip"
    with zipfile.ZipFile(bad, "w") as z:
        z.writestr("fe/cases/" + "ab" * 10 + ".parquet", b"x")
        z.writestr(member, b"y")
    with pytest.raises(InputError, match="refused, nothing written"):
        import_runs(bad, tmp_path / "w")
    assert not (tmp_path / "w").exists() and not (tmp_path / "outside.parquet").exists()


def test_not_an_archive_is_one_line(tmp_path):
    (tmp_path / "x.zip").write_text("not a zip")
    with pytest.raises(InputError, match="not a zip file"):
        import_runs(tmp_path / "x.zip", tmp_path / "w")
    with pytest.raises(InputError, match="no such file"):
        import_runs(tmp_path / "missing.zip", tmp_path / "w")
    with pytest.raises(InputError, match="no finished runs"):
        export_runs(tmp_path / "empty", tmp_path / "e.zip")


def test_a_sweep_resumed_from_an_archive_runs_nothing_it_holds(tmp_path, monkeypatch):
    """Three Winkler runs of the gear surrogate's sweep (``surrogate_doe.run_sweep``, the runner build-gear
    uses for FE and Winkler alike), exported; the same sweep in an empty work directory after the import runs
    no simulation (counted) and returns the same table."""
    import lifepredict.gears.surrogate_doe as doe
    from lifepredict.gears.surrogate_build import MICRO_GEAR_SPACE

    design, _ = doe.valid_design(MICRO_GEAR_SPACE, 3, seed=5)
    first = doe.run_sweep(tmp_path / "w1" / "winkler", design, "winkler")
    assert export_runs(tmp_path / "w1", tmp_path / "r.zip") == 3
    assert import_runs(tmp_path / "r.zip", tmp_path / "w2") == (3, 0)
    calls = count_calls(monkeypatch, doe, "simulate")
    again = doe.run_sweep(tmp_path / "w2" / "winkler", design, "winkler")
    assert calls["n"] == 0
    pd.testing.assert_frame_equal(again, first)


def test_export_runs_command(tmp_path, capsys):
    """``surrogate export-runs`` writes the archive ``build-gear --runs-from`` reads, and says how many runs."""
    _work(tmp_path / "w", RUNS)
    assert main(["surrogate", "export-runs", "--work", str(tmp_path / "w"), "--out", str(tmp_path / "r.zip"),
                 "--json"]) == 0
    from lifepredict.gears.surrogate_doe import fe_code_digest

    assert json.loads(capsys.readouterr().out) == {"archive": str(tmp_path / "r.zip"), "runs": 3,
                                                   "fe_code_digest": fe_code_digest()}
    with zipfile.ZipFile(tmp_path / "r.zip") as z:
        assert sorted(z.namelist()) == sorted([*RUNS, MANIFEST])
    manifest = read_manifest(tmp_path / "r.zip")
    assert manifest["fe_code_digest"] == fe_code_digest() and manifest["runs"] == 3
    assert manifest["versions"] == library_versions()
    assert main(["surrogate", "export-runs", "--work", str(tmp_path / "none"), "--out", str(tmp_path / "e.zip")]) == 2


def test_the_manifest_travels_and_is_not_a_run(tmp_path):
    src = _work(tmp_path / "a", RUNS)
    export_runs(src, tmp_path / "runs.zip", manifest={"fe_code_digest": "d1", "versions": {"numpy": "2.4.6"}})
    assert read_manifest(tmp_path / "runs.zip") == {"fe_code_digest": "d1", "versions": {"numpy": "2.4.6"}, "runs": 3}
    assert import_runs(tmp_path / "runs.zip", tmp_path / "b") == (3, 0)      # the manifest is not written as a run
    assert not (tmp_path / "b" / MANIFEST).exists()
    export_runs(src, tmp_path / "bare.zip")
    assert read_manifest(tmp_path / "bare.zip") is None
    broken = tmp_path / "broken.zip"
    with zipfile.ZipFile(broken, "w") as z:
        z.writestr(MANIFEST, b"{not json")
    with pytest.raises(InputError, match="MANIFEST.json is not JSON"):
        read_manifest(broken)


def test_a_manifest_of_other_code_names_what_to_install():
    """A run's key holds the FE code digest, and that digest holds the library versions
    (``surrogate_doe.case_key``): an archive made with another numpy is not reused, and the line says which
    numpy would reuse it; with the same versions it is the FE code that differs."""
    here = {"fe_code_digest": "aaa", "versions": {"python": "3.11.7", "numpy": "2.5.0", "scipy": "1.17.1"}}
    assert manifest_mismatch(None, here) is None
    assert manifest_mismatch({**here}, here) is None
    other = {"fe_code_digest": "bbb", "versions": {"python": "3.11.7", "numpy": "2.4.6", "scipy": "1.17.1"},
             "provenance": {"git_commit": "0123456789abcdef"}}
    line = manifest_mismatch(other, here)
    assert "numpy 2.4.6 (here 2.5.0)" in line and "install numpy==2.4.6" in line and "scipy" not in line
    assert "commit 0123456789ab" in line
    same_libs = {**other, "versions": here["versions"]}
    assert "made by other FE code" in manifest_mismatch(same_libs, here)
    other_python = {**other, "versions": {**here["versions"], "python": "3.12.1"}}
    assert "python 3.12.1 (here 3.11.7)" in manifest_mismatch(other_python, here)
    assert "install" not in manifest_mismatch(other_python, here)      # a Python is not a pip pin


def test_build_gear_runs_from_an_archive_of_other_code_warns(tmp_path, capsys):
    """``build-gear --runs-from`` (``runs_cmd.import_into_work``, called before the build) with an archive whose
    manifest names another FE code digest says its FE runs will not be reused; with this install's own
    manifest it says nothing more than the count."""
    from types import SimpleNamespace

    from lifepredict.cli.runs_cmd import import_into_work
    from lifepredict.gears.surrogate_doe import run_manifest

    src = _work(tmp_path / "a", RUNS)
    export_runs(src, tmp_path / "old.zip", manifest={"fe_code_digest": "not-this-code", "versions": {}})
    import_into_work(SimpleNamespace(runs_from=str(tmp_path / "old.zip"), work=str(tmp_path / "w1")))
    err = capsys.readouterr().err
    assert "3 runs written from" in err and "old.zip: the archive's FE runs will not be reused here" in err
    export_runs(src, tmp_path / "mine.zip", manifest=run_manifest())
    import_into_work(SimpleNamespace(runs_from=[str(tmp_path / "mine.zip")], work=str(tmp_path / "w2")))
    err = capsys.readouterr().err
    assert "3 runs written from" in err and "warning" not in err


def test_runs_from_several_archives(tmp_path, capsys):
    """``--runs-from`` repeated: a build spread over sessions carries one archive per session, each with that
    session's new runs; every archive's runs that --work lacks are written."""
    names = sorted(RUNS)
    _work(tmp_path / "s1", {n: RUNS[n] for n in names[:2]})
    _work(tmp_path / "s2", {n: RUNS[n] for n in names[1:]})     # one run in both
    export_runs(tmp_path / "s1", tmp_path / "p1.zip")
    export_runs(tmp_path / "s2", tmp_path / "p2.zip")
    from lifepredict.cli import build_parser
    from lifepredict.cli.runs_cmd import import_into_work

    args = build_parser().parse_args(["surrogate", "build-gear", "--work", str(tmp_path / "w"), "--model", "m.skops",
                                      "--runs-from", str(tmp_path / "p1.zip"), "--runs-from", str(tmp_path / "p2.zip")])
    assert args.runs_from == [str(tmp_path / "p1.zip"), str(tmp_path / "p2.zip")]
    import_into_work(args)
    err = capsys.readouterr().err
    assert "2 runs written from" in err and "1 runs written from" in err and "(1 already in" in err
    assert [p.relative_to(tmp_path / "w").as_posix() for p in run_files(tmp_path / "w")] == names
