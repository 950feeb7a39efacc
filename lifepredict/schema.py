"""The one input-validation layer for files: typed schemas of every file a user hands us.

Every reader (gear scene TOML, wear-scene TOML, calibration JSON, checkpoint meta) reads its
file through :func:`read_text` / :func:`load_toml` / :func:`load_json` (missing, directory,
binary, UTF-16, NUL bytes, too large, too deeply nested -> one ``InputError`` naming the file)
and checks the parsed table with :func:`check_table` against a dict of :class:`Key`:

* types: a number is an int or float (never a bool, never a string like ``"0.1"``), an
  integer is an int (``2.5`` and ``true`` refused), a bool is a bool (``"yes"`` refused);
* ranges: every number is finite and inside its key's validity range (the ranges are
  physical, stated next to each schema), with the unit in the message;
* unknown keys are refused with the nearest valid name (``difflib``), e.g.
  ``gear file g.toml: unknown key scene.modul_mm (did you mean module_mm?)``.

Numbers go through the same ``require_*`` vocabulary of :mod:`lifepredict.errors` as the
command-line flags, so a value refused from a flag is refused from a file with the same words.
This module imports only :mod:`lifepredict.errors` (bottom layer).

Validity ranges shared by several models live here, so that giwm, fe and report refuse
the same inputs:

``HERTZ_MAX_RADIUS_RATIO = 0.2``
    the elastic (Hertz) contact radius a (or half width b) against the radius R of the
    curved body. Hertz replaces the sphere z = R - sqrt(R^2 - r^2) by the paraboloid
    r^2 / (2R); at r = a the relative gap error is (a/R)^2 / 4, 1 % at a/R = 0.2, and the
    half-space idealisation (small strain, a << body size) degrades at the same rate. Above
    0.2 neither the closed forms (GIWM, eq. 3.2) nor the FE scenes built on the Hertz
    scaling are valid. The wear-flattened contact of the GIWM may grow beyond it (that is
    geometry, not elasticity); only the elastic start is limited.
``KD_MAX_MM2_N = 1e-3``
    wear coefficient kD [mm^3/(N mm)]: the most severe dry-sliding wear reported
    (~1e-5 mm^2/N, unlubricated metals in seizure) times 100. Larger values wear a micro
    contact through in one increment and only overflow the stepping.
``FRICTION_MAX = 2.0``
    Coulomb friction coefficient: clean metals in vacuum reach ~1-1.5; 2 is the limit of
    the gross-sliding models (Sarkar sqrt(1 + 3 mu^2) < 3.7).
``MODULUS_MAX_MPA = 1.5e6``
    Young's modulus: diamond, the stiffest solid, is 1.05-1.22e6 MPa.
"""
from __future__ import annotations

import difflib
import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

from lifepredict.errors import InputError, param_error, require_finite, require_nonnegative, require_positive

__all__ = ["Key", "check_table", "check_value", "read_text", "load_toml", "load_json", "nearest",
           "HERTZ_MAX_RADIUS_RATIO", "KD_MAX_MM2_N", "FRICTION_MAX", "MODULUS_MAX_MPA", "MAX_FILE_BYTES",
           "check_hertz_ratio", "check_contact_inputs", "check_wear_data", "CASE_RANGES", "MAX_CURVE_POINTS",
           "DUTY_BIN", "REQUIREMENTS", "check_duty", "MAX_DUTY_BINS", "FE_POSITIONS_DEFAULT", "FE_POSITIONS_MAX",
           "GEAR_SCENE", "GEAR", "MATERIAL_TABLE", "CALIBRATION", "WINDOW", "SARKAR", "WEAR_SCENE", "CHECKPOINT_META"]

HERTZ_MAX_RADIUS_RATIO = 0.2
KD_MAX_MM2_N = 1e-3
FRICTION_MAX = 2.0
MODULUS_MAX_MPA = 1.5e6
#: Scene TOML and calibration JSON files larger than this are refused before they are read: the
#: shipped gear scene is 1.8 kB, a calibration 1-3 kB (``fit --out`` with its warnings), a wear
#: scene < 1 kB; 1 MiB is 300x the largest of them, and the parsers (tomllib, json, the nesting
#: scan) take < 0.5 s and < 50 MB on it. (Test-data tables have their own, larger limits:
#: lifepredict.calibration.readers.)
MAX_FILE_BYTES = 2**20


