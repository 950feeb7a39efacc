"""The path-end zone of the gear surrogate's card (``surrogate.gear_doe.in_path_end_zone``): a path end of the
limiting flank that wears, unworn, at >= 95 % of the deepest point's rate, with an allowable wear under 100
load groups. There the blind held-out draws missed most; a surrogate life in the zone quotes the card's
figures there and warns where a draw missed a target (``gears.surrogate_card.stage_path_end``).

References, independent of the code under test: each case's path-end rate ratio recomputed from the unworn
Winkler mesh pass's rates of its design (the largest rate on the first and last 10 % of the flank's grid over
the largest rate, written out here), the zone's figures recomputed from the card's cases (the definition
written out here), the targets applied to those.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from lifepredict.calibration.window import OperatingWindow, WearCalibration
from lifepredict.gears.geometry import load_scene
from lifepredict.gears.surrogate_adaptive import holdout_design
from lifepredict.gears.surrogate_build import shipped_card_path
from lifepredict.gears.surrogate_card import path_end_scores, path_end_warning, stage_held_out
from lifepredict.gears.surrogate_doe import case_of
from lifepredict.gears.surrogate_life import predict_life_surrogate

CAL = WearCalibration(kd=1e-8, kd_ci95=(1e-8, 1e-8), window=OperatingWindow((1e-3, 1e6), (1e-6, 1e9)), source="test")
PLANETARY = Path(__file__).resolve().parents[1] / "lifepredict" / "data" / "planetary_si3n4.toml"
CARD = json.loads(shipped_card_path().read_text(encoding="utf-8"))
DRAWS = [("stop", CARD["adaptive"]["stop_holdout"], "stop"), ("reported", CARD["holdout"], "reported"),
         ("friction", CARD["friction_holdout"], "friction")]


def in_zone(c: dict) -> bool:
    """The zone from a case's own fields (the definition, written out here)."""
    return c["path_end_rate_ratio"] >= 0.95 and c["wear_over_load"] < 100.0


def _ratio_from_rates(scene, st, flank: int) -> float:
    """The limiting flank's path-end rate ratio from the unworn Winkler pass's rates (481 nodes, 10 % per end)."""
    from lifepredict.gears.wear import flank_grids, mesh_pass

    z = np.zeros(481)
    mp = mesh_pass(st.geometry, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2, z, z,
                   flank_grids(st.geometry, 481), 241, sharing="worn",
                   meshes_per_rev=(st.meshes_per_input_rev1, st.meshes_per_input_rev2), friction=st.friction)
    r = np.asarray(mp.rate1 if flank == 1 else mp.rate2, dtype=float)
    k = round(0.10 * r.size)
    return float(max(r[:k].max(), r[-k:].max()) / r.max())


def test_each_cases_ratio_is_that_of_its_design():
    """Every case in the zone and the first five of each draw: the card's ratio is the one of the design the
    case indexes, from its rates (two sums of the same floats in another order: 1e-12)."""
    checked = 0
    for _, d, which in DRAWS:
        design = holdout_design(CARD, which)
        for i, c in enumerate(d["cases"]):
            if in_zone(c) or i < 5:
                scene, st = case_of(design.iloc[c["case_id"]]).scene_and_stage()
                ref = _ratio_from_rates(scene, st, c["surrogate_limiting_flank"])
                assert c["path_end_rate_ratio"] == pytest.approx(ref, rel=1e-12), (which, c["case_id"])
                checked += 1
    assert checked >= 15 + 20      # 31 cases of the shipped card are in the zone


def test_the_zone_figures_are_those_of_its_cases():
    """Per draw: the card's path-end summary (and the reader's scores) equal the zone's cases recomputed; the same
    stored floats on both sides (as tests/test_surrogate_card_regime.py argues), hence 1e-12."""
    t = CARD["adaptive"]["targets"]
    scores = {s.draw: s for s in path_end_scores(CARD)}
    for draw, d, _ in DRAWS:
        zone = [c for c in d["cases"] if in_zone(c)]
        err = np.abs([c["error"] for c in zone])
        cov = float(np.mean([bool(c["covered"]) for c in zone]))
        s = scores[draw]
        assert s.n_runs == d["path_end"]["n"] == len(zone) > 0
        assert s.median_abs_life_error == pytest.approx(float(np.median(err)), rel=1e-12)
        assert s.max_abs_life_error == pytest.approx(float(err.max()), rel=1e-12)
        assert s.coverage == pytest.approx(cov, rel=1e-12)
        missed = err.max() > t["max_abs_life_error"] or np.median(err) > t["median_abs_life_error"] or cov < t["coverage"]
        assert bool(s.misses) == missed
    # the shipped (eleventh) card: no draw misses in the zone (the tenth's stop rule's draw did, one design 10.5 %
    # short); the warning of a miss is shown on a card given one (_card_with_a_miss, below)
    assert not any(s.misses for s in scores.values())


