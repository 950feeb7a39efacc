"""Surrogate wear models trained on simulator runs (FE wear processor; GIWM twin as low fidelity).

doe        Latin-hypercube design in dimensionless inputs (Pi_s, load group, friction, ...)
simulators FE wear processor and GIWM twin, one case -> wear depth at output distances
dataset    parallel sweep (joblib / dask) with content-hash cache and provenance
model      WearSurrogate: closed form x GP correction (flat pin: closed form), window guard, band
persist    skops save/load
build      sweep(s) -> fit -> save; the shipped default model (data/default_surrogate.skops)
loaded     checks of a loaded model's attributes (each estimator's ``_validate_loaded``)
gear_doe   the gear wear surrogate's design space in gear groups and its Latin hypercube (§8.11)
gear_model GearWearSurrogate: features, flank descriptors, curve points, fit, band, prediction
gear_transient the transient low fidelity's terms (elastic sharing before the wear outgrows the deflection)
gear_build the gear build's plumbing without gear scenes: run lives, summaries, model card, save
           (realising designs as gear scenes and running them: lifepredict.gears.surrogate_*)

Layer: imports ``lifepredict`` physics and calibration and ``fem``, never the application
(gears, report, CLI). See docs/surrogate.md.
"""
from lifepredict.lazy import lazy_exports

_SUBMODULES = ('doe', 'simulators', 'dataset', 'model', 'persist', 'build', 'loaded', 'gear_doe',
               'gear_model', 'gear_transient', 'gear_build')

#: public name -> the submodule that defines it (re-exported lazily)
_EXPORTS = {
    "WearSurrogate": "model",
    "save_model": "persist", "load_model": "persist",
    "build_surrogate": "build",
    "GearWearSurrogate": "gear_model", "GearDesignSpace": "gear_doe",
}

__all__, __getattr__, __dir__ = lazy_exports(__name__, _SUBMODULES, _EXPORTS, globals())
