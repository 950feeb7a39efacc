"""Physics without FE, the bottom layer: materials, Hertz contact, Sarkar friction, the global
incremental wear models (GIWM) and the Pi_s / Pi_e criterion (docs/theory.md §1-§4).

materials  elastic materials: the built-in library (data/materials.toml), Ec (eq. 3.1)
hertz      Hertz sphere on flat (eq. 3.2) and line contact (Johnson eq. 4.45)
sarkar     friction-modified Archard factor sqrt(1 + 3 mu^2) (eq. 2.36), mu(s) (eq. 3.16)
giwm       pin and disc wear of a pin-on-disc test (theory §3), Kauzlarich & Williams (eq. 3.14)
criterion  GIWM or FE? Pi_s, Pi_e and the decision with reasons (theory §4)
kd_band    quantiles of kD (log-normal, Sarkar friction scatter) and the life quantiles (eqs. 8.26-8.27)
gear_geometry  involute spur geometry (involute, base circle, path of contact, flank radii; §8.1)

Imports only ``lifepredict.errors``; ``from lifepredict.physics import decide`` loads just
the modules it needs.
"""
from lifepredict.lazy import lazy_exports

_SUBMODULES = ('materials', 'hertz', 'sarkar', 'giwm', 'criterion', 'kd_band', 'gear_geometry')

#: public name -> the submodule that defines it (re-exported lazily)
_EXPORTS = {
    "Material": "materials", "get_material": "materials", "material_names": "materials",
    "resolve_material": "materials", "effective_modulus_mpa": "materials",
    "HertzSphere": "hertz", "HertzLine": "hertz", "sphere_on_flat": "hertz",
    "line_contact": "hertz", "line_half_width_mm": "hertz",
    "sarkar_factor": "sarkar", "SarkarFriction": "sarkar", "SARKAR_SI3N4": "sarkar",
    "WearCurve": "giwm", "pin_wear": "giwm", "pin_wear_euler": "giwm", "disc_wear": "giwm",
    "disc_wear_per_revolution": "giwm", "kauzlarich_williams": "giwm", "flat_pin_wear": "giwm",
    "Decision": "criterion", "decide": "criterion", "pi_s": "criterion", "pi_e": "criterion",
    "distance_for_pi_s": "criterion", "DEFAULT_PI_S_THRESHOLD": "criterion",
    "kd_quantiles": "kd_band", "life_quantiles": "kd_band", "KD_OF_LIFE": "kd_band",
}

__all__, __getattr__, __dir__ = lazy_exports(__name__, _SUBMODULES, _EXPORTS, globals())
