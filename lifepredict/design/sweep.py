"""One design run: parse the sweep, evaluate every design, pick, verify, write the files.

``run_design`` is the library call behind ``lifepredict design``. Feasible = valid, limiting
point inside the calibration window, and life at the chosen quantile >= the target.
The recommended design minimises ``objective`` (default ``volume_mm3``, the stage's
envelope volume; ``-KEY`` maximises) over the feasible set; without a target it is the
longest-lived in-window design.

Every input is checked first (``plan_design``: flags, the base scene as ``report`` validates
it, the sweep and its size, the output folders), so a bad one is one ``InputError`` before any
design is evaluated or any file written; the files then go to ``out_dir`` as a set
(``lifepredict.files.staged_run``, as ``report``'s).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lifepredict.errors import PARAM_SLOT, InputError
from lifepredict.design.model import ROW_KEYS, Design, DesignRow, DirectLifeModel
from lifepredict.design.scaled_model import ScaledLifeModel
from lifepredict.design.requirements import feasible_order, recommend
from lifepredict.design.runner import cap_jobs, check_dask_address
from lifepredict.design.surrogate_model import SurrogateLifeModel, regime_warnings
from lifepredict.design.torque import TORQUE_KEY, solve_torque_capacity, torque_capacity
from lifepredict.versions import library_versions
from lifepredict.design.spec import (OPERATING_KEYS, VaryAxis, apply_design, check_seed, check_sweep_size, design_id,
                                     design_points, parse_vary, requirement_axis, to_toml)

DESIGN_KEYS = frozenset({"designs", "valid", "feasible", "best", "files", "seconds", "method", "quantile",
                         "target", "out_of_window", "invalid_reasons", "verification", "sensitivity",
                         "torque_capacity", "calibration", "geometries", "varied", "objective", "warnings",
                         "timing", "versions", "provenance"})
QUANTILES = ("p10", "p50", "p90")
#: The run set a design run writes into --out (replaced as a set; the cache folder is kept).
DESIGN_FILES = ("designs.csv", "designs.parquet", "design.html", "design.json", "best_design.toml")
#: Row keys that are numbers (an objective must be one: text columns are refused before the sweep).
NUMERIC_ROW_KEYS = tuple(k for k in ROW_KEYS if k not in (
    "design_id", "valid", "reason", "limiting_stage", "limiting_gear", "limiting_flank", "limiting_position",
    "in_window", "method", "window_verdict", "surrogate_outside"))


@dataclass(frozen=True)
class Target:
    """Required life: ``hours`` or ``cycles`` (input revolutions), or neither."""

    hours: float | None = None
    cycles: float | None = None

    def __post_init__(self):
        if self.hours is not None and self.cycles is not None:
            raise InputError("give target_hours or target_cycles, not both")
        for name, v in (("target_hours", self.hours), ("target_cycles", self.cycles)):
            if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float))
                                  or not (math.isfinite(v) and v > 0)):
                raise InputError(f"{PARAM_SLOT} must be a finite number > 0, got {v!r}", param=name)

    @property
    def given(self) -> bool:
        return self.hours is not None or self.cycles is not None

    def column(self, quantile: str) -> str:
        return f"life_hours_{quantile}" if self.hours is not None else f"life_cycles_{quantile}"

    @property
    def value(self) -> float | None:
        return self.hours if self.hours is not None else self.cycles

    def to_dict(self) -> dict:
        return {"hours": self.hours, "cycles": self.cycles}


def read_base(gear_path) -> dict:
    """The parsed GEAR.toml, validated as ``report`` validates it (``lifepredict.schema`` reader
    and ``scene_from_dict``: keys, types, ranges, geometry) before any design is built: one bad
    value of the base would otherwise make every design of the sweep invalid. The message
    names the file and the key."""
    from lifepredict.gears.geometry import scene_from_dict
    from lifepredict.schema import load_toml

    p = Path(gear_path)
    base = load_toml(p, "gear file")
    try:
        scene_from_dict(base, str(p))
    except InputError as exc:
        msg = str(exc)
        # the schema's messages name the file already; the geometry's name only the key
        raise InputError(msg if msg.startswith("gear file") else f"gear file {p.name}: {msg}") from None
    return base


def make_designs(base: dict, axes: list[VaryAxis], samples: int | None = None, seed: int = 0) -> list[Design]:
    out = []
    for point in design_points(axes, samples, seed):
        scene = apply_design(base, point)
        out.append(Design(point, scene, design_id(scene)))
    return out


def make_model(method: str, calibration, jobs: int, backend: str, cache_dir, progress: bool, fe: bool = False,
               target: Target | None = None, quantile: str = "p10", dask_address: str | None = None, gear_model=None):
    """The design model of ``method``; ``gear_model``: a user's gear surrogate file for ``surrogate``."""
    if gear_model is not None and method != "surrogate":
        raise InputError(f"--gear-model names the gear surrogate of --method surrogate, not of --method {method}")
    if method == "direct":
        return DirectLifeModel(calibration, jobs, backend, cache_dir, progress, fe, dask_address=dask_address)
    if method in ("scaled", "surrogate"):
        exact_if = None
        if target is not None and target.given:
            # a borderline design that misses the target cannot become feasible: its window
            # verdict may stay interpolated (flagged in window_verdict)
            def exact_if(lc, lh):
                return (lh if target.hours is not None else lc)[quantile] >= target.value
        if method == "surrogate":  # the scaled model is its fallback outside the envelope
            return SurrogateLifeModel(calibration, jobs, backend, cache_dir, progress, quantile, model=gear_model,
                                      exact_window_if=exact_if, dask_address=dask_address)
        return ScaledLifeModel(calibration, jobs, backend, cache_dir, progress, exact_window_if=exact_if,
                               dask_address=dask_address)
    raise InputError(f"method must be 'surrogate', 'scaled' or 'direct', got {method!r}")


