"""lifepredict design: sweep over the shipped planetary example.

Cost: every test shares one result cache (module fixture), so the wear simulation of the
one geometry the sweeps share runs once (a few seconds); the rest is exact scaling,
worn-profile mesh passes and the report / direct runs the tests compare with.

References: the wear law is Archard's, linear in the load, so at one geometry the life is
exactly proportional to face width / torque (q = F_n / b) and independent of the elastic
constants; Hertz line contact p_max ~ sqrt(q Ec) (Johnson eq. 4.45). These are checked
against the direct simulation (gears.life.predict_life) and the report, not against the
fast model itself.
"""
from __future__ import annotations

import base64
import json
import math
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from lifepredict.cli import main
from lifepredict.design.model import Design, DirectLifeModel
from lifepredict.design.scaled_model import ScaledLifeModel
from lifepredict.design.spec import apply_design, content_hash, design_points, parse_vary
from lifepredict.errors import InputError
from lifepredict.design.sweep import DESIGN_KEYS, Target, calibration_from_options, read_base, run_design
from lifepredict.report.page import run_report, shipped_scene_path

GEAR = shipped_scene_path()
#: design requires a calibration, as report does (issue 20): the shipped one for these Si3N4 gears
SI_CAL = ["--calibration", str(GEAR.parent / "si3n4_calibration.json")]
# kD of the shipped calibration with a window wide enough that these designs are inside it
# (the shipped window refuses the example: its limiting point slides at 151 mm/s < 200 mm/s)
KD, KD_CI, WINDOW = 1.35e-8, "1.2e-8:1.5e-8", "1:2000,100:1000"
FW = "scene.face_width_mm=0.3:0.7:3"
# a torque axis is a requirement axis (issue 23): the base file's 0.5 N*mm is on this grid, so the
# recommendation (at the required torque) is one of the 9 designs
TQ = "operation.input_torque_n_mm=0.4:0.6:3"
TARGET_H = 0.4


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("design-cache")


@pytest.fixture(scope="module")
def cal():
    return calibration_from_options(None, KD, WINDOW, KD_CI)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory, cache, cal):
    out = tmp_path_factory.mktemp("design-out")
    # the Winkler-exact scaled model (the default is the gear surrogate: tests/test_design_surrogate.py)
    payload = run_design(GEAR, [FW, TQ], cal, out, Target(hours=TARGET_H), "p10", verify_k=1, cache_dir=cache,
                         method="scaled")
    return out, payload, pd.read_csv(out / "designs.csv")


def test_two_key_sweep_shapes_and_monotone_life(sweep):
    out, payload, df = sweep
    assert payload["designs"] == 9 and len(df) == 9 and payload["valid"] == 9
    assert pd.read_parquet(out / "designs.parquet").shape == df.shape
    for col in ("scene.face_width_mm", "operation.input_torque_n_mm", "valid", "reason", "life_cycles_p10",
                "life_hours_p90", "limiting_gear", "window_share", "in_window", "method", "feasible"):
        assert col in df.columns
    grid = df.pivot(index="scene.face_width_mm", columns="operation.input_torque_n_mm", values="life_cycles_p10")
    assert grid.shape == (3, 3)
    assert np.all(np.diff(grid.to_numpy(), axis=0) > 0)  # more face width -> longer
    assert np.all(np.diff(grid.to_numpy(), axis=1) < 0)  # more torque -> shorter
    # Archard, linear in q = F_n / b: life * torque / face width is one constant (float rounding)
    c = df["life_cycles_p10"] * df["operation.input_torque_n_mm"] / df["scene.face_width_mm"]
    assert np.ptp(c) / c.mean() < 1e-9
    assert (df["life_cycles_p10"] < df["life_cycles_p50"]).all()
    assert (df["life_cycles_p50"] < df["life_cycles_p90"]).all()
    assert (df["extrapolated"] == ~df["in_window"]).all()


