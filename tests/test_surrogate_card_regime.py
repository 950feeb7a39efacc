"""A surrogate life quotes its model card's held-out figures in its stage's regime, and warns where a draw of
converged FE runs the model never saw missed a target there (``gears.surrogate_card``, issue 22).

References, independent of the reader: the regime of every held-out case recomputed from the case's own
fields (floor of log10 of its allowable wear over load group, its mesh kind and materials, as the card
defines them), the figures recomputed from the cases (median and max of |error|, the share covered), and
the targets applied to those.
"""
from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from lifepredict.calibration.window import OperatingWindow, WearCalibration
from lifepredict.gears.geometry import load_scene, scene_from_dict
from lifepredict.gears.surrogate_adaptive import holdout_design
from lifepredict.gears.surrogate_build import shipped_card_path, shipped_model_path
from lifepredict.gears.surrogate_card import held_out_warning, regime_scores, stage_held_out
from lifepredict.gears.surrogate_doe import case_of, stage_groups
from lifepredict.gears.surrogate_life import load_gear_model, predict_life_surrogate
from surrogate.gear_doe import regime_label, regime_of

CAL = WearCalibration(kd=1e-8, kd_ci95=(1e-8, 1e-8), window=OperatingWindow((1e-3, 1e6), (1e-6, 1e9)), source="test")
PLANETARY = Path(__file__).resolve().parents[1] / "lifepredict" / "data" / "planetary_si3n4.toml"
CARD = json.loads(shipped_card_path().read_text(encoding="utf-8"))
# (draw, the card's cases of it, holdout_design's name of the draw)
DRAWS = [("stop", CARD["adaptive"]["stop_holdout"]["cases"], "stop"),
         ("reported", CARD["holdout"]["cases"], "reported"),
         ("friction", CARD["friction_holdout"]["cases"], "friction")]


def case_regime(c: dict) -> str:
    """The regime of a held-out case from its own fields (the card's definition, written out here)."""
    dec = math.floor(math.log10(c["wear_over_load"]))
    mat = 2 if c["two_materials"] else 1
    return (f"{'internal' if c['internal'] else 'external'}, wear/load 1e{dec}..1e{dec + 1}, "
            f"{mat} material{'s' if mat == 2 else ''}")


def recomputed(cases: list, label: str) -> dict:
    err = np.abs([c["error"] for c in cases if case_regime(c) == label])
    cov = [bool(c["covered"]) for c in cases if case_regime(c) == label]
    return {"n": err.size, "median": float(np.median(err)), "max": float(err.max()), "coverage": float(np.mean(cov))}


def misses(fig: dict, t: dict) -> bool:
    return (fig["median"] > t["median_abs_life_error"] or fig["max"] > t["max_abs_life_error"]
            or fig["coverage"] < t["coverage"])


def test_a_stage_regime_is_the_regime_its_held_out_case_was_scored_in():
    """The report's regime of a stage (from its groups) is the one the build scored the case in: every held-out
    case of the three draws, realised as a stage again (~1 s)."""
    for _, cases, name in DRAWS:
        design = holdout_design(CARD, name)
        for c in cases:
            scene, st = case_of(design.iloc[c["case_id"]]).scene_and_stage()
            assert regime_label(regime_of(stage_groups(scene, st))) == case_regime(c), (name, c["case_id"])


def test_the_figures_are_those_of_the_cards_cases():
    """Median and max of |error| and the coverage per regime equal the card's cases recomputed. Both sides read
    the same stored floats (the card's JSON, not a computation of any library here): the max is one of them,
    the median of 10 the mean of the two middle ones, the coverage k / n, the same IEEE operations whichever
    numpy or pandas does them; 1e-12 only leaves room for a median taken another way (a different summation)."""
    seen = 0
    for draw, cases, _ in DRAWS:
        for label in sorted({case_regime(c) for c in cases}):
            (score,) = [s for s in regime_scores(CARD, label) if s.draw == draw]
            ref = recomputed(cases, label)
            assert score.n_runs == ref["n"] >= 10
            assert score.median_abs_life_error == pytest.approx(ref["median"], rel=1e-12)
            assert score.max_abs_life_error == pytest.approx(ref["max"], rel=1e-12)
            assert score.coverage == pytest.approx(ref["coverage"], rel=1e-12)
            assert bool(score.misses) == misses(ref, CARD["adaptive"]["targets"])
            seen += 1
    assert seen == 36                  # 12 regimes x 3 draws


def test_a_missed_target_warns_with_the_draws_figures():
    """Each target on its own: a card whose one draw misses it in a regime warns with that figure; all met: no
    warning."""
    label = "external, wear/load 1e2..1e3, 1 material"
    base = {"regime": label, "n": 10, "median_abs_life_error": 0.01, "max_abs_life_error": 0.05, "coverage": 1.0}
    for change, said in (({"median_abs_life_error": 0.04}, "median 4.0 % > 3 %"),
                         ({"max_abs_life_error": 0.212}, "max 21.2 % > 10 %"),
                         ({"coverage": 0.8}, "band coverage 80 % < 90 %"),
                         ({}, None)):
        card = {"adaptive": {"targets": CARD["adaptive"]["targets"],
                             "stop_holdout": {"seed": 1, "by_regime": [base]},
                             "reported_holdout": {"seed": 2, "read_by_stop_rule": False}},
                "holdout": {"by_regime": [{**base, **change}]}}
        groups = {"internal": False, "wear_group": 0.05, "load_group": 0.05 / 420.0, "e_ratio": 1.0, "nu_ratio": 1.0}
        rec = stage_held_out(card, groups)
        assert rec["regime"] == label and [d["draw"] for d in rec["draws"]] == ["stop", "reported"]
        w = held_out_warning("s", rec)
        if said is None:
            assert w is None
        else:
            assert said in w and "1 of 2 draws" in w and "(seed 2)" in w and "seed 1" not in w


