"""design with a campaign's kD(p, v) law (issue 20): the scaled model and the gear surrogate's rows.

References, computed at run time:
* the scaled model: the direct simulation with the law on each design (``DirectLifeModel``, its own
  cycle-jumping run integrating the local kD). The scaling is exact for a power law (scaled_model
  doc: the local kD of a variant is the reference's times f_p^a f_v^b at every flank point), so
  1e-9, the constant-kD scaled model's tolerance (round-off of a few multiplications and the
  direct runs' own exact cycle jumps), is what must hold;
* the surrogate rows: ``predict_life_surrogate`` with the law from scratch on each design (its own
  mesh pass and its own law deposit): the rows' reference-geometry shortcut c_f,ref / (f_p^a f_v^b)
  must give the same to 1e-9 (test_design_scale_free's tolerance);
* the surrogate's law factor: the direct simulation's life with the law over its life at the
  constant k0, per design (the method's definition, on independent runs: 1e-9).
"""
from __future__ import annotations

import dataclasses

import pytest

from lifepredict.calibration.campaign import PowerLaw
from lifepredict.design.model import DirectLifeModel
from lifepredict.design.scaled_model import ScaledLifeModel
from lifepredict.design.surrogate_model import SurrogateLifeModel
from lifepredict.design.sweep import calibration_from_options
from lifepredict.gears.geometry import scene_from_dict
from lifepredict.gears.life import predict_life
from lifepredict.gears.surrogate_life import LAW_FACTOR_ERROR, predict_life_surrogate, shipped_model
from tests.test_design_scale_free import KD, KD_CI, PAIR, SAME_TEETH, WINDOW, _assert_rows_equal_report, _designs

LAW = PowerLaw(k0=KD, a=-0.4, b=0.5, p0_mpa=500.0, v0_mm_s=300.0)
#: torque, speed, face width, material (modulus), allowable wear on one geometry (the scaled model's group)
VARIANTS = [{}, {"operation.input_torque_n_mm": 0.45}, {"operation.input_speed_rpm": 9000.0},
            {"scene.face_width_mm": 0.7, "operation.input_torque_n_mm": 0.2},
            {"material": "zro2", "operation.input_speed_rpm": 30000.0}, {"scene.allowable_wear_mm": 0.004}]


def _law(cal, law=LAW):
    return dataclasses.replace(cal, extra=dict(cal.extra, law="power", kd_law=dataclasses.asdict(law)))


@pytest.fixture(scope="module")
def cals():
    const = calibration_from_options(None, KD, WINDOW, KD_CI)
    return const, _law(const)


def test_scaled_model_with_a_law_equals_the_direct_simulation_with_it(cals, tmp_path):
    const, law = cals
    designs = _designs(PAIR, VARIANTS)
    fast = ScaledLifeModel(law, cache_dir=tmp_path).predict(designs)
    direct = DirectLifeModel(law).predict(designs)
    for f, d in zip(fast, direct):
        assert f.method.startswith("scaled") and f.valid and d.valid
        for k in ("life_cycles_p10", "life_cycles_p50", "life_cycles_p90", "life_hours_p50",
                  "limiting_radius_mm", "limiting_p_initial_mpa", "limiting_velocity_mm_s", "window_share"):
            assert getattr(f, k) == pytest.approx(getattr(d, k), rel=1e-9), k
        assert (f.limiting_gear, f.limiting_flank, f.in_window) == (d.limiting_gear, d.limiting_flank, d.in_window)
    # the law is not a constant factor on these designs: the life ratio law / constant spreads
    plain = DirectLifeModel(const).predict(designs)
    ratio = [f.life_cycles_p50 / p.life_cycles_p50 for f, p in zip(fast, plain)]
    assert max(ratio) / min(ratio) > 1.15


def test_surrogate_rows_with_a_law_equal_report_on_each_design(cals, tmp_path):
    _, law = cals
    model = shipped_model()
    designs = _designs(PAIR, SAME_TEETH)      # other modules, modulus, loads, speed: one reference geometry
    m = SurrogateLifeModel(law, model=model, cache_dir=tmp_path)
    rows = m.predict(designs)
    assert m.stats_["inside_envelope"] == len(designs) and m.stats_["mesh_passes"] == 1
    assert m.stats_["kd_law"]["factor_error"] == LAW_FACTOR_ERROR
    _assert_rows_equal_report(rows, designs, law, model)


def test_surrogate_law_factor_is_the_direct_simulations_life_ratio(cals):
    """On each design: surrogate(law) / surrogate(k0) = direct(law) / direct(k0) (same limiting flank), and
    the record names the method and widens the band by LAW_FACTOR_ERROR on both sides."""
    const, law = cals
    model = shipped_model()
    for d in _designs(PAIR, SAME_TEETH):      # inside the envelope (checked by predict_life_surrogate)
        scene = scene_from_dict(d.scene)
        s_law = predict_life_surrogate(scene, law, model, force=True)
        s_k0 = predict_life_surrogate(scene, const, model, force=True)
        d_law, d_k0 = predict_life(scene, law, force=True), predict_life(scene, const, force=True)
        (h_law,), (h_k0,) = [sr.history for sr in s_law.stages], [sr.history for sr in s_k0.stages]
        assert h_law.limiting_flank == h_k0.limiting_flank
        want = d_law.stages[0].history.life_revolutions / d_k0.stages[0].history.life_revolutions
        assert h_law.life_revolutions / h_k0.life_revolutions == pytest.approx(want, rel=1e-9)
        (lo, hi), (lo0, hi0) = h_law.life_band_revolutions, h_k0.life_band_revolutions
        assert lo / lo0 == pytest.approx(want / (1 + LAW_FACTOR_ERROR), rel=1e-9)
        assert hi / hi0 == pytest.approx(want * (1 + LAW_FACTOR_ERROR), rel=1e-9)
        assert "kD(p, v) law" in s_law.surrogate["kd_law"]["method"]


def test_scaled_model_gives_the_direct_simulation_where_the_law_moves_the_limiting_stage(tmp_path):
    """A planetary whose ring alone changes material: the planet-ring mesh's band pressure drops (f_p =
    sqrt(Ec ratio) on that stage only) while the sun-planet's stays, so under a law with a < 0 the
    planet-ring stage can become the limiting one, which the reference run's limiting point cannot scale
    to: that design is evaluated by the direct simulation (its row equals DirectLifeModel's, 1e-9)."""
    from lifepredict.design.sweep import read_base

    base = read_base("lifepredict/data/planetary_si3n4.toml")
    wide = calibration_from_options(None, KD, "1e-3:1e5,1e-3:1e6", KD_CI)
    law = _law(wide, PowerLaw(k0=KD, a=-2.0, b=0.0, p0_mpa=300.0, v0_mm_s=300.0))
    designs = _designs(base, [{}, {"gears.ring.material": {"e_mpa": 3000.0, "nu": 0.35}}])
    m = ScaledLifeModel(law, cache_dir=tmp_path)
    fast = m.predict(designs)
    direct = DirectLifeModel(law).predict(designs)
    assert fast[0].method.startswith("scaled") and fast[1].method == "direct"
    assert m.stats_["kd_law"]["direct_limiting_stage_moved"] == 1
    assert fast[1].limiting_stage != fast[0].limiting_stage     # the premise: the stage did move
    for f, d in zip(fast, direct):
        assert f.life_cycles_p50 == pytest.approx(d.life_cycles_p50, rel=1e-9)
        assert f.limiting_stage == d.limiting_stage
