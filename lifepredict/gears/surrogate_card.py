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

from surrogate.gear_doe import regime_label, regime_of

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


def _draws(card: dict) -> list[tuple[str, int | None, list]]:
    """(draw, seed, by_regime rows) of every held-out draw of ``card`` (a card of before the adaptive builds
    has its one draw as ``holdout``, with no seed)."""
    ad = card.get("adaptive") or {}
    out = []
    if ad.get("stop_holdout"):
        out.append(("stop", ad["stop_holdout"].get("seed"), ad["stop_holdout"].get("by_regime") or []))
    rep = ad.get("reported_holdout") or {}
    # an adaptive card whose stop rule read its ``holdout`` has it as the stop draw already
    if card.get("holdout") and not (ad and rep.get("read_by_stop_rule", True)):
        out.append(("reported" if ad else "held-out", rep.get("seed"), card["holdout"].get("by_regime") or []))
    if card.get("friction_holdout"):
        fr = card["friction_holdout"]
        out.append(("friction", fr.get("seed"), fr.get("by_regime") or []))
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
    for draw, seed, rows in _draws(card):
        for row in rows:
            if row.get("regime") == label:
                out.append(RegimeScore(draw, None if seed is None else int(seed), int(row["n"]),
                                       float(row["median_abs_life_error"]), float(row["max_abs_life_error"]),
                                       float(row["coverage"]), missed_targets(row, targets)))
    return tuple(out)


def misses_by_regime(card: dict) -> dict:
    """{regime label: how many of the card's draws missed a target there}, over every regime a draw scored."""
    labels = {row["regime"] for _, _, rows in _draws(card) for row in rows if "regime" in row}
    return {label: sum(bool(s.misses) for s in regime_scores(card, label)) for label in labels}


def stage_held_out(card: dict | None, groups) -> dict:
    """The held-out record of a stage (its ``surrogate_doe.stage_groups``) on the model of ``card``:
    its regime, the card's figures there per draw, the targets. ``card`` None: the record says there was none."""
    label = regime_label(regime_of(groups))
    if card is None:
        return {"regime": label, "card": False, "draws": [], "targets": {}}
    return {"regime": label, "card": True, "draws": [asdict(s) for s in regime_scores(card, label)],
            "targets": targets_of(card)}


def held_out_warning(stage_name: str, record: dict) -> str | None:
    """A warning when a draw of the card missed a target in the stage's regime (``stage_held_out``), with the
    draw's figures; None when every draw met them (or the card has none there)."""
    missed = [d for d in record["draws"] if d["misses"]]
    if not missed:
        return None
    t = record["targets"]
    said = "; ".join(f"{DRAW_WORDS.get(d['draw'], d['draw'])}" + (f" (seed {d['seed']})" if d["seed"] is not None
                                                                   else "")
                     + f", {d['n_runs']} runs: median {100 * d['median_abs_life_error']:.1f} %, max "
                       f"{100 * d['max_abs_life_error']:.1f} %, band coverage {100 * d['coverage']:.0f} % ("
                     + ", ".join(d["misses"]) + ")" for d in missed)
    return (f"{stage_name}: in its regime ({record['regime']}) the surrogate missed its held-out targets (median "
            f"<= {100 * t['median_abs_life_error']:g} %, max <= {100 * t['max_abs_life_error']:g} %, band coverage "
            f">= {100 * t['coverage']:g} %) on {len(missed)} of {len(record['draws'])} draws of converged FE runs "
            f"it never saw: {said}. This life can lie outside its band by more than the band says; "
            "`report --fe` runs the FE flank wear itself")