def test_best_meets_target_and_equals_report(sweep, cal, tmp_path):
    out, payload, df = sweep
    best = payload["best"]
    assert best is not None and best["life_hours"]["p10"] >= TARGET_H and best["in_window"]
    feas = df[df["feasible"]]
    # smallest stage volume among the feasible designs (ties: longest life)
    assert math.isclose(best["volume_mm3"], feas["volume_mm3"].min(), rel_tol=1e-12)
    # the sweep's life model is the direct Winkler simulation: report's --direct path (by default
    # report takes the gear wear surrogate inside its envelope, c0bb138, a different wear model)
    rep = run_report(out / "best_design.toml", cal, tmp_path / "rep", surrogate=False)
    for q in ("p10", "p50", "p90"):
        # the issue allows 1 %; the scaling is exact, so this agrees to float rounding
        assert best["life_cycles"][q] == pytest.approx(rep["life_cycles"][q], rel=1e-2)
        assert best["life_cycles"][q] == pytest.approx(rep["life_cycles"][q], rel=1e-9)
    assert rep["limiting"]["gear"] == best["limiting"]["gear"]
    # --verify checks the scaled sweep one step up the fidelity chain (design.verify): what plain report
    # runs, the gear wear surrogate (an independent model: the error is the models' difference, not 0)
    ver = payload["verification"]
    assert ver["k"] == 1 and ver["reference_model"] == "report" and ver["window_verdicts_agree"]
    row = ver["rows"][0]
    assert row["index"] == best["index"] and row["independent"] is True and row["reference"] == "surrogate"
    rep_s = run_report(out / "best_design.toml", cal, tmp_path / "rep-s")
    assert rep_s["surrogate"]["used"] is True
    # the reference is report's own computation on the same scene: equal to round-off (1e-9 as above)
    assert row["life_reference_cycles"] == pytest.approx(rep_s["life_cycles"]["p10"], rel=1e-9)
    assert ver["max_life_error"] == pytest.approx(abs(rep_s["life_cycles"]["p10"] / best["life_cycles"]["p10"] - 1),
                                                  rel=1e-6)


def test_sensitivity_and_torque_capacity_follow_archard(sweep):
    _, payload, _ = sweep
    sens = {s["key"]: s["dlnlife_dlnkey"] for s in payload["sensitivity"]}
    # life ~ b / T exactly (Archard, linear): the log derivatives are +1 and -1
    assert sens["scene.face_width_mm"] == pytest.approx(1.0, abs=1e-6)
    assert sens["operation.input_torque_n_mm"] == pytest.approx(-1.0, abs=1e-6)
    tc = payload["torque_capacity"]
    assert tc["key"] == "scene.face_width_mm"
    t = np.array(tc["max_torque_n_mm"]) / np.array(tc["values"])
    assert np.ptp(t) / t.mean() < 1e-9  # T_max ~ b at a fixed life


def test_scaled_model_equals_direct_for_material_speed_torque_variant(cache, cal):
    base = read_base(GEAR)
    point = {"material": "zro2", "operation.input_speed_rpm": 16000.0, "operation.input_torque_n_mm": 0.7,
             "scene.face_width_mm": 0.45}
    d = Design(point, apply_design(base, point), content_hash(apply_design(base, point)))
    # the scaled model takes the shared geometry's reference run from the cache
    fast = ScaledLifeModel(cal, cache_dir=cache).predict([d])[0]
    direct = DirectLifeModel(cal).predict([d])[0]
    assert fast.method == "scaled"  # a single design: its worn-profile pass is exact, no interpolation
    for k in ("life_cycles_p10", "life_cycles_p50", "life_cycles_p90", "life_hours_p10",
              "limiting_p_initial_mpa", "limiting_p_final_mpa", "limiting_velocity_mm_s", "window_share"):
        assert getattr(fast, k) == pytest.approx(getattr(direct, k), rel=1e-9), k
    assert (fast.in_window, fast.limiting_gear) == (direct.in_window, direct.limiting_gear)
    # worn-profile pressure / Ec depends on u = q / Ec only: computed on the Si3N4 reference scene
    # at the ZrO2 design's u it gives the ZrO2 design's direct value
    from lifepredict.design.scaled_model import _cached_base, final_pressures, geometry_key
    from lifepredict.gears.geometry import scene_from_dict

    sc = scene_from_dict(d.scene)
    _, ref = _cached_base(d, cal.to_dict(), cache, geometry_key(d.scene))
    i = ref.i_lim
    us = [[st.load_n_mm / st.ec_mpa] for st in sc.stages]
    g = final_pressures(base, ref, sc.allowable_wear_mm, us, 1, stages=[i])[i]["g"][0]
    j = ref.limiting.traverse_index
    assert g[j] * sc.stages[i].ec_mpa == pytest.approx(direct.limiting_p_final_mpa, rel=1e-9)