@dataclass(frozen=True)
class Key:
    """One key of a table: its type, unit and closed/open validity range.

    ``kind``: "number" | "integer" | "bool" | "string" | "table" | "list" | "material" | "any".
    ``lo``/``hi``: bounds (None: unbounded); ``lo_open``/``hi_open``: strict bounds.
    ``choices``: allowed strings; ``length``: exact list length (lists of numbers).
    """

    kind: str = "number"
    unit: str = ""
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple | None = None
    length: int | None = None
    required: bool = False
    nullable: bool = False          # JSON null accepted (a NaN statistic is written as null)


def nearest(name: str, known) -> str:
    """' (did you mean X?)' for the closest known name, or ''."""
    close = difflib.get_close_matches(str(name), [str(k) for k in known], n=1, cutoff=0.6)
    return f" (did you mean {close[0]}?)" if close else ""


def _range_text(k: Key) -> str:
    lo = "" if k.lo is None else f"{'>' if k.lo_open else '>='} {k.lo:g}"
    hi = "" if k.hi is None else f"{'<' if k.hi_open else '<='} {k.hi:g}"
    return " and ".join(t for t in (lo, hi) if t)


def _unit(k: Key) -> str:
    return f" [{k.unit}]" if k.unit else ""


def check_number(name: str, value, k: Key, *, param: str | None = None) -> float:
    """A finite number inside ``k``'s range (bools and strings refused, whatever they spell).

    ``name``: the words naming the value in a message; ``param`` (optional): the parameter's name
    a command line shows as its flag (``lifepredict.errors.InputError``)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise param_error(name, param, f"must be a number{_unit(k)}, got {_show(value)}")
    v = require_finite(name, value, k.unit, param=param)
    # the sign first, in the words of the flags' require_positive / require_nonnegative
    if k.lo is not None and k.lo >= 0 and v <= 0:
        if k.lo > 0 or k.lo_open:
            require_positive(name, v, k.unit, param=param)
        else:
            require_nonnegative(name, v, k.unit, param=param)
    bad = ((k.lo is not None and (v < k.lo or (k.lo_open and v == k.lo)))
           or (k.hi is not None and (v > k.hi or (k.hi_open and v == k.hi))))
    if bad:
        raise param_error(name, param, f"must be {_range_text(k)}{_unit(k)}, got {v:g}")
    return v


def check_value(name: str, value, k: Key, *, param: str | None = None):
    """``value`` checked (and converted: ints of a number key -> float) against ``k``
    (``param`` as in :func:`check_number`)."""
    if value is None and k.nullable:
        return None
    if k.kind == "number":
        return check_number(name, value, k, param=param)
    if k.kind == "integer":
        if isinstance(value, bool) or not isinstance(value, int):
            raise param_error(name, param, f"must be an integer{_unit(k)}, got {_show(value)}")
        check_number(name, value, k, param=param)
        return int(value)
    if k.kind == "bool":
        if not isinstance(value, bool):
            raise InputError(f"{name} must be true or false, got {_show(value)}")
        return value
    if k.kind == "string":
        if not isinstance(value, str):
            raise InputError(f"{name} must be a string, got {_show(value)}")
        if k.choices is not None and value not in k.choices:
            raise InputError(f"{name} must be one of {', '.join(map(str, k.choices))}, got {value!r}"
                             f"{nearest(value, k.choices)}")
        return value
    if k.kind == "table":
        if not isinstance(value, dict):
            raise InputError(f"{name} must be a table, got {_show(value)}")
        return value
    if k.kind == "list":
        if not isinstance(value, list) or (k.length is not None and len(value) != k.length):
            n = f"{k.length} numbers" if k.length else "a list of numbers"
            raise InputError(f"{name} must be {n}{_unit(k)}, got {_show(value)}")
        item = Key("number", k.unit, k.lo, k.hi, k.lo_open, k.hi_open)
        return [check_number(f"{name}[{i}]", v, item) for i, v in enumerate(value)]
    if k.kind == "material":
        if isinstance(value, str):
            return value
        if isinstance(value, dict):
            return check_table(name, value, MATERIAL_TABLE)
        raise InputError(f"{name} must be a material name or a table {{e_mpa, nu}}, got {_show(value)}")
    return value


def check_table(where: str, table, schema: dict, *, extra: dict | None = None, allow_unknown: bool = False) -> dict:
    """Validate ``table`` against ``schema`` ({key: Key}); unknown keys refused (nearest name).

    ``where`` prefixes every message (a file and a section, e.g. ``"g.toml: scene"``). Keys
    in ``extra`` ({key: Key}) are accepted and checked too but are informational (e.g. the
    fit statistics a calibration carries); ``allow_unknown`` passes other keys through
    unchecked (checkpoint meta written by a newer stepping). Returns a new dict with the checked values.
    """
    if not isinstance(table, dict):
        raise InputError(f"{where} must be a table, got {_show(table)}")
    allowed = {**schema, **(extra or {})}
    out = {}
    for key, value in table.items():
        if key not in allowed:
            if allow_unknown:
                out[key] = value
                continue
            raise InputError(f"{where}: unknown key {key!r}{nearest(key, allowed)}")
        out[key] = check_value(f"{where}.{key}" if where else key, value, allowed[key])
    for key, k in schema.items():
        if k.required and key not in table:
            raise InputError(f"{where}.{key}{_unit(k)} is missing")
    return out


def check_contact_inputs(load_n, radius_mm, ec_mpa, kd=None, distance_mm=None) -> None:
    """The library's guard of a contact / wear case: every input inside CASE_RANGES (the
    ranges every command uses, so that the physics never overflows or underflows), named by
    its parameter (``param``: the CASE_RANGES key, which a command line shows as its flag).
    Called by the physics entry points after their own sign checks, and by the commands."""
    for name, value, key in (("load", load_n, "load_n"), ("radius", radius_mm, "radius_mm"),
                             ("effective modulus Ec", ec_mpa, "ec_mpa"), ("kD", kd, "kd"),
                             ("distance", distance_mm, "distance_mm")):
        if value is not None:
            check_number(name, value, CASE_RANGES[key], param=key)


def check_wear_data(distance_mm, wear_mm, where: str) -> None:
    """A measured wear curve a pin-on-disc test can produce: finite, distances up to 1e12 mm
    spanning at least 1 um, wear depths below 1 m and not all below 1e-12 mm (beyond these
    only the float format overflows or underflows, and the least-squares solvers with it)."""
    import numpy as np

    s, w = np.asarray(distance_mm, dtype=float), np.asarray(wear_mm, dtype=float)
    if s.size == 0 or w.size == 0:
        raise InputError(f"{where}: no data points")
    if not (np.all(np.isfinite(s)) and np.all(np.isfinite(w))):
        raise InputError(f"{where}: the distance and wear columns must be finite numbers")
    if np.abs(s).max() > 1e12 or np.abs(w).max() > 1e3:
        raise InputError(f"{where}: distance up to {np.abs(s).max():.3g} mm and wear up to {np.abs(w).max():.3g} mm "
                         "are beyond any pin-on-disc test (distance <= 1e12 mm, wear <= 1e3 mm); check the units")
    if s.max() - s.min() < 1e-3:
        raise InputError(f"{where}: the sliding distance spans {s.max() - s.min():.3g} mm (< 1 um): nothing to fit")
    if np.abs(w).max() < 1e-12:
        raise InputError(f"{where}: the wear column is below 1e-12 mm everywhere: no measurable wear to fit")


def check_hertz_ratio(contact_mm: float, radius_mm: float, what: str, radius_name: str = "radius") -> None:
    """Refuse an elastic contact radius (half width) above HERTZ_MAX_RADIUS_RATIO x body radius.

    ``what`` names the user's inputs (flags or TOML keys) that set the ratio.
    """
    ratio = contact_mm / radius_mm
    if not ratio <= HERTZ_MAX_RADIUS_RATIO:
        raise InputError(f"{what}: {radius_name} {radius_mm:.4g} mm is too small: the Hertz contact radius "
                         f"{contact_mm:.4g} mm is {ratio:.3g} x it, Hertz theory (and every model here) needs "
                         f"<= {HERTZ_MAX_RADIUS_RATIO:g} (a smaller load, a stiffer material or a larger radius)")


def _show(value) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


# ------------------------------------------------------------------ files
def read_text(path, what: str) -> str:
    """The UTF-8 text of a user's file, or one InputError naming the file and what is wrong."""
    from lifepredict.files import read_input_bytes   # the one size / file-kind guard of every reader

    p = Path(path)
    data = read_input_bytes(p, what, MAX_FILE_BYTES)
    if data[:2] in (b"\xff\xfe", b"\xfe\xff"):
        raise InputError(f"{what} {p} is UTF-16 encoded; save it as UTF-8")
    if b"\0" in data:
        raise InputError(f"{what} {p} is binary (contains NUL bytes), not a text file")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(f"{what} {p} is not UTF-8 text (byte {exc.start}); save it as UTF-8") from None
    return text[1:] if text.startswith("\ufeff") else text


