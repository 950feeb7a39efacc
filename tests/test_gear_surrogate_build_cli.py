"""``lifepredict surrogate build-gear``: the gear surrogate rebuilt by one command, resumable from the
cached runs, locally and on a running Dask cluster (issue 22, item 4).

What is tested is the build's bookkeeping, not the FE physics (tests/test_gear_fe_wear.py and
tests/test_gear_surrogate.py do that): which runs are run, which are reused, what the card says.
One FE flank wear run takes ~1 min and more than 8 GB of address space on this box, too much for
a test of caching, so the FE run of each design point is replaced (``_fe_as_winkler``) by the real
Winkler simulation of the same point, counted: the sweep, its cache, the fit, the held-out check
and the card are the build's own. A tiny seeded DOE: 2 training + 1 held-out FE points, 2 Winkler.
"""
from __future__ import annotations

import json
import threading

import pytest

import lifepredict.gears.surrogate_doe as doe
from lifepredict.cli import main

TINY = ["--fe-cases", "2", "--fe-seeds", "20", "--holdout-cases", "1", "--holdout-seeds", "27",
        "--winkler-cases", "2", "--no-extra"]


@pytest.fixture
def fe_runs(monkeypatch):
    """Counts the FE runs the build asks for; each runs the Winkler simulation of its point (module doc)."""
    count = {"n": 0}
    lock = threading.Lock()
    real = doe._run

    def fe_as_winkler(method, scene, st, case, tol):
        if method == "fe":
            with lock:
                count["n"] += 1
            method = "winkler"
        return real(method, scene, st, case, tol)

    monkeypatch.setattr(doe, "_run", fe_as_winkler)
    return count


def _build(tmp_path, capsys, *extra):
    rc = main(["surrogate", "build-gear", "--work", str(tmp_path / "work"), "--model",
               str(tmp_path / "model" / "gear.skops"), *TINY, *extra, "--json"])
    assert rc == 0
    return json.loads(capsys.readouterr().out)


def test_build_gear_resumes_from_cached_runs(tmp_path, capsys, fe_runs):
    first = _build(tmp_path, capsys)
    assert fe_runs["n"] == 3 and first["fe_runs"] == 3 and first["fe_runs_run"] == 3 and first["fe_runs_reused"] == 0
    card = json.loads((tmp_path / "model" / "gear.json").read_text())
    assert card["build"]["fe_runs"] == 3 and card["build"]["wall_s"] > 0
    assert card["build"]["command"].startswith("lifepredict surrogate build-gear")
    assert card["holdout"]["n"] == 1
    # the same command again: every FE run is read back, none is run
    second = _build(tmp_path, capsys)
    assert fe_runs["n"] == 3 and second["fe_runs_run"] == 0 and second["fe_runs_reused"] == 3
    # an interrupted build (one finished run missing) runs exactly that one
    cases = sorted((tmp_path / "work" / "fe" / "cases").glob("*.parquet"))
    assert len(cases) == 3
    cases[0].unlink()
    third = _build(tmp_path, capsys)
    assert fe_runs["n"] == 4 and third["fe_runs_run"] == 1 and third["fe_runs_reused"] == 2
    # the model the build wrote loads and answers as the shipped one does
    from lifepredict.gears.surrogate_model import GearWearSurrogate
    from surrogate.persist import load_estimator

    model = load_estimator(tmp_path / "model" / "gear.skops", GearWearSurrogate)
    assert model.n_fe_runs_ == 2


def test_build_gear_on_a_running_dask_cluster(tmp_path, capsys, fe_runs):
    """--dask-scheduler: the runs go to a scheduler and workers this test starts (threads of this
    process, so the count above sees them); a rerun on the cluster reuses them."""
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        first = _build(tmp_path, capsys, "--dask-scheduler", cluster.scheduler_address)
        assert fe_runs["n"] == 3 and first["fe_runs_run"] == 3
        card = json.loads((tmp_path / "model" / "gear.json").read_text())
        assert card["build"]["backend"] == "dask" and card["build"]["dask_scheduler"] == cluster.scheduler_address
        again = _build(tmp_path, capsys, "--dask-scheduler", cluster.scheduler_address)
        assert fe_runs["n"] == 3 and again["fe_runs_reused"] == 3


def test_build_gear_refuses_bad_flags(tmp_path, capsys):
    assert main(["surrogate", "build-gear", "--work", str(tmp_path / "w"), "--fe-seeds", "a,b"]) == 2
    assert "--fe-seeds" in capsys.readouterr().err
    assert main(["surrogate", "build-gear", "--work", str(tmp_path / "w"), "--dask-scheduler", "no scheduler"]) == 2
    assert not (tmp_path / "w").exists()
