"""The versions a result was computed with travel with it (lifepredict.versions).

The reference for every recorded version is the installed distribution's own metadata
(importlib.metadata), not our record of it.
"""
import json
import platform
from importlib.metadata import version

import pytest

from lifepredict.cli import main
from lifepredict.versions import LIBRARIES, library_versions, release_series, version_mismatch

CORE = ("numpy", "scipy", "scikit-learn", "scikit-fem")


def test_library_versions_are_the_installed_ones():
    v = library_versions()
    assert v["python"] == platform.python_version()
    assert set(LIBRARIES) <= set(v) and all(v[k] == version(k) for k in CORE + ("lifepredict",))


def test_cli_version_prints_every_library(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    out = capsys.readouterr().out.splitlines()
    assert exc.value.code == 0
    assert out[0] == f"lifepredict {version('lifepredict')}"
    assert {f"python {platform.python_version()}", *(f"{k} {version(k)}" for k in CORE)} <= {s.strip() for s in out}


@pytest.mark.parametrize("text,series", [("2.4.6", "2"), ("1.17.1", "1"), ("0.16.0", "0.16"), ("12.0.2", "12"),
                                         ("3.1.2rc1", "3"), ("0.9", "0.9"), ("dev", "dev")])
def test_release_series(text, series):
    assert release_series(text) == series


def test_a_mismatch_is_one_line_naming_the_library():
    here = library_versions()
    assert version_mismatch(dict(here), "model X") is None
    # a patch release apart is the same series: no line
    same_series = dict(here, numpy=release_series(here["numpy"]) + ".999")
    assert version_mismatch(same_series, "model X") is None
    old = dict(here, numpy="1.26.4", **{"scikit-learn": "0.24.2"})
    line = version_mismatch(old, "model X")
    assert "\n" not in line and line.startswith("model X was made with ")
    assert f"numpy 1.26.4 (here {here['numpy']})" in line and "scikit-learn 0.24.2" in line
    assert "scipy" not in line
    assert "records no library versions" in version_mismatch(None, "model Y")


def test_fe_checkpoint_records_the_versions(tmp_path):
    from fem.checkpoint import inputs_path, start_run

    ck = tmp_path / "run.npz"
    start_run(ck, {"load_n": 0.2})
    rec = json.loads(inputs_path(ck).read_text())
    assert rec["versions"]["numpy"] == version("numpy") and rec["versions"]["scikit-fem"] == version("scikit-fem")


def test_a_built_model_and_its_card_record_the_versions(tmp_path):
    from surrogate.build import build_surrogate, model_card

    res = build_surrogate(tmp_path / "m", simulator="giwm", n_cases=4, low_fidelity=None)
    card = model_card(res)
    assert card["versions"]["scikit-learn"] == version("scikit-learn")
    assert res.model.provenance_["versions"] == card["versions"]
    assert res.sweep.provenance["versions"]["numpy"] == version("numpy")


def test_a_model_built_under_other_major_versions_says_so_in_one_line(tmp_path, caplog):
    import logging

    from surrogate.build import build_surrogate
    from surrogate.persist import load_model, save_model

    res = build_surrogate(tmp_path / "m", simulator="giwm", n_cases=4, low_fidelity=None)
    with caplog.at_level(logging.DEBUG):
        load_model(res.path)
    assert not [r for r in caplog.records if r.levelno >= logging.WARNING]   # built here: nothing to say
    res.model.provenance_["versions"] = dict(library_versions(), numpy="1.26.4")
    save_model(res.model, tmp_path / "old.skops")
    caplog.clear()
    with caplog.at_level(logging.WARNING):
        load_model(tmp_path / "old.skops")
    lines = [r.getMessage() for r in caplog.records if r.levelno >= logging.WARNING]
    assert len(lines) == 1 and "\n" not in lines[0] and "numpy 1.26.4" in lines[0] and "old.skops" in lines[0]
