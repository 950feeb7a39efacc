"""Sweeps that use the scale-free gear groups (issue 22, item 3): in ``design`` on the gear
surrogate, a change of module, modulus or kD on the same tooth numbers, shifts and pressure angle
costs no new mesh pass; only a new tooth geometry does.

References, computed independently at run time:
* the mesh pass: ``gears.wear.mesh_pass`` run afresh on the design's own stage (at another module,
  modulus, load and speed) against the reference pass scaled to it. Every length of the pass is
  ~ m, rates ~ q, p ~ sqrt(q Ec / m), sliding ~ omega m: exact in the Winkler pass, so only float
  round-off separates them. 1e-10 relative (of each field's largest value) leaves room for ~1e6 ulp of
  accumulated round-off in the traverse and the deposit, and is 1e5 below any modelling change
  (a changed pass would differ at the per-cent level: the shift of the path, the band);
* the rows: what ``report`` computes on each design from scratch (``predict_life_surrogate``, its
  own mesh pass per stage): 1e-9 (the issue's tolerance; ~1e-15 expected from a few scaled
  multiplications and a batched GP call).
Mesh passes are counted with a spy on ``gears.wear.mesh_pass`` (one job: in this process).
"""
from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

import lifepredict.gears.wear as wear
from spies import count_calls
from lifepredict.design.geometry_cache import compute_reference, scale_free_key, scaled_pass
from lifepredict.design.model import Design
from lifepredict.design.spec import apply_design, content_hash
from lifepredict.design.surrogate_model import SurrogateLifeModel
from lifepredict.design.sweep import calibration_from_options
from lifepredict.gears.geometry import scene_from_dict
from lifepredict.gears.surrogate_life import envelope_reasons, predict_life_surrogate, shipped_model

RTOL = 1e-9
KD, KD_CI, WINDOW = 1.35e-8, "1.2e-8:1.5e-8", "1:2000,100:1000"
# a micro Si3N4 spur pair inside the surrogate's envelope (checked per design below, not assumed)
PAIR = tomllib.loads((Path(__file__).parent / "data" / "micro_si3n4_pair_20_40.toml")
                      .read_text(encoding="utf-8"))
#: module, modulus (material), load, width, speed and allowable wear: the same tooth geometry
SAME_TEETH = [{}, {"scene.module_mm": 0.08, "operation.input_torque_n_mm": 0.22},
              {"scene.module_mm": 0.13, "operation.input_torque_n_mm": 0.45, "scene.face_width_mm": 0.7},
              {"scene.module_mm": 0.12, "material": "zro2", "operation.input_speed_rpm": 7000.0},
              {"scene.module_mm": 0.09, "scene.allowable_wear_mm": 0.0045, "operation.friction_std": 0.1}]


@pytest.fixture(scope="module")
def cal():
    return calibration_from_options(None, KD, WINDOW, KD_CI)


@pytest.fixture(scope="module")
def model():
    return shipped_model()


def _designs(base, points):
    out = []
    for p in points:
        s = apply_design(base, p)
        out.append(Design(p, s, content_hash(s)))
    return out


@pytest.fixture
def passes(monkeypatch):
    """Counts calls of gears.wear.mesh_pass (every caller imports it from the module at call time)."""
    return count_calls(monkeypatch, wear, "mesh_pass")


def _assert_rows_equal_report(rows, designs, cal, model):
    for row, d in zip(rows, designs):
        scene = scene_from_dict(d.scene)
        assert envelope_reasons(scene, model) == []
        res = predict_life_surrogate(scene, cal, model, force=True)
        assert row.method == "surrogate" and row.valid
        for q in ("p10", "p50", "p90"):
            assert getattr(row, f"life_cycles_{q}") == pytest.approx(res.life_revolutions[q], rel=RTOL)
            assert getattr(row, f"life_hours_{q}") == pytest.approx(res.life_hours[q], rel=RTOL)
        lim, w = res.limiting, res.window
        assert (row.limiting_stage, row.limiting_gear, row.limiting_flank, row.limiting_position) == \
            (lim.stage, lim.gear, lim.flank, lim.position)
        assert row.limiting_radius_mm == pytest.approx(lim.flank_position_mm, rel=RTOL)
        assert row.in_window == w.limiting_point_inside
        assert row.window_share == pytest.approx(w.share_inside, rel=RTOL)
        assert row.limiting_p_initial_mpa == pytest.approx(w.limiting_point.pressure_mpa[0], rel=RTOL)
        assert row.limiting_velocity_mm_s == pytest.approx(w.limiting_point.velocity_mm_s[0], rel=RTOL)
        lo = res.surrogate["life_band_cycles"]["p10_lo"]
        assert row.life_cycles_band_lo == pytest.approx(lo, rel=RTOL)
        # the limiting stage's regime and the card's draws that missed a target there, as report records them
        held = res.surrogate["stages"][lim.stage]["held_out"]
        assert held["card"] and row.surrogate_regime == held["regime"]
        assert row.surrogate_regime_misses == sum(bool(d["misses"]) for d in held["draws"])
        # and its path-end record (gears.surrogate_card.stage_path_end): the ratio from the scaled reference pass
        pe = held["path_end"]
        assert row.surrogate_path_end_ratio == pytest.approx(pe["rate_ratio"], rel=RTOL)
        assert row.surrogate_wear_over_load == pytest.approx(pe["wear_over_load"], rel=RTOL)
        assert row.surrogate_path_end_misses == (sum(bool(d["misses"]) for d in pe["draws"]) if pe["in_zone"] else None)


