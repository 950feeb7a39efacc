"""Micro-gear flank wear and life (docs/theory.md §8).

geometry  gear scenes from TOML: involute pairs and planetary stages, validation (theory §8.1)
contact   path of contact, kinematics, load sharing, Hertz per pair (theory §8.2-§8.4)
wear      flank wear over cycles: Flodin & Andersson per mesh, cycle jumping (theory §8.6, §8.8)
fe        plane-strain FE tooth contact on the equivalent cylinders (fem)
fe_wear   FE flank wear over cycles on the tooth-pair FE (theory §8.8)
life      cycles and hours to the allowable wear, P10/P50/P90, window check (theory §8.8)
plan      which pin-on-disc tests would cover the limiting flank points (``lifepredict plan``)
surrogate_doe / _model / _build / _life
          the gear wear surrogate's gear side (§8.11): design points realised as gear scenes and run
          (Winkler / FE), the unworn-pass descriptors of a stage, the build, the life on it; the
          learning part (GearWearSurrogate, design space, card) is surrogate.gear_*, re-exported there

Layer: above ``surrogate`` and ``fem``, below ``report`` and ``cli``.
"""
from lifepredict.lazy import lazy_exports

_SUBMODULES = ('geometry', 'contact', 'wear', 'fe', 'fe_wear', 'life', 'surrogate_doe', 'surrogate_model',
               'surrogate_build', 'surrogate_life', 'plan')

#: public name -> the submodule that defines it (re-exported lazily)
_EXPORTS = {
    "GearScene": "geometry", "load_scene": "geometry", "scene_from_dict": "geometry",
    "MeshGeometry": "contact", "path_of_contact": "contact",
    "simulate_wear": "wear",
    "LifeResult": "life", "predict_life": "life", "kd_quantiles": "life", "life_from_stages": "life",
    "GearWearSurrogate": "surrogate_model", "GearDesignSpace": "surrogate_doe",
    "predict_life_surrogate": "surrogate_life", "build_gear_surrogate": "surrogate_build",
    "plan_tests": "plan",
}

__all__, __getattr__, __dir__ = lazy_exports(__name__, _SUBMODULES, _EXPORTS, globals())