def load_toml(path, what: str) -> dict:
    text = read_text(path, what)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{what} {path} is not valid TOML: {exc}") from None


def load_json(path, what: str, max_depth: int = 32):
    """Parsed JSON; NaN/Infinity literals refused, nesting deeper than ``max_depth`` refused."""
    text = read_text(path, what)
    depth = _max_depth(text)
    if depth > max_depth:
        raise InputError(f"{what} {path} is nested {depth} levels deep (at most {max_depth})")

    def bad_constant(name):
        raise InputError(f"{what} {path}: {name} is not a number in strict JSON")

    try:
        return json.loads(text, parse_constant=bad_constant)
    except json.JSONDecodeError as exc:
        raise InputError(f"{what} {path} is not JSON: {exc}") from None


def _max_depth(text: str) -> int:
    """Bracket nesting depth outside strings (a linear scan: no recursion on hostile input)."""
    depth = best = 0
    in_str = esc = False
    for ch in text:
        if in_str:
            if esc:
                esc = False
            elif ch == "\\":
                esc = True
            elif ch == '"':
                in_str = False
        elif ch == '"':
            in_str = True
        elif ch in "[{":
            depth += 1
            best = max(best, depth)
        elif ch in "]}":
            depth -= 1
    return best


# ------------------------------------------------------------------ schemas
#: Validity ranges of the case inputs shared by the commands (flags) and the files:
#: loads from 1 nN (below, adhesion dominates and continuum Hertz is invalid) to 1 MN; radii
#: from 0.1 um (continuum limit of the contact) to 10 m (a flat); kD from 1e-20 (seven decades
#: below the smallest published dry-wear value, ~1e-13 for DLC; smaller only underflows) to
#: KD_MAX_MM2_N; sliding distances up to 1e12 mm (1e6 km); the GIWM curve at most
#: MAX_CURVE_POINTS increments (~1 GB of float64 columns).
MAX_CURVE_POINTS = 20_000_000
CASE_RANGES = {
    "load_n": Key("number", "N", 1e-9, 1e6),
    "radius_mm": Key("number", "mm", 1e-4, 1e4),
    "kd": Key("number", "mm^2/N", 1e-20, KD_MAX_MM2_N),
    "distance_mm": Key("number", "mm", 1e-9, 1e12),
    "ec_mpa": Key("number", "MPa", 1e-3, MODULUS_MAX_MPA),
    "track_radius_mm": Key("number", "mm", 1e-3, 1e4),
    "revolutions": Key("number", "", 1.0, 1e12),
    "velocity_mm_s": Key("number", "mm/s", 0.0, 1e6, lo_open=True),
    "friction": Key("number", "", 0.0, FRICTION_MAX),
    "threshold": Key("number", "", 1e-6, 1e6),
    "cycles": Key("number", "", 0.0, 1e15, lo_open=True),
    "sliding_per_cycle_mm": Key("number", "mm", 0.0, 1e6, lo_open=True),
    "area_mm2": Key("number", "mm^2", 1e-8, 1e6),
    # FE contact mesh size (element / contact size): fem.scenes builds no contact zone above 0.5
    "mesh_size": Key("number", "", 0.0, 0.5, lo_open=True),
    "step_mm": Key("number", "mm", 0.0, 1e12, lo_open=True),
}