def test_scaled_pass_is_the_fresh_pass_at_another_module():
    """The physics claim behind the cache: the reference pass at m = 0.1 mm scaled to m = 0.13 mm, another
    modulus, load and speed equals mesh_pass run on that stage (module doc: 1e-10 of each field's max)."""
    ref = compute_reference(PAIR)
    other = apply_design(PAIR, {"scene.module_mm": 0.13, "material": "zro2", "operation.input_torque_n_mm": 0.41,
                                "operation.input_speed_rpm": 7300.0})
    (st,) = scene_from_dict(other).stages
    fresh = compute_reference(other).stages[0][1]
    (ref_st, ref_mp), = ref.stages
    scaled = scaled_pass(ref_st, ref_mp, st, ref.module_mm, 0.13)
    assert st.ec_mpa / ref_st.ec_mpa < 0.9   # the modulus did change (ZrO2 against Si3N4)
    for name in ("rate1", "rate2", "xi_mm", "load_n_mm", "p_max_mpa", "b_mm", "sliding_mm_s", "rho1_mm", "rho2_mm",
                 "p_max_raw_mpa"):
        a, b = getattr(scaled, name), getattr(fresh, name)
        scale = np.max(np.abs(b))
        assert scale > 0
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-10 * scale, err_msg=name)


def test_module_change_costs_no_mesh_pass_and_rows_equal_report(cal, model, passes, tmp_path):
    """Five designs at four modules, two materials, other loads, speeds and allowable wear: one mesh
    pass for all of them; a second sweep on other modules and another kD reads the geometry cache
    (no pass); a new tooth number costs exactly one. Every row equals report on its design."""
    designs = _designs(PAIR, SAME_TEETH)
    m = SurrogateLifeModel(cal, model=model, cache_dir=tmp_path)
    rows = m.predict(designs)
    assert passes["n"] == 1 and m.stats_["mesh_passes"] == 1 and m.stats_["surrogate_geometries"] == 1
    assert m.stats_["inside_envelope"] == len(designs)
    n = passes["n"]
    _assert_rows_equal_report(rows, designs, cal, model)
    assert passes["n"] == n + len(designs)   # report made its own pass per design: the reference is independent
    # another run, other modules and another kD (a new calibration): the cached pass serves
    cal2 = calibration_from_options(None, 2.0 * KD, WINDOW, f"{1.8 * KD}:{2.3 * KD}")
    more = _designs(PAIR, [{"scene.module_mm": 0.11, "operation.input_torque_n_mm": 0.33},
                           {"scene.module_mm": 0.095, "material": "zro2", "operation.input_torque_n_mm": 0.24}])
    n = passes["n"]
    m2 = SurrogateLifeModel(cal2, model=model, cache_dir=tmp_path)
    rows2 = m2.predict(more)
    assert passes["n"] == n and m2.stats_["mesh_passes"] == 0
    _assert_rows_equal_report(rows2, more, cal2, model)
    # a new tooth geometry is a new pass
    n = passes["n"]
    m3 = SurrogateLifeModel(cal, model=model, cache_dir=tmp_path)
    m3.predict(_designs(PAIR, [{"gears.pinion.teeth": 22}, {"gears.pinion.teeth": 22, "scene.module_mm": 0.12}]))
    assert passes["n"] == n + 1 and m3.stats_["mesh_passes"] == 1


def test_planetary_module_change_equals_report(cal, model, passes):
    """The shipped planetary (two stages, a ring) at three modules and two materials: one pass per stage."""
    from lifepredict.design.sweep import read_base
    from lifepredict.report.page import shipped_scene_path

    base = read_base(shipped_scene_path())
    designs = _designs(base, [{}, {"scene.module_mm": 0.12, "operation.input_torque_n_mm": 0.8},
                              {"scene.module_mm": 0.09, "material": "zro2", "operation.input_torque_n_mm": 0.45}])
    m = SurrogateLifeModel(cal, model=model)
    rows = m.predict(designs)
    assert passes["n"] == 2 and m.stats_["mesh_passes"] == 2
    _assert_rows_equal_report(rows, designs, cal, model)


