"""The materials and environment a calibration was measured on, and the one check that a
calibration's kD is applied only to the material pair it was measured on.

A calibration (``lifepredict fit --out``, the shipped Si3N4 one) records ``pin_material`` and
``disc_material`` (a library name, or a table {e_mpa, nu}; null: not recorded) and
``environment`` (free text, "unknown" when not stated). ``report``, ``design`` and
``surrogate predict`` call :func:`check_pair`: the set {gear 1, gear 2} of every mesh (or
{pin, disc} of the query) must equal the calibration's set {pin, disc}; otherwise one
``InputError`` naming both pairs (exit 2), unless ``--allow-material-mismatch``, which
returns a warning and marks the result (``material_mismatch: true``). A calibration that
records no materials (files written before they were recorded, flat-pin fits without
materials) gives one warning and is used. Two materials match when their library names are
equal, or when E and nu are equal (a table against a name: the name's library values).
"""
from __future__ import annotations

import math

from lifepredict.errors import InputError

FLAG = "--allow-material-mismatch"


def material_record(material) -> str | dict | None:
    """The JSON of a ``Material`` (``physics.materials``): its library name when it is the
    library's material, else {e_mpa, nu}; None stays None (not recorded)."""
    if material is None:
        return None
    from lifepredict.physics.materials import _library

    lib = _library().get(str(material.name).strip().lower())
    if lib is not None and (lib.e_mpa, lib.nu) == (material.e_mpa, material.nu):
        return lib.name
    return {"e_mpa": float(material.e_mpa), "nu": float(material.nu)}


def _resolve(rec) -> tuple[str | None, float | None, float | None]:
    """(library name or None, E, nu) of a recorded material or a ``Material``."""
    from lifepredict.physics.materials import _library

    if isinstance(rec, str):
        m = _library().get(rec.strip().lower())
        return (rec.strip().lower(), m.e_mpa, m.nu) if m else (rec.strip().lower(), None, None)
    if isinstance(rec, dict):
        return None, float(rec["e_mpa"]), float(rec["nu"])
    rec = material_record(rec)       # a Material
    return _resolve(rec)


def same_material(a, b) -> bool:
    """Equal library names, or equal E and nu."""
    na, ea, va = _resolve(a)
    nb, eb, vb = _resolve(b)
    if na is not None and na == nb:
        return True
    if None in (ea, va, eb, vb):
        return False
    return math.isclose(ea, eb, rel_tol=1e-12) and math.isclose(va, vb, rel_tol=1e-12, abs_tol=1e-15)


def describe(rec) -> str:
    """A material for a message: its name, or "E 210000 MPa, nu 0.3"."""
    if not isinstance(rec, (str, dict)):
        rec = material_record(rec)
    if isinstance(rec, str):
        return rec
    return f"(E {rec['e_mpa']:g} MPa, nu {rec['nu']:g})"


def pair_text(a, b) -> str:
    return f"{describe(a)}/{describe(b)}"


def _same_set(pair, ref) -> bool:
    """The set {pair} equals the set {ref} (each a 2-tuple of materials)."""
    return (all(any(same_material(x, y) for y in ref) for x in pair)
            and all(any(same_material(y, x) for x in pair) for y in ref))


def calibration_materials(cal) -> tuple:
    """(pin, disc) recorded by ``cal`` (a ``WearCalibration``), None where not recorded."""
    return cal.extra.get("pin_material"), cal.extra.get("disc_material")


def check_pair(cal, pairs, allow: bool, what: str = "the gears") -> tuple[list[str], bool]:
    """The material check of ``report``, ``design`` and ``surrogate predict``.

    ``pairs``: the material pairs the kD is applied to (gear 1, gear 2 of every mesh; the pin
    and disc of a query). Returns (warnings, mismatch). Raises ``InputError`` (one line naming
    both pairs) when a pair differs from the calibration's and ``allow`` is not set."""
    pin, disc = calibration_materials(cal)
    if pin is None or disc is None:
        return ([f"the calibration does not record the materials it was measured on: its kD is used for "
                 f"{what} ({', '.join(dict.fromkeys(pair_text(a, b) for a, b in pairs))}) unchecked"], False)
    bad = list(dict.fromkeys(pair_text(a, b) for a, b in pairs if not _same_set((a, b), (pin, disc))))
    if not bad:
        return [], False
    head = f"the calibration was measured on {pair_text(pin, disc)}, {what} are {', '.join(bad)}"
    if not allow:
        raise InputError(f"{head}: pass {FLAG} to use it anyway")
    return [f"MATERIAL MISMATCH: {head}; its kD is used anyway ({FLAG})"], True


def scene_pairs(scene) -> list[tuple]:
    """(gear 1, gear 2) materials of every mesh of a ``GearScene``."""
    return [(st.gear1.material, st.gear2.material) for st in scene.stages]


def check_recorded_names(d: dict, where: str) -> dict:
    """A schema-checked calibration dict whose recorded material names are the library's (the
    schema, a base module, checks the types; the library is physics, above it)."""
    from lifepredict.physics.materials import get_material

    for key in ("pin_material", "disc_material"):
        if isinstance(d.get(key), str):
            try:
                get_material(d[key])
            except InputError as exc:
                raise InputError(f"{where}.{key}: {exc}") from None
    return d