#: A material given as a table: E in (0, MODULUS_MAX_MPA], nu in (-1, 0.5) (thermodynamic bounds).
MATERIAL_TABLE = {
    "name": Key("string"),
    "e_mpa": Key("number", "MPa", 0.0, MODULUS_MAX_MPA, lo_open=True, required=True),
    "nu": Key("number", "", -1.0, 0.5, lo_open=True, hi_open=True, required=True),
}

#: FE flank wear positions per base pitch (``[fe] positions`` / ``report --positions N``). Below 4 the
#: load curve has fewer samples per pair-count zone than the resolution check (``load_roughness``,
#: a second difference) needs. Each position keeps only its condensed contact operator (0.05-0.09 MB,
#: fem/tooth_condensed.py; at most two full models at once while building), so memory no longer bounds
#: the count; the build time does (~3 s CPU per position and mesh): 48 positions, 4x the default, is
#: the finest study the convergence check asks for (N -> 2N -> 4N from 12) and the most accepted.
FE_POSITIONS_DEFAULT = 12
FE_POSITIONS_MAX = 48

#: ``[requirements]``: what the stage must achieve, apart from the design variables (docs/design.md
#: "Requirements"). Ranges: a life up to 1e6 h (114 years of continuous running); the limits positive.
REQUIREMENTS = {
    "life_hours": Key("number", "h", 0.0, 1e6, lo_open=True),
    "quantile": Key("string", choices=("p10", "p50", "p90")),
    "hours_per_day": Key("number", "h", 0.0, 24.0, lo_open=True),
    "max_volume_mm3": Key("number", "mm^3", 0.0, 1e12, lo_open=True),
    "max_backlash_increase_um": Key("number", "um", 0.0, 1e5, lo_open=True),
    "max_transmission_error_um": Key("number", "um", 0.0, 1e5, lo_open=True),
}
#: Gear scene TOML (docs/gears.md). Ranges: modules of micro (5 um) to large (100 mm) gears;
#: pressure angles 10-35 deg, the range the involute geometry of lifepredict.gears.geometry was
#: written and checked for (standard gearing is 14.5-25 deg). At 10 deg an unshifted gear needs
#: z >= 2 / sin^2(alpha) = 67 teeth not to undercut (12-20 teeth: shift >= 0.7-0.8); at 35 deg an
#: unshifted 12-tooth tip is pointed and a 20-tooth tip is 0.05 m thick (beyond: pointed), so the
#: geometry's own checks refuse nearly every gear outside; the rest: positive, finite, below any gear's.
GEAR_SCENE = {
    "scene": {
        "kind": Key("string", choices=("pair", "planetary"), required=True),
        "module_mm": Key("number", "mm", 0.005, 100.0, required=True),
        "pressure_angle_deg": Key("number", "deg", 10.0, 35.0, required=True),
        "face_width_mm": Key("number", "mm", 1e-3, 1e4, required=True),
        "allowable_wear_mm": Key("number", "mm", 0.0, 100.0, lo_open=True, required=True),
        "mesh_stiffness_n_mm_um": Key("number", "N/(mm um)", 0.0, 1e3, lo_open=True),
    },
    "operation": {
        "input_torque_n_mm": Key("number", "N*mm", 0.0, 1e9, lo_open=True, required=True),
        "input_speed_rpm": Key("number", "1/min", 0.0, 1e6, lo_open=True, required=True),
        "hours_per_day": Key("number", "h", 0.0, 24.0, lo_open=True),
        "friction": Key("number", "", 0.0, FRICTION_MAX),
        "friction_std": Key("number", "", 0.0, 1.0),
    },
    "planetary": {"planets": Key("integer", "", 1, 64, required=True)},
    # FE flank wear (``report --fe``): mesh positions per base pitch (``report --positions N`` wins)
    "fe": {"positions": Key("integer", "", 4, FE_POSITIONS_MAX)},
    "requirements": REQUIREMENTS,
}
#: Largest allowable flank wear depth against the module. A standard 20 deg tooth's tip land is
#: ~0.4-0.7 m wide (z = 12..100, no shift); flank wear of 0.25 m on both flanks takes most of it,
#: long after the tooth has failed (the involute and Winkler models assume wear << the tooth).
#: The scenes use 0.05-0.15 m. A larger value is a units mistake (um written as mm), named so.
ALLOWABLE_WEAR_MAX_MODULE = 0.25


