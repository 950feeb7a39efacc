"""Start-up and output plumbing (issue 10): what --help imports, that --json prints the
library's numbers exactly, that the BLAS thread limit really applies, the light surrogate
reader, and the progress/logging helpers. Correctness only; the timings are in
benchmarks/bench_startup.py and docs/performance.md."""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from lifepredict.cli import main
from lifepredict.cli.common import _fast_json_bytes
from lifepredict.errors import InputError
from lifepredict.files import dumps_json, to_jsonable
from lifepredict.progress import blas_threads, configure_logging, get_logger, progress_bar, resolve_blas_threads

HEAVY = ("scipy", "pandas", "matplotlib", "sklearn", "skfem", "skops", "threadpoolctl", "tqdm", "orjson")

PIN = ["giwm", "pin", "--load", "0.2", "--radius", "0.5", "--pin-material", "si3n4", "--disc-material", "si3n4",
       "--kd", "1e-6"]


def _run_python(code: str, *args, env=None):
    full_env = dict(os.environ)
    full_env.pop("LIFEPREDICT_BLAS_THREADS", None)
    full_env.update(env or {})
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code), *args], capture_output=True, text=True,
                          timeout=120, env=full_env)


# --------------------------------------------------------------------------- --help imports
@pytest.mark.parametrize("argv", [["--help"], ["giwm", "--help"], ["fe", "wear", "--help"],
                                  ["surrogate", "predict", "--help"], ["giwm", "pin"], ["--threads", "x", "giwm"]],
                         ids=lambda a: " ".join(a))
def test_help_and_argument_errors_import_no_heavy_library(argv):
    code = """
        import json, sys
        from lifepredict.cli import main
        try:
            main(sys.argv[1:])
        except SystemExit as exc:
            code = exc.code
        else:
            code = 0
        heavy = %r
        print(json.dumps({"code": code, "loaded": sorted(m for m in sys.modules if m.split(".")[0] in heavy)}))
    """ % (HEAVY,)
    r = _run_python(code, *argv)
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["code"] in (0, 2), r.stderr          # help exits 0, an argument error 2 ...
    assert out["loaded"] == [], out["loaded"]       # ... and neither imported a heavy library


def test_input_errors_found_by_a_command_import_no_scipy():
    """A bad value the command checks itself (not argparse) exits 2 before any curve is computed:
    only the BLAS limit's threadpoolctl is loaded by then."""
    code = """
        import json, sys
        from lifepredict.cli import main
        rc = main(sys.argv[1:])
        heavy = %r
        print(json.dumps({"code": rc, "loaded": sorted(m for m in sys.modules if m.split(".")[0] in heavy)}))
    """ % (HEAVY,)
    r = _run_python(code, *PIN[:2], "--load", "-1", *PIN[4:], "--distance", "10")
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out == {"code": 2, "loaded": ["threadpoolctl"]}, (out, r.stderr)
    assert "--load" in r.stderr


