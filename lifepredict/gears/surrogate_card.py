"""What a gear surrogate's card measured in the regime of a stage (issue 22: the held-out table per regime).

``lifepredict surrogate build-gear`` scores the model it writes on held-out converged FE runs that the fit
never saw, regime by regime (``surrogate.gear_doe.regime_of``: external or internal mesh, decade of the
allowable wear over the load group, one or two materials), and writes the figures into the card beside the
model (``MODEL.json``). An adaptive build's card holds up to three such draws:

* ``adaptive.stop_holdout``: the draw its stop rule read (the rule's targets hold there by construction);
* ``holdout``: a second draw no rule read (``adaptive.reported_holdout.read_by_stop_rule`` False);
* ``friction_holdout``: a draw with tooth friction, also read by no rule.

The band of a surrogate life is calibrated over all regimes. Where one draw met a target in a regime and
another did not, a design of that regime can lie farther from its FE life than the band says, so a life on
the model quotes its stage's figures (``stage_held_out``: report.json ``surrogate.stages[NAME].held_out``)
and warns where a draw missed a target (``held_out_warning``). The figures are the card's own: nothing is
recomputed, so the record says what the build measured, for whichever card the model came with.
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass
from pathlib import Path

from surrogate.gear_doe import (PATH_END_RATE_RATIO, PATH_END_WEAR_OVER_LOAD, group_values, in_path_end_zone,
                                path_end_rate_ratio, regime_label, regime_of)

#: the held-out targets of issue 22, per regime (what a build aims at and writes into its card)
TARGETS = {"median_abs_life_error": 0.03, "max_abs_life_error": 0.10, "coverage": 0.90}

#: how the warning names each draw of a card
DRAW_WORDS = {"stop": "the draw its stop rule read", "reported": "a draw no rule read",
              "friction": "a draw with tooth friction", "held-out": "the held-out draw"}


@dataclass(frozen=True)
class RegimeScore:
    """One held-out draw's figures in one regime, as the card gives them, and the targets they miss."""

    draw: str                    # "stop", "reported", "friction" or "held-out" (``DRAW_WORDS``)
    seed: int | None
    n_runs: int
    median_abs_life_error: float
    max_abs_life_error: float
    coverage: float
    #: each missed target in words ("max 21.2 % > 10 %"), empty when all are met
    misses: tuple[str, ...]


def card_path_of(model_path) -> Path:
    """The card beside a model file (``surrogate.gear_build.save_build`` writes ``MODEL.json``)."""
    return Path(model_path).with_suffix(".json")


#: parsed cards by the sha256 of their bytes (a card is read on every surrogate life: parsing its 0.3 MB
#: was 15 ms of a 55 ms life on the shipped planetary; the bytes are read and hashed every time, ~1 ms)
_CARDS: dict = {}


def read_card(path) -> dict | None:
    """The card at ``path`` (parsed once per content; read-only: shared by every caller); None when there is
    none (a model file copied without it) or it is not a card."""
    try:
        raw = Path(path).read_bytes()
    except OSError:
        return None
    key = hashlib.sha256(raw).hexdigest()
    if key not in _CARDS:
        try:
            card = json.loads(raw.decode("utf-8"))
        except ValueError:
            return None
        _CARDS[key] = card if isinstance(card, dict) else None
    return _CARDS[key]


def _draws(card: dict) -> list[tuple[str, int | None, list, dict]]:
    """(draw, seed, by_regime rows, path-end zone summary or {}) of every held-out draw of ``card`` (a card of
    before the adaptive builds has its one draw as ``holdout``, with no seed)."""
    ad = card.get("adaptive") or {}
    out = []
    if ad.get("stop_holdout"):
        st = ad["stop_holdout"]
        out.append(("stop", st.get("seed"), st.get("by_regime") or [], st.get("path_end") or {}))
    rep = ad.get("reported_holdout") or {}
    # an adaptive card whose stop rule read its ``holdout`` has it as the stop draw already
    if card.get("holdout") and not (ad and rep.get("read_by_stop_rule", True)):
        ho = card["holdout"]
        out.append(("reported" if ad else "held-out", rep.get("seed"), ho.get("by_regime") or [],
                    ho.get("path_end") or {}))
    if card.get("friction_holdout"):
        fr = card["friction_holdout"]
        out.append(("friction", fr.get("seed"), fr.get("by_regime") or [], fr.get("path_end") or {}))
    return out


def targets_of(card: dict) -> dict:
    """The held-out targets the card's build aimed at (``adaptive.targets``), else issue 22's."""
    targets = (card.get("adaptive") or {}).get("targets")
    return dict(targets) if targets else dict(TARGETS)


def missed_targets(row: dict, targets: dict) -> tuple[str, ...]:
    """The targets a regime's row of ``holdout_by_regime`` misses, each in words ("max 21.2 % > 10 %"); empty
    when it meets them all (the stop rule's test too, ``surrogate_adaptive.regime_meets``). A figure that is
    not a number misses its target."""
    out = []
    if not row["median_abs_life_error"] <= targets["median_abs_life_error"]:
        out.append(f"median {100 * row['median_abs_life_error']:.1f} % > {100 * targets['median_abs_life_error']:g} %")
    if not row["max_abs_life_error"] <= targets["max_abs_life_error"]:
        out.append(f"max {100 * row['max_abs_life_error']:.1f} % > {100 * targets['max_abs_life_error']:g} %")
    if not row["coverage"] >= targets["coverage"]:
        out.append(f"band coverage {100 * row['coverage']:.0f} % < {100 * targets['coverage']:g} %")
    return tuple(out)