#: One ``[[duty]]`` bin of a gear scene's duty cycle (docs/gears.md "Duty cycles"): the input torque and
#: speed of ``[operation]`` (same ranges), the share of the operating time spent in the bin, and the
#: drive direction ("reverse" loads the other flank of every tooth).
DUTY_BIN = {
    "input_torque_n_mm": Key("number", "N*mm", 0.0, 1e9, lo_open=True, required=True),
    "input_speed_rpm": Key("number", "1/min", 0.0, 1e6, lo_open=True, required=True),
    "time_share": Key("number", "", 0.0, 1.0, lo_open=True, required=True),
    "direction": Key("string", choices=("forward", "reverse")),
}
#: At most this many duty bins: a load spectrum of a rainflow count is binned into 8-32 classes
#: (DIN 3990 / ISO 6336-6 examples); each bin costs one mesh pass per stage.
MAX_DUTY_BINS = 64
#: The time shares must sum to 1 within this: shares written with 6 significant digits (1/3 as
#: 0.333333) sum to 1 within 3e-6 for the 64 bins at most; a larger gap is a missing or extra bin.
DUTY_SHARE_TOL = 1e-5


def check_duty(bins, where: str) -> list[dict]:
    """The ``[[duty]]`` array of a gear scene: 1..MAX_DUTY_BINS tables of ``DUTY_BIN`` whose time shares
    sum to 1 (within ``DUTY_SHARE_TOL``); ``direction`` defaults to "forward". One-line ``InputError``."""
    if not isinstance(bins, list) or not bins or not all(isinstance(b, dict) for b in bins):
        raise InputError(f"{where} must be an array of tables ([[duty]] bins), got {_show(bins)}")
    if len(bins) > MAX_DUTY_BINS:
        raise InputError(f"{where}: {len(bins)} bins, at most {MAX_DUTY_BINS}")
    out = [{"direction": "forward", **check_table(f"{where}[{i}]", b, DUTY_BIN)} for i, b in enumerate(bins)]
    total = math.fsum(b["time_share"] for b in out)
    if abs(total - 1.0) > DUTY_SHARE_TOL:
        raise InputError(f"{where}: the time_share of the {len(out)} bins sum to {total:.6g}, must sum to 1")
    return out