def test_invalid_designs_marked_with_reasons_undercut(tmp_path, cache, cal):
    n_before = len(list(Path(cache).glob("base-*.pkl")))
    payload = run_design(GEAR, ["gears.sun.profile_shift=-0.15:0.0:4", FW, TQ], cal, tmp_path, Target(hours=TARGET_H),
                         verify_k=0, cache_dir=cache, method="scaled")
    df = pd.read_csv(tmp_path / "designs.csv")
    assert len(df) == 36 and payload["valid"] == 9
    # rack undercut of an 18-tooth sun, 20 deg: x_min = 1 - z sin^2(alpha) / 2 = -0.0526
    x_min = 1 - 18 * math.sin(math.radians(20)) ** 2 / 2
    under = df[df["gears.sun.profile_shift"] < x_min]
    assert len(under) == 18 and not under["valid"].any()
    assert under["reason"].str.contains("undercut").all()
    assert under["reason"].str.contains("gears.sun.profile_shift").all()
    # -0.05: no undercut, but the sun-planet and planet-ring centre distances now differ
    mid = df[np.isclose(df["gears.sun.profile_shift"], -0.05)]
    assert not mid["valid"].any() and mid["reason"].str.contains("centre distance").all()
    assert df[df["gears.sun.profile_shift"] == 0.0]["valid"].all()
    assert df.loc[~df["valid"], "life_cycles_p10"].isna().all()
    # resumable: the valid designs' geometry was simulated before, so nothing new ran
    assert len(list(Path(cache).glob("base-*.pkl"))) == n_before


def test_categorical_material_and_json_schema(tmp_path, cache, capsys):
    # target 0.15 h: the revolutions of the former 0.3 h at 10 000 1/min, now that the shipped demo runs at
    # 20 000 1/min (inside its calibrated window), so a face-0.3 stage still meets it
    code = main(["design", str(GEAR), "--vary", "material=si3n4,zro2,steel", "--vary", "scene.face_width_mm=0.3:0.3:1",
                 "--vary", TQ, "--kd", str(KD), "--kd-ci", KD_CI, "--window", WINDOW, "--target-hours", "0.15",
                 "--verify", "0", "--method", "scaled", "--cache", str(cache), "--out", str(tmp_path), "--json"])
    assert code == 0
    cap = capsys.readouterr()
    payload = json.loads(cap.out)
    assert cap.err == ""  # --json: no progress bar
    # the schema, spelled out here so a change to DESIGN_KEYS shows up as a failing test
    assert set(payload) == DESIGN_KEYS == {
        "designs", "valid", "feasible", "best", "files", "seconds", "method", "quantile", "target", "out_of_window",
        "invalid_reasons", "verification", "sensitivity", "torque_capacity", "calibration", "geometries", "varied",
        "objective", "warnings", "timing", "versions", "provenance"}
    from importlib.metadata import version

    assert all(payload["versions"][k] == version(k) for k in ("numpy", "scipy", "scikit-learn", "scikit-fem"))
    assert {"index", "design_id", "life_cycles", "life_hours", "quantile", "volume_mm3", "in_window", "limiting",
            "method", "toml"} <= set(payload["best"])
    assert set(payload["best"]["life_cycles"]) == {"p10", "p50", "p90"}
    assert {"designs", "valid", "feasible", "best", "files", "seconds"} <= set(payload)
    assert payload["designs"] == 9 and payload["best"]["material"] in ("si3n4", "zro2", "steel")
    assert {"life_cycles", "life_hours", "material", "operation.input_torque_n_mm"} <= set(payload["best"])
    assert set(payload["files"]) >= {"designs.csv", "designs.parquet", "design.html", "design.json"}
    df = pd.read_csv(tmp_path / "designs.csv")
    from lifepredict.physics.materials import effective_modulus_mpa, get_material

    ec = {m: effective_modulus_mpa(get_material(m), get_material(m)) for m in ("si3n4", "zro2", "steel")}
    at = df[df["operation.input_torque_n_mm"] == 0.6].set_index("material")
    for m in ("zro2", "steel"):
        # the wear rates do not contain Ec (deposit at the nominal contact point): same life
        assert at.at[m, "life_cycles_p10"] == pytest.approx(at.at["si3n4", "life_cycles_p10"], rel=1e-12)
        # unworn Hertz line contact: p_max ~ sqrt(Ec) at a fixed load and radius
        assert at.at[m, "limiting_p_initial_mpa"] / at.at["si3n4", "limiting_p_initial_mpa"] == pytest.approx(
            math.sqrt(ec[m] / ec["si3n4"]), rel=1e-9)
    assert any("material" in w for w in payload["warnings"])


@pytest.mark.parametrize("vary, key", [
    ("scene.face_width_mm=0.3:0.8", "scene.face_width_mm"),        # float key without N
    ("scene.face_widht_mm=0.3:0.8:3", "scene.face_widht_mm"),      # typo: no such key
    ("operation.input_torque_n_mm=a:b:3", "operation.input_torque_n_mm"),
    ("gears.sun.teeth=15.5:20", "gears.sun.teeth"),                # integer key, non-integer bound
    ("material=si3n4,unobtainium", "material"),
    ("scene.face_width_mm", "scene.face_width_mm"),                # no '='
])
def test_bad_vary_exits_2_naming_the_key(capsys, vary, key, tmp_path):
    code = main(["design", str(GEAR), *SI_CAL, "--vary", vary, "--out", str(tmp_path), "--json"])
    err = capsys.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and key in err