def _card_with_a_miss(tmp_path) -> Path:
    """The shipped model's file beside a copy of its card whose stop rule's draw misses the max target in the zone
    (its zone max 18 %, as the ninth card's was): a user's model with such a card (the card is read beside the
    file, ``gears.surrogate_life.model_card_of``)."""
    import copy
    import shutil

    from lifepredict.gears.surrogate_build import shipped_model_path

    card = copy.deepcopy(CARD)
    card["adaptive"]["stop_holdout"]["path_end"]["max_abs_life_error"] = 0.18
    path = tmp_path / "with_a_miss.skops"
    shutil.copyfile(shipped_model_path(), path)
    path.with_suffix(".json").write_text(json.dumps(card), encoding="utf-8")
    return path


def _worst_zone_case():
    """(scene, case, design row) of the design in the zone with the largest life error over every draw."""
    which, worst = max(((w, c) for _, d, w in DRAWS for c in d["cases"] if in_zone(c)), key=lambda x: abs(x[1]["error"]))
    row = holdout_design(CARD, which).iloc[worst["case_id"]]
    return case_of(row).scene_and_stage()[0], worst, row


def test_a_life_in_the_zone_warns_with_the_zones_figures(tmp_path):
    """The worst design in the zone over the card's draws (its deepest unworn wear at a path end, 10 load groups)
    has a record that gives its ratio and the card's zone figures per draw; on the shipped card (no miss there) it
    does not warn, on a card whose stop rule's draw missed there it warns with that draw and no other; the shipped
    planetary (1e3..1e4 load groups) is outside, with no figures and no such warning."""
    from lifepredict.gears.surrogate_life import load_gear_model

    scene, worst, _ = _worst_zone_case()
    assert in_zone(worst)
    shipped = predict_life_surrogate(scene, CAL, force=True)
    assert not any("a path end of its limiting flank" in w for w in shipped.warnings)
    path = _card_with_a_miss(tmp_path)
    res = predict_life_surrogate(scene, CAL, load_gear_model(path), force=True, model_path=path)
    assert res.life_revolutions == shipped.life_revolutions     # the same model: only the card differs
    card = json.loads(path.with_suffix(".json").read_text(encoding="utf-8"))
    (st,) = scene.stages
    pe = res.surrogate["stages"][st.name]["held_out"]["path_end"]
    assert pe["in_zone"] and pe["rate_ratio"] == pytest.approx(worst["path_end_rate_ratio"], rel=1e-12)
    assert pe["wear_over_load"] == pytest.approx(worst["wear_over_load"], rel=1e-12)
    assert [(d["draw"], d["n_runs"]) for d in pe["draws"]] == [(x, y["path_end"]["n"]) for x, y, _ in DRAWS]
    (w,) = [w for w in res.warnings if "a path end of its limiting flank" in w]
    scores = path_end_scores(card)
    assert [sc.draw for sc in scores if sc.misses] == ["stop"]
    for sc in scores:
        assert (f"(seed {sc.seed})" in w) == bool(sc.misses), sc.draw
        if sc.misses:
            assert f"max {100 * sc.max_abs_life_error:.1f} %" in w
    assert f"{pe['wear_over_load']:.3g} load groups" in w
    # the page's held-out table has the zone's rows beside the regime's, one per draw
    from lifepredict.report.html import _held_out_table

    page = _held_out_table(res.surrogate["stages"])
    assert page.count("path-end zone (path end at 100 % of the deepest rate") == 3 and "&amp;" not in page

    plan = load_scene(PLANETARY)
    res = predict_life_surrogate(plan, CAL, force=True)
    for st in plan.stages:
        pe = res.surrogate["stages"][st.name]["held_out"]["path_end"]
        assert not pe["in_zone"] and pe["draws"] == [] and pe["wear_over_load"] >= 100
    assert not any("a path end of its limiting flank" in w for w in res.warnings)