def table(designs: list[Design], rows: list[DesignRow], axes: list[VaryAxis], target: Target, quantile: str,
          base: dict | None = None):
    import pandas as pd

    data, cols = {a.key: [d.point[a.key] for d in designs] for a in axes}, [r.to_dict() for r in rows]
    data.update({k: [c[k] for c in cols] for k in ROW_KEYS})
    # the torque of every design (varied or not): the torque-capacity curve scales from it
    data.setdefault(TORQUE_KEY, [d.scene.get("operation", {}).get("input_torque_n_mm") for d in designs])
    df = pd.DataFrame(data)
    for k in ROW_KEYS:
        if k.startswith(("life_", "window_share", "limiting_radius", "limiting_p_", "limiting_velocity", "volume",
                         "pressure_interp", "share_interp")):
            df[k] = pd.to_numeric(df[k], errors="coerce").astype(float)
    df["valid"] = df["valid"].astype(bool)
    df["in_window"] = df["in_window"].fillna(False).astype(bool)
    life = df[f"life_cycles_{quantile}"]
    if target.given:
        df["meets_target"] = df["valid"] & (df[target.column(quantile)] >= target.value)
    else:
        df["meets_target"] = df["valid"] & life.notna()
    df["feasible"] = df["valid"] & df["in_window"] & df["meets_target"]
    # requirements apart from design variables: only a design at the required load and speed ([operation]) may
    # be recommended; the other rows of a torque/speed axis are its capacity curve. Then the volume limit.
    req = (base or {}).get("requirements") or {}
    df["at_requirement"] = True
    for a in axes:
        if a.key in OPERATING_KEYS:
            df["at_requirement"] &= df[a.key] == float(base["operation"][a.key.split(".")[1]])
    df["feasible"] &= df["at_requirement"]
    df["feasible"] &= df["volume_mm3"] <= req.get("max_volume_mm3", np.inf)
    # as report's CSVs: a life whose limiting point is outside the window is an extrapolation
    df["extrapolated"] = df["valid"] & ~df["in_window"]
    return df


