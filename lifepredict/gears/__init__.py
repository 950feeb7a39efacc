"""Micro-gear flank wear and life (docs/theory.md §8).

geometry  gear scenes from TOML: involute pairs and planetary stages, validation (theory §8.1)
contact   path of contact, kinematics, load sharing, Hertz per pair (theory §8.2-§8.4)
wear      flank wear over cycles: Flodin & Andersson per mesh, cycle jumping (theory §8.6, §8.8)
fe        plane-strain FE tooth contact on the equivalent cylinders (fem)
life      cycles and hours to the allowable wear, P10/P50/P90, window check (theory §8.8)

Layer: above ``surrogate`` and ``fem``, below ``report`` and ``cli``.
"""
from importlib import import_module

_SUBMODULES = ('geometry', 'contact', 'wear', 'fe', 'life')

#: public name -> the submodule that defines it (re-exported lazily)
_EXPORTS = {
    "GearScene": "geometry", "load_scene": "geometry", "scene_from_dict": "geometry",
    "MeshGeometry": "contact", "path_of_contact": "contact",
    "simulate_wear": "wear",
    "LifeResult": "life", "predict_life": "life", "kd_quantiles": "life",
}

__all__ = [*_SUBMODULES, *_EXPORTS]


def __getattr__(name):
    # PEP 562: submodules and their public names load on first access, so importing this
    # package stays cheap (``lifepredict --help``) and pulls in no other layer.
    if name in _EXPORTS:
        value = getattr(import_module(f"{__name__}.{_EXPORTS[name]}"), name)
        globals()[name] = value
        return value
    if name in _SUBMODULES:
        return import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