def test_the_zone_warns_only_on_a_missed_target():
    """A card whose zone figures meet every target: a stage in the zone is recorded, with no warning; no card:
    no figures; outside the zone by either bound: no figures."""
    ok = {"rate_ratio_at_least": 0.95, "wear_over_load_below": 100.0, "n": 10, "median_abs_life_error": 0.01,
          "max_abs_life_error": 0.05, "coverage": 1.0}
    card = {"adaptive": {"targets": CARD["adaptive"]["targets"], "stop_holdout": {"seed": 1, "path_end": ok}}}
    groups = {"internal": True, "wear_group": 0.05, "load_group": 0.05 / 20.0, "e_ratio": 1.0, "nu_ratio": 1.0}
    at_end = {"edge_lo": 1.0, "edge_hi": 0.3}
    rec = stage_held_out(card, groups, at_end)
    assert rec["path_end"]["in_zone"] and len(rec["path_end"]["draws"]) == 1 and path_end_warning("s", rec) is None
    bad = {"adaptive": {**card["adaptive"], "stop_holdout": {"seed": 1, "path_end": {**ok, "max_abs_life_error": 0.2}}}}
    assert "max 20.0 %" in path_end_warning("s", stage_held_out(bad, groups, at_end))
    assert stage_held_out(None, groups, at_end)["path_end"]["draws"] == []
    for g, d in ((groups, {"edge_lo": 0.94, "edge_hi": 0.5}), ({**groups, "load_group": 0.05 / 100.0}, at_end)):
        rec = stage_held_out(bad, g, d)
        assert not rec["path_end"]["in_zone"] and path_end_warning("s", rec) is None
    assert "path_end" not in stage_held_out(card, groups)     # no descriptors given: no record
    assert math.isclose(stage_held_out(card, groups, at_end)["path_end"]["wear_over_load"], 20.0, rel_tol=1e-12)


def test_a_design_sweep_row_carries_the_zone(tmp_path):
    """``design`` (the batched sweep path) on the shipped model with a card whose stop rule's draw missed in the
    zone: the worst design in the zone (as above) has a row that counts the card's draws that missed there (1),
    and the run warns; on the shipped card it counts 0 and does not; the shipped planetary's row is outside
    (None)."""
    from lifepredict.design.model import Design
    from lifepredict.design.spec import content_hash
    from lifepredict.design.surrogate_model import SurrogateLifeModel, regime_warnings
    from lifepredict.design.sweep import read_base

    _, worst, row = _worst_zone_case()
    bases = [case_of(row).scene_dict(), read_base(PLANETARY)]
    designs = [Design({}, b, content_hash(b)) for b in bases]
    assert SurrogateLifeModel(CAL).predict(designs)[0].surrogate_path_end_misses == 0
    path = _card_with_a_miss(tmp_path)
    card = json.loads(path.with_suffix(".json").read_text(encoding="utf-8"))
    rows = SurrogateLifeModel(CAL, model=path).predict(designs)
    assert rows[0].surrogate_path_end_ratio == pytest.approx(worst["path_end_rate_ratio"], rel=1e-9)
    assert rows[0].surrogate_wear_over_load == pytest.approx(worst["wear_over_load"], rel=1e-9)
    assert rows[0].surrogate_path_end_misses == sum(bool(sc.misses) for sc in path_end_scores(card)) == 1
    assert rows[1].surrogate_path_end_misses is None and rows[1].surrogate_wear_over_load >= 100
    import pandas as pd

    said = regime_warnings(pd.DataFrame([r.to_dict() for r in rows]))
    assert any(w.startswith("1 designs lie in the path-end zone") for w in said)


def test_the_page_names_the_zones_band():
    """The page's "Gear surrogate" card gives the zone's band factor when the model has one, and nothing of it
    when it has none (the shipped model)."""
    from lifepredict.report.html import _surrogate_card

    sur = {"used": True, "stages": {}, "trained_on": "runs", "band_sigma": 2.0, "band_scale": 1.0,
           "band_scale_by_mesh": {"external": 1.0, "internal": 1.2}, "band_scale_by_zone": {"path_end": 1.8},
           "not_computed": "the worn pass"}
    assert "at least 1.8 in the path-end zone" in _surrogate_card(sur)
    assert "path-end zone" not in _surrogate_card({**sur, "band_scale_by_zone": {}})