def test_scale_free_key_is_exact():
    """The digest drops the module, materials and scaled keys, and nothing else; it rounds nothing."""
    k = scale_free_key(PAIR)
    assert k == scale_free_key(apply_design(PAIR, {"scene.module_mm": 0.2, "material": "zro2",
                                                   "operation.input_torque_n_mm": 1.0}))
    assert k != scale_free_key(apply_design(PAIR, {"gears.pinion.teeth": 21}))
    assert k != scale_free_key(apply_design(PAIR, {"gears.pinion.profile_shift": 0.1 + 1e-12}))
    assert k != scale_free_key(apply_design(PAIR, {"scene.pressure_angle_deg": 20.0 + 1e-12}))


def test_design_on_a_running_dask_cluster(cal, model, tmp_path):
    """``dask_address``: the passes go to a scheduler and workers this test starts; the rows are the
    local run's (the same passes, the same batched rows)."""
    distributed = pytest.importorskip("dask.distributed")
    designs = _designs(PAIR, SAME_TEETH[:3] + [{"gears.pinion.teeth": 23}, {"gears.gear.teeth": 44}])
    local = SurrogateLifeModel(cal, model=model).predict(designs)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        m = SurrogateLifeModel(cal, model=model, backend="dask", dask_address=cluster.scheduler_address)
        remote = m.predict(designs)
        assert m.stats_["mesh_passes"] == 3   # counted by the workers that made them
    for a, b in zip(remote, local):
        assert a.life_cycles_p10 == pytest.approx(b.life_cycles_p10, rel=RTOL)
        assert (a.limiting_gear, a.in_window) == (b.limiting_gear, b.in_window)


def test_design_command_on_a_running_dask_cluster(tmp_path, capsys):
    """``lifepredict design --dask-scheduler ADDRESS``: the sweep's passes on a cluster this test starts;
    two modules x two pinion tooth numbers are two tooth geometries, two mesh passes (design.json)."""
    import json

    from lifepredict.cli import main
    from lifepredict.design.spec import to_toml

    distributed = pytest.importorskip("dask.distributed")
    gear = tmp_path / "pair.toml"
    gear.write_text(to_toml(PAIR), encoding="utf-8")
    args = ["design", str(gear), "--vary", "scene.module_mm=0.1:0.12:2", "--vary", "gears.pinion.teeth=20:21",
            "--kd", str(KD), "--kd-ci", KD_CI, "--window", WINDOW, "--verify", "0", "--json"]
    assert main(args + ["--out", str(tmp_path / "bad"), "--dask-scheduler", "not an address"]) == 2
    assert "--dask-scheduler" in capsys.readouterr().err
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        assert main(args + ["--out", str(tmp_path / "out"), "--dask-scheduler", cluster.scheduler_address]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["designs"] == 4 and payload["method"]["surrogate_geometries"] == 2
    assert payload["method"]["mesh_passes"] == 2


def test_a_friction_coefficient_is_a_geometry_of_its_own():
    """The friction coefficient sets the pairs' loads through the torque balance (theory §8.4.1), so the unworn
    pass of another friction is another pass: not the same scale-free group. Its scatter (friction_std) enters
    only the kD band, which the group's pass does not hold."""
    from lifepredict.gears.contact import friction_torque_factor

    a = apply_design(PAIR, {})
    assert scale_free_key(apply_design(PAIR, {"operation.friction_std": 0.1})) == scale_free_key(a)
    other = apply_design(PAIR, {"operation.friction": 0.3})
    assert scale_free_key(other) != scale_free_key(a)
    for d, mu in ((a, 0.5), (other, 0.3)):
        (st, mp), = compute_reference(d).stages
        g = st.geometry
        assert st.friction == mu
        # where one pair carries the mesh (between the other pairs' ends), its load is P' / (1 + mu s u1),
        # to round-off (a division and a sum over one pair)
        single = (mp.xi_mm > g.xi_end_mm - g.base_pitch_mm + 1e-9) & (mp.xi_mm < g.xi_start_mm + g.base_pitch_mm - 1e-9)
        assert single.sum() >= 5
        f = friction_torque_factor(g, mp.xi_mm[single], mu)
        assert np.allclose(mp.load_n_mm[single] * f, st.load_n_mm, rtol=1e-12)
        assert np.ptp(f) > 0.05     # the factor changes along the zone: friction moves the loads