def check_gear_scene(scene: dict, where: str) -> None:
    """Relations between the checked keys of a gear scene's [scene] table (each key's own range
    is ``GEAR_SCENE``): the allowable wear against the module, named as a units mistake."""
    m, h = scene.get("module_mm"), scene.get("allowable_wear_mm")
    if m is None or h is None or h <= ALLOWABLE_WEAR_MAX_MODULE * m:
        return
    ratio = h / m
    size = f"{ratio:.3g}x" if ratio >= 1 else f"{100 * ratio:.3g} % of"
    guess = h * 1e-3
    hint = (f" (did you mean {h:g} um = {guess:g} mm?)" if guess <= ALLOWABLE_WEAR_MAX_MODULE * m else "")
    raise InputError(f"{where}.allowable_wear_mm = {h:g} mm is {size} the module {m:g} mm: allowable wear is in "
                     f"mm and at most {ALLOWABLE_WEAR_MAX_MODULE:g} x the module ({ALLOWABLE_WEAR_MAX_MODULE * m:g} mm) "
                     f"before the tooth is worn away{hint}")


#: One gear of a scene ([gears.NAME]).
GEAR = {
    "teeth": Key("integer", "", 5, 10_000, required=True),
    "profile_shift": Key("number", "", -1.5, 1.5),
    "material": Key("material", required=True),
    "internal": Key("bool"),
}