def test_html_parses_and_embeds_every_image(sweep):
    out, payload, _ = sweep

    class Page(HTMLParser):
        def __init__(self):
            super().__init__()
            self.srcs, self.links, self.tags = [], [], []

        def handle_starttag(self, tag, attrs):
            a = dict(attrs)
            self.tags.append(tag)
            if tag == "img":
                self.srcs.append(a.get("src", ""))
            for k in ("href", "src"):
                if tag != "img" and a.get(k):
                    self.links.append(a[k])

    page = Page()
    page.feed((out / "design.html").read_text(encoding="utf-8"))
    page.close()
    assert "html" in page.tags and "table" in page.tags
    # life map, feasible set, torque capacity at least; all inline PNGs, nothing fetched
    assert len(page.srcs) >= 3 and not page.links
    for src in page.srcs:
        assert src.startswith("data:image/png;base64,")
        assert base64.b64decode(src.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"


def test_spec_integer_steps_and_seeded_lhs():
    base = read_base(GEAR)
    z = parse_vary("gears.planet.teeth=15:18", base)
    assert z.kind == "int" and z.values == (15, 16, 17, 18)
    assert parse_vary("gears.planet.teeth=15:21:3", base).values == (15, 18, 21)
    axes = [z, parse_vary("scene.face_width_mm=0.3:0.8:6", base), parse_vary("material=si3n4,zro2", base)]
    assert len(design_points(axes)) == 4 * 6 * 2
    a, b = design_points(axes, samples=50, seed=3), design_points(axes, samples=50, seed=3)
    assert a == b and a != design_points(axes, samples=50, seed=4)
    assert {p["gears.planet.teeth"] for p in a} == {15, 16, 17, 18}  # every integer bin is hit
    fw = np.array([p["scene.face_width_mm"] for p in a])
    assert fw.min() >= 0.3 and fw.max() <= 0.8
    # Latin hypercube: exactly one sample in each of the 50 equal strata of every numeric key
    assert sorted(np.floor((fw - 0.3) / 0.5 * 50).astype(int)) == list(range(50))


def test_dask_backend(tmp_path, cache, cal):
    pytest.importorskip("dask.distributed")
    payload = run_design(GEAR, [FW, TQ], cal, tmp_path, Target(hours=TARGET_H), verify_k=0, jobs=2,
                         backend="dask", cache_dir=cache)
    assert payload["valid"] == 9


def test_lhs_bounds_and_missing_dask_message(tmp_path, capsys):
    base = read_base(GEAR)
    a = parse_vary("scene.face_width_mm=0.3:0.6", base, lhs=True)  # LHS: bounds only
    assert (a.lo, a.hi) == (0.3, 0.6)
    with pytest.raises(Exception, match="scene.face_width_mm"):
        parse_vary("scene.face_width_mm=0.3:0.6", base)  # a grid needs N
    try:
        import dask.distributed  # noqa: F401
        pytest.skip("dask is installed: test_dask_backend covers it")
    except ImportError:
        pass
    code = main(["design", str(GEAR), *SI_CAL, "--vary", FW, "--backend", "dask", "--out", str(tmp_path), "--json"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "dask" in err


def test_bad_objective_exits_2_before_any_simulation(tmp_path, capsys):
    code = main(["design", str(GEAR), *SI_CAL, "--vary", FW, "--objective", "scene.colour", "--out", str(tmp_path), "--json"])
    err = capsys.readouterr().err
    assert code == 2 and "--objective scene.colour" in err and not (tmp_path / "cache").exists()


def test_borderline_window_verdicts_are_computed_exactly(cache, cal, sweep):
    """The worn-profile pressure interpolated from 3 nodes only, against the all-exact sweep
    (9 distinct loads, 9 nodes). The limiting point's worn pressure is the band pressure
    (gears.wear.band_pressure, theory §8.8.1), on this geometry Hertz-scaled: p_final / Ec is an
    exact power law in u = q / Ec there, so the log-log interpolation is exact to round-off and
    the sampled error is round-off too. Two window upper bounds taken from the data:
    - between two designs' exact pressures: the bound cuts the sweep, no design lies within the
      error of it, every (interpolated) verdict is the exact one;
    - at one design's interpolated pressure (the case the borderline band exists for): that design
      gets the exact pass, its pressure is the direct simulation's, its verdict its exact pressure's.
    """
    from lifepredict.calibration.window import OperatingWindow, WearCalibration

    _, _, exact = sweep
    base = read_base(GEAR)
    designs = [Design(p, apply_design(base, p), content_hash(apply_design(base, p)))
               for p in design_points([parse_vary(FW, base), parse_vary(TQ, base)])]
    keys = ["scene.face_width_mm", "operation.input_torque_n_mm"]
    assert [d.point for d in designs] == exact[keys].to_dict("records")
    assert (exact["method"] == "scaled").all()  # every worn-profile pass of the sweep is exact
    p_exact = exact["limiting_p_final_mpa"].to_numpy()

    def model(bound, **kw):
        tight = WearCalibration(kd=cal.kd, kd_ci95=cal.kd_ci95,
                                window=OperatingWindow((1.0, bound), (100.0, 1000.0)))
        m = ScaledLifeModel(tight, cache_dir=cache, n_nodes=3, **kw)
        rows = m.predict(designs)
        return m, rows, np.array([r.method.endswith("(limiting point exact)") for r in rows])

    # 1) bound halfway (log) between the two exact pressures next to the median
    ps = np.sort(p_exact)
    bound = math.sqrt(ps[4] * ps[5])
    m, rows, border = model(bound)
    err = max(r.pressure_interp_error for r in rows)
    # round-off of a power law (measured 2.2e-16), not the +-10 % load jitter of the old Winkler p_max
    assert 0.0 < err < 1e-12
    p_interp = np.array([r.limiting_p_final_mpa for r in rows])
    np.testing.assert_allclose(p_interp, p_exact, rtol=1e-12)
    # every exact pressure is far from the bound compared with the scaled-vs-direct agreement
    # (1e-9, test_scaled_model_equals_direct_...), so these verdicts are the direct simulation's
    assert np.min(np.abs(p_exact / bound - 1.0)) > 1e-3
    assert m.stats_["borderline_exact"] == 0 and not border.any()
    assert [r.in_window for r in rows] == list(p_exact <= bound)
    assert 0 < sum(r.in_window for r in rows) < len(rows)  # the bound cuts through the sweep
    assert all(r.window_verdict == "interpolated" for r in rows)

    # 2) bound at the median design's interpolated pressure: within any error > 0 of it
    k = int(np.argsort(p_interp)[4])
    bound = float(p_interp[k])
    m, rows, border = model(bound)
    assert list(np.nonzero(border)[0]) == [k] and m.stats_["borderline_exact"] == 1
    r = rows[k]
    assert r.window_verdict == "exact" and r.pressure_interp_error == 0.0
    direct = DirectLifeModel(cal).predict([designs[k]])[0]
    assert r.limiting_p_final_mpa == pytest.approx(direct.limiting_p_final_mpa, rel=1e-12)
    assert r.limiting_p_final_mpa == pytest.approx(p_exact[k], rel=1e-12)
    # the verdict is the exact pressure's under the window's own guard (edges with WINDOW_RTOL slack;
    # within round-off of the bound the interpolated one could say either); the other designs are
    # outside the band and keep interpolated verdicts
    from lifepredict.calibration.window import WINDOW_RTOL

    assert r.in_window == (r.limiting_p_final_mpa <= bound * (1 + WINDOW_RTOL))
    for i, (ri, pe) in enumerate(zip(rows, p_exact)):
        if i != k:
            assert not bound / (1 + err) <= ri.limiting_p_final_mpa <= bound * (1 + err)
            assert ri.in_window == (pe <= bound * (1 + WINDOW_RTOL)) and ri.window_verdict == "interpolated"
    # borderline designs the caller does not need exactly (e.g. missing the target) are flagged
    lazy, rows2, _ = model(bound, exact_window_if=lambda lc, lh: False)
    assert lazy.stats_["borderline_exact"] == 0 and lazy.stats_["borderline_unresolved"] == 1
    assert [x.window_verdict.startswith("unresolved") for x in rows2] == list(border)
    assert [x.life_cycles_p10 for x in rows2] == [x.life_cycles_p10 for x in rows]


def test_objective_maximise_torque_is_refused(tmp_path, cache, cal):
    # issue 23: the torque is a requirement, not a design variable (was: maximise it over the feasible set)
    with pytest.raises(InputError, match="torque and speed are requirements"):
        run_design(GEAR, [FW, TQ], cal, tmp_path, Target(hours=TARGET_H), objective="-operation.input_torque_n_mm",
                   verify_k=0, cache_dir=cache)