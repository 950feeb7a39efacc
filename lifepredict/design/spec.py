"""Sweep specification: ``--vary`` axes, design points (grid or seeded LHS), per-design scenes.

A design is the base scene dict (the parsed GEAR.toml) with some dotted keys replaced,
e.g. ``{"scene.face_width_mm": 0.6, "gears.sun.teeth": 20}``. ``material`` is the
categorical key that sets the material of every gear; ``gears.NAME.material`` sets one.
Keys must exist in the base file (a typo is an error, not a silently ignored axis);
integer keys (teeth, planets) step by integers.
"""
from __future__ import annotations

import copy
import hashlib
import json
import math
from dataclasses import dataclass

import numpy as np

from lifepredict.errors import InputError

#: the scheme of a design id (``design_id``: a hash of the scene, shown in every output); fixed, so
#: that a design keeps its id. Cached results are keyed by the code instead (``cache_key``).
DESIGN_ID_FORMAT = "design-2"
#: the sources a design result depends on (lifepredict.versions.source_digest): an edit to any of
#: them invalidates the cached results, with no version to bump
DESIGN_CODE = ("lifepredict/design", "lifepredict/gears", "lifepredict/physics", "lifepredict/calibration",
               "lifepredict/schema.py", "lifepredict/data", "fem", "surrogate")
#: Largest sweep (grid product or --samples) a run accepts, checked before any value is built.
#: Measured on the shipped planetary stage (2 cores shared, one job): the gear surrogate does
#: ~40 designs/s when every design is its own geometry, so 100 000 designs are ~40 min on one
#: core (a night's run on a laptop is 10^5-10^6 with --jobs), the table ~100 MB of CSV
#: (0.9 MB per 1 000 designs) and the page's maps still draw in seconds. A larger sweep is a
#: typo (one N too many zeros) more often than a plan; split it, or sample it with --samples.
MAX_DESIGNS = 100_000


@dataclass(frozen=True)
class VaryAxis:
    """One swept key. ``kind``: "float", "int" or "category"; ``values``: the grid values
    (for LHS, ``lo``/``hi`` bound numeric keys and ``values`` are the categories)."""

    key: str
    kind: str
    values: tuple
    lo: float | None = None
    hi: float | None = None

    @property
    def numeric(self) -> bool:
        return self.kind != "category"


def _lookup(base: dict, key: str):
    node = base
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            return None, False
        node = node[part]
    return node, True


def _is_material_key(key: str) -> bool:
    parts = key.split(".")
    return key == "material" or (len(parts) == 3 and parts[0] == "gears" and parts[2] == "material")