def _objective(df, objective: str):
    key = objective[1:] if objective.startswith("-") else objective
    if key not in df.columns:
        raise InputError(f"--objective {objective}: no such column (varied keys, volume_mm3, life_*)")
    vals = df[key]
    if vals.dtype == object:
        raise InputError(f"--objective {objective}: not a numeric column")
    return -vals if objective.startswith("-") else vals


def _step(axis: VaryAxis, value):
    if axis.kind == "int":
        return [value - 1, value + 1]
    h = 0.02 * abs(value) if value else 0.02 * max(abs(axis.lo or 0.0), abs(axis.hi or 0.0), 1e-3)
    return [value - h, value + h]


def sensitivity(model, base: dict, axes: list[VaryAxis], best_point: dict, best_row: DesignRow, quantile: str) -> list[dict]:
    """d ln(life) / d ln(key) at the recommended design, central differences (+-2 %, +-1 for
    integer keys) on fresh evaluations with the same model; one-sided where a neighbour is invalid."""
    designs, where = [], []
    for a in axes:
        if not a.numeric:
            continue
        x0 = best_point[a.key]
        for x in _step(a, x0):
            p = dict(best_point)
            p[a.key] = type(x0)(x) if a.kind == "int" else float(x)
            scene = apply_design(base, p)
            designs.append(Design(p, scene, design_id(scene)))
            where.append(a.key)
    rows = model.predict(designs) if designs else []
    col = f"life_cycles_{quantile}"
    l0 = getattr(best_row, col)
    out = []
    for a in axes:
        if not a.numeric:
            continue
        x0 = best_point[a.key]
        pts = [(d.point[a.key], r) for d, r, k in zip(designs, rows, where) if k == a.key]
        ok = [(x, getattr(r, col)) for x, r in pts if r.valid and getattr(r, col) and x > 0]
        entry = {"key": a.key, "value": x0, "dlnlife_dlnkey": None, "note": ""}
        if x0 <= 0:
            entry["note"] = "key <= 0: no log derivative"
        elif len(ok) == 2:
            (xa, la), (xb, lb) = ok
            entry["dlnlife_dlnkey"] = (math.log(lb) - math.log(la)) / (math.log(xb) - math.log(xa))
        elif len(ok) == 1:
            (xa, la), = ok
            entry["dlnlife_dlnkey"] = (math.log(la) - math.log(l0)) / (math.log(xa) - math.log(x0))
            entry["note"] = "one-sided (other neighbour invalid: " + "; ".join(
                r.reason for _, r in pts if not r.valid) + ")"
        else:
            entry["note"] = "both neighbours invalid: " + "; ".join(r.reason or "" for _, r in pts)
        methods = {r.method for _, r in pts if r.valid}
        if any((m == "surrogate") != (best_row.method == "surrogate") for m in methods):
            # a neighbour across the gear surrogate's envelope: two wear models in one difference
            cross = f"a neighbour lies across the gear surrogate's envelope ({', '.join(sorted(methods))})"
            entry["note"] = f"{entry['note']}; {cross}" if entry["note"] else cross
        out.append(entry)
    return out


def verify(designs: list[Design], rows: list[DesignRow], df, best_idx, k: int, calibration, jobs: int, backend: str,
           cache_dir, progress: bool, fe: bool, quantile: str, method: str = "scaled", target: Target | None = None,
           order: list[int] = ()) -> dict:
    """The K best feasible designs (the recommended one, then ``order``: ``requirements.feasible_order``)
    on a model of higher fidelity, re-ranked (``design.verify``)."""
    from lifepredict.design.verify import verify_designs

    ranked = ([best_idx] if best_idx is not None else []) + [i for i in order if i != best_idx]
    return verify_designs(designs, rows, df, ranked, k, calibration, jobs, backend, cache_dir, progress, fe,
                          quantile, method, target or Target())