WINDOW = {
    "pressure_mpa": Key("list", "MPa", 0.0, None, lo_open=True, length=2, required=True),
    "velocity_mm_s": Key("list", "mm/s", 0.0, None, lo_open=True, length=2, required=True),
    # a campaign's union of test boxes [{pressure_mpa, velocity_mm_s}] (calibration.window.swept_window)
    "boxes": Key("any"),
}
SARKAR = {
    "a": Key("number", "", 0.0, FRICTION_MAX, required=True),
    "b": Key("number", "", 0.0, FRICTION_MAX, required=True),
    "c_m": Key("number", "m", 0.0, 1e6, lo_open=True, required=True),
}
#: Calibration JSON (``lifepredict fit --out``, ``WearCalibration.to_dict``).
CALIBRATION = {
    "kd": Key("number", "mm^2/N", 0.0, KD_MAX_MM2_N, lo_open=True, required=True),
    "kd_ci95": Key("list", "mm^2/N", 0.0, KD_MAX_MM2_N, lo_open=True, length=2, required=True),
    "window": Key("table", required=True),
    "rmse_mm": Key("any"),          # a number or null (NaN written as null)
    "n_points": Key("integer", "", 0, None),
    "warnings": Key("any"),
    "model": Key("string", choices=("archard", "sarkar")),
    "ci_method": Key("string"),
    "load_n": Key("any"),
    "sarkar": Key("any"),
    "source": Key("string"),
}
#: Informational keys a calibration may carry (fit statistics, derivations): typed, so that a
#: hand-edited file with a block of the wrong kind (``"geometry": "sphere"``) is refused by its
#: key here instead of failing where a command reads the block. Statistics may be null (NaN).
CALIBRATION_EXTRA = {
    "r2": Key("number", nullable=True),
    "geometry": Key("table"),
    "residual_lag1": Key("number", "", -1.0, 1.0, nullable=True),
    "ci_inflation": Key("number", "", 0.0, None, nullable=True),
    "distance_max_mm": Key("number", "mm", 0.0, None, nullable=True),
    "final_wear_mm": Key("number", "mm", nullable=True),
    "giwm_steps": Key("integer", "", 1, None),
    "giwm_pressure": Key("string"),
    "p_max_hertz_mpa": Key("number", "MPa", 0.0, None, nullable=True),
    "p_mean_final_mpa": Key("number", "MPa", 0.0, None, nullable=True),
    "contact_radius_final_mm": Key("number", "mm", 0.0, None, nullable=True),
    "velocity_source": Key("string"),
    "derivation": Key("table"),
    # what the kD was measured on (lifepredict.calibration.materials): null = not recorded
    "pin_material": Key("material", nullable=True),
    "disc_material": Key("material", nullable=True),
    "environment": Key("string", nullable=True),
    # the window policy (calibration.window.swept_window) and a campaign fit (calibration.campaign)
    "velocity_tolerance": Key("number", "", 1.0, None),
    "window_rule": Key("string"),
    "swept": Key("table"),
    "tests": Key("any"),
    "pooled": Key("table"),
    "kd_law": Key("table", nullable=True),
    "dependence_test": Key("table"),
    "law": Key("string", choices=("constant", "power")),
    "campaign": Key("string"),
}
#: The pin geometry block of a calibration (``PinGeometry.to_dict``): ranges of CASE_RANGES.
CALIBRATION_GEOMETRY = {
    "kind": Key("string", choices=("sphere", "flat"), required=True),
    "radius_mm": Key("number", "mm", 1e-4, 1e4, nullable=True),
    "ec_mpa": Key("number", "MPa", 0.0, MODULUS_MAX_MPA, lo_open=True, nullable=True),
    "area_mm2": Key("number", "mm^2", 1e-8, 1e6, nullable=True),
}

#: Wear-scene TOML (fem/wear_scenes.py). kD up to KD_MAX_MM2_N; friction up to FRICTION_MAX;
#: mesh sizes down to 1e-3 of the contact radius (finer is a resource question, estimated
#: before the build); n_out: 2..100 000 output points.
WEAR_SCENE = {
    "scene": Key("string", choices=("pin-on-disc", "ring-on-ring", "sphere-on-flat")),
    "load_n": Key("number", "N", 0.0, 1e6, lo_open=True),
    "pin_radius_mm": Key("number", "mm", 1e-4, 1e4),
    "pin_material": Key("material"),
    "disc_material": Key("material"),
    "pin_e_mpa": Key("number", "MPa", 0.0, MODULUS_MAX_MPA, lo_open=True),
    "pin_nu": Key("number", "", -1.0, 0.5, lo_open=True, hi_open=True),
    "disc_e_mpa": Key("number", "MPa", 0.0, MODULUS_MAX_MPA, lo_open=True),
    "disc_nu": Key("number", "", -1.0, 0.5, lo_open=True, hi_open=True),
    "kd_pin": Key("number", "mm^2/N", 0.0, KD_MAX_MM2_N),
    "kd_disc": Key("number", "mm^2/N", 0.0, KD_MAX_MM2_N),
    "friction": Key("number", "", 0.0, FRICTION_MAX),
    "track_radius_mm": Key("number", "mm", 1e-3, 1e4),
    "distance_mm": Key("number", "mm", 0.0, 1e12, lo_open=True),
    "mesh_size": Key("number", "", 1e-3, 1.0),
    "zone": Key("number", "", 1.0, 100.0),
    "tolerance": Key("number", "", 0.0, 1.0, lo_open=True),
    "n_out": Key("integer", "", 2, 100_000),
    "model": Key("string", choices=("auto", "axisymmetric", "3d")),
    "mesh_size_3d": Key("number", "", 0.01, 0.5),
    "domain_3d": Key("number", "", 1.0, 1000.0),
    "quadratic_3d": Key("bool"),
    "worn_geometry": Key("bool"),
    "mean_radius_mm": Key("number", "mm", 1e-3, 1e4),
    "top_pressure_mpa": Key("number", "MPa", 0.0, 1e5, lo_open=True),
    "lower_inner_radius_mm": Key("number", "mm", 0.0, 1e4, lo_open=True),
    "lower_outer_radius_mm": Key("number", "mm", 0.0, 1e4, lo_open=True),
    "lower_thickness_mm": Key("number", "mm", 0.0, 1e4, lo_open=True),
}