def _worst_case_scene():
    """The scene of the blind draws' case with the largest |error| (friction or reported draw)."""
    draw, cases, name = max(DRAWS[1:], key=lambda d: max(abs(c["error"]) for c in d[1]))
    worst = max(cases, key=lambda c: abs(c["error"]))
    return case_of(holdout_design(CARD, name).iloc[worst["case_id"]]).scene_and_stage()[0], case_regime(worst)


def test_a_life_says_what_its_regime_scored():
    """The shipped model on the blind draws' worst design and on the shipped planetary: the record holds the
    card's figures of each stage's regime, and a stage warns exactly when a recomputed draw misses a target
    there."""
    worst, worst_label = _worst_case_scene()
    for scene in (worst, load_scene(PLANETARY)):
        res = predict_life_surrogate(scene, CAL, force=True)
        for st in scene.stages:
            rec = res.surrogate["stages"][st.name]["held_out"]
            label = regime_label(regime_of(stage_groups(scene, st)))
            assert rec["regime"] == label and rec["card"] and len(rec["draws"]) == 3
            expect = [d for d, cases, _ in DRAWS if misses(recomputed(cases, label), CARD["adaptive"]["targets"])]
            assert [d["draw"] for d in rec["draws"] if d["misses"]] == expect
            said = [w for w in res.warnings if w.startswith(f"{st.name}: in its regime")]
            assert len(said) == (1 if expect else 0)
            if expect:
                assert label in said[0] and f"{len(expect)} of 3 draws" in said[0]
    assert worst_label == regime_label(regime_of(stage_groups(worst, worst.stages[0])))


def test_a_model_file_without_its_card_says_there_is_none(tmp_path):
    """A user's model file copied without its card: the life is computed, its record says no card, no warning."""
    model_file = tmp_path / "mine.skops"
    shutil.copy(shipped_model_path(), model_file)
    worst, _ = _worst_case_scene()
    res = predict_life_surrogate(worst, CAL, model=load_gear_model(model_file), force=True, model_path=model_file)
    rec = res.surrogate["stages"][worst.stages[0].name]["held_out"]
    assert rec["card"] is False and rec["draws"] == []
    assert not any("in its regime" in w for w in res.warnings)
    assert sum(w.startswith(f"no model card beside {model_file}") for w in res.warnings) == 1
    shutil.copy(shipped_card_path(), model_file.with_suffix(".json"))    # the card beside it: the figures again
    res = predict_life_surrogate(worst, CAL, model=load_gear_model(model_file), force=True, model_path=model_file)
    assert res.surrogate["stages"][worst.stages[0].name]["held_out"]["card"] is True
    assert not any(w.startswith("no model card") for w in res.warnings)


def test_a_design_sweep_row_carries_its_regime_and_the_cards_misses_there():
    """``design`` on the shipped model: the blind draws' worst design and the shipped planetary, each row with
    its limiting stage's regime and the count of the card's draws that missed a target there, as report's
    record of the same design gives them (the sweep's batched path against ``predict_life_surrogate``)."""
    from lifepredict.design.model import Design
    from lifepredict.design.spec import content_hash
    from lifepredict.design.surrogate_model import SurrogateLifeModel
    from lifepredict.design.sweep import read_base

    worst_case = max(DRAWS[1:], key=lambda d: max(abs(c["error"]) for c in d[1]))
    case = max(worst_case[1], key=lambda c: abs(c["error"]))
    worst = case_of(holdout_design(CARD, worst_case[2]).iloc[case["case_id"]]).scene_dict()
    bases = [worst, read_base(PLANETARY)]
    rows = SurrogateLifeModel(CAL).predict([Design({}, s, content_hash(s)) for s in bases])
    expected = []
    for row, base in zip(rows, bases):
        scene = scene_from_dict(base)
        res = predict_life_surrogate(scene, CAL, force=True)
        held = res.surrogate["stages"][res.limiting.stage]["held_out"]
        assert row.method == "surrogate" and row.surrogate_regime == held["regime"]
        expected.append(sum(misses(recomputed(cases, held["regime"]), CARD["adaptive"]["targets"])
                            for _, cases, _ in DRAWS))
        assert row.surrogate_regime_misses == expected[-1]
    assert expected[0] >= 1 or all(not misses(recomputed(c, case_regime(x)), CARD["adaptive"]["targets"])
                                   for _, c, _ in DRAWS for x in c)


def test_a_card_is_parsed_once_per_content(tmp_path):
    """``read_card`` keys its parse by the card's bytes: the same file gives the same parse, a changed file its
    new content at once, a file that is not JSON none."""
    from lifepredict.gears.surrogate_card import read_card

    p = tmp_path / "m.json"
    p.write_text(json.dumps({"holdout": {"by_regime": []}, "n": 1}))
    first = read_card(p)
    assert first["n"] == 1 and read_card(p) is first
    p.write_text(json.dumps({"holdout": {"by_regime": []}, "n": 2}))
    assert read_card(p)["n"] == 2
    p.write_text("not json")
    assert read_card(p) is None and read_card(tmp_path / "missing.json") is None