@dataclass(frozen=True)
class DesignPlan:
    """A checked design request: every input validated, nothing computed or written yet."""

    base: dict
    axes: tuple
    designs: int
    jobs: int
    cache: Path
    keep: tuple         # names in --out that survive the swap of the run set (the default cache)
    dask_address: str | None = None   # a running Dask scheduler (--dask-scheduler): the sweep runs there


def plan_design(gear_path, vary: list[str], out_dir, quantile: str = "p10", samples: int | None = None,
                seed: int = 0, objective: str = "volume_mm3", verify_k: int = 3, jobs: int = 1,
                backend: str = "local", cache_dir=None, dask_address: str | None = None) -> DesignPlan:
    """Every check of a design run, cheapest first, before any design is evaluated or any file
    written (``InputError`` naming the parameter / key / file)."""
    from lifepredict.files import check_output_dir, check_writable_dir

    if quantile not in QUANTILES:
        raise InputError(f"quantile must be one of {', '.join(QUANTILES)}, got {quantile!r}")
    if backend not in ("local", "dask"):
        raise InputError(f"backend must be 'local' or 'dask', got {backend!r}")
    if isinstance(verify_k, bool) or not isinstance(verify_k, int) or verify_k < 0:
        raise InputError(f"{PARAM_SLOT} must be an integer >= 0, got {verify_k!r}", param="verify_k")
    check_seed(seed)
    if dask_address is not None:
        check_dask_address(dask_address)
    if backend == "dask" or dask_address is not None:
        try:
            import dask.distributed  # noqa: F401
        except ImportError:
            raise InputError("backend 'dask' needs the dask extra: pip install 'lifepredict[dask]'") from None
    if not vary:
        raise InputError("give at least one --vary KEY=LO:HI:N")
    out = check_output_dir(out_dir)
    if cache_dir is not None:
        cache = check_writable_dir(cache_dir, "--cache")
    else:  # the default cache lives inside --out: a file there is a file where a folder must go
        cache = check_output_dir(out / "cache")
    base = read_base(gear_path)
    axes = tuple(requirement_axis(parse_vary(v, base, lhs=samples is not None), base, samples is not None)
                 for v in vary)
    n = check_sweep_size(list(axes), samples)
    key = objective[1:] if objective.startswith("-") else objective
    if key in OPERATING_KEYS:
        raise InputError(f"--objective {objective}: torque and speed are requirements, not design variables "
                         "(a --vary of them is a capacity curve); minimise a design's volume_mm3 or a design key")
    if key not in {a.key for a in axes if a.numeric} | set(NUMERIC_ROW_KEYS) | {TORQUE_KEY}:
        raise InputError(f"--objective {objective}: no such numeric column (a numeric varied key, volume_mm3, "
                         "life_cycles_p10, ...)")
    keep = ("cache",) if cache_dir is None else ()
    return DesignPlan(base, axes, n, cap_jobs(jobs), cache, keep, dask_address)