# --------------------------------------------------------------------------- --json output
def test_large_giwm_json_is_the_library_result_exactly(capsys):
    """500 m at 1 mm steps: all 500 001 points (no silent thinning), every number equal to the
    float64 the library computed (json.loads of the output == the arrays' tolist())."""
    from lifepredict.physics import giwm
    from lifepredict.physics.criterion import pi_s
    from lifepredict.physics.materials import effective_modulus_mpa, resolve_material

    assert main(PIN + ["--distance", "500000", "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    si3n4 = resolve_material("si3n4", None, None, role="pin")
    ec = effective_modulus_mpa(si3n4, si3n4)
    curve = giwm.pin_wear(0.2, 0.5, ec, 1e-6, 500000.0, step_mm=1.0)
    assert got["n_points"] == len(curve) == 500_001
    for key, column in curve.columns().items():
        assert got[key] == column.tolist(), key      # identical doubles, not approximately
    assert got["final"] == json.loads(dumps_json(curve.final()))
    assert got["pi_s"] == pi_s(0.2, 0.5, ec, 1e-6, 500000.0) and got["ec_mpa"] == ec


def test_every_thins_only_when_asked(capsys):
    assert main(PIN + ["--distance", "1000", "--every", "100", "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    assert got["distance_mm"] == [float(s) for s in range(0, 1001, 100)]   # first and last kept


def test_fast_json_equals_json_dumps_on_awkward_values():
    a = np.linspace(0.0, 1.0, 7)
    payload = {
        "f64": a * 1e-7, "nonfinite": np.array([1.5, np.nan, np.inf, -np.inf]), "f32": a.astype(np.float32),
        "f16": a.astype(np.float16), "strided": np.arange(20.0)[::3], "fortran": np.asfortranarray(np.eye(3)),
        "int": np.arange(5, dtype=np.int32), "bool": np.array([True, False]), "zero_d": np.array(2.5),
        "scalars": [np.float64(0.1), np.float32(0.1), np.int64(7), np.bool_(True), float("nan"), 1e-6, 1e22],
        3: "int key", "nested": ({"x": np.array([[1.0, 2.0], [3.0, 4.0]])}, None, "text"), "empty": np.zeros(0),
    }
    want = json.loads(dumps_json(payload))
    text = _fast_json_bytes(payload).decode()
    assert json.loads(text) == want
    assert "NaN" not in text and "Infinity" not in text          # strict JSON either way
    # something orjson cannot write (a big int) falls back to the standard encoder
    assert json.loads(_fast_json_bytes({"big": 2**70})) == {"big": 2**70}


# --------------------------------------------------------------------------- BLAS threads
_SPY = """
    import json, sys
    from lifepredict.cli import giwm_cmd, main
    def spy(args):
        import scipy.linalg  # a BLAS loaded inside the command (lazy imports)
        from threadpoolctl import threadpool_info
        print(json.dumps(sorted({i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"})))
        return 0
    giwm_cmd.handler = spy
    sys.exit(main(sys.argv[1:]))
"""


@pytest.mark.parametrize("flags, env, want", [
    ([], {}, [1]),                                               # the default: one thread
    (["--threads", "1"], {"OPENBLAS_NUM_THREADS": "2"}, [1]),    # the flag wins over OpenBLAS' own variable
    (["--threads", "2"], {}, [2]),
    ([], {"LIFEPREDICT_BLAS_THREADS": "2"}, [2]),                # the environment variable
    (["--threads", "1"], {"LIFEPREDICT_BLAS_THREADS": "2"}, [1]),  # the flag wins over the variable
])
def test_thread_limit_reaches_every_blas_inside_a_command(flags, env, want):
    r = _run_python(_SPY, *flags, *PIN, "--distance", "10", env=env)
    assert r.returncode == 0, r.stderr
    # numpy's and scipy's OpenBLAS (two libraries on the wheels) both at the limit
    assert json.loads(r.stdout.strip().splitlines()[-1]) == want


def test_first_batch_prediction_of_a_fresh_process_runs_on_one_blas_thread():
    """The surrogate's GP limits BLAS to one thread for several rows (surrogate.gp.FittedGP.predict);
    the limit must reach scipy's BLAS (solve_triangular) in a fresh process, where nothing has
    loaded scipy yet: the first batch there equals the one-thread result here, exactly."""
    from threadpoolctl import threadpool_limits

    from surrogate.build import DEFAULT_MODEL
    from surrogate.persist import load_model

    code = """
        import json
        import numpy as np
        from surrogate.build import DEFAULT_MODEL
        from surrogate.persist import load_model
        g = load_model(DEFAULT_MODEL).gp_
        Z = np.random.default_rng(7).uniform([-3, -7, 0], [1, -4, 2], size=(300, 3))
        m, s = g.predict(Z)
        print(json.dumps([m.tolist(), s.tolist()]))
    """
    r = _run_python(code, env={"OPENBLAS_NUM_THREADS": "2"})
    assert r.returncode == 0, r.stderr
    m, s = json.loads(r.stdout.strip().splitlines()[-1])
    import scipy.linalg  # noqa: F401  (loaded before the limit is set, so that the limit covers its BLAS)

    g = load_model(DEFAULT_MODEL).gp_
    Z = np.random.default_rng(7).uniform([-3, -7, 0], [1, -4, 2], size=(300, 3))
    with threadpool_limits(limits=1):
        m_ref, s_ref = g._predict(Z, True)
    assert m == m_ref.tolist() and s == s_ref.tolist()


def test_bad_thread_settings_are_one_line_errors():
    r = _run_python(_SPY, *PIN, "--distance", "10", env={"LIFEPREDICT_BLAS_THREADS": "many"})
    assert r.returncode == 2 and "LIFEPREDICT_BLAS_THREADS" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    r = _run_python(_SPY, "--threads", "-1", *PIN)
    assert r.returncode == 2 and "--threads" in r.stderr
    with pytest.raises(InputError, match="integer >= 0"):
        resolve_blas_threads(-2)
    assert resolve_blas_threads(0) is None and resolve_blas_threads(3) == 3


def test_blas_threads_context_restores_the_environment(monkeypatch):
    monkeypatch.setenv("OMP_NUM_THREADS", "7")
    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    with blas_threads(1, whole_process=True) as n:
        assert n == 1 and os.environ["OPENBLAS_NUM_THREADS"] == "1" and os.environ["OMP_NUM_THREADS"] == "1"
    assert os.environ["OMP_NUM_THREADS"] == "7" and "OPENBLAS_NUM_THREADS" not in os.environ
    with blas_threads(0) as n:   # no limit: nothing touched
        assert n is None and os.environ["OMP_NUM_THREADS"] == "7"
    with blas_threads(1) as n:   # a library call: only the pools already loaded, no variables
        assert n == 1 and os.environ["OMP_NUM_THREADS"] == "7" and "OPENBLAS_NUM_THREADS" not in os.environ


# --------------------------------------------------------------------------- progress and logging
def test_progress_bar_goes_to_stderr_and_obeys_the_switches(capsys):
    with progress_bar(4.0, "wear", enabled=True, unit="mm", mininterval=0) as bar:
        for _ in range(4):
            bar.update(1.0)
    out, err = capsys.readouterr()
    assert out == "" and "wear" in err and "4/4 mm" in err
    with progress_bar(4, "quiet", enabled=False) as bar:
        bar.update(4)
    assert capsys.readouterr() == ("", "")


def test_logging_reaches_stderr_and_quiet_keeps_warnings(capsys):
    configure_logging(quiet=False)
    log = get_logger("fem.wear")
    assert log.name == "lifepredict.fem.wear"
    log.info("re-meshed at s = 1 mm")
    configure_logging(quiet=True)
    log.info("hidden")
    log.warning("kept")
    configure_logging(quiet=False)
    out, err = capsys.readouterr()
    assert out == "" and err.splitlines() == ["re-meshed at s = 1 mm", "kept"]


# --------------------------------------------------------------------------- surrogate load
def _same(x, y, where="$"):
    """Differences between two object trees (types, array dtypes/shapes/values, attributes)."""
    if type(x) is not type(y):
        return [f"{where}: {type(x).__name__} vs {type(y).__name__}"]
    if isinstance(x, np.ndarray):
        ok = x.dtype == y.dtype and x.shape == y.shape and np.array_equal(x, y, equal_nan=x.dtype.kind == "f")
        return [] if ok else [where]
    if isinstance(x, dict):
        if list(x) != list(y):
            return [f"{where}: keys {list(x)} vs {list(y)}"]
        return [d for k in x for d in _same(x[k], y[k], f"{where}.{k}")]
    if isinstance(x, (list, tuple)):
        if len(x) != len(y):
            return [f"{where}: length"]
        return [d for i, (u, v) in enumerate(zip(x, y)) for d in _same(u, v, f"{where}[{i}]")]
    if isinstance(x, np.random.RandomState):
        return _same(x.get_state(legacy=False), y.get_state(legacy=False), where)
    if hasattr(x, "__dict__") and not isinstance(x, type):
        return _same(vars(x), vars(y), where)
    if isinstance(x, float) and math.isnan(x):
        return [] if math.isnan(y) else [where]
    return [] if x == y else [f"{where}: {x!r} != {y!r}"]


def test_light_surrogate_reader_builds_what_skops_builds():
    from surrogate.build import DEFAULT_MODEL
    from surrogate.persist import _load_with_skops, read_skops_light

    from surrogate.gp import FittedGP

    light, full = read_skops_light(DEFAULT_MODEL), _load_with_skops(DEFAULT_MODEL)
    assert _same(light, full) == []
    assert type(light.gp_) is FittedGP and light.gp_.L.shape == (light.n_training_points_,) * 2


def test_shared_objects_stay_shared_and_distinct_ones_distinct(tmp_path):
    """skops writes an object met twice once (``__id__``); the light reader builds it once too,
    and two equal but distinct objects stay two (the memo is by id, not by value)."""
    import skops.io as sio

    from surrogate.persist import read_skops_light

    a, b = np.arange(3.0), np.arange(3.0)
    sio.dump({"x": [a, a, b]}, tmp_path / "shared.skops")
    light = read_skops_light(tmp_path / "shared.skops")
    assert _same(light, sio.load(tmp_path / "shared.skops")) == []
    assert light["x"][0] is light["x"][1] and light["x"][0] is not light["x"][2]


def test_loading_the_shipped_model_does_not_import_skops():
    r = _run_python("""
        import sys
        from surrogate.build import DEFAULT_MODEL
        from surrogate.persist import load_model
        model = load_model(DEFAULT_MODEL)
        print(type(model).__name__, "skops" in sys.modules)
    """)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["WearSurrogate", "False"]


def test_loading_and_querying_the_shipped_model_import_no_sklearn():
    """The GP is numpy arrays (surrogate.gp.FittedGP): neither loading the shipped model nor a
    query (in and beyond the trained Pi_s, two rows: the BLAS-limited path) imports
    scikit-learn or skops; the CLI's ``surrogate predict`` neither."""
    r = _run_python("""
        import json, sys
        from surrogate.build import DEFAULT_MODEL
        from surrogate.persist import load_model
        heavy = %r
        loaded = lambda: sorted({m.split(".")[0] for m in sys.modules if m.split(".")[0] in heavy})
        model = load_model(DEFAULT_MODEL)
        after_load = loaded()
        res = model.query(load_n=0.4, radius_mm=0.794, ec_mpa=161290.0, kd=13.5e-9, friction=0.0,
                          cycles=[10.0, 1e4], sliding_per_cycle_mm=18.85, velocity_mm_s=400.0,
                          allow_extrapolation=True)
        print(json.dumps([after_load, loaded(), bool(res.wear_depth_mm.size == 2)]))
    """ % (("sklearn", "skops"),))
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout.strip().splitlines()[-1]) == [[], [], True]
    r = _run_python("""
        import json, sys
        from lifepredict.cli import main
        rc = main(sys.argv[1:])
        print(json.dumps([rc, sorted({m.split(".")[0] for m in sys.modules if m.split(".")[0] in %r})]))
    """ % (("sklearn", "skops"),), "surrogate", "predict", "--load", "0.2", "--radius", "0.794", "--pin-material",
                    "si3n4", "--disc-material", "si3n4", "--friction", "0.5", "--track-radius", "3", "--velocity", "400",
                    "--cycles", "10,1000", "--kd", "1.35e-8", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout.strip().splitlines()[-1]) == [0, []]


def test_unknown_node_kinds_go_through_skops(tmp_path):
    """A file the light reader does not know (here: a set, a node kind WearSurrogate never
    writes) is read by skops, whose audit still refuses it: the allow-list holds either way."""
    import skops.io as sio

    from surrogate.persist import _NotLight, load_model, read_skops_light

    sio.dump({"s": {1, 2}}, tmp_path / "set.skops")
    with pytest.raises(_NotLight):
        read_skops_light(tmp_path / "set.skops")
    with pytest.raises(InputError, match="not a WearSurrogate"):
        load_model(tmp_path / "set.skops")   # builtins.set is skops-trusted: loads, then refused by type


def test_quiet_silences_the_commands_progress_lines(capsys, tmp_path):
    assert main(PIN + ["--distance", "10", "--csv", str(tmp_path / "a.csv")]) == 0
    assert "giwm: wrote" in capsys.readouterr().err
    try:
        assert main(["--quiet"] + PIN + ["--distance", "10", "--csv", str(tmp_path / "b.csv")]) == 0
    finally:
        configure_logging(quiet=False)  # leave the process as the other tests expect it
    assert capsys.readouterr().err == "" and (tmp_path / "b.csv").exists()


def test_json_on_a_non_utf8_stdout_stays_ascii():
    """orjson writes raw UTF-8; a stdout in another encoding gets the standard encoder's escapes."""
    r = _run_python("""
        import io, json, sys
        from lifepredict.cli.common import emit
        class A: json = True
        sys.stdout = io.TextIOWrapper(io.BytesIO(), encoding="ascii")
        emit(A, {"ref": "theory \\u00a76.1", "x": __import__("numpy").arange(3.0)})
        sys.stdout.flush()
        raw = sys.stdout.buffer.getvalue()
        sys.stdout = sys.__stdout__
        print(json.dumps([raw.decode("ascii"), json.loads(raw)]))
    """)
    assert r.returncode == 0, r.stderr
    raw, parsed = json.loads(r.stdout)
    assert "\\u00a7" in raw and parsed == {"ref": "theory \u00a76.1", "x": [0.0, 1.0, 2.0]}