def regime_scores(card: dict, label: str) -> tuple[RegimeScore, ...]:
    """Every draw's figures in the regime named ``label`` (``surrogate.gear_doe.regime_label``)."""
    targets = targets_of(card)
    out = []
    for draw, seed, rows, _ in _draws(card):
        for row in rows:
            if row.get("regime") == label:
                out.append(RegimeScore(draw, None if seed is None else int(seed), int(row["n"]),
                                       float(row["median_abs_life_error"]), float(row["max_abs_life_error"]),
                                       float(row["coverage"]), missed_targets(row, targets)))
    return tuple(out)


def misses_by_regime(card: dict) -> dict:
    """{regime label: how many of the card's draws missed a target there}, over every regime a draw scored."""
    labels = {row["regime"] for _, _, rows, _ in _draws(card) for row in rows if "regime" in row}
    return {label: sum(bool(s.misses) for s in regime_scores(card, label)) for label in labels}


def path_end_scores(card: dict) -> tuple[RegimeScore, ...]:
    """Every draw's figures in the path-end zone (``surrogate.gear_doe.in_path_end_zone``; the card's
    ``path_end`` of each draw, ``surrogate.gear_build.holdout_path_end``), draws with runs there only."""
    targets = targets_of(card)
    return tuple(RegimeScore(draw, None if seed is None else int(seed), int(z["n"]), float(z["median_abs_life_error"]),
                             float(z["max_abs_life_error"]), float(z["coverage"]), missed_targets(z, targets))
                 for draw, seed, _, z in _draws(card) if z.get("n"))


def stage_path_end(card: dict | None, groups, desc: dict) -> dict:
    """The path-end record of a stage: its limiting flank's ``path_end_rate_ratio`` (``desc``: the flank's unworn
    descriptors), its allowable wear over load group, whether that is the zone, and there the card's figures per
    draw (``path_end_scores``; none when the card has no runs in the zone)."""
    g = group_values(groups)
    ratio, wol = path_end_rate_ratio(desc), float(g["wear_group"]) / float(g["load_group"])
    zone = in_path_end_zone(ratio, wol)
    return {"rate_ratio": ratio, "wear_over_load": wol, "in_zone": zone,
            "zone": {"rate_ratio_at_least": PATH_END_RATE_RATIO, "wear_over_load_below": PATH_END_WEAR_OVER_LOAD},
            "draws": [asdict(s) for s in path_end_scores(card)] if zone and card is not None else []}


def stage_held_out(card: dict | None, groups, desc: dict | None = None) -> dict:
    """The held-out record of a stage (its ``surrogate_doe.stage_groups``) on the model of ``card``:
    its regime, the card's figures there per draw, the targets; with ``desc`` (the limiting flank's unworn
    descriptors) its ``path_end`` record too (``stage_path_end``). ``card`` None: the record says there was none."""
    label = regime_label(regime_of(groups))
    out = {"regime": label, "card": card is not None,
           "draws": [] if card is None else [asdict(s) for s in regime_scores(card, label)],
           "targets": {} if card is None else targets_of(card)}
    if desc is not None:
        out["path_end"] = stage_path_end(card, groups, desc)
    return out


def _draws_said(draws: list) -> str:
    """The figures of the draws (``RegimeScore`` as dicts) in the words of a warning, with the targets each missed."""
    return "; ".join(f"{DRAW_WORDS.get(d['draw'], d['draw'])}" + (f" (seed {d['seed']})" if d["seed"] is not None
                                                                   else "")
                     + f", {d['n_runs']} runs: median {100 * d['median_abs_life_error']:.1f} %, max "
                       f"{100 * d['max_abs_life_error']:.1f} %, band coverage {100 * d['coverage']:.0f} % ("
                     + ", ".join(d["misses"]) + ")" for d in draws)


def path_end_warning(stage_name: str, record: dict) -> str | None:
    """A warning for a stage in the path-end zone (``stage_held_out``'s ``path_end``) where a draw of the card
    missed a target among its held-out runs in that zone, with the draw's figures; None outside the zone or
    when every draw met them there."""
    pe = record.get("path_end") or {}
    missed = [d for d in pe.get("draws", []) if d["misses"]]
    if not pe.get("in_zone") or not missed:
        return None
    said = _draws_said(missed)
    return (f"{stage_name}: a path end of its limiting flank wears, unworn, at {100 * pe['rate_ratio']:.0f} % of the "
            f"deepest point's rate, and the allowable wear is {pe['wear_over_load']:.3g} load groups (the zone: >= "
            f"{100 * pe['zone']['rate_ratio_at_least']:g} % and under {pe['zone']['wear_over_load_below']:g}). There "
            "the tooth deflection loads the path end harder than the fast model's load sharing, and on held-out FE "
            f"runs in this zone the surrogate missed its targets: {said}. `report --fe` runs the FE flank wear itself")


def held_out_warning(stage_name: str, record: dict) -> str | None:
    """A warning when a draw of the card missed a target in the stage's regime (``stage_held_out``), with the
    draw's figures; None when every draw met them (or the card has none there)."""
    missed = [d for d in record["draws"] if d["misses"]]
    if not missed:
        return None
    t = record["targets"]
    said = _draws_said(missed)
    return (f"{stage_name}: in its regime ({record['regime']}) the surrogate missed its held-out targets (median "
            f"<= {100 * t['median_abs_life_error']:g} %, max <= {100 * t['max_abs_life_error']:g} %, band coverage "
            f">= {100 * t['coverage']:g} %) on {len(missed)} of {len(record['draws'])} draws of converged FE runs "
            f"it never saw: {said}. This life can lie outside its band by more than the band says; "
            "`report --fe` runs the FE flank wear itself")