def run_design(gear_path, vary: list[str], calibration, out_dir, target: Target | None = None,
               quantile: str = "p10", samples: int | None = None, seed: int = 0, objective: str = "volume_mm3",
               verify_k: int = 3, verify_fe: bool = False, jobs: int = 1, backend: str = "local",
               method: str = "surrogate", progress: bool = False, cache_dir=None, notes: list[str] = (),
               material_mismatch: bool = False, calibration_path=None, dask_address: str | None = None,
               gear_model=None) -> dict:
    """The whole ``lifepredict design`` run; returns the JSON payload (``DESIGN_KEYS``). ``notes`` go
    first in its warnings; ``material_mismatch``: the calibration was allowed on another material pair;
    ``calibration_path``: the calibration's file (hashed in ``provenance``; else its values are);
    ``dask_address``: a running Dask scheduler the sweep's simulations go to (the few verification runs
    stay local, on ``jobs``). Every library warning of the computation becomes a one-line note in the warnings.

    Checked first (``plan_design``), then run into a staging folder that becomes ``out_dir``'s
    run set on success (``lifepredict.files.staged_run``): a refused or failed run writes
    nothing there but the resumable cache."""
    from lifepredict.files import staged_run

    t0 = time.perf_counter()
    target = target or Target()
    first = read_base(gear_path)
    req = first.get("requirements") or {}   # [requirements]: the flags override it
    target = target if target.given or req.get("life_hours") is None else Target(hours=req["life_hours"])
    quantile = quantile or req.get("quantile", "p10")
    if first.get("duty") and method != "direct":
        raise InputError("a [[duty]] scene needs --method direct (the scaled and surrogate design models run one "
                         "operating point); report and compare take the duty on every model")
    from lifepredict.progress import captured_run_notes

    with captured_run_notes() as pre:   # the checks' warnings (--jobs capped): notes of the page and JSON too
        plan = plan_design(gear_path, vary, out_dir, quantile, samples, seed, objective, verify_k, jobs, backend,
                           cache_dir, dask_address)
    notes = list(notes) + pre
    model = make_model(method, calibration, plan.jobs, "dask" if dask_address else backend, plan.cache, progress,
                       target=target, quantile=quantile, dask_address=dask_address, gear_model=gear_model)
    with staged_run(out_dir, DESIGN_FILES, "design.json", keep=plan.keep) as stage:
        inputs = {"base scene": gear_path, "calibration": calibration_path or calibration.to_dict(),
                  **({"gear surrogate": gear_model} if gear_model is not None else {})}
        return _run(plan, model, calibration, stage, target, quantile, samples, seed, objective, verify_k,
                    verify_fe, backend, method, progress, t0, list(notes), material_mismatch, inputs)