def parse_vary(text: str, base: dict, lhs: bool = False) -> VaryAxis:
    """``KEY=LO:HI:N`` (numeric; ``LO:HI`` for integer keys = every integer, and for any key
    when ``lhs``: Latin-hypercube bounds) or ``material=a,b,c`` / ``gears.NAME.material=a,b``
    (categorical). Raises ``InputError`` naming the key."""
    if "=" not in str(text):
        raise InputError(f"--vary {text}: expected KEY=LO:HI:N (or material=a,b,c)")
    key, spec = (s.strip() for s in str(text).split("=", 1))
    if not key:
        raise InputError(f"--vary {text}: the key before '=' is empty")
    if not spec:
        raise InputError(f"--vary {key}: no values after '='")
    if _is_material_key(key):
        if key != "material":
            _, ok = _lookup(base, key)
            if not ok:
                raise InputError(f"--vary {key}: no such gear in GEAR.toml")
        names = tuple(s.strip() for s in spec.split(",") if s.strip())
        if not names or ":" in spec:
            raise InputError(f"--vary {key}: expected a comma list of material names, got {spec!r}")
        from lifepredict.physics.materials import get_material

        for name in names:
            try:
                get_material(name)
            except InputError as exc:
                raise InputError(f"--vary {key}: {exc}") from None
        return VaryAxis(key, "category", names)
    value, ok = _lookup(base, key)
    if not ok or isinstance(value, dict):
        raise InputError(f"--vary {key}: no such key in GEAR.toml (use dotted names such as "
                         "scene.face_width_mm, operation.input_torque_n_mm, gears.sun.teeth)")
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"--vary {key}: the key is not numeric in GEAR.toml ({value!r})")
    integer = isinstance(value, int)
    parts = spec.split(":")
    if len(parts) not in (2, 3) or (len(parts) == 2 and not (integer or lhs)):
        form = "LO:HI[:N]" if integer or lhs else "LO:HI:N"
        raise InputError(f"--vary {key}: expected {form}, got {spec!r}")
    try:
        lo, hi = float(parts[0]), float(parts[1])
        n = int(parts[2]) if len(parts) == 3 else None
    except ValueError:
        raise InputError(f"--vary {key}: LO and HI must be numbers and N an integer, got {spec!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise InputError(f"--vary {key}: LO and HI must be finite, got {spec!r}")
    if n is not None and n < 1:
        raise InputError(f"--vary {key}: N must be >= 1, got {n}")
    if n is not None and n > MAX_DESIGNS:
        raise InputError(f"--vary {key}: N = {n} is more than the {MAX_DESIGNS} designs a sweep may have")
    if hi < lo or (hi == lo and n not in (None, 1)):
        raise InputError(f"--vary {key}: need LO < HI (or N = 1 with LO = HI), got {spec!r}")
    _check_range(key, lo, hi)
    if integer:
        if lo != round(lo) or hi != round(hi):
            raise InputError(f"--vary {key}: an integer key needs integer LO and HI, got {spec!r}")
        if n is None and not lhs and hi - lo + 1 > MAX_DESIGNS:
            raise InputError(f"--vary {key}: {spec} is {hi - lo + 1:.0f} integers, more than the {MAX_DESIGNS} "
                             "designs a sweep may have (give LO:HI:N)")
        if n is None:
            vals = np.arange(int(lo), int(hi) + 1)
        else:
            vals = np.unique(np.round(np.linspace(lo, hi, n)).astype(int))
        return VaryAxis(key, "int", tuple(int(v) for v in vals), lo, hi)
    # 12 significant digits: 0.6 instead of linspace's 0.6000000000000001 in tables and file names
    if n is None:  # LHS bounds only
        return VaryAxis(key, "float", (lo, hi), lo, hi)
    return VaryAxis(key, "float", tuple(float(f"{v:.12g}") for v in np.linspace(lo, hi, n)), lo, hi)


#: Keys of the duty (load and speed), not of the design: a sweep over them is a capacity curve
#: (life against torque or speed), never the objective or the recommendation (docs/design.md).
OPERATING_KEYS = ("operation.input_torque_n_mm", "operation.input_speed_rpm")


def requirement_axis(axis: VaryAxis, base: dict, lhs: bool = False) -> VaryAxis:
    """An ``OPERATING_KEYS`` axis with the requirement's value (the base file's ``[operation]``) on its
    grid, so that the recommendation is taken at the required load and speed; other axes unchanged."""
    if axis.key not in OPERATING_KEYS:
        return axis
    if base.get("duty"):
        raise InputError(f"--vary {axis.key}: the scene's [[duty]] bins set the loads and speeds; a sweep of "
                         "[operation] would change nothing (vary a bin in the file instead)")
    if lhs:
        raise InputError(f"--vary {axis.key}: a load or speed is a requirement, not a design variable; with "
                         "--samples sweep design keys only (a grid --vary of it gives a capacity curve)")
    value = float(_lookup(base, axis.key)[0])
    if value in axis.values:
        return axis
    return VaryAxis(axis.key, axis.kind, tuple(sorted(axis.values + (value,))), axis.lo, axis.hi)


def _schema_key(key: str):
    """The ``lifepredict.schema`` key of a dotted scene key (None: not in the schema)."""
    from lifepredict.schema import GEAR, GEAR_SCENE

    parts = key.split(".")
    if len(parts) == 2 and parts[0] in GEAR_SCENE:
        return GEAR_SCENE[parts[0]].get(parts[1])
    if len(parts) == 3 and parts[0] == "gears":
        return GEAR.get(parts[2])
    return None


def _check_range(key: str, lo: float, hi: float) -> None:
    """LO and HI inside the key's validity range of the gear-scene schema (what ``report``
    refuses in a file is refused in a sweep too, before any design is built)."""
    from lifepredict.schema import check_number

    k = _schema_key(key)
    if k is not None and k.kind in ("number", "integer"):
        check_number(f"--vary {key} LO", lo, k)
        check_number(f"--vary {key} HI", hi, k)


def sweep_size(axes: list[VaryAxis], samples: int | None = None) -> int:
    """Number of designs of the sweep (grid product, or ``samples``), without building them."""
    if samples is not None:
        return samples
    return math.prod(len(a.values) for a in axes)


def check_sweep_size(axes: list[VaryAxis], samples: int | None = None) -> int:
    """``sweep_size``, refused (``InputError`` naming the flags) outside 1..MAX_DESIGNS."""
    if samples is not None and (isinstance(samples, bool) or not isinstance(samples, int) or samples < 1):
        raise InputError(f"--samples must be an integer >= 1, got {samples!r}")
    n = sweep_size(axes, samples)
    if n > MAX_DESIGNS:
        what = f"--samples {n}" if samples is not None else (
            f"the grid of {' x '.join(str(len(a.values)) for a in axes)} = {n} designs")
        raise InputError(f"{what} is more than the {MAX_DESIGNS} designs a sweep may have "
                         "(see lifepredict design --help)")
    return n


def check_seed(seed) -> int:
    """The LHS seed: an integer >= 0 (numpy's generators take no negative seed)."""
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InputError(f"--seed must be an integer >= 0, got {seed!r}")
    return seed


def latin_hypercube(d: int, n: int, seed: int) -> np.ndarray:
    """``n`` seeded Latin hypercube points in [0, 1)^d: exactly the numbers of
    ``scipy.stats.qmc.LatinHypercube(d=d, seed=seed).random(n)`` (scipy 1.17's base algorithm,
    scrambled, no optimisation: a uniform draw of (n, d), then one shuffled 1..n per dimension;
    tests/test_design_speed.py compares them), without importing scipy.stats (~1.5 s here)."""
    rng = np.random.default_rng(seed)
    jitter = rng.uniform(size=(n, d))
    perms = np.tile(np.arange(1, n + 1), (d, 1))
    for i in range(d):
        rng.shuffle(perms[i, :])
    return (perms.T - jitter) / n


def design_points(axes: list[VaryAxis], samples: int | None = None, seed: int = 0) -> list[dict]:
    """Full grid over the axes (first axis slowest), or ``samples`` seeded Latin hypercube points."""
    keys = [a.key for a in axes]
    if len(set(keys)) != len(keys):
        dup = next(k for k in keys if keys.count(k) > 1)
        raise InputError(f"--vary {dup}: given twice")
    if not axes:
        return [{}]
    check_sweep_size(axes, samples)
    if samples is None:
        grids = np.meshgrid(*[np.arange(len(a.values)) for a in axes], indexing="ij")
        idx = np.stack([g.ravel() for g in grids], axis=1)
        return [{a.key: a.values[i] for a, i in zip(axes, row)} for row in idx]
    check_seed(seed)
    u = latin_hypercube(len(axes), samples, seed)
    out = []
    for row in u:
        point = {}
        for a, x in zip(axes, row):
            if a.kind == "category":
                point[a.key] = a.values[min(int(x * len(a.values)), len(a.values) - 1)]
            elif a.kind == "int":
                # equal-width integer bins over [lo, hi] so the end values are as likely as the rest
                k = int(math.floor(a.lo + x * (a.hi - a.lo + 1)))
                point[a.key] = int(min(k, a.hi))
            else:
                point[a.key] = float(a.lo + x * (a.hi - a.lo))
        out.append(point)
    return out


def apply_design(base: dict, point: dict) -> dict:
    """The base scene dict with the design's keys replaced (a deep copy)."""
    d = copy.deepcopy(base)
    for key, value in point.items():
        if key == "material":
            for g in d.get("gears", {}).values():
                if isinstance(g, dict):
                    g["material"] = value
            continue
        node = d
        parts = key.split(".")
        for part in parts[:-1]:
            node = node[part]
        node[parts[-1]] = value
    return d


def _hash(*objs) -> str:
    text = json.dumps(list(objs), sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:20]


def design_id(*objs) -> str:
    """Stable hash of JSON-able objects (sorted keys) under ``DESIGN_ID_FORMAT``: a design's id
    (of its scene dict), the same whatever the code that evaluates it."""
    return _hash(DESIGN_ID_FORMAT, *objs)


#: the older name (tests build designs with it)
content_hash = design_id


def cache_key(*objs) -> str:
    """The key of a cached design result computed from ``objs``: their hash together with the
    digest of the code that computes it (``DESIGN_CODE``), so an edited source never reads a stale
    entry."""
    from lifepredict.versions import source_digest

    return _hash(source_digest(*DESIGN_CODE), *objs)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise InputError(f"cannot write {v!r} to TOML")


def to_toml(d: dict) -> str:
    """TOML text of a scene dict (tables and sub-tables of scalars), readable by ``load_gear_scene``."""
    lines: list[str] = []

    def table(node: dict, prefix: str) -> None:
        scalars = {k: v for k, v in node.items() if not isinstance(v, dict) or _inline(v)}
        subs = {k: v for k, v in node.items() if isinstance(v, dict) and not _inline(v)}
        if prefix and (scalars or not subs):
            lines.append(f"[{prefix}]")
        for k, v in scalars.items():
            lines.append(f"{k} = {_toml_value(v)}")
        if prefix and (scalars or not subs):
            lines.append("")
        for k, v in subs.items():
            table(v, f"{prefix}.{k}" if prefix else k)

    table(d, "")
    return "\n".join(lines).rstrip() + "\n"


def _inline(v: dict) -> bool:
    # material tables ({name, e_mpa, nu}) are written inline; sections are tables
    return all(not isinstance(x, dict) for x in v.values()) and ("e_mpa" in v or "nu" in v)