#: Checkpoint metadata (fem/checkpoint.py): the keys the stepping needs to continue.
CHECKPOINT_META = {
    "format": Key("integer", "", 1, None, required=True),
    "s": Key("number", "mm", 0.0, None, required=True),
    "ds": Key("number", "mm", 0.0, None, required=True),
    "refined_radius_mm": Key("number", "mm", 0.0, None, lo_open=True, required=True),
    "distance_mm": Key("number", "mm", 0.0, None, lo_open=True, required=True),
    "n_out": Key("integer", "", 2, None, required=True),
    "solves": Key("integer", "", 0, None, required=True),
    "strategy": Key("string", required=True),
    "tolerance": Key("any"),
    "worn_geometry": Key("any"),
    "bodies": Key("any", required=True),
    "hist": Key("table", required=True),
}


def check_calibration(d, where: str) -> dict:
    """A calibration dict (``WearCalibration.to_dict``) checked key by key."""
    if not isinstance(d, dict):
        raise InputError(f"{where}: a calibration is a JSON object, got {_show(d)}")
    out = check_table(where, d, CALIBRATION, extra=CALIBRATION_EXTRA)
    out["window"] = check_table(f"{where}: window", d["window"], WINDOW)
    for key in ("pressure_mpa", "velocity_mm_s"):
        lo, hi = out["window"][key]
        if hi < lo:
            raise InputError(f"{where}: window.{key} is reversed: [{lo:g}, {hi:g}]")
    lo, hi = out["kd_ci95"]
    if hi < lo:
        raise InputError(f"{where}: kd_ci95 is reversed: [{lo:g}, {hi:g}] (LO < HI)")
    if not lo <= out["kd"] <= hi:
        raise InputError(f"{where}: kd {out['kd']:g} is not inside kd_ci95 [{lo:g}, {hi:g}]")
    if d.get("sarkar") is not None:
        out["sarkar"] = check_table(f"{where}: sarkar", d["sarkar"], SARKAR)
    if "geometry" in d:
        g = out["geometry"] = check_table(f"{where}: geometry", d["geometry"], CALIBRATION_GEOMETRY)
        need = ("area_mm2",) if g["kind"] == "flat" else ("radius_mm", "ec_mpa")
        missing = [k for k in need if g.get(k) is None]
        if missing:
            raise InputError(f"{where}: geometry.kind = {g['kind']!r} needs geometry.{missing[0]} (a number)")
    # recorded material names are checked against the library by the calibration's loader
    # (lifepredict.calibration.materials.check_recorded_names): the library is above this module
    if out.get("model") == "sarkar" and d.get("sarkar") is None:
        pass  # a Sarkar-law kD may be carried without its friction fit (predict takes --friction)
    for key, unit in (("load_n", "N"), ("rmse_mm", "mm")):
        if d.get(key) is not None:
            out[key] = check_number(f"{where}.{key}", d[key], Key("number", unit, 0.0, None, lo_open=key == "load_n"))
    if "warnings" in d and not (isinstance(d["warnings"], list) and all(isinstance(w, str) for w in d["warnings"])):
        raise InputError(f"{where}.warnings must be a list of strings, got {_show(d['warnings'])}")
    return out


def is_finite_number(value) -> bool:
    return not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)