def _run(plan: DesignPlan, model, calibration, out: Path, target: Target, quantile: str, samples, seed: int,
         objective: str, verify_k: int, verify_fe: bool, backend: str, method: str, progress: bool, t0: float,
         notes: list[str], material_mismatch: bool, inputs: dict):
    base, axes, jobs, cache = plan.base, list(plan.axes), plan.jobs, plan.cache
    from lifepredict.progress import captured_warnings

    with captured_warnings() as caught:   # every library warning becomes a note of the page and JSON
        designs = make_designs(base, axes, samples, seed)
        timing = {"setup_s": time.perf_counter() - t0}
        t1 = time.perf_counter()
        rows = model.predict(designs)
        stats = dict(model.stats_)  # before the sensitivity runs predict again
        timing["evaluate_s"] = time.perf_counter() - t1
        timing["designs_per_s"] = len(designs) / max(timing["evaluate_s"], 1e-9)
        t1 = time.perf_counter()
        df = table(designs, rows, axes, target, quantile, base)
        order = feasible_order(df, target, quantile, objective, _objective(df, objective)) if df["feasible"].any() else []
        best_idx, precision = recommend(order, designs, base, calibration, target, quantile)
        notes += [precision["note"]] if precision and best_idx is None else []
        sens, tcap, best = [], None, None
        if best_idx is not None:
            sens = sensitivity(model, base, axes, designs[best_idx].point, rows[best_idx], quantile)
            tcap = torque_capacity(df, axes, best_idx, target, quantile, samples is None)
            if tcap is not None and model.method == "surrogate":
                tcap = solve_torque_capacity(tcap, model, base, designs, target, quantile)
            best = _best_summary(designs, rows, best_idx, quantile)
            best["precision_at_target"] = precision
        timing["select_sensitivity_s"] = time.perf_counter() - t1
        t1 = time.perf_counter()
        ver = verify(designs, rows, df, best_idx, verify_k, calibration, jobs, backend, cache, progress, verify_fe,
                     quantile, model.method, target, order)
        timing["verify_s"] = time.perf_counter() - t1
    notes += [f"library warning: {w}" for w in caught]
    t1 = time.perf_counter()
    files = write_outputs(out, df, designs, best_idx)
    n_oow = int((df["valid"] & ~df["in_window"]).sum())
    from lifepredict.design.verify import miss_warnings

    warnings = miss_warnings(ver, target, quantile) + _run_warnings(df, n_oow, stats, axes, model.method)
    reasons = df.loc[~df["valid"], "reason"].value_counts().head(10)
    payload = {
        "versions": library_versions(),
        "designs": int(len(df)), "valid": int(df["valid"].sum()), "feasible": int(df["feasible"].sum()),
        "best": best, "files": files, "seconds": None,
        "method": {"model": model.method, "geometries": stats.get("geometries"),
                   "borderline_exact": stats.get("borderline_exact"),
                   "borderline_unresolved": stats.get("borderline_unresolved"),
                   "max_pressure_interp_error": _nanmax(df["pressure_interp_error"]),
                   "max_share_interp_error": _nanmax(df["share_interp_error"]),
                   "inside_envelope": stats.get("inside_envelope"), "outside_envelope": stats.get("outside_envelope"),
                   "surrogate_geometries": stats.get("surrogate_geometries"),
                   "mesh_passes": stats.get("mesh_passes"), **({"kd_law": stats["kd_law"]} if stats.get("kd_law") else {})},
        "quantile": quantile, "target": target.to_dict(), "objective": objective,
        "out_of_window": n_oow, "invalid_reasons": {str(k): int(v) for k, v in reasons.items()},
        "verification": ver, "sensitivity": sens, "torque_capacity": tcap,
        "calibration": {"kd": calibration.kd, "kd_ci95": list(calibration.kd_ci95),
                        "window": calibration.window.to_dict(), "source": calibration.source,
                        **({"material_mismatch": True} if material_mismatch else {})},
        "geometries": stats.get("geometries", len(designs) if method == "direct" else None),
        "varied": [{"key": a.key, "kind": a.kind, "values": list(a.values) if samples is None else
                    (list(a.values) if a.kind == "category" else [a.lo, a.hi]),
                    "role": "requirement (capacity curve)" if a.key in OPERATING_KEYS else "design"} for a in axes],
        "warnings": notes + warnings, "timing": timing,
        "provenance": _provenance(inputs, model.method, ver),
    }
    from lifepredict.design.page import write_html

    write_html(out / "design.html", df, axes, payload, target, quantile, samples is None)
    timing["outputs_s"] = time.perf_counter() - t1
    payload["files"] = files + ["design.html", "design.json"]
    payload["seconds"] = time.perf_counter() - t0
    from lifepredict.files import atomic_write, dumps_json

    atomic_write(out / "design.json", lambda p: p.write_text(dumps_json(payload, indent=2), encoding="utf-8"))
    return payload


def _provenance(inputs: dict, method: str, ver: dict) -> dict:
    """design.json ``provenance``: version, date, the inputs' sha256, the methods in the page's words."""
    from lifepredict.report.html import method_words
    from lifepredict.versions import run_provenance

    methods = [f"sweep: {method_words(method)}"]
    if ver.get("k"):
        methods.append(f"verification: {ver['reference']}")
    return run_provenance(inputs, methods)


def _best_summary(designs, rows, best_idx: int, quantile: str) -> dict:
    """design.json ``best``: the recommended design's point, lives, limiting flank point and method."""
    r = rows[best_idx]
    return {**designs[best_idx].point, "design_id": r.design_id, "index": best_idx,
            "life_cycles": {q: getattr(r, f"life_cycles_{q}") for q in QUANTILES},
            "life_hours": {q: getattr(r, f"life_hours_{q}") for q in QUANTILES},
            "quantile": quantile, "volume_mm3": r.volume_mm3, "in_window": r.in_window,
            "limiting": {"gear": r.limiting_gear, "flank": r.limiting_flank,
                         "position": r.limiting_position, "radius_mm": r.limiting_radius_mm},
            "method": r.method, "toml": "best_design.toml",
            "life_cycles_band": {"lo": r.life_cycles_band_lo, "hi": r.life_cycles_band_hi},
            **{k: getattr(r, k) for k in ("surrogate_outside", "surrogate_regime", "surrogate_regime_misses",
                                           "surrogate_path_end_misses")}}


