"""Elastic materials: the built-in library (data/materials.toml) and user values.

E in MPa (N/mm^2). ``effective_modulus_mpa`` is eq. 3.1.
"""
from __future__ import annotations

import tomllib
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

from lifepredict.errors import InputError, require_poisson, require_positive


@dataclass(frozen=True)
class Material:
    """Isotropic linear elastic material. ``e_mpa``: Young's modulus [MPa]; ``nu``: Poisson's ratio."""

    name: str
    e_mpa: float
    nu: float
    source: str = "user"

    def __post_init__(self):
        require_positive(f"E of {self.name}", self.e_mpa, "MPa")
        require_poisson(f"nu of {self.name}", self.nu)

    @property
    def plane_strain_modulus_mpa(self) -> float:
        """E/(1-nu^2) [MPa]."""
        return self.e_mpa / (1.0 - self.nu**2)


@lru_cache(maxsize=1)
def _library() -> dict[str, Material]:
    text = resources.files("lifepredict").joinpath("data/materials.toml").read_text(encoding="utf-8")
    raw = tomllib.loads(text)
    return {k: Material(k, float(v["e_mpa"]), float(v["nu"]), v.get("source", "")) for k, v in raw.items()}


def material_names() -> list[str]:
    return sorted(_library())


def get_material(name: str) -> Material:
    """A built-in material by name (case-insensitive)."""
    lib = _library()
    key = str(name).strip().lower()
    if key not in lib:
        raise InputError(f"unknown material {name!r}; known: {', '.join(sorted(lib))} (or give E and nu)")
    return lib[key]


def resolve_material(name: str | None = None, e_mpa: float | None = None, nu: float | None = None,
                     role: str = "material") -> Material:
    """A material from a library name, or from E [MPa] and nu (both needed), not both."""
    if name is not None and (e_mpa is not None or nu is not None):
        raise InputError(f"{role}: give a material name or E and nu, not both")
    if name is not None:
        return get_material(name)
    if e_mpa is None or nu is None:
        raise InputError(f"{role}: give a material name, or both E [MPa] and nu")
    return Material(role, require_positive(f"{role} E", e_mpa, "MPa"), require_poisson(f"{role} nu", nu), "user")


def effective_modulus_mpa(a: Material, b: Material) -> float:
    """Combined (contact) modulus Ec, eq. 3.1: 1/Ec = (1-nuA^2)/EA + (1-nuB^2)/EB [MPa]."""
    return 1.0 / ((1.0 - a.nu**2) / a.e_mpa + (1.0 - b.nu**2) / b.e_mpa)