def _run_warnings(df, n_oow: int, stats: dict, axes, method: str) -> list[str]:
    """design.json ``warnings``: no valid design, designs outside the window or the surrogate's envelope,
    materials sharing one kD."""
    warnings = []
    if not df["valid"].any():
        warnings.append("no valid design in the sweep: see the reasons in designs.csv")
    if n_oow:
        warnings.append(f"{n_oow} valid designs have their limiting point outside the calibration window "
                        "(lives computed, marked, never feasible; `lifepredict plan GEAR.toml --calibration "
                        "FIT.json` proposes the pin-on-disc tests that would cover a design)")
    n_out = stats.get("outside_envelope") or 0
    if n_out:
        warnings.append(f"{n_out} valid designs lie outside the gear surrogate's envelope: their lives come from the "
                        "scaled Winkler model, as report falls back to the direct simulation (method and "
                        "surrogate_outside in designs.csv)")
    warnings += regime_warnings(df)
    if any(a.kind == "category" for a in axes):
        also = "; on the gear surrogate also the life, through Poisson's ratio" if method == "surrogate" else ""
        warnings.append(f"material changes the elastic constants (pressure, window{also}) only: every design uses "
                        "the one calibration's kD; calibrate each material for its own wear")
    return warnings


def _nanmax(s):
    v = s.dropna()
    return float(v.max()) if len(v) else None


def write_outputs(out: Path, df, designs: list[Design], best_idx) -> list[str]:
    from lifepredict.files import atomic_write

    atomic_write(out / "designs.csv", lambda p: df.to_csv(p, index=False))
    atomic_write(out / "designs.parquet", lambda p: df.to_parquet(p, index=False))
    files = ["designs.csv", "designs.parquet"]
    if best_idx is not None:
        atomic_write(out / "best_design.toml",
                     lambda p: p.write_text(to_toml(designs[best_idx].scene), encoding="utf-8"))
        files.append("best_design.toml")
    return files


def calibration_from_options(calibration: str | None = None, kd: float | None = None, window: str | None = None,
                             kd_ci: str | None = None):
    """The calibration as ``report`` reads it (FIT.json, or kD with its window and optional CI,
    checked against ``lifepredict.schema.CALIBRATION`` as a FIT.json would be); nothing given:
    refused with ``report``'s message (one rule: a Si3N4 kD is never applied silently; pass
    lifepredict/data/si3n4_calibration.json for Si3N4 gears)."""
    from lifepredict.calibration.window import WearCalibration, parse_kd_ci

    if calibration and (kd is not None or window or kd_ci):
        raise InputError("give --calibration or --kd/--window, not both")
    if calibration:
        return WearCalibration.load(calibration)
    if kd is None and not window and not kd_ci:
        raise InputError("a calibration is needed: --calibration FIT.json, or --kd X with --window "
                         "P_LO:P_HI,V_LO:V_HI")
    if kd is None or not window:
        raise InputError("--kd X needs --window P_LO:P_HI,V_LO:V_HI (and --window needs --kd)")
    from lifepredict.schema import CALIBRATION

    kd = _checked("kd", kd, CALIBRATION["kd"])
    ci = parse_kd_ci(kd_ci, kd) if kd_ci else (kd, kd)
    return WearCalibration(kd=kd, kd_ci95=ci, window=_window(window), source="command line")


def _checked(name: str, value, key):
    """``schema.check_value`` with ``name`` marked as the parameter (the command line shows its flag)."""
    from lifepredict.schema import check_value

    return check_value(name, value, key, param=name)


def _window(text: str):
    from lifepredict.report.page import parse_window

    return parse_window(text)
